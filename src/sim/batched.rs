//! The batched rigid engine: up to four runs of 3-segment arms advanced
//! together on the closed-form dynamics, one per lane of [`F64x4`], each
//! with its own arm, gravity, gains, integral mode, target, load and
//! lesion, under one time grid. The driver's loop, the controller (eq. 1)
//! and the per-cycle metrics run in the lanes too, each operation the one
//! the scalar code performs ([`super::driver::run_with`] over a
//! [`super::engine::RigidArm`], a [`super::control::TacitController`] and a
//! [`MetricsRecorder`]), in the same order, with the same sine and cosine
//! ([`super::trig`]): a lane's cycles, its abandonment and its error are the
//! bits of the same run alone.
//!
//! A lane's life is its own: one that diverges, whose engine fails, or that
//! its metrics abandon at their limits stops there with what the run alone
//! would report, while the others go on; it then idles at its initial state
//! until the batch ends.

use super::control::{Gains, IntegralMode, Lesion};
use super::driver::{
    first_out_of_range, DriverError, Sample, Sampling, Timing, MAX_JOINT_RATE, MAX_TORQUE,
};
use super::engine::planar3::{Planar3, Trig3};
use super::engine::EngineError;
use super::lanes::{lane, lanes, F64x4, Real, LANES};
use super::metrics::{Abandoned, CycleLimits, CycleMetrics, Extent, MetricsRecorder, Window};
use super::model::Arm;
use super::target::{Target, VerticalSine};

/// One lane's run: what [`crate::experiment::run`] builds from a
/// configuration for the rigid engine.
#[derive(Debug, Clone)]
pub struct LaneRun {
    /// The arm (3 segments), starting at rest in its initial posture.
    pub arm: Arm,
    /// Gravity (m/s^2, world x-y).
    pub gravity: [f64; 2],
    /// The gains of eq. (1).
    pub gains: Gains,
    /// The integral term: `None` for PD.
    pub integral: Option<IntegralMode>,
    /// The task.
    pub target: VerticalSine,
    /// A load taken at a control step: the arm from then on.
    pub load: Option<(usize, Arm)>,
    /// A lesion of the integral at a control step.
    pub lesion: Option<(usize, Lesion)>,
}

impl LaneRun {
    /// Whether this run can go in a lane: a 3-segment arm whose closed-form
    /// dynamics can be built (finite gravity), before and after its load.
    pub fn batchable(&self) -> bool {
        let closed = |arm: &Arm| matches!(Planar3::new(arm, self.gravity), Ok(Some(_)));
        closed(&self.arm)
            && self.load.as_ref().map_or(true, |(_, a)| closed(a))
            && [
                &self.gains.a,
                &self.gains.b,
                &self.gains.c,
                &self.gains.neutral,
            ]
            .iter()
            .all(|v| v.len() == 3)
    }
}

/// What a lane's run gives: its complete cycles and, if its metrics stopped
/// it, why; or the error that stopped it.
pub type LaneOutcome = Result<(Vec<CycleMetrics>, Option<Abandoned>), DriverError>;

/// Why a batch could not be run at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// No run, or more than [`LANES`].
    #[error("a batch holds 1 to {LANES} runs, not {0}")]
    Size(usize),
    /// A run that is not [`LaneRun::batchable`].
    #[error("run {0} of the batch cannot go in a lane (it needs a 3-segment arm)")]
    NotBatchable(usize),
    /// A time grid the lanes do not follow: the observer samples the
    /// control grid only.
    #[error("the batched engine samples the control grid only (sim.sampling = \"control\")")]
    Sampling,
}

