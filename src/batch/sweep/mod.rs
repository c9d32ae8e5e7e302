//! Batch runs: a sweep specification (a base configuration and axes over any
//! configuration keys) expands into a list of runs in a defined order; the
//! runs go in parallel on a local pool of worker threads, each with its own
//! physics world; every finished run leaves a record, written atomically, so
//! that a killed sweep resumes where it stopped; a sweep may be split into
//! shards run on different machines and merged afterwards. `summary.csv` is
//! always assembled from the records in run order, so its bytes depend only on
//! the specification, never on the number of workers, the shards or the
//! interruptions.
//!
//! # Specification (TOML)
//!
//! ```toml
//! description = "k against C"      # optional, free text
//! controllers = "both"             # "pd", "tacit", "both" or a list; default "both"
//!
//! [base]                           # all optional
//! preset = "paper"                 # a built-in preset (crate::config::PRESETS)
//! file = "my-config.toml"          # a configuration file, relative to this file
//! set = ["sim.duration=20"]        # `--set` overrides, applied last
//! [base.config]                    # an inline configuration, merged after `file`
//! sim = { control_period = 0.001 }
//!
//! [[axis]]                         # a list of values
//! key = "controller.k"
//! values = [50.0, 100.0, 200.0]
//!
//! [[axis]]                         # a range: start, stop (inclusive), step
//! key = "controller.c"             # a number on a per-joint array sets every joint
//! start = 0.5
//! stop = 2.0
//! step = 0.5                       # with log = true, step is a ratio
//!
//! [[axis]]                         # count values from start to stop (log: geometric)
//! key = "controller.b"
//! start = 0.1
//! stop = 10.0
//! count = 5
//! log = true
//! ```
//!
//! Without `[sample]`, the runs are the cartesian product of the axes: the
//! first axis varies slowest, then the controllers (innermost, so the PD and
//! tacit runs of one point are adjacent). With `[sample]` (`seed`, `count`),
//! the runs are `count` points drawn with a SplitMix64 generator seeded by
//! `seed` (the same on every platform), each point run with every controller:
//! a list or range axis draws one of its values uniformly, and an axis given
//! by `min` and `max` (only allowed here) draws uniformly in [min, max], or
//! log-uniformly with `log = true`, rounded to 6 significant digits. Range
//! values are rounded to 12 significant digits, so 0.1 steps print as 0.3,
//! not 0.30000000000000004.
//!
//! A run's identity is [`run_id`]: the FNV-1a 64-bit hash of the canonical
//! TOML text of its effective configuration (the controller and the engine
//! included), as 16 hex digits.
//!
//! # Output folder
//!
//! - `sweep.json`: the plan (every run's index, id, controller, engine and
//!   parameters) and the shard this folder ran.
//! - `runs/<id>.json`: one [`RunRecord`] per completed run (ok or failed).
//! - `summary.csv`: one row per run of this folder's shard, in run order.
//! - `series/<id>.csv`: the time series, only with `series`.
//!
//! The files: the specification (`spec.rs`) expanded into the plan
//! (`plan.rs`, `points.rs`), the run of a shard (`run.rs`), each run's
//! record (`record.rs`), the summary (`summary.rs`), shards and their
//! merge (`shard.rs`, `merge.rs`), progress (`progress.rs`) and the
//! errors (`error.rs`).

/// Returns [`SweepError::Spec`] with a formatted message (the submodules'
/// `bail!`).
macro_rules! spec_bail {
    ($($arg:tt)*) => {
        return Err($crate::batch::sweep::SweepError::Spec(format!($($arg)*)))
    };
}

mod error;
mod merge;
mod plan;
mod points;
mod progress;
mod record;
mod run;
mod shard;
mod spec;
mod summary;

pub use error::SweepError;
pub use merge::{merge, MergeReport};
pub use plan::{id_of, run_id, Plan, PlannedRun};
pub use progress::Progress;
pub use record::{checksum, read_plan, read_record, PlanFile, RunRecord};
pub use run::{run, Options, Report};
pub use shard::{Shard, ShardError};
pub use spec::MAX_RUNS;
pub use spec::{AxisSpec, BaseSpec, SampleSpec, SweepSpec};
pub use summary::summary_header;
