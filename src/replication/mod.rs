//! The paper's replication end to end (`reach replicate`): every law of a
//! lineup (PD and tacit learning by default) on each engine asked for, then
//! Table I, the claims of each learner against the baseline, C8, the
//! verdicts and the figures, from the first engine's series (ODE when it
//! ran).
//!
//! Three stages, each its own file: a [`Plan`] made once, which holds every
//! check that can fail before anything runs (`plan.rs`); the computation,
//! which returns the [`Replication`] and writes nothing ([`compute`], what
//! the Python module calls); and the writer, which builds the whole set in
//! a staging folder beside the output folder ([`crate::io::staging`]) and
//! swaps it in by one atomic exchange at the end ([`replicate`]), keeping
//! what the old folder held that is not a replication's output (such as
//! `results/calibrated/`). After a failure, a kill or a full disk the folder
//! is wholly the old set or wholly the new one.

mod compute;
mod plan;
mod write;

pub use compute::{compute, compute_until, EngineRuns, LawRun, Progress, Replication};
pub use plan::{output_names, peak_bytes, suffix, Plan, ReplicateError};
pub use write::{replicate, write};
