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

/// Returns [`SweepError::Spec`] with a formatted message (the submodules'
/// `bail!`).
macro_rules! spec_bail {
    ($($arg:tt)*) => {
        return Err($crate::batch::sweep::SweepError::Spec(format!($($arg)*)))
    };
}

mod merge;
mod plan;
mod points;
mod progress;
mod record;
mod shard;
mod spec;
mod summary;

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;
use thiserror::Error;

pub use merge::{merge, MergeReport};
pub use plan::{id_of, run_id, Plan, PlannedRun};
pub use progress::Progress;
pub use record::{checksum, read_plan, read_record, PlanFile, RunRecord};
pub use shard::{Shard, ShardError};
pub use spec::MAX_RUNS;
pub use spec::{AxisSpec, BaseSpec, SampleSpec, SweepSpec};
pub use summary::summary_header;

use crate::experiment::batched::shares_lanes;
use crate::io::kinds::check_folder;
use crate::io::lock::{self, FolderLock};
use crate::io::{check_destination, write_atomic, OutputError};
use crate::sim::lanes::LANES;
use progress::Reporter;
use record::{record_path, run_batch, run_one, write_plan};
use summary::write_summary;

/// Why a sweep or a merge did not complete.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The specification, or a configuration it makes, is not valid
    /// (nothing has run).
    #[error("{0}")]
    Spec(String),
    /// A folder's records or plan are missing, malformed or of another
    /// sweep.
    #[error("{0}")]
    Records(String),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The worker threads could not start.
    #[error("cannot start the worker threads: {0}")]
    Pool(String),
}

