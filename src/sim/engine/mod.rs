//! Physics engines that simulate an [`Arm`] under
//! joint torques. The driver and the controllers see only the [`Engine`]
//! trait, so the ODE arm ([`ode_arm`]) and the pure-Rust rigid-body engine
//! ([`rigid`], on the chain dynamics of [`dynamics`]) plug into the same
//! place.

pub mod dynamics;
pub mod ode_arm;
pub mod planar3;
pub mod rigid;

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use dynamics::{MechanicalEnergy, PlanarChain};
pub use ode_arm::{OdeArm, OdeSettings, Stepper};
pub use rigid::{Integrator, RigidArm};

use super::kinematics::{Kinematics, Pose};
use super::model::Arm;
use super::param::ParameterError;

/// An engine failed to build or to step.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EngineError {
    /// A value was rejected before reaching ODE.
    #[error(transparent)]
    Ode(#[from] ode::OdeError),
    /// The arm is one this engine cannot simulate.
    #[error(transparent)]
    Arm(#[from] ParameterError),
    /// The rigid engine's gravity (m/s^2) is not finite.
    #[error("rigid engine: gravity {0:?} must be finite")]
    NonFiniteGravity([f64; 2]),
    /// A step was given a torque per joint of another arm.
    #[error("rigid engine: {torques} torques for {joints} joints")]
    TorqueCount {
        /// Torques given.
        torques: usize,
        /// Joints of the arm.
        joints: usize,
    },
    /// A step size (s) that is not finite and positive.
    #[error("rigid engine: step {0} s must be finite and positive")]
    InvalidStep(f64),
    /// A torque (N m) that is not finite.
    #[error("rigid engine: torque tau{joint} = {value} is not finite")]
    NonFiniteTorque {
        /// The joint, from 1.
        joint: usize,
        /// The torque (N m).
        value: f64,
    },
    /// The mass matrix at angles `q` (rad) is not positive definite (never
    /// for a valid arm; a sign of a non-finite state).
    #[error("rigid engine: the mass matrix at q = {q:?} is not positive definite")]
    SingularMassMatrix {
        /// The joint angles (rad).
        q: Vec<f64>,
    },
}

/// Which engine runs the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// The Open Dynamics Engine, as MatODE used it.
    Ode,
    /// The pure-Rust reduced-coordinate rigid-body engine (module `rigid`), with
    /// the integrator of `sim.integrator`.
    Rigid,
}

impl EngineKind {
    /// Both engines, ODE first.
    pub const ALL: [EngineKind; 2] = [EngineKind::Ode, EngineKind::Rigid];
}

impl std::fmt::Display for EngineKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EngineKind::Ode => "ode",
            EngineKind::Rigid => "rigid",
        })
    }
}

/// A simulated arm: joint state out, joint torques in.
pub trait Engine {
    /// Number of joints.
    fn joints(&self) -> usize;
    /// Joint angles (rad, docs/model.md section 2 convention: theta_1 from the
    /// downward vertical, the others relative to the parent; not wrapped).
    fn angles(&self, out: &mut [f64]);
    /// Joint rates (rad/s).
    fn rates(&self, out: &mut [f64]);
    /// Sets `pose` to the posture at the current angles `theta` (as
    /// [`Engine::angles`] gave them), for the controller. The default asks
    /// the kinematics; an engine that already holds the posture's
    /// trigonometry (the rigid engine) hands over its own, so that it is
    /// computed once per step.
    fn pose(&self, kin: &Kinematics, theta: &[f64], pose: &mut Pose) {
        kin.set_pose(theta, pose);
    }
    /// Advances by one physics step of `dt` (s) with joint torques `tau` (N m)
    /// applied over the step: +tau_i on segment i, -tau_i on its parent.
    fn step(&mut self, tau: &[f64], dt: f64) -> Result<(), EngineError>;
    /// Gives the arm new mass properties (each segment's mass, centre of
    /// mass and inertia; the same segments and lengths) while it moves,
    /// keeping the joint angles and rates: a load taken in the hand
    /// ([`Arm::with_tip_load`](crate::sim::model::Arm::with_tip_load)).
    ///
    /// # Errors
    ///
    /// [`EngineError::Arm`] when `arm` has other segments or lengths than
    /// the running arm, or masses this engine cannot simulate.
    fn change_mass_properties(&mut self, arm: &Arm) -> Result<(), EngineError>;
}

/// Checks that `new` has the segments and lengths of `old` (a change of
/// mass properties must not change the kinematics).
pub(crate) fn check_same_kinematics(old: &[f64], new: &Arm) -> Result<(), EngineError> {
    if old != new.lengths() {
        return Err(EngineError::Arm(ParameterError::new(
            "arm.segments",
            format!("lengths {:?}", new.lengths()),
            format!("the running arm's lengths {old:?} (only masses may change)"),
        )));
    }
    Ok(())
}
