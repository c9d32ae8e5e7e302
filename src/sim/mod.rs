//! The simulation core: the arm and what a controller may know of it, the
//! task, the controllers, the physics engines, the fixed-step driver and the
//! measurements taken while running. It reads no file and knows no command
//! line, plot or report: every value arrives checked, as typed parameters,
//! and every failure leaves as one of its own error types.
//!
//! - [`model`]: the arm as a physical model ([`model::Arm`]), independent of
//!   any engine.
//! - [`kinematics`]: forward kinematics and the Jacobian, all a controller
//!   knows of the arm.
//! - [`target`]: the task, where the fingertip should be.
//! - [`control`]: PD control and tacit learning (the paper's eq. 1).
//! - [`engine`]: the physics engines behind one trait: ODE
//!   ([`engine::ode_arm`]) and the pure-Rust rigid engine ([`engine::rigid`],
//!   on the chain dynamics of [`engine::dynamics`]).
//! - [`driver`]: the fixed-step loop that joins them, with observers of every
//!   sample.
//! - [`metrics`]: the per-cycle measures, taken while running.
//! - [`series`]: the time series of a run, recorded in memory and replayed.
//! - [`ends`]: a run's series kept at its ends (its first and last cycles'
//!   rows, the other cycles' extents), what a search's record measures.
//! - [`param`]: the error of a parameter out of range.
//!
//! A controller never knows which engine runs it: the [`driver`] hands it an
//! observation and hands the engine its torques. (The batched engine's
//! lanes, `batched`, `lanes` and `trig`, are internal.)

#[doc(hidden)]
pub mod batched;
pub mod control;
pub mod driver;
pub mod ends;
pub mod engine;
pub mod kinematics;
#[doc(hidden)]
pub mod lanes;
pub mod metrics;
pub mod model;
pub mod param;
pub mod series;
pub mod target;
#[doc(hidden)]
pub mod trig;

pub use param::ParameterError;
