//! What a recorded run shows, as pure functions of its data (this module
//! runs no simulation: the [`crate::study`] layer does): the claim measures
//! ([`measures`]), the claims C1-C7 judged from them by written rules
//! ([`claims`]) and their margins ([`margins`]), a replication's two runs
//! judged ([`judged`]), the motion's readings
//! ([`motion`]), the torque decomposition ([`torques`]) and claim C8 on it
//! ([`compensation`]), what the learned torque is and how the hand's path
//! bends ([`learning`]), the impedance of the linearised closed loop
//! ([`impedance`]), and the statistics they share ([`stats`]).

pub mod claims;
pub mod compensation;
pub mod impedance;
pub mod judged;
pub mod learning;
pub mod margins;
pub mod measures;
pub mod motion;
pub mod stats;
pub mod torques;
pub mod verdict;

pub use claims::{evaluate, Claim, Verdict};
pub use judged::{judge_lineup, JudgedRuns};
pub use measures::RunMeasures;
