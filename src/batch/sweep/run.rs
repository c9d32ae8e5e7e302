//! A sweep's shard run ([`run`]): the folder claimed, the completed runs
//! kept on resume, the rest run on a pool of workers (the rigid engine's
//! four at a time in the lanes), each run's record written as it ends, and
//! the summary.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use super::error::SweepError;
use super::plan::{Plan, PlannedRun};
use super::progress::{Progress, Reporter};
use super::record::{
    self, read_plan, read_record, record_path, run_batch, run_one, write_plan, RunRecord,
};
use super::shard::Shard;
use super::summary::write_summary;
use crate::experiment::batched::shares_lanes;
use crate::io::kinds::check_folder;
use crate::io::lock::{self, FolderLock};
use crate::io::{check_destination, write_atomic, OutputError};
use crate::sim::lanes::LANES;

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
    let lock = lock::of_folder(out, lock::Access::Whole)?;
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
    let complete = pool.install(|| completed(plan, opts, &distinct))?;
    let kept = complete.iter().filter(|&&c| c).count();
    let todo: Vec<&PlannedRun> = distinct
        .iter()
        .zip(&complete)
        .filter(|(_, &c)| !c)
        .map(|(r, _)| *r)
        .collect();
    let ran = pool.install(|| run_todo(plan, opts, &todo))?;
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

/// Whether each of `runs` is complete in the folder already (only with
/// `opts.resume`): a record of the same configuration, by this code unless
/// `any_version`, matching its checksum, with its series when asked for.
/// Configurations are built when needed and dropped after: a sweep of a
/// million runs never holds a million configurations. Checked on the
/// current pool's workers, in order.
fn completed(plan: &Plan, opts: &Options, runs: &[&PlannedRun]) -> Result<Vec<bool>, SweepError> {
    let out = &opts.out;
    runs.par_iter()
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
                            crate::sim::param::shown(&record::record_path(out, &r.id))
                        );
                    }
                    same && intact
                }
                None => false,
            };
            Ok(matches
                && (!opts.series || out.join("series").join(format!("{}.csv", r.id)).exists()))
        })
        .collect()
}

/// Runs `todo` on the current pool's workers, each record saved as its run
/// ends, with the progress reported; how many ran (fewer with
/// `stop_after`).
fn run_todo(plan: &Plan, opts: &Options, todo: &[&PlannedRun]) -> Result<usize, SweepError> {
    let out = &opts.out;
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
    let results: Vec<Result<usize, SweepError>> = todo
        .par_chunks(chunk)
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
        .collect();
    reporter.lock().unwrap_or_else(|e| e.into_inner()).finish();
    results.into_iter().sum()
}
