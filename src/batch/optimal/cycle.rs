//! One periodic cycle of the arm as a point of a search: the fingertip's
//! path and the hand's absolute angle as Fourier series over the task's
//! period, the joints by inverse kinematics on the start posture's elbow
//! branch, their rates and accelerations by periodic central differences,
//! and the torques by the rigid engine's inverse dynamics
//! ([`PlanarChain::inverse_dynamics`]).
//!
//! Why the task space: every fingertip path and hand angle that is periodic
//! gives joint angles that are periodic (on one elbow branch), exact
//! tracking is the path's deviation held at zero, and the tracking error
//! is the deviation's RMS, so a tolerance is a ball the search is projected
//! into rather than a penalty it may violate. The hand's absolute angle is
//! the one degree of freedom the 3-joint arm has beyond the fingertip's
//! two (the redundancy). Joint ranges are a penalty, and a point that
//! breaks them is reported as infeasible, never as the optimum.

use serde::{Deserialize, Serialize};

use crate::sim::engine::PlanarChain;
use crate::sim::target::{Target, VerticalSine};

/// What a cycle is judged by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// The paper's energy E = 2 pi sum_i integral |tau_i thetadot_i| dt (J)
    /// over the cycle, the least absolute work of Berret et al. (2008)
    /// times 2 pi.
    Energy,
    /// Minimum torque change (Uno, Kawato & Suzuki 1989): sum_i integral
    /// (dtau_i/dt)^2 dt (N^2 m^2 / s).
    TorqueChange,
    /// The squared torques: sum_i integral tau_i^2 dt (N^2 m^2 s).
    TorqueSquared,
}

impl Criterion {
    /// Every criterion, the default (energy) first.
    pub const ALL: [Criterion; 3] = [
        Criterion::Energy,
        Criterion::TorqueChange,
        Criterion::TorqueSquared,
    ];

    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Energy => "energy",
            Criterion::TorqueChange => "torque-change",
            Criterion::TorqueSquared => "torque-squared",
        }
    }

    /// The unit of the criterion's value.
    pub fn unit(self) -> &'static str {
        match self {
            Criterion::Energy => "J",
            Criterion::TorqueChange => "N^2 m^2 / s",
            Criterion::TorqueSquared => "N^2 m^2 s",
        }
    }
}

/// How a cycle's parameters are laid out: `harmonics` harmonics of the
/// task's frequency for the hand angle (rad) and, where the fingertip may
/// leave the target, for its deviation in x and in y (m), each series its
/// mean then (cos, sin) for harmonics 1 ..= `harmonics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Layout {
    /// Harmonics per series.
    pub harmonics: usize,
    /// Whether the fingertip's deviation from the target is searched too
    /// (the front); without it the fingertip is on the target (exact
    /// tracking).
    pub deviates: bool,
}

impl Layout {
    /// Coefficients per series.
    pub fn per_series(self) -> usize {
        2 * self.harmonics + 1
    }

    /// Coefficients in all.
    pub fn coefficients(self) -> usize {
        self.per_series() * if self.deviates { 3 } else { 1 }
    }
}

/// What one cycle costs and how it tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// The criterion's value.
    pub value: f64,
    /// The paper's energy E over the cycle (J), whatever the criterion.
    pub energy_j: f64,
    /// The RMS distance of the fingertip from the target over the cycle (m).
    pub rms_error_m: f64,
    /// How far the joints leave their ranges: the largest excess of each
    /// joint over the cycle, summed (deg); 0 within them.
    pub range_excess_deg: f64,
    /// How far the wrist's position lies out of the first two segments'
    /// reach, summed over the samples (m); 0 where every one is reachable.
    pub unreachable_m: f64,
}

impl Evaluation {
    /// Whether the cycle keeps every joint in range and every posture
    /// reachable.
    pub fn feasible(&self) -> bool {
        self.range_excess_deg == 0.0 && self.unreachable_m == 0.0
    }
}

