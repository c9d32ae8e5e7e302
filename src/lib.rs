//! Reference replication of Hayashibe & Shimoda, "Emergence of Motor Synergy in
//! Vertical Reaching Task via Tacit Learning": a 3-joint planar arm simulated in
//! the Open Dynamics Engine learns to track a vertical target by tacit learning.
//! The model and the readings of what the paper leaves open are described in
//! `docs/model.md`.
//!
//! # The face of the library
//!
//! What a user of the library calls is re-exported here, at the root:
//!
//! - the configuration: [`Config`] (every parameter, as TOML; presets,
//!   files and `--set` overrides) and [`ValidConfig`], the checked
//!   configuration that everything which runs takes; their errors,
//!   [`ConfigError`] and [`ParameterError`] (a value out of range, naming
//!   its key);
//! - one run: [`run`] with [`RunOptions`] (limits, an observer, a series
//!   file), giving a [`RunResult`] (per-cycle metrics); the run's
//!   controller and engine are the configuration's ([`ControllerKind`],
//!   [`EngineKind`], chosen with [`ValidConfig::for_run`]);
//! - its time series, [`Series`], recorded in memory or read from a CSV;
//! - Table I of a PD run and a tacit run, [`table1()`];
//! - the paper end to end, [`replicate()`] into a folder, telling its
//!   caller what it starts ([`replication::Progress`]);
//! - the claims judged from two recorded runs, [`judge_claims`] of their
//!   [`RunMeasures`], giving [`Claim`]s and their [`Verdict`]s;
//! - the assessment of a configuration, [`assess()`], giving an
//!   [`Assessment`];
//! - the joint-torque decomposition of a recorded run, [`decompose`],
//!   giving a [`Decomposition`].
//!
//! ```no_run
//! use tacit_reach::{Config, ControllerKind, EngineKind, RunOptions, Series};
//!
//! let config = Config::load_preset("paper", None, &["sim.duration=6".into()])?;
//! let pd = config.for_run(ControllerKind::Pd, EngineKind::Rigid);
//! let mut series = Series::with_capacity(3, pd.timing().samples());
//! let result = tacit_reach::run(&pd, RunOptions::new().observe(&mut series))?;
//! println!("{} cycles, {} rows", result.cycles.len(), series.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The modules below are public so that the command-line tool, the tests
//! and the benchmarks can reach every part; beyond the items re-exported
//! here they are internal: documented, but free to change between versions.
//!
//! # The pipeline
//!
//! The modules are listed in the order of the pipeline, and each may use only
//! those above it (a test, `tests/layout.rs`, checks every `use crate::`,
//! and the rules below):
//!
//! 1. [`paper`]: the paper's own numbers (Table I, the 1.25 ratio) and the
//!    thresholds of our verdict rules. Uses nothing.
//! 2. [`sim`]: the simulation core: the arm ([`sim::model`]), what a
//!    controller may know of it ([`sim::kinematics`]), the task
//!    ([`sim::target`]), PD and tacit learning ([`sim::control`]), the
//!    engines ([`sim::engine`]: ODE through the `ode` crate, and the pure-Rust
//!    rigid engine), the fixed-step [`sim::driver`], the per-cycle
//!    [`sim::metrics`] and the in-memory time series ([`sim::series`]). It
//!    reads no file and knows no command line, plot or report; its errors
//!    are its own types.
//! 3. [`config`]: every parameter as TOML, the presets, `--set` overrides
//!    and validation, once, into a [`ValidConfig`].
//! 4. [`analysis`]: pure functions of recorded data: the claim measures,
//!    the claims C1-C7 judged by written rules, the torque decomposition and
//!    C8, the statistics they share. It runs no simulation and touches no
//!    file.
//! 5. [`io`]: output files that are complete or absent, and the time
//!    series written and read.
//! 6. [`experiment`]: one run end to end (a validated configuration in,
//!    per-cycle metrics and optionally the series out): the one entry point
//!    [`experiment::run`]; and Table I.
//! 7. [`study`]: what runs simulations to answer a question about a
//!    configuration: its evaluation, its assessment, the engines'
//!    cross-validation and the experiments beyond the paper.
//! 8. [`batch`]: many runs: parameter sweeps (sharded, resumable, merged),
//!    and the searches (the calibration of the gains, the fidelity study)
//!    on their shared space, optimisers and limits ([`batch::search`]).
//! 9. [`report`]: every report rendered and written: the replication's
//!    claims, figures and report.md, the assessment, the fidelity study's
//!    and the extended experiments' files. It judges nothing.
//! 10. [`replication`]: `reach replicate`, the paper end to end.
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
pub mod study;

pub mod batch;
pub mod report;

pub mod replication;

pub use analysis::claims::{evaluate as judge_claims, Claim, Verdict};
pub use analysis::measures::RunMeasures;
pub use analysis::torques::{decompose, Decomposition};
pub use config::{Config, ConfigError, ValidConfig};
pub use experiment::{run, table1, RunError, RunOptions, RunResult, TableRow};
pub use replication::{replicate, ReplicateError, Replication};
pub use sim::control::ControllerKind;
pub use sim::engine::EngineKind;
pub use sim::param::ParameterError;
pub use sim::series::Series;
pub use study::assess::{assess, Assessment};
