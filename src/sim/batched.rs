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
use super::metrics::{Abandoned, CycleLimits, CycleMetrics, MetricsRecorder};
use super::model::Arm;
use super::target::{Target, VerticalSine};

mod state;
use state::{chain, mask, set, Lanes, POLL_STEPS};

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
    /// No run at all.
    #[error("a batch holds at least one run, not {0}")]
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

/// Runs `runs` (one or more) over `timing`, four at a time in the lanes, a
/// lane that ends taking the next run at once, each measured over windows
/// of `window_steps` control steps (stopping at `limits` as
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

/// [`run`] with every run's samples handed to `observer` (by the run's
/// index in `runs`).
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
    if runs.is_empty() {
        return Err(BatchError::Size(0));
    }
    if let Some(i) = runs.iter().position(|r| !r.batchable()) {
        return Err(BatchError::NotBatchable(i));
    }
    let mut stream = SliceStream {
        runs,
        next: 0,
        outcomes: (0..runs.len()).map(|_| None).collect(),
        observer,
    };
    run_stream(&mut stream, timing, window_steps, limits)?;
    Ok(stream
        .outcomes
        .into_iter()
        .map(|o| o.expect("every run of the slice ran"))
        .collect())
}

/// Where the lanes' runs come from and their samples and outcomes go
/// ([`run_stream`]): runs are asked for whenever a lane is free, so that a
/// caller can hand in runs as they become known.
pub trait LaneStream {
    /// Whether samples are wanted at all (otherwise they are not made).
    const OBSERVES: bool = false;
    /// The next run and the caller's id for it, if one is ready now (it
    /// must be [`LaneRun::batchable`]); `None` leaves the lane free for
    /// now, and the stream is asked again some steps later.
    fn next_run(&mut self) -> Option<(usize, LaneRun)>;
    /// A sample of run `id`, in order (only with [`LaneStream::OBSERVES`]).
    fn observe(&mut self, _id: usize, _sample: &Sample<'_>) {}
    /// Run `id` has ended, with `outcome`.
    fn finish(&mut self, id: usize, outcome: LaneOutcome);
}

/// A slice of runs as a stream, their outcomes collected by index.
struct SliceStream<'a, O> {
    runs: &'a [LaneRun],
    next: usize,
    outcomes: Vec<Option<LaneOutcome>>,
    observer: &'a mut O,
}

impl<O: LaneObserver> LaneStream for SliceStream<'_, O> {
    const OBSERVES: bool = O::ACTIVE;

    fn next_run(&mut self) -> Option<(usize, LaneRun)> {
        let run = self.runs.get(self.next)?.clone();
        self.next += 1;
        Some((self.next - 1, run))
    }

    fn observe(&mut self, id: usize, sample: &Sample<'_>) {
        self.observer.observe(id, sample);
    }

    fn finish(&mut self, id: usize, outcome: LaneOutcome) {
        self.outcomes[id] = Some(outcome);
    }
}

