//! The fixed-step driver: at every control step it reads the joint state,
//! asks the controller for torques, hands the sample to an observer, and holds
//! the torques over the physics sub-steps of the control period (zero-order
//! hold, as MatODE does). With [`Sampling::Physics`] the observer also sees
//! the state after every sub-step, with the torque held. Generic over the
//! engine, the controller and the task.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::control::Controller;
use super::engine::{Engine, EngineError};
use super::kinematics::Kinematics;
use super::param::{check_range, float, ParameterError};
use super::target::Target;

mod stepping;
pub use stepping::Stepping;

/// Where the observer (the metrics, the time series) samples the run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// Once per control period (the state the controller sees), as MatODE
    /// logs; the energy integral is then a rectangle rule on the control
    /// grid.
    #[default]
    Control,
    /// After every physics step, with the torque held: the energy integral
    /// is as fine as the physics. The same as `Control` with one sub-step.
    Physics,
}

impl Sampling {
    /// Whether this is the default (then it is not printed).
    pub fn is_default(&self) -> bool {
        *self == Sampling::default()
    }
}

/// The time grid of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Simulated time (s).
    pub duration: f64,
    /// Control period (s): torques are recomputed once per period.
    pub control_period: f64,
    /// Physics steps per control period; the physics step is
    /// `control_period / substeps`.
    pub substeps: u32,
    /// Where the observer samples.
    pub sampling: Sampling,
}

impl Timing {
    /// Checks every value: duration > 0, 1e-6 s <= control period <= 1 s and
    /// <= duration, the duration a whole number of control periods,
    /// 1 <= substeps <= 10000 with a physics step of at least 1e-9 s, and at
    /// most 1e9 control steps.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the `sim.*` key out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        check_range("sim.duration", self.duration, 0.0, 1e7, true)?;
        check_range("sim.control_period", self.control_period, 1e-6, 1.0, false)?;
        if self.control_period > self.duration {
            return Err(ParameterError::new(
                "sim.control_period",
                float(self.control_period),
                format!("must not exceed sim.duration ({} s)", float(self.duration)),
            ));
        }
        if !(1..=10_000).contains(&self.substeps) {
            return Err(ParameterError::new(
                "sim.substeps",
                self.substeps,
                "must be in 1 ..= 10000",
            ));
        }
        let steps = self.duration / self.control_period;
        // Written so that a NaN ratio fails too.
        let whole = (steps - steps.round()).abs() <= 1e-6 * steps.max(1.0);
        if !whole {
            return Err(ParameterError::new(
                "sim.duration",
                float(self.duration),
                format!(
                    "must be a whole number of control periods (sim.control_period = {} s)",
                    float(self.control_period)
                ),
            ));
        }
        if self.physics_step() < 1e-9 {
            return Err(ParameterError::new(
                "sim.substeps",
                self.substeps,
                "the physics step sim.control_period / sim.substeps must be >= 1e-9 s",
            ));
        }
        if steps > 1e9 {
            return Err(ParameterError::new(
                "sim.duration / sim.control_period",
                float(steps),
                "at most 1e9 control steps",
            ));
        }
        Ok(())
    }

    /// Number of control steps: duration / control period, rounded to the
    /// nearest integer (so that 60 s at 1 ms is exactly 60000).
    pub fn steps(&self) -> usize {
        (self.duration / self.control_period).round() as usize
    }

    /// Time (s) of control step k, computed from k (no accumulated rounding).
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.control_period
    }

    /// The physics step (s).
    pub fn physics_step(&self) -> f64 {
        self.control_period / f64::from(self.substeps)
    }

    /// Samples the observer sees per control period.
    pub fn samples_per_period(&self) -> usize {
        match self.sampling {
            Sampling::Control => 1,
            Sampling::Physics => self.substeps as usize,
        }
    }

    /// The time between two samples (s).
    pub fn sample_period(&self) -> f64 {
        match self.sampling {
            Sampling::Control => self.control_period,
            Sampling::Physics => self.physics_step(),
        }
    }

    /// Number of samples the observer sees.
    pub fn samples(&self) -> usize {
        self.steps() * self.samples_per_period()
    }
}

/// One sample: the state at t_k and the torque applied over [t_k, t_k + dt)
/// (with [`Sampling::Physics`], k counts physics steps and the torque is the
/// one held since the period began).
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Control step index k.
    pub step: usize,
    /// Time t_k (s).
    pub t: f64,
    /// Fingertip (m).
    pub fingertip: [f64; 2],
    /// Target (m).
    pub target: [f64; 2],
    /// Joint angles (rad).
    pub theta: &'a [f64],
    /// Joint rates (rad/s).
    pub omega: &'a [f64],
    /// Joint torques (N m) held over the coming control period.
    pub tau: &'a [f64],
}

