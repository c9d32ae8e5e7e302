//! Batch work over many runs: parameter [`sweep`]s (on one machine, or
//! sharded over many and merged) and the [`calibrate`]d gains, both drawing
//! from the one deterministic generator of [`rng`].

pub mod calibrate;
pub mod fidelity;
pub mod rng;
pub mod sweep;
