//! Reference replication of Hayashibe & Shimoda, "Emergence of Motor Synergy in
//! Vertical Reaching Task via Tacit Learning": a 3-joint planar arm simulated in
//! the Open Dynamics Engine learns to track a vertical target by tacit learning.
//! The model and the readings of what the paper leaves open are described in
//! `docs/model.md`; how the code is laid out, in `docs/architecture.md`.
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
//! - the control laws: [`Law`], a registered law by name (PD and tacit
//!   learning, [`Law::all`]), each a [`ControlLaw`] (the extension point:
//!   one file and one line, [`laws`]); a [`Lineup`] of laws to compare, a
//!   baseline and one or more learners;
//! - one run: [`run`] with [`RunOptions`] (limits, an observer, a series
//!   file), giving a [`RunResult`] (per-cycle metrics); the run's
//!   controller and engine are the configuration's ([`Law`],
//!   [`EngineKind`], chosen with [`ValidConfig::for_run`]);
//! - its time series, [`Series`], recorded in memory or read from a CSV;
//! - Table I of runs of several laws, [`table1_of`] ([`table1()`] of the
//!   paper's two), a [`TableRow`] per time;
//! - the paper end to end: a [`Plan`] checked before anything runs,
//!   [`compute`]d into a [`Replication`] (nothing written), or
//!   [`replicate()`]d into a folder, telling its caller what it starts
//!   ([`Progress`]);
//! - the claims judged from two recorded runs, [`judge_claims`] of their
//!   [`RunMeasures`], giving [`Claim`]s and their [`Verdict`]s;
//! - the assessment of a configuration, [`assess()`], giving an
//!   [`Assessment`];
//! - the joint-torque decomposition of a recorded run, [`decompose`],
//!   giving a [`Decomposition`];
//! - and the simulation core itself, [`sim`], for a run without the rest.
//!
//! ```no_run
//! use tacit_reach::{Config, EngineKind, Law, RunOptions, Series};
//!
//! let config = Config::load_preset("paper", None, &["sim.duration=6".into()])?;
//! let pd = config.for_run(Law::PD, EngineKind::Rigid);
//! let mut series = Series::with_capacity(3, pd.timing().samples());
//! let result = tacit_reach::run(&pd, RunOptions::new().observe(&mut series))?;
//! println!("{} cycles, {} rows", result.cycles.len(), series.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The pipeline
//!
//! The modules are public so that the command-line tool, the tests, the
//! benchmarks and the Python module can reach every part, but only [`sim`]
//! and [`laws`] are documented here: the rest is internal, free to change
//! between versions, and described in `docs/architecture.md`. In the order
//! of the pipeline, each using only those above it (`tests/layout.rs`
//! checks every `use crate::`): `paper` (the paper's numbers and our
//! verdict rules' thresholds), `sim` (the simulation core), `config` (every
//! parameter as TOML, and the control laws), `analysis` (pure functions of
//! recorded data: the claims, the verdicts), `io` (output files complete or
//! absent), `experiment` (one run end to end, and many in the batched
//! engine's lanes), `study` (what runs simulations to answer a question:
//! the assessment, the cross-validation, the experiments beyond the paper),
//! `batch` (sweeps and searches), `report` (every report rendered; it
//! judges nothing) and `replication` (`reach replicate`). All `unsafe` code
//! is in the `ode` crate, the safe wrapper over `ode-sys`.
//!
//! # A run without the rest
//!
//! The core is usable alone: build an arm, choose a controller and an engine,
//! and drive them (see [`sim::driver::run`] for a complete example).

// Numeric code indexes parallel per-joint arrays; index loops say so plainly.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

#[doc(hidden)]
pub mod paper;
pub mod sim;

#[doc(hidden)]
pub mod config;
#[doc(hidden)]
pub mod io;

#[doc(hidden)]
pub mod experiment;

#[doc(hidden)]
pub mod analysis;
#[doc(hidden)]
pub mod study;

#[doc(hidden)]
pub mod batch;
#[doc(hidden)]
pub mod report;

#[doc(hidden)]
pub mod replication;

pub use config::laws;

pub use analysis::claims::{evaluate as judge_claims, Claim, Verdict};
pub use analysis::measures::RunMeasures;
pub use analysis::torques::{decompose, Decomposition};
pub use config::laws::{ControlLaw, Law, Lineup};
pub use config::{Config, ConfigError, ValidConfig};
pub use experiment::{run, table1, table1_of, RunError, RunOptions, RunResult, TableRow};
pub use replication::{compute, replicate, Plan, Progress, ReplicateError, Replication};
pub use sim::engine::EngineKind;
pub use sim::param::ParameterError;
pub use sim::series::Series;
pub use study::assess::{assess, Assessment};
