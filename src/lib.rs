//! Reference replication of Hayashibe & Shimoda, "Emergence of Motor Synergy in
//! Vertical Reaching Task via Tacit Learning": a 3-joint planar arm simulated in
//! the Open Dynamics Engine learns to track a vertical target by tacit learning.
//! The model and the readings of what the paper leaves open are described in
//! `docs/model.md`.
//!
//! # The pipeline
//!
//! The modules are listed in the order of the pipeline, and each may use only
//! those above it (a test, `tests/layout.rs`, checks every `use crate::`):
//!
//! 1. [`paper`]: the paper's own numbers (Table I, the 1.25 ratio) and the
//!    thresholds of our verdict rules. Uses nothing.
//! 2. [`sim`]: the simulation core: the arm ([`sim::model`]), what a
//!    controller may know of it ([`sim::kinematics`]), the task
//!    ([`sim::target`]), PD and tacit learning ([`sim::control`]), the
//!    engines ([`sim::engine`]: ODE through the `ode` crate, and the pure-Rust
//!    rigid engine), the fixed-step [`sim::driver`] and the per-cycle
//!    [`sim::metrics`]. It reads no file and knows no command line, plot or
//!    report; its errors are its own types.
//! 3. [`config`]: every parameter as TOML, the presets, `--set` overrides
//!    and validation.
//! 4. [`io`]: output files that are complete or absent, and the one
//!    time-series type, written and read.
//! 5. [`experiment`]: one run end to end (configuration in, per-cycle
//!    metrics and optionally the series out) and Table I.
//! 6. [`analysis`]: the claim measures of a recorded run, the claims C1-C7
//!    judged by written rules, and the cross-validation of the engines.
//! 7. [`report`]: claims.md, report.md and the figures.
//! 8. [`replication`]: `reach replicate`, the paper end to end.
//! 9. [`batch`]: parameter sweeps (sharded, resumable, merged) and the
//!    calibration of the gains.
//!
//! The command-line tool `reach` (`src/bin/reach/`) sits on top: one module
//! per subcommand, and a map from every error type to its exit status. All
//! `unsafe` code is in the `ode` crate, the safe wrapper over `ode-sys`.
//!
//! # A run without the rest
//!
//! The core is usable alone: build an arm, choose a controller and an engine,
//! and drive them (see [`sim::driver::run`] for a complete example).

// Numeric code indexes parallel per-joint arrays; index loops say so plainly.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod paper;
pub mod sim;

pub mod config;
pub mod io;

pub mod experiment;

pub mod analysis;
pub mod report;

pub mod replication;

pub mod batch;
