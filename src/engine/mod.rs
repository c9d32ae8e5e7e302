//! Physics engines that simulate an [`Arm`](crate::model::Arm) under joint
//! torques. The driver and the controllers see only this trait, so the ODE arm
//! and the pure-Rust rigid-body engine plug into the same place.

pub mod ode_arm;
pub mod rigid;

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use ode_arm::{OdeArm, Stepper};
pub use rigid::{Integrator, PlanarChain, RigidArm};

/// An engine failed to build or to step.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EngineError {
    /// A value was rejected before reaching ODE.
    #[error(transparent)]
    Ode(#[from] crate::ode::OdeError),
    /// Any other engine failure.
    #[error("{0}")]
    Other(String),
}

/// Which engine runs the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// The Open Dynamics Engine, as MatODE used it.
    Ode,
    /// The pure-Rust reduced-coordinate rigid-body engine (module `rigid`), with
    /// the integrator of `sim.integrator`.
    Rigid,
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
    /// Joint angles (rad, SPEC.md section 2 convention: theta_1 from the
    /// downward vertical, the others relative to the parent; not wrapped).
    fn angles(&self, out: &mut [f64]);
    /// Joint rates (rad/s).
    fn rates(&self, out: &mut [f64]);
    /// Advances by one physics step of `dt` (s) with joint torques `tau` (N m)
    /// applied over the step: +tau_i on segment i, -tau_i on its parent.
    fn step(&mut self, tau: &[f64], dt: f64) -> Result<(), EngineError>;
}
