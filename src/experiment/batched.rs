//! Many runs at once: [`run_all`] runs a list of configurations, the rigid
//! engine's that can share lanes (their control law has a form in the
//! lanes) four at a time on the batched engine ([`crate::sim::batched`]),
//! every other alone through [`super::run`].
//! Each result is the one [`super::run`] gives for its configuration, bit for
//! bit, whatever the list and its order: the batched engine computes every
//! lane as the scalar engine computes the run alone.

use std::sync::atomic::{AtomicU8, Ordering};

use super::{run, RunError, RunOptions, RunResult, Schedule};
use crate::config::laws::Law;
use crate::config::ValidConfig;
use crate::sim::batched::{self, LaneOutcome, LaneRun, LaneStream};
use crate::sim::driver::{Observer, ObserverError, Sample, Timing};
use crate::sim::ends::SeriesEnds;
use crate::sim::engine::{EngineKind, Integrator};
use crate::sim::metrics::CycleLimits;
use crate::sim::series::Series;

/// What runs in a lane must share: the time grid (its values' bits) and the
/// metrics window.
type GroupKey = ([u64; 2], u32, bool, usize);

/// The lane of `config`, when it can have one: a control law with a form in
/// the lanes ([`crate::config::laws::ControlLaw::lanes`]: PD and tacit
/// learning), the rigid engine with semi-implicit Euler, a 3-segment arm
/// (either sampling, [`crate::sim::driver::Sampling`]), and everything
/// [`super::run`] would build from it buildable (otherwise its run alone
/// reports why).
fn lane_of(config: &ValidConfig) -> Option<(GroupKey, LaneRun)> {
    if config.sim.engine != EngineKind::Rigid || config.sim.integrator != Integrator::Sie {
        return None;
    }
    let timing = config.timing();
    let physics = timing.sampling == crate::sim::driver::Sampling::Physics;
    let arm = config.arm().ok()?;
    let schedule = Schedule::of(config).ok()?;
    let lane = LaneRun {
        gravity: config.world.gravity,
        law: config.controller.kind.lanes(config)?,
        target: config.target.clone(),
        load: schedule.load,
        lesion: schedule.lesion,
        arm,
    };
    let key = (
        [timing.duration.to_bits(), timing.control_period.to_bits()],
        timing.substeps,
        physics,
        config.window_steps(),
    );
    lane.batchable().then_some((key, lane))
}

/// Whether [`run_all`] would run `config` in a lane (rather than alone).
pub fn shares_lanes(config: &ValidConfig) -> bool {
    lanes_enabled() && lane_of(config).is_some()
}

/// Runs every configuration of `configs` (each with its controller and
/// engine chosen, [`ValidConfig::for_run`]) with `limits`, as
/// [`super::run`] with [`RunOptions::limits`] would: the results in the
/// order of `configs`. Runs that can share lanes (the rigid engine with
/// semi-implicit Euler, a 3-segment arm, one time grid and metrics
/// window) go four at a time in the order they come.
pub fn run_all(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
) -> Vec<Result<RunResult, RunError>> {
    let mut out: Vec<Option<Result<RunResult, RunError>>> =
        (0..configs.len()).map(|_| None).collect();
    run_each(configs, limits, Keep::Nothing, &mut |i, r| {
        out[i] = Some(r.map(|(r, _)| r));
    });
    out.into_iter()
        .map(|r| r.expect("every configuration ran"))
        .collect()
}

/// [`run_all`] with every run's samples recorded, as
/// [`crate::study::recorded`] records them: (result, series) per run.
pub fn run_all_recorded(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
) -> Vec<Result<(RunResult, Series), RunError>> {
    run_all_recorded_with(configs, limits, |_, r| r)
}

/// [`run_all_recorded`], each run's outcome handed to `measure` (with its
/// index in `configs`) as soon as the run ends, so that only the series of
/// the runs in progress are held: what `measure` makes of each, in the
/// order of `configs`.
pub fn run_all_recorded_with<T>(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
    mut measure: impl FnMut(usize, Result<(RunResult, Series), RunError>) -> T,
) -> Vec<T> {
    run_all_kept(configs, limits, Keep::Series, |i, r| {
        measure(
            i,
            r.map(|(r, kept)| (r, kept.into_series().expect("a series kept"))),
        )
    })
}

/// [`run_all_recorded_with`] with each run's samples kept as `keep` asks.
///
/// # Panics
///
/// If `keep` is [`Keep::Nothing`] ([`run_all`] is that).
pub fn run_all_kept<T>(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
    keep: Keep,
    mut measure: impl FnMut(usize, Result<(RunResult, Kept), RunError>) -> T,
) -> Vec<T> {
    assert_ne!(keep, Keep::Nothing, "runs that keep their samples");
    let mut out: Vec<Option<T>> = (0..configs.len()).map(|_| None).collect();
    run_each(configs, limits, keep, &mut |i, r| {
        out[i] = Some(measure(i, r.map(|(r, kept)| (r, kept.expect("kept")))));
    });
    out.into_iter()
        .map(|r| r.expect("every configuration ran"))
        .collect()
}

