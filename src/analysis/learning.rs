//! What tacit learning learns, per task cycle (the phenomenon's measures,
//! docs/model.md section 5 and docs/fidelity.md): the hand path's bend, the
//! feedback's share of the torque under four declared definitions, and the
//! learned torque split into its cycle mean (a static bias) and its
//! variation within the cycle (a dynamic, learned compensation).
//!
//! With u = -J^T k (x - r) - A (theta - theta_n) - B thetadot eq. (1)'s
//! feedback, rebuilt from the recorded state with the configuration's gains
//! (as [`super::motion::feedback_share`] does), and tau the applied torque,
//! the learned torque is l = tau - u (zero for PD, to round-off).

use serde::Serialize;

use crate::config::Config;
use crate::sim::ends::SeriesEnds;
use crate::sim::kinematics::{Kinematics, Pose};
use crate::sim::metrics::{windows, Extent};
use crate::sim::series::Series;

/// The feedback's share of the torque over one cycle, under each declared
/// definition (the journal follow-up's own is not published in what we
/// have). Each is 1 for PD; sums run over the joints i and the cycle's
/// samples (the common dt cancels).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FeedbackShares {
    /// sum |u| / (sum |u| + sum |l|): the study's definition since issue 12.
    pub absolute: f64,
    /// sum |u| / sum |tau|: the feedback against the torque applied.
    pub of_torque: f64,
    /// sum_i RMS(u_i) / sum_i RMS(tau_i): amplitude against amplitude.
    pub rms: f64,
    /// sum |u_i thetadot_i| / (sum |u_i thetadot_i| + sum |l_i thetadot_i|):
    /// weighted by the power each part delivers.
    pub power: f64,
    /// [`FeedbackShares::absolute`] joint by joint.
    pub per_joint: Vec<f64>,
}

/// One cycle's phenomenon measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleLearning {
    /// The end of the cycle (s).
    pub t_end: f64,
    /// The largest distance of the fingertip from the target's vertical
    /// line, over the target's peak-to-peak excursion.
    pub path_curvature: f64,
    /// The fingertip's horizontal peak-to-peak over the excursion.
    pub horizontal_excursion: f64,
    /// The feedback's share of the torque.
    pub shares: FeedbackShares,
    /// The learned torque's variation within the cycle: sum_i p2p(l_i) over
    /// sum_i p2p(u_i). Near 0 when it is a static bias.
    pub learned_dynamic: f64,
    /// The learned torque's cycle mean: sum_i |mean(l_i)| over
    /// sum_i p2p(u_i).
    pub learned_static: f64,
    /// The learned torque's cycle mean per joint (N m).
    pub learned_mean_nm: Vec<f64>,
    /// The energy the cycle-mean torque alone would deliver on the same
    /// motion, sum |mean(tau_i) thetadot_i| over sum |tau_i thetadot_i|:
    /// how much of E is the static torque that holds the arm against
    /// gravity.
    pub static_energy_fraction: f64,
    /// The power the learned torque's cycle mean delivers on the cycle's
    /// motion, sum |mean(l_i) thetadot_i|, over sum |tau_i thetadot_i|.
    pub learned_static_power: f64,
    /// The same for its variation within the cycle, l_i - mean(l_i).
    pub learned_dynamic_power: f64,
    /// The mean posture over the cycle (rad).
    pub mean_posture_rad: Vec<f64>,
}

/// A ratio that is `empty` when the denominator is zero.
fn share(num: f64, den: f64, empty: f64) -> f64 {
    if den > 0.0 {
        num / den
    } else {
        empty
    }
}

/// The measures of each complete cycle of `s` (a run of `config`, cycles of
/// `window_steps` samples); empty when the arm's joint count is not the
/// series'.
pub fn per_cycle(s: &Series, config: &Config, window_steps: usize) -> Vec<CycleLearning> {
    let Some(mut meter) = CycleMeter::new(s.joints(), config) else {
        return Vec::new();
    };
    let dt = s.dt();
    windows(s.len(), window_steps)
        .into_iter()
        .map(|rows| meter.cycle(s, rows, dt))
        .collect()
}

