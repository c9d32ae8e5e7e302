//! The study's search: the random phase, the local searches, the
//! shortlist and its confirmation, and the out-of-sample fits (the steps of
//! [`super`]'s documentation).
//!
//! `steps.rs` reads as those steps in order (`run_study`), each a file of
//! its own: the random phase (`random.rs`), the local searches
//! (`local.rs`), the global searches and the power test (`global.rs`), the
//! shortlist and everything run on the confirmation engine (`confirm.rs`);
//! they share the regimes' spaces and base configurations and the progress
//! counter through a `Context` (`context.rs`), and pool their runs into the
//! lanes through a `Runner` (`runner.rs`).

mod confirm;
mod context;
mod global;
mod local;
mod random;
mod runner;
mod sensitivity;
mod steps;

pub(super) use steps::{run_power_test, run_study};