/// Runs the runs of `stream` over `timing`, in the lanes four at a time,
/// each measured over windows of `window_steps` control steps (stopping at
/// `limits` as [`MetricsRecorder::with_limits`] does), until every lane is
/// free and the stream has nothing more. Each run's samples and outcome are
/// the bits of the same run alone, whatever it shared the lanes with and
/// whenever it started.
///
/// # Errors
///
/// [`BatchError::Sampling`] for a time grid the lanes do not follow; then
/// nothing ran.
///
/// # Panics
///
/// If the stream hands in a run that is not [`LaneRun::batchable`].
pub fn run_stream<S: LaneStream>(
    stream: &mut S,
    timing: &Timing,
    window_steps: usize,
    limits: Option<CycleLimits>,
) -> Result<(), BatchError> {
    if timing.sampling == Sampling::Physics && timing.substeps > 1 {
        return Err(BatchError::Sampling);
    }
    let recorder = || {
        let m = MetricsRecorder::with_capacity(
            window_steps,
            timing.sample_period(),
            timing.samples() / window_steps + 1,
        );
        match limits {
            Some(l) => m.with_limits(l),
            None => m,
        }
    };
    let Some(first) = stream.next_run() else {
        return Ok(());
    };
    let mut st = Lanes::new(&first.1);
    st.load(0, first, recorder(), timing);
    let mut trig = Trig3::lanes(&st.q);
    let with_angle = limits.is_some();
    let (h, steps) = (timing.physics_step(), timing.steps());
    let (vdt, vh) = (F64x4::splat(timing.control_period), F64x4::splat(h));
    let fmax = F64x4::splat(f64::MAX);
    let rate = F64x4::splat(MAX_JOINT_RATE);
    let limit = F64x4::splat(MAX_TORQUE);
    let all_ones = F64x4::splat(f64::from_bits(u64::MAX));
    let mut tick: usize = 0;
    loop {
        // Free lanes take the stream's next runs: at once when every lane
        // is free, otherwise every POLL_STEPS steps.
        let free = st.live().iter().filter(|l| !**l).count();
        if free > 0 && (free == LANES || tick % POLL_STEPS == 0) {
            let mut loaded = false;
            for i in 0..LANES {
                if st.slots[i].is_none() {
                    let Some(next) = stream.next_run() else { break };
                    st.load(i, next, recorder(), timing);
                    loaded = true;
                }
            }
            if loaded {
                st.model = Planar3::lanes(std::array::from_fn(|i| &st.chains[i]));
                trig = Trig3::lanes(&st.q);
            }
        }
        if st.live().iter().all(|l| !*l) {
            return Ok(());
        }
        tick = tick.wrapping_add(1);

        // Each run's load and lesion at its step.
        let mut reloaded = false;
        for i in 0..LANES {
            let Some(slot) = st.slots[i].as_mut() else {
                continue;
            };
            let k = slot.k;
            if k >= steps {
                continue;
            }
            if let Some((at, arm)) = &slot.run.load {
                if *at == k {
                    st.chains[i] = chain(arm, slot.run.gravity);
                    reloaded = true;
                }
            }
            if let Some((at, lesion)) = slot.run.lesion {
                if at == k {
                    match lesion {
                        Lesion::None => {}
                        Lesion::Hold => slot.learning = false,
                        Lesion::Reset => {
                            for a in st.accumulated.iter_mut() {
                                set(a, i, 0.0);
                            }
                        }
                    }
                }
            }
        }
        if reloaded {
            st.model = Planar3::lanes(std::array::from_fn(|i| &st.chains[i]));
        }

        // The state's check (the driver's read_state), lane by lane where
        // the lanes' test fails.
        let (k, t) = st.steps_and_times(timing);
        let mut ok = all_ones;
        for j in 0..3 {
            ok = F64x4::and(
                ok,
                F64x4::and(st.q[j].abs().le(fmax), st.qd[j].abs().le(rate)),
            );
        }
        if !ok.all() {
            for i in (0..LANES).filter(|&i| lane(ok, i) == 0.0) {
                let (theta, omega) = (st.q.map(|x| lane(x, i)), st.qd.map(|x| lane(x, i)));
                st.end(i, stream, |_| {
                    let what = first_out_of_range("theta", &theta, f64::MAX)
                        .or_else(|| first_out_of_range("omega", &omega, MAX_JOINT_RATE))
                        .expect("a lane out of range");
                    Err(DriverError::Diverged {
                        step: k[i],
                        t: t[i],
                        what,
                    })
                });
            }
            trig = Trig3::lanes(&st.q);
        }
        // Runs at their last step end here.
        for i in 0..LANES {
            if st.slots[i].as_ref().is_some_and(|s| s.k == steps) {
                st.end(i, stream, |s| Ok((s.recorder.into_cycles(), None)));
            }
        }
        let alive = st.live();
        if !alive.iter().any(|a| *a) {
            continue;
        }

        // The posture and the fingertip (Kinematics::set_pose_from_directions).
        let (c, s) = (trig.cphi, trig.sphi);
        let mut tip = [F64x4::splat(0.0); 2];
        for j in 0..3 {
            tip[0] += st.len[j] * s[j];
            tip[1] += st.neg_len[j] * c[j];
        }
        let p: [[f64; 2]; LANES] = std::array::from_fn(|i| match &st.slots[i] {
            Some(slot) => match slot.table {
                Some(ti) => st.tables[ti].1[slot.k],
                None => slot.run.target.position(t[i]),
            },
            None => [0.0; 2],
        });
        let target = [lanes(p.map(|p| p[0])), lanes(p.map(|p| p[1]))];

        // The controller (TacitController::torque).
        let (q, qd) = (st.q, st.qd);
        let dx = [tip[0] - target[0], tip[1] - target[1]];
        let force = [st.neg_k * dx[0], st.neg_k * dx[1]];
        let mut u: [F64x4; 3] =
            std::array::from_fn(|j| st.len[j] * (c[j] * force[0] + s[j] * force[1]));
        u[1] += u[2];
        u[0] += u[1];
        for j in 0..3 {
            u[j] += st.neg_a[j] * (q[j] - st.neutral[j]) - st.gain_b[j] * qd[j];
        }
        let learning = mask(std::array::from_fn(|i| {
            st.slots[i].as_ref().is_some_and(|s| s.learning)
        }));
        let learn = F64x4::and(learning, !st.pd);
        let mut tau = [F64x4::splat(0.0); 3];
        for j in 0..3 {
            let acc = st.accumulated[j];
            tau[j] = F64x4::select(st.pd, u[j], u[j] + st.gain_c[j] * acc);
            let grown = acc + F64x4::select(st.output, tau[j], u[j]) * vdt;
            st.accumulated[j] = F64x4::select(learn, grown, acc);
        }
        let tau_ok = tau
            .iter()
            .fold(all_ones, |m, x| F64x4::and(m, x.abs().le(limit)));
        if !tau_ok.all() {
            for i in (0..LANES).filter(|&i| lane(tau_ok, i) == 0.0) {
                let torque = tau.map(|x| lane(x, i));
                st.end(i, stream, |_| {
                    let what = first_out_of_range("tau", &torque, MAX_TORQUE)
                        .expect("a lane out of range");
                    Err(DriverError::Diverged {
                        step: k[i],
                        t: t[i],
                        what,
                    })
                });
                for x in tau.iter_mut() {
                    set(x, i, 0.0);
                }
            }
        }

        // The metrics (MetricsRecorder::observe).
        let w = &mut st.window;
        for j in 0..3 {
            let p = tau[j] * qd[j];
            w.work_abs += p.abs() * vdt;
            w.work_pos += p.max(F64x4::splat(0.0)) * vdt;
        }
        let (ex, ey) = (tip[0] - target[0], tip[1] - target[1]);
        w.err2 += ex * ex + ey * ey;
        w.y_lo = w.y_lo.min(tip[1]);
        w.y_hi = w.y_hi.max(tip[1]);
        w.tau1_lo = w.tau1_lo.min(tau[0]);
        w.tau1_hi = w.tau1_hi.max(tau[0]);
        if with_angle {
            for x in &q {
                let a = x.abs();
                w.angle = F64x4::select(a.gt(w.angle), a, w.angle);
            }
        }
        for i in 0..LANES {
            let Some(slot) = st.slots[i].as_mut() else {
                continue;
            };
            slot.count += 1;
            if slot.count < window_steps {
                continue;
            }
            debug_assert_eq!(slot.recorder.has_limits(), with_angle);
            let closed = st.window.lane(i, slot.count);
            slot.count = 0;
            if slot.recorder.push_window(closed).is_err() {
                st.end(i, stream, |s| {
                    let r = &s.recorder;
                    Ok((r.cycles().to_vec(), r.abandoned().cloned()))
                });
            }
            st.reset_window(i);
        }
        if S::OBSERVES {
            for i in 0..LANES {
                let Some(slot) = &st.slots[i] else {
                    continue;
                };
                let at = |v: &[F64x4; 3]| v.map(|x| lane(x, i));
                let (theta, omega, torque) = (at(&q), at(&qd), at(&tau));
                let sample = Sample {
                    step: k[i],
                    t: t[i],
                    fingertip: [lane(tip[0], i), lane(tip[1], i)],
                    target: [lane(target[0], i), lane(target[1], i)],
                    theta: &theta,
                    omega: &omega,
                    tau: &torque,
                };
                stream.observe(slot.id, &sample);
            }
        }

        // The engine's sub-steps (RigidArm::step, semi-implicit Euler).
        for _ in 0..timing.substeps {
            let (qdd, ok) = st.model.joint_accelerations(&trig, &st.qd, &tau);
            let failed: Vec<usize> = (0..LANES).filter(|&i| lane(ok, i) == 0.0).collect();
            for &i in &failed {
                let angles = st.q.map(|x| lane(x, i)).to_vec();
                if let Some(slot) = st.slots[i].take() {
                    let source = EngineError::SingularMassMatrix { q: angles };
                    let (step, t) = (k[i], t[i]);
                    stream.finish(slot.id, Err(DriverError::Engine { step, t, source }));
                }
            }
            for j in 0..3 {
                st.qd[j] += vh * qdd[j];
                st.q[j] += vh * st.qd[j];
            }
            for &i in &failed {
                st.rest(i);
            }
            trig = Trig3::lanes(&st.q);
        }
        for slot in st.slots.iter_mut().flatten() {
            slot.k += 1;
        }
    }
}