/// Receives every sample of every lane's run, in order, as the driver's
/// observer beside the metrics would (the samples of a lane its metrics
/// abandon at that step, or that diverged, are not seen).
pub trait LaneObserver {
    /// Whether samples are wanted at all (otherwise they are not made).
    const ACTIVE: bool = true;
    /// The sample of the run in lane `lane`.
    fn observe(&mut self, lane: usize, sample: &Sample<'_>);
}

/// No observer.
impl LaneObserver for () {
    const ACTIVE: bool = false;
    fn observe(&mut self, _: usize, _: &Sample<'_>) {}
}

/// Four values as lanes from a function of the lane's run.
fn per_lane(runs: &[LaneRun; LANES], f: impl Fn(&LaneRun) -> f64) -> F64x4 {
    lanes(std::array::from_fn(|i| f(&runs[i])))
}

/// Per joint, four values as lanes.
fn per_joint(runs: &[LaneRun; LANES], f: impl Fn(&LaneRun, usize) -> f64) -> [F64x4; 3] {
    std::array::from_fn(|j| lanes(std::array::from_fn(|i| f(&runs[i], j))))
}

/// All ones where `m` holds (a lane mask for [`Real::select`]).
fn mask(m: [bool; LANES]) -> F64x4 {
    lanes(m.map(|b| if b { f64::from_bits(u64::MAX) } else { 0.0 }))
}

/// The open window's sums, in lanes (see [`Window`]).
#[derive(Clone, Copy)]
struct LaneWindow {
    work_abs: F64x4,
    work_pos: F64x4,
    err2: F64x4,
    y_lo: F64x4,
    y_hi: F64x4,
    tau1_lo: F64x4,
    tau1_hi: F64x4,
    angle: F64x4,
}

impl LaneWindow {
    fn new() -> LaneWindow {
        let (lo, hi) = (F64x4::splat(f64::INFINITY), F64x4::splat(f64::NEG_INFINITY));
        LaneWindow {
            work_abs: F64x4::splat(0.0),
            work_pos: F64x4::splat(0.0),
            err2: F64x4::splat(0.0),
            y_lo: lo,
            y_hi: hi,
            tau1_lo: lo,
            tau1_hi: hi,
            angle: F64x4::splat(0.0),
        }
    }

