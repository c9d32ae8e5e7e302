//! The batched rigid engine: up to four runs of 3-segment arms advanced
//! together on the closed-form dynamics, one per lane of [`F64x4`](super::lanes::F64x4), each
//! with its own arm, gravity, gains, integral mode, target, load and
//! lesion, under one time grid. The driver's loop (`step.rs`), the
//! controller (eq. 1, `eq1.rs`: the one form a control law can take here,
//! [`Eq1Lane`]) and the per-cycle metrics run in the lanes too, each
//! operation the one the scalar code performs ([`super::driver::run_with`]
//! over a [`super::engine::RigidArm`], a [`super::control::TacitController`]
//! and a [`MetricsRecorder`](super::metrics::MetricsRecorder)), in the same order, with the same sine and
//! cosine ([`super::trig`]): a lane's cycles, its abandonment and its error
//! are the bits of the same run alone.
//!
//! A lane's life is its own: one that diverges, whose engine fails, or that
//! its metrics abandon at their limits stops there with what the run alone
//! would report, while the others go on; it then idles at its initial state
//! until the batch ends.

use super::control::{Gains, IntegralMode, Lesion};
use super::driver::{DriverError, Sample, Timing};
use super::engine::planar3::Planar3;

use super::metrics::{Abandoned, CycleLimits, CycleMetrics};
use super::model::Arm;
use super::target::VerticalSine;

pub mod driven;
mod eq1;
mod state;
mod step;

pub use driven::{DrivenLanes, DrivenObservation, DrivenRun};

/// A control law's form in the lanes: eq. (1) with its gains, with or
/// without the integral term (what [`crate::config::laws`]'s PD and tacit
/// learning give; a law without this form runs alone on the scalar path).
#[derive(Debug, Clone, PartialEq)]
pub struct Eq1Lane {
    /// The gains of eq. (1).
    pub gains: Gains,
    /// The integral term: `None` for PD.
    pub integral: Option<IntegralMode>,
}

/// One lane's run: what [`crate::experiment::run`] builds from a
/// configuration for the rigid engine.
#[derive(Debug, Clone)]
pub struct LaneRun {
    /// The arm (3 segments), starting at rest in its initial posture.
    pub arm: Arm,
    /// Gravity (m/s^2, world x-y).
    pub gravity: [f64; 2],
    /// The controller.
    pub law: Eq1Lane,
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
        let g = &self.law.gains;
        closed(&self.arm)
            && self.load.as_ref().map_or(true, |(_, a)| closed(a))
            && [&g.a, &g.b, &g.c, &g.neutral].iter().all(|v| v.len() == 3)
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
    /// A time grid the driven lanes ([`DrivenLanes`]) do not follow: they
    /// are driven, and observed, once a control period.
    #[error("the driven lanes sample the control grid only (sim.sampling = \"control\")")]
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
/// of `window_steps` samples (stopping at `limits` as
/// [`MetricsRecorder::with_limits`](super::metrics::MetricsRecorder::with_limits) does): one outcome per run, in order.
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
    run_stream(&mut stream, timing, window_steps, limits);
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
/// each measured over windows of `window_steps` samples (stopping at
/// `limits` as [`MetricsRecorder::with_limits`](super::metrics::MetricsRecorder::with_limits) does), until every lane is
/// free and the stream has nothing more. Each run's samples and outcome are
/// the bits of the same run alone, whatever it shared the lanes with and
/// whenever it started; with [`super::driver::Sampling::Physics`], every
/// physics step is sampled, as the driver samples it.
///
/// # Panics
///
/// If the stream hands in a run that is not [`LaneRun::batchable`].
pub fn run_stream<S: LaneStream>(
    stream: &mut S,
    timing: &Timing,
    window_steps: usize,
    limits: Option<CycleLimits>,
) {
    let Some(first) = stream.next_run() else {
        return;
    };
    let mut batch = step::Batch::new(first, timing, window_steps, limits);
    while batch.refill(stream) {
        batch.step(stream);
    }
}