/// `error` as a specification error, after `context` (`"axis controller.k:
/// ..."`).
fn in_context(context: &str, error: impl std::fmt::Display) -> SweepError {
    SweepError::Spec(format!("{context}: {error}"))
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct Options {
    /// The output folder.
    pub out: PathBuf,
    /// Worker threads (at least 1).
    pub jobs: usize,
    /// The share of the runs to do.
    pub shard: Shard,
    /// Keep the completed runs found in `out` and do only the rest.
    pub resume: bool,
    /// With `resume`, keep records made by other code too (by default a
    /// record whose `code_version` differs is run again).
    pub any_version: bool,
    /// Write each run's time series to `series/<id>.csv`.
    pub series: bool,
    /// Progress on stderr.
    pub progress: Progress,
    /// Stop after starting this many runs, without writing the summary (to
    /// test resumption: it leaves the folder as a kill would).
    pub stop_after: Option<usize>,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    /// Runs in this shard (rows of the summary).
    pub runs: usize,
    /// Distinct configurations among them.
    pub distinct: usize,
    /// Completed runs found and kept (`resume`).
    pub kept: usize,
    /// Runs done now.
    pub ran: usize,
    /// Runs of the summary whose status is not ok.
    pub failed: usize,
    /// Whether `stop_after` stopped the sweep before the end (no summary).
    pub stopped: bool,
}

/// Takes `out` for a sweep before any run, and leaves it consistent: the
/// folder's lock ([`FolderLock`], `PARENT/.NAME.reach-lock`, as a command
/// replacing the folder whole takes: a second sweep, a merge or a
/// replication into the same folder is refused); `runs/` and `series/` real folders (a planted
/// link would send the records elsewhere); `sweep.json` and `summary.csv`
/// regular files where they exist; a summary of another plan or shard
/// removed before the new plan is written, so that the two never disagree
/// (a killed sweep leaves the new plan, its records, and no summary).
fn claim_folder(out: &Path, plan: &Plan, opts: &Options) -> Result<FolderLock, SweepError> {
    let mkdir = |dir: PathBuf| {
        check_folder(&dir)?;
        std::fs::create_dir_all(&dir).map_err(|source| OutputError::CreateDir { dir, source })
    };
    mkdir(out.to_path_buf())?;
    // The same lock as a command replacing the folder whole takes (beside
    // it), so that neither can write while the other does.
    let named = std::fs::canonicalize(out).unwrap_or_else(|_| out.to_path_buf());
    let lock_path = lock::beside(&named).unwrap_or_else(|_| lock::inside(out));
    let lock = FolderLock::acquire(&lock_path, out)?;
    for name in ["sweep.json", "summary.csv"] {
        check_destination(&out.join(name))?;
    }
    mkdir(out.join("runs"))?;
    if opts.series {
        mkdir(out.join("series"))?;
    }
    let same_plan = read_plan(out).is_ok_and(|f| f.plan == *plan && f.shard == opts.shard);
    let summary = out.join("summary.csv");
    if !same_plan && summary.is_file() {
        std::fs::remove_file(&summary).map_err(|source| OutputError::Write {
            path: summary.clone(),
            source,
        })?;
    }
    write_plan(out, plan, opts.shard)?;
    Ok(lock)
}

/// Runs a sweep's share into `opts.out`, then writes `summary.csv`.
///
/// # Errors
///
/// [`SweepError::Output`] when a record, the plan or the summary cannot be
/// written, [`SweepError::Pool`] when the workers cannot start. A run that
/// fails is not an error: its record holds the failure.
pub fn run(plan: &Plan, opts: &Options) -> Result<Report, SweepError> {
    let out = &opts.out;
    let _lock = claim_folder(out, plan, opts)?;

    let mine: Vec<&PlannedRun> = plan
        .runs
        .iter()
        .filter(|r| opts.shard.owns(r.index))
        .collect();
    let mut seen = HashSet::new();
    let distinct: Vec<&PlannedRun> = mine
        .iter()
        .copied()
        .filter(|r| seen.insert(r.id.as_str()))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .thread_name(|i| format!("sweep-worker-{i}"))
        .build()
        .map_err(|e| SweepError::Pool(e.to_string()))?;
    // Configurations are built when needed and dropped after: a sweep of a
    // million runs never holds a million configurations. The records found
    // on --resume are checked against them on the workers (the order is
    // kept: collect preserves it).
    let complete: Vec<bool> = pool.install(|| {
        distinct
            .par_iter()
            .map(|r| -> Result<bool, SweepError> {
                let matches = match opts.resume.then(|| read_record(out, &r.id)).flatten() {
                    Some(rec) => {
                        let same = rec.config == plan.config(r)?.to_toml()
                            && (opts.any_version || rec.code_version == record::code_version());
                        // A record older than the checksum is kept only
                        // with any_version (it is of other code anyway).
                        let intact = rec.intact() || (opts.any_version && rec.checksum.is_empty());
                        if same && !intact {
                            crate::io::console::note_line!(
                                "note: {} does not match its checksum (changed since it was written); \
                                 running it again",
                                record::record_path(out, &r.id).display()
                            );
                        }
                        same && intact
                    }
                    None => false,
                };
                Ok(matches
                    && (!opts.series || out.join("series").join(format!("{}.csv", r.id)).exists()))
            })
            .collect::<Result<_, _>>()
    })?;
    let kept = complete.iter().filter(|&&c| c).count();
    let todo: Vec<&PlannedRun> = distinct
        .iter()
        .zip(&complete)
        .filter(|(_, &c)| !c)
        .map(|(r, _)| *r)
        .collect();

    let reporter = Mutex::new(Reporter::new(opts.progress, todo.len()));
    let started = AtomicUsize::new(0);
    let save = |run: &PlannedRun, record: &RunRecord| -> Result<(), SweepError> {
        let mut json = serde_json::to_vec_pretty(record).expect("a record serialises");
        json.push(b'\n');
        write_atomic(&record_path(out, &run.id), &json)?;
        reporter
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .finished(run, record);
        Ok(())
    };
    // Without series, four runs at a time, so that the rigid engine's go
    // batched (experiment::run_all; the same records), each batch's records
    // saved when it ends.
    let chunk = if opts.series { 1 } else { LANES };
    let results: Vec<Result<usize, SweepError>> = pool.install(|| {
        todo.par_chunks(chunk)
            .with_max_len(1)
            .map(|runs| {
                let k = started.fetch_add(runs.len(), Ordering::SeqCst);
                let allowed = match opts.stop_after {
                    Some(n) => runs.len().min(n.saturating_sub(k)),
                    None => runs.len(),
                };
                let runs = &runs[..allowed];
                // Runs that cannot share lanes go one by one, each record
                // saved as it completes (a kill loses one run's work).
                let mut lanes = Vec::new();
                for run in runs {
                    let config = plan.config(run)?;
                    if !opts.series && shares_lanes(&config) {
                        lanes.push((*run, config));
                    } else {
                        save(run, &run_one(run, &config, out, opts.series, plan.limits)?)?;
                    }
                }
                if !lanes.is_empty() {
                    let records = run_batch(&lanes, out, plan.limits)?;
                    for ((run, _), record) in lanes.iter().zip(records) {
                        save(run, &record)?;
                    }
                }
                Ok(runs.len())
            })
            .collect()
    });
    reporter.lock().unwrap_or_else(|e| e.into_inner()).finish();
    let mut ran = 0;
    for r in results {
        ran += r?;
    }
    let stopped = ran < todo.len();
    let mut report = Report {
        runs: mine.len(),
        distinct: distinct.len(),
        kept,
        ran,
        failed: 0,
        stopped,
    };
    if !stopped {
        report.failed = write_summary(out, plan, opts.shard, &[out.as_path()])?;
    }
    Ok(report)
}
