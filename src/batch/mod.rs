//! Batch work over many runs: parameter [`sweep`]s (on one machine, or
//! sharded over many and merged), the [`calibrate`]d gains and the
//! [`fidelity`] study, and the least-energy bound of the task
//! ([`optimal`]), all drawing from the one deterministic generator of
//! [`rng`]. The two searches share their space, optimiser, limits, error
//! type and checks ([`search`]).

pub mod calibrate;
pub mod fidelity;
pub mod optimal;
pub mod rng;
pub mod search;
pub mod sweep;
