//! Many runs at once: [`run_all`] runs a list of configurations, the rigid
//! engine's that can share lanes four at a time on the batched engine
//! ([`crate::sim::batched`]), every other alone through [`super::run`].
//! Each result is the one [`super::run`] gives for its configuration, bit for
//! bit, whatever the list and its order: the batched engine computes every
//! lane as the scalar engine computes the run alone.

use super::{run, RunError, RunOptions, RunResult, Schedule};
use crate::config::ValidConfig;
use crate::sim::batched::{self, LaneRun};
use crate::sim::control::ControllerKind;
use crate::sim::engine::{EngineKind, Integrator};
use crate::sim::lanes::LANES;
use crate::sim::metrics::CycleLimits;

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

/// Runs every configuration of `configs` (each with its controller and
/// engine chosen, [`ValidConfig::for_run`]) with `limits`, as
/// [`super::run`] with [`RunOptions::limits`] would: the results in the
/// order of `configs`. Runs that can share lanes (see [`lane_of`]) go four
/// at a time in the order they come.
pub fn run_all(
    configs: &[ValidConfig],
    limits: Option<CycleLimits>,
) -> Vec<Result<RunResult, RunError>> {
    let mut results: Vec<Option<Result<RunResult, RunError>>> =
        (0..configs.len()).map(|_| None).collect();
    // The lanes' runs by group, in order of their first configuration.
    let mut groups: Vec<(GroupKey, Vec<(usize, LaneRun)>)> = Vec::new();
    for (i, config) in configs.iter().enumerate() {
        match lane_of(config) {
            Some((key, lane)) => match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, g)) => g.push((i, lane)),
                None => groups.push((key, vec![(i, lane)])),
            },
            None => results[i] = Some(run(config, RunOptions::new().limits(limits))),
        }
    }
    for (_, group) in groups {
        for chunk in group.chunks(LANES) {
            let first = &configs[chunk[0].0];
            let runs: Vec<LaneRun> = chunk.iter().map(|(_, l)| l.clone()).collect();
            match batched::run(&runs, &first.timing(), first.window_steps(), limits) {
                Ok(outcomes) => {
                    for ((i, _), outcome) in chunk.iter().zip(outcomes) {
                        let config = &configs[*i];
                        results[*i] = Some(match outcome {
                            Ok((cycles, abandoned)) => Ok(RunResult {
                                controller: config.controller.kind,
                                engine: EngineKind::Rigid,
                                cycles,
                                abandoned,
                            }),
                            Err(e) => Err(RunError::Simulation(e)),
                        });
                    }
                }
                // Never for runs that lane_of accepted; alone they still run.
                Err(_) => {
                    for (i, _) in chunk {
                        let options = RunOptions::new().limits(limits);
                        results[*i] = Some(run(&configs[*i], options));
                    }
                }
            }
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("every configuration ran"))
        .collect()
}
