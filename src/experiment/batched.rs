//! Many runs at once: [`run_all`] runs a list of configurations, the rigid
//! engine's that can share lanes four at a time on the batched engine
//! ([`crate::sim::batched`]), every other alone through [`super::run`].
//! Each result is the one [`super::run`] gives for its configuration, bit for
//! bit, whatever the list and its order: the batched engine computes every
//! lane as the scalar engine computes the run alone.

use std::sync::atomic::{AtomicU8, Ordering};

use super::{run, RunError, RunOptions, RunResult, Schedule};
use crate::config::ValidConfig;
use crate::sim::batched::{self, LaneObserver, LaneRun};
use crate::sim::control::ControllerKind;
use crate::sim::driver::{Observer, Sample};
use crate::sim::engine::{EngineKind, Integrator};
use crate::sim::lanes::LANES;
use crate::sim::metrics::CycleLimits;
use crate::sim::series::Series;

/// What runs in a lane must share: the time grid (its values' bits) and the
/// metrics window.
type GroupKey = ([u64; 2], u32, bool, usize);

/// The lane of `config`, when it can have one: the rigid engine with
/// semi-implicit Euler, a 3-segment arm, the control grid sampled (or one
/// physics step per period), and everything [`super::run`] would build
/// from it buildable (otherwise its run alone reports why).
fn lane_of(config: &ValidConfig) -> Option<(GroupKey, LaneRun)> {
    if config.sim.engine != EngineKind::Rigid || config.sim.integrator != Integrator::Sie {
        return None;
    }
    let timing = config.timing();
    let physics = timing.sampling == crate::sim::driver::Sampling::Physics;
    if physics && timing.substeps > 1 {
        return None;
    }
    let arm = config.arm().ok()?;
    let schedule = Schedule::of(config).ok()?;
    let lane = LaneRun {
        gravity: config.world.gravity,
        gains: config.gains(),
        integral: match config.controller.kind {
            ControllerKind::Pd => None,
            ControllerKind::Tacit => Some(config.controller.integral),
        },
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
    run_each(configs, limits, false)
        .into_iter()
        .map(|r| r.map(|(r, _)| r))
        .collect()
}

/// [`run_all`] with every run's samples recorded, as
/// [`crate::study::recorded`] records them: (result, series) per run.
pub fn run_all_recorded(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
) -> Vec<Result<(RunResult, Series), RunError>> {
    run_each(configs, limits, true)
        .into_iter()
        .map(|r| r.map(|(r, s)| (r, s.expect("recorded"))))
        .collect()
}

/// Each lane's samples into its series.
struct Recorded(Vec<Series>);

impl LaneObserver for Recorded {
    fn observe(&mut self, lane: usize, sample: &Sample<'_>) {
        if let Some(s) = self.0.get_mut(lane) {
            // A series in memory takes every sample.
            let _ = s.observe(sample);
        }
    }
}

fn new_series(config: &ValidConfig) -> Series {
    Series::with_capacity(config.arm.segments.len(), config.timing().samples())
}

type Outcome = Result<(RunResult, Option<Series>), RunError>;

/// One configuration alone, its series recorded when `record`.
fn alone(config: &ValidConfig, limits: Option<CycleLimits>, record: bool) -> Outcome {
    let options = RunOptions::new().limits(limits);
    if record {
        let mut s = new_series(config);
        let r = run(config, options.observe(&mut s))?;
        Ok((r, Some(s)))
    } else {
        Ok((run(config, options)?, None))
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

fn run_each(configs: &[ValidConfig], limits: Option<CycleLimits>, record: bool) -> Vec<Outcome> {
    if !lanes_enabled() {
        return configs.iter().map(|c| alone(c, limits, record)).collect();
    }
    let mut results: Vec<Option<Outcome>> = (0..configs.len()).map(|_| None).collect();
    // The lanes' runs by group, in order of their first configuration.
    let mut groups: Vec<(GroupKey, Vec<(usize, LaneRun)>)> = Vec::new();
    for (i, config) in configs.iter().enumerate() {
        match lane_of(config) {
            Some((key, lane)) => match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, g)) => g.push((i, lane)),
                None => groups.push((key, vec![(i, lane)])),
            },
            None => results[i] = Some(alone(config, limits, record)),
        }
    }
    for (_, group) in groups {
        for chunk in group.chunks(LANES) {
            let first = &configs[chunk[0].0];
            let runs: Vec<LaneRun> = chunk.iter().map(|(_, l)| l.clone()).collect();
            let (timing, window) = (first.timing(), first.window_steps());
            let mut series = Recorded(if record {
                chunk
                    .iter()
                    .map(|(i, _)| new_series(&configs[*i]))
                    .collect()
            } else {
                Vec::new()
            });
            let outcomes = if record {
                batched::run_observed(&runs, &timing, window, limits, &mut series)
            } else {
                batched::run(&runs, &timing, window, limits)
            };
            let Ok(outcomes) = outcomes else {
                // Never for runs that lane_of accepted; alone they still run.
                for (i, _) in chunk {
                    results[*i] = Some(alone(&configs[*i], limits, record));
                }
                continue;
            };
            let mut series = series.0.into_iter();
            for ((i, _), outcome) in chunk.iter().zip(outcomes) {
                let s = series.next();
                results[*i] = Some(match outcome {
                    Ok((cycles, abandoned)) => Ok((
                        RunResult {
                            controller: configs[*i].controller.kind,
                            engine: EngineKind::Rigid,
                            cycles,
                            abandoned,
                        },
                        s,
                    )),
                    Err(e) => Err(RunError::Simulation(e)),
                });
            }
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("every configuration ran"))
        .collect()
}