/// What a run keeps of its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    /// Nothing: its per-cycle metrics ([`RunResult`]) only.
    Nothing,
    /// Every sample, as a [`Series`].
    Series,
    /// Its ends, in the configuration's cycles ([`SeriesEnds`]): what a
    /// search's record measures, in three cycles' rows whatever the run's
    /// length.
    Ends,
}

/// The samples a run kept, as its [`Keep`] asked.
#[derive(Debug, Clone, PartialEq)]
pub enum Kept {
    /// Every sample.
    Series(Series),
    /// Its ends (boxed: they hold three cycles' series).
    Ends(Box<SeriesEnds>),
}

impl Kept {
    /// An empty record of a run of `joints` joints and `timing`, in cycles
    /// of `window_steps` samples, as `keep` asks (`None` for nothing).
    fn new(keep: Keep, joints: usize, timing: &Timing, window_steps: usize) -> Option<Kept> {
        match keep {
            Keep::Nothing => None,
            Keep::Series => Some(Kept::Series(Series::with_capacity(
                joints,
                timing.samples(),
            ))),
            Keep::Ends => Some(Kept::Ends(Box::new(SeriesEnds::new(joints, window_steps)))),
        }
    }

    /// The series, when every sample was kept.
    pub fn into_series(self) -> Option<Series> {
        match self {
            Kept::Series(s) => Some(s),
            Kept::Ends(_) => None,
        }
    }
}

/// Records every sample, as the record it is.
impl Observer for Kept {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        match self {
            Kept::Series(series) => series.push(s),
            Kept::Ends(ends) => ends.push(s),
        }
        Ok(())
    }
}

/// One configuration alone, its samples kept as `keep` asks.
fn alone(config: &ValidConfig, limits: Option<CycleLimits>, keep: Keep) -> Outcome {
    let options = RunOptions::new().limits(limits);
    let joints = config.arm.segments.len();
    match Kept::new(keep, joints, &config.timing(), config.window_steps()) {
        Some(mut kept) => {
            let r = run(config, options.observe(&mut kept))?;
            Ok((r, Some(kept)))
        }
        None => Ok((run(config, options)?, None)),
    }
}

/// Whether runs may share lanes: 0 not yet read, 1 yes, 2 no.
static LANES_ON: AtomicU8 = AtomicU8::new(0);

/// Whether runs may share lanes: unless the environment sets
/// `REACH_LANES=0`, which runs every configuration alone on the scalar
/// engine (the reference the batched outputs are checked against), or
/// [`set_lanes_enabled`] said otherwise.
pub fn lanes_enabled() -> bool {
    match LANES_ON.load(Ordering::Relaxed) {
        0 => {
            let on = std::env::var_os("REACH_LANES").map_or(true, |v| v != "0");
            LANES_ON.store(if on { 1 } else { 2 }, Ordering::Relaxed);
            on
        }
        v => v == 1,
    }
}

/// Lets runs share lanes or not, process-wide, from now on (a test's
/// reference: every run alone on the scalar engine).
pub fn set_lanes_enabled(on: bool) {
    LANES_ON.store(if on { 1 } else { 2 }, Ordering::Relaxed);
}

/// Which runs may share lanes: those of one group, the same time grid (its
/// values' bits) and metrics window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneGroup(GroupKey);

/// A run ready for a lane ([`lane_job`]): the caller's id for it, its
/// group, and what it keeps of its samples (its record is made when it
/// takes a lane, so that queued jobs hold none).
pub struct LaneJob {
    id: usize,
    group: LaneGroup,
    run: LaneRun,
    controller: Law,
    timing: Timing,
    window_steps: usize,
    keep: Keep,
}

impl LaneJob {
    /// The group whose runs this one may share lanes with.
    pub fn group(&self) -> LaneGroup {
        self.group
    }

    /// Gives the job the caller's `id` (what [`run_lane_jobs`] reports it
    /// under).
    pub fn set_id(&mut self, id: usize) {
        self.id = id;
    }
}

/// The lane job of `config` (its controller and engine chosen,
/// [`ValidConfig::for_run`]) under the caller's `id`, its samples kept as
/// `keep` asks; `None` when it must run alone (see [`shares_lanes`]).
pub fn lane_job(id: usize, config: &ValidConfig, keep: Keep) -> Option<LaneJob> {
    if !lanes_enabled() {
        return None;
    }
    let (key, run) = lane_of(config)?;
    Some(LaneJob {
        id,
        group: LaneGroup(key),
        run,
        controller: config.controller.kind,
        timing: config.timing(),
        window_steps: config.window_steps(),
        keep,
    })
}