/// The measures of the first and of the last complete cycle of a run of
/// `config` kept at its ends (the same cycle twice when there is one), each
/// the bits [`per_cycle`] gives it of the whole series: all that a search's
/// score reads ([`crate::study::evaluation::Detail`]), without the cycles
/// between. `(None, None)` where [`per_cycle`] is empty.
///
/// A cycle's rows begin at a control instant (validation asks that the
/// control period divide the task period, and a cycle is then a whole
/// number of periods of `held` rows each), so that eq. (1)'s feedback,
/// rebuilt at each instant and held, is rebuilt at the same rows in the
/// cycle's rows alone as in the whole series.
///
/// # Panics
///
/// If a cycle is not a whole number of control periods (the rows of a
/// period would be split between cycles).
pub fn first_and_last(
    ends: &SeriesEnds,
    config: &Config,
) -> (Option<CycleLearning>, Option<CycleLearning>) {
    let meter = CycleMeter::new(ends.joints(), config);
    match (meter, ends.first_cycle(), ends.last_cycle()) {
        (Some(mut meter), Some(first), Some(last)) => {
            assert_eq!(
                ends.window_steps() % meter.held,
                0,
                "a cycle of {} rows is not a whole number of periods of {}",
                ends.window_steps(),
                meter.held
            );
            let dt = ends.dt();
            let head = meter.cycle(first, 0..first.len(), dt);
            let tail = if ends.cycles() == 1 {
                head.clone()
            } else {
                meter.cycle(last, 0..last.len(), dt)
            };
            (Some(head), Some(tail))
        }
        _ => (None, None),
    }
}

/// What measures a cycle of a run: the arm's kinematics and gains, and the
/// buffers of eq. (1)'s rebuilt feedback. Each cycle is measured from its
/// own rows alone (the feedback is rebuilt at its first row), so a cycle's
/// measures do not depend on which cycles were measured before, nor on the
/// rows kept beside them.
struct CycleMeter {
    kin: Kinematics,
    gains: crate::sim::control::Gains,
    excursion: f64,
    line_x: f64,
    held: usize,
    pose: Pose,
    theta: Vec<f64>,
    jt: Vec<f64>,
    u_held: Vec<f64>,
}

impl CycleMeter {
    /// The meter of a run of `config` recorded with `joints` joints; `None`
    /// when the arm's joint count is not that.
    fn new(joints: usize, config: &Config) -> Option<CycleMeter> {
        let n = joints;
        let lengths: Vec<f64> = config.arm.segments.iter().map(|g| g.length).collect();
        if lengths.len() != n || n == 0 {
            return None;
        }
        let kin = Kinematics::new(&lengths);
        // The controller computes u at each control instant and holds it
        // over the period; a series sampled at every physics step has
        // `held` rows a period, the first of them (row 0, then every
        // `held`-th) the instant. u is rebuilt there and held, so that PD's
        // share is 1 whatever the sampling.
        let held = match config.sim.sampling {
            crate::sim::driver::Sampling::Physics => config.sim.substeps.max(1) as usize,
            crate::sim::driver::Sampling::Control => 1,
        };
        Some(CycleMeter {
            pose: kin.new_pose(),
            kin,
            gains: config.gains(),
            excursion: 2.0 * config.target.amplitude,
            line_x: config.target.center[0],
            held,
            theta: vec![0.0; n],
            jt: vec![0.0; n],
            u_held: vec![0.0; n],
        })
    }

    /// The measures of the cycle of rows `rows` of `s`, sampled every `dt`
    /// seconds.
    fn cycle(&mut self, s: &Series, rows: std::ops::Range<usize>, dt: f64) -> CycleLearning {
        let u = self.feedback(s, rows.clone());
        self.measures(s, rows, u, dt)
    }

