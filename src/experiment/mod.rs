//! One experiment run end to end: a validated configuration in (its
//! controller on its engine), the per-cycle metrics out, and optionally the
//! time series or every sample to an observer ([`run`] with [`RunOptions`]);
//! Table I from a PD run and a tacit run
//! ([`table1()`]); and their text for the terminal ([`text`]).

pub mod batched;
mod table1;
pub mod text;

use std::path::Path;

use serde::Serialize;
use thiserror::Error;

pub use batched::{run_all, run_all_kept, run_all_recorded, run_all_recorded_with, Keep, Kept};
pub use table1::{
    column as table1_column, table1, table1_of, unmeasured_times, write_table1, TableRow,
    NOT_MEASURED,
};

use crate::config::intervention::step_of;
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::io::{OutputError, SeriesWriter};
use crate::sim::control::{Controller, Lesion};
use crate::sim::driver::{self, DriverError, Intervention, Observer};
use crate::sim::engine::{Engine, EngineError, EngineKind, OdeArm, RigidArm, Stepper};
use crate::sim::kinematics::Kinematics;
use crate::sim::metrics::{Abandoned, CycleLimits, CycleMetrics, MetricsRecorder};
use crate::sim::model::Arm;
use crate::sim::ParameterError;

/// Why a run did not complete.
#[derive(Debug, Error)]
pub enum RunError {
    /// A value is out of range: not from [`run`], whose configuration is
    /// checked already, but from callers that validate a configuration
    /// they made (a search's candidate, an assessment's variant) and report
    /// the failure as a run's.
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
    pub controller: Law,
    /// Which engine ran it.
    pub engine: EngineKind,
    /// Every complete cycle's metrics.
    pub cycles: Vec<CycleMetrics>,
    /// Set when the run stopped early at a cycle that crossed its limits
    /// ([`RunOptions::limits`]); its cycles end with that one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abandoned: Option<Abandoned>,
}

impl RunResult {
    /// The last complete cycle.
    pub fn last_cycle(&self) -> Option<&CycleMetrics> {
        self.cycles.last()
    }
}

/// What a run does besides measuring its cycles: stop early at limits, hand
/// every sample to an observer, write the time series. The default does none
/// of these.
///
/// ```
/// use tacit_reach::{Config, RunOptions, Series};
///
/// let config = Config::load_preset("paper", None, &["sim.duration=2".into()])?;
/// let mut series = Series::with_capacity(3, config.timing().samples());
/// let r = tacit_reach::run(&config, RunOptions::new().observe(&mut series))?;
/// assert_eq!(series.len(), config.timing().samples());
/// assert_eq!(r.cycles.len(), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Default)]
pub struct RunOptions<'a> {
    limits: Option<CycleLimits>,
    observer: Option<&'a mut dyn Observer>,
    series: Option<&'a Path>,
}

impl<'a> RunOptions<'a> {
    /// No limits, no observer, no series file.
    pub fn new() -> RunOptions<'a> {
        RunOptions::default()
    }

    /// Abandons the run at the end of the first cycle that crosses `limits`
    /// (a search's candidate that is not worth finishing): the result then
    /// has `abandoned` set and the cycles up to that one, and no series file
    /// is written. `None` sets no limits.
    pub fn limits(mut self, limits: Option<CycleLimits>) -> RunOptions<'a> {
        self.limits = limits;
        self
    }

    /// Hands every sample to `observer` as well as to the metrics (a
    /// [`crate::sim::series::Series`] records them in memory, a
    /// [`crate::io::SeriesWriter`] streams them to a file left for the
    /// caller to finish).
    pub fn observe(mut self, observer: &'a mut dyn Observer) -> RunOptions<'a> {
        self.observer = Some(observer);
        self
    }

    /// Writes the time series to `csv` (atomically: the file appears only
    /// when the run completes); `None` writes none.
    pub fn write_series(mut self, csv: Option<&'a Path>) -> RunOptions<'a> {
        self.series = csv;
        self
    }
}

/// Runs `config`: its controller (`controller.kind`) on its engine
/// (`sim.engine`; the rigid engine integrates with `sim.integrator`), with
/// `options`. A divergence is an error naming the step and time. The one way
/// to run an experiment: choose the controller and the engine with
/// [`ValidConfig::for_run`].
///
/// # Errors
///
/// A [`RunError`]: an engine that cannot be built, a simulation that
/// stopped, or a series that could not be written (the file then does not
/// appear). An abandoned run is not an error.
pub fn run(config: &ValidConfig, options: RunOptions<'_>) -> Result<RunResult, RunError> {
    let RunOptions {
        limits,
        observer,
        series,
    } = options;
    let joints = config.arm.segments.len();
    let mut writer = series
        .map(|p| SeriesWriter::create(p, joints))
        .transpose()?;
    // Each combination its own instance, so that a run without observers
    // (a search's) pays no call per sample.
    let result = match (writer.as_mut(), observer) {
        (Some(w), Some(o)) => observed(config, &mut (w, o), limits)?,
        (Some(w), None) => observed(config, w, limits)?,
        (None, Some(o)) => observed(config, o, limits)?,
        (None, None) => observed(config, &mut (), limits)?,
    };
    if let (Some(w), None) = (writer, &result.abandoned) {
        w.finish()?;
    }
    Ok(result)
}

/// [`run`] with every sample handed to `observer`, with optional limits.
fn observed<O: Observer + ?Sized>(
    config: &ValidConfig,
    observer: &mut O,
    limits: Option<CycleLimits>,
) -> Result<RunResult, RunError> {
    let (controller, engine) = (config.controller.kind, config.sim.engine);
    let arm = config.arm()?;
    let kin = Kinematics::new(arm.lengths());
    let timing = config.timing();
    let mut ctrl = controller.controller(config);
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
            &mut *ctrl,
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

impl Intervention<dyn Engine + '_, dyn Controller> for Schedule {
    fn before_step(
        &mut self,
        k: usize,
        _t: f64,
        engine: &mut (dyn Engine + '_),
        controller: &mut (dyn Controller + 'static),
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