/// The outcome of a run made alone or in a lane: its result and what it
/// kept of its samples.
pub type Outcome = Result<(RunResult, Option<Kept>), RunError>;

/// Runs `first` and every job `next` hands in (asked whenever a lane is
/// free, with `first`'s group: it must give jobs of that group, keeping what
/// `first` keeps, or `None` when it has none now) on the batched engine with
/// `limits`, until the lanes are free and `next` has nothing; each job's
/// outcome goes to `done` with its id as the job ends. Each outcome is the
/// one [`super::run`] gives for the job's configuration alone.
pub fn run_lane_jobs(
    first: LaneJob,
    limits: Option<CycleLimits>,
    next: impl FnMut(LaneGroup) -> Option<LaneJob>,
    done: impl FnMut(usize, Outcome),
) {
    let (timing, window) = (first.timing, first.window_steps);
    if first.keep != Keep::Nothing {
        let mut stream = JobStream::<_, _, true>::new(first, next, done);
        batched::run_stream(&mut stream, &timing, window, limits);
    } else {
        let mut stream = JobStream::<_, _, false>::new(first, next, done);
        batched::run_stream(&mut stream, &timing, window, limits);
    }
}

/// Lane jobs as the batched engine's stream (`RECORD`: whether they keep
/// their samples): the runs in the lanes keep their controller and record
/// here until they end.
struct JobStream<N, D, const RECORD: bool> {
    group: LaneGroup,
    first: Option<LaneJob>,
    next: N,
    done: D,
    keep: Keep,
    open: Vec<(usize, Law, Option<Kept>)>,
}

impl<N, D, const RECORD: bool> JobStream<N, D, RECORD> {
    fn new(first: LaneJob, next: N, done: D) -> Self {
        JobStream {
            group: first.group,
            keep: first.keep,
            first: Some(first),
            next,
            done,
            open: Vec::with_capacity(crate::sim::lanes::LANES),
        }
    }
}

impl<N, D, const RECORD: bool> LaneStream for JobStream<N, D, RECORD>
where
    N: FnMut(LaneGroup) -> Option<LaneJob>,
    D: FnMut(usize, Outcome),
{
    const OBSERVES: bool = RECORD;

    fn next_run(&mut self) -> Option<(usize, LaneRun)> {
        let job = match self.first.take() {
            Some(job) => job,
            None => (self.next)(self.group)?,
        };
        assert!(
            job.group == self.group && job.keep == self.keep,
            "a lane job of another group or record"
        );
        let joints = job.run.arm.lengths().len();
        let kept = Kept::new(job.keep, joints, &job.timing, job.window_steps);
        self.open.push((job.id, job.controller, kept));
        Some((job.id, job.run))
    }

    fn observe(&mut self, id: usize, sample: &Sample<'_>) {
        if let Some((_, _, Some(kept))) = self.open.iter_mut().find(|o| o.0 == id) {
            // A record in memory takes every sample.
            let _ = kept.observe(sample);
        }
    }

    fn finish(&mut self, id: usize, outcome: LaneOutcome) {
        let at = self
            .open
            .iter()
            .position(|o| o.0 == id)
            .expect("a run in a lane");
        let (_, controller, kept) = self.open.swap_remove(at);
        (self.done)(
            id,
            match outcome {
                Ok((cycles, abandoned)) => Ok((
                    RunResult {
                        controller,
                        engine: EngineKind::Rigid,
                        cycles,
                        abandoned,
                    },
                    kept,
                )),
                Err(e) => Err(RunError::Simulation(e)),
            },
        );
    }
}

/// Runs every configuration, handing each outcome to `done` (with its
/// index) as the run ends: the lanes' runs group by group, each group one
/// stream through the lanes, the others alone.
fn run_each(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
    keep: Keep,
    done: &mut impl FnMut(usize, Outcome),
) {
    // The lanes' jobs by group, in order of their first configuration.
    let mut groups: Vec<Vec<LaneJob>> = Vec::new();
    for (i, config) in configs.iter().enumerate() {
        match lane_job(i, config, keep) {
            Some(job) => match groups.iter_mut().find(|g| g[0].group == job.group) {
                Some(g) => g.push(job),
                None => groups.push(vec![job]),
            },
            None => done(i, alone(config, limits, keep)),
        }
    }
    for group in groups {
        let mut jobs = group.into_iter();
        let first = jobs.next().expect("a group has a job");
        run_lane_jobs(first, limits, |_| jobs.next(), &mut *done);
    }
}