    fn lane(&self, i: usize, count: usize) -> Window {
        Window {
            count,
            work_abs: lane(self.work_abs, i),
            work_pos: lane(self.work_pos, i),
            err2: lane(self.err2, i),
            y: Extent {
                lo: lane(self.y_lo, i),
                hi: lane(self.y_hi, i),
            },
            tau1: Extent {
                lo: lane(self.tau1_lo, i),
                hi: lane(self.tau1_hi, i),
            },
            angle: lane(self.angle, i),
        }
    }
}

/// Runs `runs` (1 to [`LANES`]) together over `timing`, each measured over
/// windows of `window_steps` control steps (stopping at `limits` as
/// [`MetricsRecorder::with_limits`] does): one outcome per run, in order.
///
/// # Errors
///
/// A [`BatchError`] when the runs cannot be batched; then none ran.
pub fn run(
    runs: &[LaneRun],
    timing: &Timing,
    window_steps: usize,
    limits: Option<CycleLimits>,
) -> Result<Vec<LaneOutcome>, BatchError> {
    run_observed(runs, timing, window_steps, limits, &mut ())
}

/// [`run`] with every lane's samples handed to `observer`.
///
/// # Errors
///
/// As [`run`].
pub fn run_observed<O: LaneObserver>(
    runs: &[LaneRun],
    timing: &Timing,
    window_steps: usize,
    limits: Option<CycleLimits>,
    observer: &mut O,
) -> Result<Vec<LaneOutcome>, BatchError> {
    if runs.is_empty() || runs.len() > LANES {
        return Err(BatchError::Size(runs.len()));
    }
    if let Some(i) = runs.iter().position(|r| !r.batchable()) {
        return Err(BatchError::NotBatchable(i));
    }
    if timing.sampling == Sampling::Physics && timing.substeps > 1 {
        return Err(BatchError::Sampling);
    }
    // Empty lanes run a copy of the first run, whose outcome is dropped.
    let used = runs.len();
    let runs: [LaneRun; LANES] = std::array::from_fn(|i| runs[i.min(used - 1)].clone());
    let mut outcomes: Vec<Option<LaneOutcome>> = (0..LANES).map(|_| None).collect();
    let mut recorders: Vec<MetricsRecorder> = (0..LANES)
        .map(|_| {
            let m = MetricsRecorder::with_capacity(
                window_steps,
                timing.sample_period(),
                timing.samples() / window_steps + 1,
            );
            match limits {
                Some(l) => m.with_limits(l),
                None => m,
            }
        })
        .collect();
    let chain = |arm: &Arm, g: [f64; 2]| {
        Planar3::new(arm, g)
            .ok()
            .flatten()
            .expect("checked batchable")
    };
    let mut chains: [Planar3; LANES] =
        std::array::from_fn(|i| chain(&runs[i].arm, runs[i].gravity));
    let mut model = Planar3::lanes(std::array::from_fn(|i| &chains[i]));
    let initial = per_joint(&runs, |r, j| r.arm.initial_angles()[j]);
    let (mut q, mut qd) = (initial, [F64x4::splat(0.0); 3]);
    let mut trig = Trig3::lanes(&q);

    // The controller's constants: -k, the lengths and -l, -A, B, C, theta_n.
    let neg_k = per_lane(&runs, |r| -r.gains.k);
    let len = per_joint(&runs, |r, j| r.arm.lengths()[j]);
    let neg_len = len.map(Real::neg);
    let neg_a = per_joint(&runs, |r, j| -r.gains.a[j]);
    let gain_b = per_joint(&runs, |r, j| r.gains.b[j]);
    let gain_c = per_joint(&runs, |r, j| r.gains.c[j]);
    let neutral = per_joint(&runs, |r, j| r.gains.neutral[j]);
    let pd = mask(std::array::from_fn(|i| runs[i].integral.is_none()));
    let output = mask(std::array::from_fn(|i| {
        runs[i].integral == Some(IntegralMode::Output)
    }));
    let mut learning = [true; LANES];
    let mut accumulated = [F64x4::splat(0.0); 3];
    let shared_target = runs.iter().all(|r| r.target == runs[0].target);

    let live = |outcomes: &[Option<LaneOutcome>]| -> [bool; LANES] {
        std::array::from_fn(|i| i < used && outcomes[i].is_none())
    };
    let mut window = LaneWindow::new();
    let mut count = 0;
    let with_angle = limits.is_some();
    let (dt, h, steps) = (timing.control_period, timing.physics_step(), timing.steps());
    let (vdt, vh) = (F64x4::splat(dt), F64x4::splat(h));
    for k in 0..=steps {
        let alive = live(&outcomes);
        if !alive.iter().any(|a| *a) {
            break;
        }
        let t = timing.time(k);
        if k < steps {
            for i in (0..LANES).filter(|&i| alive[i]) {
                if let Some((at, arm)) = &runs[i].load {
                    if *at == k {
                        chains[i] = chain(arm, runs[i].gravity);
                        model = Planar3::lanes(std::array::from_fn(|i| &chains[i]));
                    }
                }
                if let Some((at, lesion)) = runs[i].lesion {
                    if at == k {
                        match lesion {
                            Lesion::None => {}
                            Lesion::Hold => learning[i] = false,
                            Lesion::Reset => {
                                for a in accumulated.iter_mut() {
                                    a.as_array_mut()[i] = 0.0;
                                }
                            }
                        }
                    }
                }
            }
        }
        // The state's check (the driver's read_state), lane by lane where
        // the lanes' test fails.
        let fmax = F64x4::splat(f64::MAX);
        let rate = F64x4::splat(MAX_JOINT_RATE);
        let mut ok = F64x4::splat(f64::from_bits(u64::MAX));
        for j in 0..3 {
            ok = F64x4::and(ok, F64x4::and(q[j].abs().le(fmax), qd[j].abs().le(rate)));
        }
        if !ok.all() {
            for i in (0..LANES).filter(|&i| lane(ok, i) == 0.0) {
                if alive[i] {
                    let (theta, omega) = (q.map(|x| lane(x, i)), qd.map(|x| lane(x, i)));
                    let what = first_out_of_range("theta", &theta, f64::MAX)
                        .or_else(|| first_out_of_range("omega", &omega, MAX_JOINT_RATE))
                        .expect("a lane out of range");
                    outcomes[i] = Some(Err(DriverError::Diverged { step: k, t, what }));
                }
                rest(i, &mut q, &mut qd, &mut accumulated, &initial);
            }
            trig = Trig3::lanes(&q);
        }
        if k == steps {
            break;
        }
        let alive = live(&outcomes);

        // The posture and the fingertip (Kinematics::set_pose_from_directions).
        let (c, s) = (trig.cphi, trig.sphi);
        let mut tip = [F64x4::splat(0.0); 2];
        for j in 0..3 {
            tip[0] += len[j] * s[j];
            tip[1] += neg_len[j] * c[j];
        }
        let target = if shared_target {
            let p = runs[0].target.position(t);
            [F64x4::splat(p[0]), F64x4::splat(p[1])]
        } else {
            let p: [[f64; 2]; LANES] = std::array::from_fn(|i| runs[i].target.position(t));
            [lanes(p.map(|p| p[0])), lanes(p.map(|p| p[1]))]
        };

        // The controller (TacitController::torque).
        let dx = [tip[0] - target[0], tip[1] - target[1]];
        let force = [neg_k * dx[0], neg_k * dx[1]];
        let mut u: [F64x4; 3] =
            std::array::from_fn(|j| len[j] * (c[j] * force[0] + s[j] * force[1]));
        u[1] += u[2];
        u[0] += u[1];
        for j in 0..3 {
            u[j] += neg_a[j] * (q[j] - neutral[j]) - gain_b[j] * qd[j];
        }
        let learn = F64x4::and(mask(learning), !pd);
        let mut tau = [F64x4::splat(0.0); 3];
        for j in 0..3 {
            tau[j] = F64x4::select(pd, u[j], u[j] + gain_c[j] * accumulated[j]);
            let grown = accumulated[j] + F64x4::select(output, tau[j], u[j]) * vdt;
            accumulated[j] = F64x4::select(learn, grown, accumulated[j]);
        }
        let limit = F64x4::splat(MAX_TORQUE);
        let tau_ok = tau
            .iter()
            .fold(F64x4::splat(f64::from_bits(u64::MAX)), |m, x| {
                F64x4::and(m, x.abs().le(limit))
            });
        if !tau_ok.all() {
            for i in (0..LANES).filter(|&i| lane(tau_ok, i) == 0.0) {
                if alive[i] {
                    let what = first_out_of_range("tau", &tau.map(|x| lane(x, i)), MAX_TORQUE)
                        .expect("a lane out of range");
                    outcomes[i] = Some(Err(DriverError::Diverged { step: k, t, what }));
                }
                rest(i, &mut q, &mut qd, &mut accumulated, &initial);
                for x in tau.iter_mut() {
                    x.as_array_mut()[i] = 0.0;
                }
            }
        }

        // The metrics (MetricsRecorder::observe).
        for j in 0..3 {
            let p = tau[j] * qd[j];
            window.work_abs += p.abs() * vdt;
            window.work_pos += p.max(F64x4::splat(0.0)) * vdt;
        }
        let (ex, ey) = (tip[0] - target[0], tip[1] - target[1]);
        window.err2 += ex * ex + ey * ey;
        window.y_lo = window.y_lo.min(tip[1]);
        window.y_hi = window.y_hi.max(tip[1]);
        window.tau1_lo = window.tau1_lo.min(tau[0]);
        window.tau1_hi = window.tau1_hi.max(tau[0]);
        if with_angle {
            for x in &q {
                let a = x.abs();
                window.angle = F64x4::select(a.gt(window.angle), a, window.angle);
            }
        }
        count += 1;
        if count == window_steps {
            let alive = live(&outcomes);
            for i in (0..LANES).filter(|&i| alive[i]) {
                debug_assert_eq!(recorders[i].has_limits(), with_angle);
                if recorders[i].push_window(window.lane(i, count)).is_err() {
                    let r = &recorders[i];
                    outcomes[i] = Some(Ok((r.cycles().to_vec(), r.abandoned().cloned())));
                    rest(i, &mut q, &mut qd, &mut accumulated, &initial);
                }
            }
            window = LaneWindow::new();
            count = 0;
        }
        if O::ACTIVE {
            let alive = live(&outcomes);
            for i in (0..LANES).filter(|&i| alive[i]) {
                let at = |v: &[F64x4; 3]| v.map(|x| lane(x, i));
                let (theta, omega, torque) = (at(&q), at(&qd), at(&tau));
                let sample = Sample {
                    step: k,
                    t,
                    fingertip: [lane(tip[0], i), lane(tip[1], i)],
                    target: [lane(target[0], i), lane(target[1], i)],
                    theta: &theta,
                    omega: &omega,
                    tau: &torque,
                };
                observer.observe(i, &sample);
            }
        }

        // The engine's sub-steps (RigidArm::step, semi-implicit Euler).
        for _ in 0..timing.substeps {
            let (qdd, ok) = model.joint_accelerations(&trig, &qd, &tau);
            if !ok.all() {
                let alive = live(&outcomes);
                for i in (0..LANES).filter(|&i| alive[i] && lane(ok, i) == 0.0) {
                    let source = EngineError::SingularMassMatrix {
                        q: q.map(|x| lane(x, i)).to_vec(),
                    };
                    outcomes[i] = Some(Err(DriverError::Engine { step: k, t, source }));
                }
            }
            for j in 0..3 {
                qd[j] += vh * qdd[j];
                q[j] += vh * qd[j];
            }
            for i in (0..LANES).filter(|&i| lane(ok, i) == 0.0) {
                rest(i, &mut q, &mut qd, &mut accumulated, &initial);
            }
            trig = Trig3::lanes(&q);
        }
    }
    Ok(outcomes
        .into_iter()
        .zip(recorders)
        .take(used)
        .map(|(o, r)| o.unwrap_or_else(|| Ok((r.into_cycles(), None))))
        .collect())
}

/// Sets lane `i` of a stopped run back to its initial state, so that it
/// computes harmless values (no NaN, no slow path) until the batch ends.
fn rest(
    i: usize,
    q: &mut [F64x4; 3],
    qd: &mut [F64x4; 3],
    accumulated: &mut [F64x4; 3],
    initial: &[F64x4; 3],
) {
    for j in 0..3 {
        q[j].as_array_mut()[i] = lane(initial[j], i);
        qd[j].as_array_mut()[i] = 0.0;
        accumulated[j].as_array_mut()[i] = 0.0;
    }
}