/// Why an observer could not take a sample: its own error (writing a file,
/// for one), boxed, so that the driver needs to know nothing of it.
#[derive(Debug, Error)]
#[error(transparent)]
pub struct ObserverError(Box<dyn std::error::Error + Send + Sync + 'static>);

impl ObserverError {
    /// Wraps an observer's own error.
    pub fn new(e: impl std::error::Error + Send + Sync + 'static) -> ObserverError {
        ObserverError(Box::new(e))
    }

    /// The observer's own error.
    pub fn inner(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

impl From<std::io::Error> for ObserverError {
    fn from(e: std::io::Error) -> ObserverError {
        ObserverError::new(e)
    }
}

/// Receives every sample of a run, in order.
pub trait Observer {
    /// Called once per control step.
    ///
    /// # Errors
    ///
    /// Whatever the observer cannot do with the sample; the run stops with
    /// [`DriverError::Observer`].
    fn observe(&mut self, sample: &Sample<'_>) -> Result<(), ObserverError>;
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    fn observe(&mut self, sample: &Sample<'_>) -> Result<(), ObserverError> {
        self.0.observe(sample)?;
        self.1.observe(sample)
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn observe(&mut self, sample: &Sample<'_>) -> Result<(), ObserverError> {
        (**self).observe(sample)
    }
}

/// An observer that ignores everything.
impl Observer for () {
    fn observe(&mut self, _: &Sample<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
}

/// Changes made to a run part-way through: a load taken in the hand, a
/// lesion of the controller. Called at the start of every control step,
/// before the state is read, so that a change acts from that step on.
pub trait Intervention<E: ?Sized, C: ?Sized> {
    /// Makes the changes due at control step `k` (time `t`, s).
    ///
    /// # Errors
    ///
    /// The engine's, when it refuses the change.
    fn before_step(
        &mut self,
        k: usize,
        t: f64,
        engine: &mut E,
        controller: &mut C,
    ) -> Result<(), EngineError>;
}

/// No intervention.
impl<E: ?Sized, C: ?Sized> Intervention<E, C> for () {
    #[inline]
    fn before_step(&mut self, _: usize, _: f64, _: &mut E, _: &mut C) -> Result<(), EngineError> {
        Ok(())
    }
}

/// Why a run stopped early.
#[derive(Debug, Error)]
pub enum DriverError {
    /// The simulation diverged: a state or torque became NaN, infinite, or
    /// larger than any arm can reach (see [`MAX_JOINT_RATE`], [`MAX_TORQUE`]).
    #[error("simulation diverged at step {step} (t = {t:.6} s): {what}")]
    Diverged {
        /// The control step.
        step: usize,
        /// Its time (s).
        t: f64,
        /// The offending value and its bound.
        what: String,
    },
    /// The engine failed.
    #[error("engine failed at step {step} (t = {t:.6} s): {source}")]
    Engine {
        /// The control step.
        step: usize,
        /// Its time (s).
        t: f64,
        /// The engine's error.
        source: EngineError,
    },
    /// The observer (output writing, metrics) failed.
    #[error("at step {step} (t = {t:.6} s): {source}")]
    Observer {
        /// The control step.
        step: usize,
        /// Its time (s).
        t: f64,
        /// The observer's error.
        source: ObserverError,
    },
    /// The engine and the controller disagree on the number of joints.
    #[error("the engine has {engine} joints but the kinematics has {kinematics}")]
    JointCount {
        /// The engine's joints.
        engine: usize,
        /// The kinematics' joints.
        kinematics: usize,
    },
}

/// Largest joint rate (rad/s) of a run that has not diverged: far beyond any
/// arm, and well inside what ODE can step without overflow.
pub const MAX_JOINT_RATE: f64 = 1e4;
/// Largest joint torque (N m) of a run that has not diverged.
pub const MAX_TORQUE: f64 = 1e8;

/// The first value of `v` that is not finite or exceeds `limit` in magnitude.
/// Checked every control step, so the common case (everything in range) is
/// one branch-free pass, and the message is built out of line.
#[inline]
pub(crate) fn first_out_of_range(name: &str, v: &[f64], limit: f64) -> Option<String> {
    // `<=` is false for NaN, so NaN fails as out of range.
    let in_range = v.iter().fold(true, |ok, x| ok & (x.abs() <= limit));
    if in_range {
        None
    } else {
        describe_out_of_range(name, v, limit)
    }
}

/// Reads the engine's state into `theta` and `omega` and checks it, as at
/// every sample: the angles finite, the rates within [`MAX_JOINT_RATE`]. A
/// state out of range is [`DriverError::Diverged`] at `step` and time `t`.
#[inline]
fn read_state<E: Engine + ?Sized>(
    engine: &E,
    theta: &mut [f64],
    omega: &mut [f64],
    step: usize,
    t: f64,
) -> Result<(), DriverError> {
    engine.angles(theta);
    engine.rates(omega);
    match first_out_of_range("theta", theta, f64::MAX)
        .or_else(|| first_out_of_range("omega", omega, MAX_JOINT_RATE))
    {
        None => Ok(()),
        Some(what) => Err(DriverError::Diverged { step, t, what }),
    }
}

#[cold]
#[inline(never)]
fn describe_out_of_range(name: &str, v: &[f64], limit: f64) -> Option<String> {
    v.iter()
        .position(|x| x.is_nan() || x.abs() > limit)
        .map(|i| {
            format!(
                "{name}{} = {:e} (allowed: finite, |{name}| <= {limit:e})",
                i + 1,
                v[i]
            )
        })
}

/// Runs `timing.steps()` control steps. The state is checked every step: the
/// run stops with [`DriverError::Diverged`] naming the step, the time and the
/// offending value, rather than producing rows of NaN.
///
/// A controller on an engine, with no configuration and no files:
///
/// ```
/// use tacit_reach::sim::control::{Gains, TacitController};
/// use tacit_reach::sim::driver::{self, Timing};
/// use tacit_reach::sim::engine::{Engine, Integrator, RigidArm};
/// use tacit_reach::sim::kinematics::Kinematics;
/// use tacit_reach::sim::metrics::MetricsRecorder;
/// use tacit_reach::sim::model::{Arm, ArmConfig};
/// use tacit_reach::sim::target::VerticalSine;
///
/// let arm = Arm::new(ArmConfig::paper())?;
/// let mut engine = RigidArm::new(&arm, [0.0, -9.81], Integrator::Sie)?;
/// let gains = Gains {
///     k: 100.0,
///     a: vec![0.5; 3],
///     b: vec![1.0; 3],
///     c: vec![1.0; 3],
///     neutral: arm.initial_angles().to_vec(),
/// };
/// let mut pd = TacitController::pd(gains);
/// let timing = Timing {
///     duration: 4.0,
///     control_period: 0.001,
///     substeps: 1,
///     sampling: Default::default(),
/// };
/// timing.validate()?;
/// // Per-cycle metrics over 2-s windows (2000 steps of 1 ms).
/// let mut metrics = MetricsRecorder::new(2000, timing.control_period);
/// driver::run(
///     &mut engine,
///     &mut pd,
///     &VerticalSine::paper(),
///     &Kinematics::new(arm.lengths()),
///     &timing,
///     &mut metrics,
/// )?;
/// let cycles = metrics.into_cycles();
/// assert_eq!(cycles.len(), 2);
/// // PD falls short of the target's 0.4 m excursion (claim C1).
/// assert!(cycles[1].vertical_displacement_m < 0.4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// [`DriverError::JointCount`] when the engine and the kinematics disagree;
/// [`DriverError::Diverged`], [`DriverError::Engine`] or
/// [`DriverError::Observer`] naming the step and time where the run stopped.
pub fn run<E, C, T, O>(
    engine: &mut E,
    controller: &mut C,
    target: &T,
    kin: &Kinematics,
    timing: &Timing,
    observer: &mut O,
) -> Result<(), DriverError>
where
    E: Engine + ?Sized,
    C: Controller + ?Sized,
    T: Target + ?Sized,
    O: Observer + ?Sized,
{
    run_with(engine, controller, target, kin, timing, observer, &mut ())
}

/// [`run`] with `interventions` made at the start of each control step.
/// Its loop is [`Stepping`]'s: the state observed, the controller's torques
/// applied over the control period, one step at a time.
///
/// # Errors
///
/// As [`run`]; an intervention the engine refuses is
/// [`DriverError::Engine`] at its step.
pub fn run_with<E, C, T, O, I>(
    engine: &mut E,
    controller: &mut C,
    target: &T,
    kin: &Kinematics,
    timing: &Timing,
    observer: &mut O,
    interventions: &mut I,
) -> Result<(), DriverError>
where
    E: Engine + ?Sized,
    C: Controller + ?Sized,
    T: Target + ?Sized,
    O: Observer + ?Sized,
    I: Intervention<E, C> + ?Sized,
{
    let mut stepping = Stepping::new(engine, kin, timing)?;
    let mut tau = vec![0.0; kin.joints()];
    let dt = timing.control_period;
    loop {
        // The final state is checked, not controlled.
        let last = stepping.is_final();
        let obs = stepping.observe(engine, kin, target, controller, interventions)?;
        if last {
            return Ok(());
        }
        controller.torque(&obs, kin, dt, &mut tau);
        stepping.apply(engine, kin, target, &tau, observer)?;
    }
}