    /// eq. (1)'s feedback u over the cycle of rows `rows`, per joint.
    fn feedback(&mut self, s: &Series, rows: std::ops::Range<usize>) -> (Vec<Vec<f64>>, f64, f64) {
        let (g, n, held) = (&self.gains, self.theta.len(), self.held);
        let (theta, jt, u_held) = (&mut self.theta, &mut self.jt, &mut self.u_held);
        // Per joint: u over the cycle; and the first definition's two sums
        // in the order feedback_share has always added them (sample by
        // sample, joint by joint), so that its value is the same bits.
        let mut u = vec![Vec::with_capacity(rows.len()); n];
        let (mut fb, mut learned) = (0.0, 0.0);
        for k in rows.clone() {
            let instant = k - k % held;
            if k == instant || k == rows.start {
                for i in 0..n {
                    theta[i] = s.theta[i][instant];
                }
                self.kin.set_pose(theta, &mut self.pose);
                let force = [
                    -g.k * (s.x[instant] - s.target_x[instant]),
                    -g.k * (s.y[instant] - s.target_y[instant]),
                ];
                self.kin.jacobian_transpose_at(&self.pose, force, jt);
                for i in 0..n {
                    u_held[i] =
                        jt[i] - g.a[i] * (theta[i] - g.neutral[i]) - g.b[i] * s.omega[i][instant];
                }
            }
            for i in 0..n {
                let ui = u_held[i];
                fb += ui.abs();
                learned += (s.tau[i][k] - ui).abs();
                u[i].push(ui);
            }
        }
        (u, fb, learned)
    }