/// One cycle sampled: time, target, fingertip, angles, rates and torques.
#[derive(Debug, Clone, Default)]
pub struct Sampled {
    /// Time from the cycle's start (s).
    pub t: Vec<f64>,
    /// The target (m).
    pub target: Vec<[f64; 2]>,
    /// The fingertip (m).
    pub tip: Vec<[f64; 2]>,
    /// Joint angles (rad), one row per sample.
    pub q: Vec<[f64; 3]>,
    /// Joint rates (rad/s).
    pub qd: Vec<[f64; 3]>,
    /// Joint accelerations (rad/s^2).
    pub qdd: Vec<[f64; 3]>,
    /// Joint torques (N m).
    pub tau: Vec<[f64; 3]>,
}

/// The arm, the task and the grid a cycle is evaluated on.
#[derive(Debug, Clone)]
pub struct CycleModel {
    chain: PlanarChain,
    lengths: [f64; 3],
    target: VerticalSine,
    /// The task's period (s).
    pub period: f64,
    /// Samples per cycle.
    pub samples: usize,
    /// +1 or -1: the sign of the start posture's elbow angle, the branch
    /// of the inverse kinematics.
    elbow: f64,
    /// The start posture's hand angle (rad), the hand series' origin.
    hand0: f64,
    /// The allowed range of each joint (rad), if any.
    ranges: Option<Vec<[f64; 2]>>,
}

impl CycleModel {
    /// The model of `chain` (3 segments of `lengths`, m) following `target`
    /// from a start posture `start` (rad), on `samples` samples per cycle,
    /// with joint `ranges` (rad) if any.
    ///
    /// # Panics
    ///
    /// When the chain has other than 3 joints or `samples` < 8.
    pub fn new(
        chain: PlanarChain,
        target: VerticalSine,
        start: [f64; 3],
        samples: usize,
        ranges: Option<Vec<[f64; 2]>>,
    ) -> CycleModel {
        assert_eq!(chain.joints(), 3, "the cycle model is of a 3-joint arm");
        assert!(samples >= 8, "{samples} samples");
        let l = chain.lengths();
        CycleModel {
            lengths: [l[0], l[1], l[2]],
            period: target.period().expect("a vertical sine is periodic"),
            chain,
            target,
            samples,
            elbow: if start[1] < 0.0 { -1.0 } else { 1.0 },
            hand0: start.iter().sum(),
            ranges,
        }
    }

    /// The same model on another grid.
    pub fn with_samples(&self, samples: usize) -> CycleModel {
        CycleModel {
            samples,
            ..self.clone()
        }
    }

    /// The value at phase `w t` of the series `c` (mean, then cos and sin
    /// per harmonic).
    fn series(c: &[f64], wt: f64) -> f64 {
        let mut v = c[0];
        for (k, pair) in c[1..].chunks_exact(2).enumerate() {
            let a = (k + 1) as f64 * wt;
            v += pair[0] * a.cos() + pair[1] * a.sin();
        }
        v
    }

