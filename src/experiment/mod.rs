//! One experiment run end to end: a configuration, a controller and an engine
//! in, the per-cycle metrics (and optionally the time series) out
//! ([`run`], [`run_observed`]); Table I from a PD run and a tacit run
//! ([`table1()`]); and their text for the terminal ([`text`]).

pub mod table1;
pub mod text;

use std::path::Path;

use serde::Serialize;
use thiserror::Error;

pub use table1::{table1, write_table1, TableRow};

use crate::config::intervention::step_of;
use crate::config::Config;
use crate::io::{OutputError, PendingFile, SeriesWriter};
use crate::sim::control::{ControllerKind, Lesion, TacitController};
use crate::sim::driver::{self, DriverError, Intervention, Observer};
use crate::sim::engine::{Engine, EngineError, EngineKind, OdeArm, RigidArm, Stepper};
use crate::sim::kinematics::Kinematics;
use crate::sim::metrics::{Abandoned, CycleLimits, CycleMetrics, MetricsRecorder};
use crate::sim::model::Arm;
use crate::sim::ParameterError;

/// Why a run did not complete.
#[derive(Debug, Error)]
pub enum RunError {
    /// The configuration is not valid (checked before anything runs).
    #[error(transparent)]
    Invalid(#[from] ParameterError),
    /// The engine could not be built.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// The simulation stopped: it diverged, the engine refused a step, or
    /// writing the series failed (naming the step and time).
    #[error(transparent)]
    Simulation(#[from] DriverError),
    /// The time series could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The outcome of one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    /// Which controller ran.
    pub controller: ControllerKind,
    /// Which engine ran it.
    pub engine: EngineKind,
    /// Every complete cycle's metrics.
    pub cycles: Vec<CycleMetrics>,
    /// Set when the run stopped early at a cycle that crossed its limits
    /// ([`run_limited`]); its cycles end with that one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abandoned: Option<Abandoned>,
}

impl RunResult {
    /// The last complete cycle.
    pub fn last_cycle(&self) -> Option<&CycleMetrics> {
        self.cycles.last()
    }
}

/// Runs `config` with `controller` on `engine`, streaming the time series to
/// `csv` when given. A divergence is an error naming the step and time.
/// The rigid engine integrates with `config.sim.integrator`.
///
/// # Errors
///
/// A [`RunError`]: an invalid configuration, an engine that cannot be built,
/// a simulation that stopped, or a series that could not be written (the
/// file then does not appear).
pub fn run(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    csv: Option<&Path>,
) -> Result<RunResult, RunError> {
    run_limited(config, controller, engine, csv, None)
}

/// [`run`], abandoned at the end of the first cycle that crosses `limits`
/// (a search's candidate that is not worth finishing): the result then has
/// `abandoned` set and the cycles up to that one, and no series is written.
///
/// # Errors
///
/// As [`run`]; an abandoned run is not an error.
pub fn run_limited(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    csv: Option<&Path>,
    limits: Option<CycleLimits>,
) -> Result<RunResult, RunError> {
    config.validate()?;
    let joints = config.arm.segments.len();
    let mut series = csv.map(|p| SeriesWriter::create(p, joints)).transpose()?;
    let result = match series.as_mut() {
        Some(s) => observed(config, controller, engine, s, limits)?,
        None => observed(config, controller, engine, &mut (), limits)?,
    };
    if let (Some(s), None) = (series, &result.abandoned) {
        s.finish()?;
    }
    Ok(result)
}

/// [`run`] with the time series written to `csv` but left under its
/// temporary name: the returned [`PendingFile`] renames it into place on
/// commit and removes it if dropped, so that a set of runs can appear
/// together or not at all.
///
/// # Errors
///
/// As [`run`].
pub fn run_pending(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    csv: &Path,
) -> Result<(RunResult, PendingFile), RunError> {
    config.validate()?;
    let mut series = SeriesWriter::create(csv, config.arm.segments.len())?;
    let result = observed(config, controller, engine, &mut series, None)?;
    Ok((result, series.finish_pending()?))
}

/// Runs `config` with `controller` on `engine`, handing every sample to
/// `observer` as well as to the metrics. The rigid engine integrates with
/// `config.sim.integrator`.
///
/// # Errors
///
/// As [`run`].
pub fn run_observed<O: Observer + ?Sized>(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    run_observed_limited(config, controller, engine, observer, None)
}

/// [`run_observed`], abandoned at the end of the first cycle that crosses
/// `limits` (as [`run_limited`]).
///
/// # Errors
///
/// As [`run`]; an abandoned run is not an error.
pub fn run_observed_limited<O: Observer + ?Sized>(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    observer: &mut O,
    limits: Option<CycleLimits>,
) -> Result<RunResult, RunError> {
    config.validate()?;
    observed(config, controller, engine, observer, limits)
}

/// [`run_observed`] on a validated configuration, with optional limits.
fn observed<O: Observer + ?Sized>(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    observer: &mut O,
    limits: Option<CycleLimits>,
) -> Result<RunResult, RunError> {
    let arm = config.arm()?;
    let kin = Kinematics::new(arm.lengths());
    let timing = config.timing();
    let mut ctrl = config.controller(controller);
    let mut metrics = MetricsRecorder::with_capacity(
        config.window_steps(),
        timing.sample_period(),
        timing.samples() / config.window_steps() + 1,
    );
    if let Some(l) = limits {
        metrics = metrics.with_limits(l);
    }
    let mut schedule = Schedule::of(config)?;
    let mut drive = |e: &mut dyn Engine| {
        driver::run_with(
            e,
            &mut ctrl,
            &config.target,
            &kin,
            &timing,
            &mut (&mut metrics, &mut *observer),
            &mut schedule,
        )
    };
    // Quick-step runs take turns process-wide (they share ODE's random
    // generator), so a sweep's results do not depend on its thread count.
    let _quick = (engine == EngineKind::Ode && config.world.stepper == Stepper::Quick)
        .then(ode::quick_step_run);
    let outcome = match engine {
        EngineKind::Ode => {
            let world = ode::World::new().map_err(EngineError::from)?;
            let mut ode_arm = OdeArm::new(&world, &arm, &config.ode_settings())?;
            drive(&mut ode_arm)
        }
        EngineKind::Rigid => {
            let mut rigid = RigidArm::new(&arm, config.world.gravity, config.sim.integrator)?;
            drive(&mut rigid)
        }
    };
    match outcome {
        Ok(()) => {}
        // The metrics stopped the run at their limits: a result, not an error.
        Err(DriverError::Observer { .. }) if metrics.abandoned().is_some() => {}
        Err(e) => return Err(e.into()),
    }
    Ok(RunResult {
        controller,
        engine,
        abandoned: metrics.abandoned().cloned(),
        cycles: metrics.into_cycles(),
    })
}

/// The configuration's interventions ([`Config::load`], [`Config::lesion`])
/// at their control steps.
struct Schedule {
    /// The step at which the load is taken, and the arm from then on.
    load: Option<(usize, Arm)>,
    /// The step of the lesion, and the lesion.
    lesion: Option<(usize, Lesion)>,
}

impl Schedule {
    fn of(config: &Config) -> Result<Schedule, ParameterError> {
        let dt = config.sim.control_period;
        let load = if config.load.is_active() {
            let arm = config.arm()?.with_tip_load(config.load.mass)?;
            Some((step_of(config.load.at, dt), arm))
        } else {
            None
        };
        let lesion = (config.lesion.kind != Lesion::None)
            .then(|| (step_of(config.lesion.at, dt), config.lesion.kind));
        Ok(Schedule { load, lesion })
    }
}

impl Intervention<dyn Engine + '_, TacitController> for Schedule {
    fn before_step(
        &mut self,
        k: usize,
        _t: f64,
        engine: &mut (dyn Engine + '_),
        controller: &mut TacitController,
    ) -> Result<(), EngineError> {
        if let Some((at, arm)) = &self.load {
            if *at == k {
                engine.change_mass_properties(arm)?;
            }
        }
        if let Some((at, lesion)) = self.lesion {
            if at == k {
                controller.lesion(lesion);
            }
        }
        Ok(())
    }
}
