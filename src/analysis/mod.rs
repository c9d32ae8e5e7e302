//! What the runs show: the claim measures of a recorded run ([`measures`]),
//! the claims C1-C7 judged from them by written rules ([`claims`]), the
//! torque decomposition ([`torques`]) and claim C8 on it ([`compensation`]), and the
//! cross-validation of the rigid engine against ODE ([`xval`]).

pub mod assess;
pub mod claims;
pub mod compensation;
pub mod evaluation;
pub mod margins;
pub mod measures;
pub mod motion;
pub mod torques;
pub mod xval;

pub use claims::{evaluate, Claim, Verdict};
pub use measures::RunMeasures;