    /// Joint angles (rad) putting the fingertip at `tip` with the hand at
    /// absolute angle `hand` (rad), on the model's elbow branch, and how far
    /// out of reach the wrist is (m, 0 when reachable).
    fn inverse_kinematics(&self, tip: [f64; 2], hand: f64) -> ([f64; 3], f64) {
        let [l1, l2, l3] = self.lengths;
        let w = [tip[0] - l3 * hand.sin(), tip[1] + l3 * hand.cos()];
        let d = w[0].hypot(w[1]);
        let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
        let out = (d - hi).max(lo - d).max(0.0);
        let c2 = ((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let q2 = self.elbow * c2.acos();
        // A segment along angle phi points (sin phi, -cos phi): the angle
        // of a vector v is atan2(v_x, -v_y).
        let q1 = w[0].atan2(-w[1]) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        ([q1, q2, hand - q1 - q2], out)
    }

    /// The fingertip (m) at joint angles `q` (rad).
    fn fingertip(&self, q: &[f64; 3]) -> [f64; 2] {
        let mut phi = 0.0;
        let mut tip = [0.0; 2];
        for (l, q) in self.lengths.iter().zip(q) {
            phi += q;
            tip[0] += l * phi.sin();
            tip[1] -= l * phi.cos();
        }
        tip
    }

    /// Samples the cycle of parameters `x` (laid out by `layout`), the
    /// fingertip's deviation scaled into an RMS of at most `tolerance` (m)
    /// where it deviates; returns its evaluation under `criterion` and,
    /// into `out`, the samples.
    pub fn evaluate_into(
        &mut self,
        x: &[f64],
        layout: Layout,
        tolerance: f64,
        criterion: Criterion,
        out: &mut Sampled,
    ) -> Evaluation {
        let n = self.samples;
        let h = self.period / n as f64;
        let w = 2.0 * std::f64::consts::PI / self.period;
        let m = layout.per_series();
        let scale = if layout.deviates {
            deviation_scale(&x[m..2 * m], &x[2 * m..3 * m], tolerance)
        } else {
            0.0
        };
        out.t.clear();
        out.target.clear();
        out.tip.clear();
        out.q.clear();
        let mut unreachable = 0.0;
        let mut sq_error = 0.0;
        for k in 0..n {
            let t = k as f64 * h;
            let r = self.target.position(t);
            let tip = if layout.deviates {
                [
                    r[0] + scale * Self::series(&x[m..2 * m], w * t),
                    r[1] + scale * Self::series(&x[2 * m..3 * m], w * t),
                ]
            } else {
                r
            };
            let (mut q, out_m) =
                self.inverse_kinematics(tip, self.hand0 + Self::series(&x[..m], w * t));
            if let Some(prev) = out.q.last() {
                unwrap_near(&mut q, prev);
            }
            unreachable += out_m;
            // The fingertip where the angles put it: the path asked for
            // where it is reachable, the nearest the arm gets where not.
            let tip = self.fingertip(&q);
            sq_error += (tip[0] - r[0]).powi(2) + (tip[1] - r[1]).powi(2);
            out.t.push(t);
            out.target.push(r);
            out.tip.push(tip);
            out.q.push(q);
        }
        self.differentiate(out, h);
        let mut e = Evaluation {
            value: 0.0,
            energy_j: 0.0,
            rms_error_m: (sq_error / n as f64).sqrt(),
            range_excess_deg: self.range_excess(&out.q),
            unreachable_m: unreachable,
        };
        e.energy_j = energy(out, h);
        e.value = match criterion {
            Criterion::Energy => e.energy_j,
            Criterion::TorqueSquared => out.tau.iter().flatten().map(|t| t * t * h).sum(),
            Criterion::TorqueChange => torque_change(&out.tau, h),
        };
        e
    }

    /// [`CycleModel::evaluate_into`] into a scratch of its own.
    pub fn evaluate(
        &mut self,
        x: &[f64],
        layout: Layout,
        tolerance: f64,
        c: Criterion,
    ) -> Evaluation {
        self.evaluate_into(x, layout, tolerance, c, &mut Sampled::default())
    }

    /// Rates, accelerations (periodic central differences of step `h`) and
    /// the torques of inverse dynamics, from the angles in `s`.
    fn differentiate(&mut self, s: &mut Sampled, h: f64) {
        let n = s.q.len();
        s.qd.clear();
        s.qdd.clear();
        s.tau.clear();
        // Across the cycle's ends a neighbour is the sample a period on
        // (or back), brought within half a turn of the centre: the angles
        // of a periodic motion are the same there up to the turns that
        // unwrapping added.
        let near = |mut q: [f64; 3], c: &[f64; 3]| {
            unwrap_near(&mut q, c);
            q
        };
        for k in 0..n {
            let c = s.q[k];
            let (p, nx) = (near(s.q[(k + n - 1) % n], &c), near(s.q[(k + 1) % n], &c));
            let qd: [f64; 3] = std::array::from_fn(|i| (nx[i] - p[i]) / (2.0 * h));
            let qdd: [f64; 3] = std::array::from_fn(|i| (nx[i] - 2.0 * c[i] + p[i]) / (h * h));
            let mut tau = [0.0; 3];
            self.chain.inverse_dynamics(&c, &qd, &qdd, &mut tau);
            s.qd.push(qd);
            s.qdd.push(qdd);
            s.tau.push(tau);
        }
    }

    /// Each joint's largest excess over its range across the samples,
    /// summed (deg).
    fn range_excess(&self, q: &[[f64; 3]]) -> f64 {
        let Some(ranges) = &self.ranges else {
            return 0.0;
        };
        (0..3)
            .map(|i| {
                let [lo, hi] = ranges[i];
                q.iter()
                    .map(|q| (lo - q[i]).max(q[i] - hi).max(0.0))
                    .fold(0.0, f64::max)
                    .to_degrees()
            })
            .sum()
    }
}

/// `x` with its deviation brought into the tolerance's ball: the
/// coefficients of the cycle that [`CycleModel::evaluate_into`] evaluates
/// at `x`, so that a cycle found at one tolerance is the same cycle at a
/// larger one.
pub fn projected(x: &[f64], layout: Layout, tolerance: f64) -> Vec<f64> {
    let mut x = x.to_vec();
    if layout.deviates {
        let m = layout.per_series();
        let k = deviation_scale(&x[m..2 * m], &x[2 * m..3 * m], tolerance);
        x[m..].iter_mut().for_each(|c| *c *= k);
    }
    x
}

/// The factor that brings the deviation of series `dx` and `dy` (m) to an
/// RMS of at most `tolerance` (m): 1 inside, the projection onto the ball
/// outside (its RMS from Parseval: mean^2 + half the squared amplitudes).
fn deviation_scale(dx: &[f64], dy: &[f64], tolerance: f64) -> f64 {
    let ms = |c: &[f64]| c[0] * c[0] + 0.5 * c[1..].iter().map(|a| a * a).sum::<f64>();
    let rms = (ms(dx) + ms(dy)).sqrt();
    if rms <= tolerance {
        1.0
    } else {
        tolerance / rms
    }
}

/// Moves each angle of `q` by whole turns to lie within half a turn of
/// `prev`'s, so that the angles are continuous along the cycle.
fn unwrap_near(q: &mut [f64; 3], prev: &[f64; 3]) {
    let turn = 2.0 * std::f64::consts::PI;
    for (a, p) in q.iter_mut().zip(prev) {
        *a -= turn * ((*a - p) / turn).round();
    }
}

/// The paper's E of a sampled cycle: 2 pi sum_i sum_k |tau_i qd_i| h (J),
/// the rectangle rule, exact to the grid's order for a periodic motion.
pub fn energy(s: &Sampled, h: f64) -> f64 {
    let work: f64 = s
        .tau
        .iter()
        .zip(&s.qd)
        .map(|(t, w)| (0..3).map(|i| (t[i] * w[i]).abs()).sum::<f64>())
        .sum();
    2.0 * std::f64::consts::PI * work * h
}

/// sum_i integral (dtau_i/dt)^2 dt of a periodic torque series of step `h`.
fn torque_change(tau: &[[f64; 3]], h: f64) -> f64 {
    let n = tau.len();
    (0..n)
        .map(|k| {
            let (p, nx) = (tau[(k + n - 1) % n], tau[(k + 1) % n]);
            (0..3)
                .map(|i| ((nx[i] - p[i]) / (2.0 * h)).powi(2))
                .sum::<f64>()
                * h
        })
        .sum()
}