    /// The cycle's measures from its rows `rows` and its feedback (u per
    /// joint, and the sums of |u| and |tau - u|).
    fn measures(
        &self,
        s: &Series,
        rows: std::ops::Range<usize>,
        (u, fb, learned): (Vec<Vec<f64>>, f64, f64),
        dt: f64,
    ) -> CycleLearning {
        let n = self.theta.len();
        let (excursion, line_x) = (self.excursion, self.line_x);
        let len = rows.len() as f64;
        let mut abs_tau = 0.0;
        let (mut rms_u, mut rms_tau) = (0.0, 0.0);
        let (mut pow_u, mut pow_l, mut pow_tau, mut pow_mean) = (0.0, 0.0, 0.0, 0.0);
        let (mut p2p_u, mut p2p_l, mut mean_l_abs) = (0.0, 0.0, 0.0);
        let (mut pow_l_static, mut pow_l_dynamic) = (0.0, 0.0);
        let mut per_joint = Vec::with_capacity(n);
        let mut learned_mean_nm = Vec::with_capacity(n);
        let mut mean_posture_rad = Vec::with_capacity(n);
        for i in 0..n {
            let tau = &s.tau[i][rows.clone()];
            let omega = &s.omega[i][rows.clone()];
            let l: Vec<f64> = tau.iter().zip(&u[i]).map(|(t, u)| t - u).collect();
            let (au, al) = (
                u[i].iter().map(|v| v.abs()).sum::<f64>(),
                l.iter().map(|v| v.abs()).sum::<f64>(),
            );
            per_joint.push(share(au, au + al, 1.0));
            abs_tau += tau.iter().map(|v| v.abs()).sum::<f64>();
            rms_u += (u[i].iter().map(|v| v * v).sum::<f64>() / len).sqrt();
            rms_tau += (tau.iter().map(|v| v * v).sum::<f64>() / len).sqrt();
            let mean_tau = tau.iter().sum::<f64>() / len;
            for k in 0..tau.len() {
                pow_u += (u[i][k] * omega[k]).abs();
                pow_l += (l[k] * omega[k]).abs();
                pow_tau += (tau[k] * omega[k]).abs();
                pow_mean += (mean_tau * omega[k]).abs();
            }
            p2p_u += Extent::of(&u[i]).span();
            p2p_l += Extent::of(&l).span();
            let mean_l = l.iter().sum::<f64>() / len;
            mean_l_abs += mean_l.abs();
            for (lk, wk) in l.iter().zip(omega) {
                pow_l_static += (mean_l * wk).abs();
                pow_l_dynamic += ((lk - mean_l) * wk).abs();
            }
            learned_mean_nm.push(mean_l);
            mean_posture_rad.push(s.theta[i][rows.clone()].iter().sum::<f64>() / len);
        }
        let xs = &s.x[rows.clone()];
        CycleLearning {
            t_end: s.t[rows.start] + rows.len() as f64 * dt,
            path_curvature: xs.iter().map(|x| (x - line_x).abs()).fold(0.0, f64::max) / excursion,
            horizontal_excursion: Extent::of(xs).span() / excursion,
            shares: FeedbackShares {
                absolute: share(fb, fb + learned, 1.0),
                of_torque: share(fb, abs_tau, 1.0),
                rms: share(rms_u, rms_tau, 1.0),
                power: share(pow_u, pow_u + pow_l, 1.0),
                per_joint,
            },
            learned_dynamic: share(p2p_l, p2p_u, 0.0),
            learned_static: share(mean_l_abs, p2p_u, 0.0),
            learned_mean_nm,
            static_energy_fraction: share(pow_mean, pow_tau, 0.0),
            learned_static_power: share(pow_l_static, pow_tau, 0.0),
            learned_dynamic_power: share(pow_l_dynamic, pow_tau, 0.0),
            mean_posture_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::driver::Sample;

    /// A one-joint series at rest on the neutral posture (u = -k J^T (x - r)
    /// = 0 with the hand on the target, A's term 0, B's term 0) with
    /// `tau(t)` applied: every torque is learned.
    fn series(tau: impl Fn(f64) -> f64, omega: impl Fn(f64) -> f64) -> (Series, Config) {
        let mut config = Config::paper();
        config.arm.segments.truncate(1);
        config.arm.initial_angles_deg = vec![0.0];
        config.controller.a = vec![1.0];
        config.controller.b = vec![0.0];
        config.controller.c = vec![1.0];
        let l = config.arm.segments[0].length;
        let mut s = Series::with_capacity(1, 100);
        for k in 0..100 {
            let t = k as f64 * 0.01;
            s.push(&Sample {
                step: k,
                t,
                fingertip: [0.0, -l],
                target: [0.0, -l],
                theta: &[0.0],
                omega: &[omega(t)],
                tau: &[tau(t)],
            });
        }
        (s, config)
    }

    #[test]
    fn a_static_bias_against_a_dynamic_term() {
        let (s, config) = series(|_| 2.0, |_| 1.0);
        let c = per_cycle(&s, &config, 100);
        assert_eq!(c.len(), 1);
        // u is zero: nothing for the feedback, everything learned, constant.
        assert_eq!(c[0].shares.absolute, 0.0);
        assert_eq!(c[0].learned_mean_nm, vec![2.0]);
        assert_eq!(c[0].static_energy_fraction, 1.0);
        // u's peak-to-peak is 0, so the ratios to it are declared 0.
        assert_eq!(c[0].learned_dynamic, 0.0);
        let (s, config) = series(|t| (std::f64::consts::TAU * t).sin(), |_| 1.0);
        let c = per_cycle(&s, &config, 100);
        assert!(c[0].learned_mean_nm[0].abs() < 1e-12);
        // A zero-mean torque: the cycle mean delivers no energy.
        assert!(c[0].static_energy_fraction < 1e-12);
    }

    #[test]
    fn the_share_definitions_on_a_known_split() {
        // B = 1 with omega = 1: u = -1 everywhere; tau = -1 + l with l = 3
        // (static) or 3 sin (dynamic).
        for dynamic in [false, true] {
            let l = move |t: f64| {
                if dynamic {
                    3.0 * (std::f64::consts::TAU * t).sin()
                } else {
                    3.0
                }
            };
            let (s, mut config) = series(move |t| -1.0 + l(t), |_| 1.0);
            config.controller.b = vec![1.0];
            let c = &per_cycle(&s, &config, 100)[0];
            let (au, al): (f64, f64) = (100.0, (0..100).map(|k| l(k as f64 * 0.01).abs()).sum());
            assert!((c.shares.absolute - au / (au + al)).abs() < 1e-12);
            assert!((c.shares.power - au / (au + al)).abs() < 1e-12, "omega = 1");
            assert_eq!(c.shares.per_joint, vec![c.shares.absolute]);
            // u is constant: its peak-to-peak is 0 and the ratios read 0.
            assert_eq!(c.learned_dynamic, 0.0);
            if dynamic {
                assert!(c.learned_mean_nm[0].abs() < 1e-9);
                assert!(c.shares.rms < 1.0 && c.shares.of_torque < 1.0);
            } else {
                assert!((c.learned_mean_nm[0] - 3.0).abs() < 1e-12);
                // |u| / |tau| = 1 / 2 with tau = 2.
                assert!((c.shares.of_torque - 0.5).abs() < 1e-12);
                assert!((c.shares.rms - 0.5).abs() < 1e-12);
            }
        }
    }
}
