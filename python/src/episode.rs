//! One arm's episode on ODE or the rigid engine, stepped one control period
//! at a time through the driver's own per-step loop
//! ([`tacit_reach::sim::driver::Stepping`]): what the lone `Simulation`
//! holds, and what the vector simulation holds per arm where its arms do
//! not go in the batched engine's lanes.

use pyo3::prelude::*;
use tacit_reach::sim::driver::{DriverError, Observer, ObserverError, Sample, Stepping, Timing};
use tacit_reach::sim::engine::{Engine, EngineError, EngineKind, OdeArm, RigidArm, Stepper};
use tacit_reach::sim::kinematics::Kinematics;
use tacit_reach::sim::metrics::MetricsRecorder;
use tacit_reach::sim::target::{Shifted, VerticalSine};
use tacit_reach::{Series, ValidConfig};

use crate::ConfigError;

self_cell::self_cell!(
    /// An ODE world and the arm built in it, which borrows it.
    pub struct OdeEngine {
        owner: ode::World,
        #[covariant]
        dependent: OdeArm,
    }
);

/// The engine of an episode.
pub enum Arm {
    Ode(OdeEngine),
    // Boxed: the rigid engine's state is some hundred bytes, ODE's a pointer.
    Rigid(Box<RigidArm>),
}

impl Arm {
    pub fn build(config: &ValidConfig) -> Result<Arm, EngineError> {
        let arm = config.arm()?;
        Ok(match config.sim.engine {
            EngineKind::Ode => {
                let settings = config.ode_settings();
                Arm::Ode(OdeEngine::try_new(ode::World::new()?, |world| {
                    OdeArm::new(world, &arm, &settings)
                })?)
            }
            EngineKind::Rigid => Arm::Rigid(Box::new(RigidArm::new(
                &arm,
                config.world.gravity,
                config.sim.integrator,
            )?)),
        })
    }

    /// Calls `f` with the engine.
    pub fn with<R>(&mut self, f: impl FnOnce(&mut dyn Engine) -> R) -> R {
        match self {
            Arm::Ode(cell) => cell.with_dependent_mut(|_, arm| f(arm)),
            Arm::Rigid(rigid) => f(&mut **rigid),
        }
    }
}

/// What an episode records of each sample: the per-cycle metrics always,
/// the series when asked to.
pub struct Recorder {
    pub metrics: MetricsRecorder,
    pub series: Option<Series>,
}

impl Observer for Recorder {
    fn observe(&mut self, sample: &Sample<'_>) -> Result<(), ObserverError> {
        self.metrics.observe(sample)?;
        if let Some(s) = &mut self.series {
            s.push(sample);
        }
        Ok(())
    }
}

/// An episode's task: the configuration's target, started at a phase of
/// its cycle (0 unless asked).
pub type Task = Shifted<VerticalSine>;

/// The task of `c` started at `phase_deg` (0 to 360) of its cycle.
pub fn task(c: &ValidConfig, phase_deg: f64) -> PyResult<Task> {
    Shifted::at_phase(c.target.clone(), phase_deg)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}

/// The run as it goes.
pub struct Episode {
    pub arm: Arm,
    pub target: Task,
    pub stepping: Stepping,
    pub recorder: Recorder,
    /// The last observation: theta (rad), omega (rad/s), fingertip (m),
    /// target (m).
    pub observation: Vec<f64>,
    /// cos and sin of each segment's absolute angle at the last observation.
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
    pub t: f64,
    /// Set when a step failed: the episode cannot go on.
    pub failed: bool,
}

/// Refuses what a step-by-step simulation does not apply (a load, a
/// lesion) or cannot repeat (ODE's quick stepper, whose random generator is
/// process-wide), as a ConfigError naming the key.
pub fn check_steppable(c: &ValidConfig) -> PyResult<()> {
    let refuse = |key: &str, why: &str| {
        let err = ConfigError::new_err(format!("{key}: {why}"));
        Python::attach(|py| {
            let _ = err.value(py).setattr("key", key);
        });
        Err(err)
    };
    if c.load.is_active() {
        return refuse(
            "load.mass",
            "the step-by-step simulation applies no load; use run()",
        );
    }
    if c.lesion.kind != tacit_reach::sim::control::Lesion::None {
        return refuse(
            "lesion.kind",
            "the step-by-step simulation applies no lesion; use run()",
        );
    }
    if c.sim.engine == EngineKind::Ode && c.world.stepper == Stepper::Quick {
        return refuse(
            "world.stepper",
            "the step-by-step simulation steps ODE with \"step\" only: the quick stepper draws from ODE's process-wide random generator",
        );
    }
    Ok(())
}

impl Episode {
    /// The arm of `c` built anew in its initial posture, observed at t = 0
    /// (its series recorded if `record`).
    pub fn start(
        c: &ValidConfig,
        kin: &Kinematics,
        target: Task,
        timing: &Timing,
        record: bool,
    ) -> PyResult<Episode> {
        use crate::runs::simulation_error;
        let mut arm = Arm::build(c).map_err(simulation_error)?;
        let stepping = arm
            .with(|e| Stepping::new(e, kin, timing))
            .map_err(simulation_error)?;
        let n = kin.joints();
        let samples = timing.samples();
        let metrics = MetricsRecorder::with_capacity(
            c.window_steps(),
            timing.sample_period(),
            samples / c.window_steps() + 1,
        );
        let mut episode = Episode {
            arm,
            target,
            stepping,
            recorder: Recorder {
                metrics,
                series: record.then(|| Series::with_capacity(n, samples)),
            },
            observation: Vec::with_capacity(2 * n + 4),
            cos: Vec::with_capacity(n),
            sin: Vec::with_capacity(n),
            t: 0.0,
            failed: false,
        };
        episode.read(kin).map_err(simulation_error)?;
        Ok(episode)
    }

    /// Copies the observation at the current step out of the driver.
    pub fn read(&mut self, kin: &Kinematics) -> Result<(), DriverError> {
        let Episode {
            arm,
            target,
            stepping,
            observation,
            cos,
            sin,
            t,
            ..
        } = self;
        arm.with(|engine| {
            let obs = stepping.observe(engine, kin, target, &mut (), &mut ())?;
            observation.clear();
            observation.extend_from_slice(obs.theta);
            observation.extend_from_slice(obs.omega);
            observation.extend_from_slice(&obs.pose.fingertip());
            observation.extend_from_slice(&obs.target);
            cos.clear();
            cos.extend_from_slice(obs.pose.cos());
            sin.clear();
            sin.extend_from_slice(obs.pose.sin());
            *t = obs.t;
            Ok(())
        })
    }

    /// Holds `tau` (N m) over one control period and reads the next
    /// observation; on an error the episode is marked failed. The caller
    /// checks that the episode is not at its final state.
    pub fn advance(&mut self, kin: &Kinematics, tau: &[f64]) -> Result<(), DriverError> {
        let applied = {
            let Episode {
                arm,
                target,
                stepping,
                recorder,
                ..
            } = &mut *self;
            arm.with(|e| stepping.apply(e, kin, &*target, tau, recorder))
        };
        let outcome = applied.and_then(|()| self.read(kin));
        if outcome.is_err() {
            self.failed = true;
        }
        outcome
    }
}
