//! The paper's replication end to end (`reach replicate`): PD and tacit
//! learning on each engine asked for, their time series, Table I and
//! summary, then the claims, the figures and report.md drawn from the first
//! engine's series (ODE when it ran).
//!
//! Every check that can fail runs first ([`check_outputs`]: the figures'
//! joint count, and every output name free or a regular file). Then the
//! whole set is built in a staging folder beside the output folder
//! ([`crate::io::staging`]) and swapped in by one atomic exchange at the
//! end, keeping what the old folder held that is not a replication's
//! output (such as `results/calibrated/`). After a failure, a kill or a
//! full disk the folder is wholly the old set or wholly the new one.

use std::path::Path;

use serde::Serialize;
use thiserror::Error;

use crate::analysis::claims::Claim;
use crate::analysis::JudgedRuns;
use crate::config::{Config, ValidConfig};
use crate::experiment::text::engine_label;
use crate::experiment::{self, RunError, RunResult, TableRow};
use crate::io::{write_atomic, OutputError, PendingFile, SeriesError, StagedFolder};
use crate::report::provenance::Provenance;
use crate::report::{self, ReportError};
use crate::sim::control::ControllerKind;
use crate::sim::engine::EngineKind;
use crate::sim::series::Series;
use crate::study::{self, assess::Assessment};

/// Why a replication did not complete.
#[derive(Debug, Error)]
pub enum ReplicateError {
    /// One of the simulations failed (nothing was renamed into place).
    #[error("the {} run on {engine}: {source}", controller.name())]
    Run {
        /// The controller of the failed run.
        controller: ControllerKind,
        /// The engine, as printed ("ode", "rigid (sie)").
        engine: String,
        /// Why it failed.
        source: RunError,
    },
    /// ODE's configuration string, recorded in the summary, is unavailable.
    #[error(transparent)]
    Ode(#[from] ode::OdeError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A time series written could not be read back.
    #[error(transparent)]
    Series(#[from] SeriesError),
    /// The figures or the report could not be made.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// The file-name suffix of an engine's outputs: "" for ODE (pd.csv), `_rigid`
/// for the rigid engine (pd_rigid.csv).
pub fn suffix(engine: EngineKind) -> &'static str {
    match engine {
        EngineKind::Ode => "",
        EngineKind::Rigid => "_rigid",
    }
}

/// The names of the files a replication of `engines` writes in its folder.
pub fn output_names(engines: &[EngineKind], assess: bool) -> Vec<String> {
    let mut v = Vec::new();
    for &e in engines {
        let sfx = suffix(e);
        for base in ["pd", "tacit"] {
            v.push(format!("{base}{sfx}.csv"));
        }
        v.push(format!("table1{sfx}.csv"));
        v.push(format!("summary{sfx}.json"));
    }
    v.extend(["claims.json", "claims.md", "report.md"].map(String::from));
    if assess {
        v.extend(["assessment.md", "assessment.json"].map(String::from));
    }
    for f in report::figures::RUN_FIGURES
        .iter()
        .chain([&report::figures::ENERGY_FIGURE])
    {
        v.push(format!("{f}.png"));
        v.push(format!("{f}.svg"));
    }
    v
}

/// What [`replicate`] checks before anything runs: the figures need the
/// paper's 3 joints, and every output name in `out` must be free or a
/// regular file.
///
/// # Errors
///
/// [`ReplicateError::Report`] for another joint count,
/// [`ReplicateError::Output`] naming an output path that is not a regular
/// file.
pub fn check_outputs(
    config: &Config,
    engines: &[EngineKind],
    out: &Path,
    assess: bool,
) -> Result<(), ReplicateError> {
    let joints = config.arm.segments.len();
    if joints != 3 {
        return Err(ReplicateError::Report(ReportError::Figure(
            report::figures::FigureError::Runs(format!(
                "the figures need the paper's 3 joints; arm.segments has {joints} (use \
                 `reach run` for other arms)"
            )),
        )));
    }
    for name in output_names(engines, assess) {
        crate::io::check_destination(&out.join(name))?;
    }
    Ok(())
}

/// The most [`replicate`] of `config` on `engines` holds at once (bytes,
/// the process itself not counted), its assessment (when `assess`)
/// on `jobs` workers: the runs stream their series to their files and keep
/// only their cycles; then either the assessment's peak, or the first
/// engine's two series read back for the claims and figures, with the
/// figures' working copies (a time column and a pair of columns of one
/// series, 24 bytes a sample).
pub fn peak_bytes(config: &Config, engines: &[EngineKind], assess: bool, jobs: usize) -> u64 {
    use study::memory::{run_bytes, samples, series_bytes};
    let runs = run_bytes(config).saturating_mul(2 * engines.len() as u64);
    let report = series_bytes(config)
        .saturating_add(run_bytes(config))
        .saturating_mul(2)
        .saturating_add(samples(config).saturating_mul(24));
    let assessment = if assess {
        study::assess::peak_bytes(config, jobs)
    } else {
        0
    };
    runs.saturating_add(report.max(assessment))
}

/// One engine's share of a replication.
#[derive(Debug, Clone)]
pub struct EngineRuns {
    /// The engine.
    pub engine: EngineKind,
    /// PD, then tacit learning.
    pub results: [RunResult; 2],
    /// Table I of the two runs.
    pub table: Vec<TableRow>,
}

impl EngineRuns {
    /// The PD run.
    pub fn pd(&self) -> &RunResult {
        &self.results[0]
    }

    /// The tacit-learning run.
    pub fn tacit(&self) -> &RunResult {
        &self.results[1]
    }
}

/// What a replication made.
#[derive(Debug, Clone)]
pub struct Replication {
    /// Each engine's runs, in the order asked for.
    pub engines: Vec<EngineRuns>,
    /// C1-C7 judged on the first engine's runs.
    pub claims: Vec<Claim>,
    /// The assessment of the configuration on the first engine, when asked
    /// for.
    pub assessment: Option<Assessment>,
}

/// What a replication is about to do, for its caller to show: each
/// simulation, then the assessment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// One controller's run on one engine starts.
    Run {
        /// The controller.
        controller: ControllerKind,
        /// The engine.
        engine: EngineKind,
    },
    /// The assessment starts, after every simulation: `runs` simulations
    /// ([`study::assess::run_count`]) on `engine` and the other engine.
    Assessing {
        /// The engine assessed (the first engine asked for).
        engine: EngineKind,
        /// How many simulations the assessment runs.
        runs: usize,
    },
}

/// summary.json.
#[derive(Serialize)]
struct Summary<'a> {
    /// Where the results came from (the program's version and commit,
    /// libode's version and ODE's configuration).
    versions: &'a Provenance,
    config: &'a Config,
    table1: &'a [TableRow],
    pd: &'a RunResult,
    tacit: &'a RunResult,
    #[serde(skip_serializing_if = "Option::is_none")]
    assessment: Option<&'a Assessment>,
}

/// Runs the replication of `config` on `engines` into `out` (which must
/// exist), calling `progress` before each simulation ([`Progress::Run`])
/// and before the assessment ([`Progress::Assessing`]).
/// Writes `pd{suffix}.csv`, `tacit{suffix}.csv`, `table1{suffix}.csv` and
/// `summary{suffix}.json` per engine ([`suffix`]), then claims.json,
/// claims.md, the figures and report.md from the first engine's series.
/// With `assess`, the configuration is also assessed on the first engine
/// ([`crate::study::assess`]) into its summary, assessment.md,
/// assessment.json and report.md.
///
/// # Errors
///
/// A [`ReplicateError`]; after any failure `out` is as it was.
///
/// # Panics
///
/// If `engines` is empty.
pub fn replicate(
    config: &ValidConfig,
    engines: &[EngineKind],
    out: &Path,
    assess: bool,
    progress: &mut dyn FnMut(Progress),
) -> Result<Replication, ReplicateError> {
    assert!(!engines.is_empty(), "a replication needs an engine");
    check_outputs(config, engines, out, assess)?;
    // The whole set is built in a staging folder beside `out` and swapped
    // in at the end: `out` is wholly old or wholly new after any failure.
    let staged = StagedFolder::create(out, output_names(&EngineKind::ALL, true))?;
    let set = build(config, engines, assess, staged.path(), progress)?;
    staged.commit()?;
    Ok(set)
}

/// [`replicate`] into the staging folder `out`: every simulation first,
/// each series complete under an exclusive temporary name; then every
/// series renamed into place, the assessment, the tables and summaries,
/// and the report. A failure drops the pending files, which removes them.
fn build(
    config: &ValidConfig,
    engines: &[EngineKind],
    assess: bool,
    out: &Path,
    progress: &mut dyn FnMut(Progress),
) -> Result<Replication, ReplicateError> {
    let mut pending: Vec<PendingFile> = Vec::new();
    let mut runs = Vec::new();
    for &engine in engines {
        let results = simulate(config, engine, out, &mut pending, progress)?;
        runs.push((engine, results));
    }
    for p in pending {
        p.commit()?;
    }
    let assessment = if assess {
        progress(Progress::Assessing {
            engine: engines[0],
            runs: study::assess::run_count(config),
        });
        Some(assessment_of(config, engines[0])?)
    } else {
        None
    };
    let provenance = Provenance::current()?;
    let mut done = Vec::new();
    for (i, (engine, [pd, tacit])) in runs.into_iter().enumerate() {
        // The assessment is the first engine's, in its summary.
        let assessed = if i == 0 { assessment.as_ref() } else { None };
        let table = write_tables(config, engine, [&pd, &tacit], assessed, &provenance, out)?;
        done.push(EngineRuns {
            engine,
            results: [pd, tacit],
            table,
        });
    }
    // The report is drawn from the first engine's runs (ODE when it ran),
    // measured and judged from the series as they were written.
    let first = &done[0];
    let sfx = suffix(first.engine);
    let pd = Series::read(&out.join(format!("pd{sfx}.csv")))?;
    let tacit = Series::read(&out.join(format!("tacit{sfx}.csv")))?;
    let judged = JudgedRuns::of(&pd, &tacit, config);
    report::write_replication(
        out,
        config,
        &first.table,
        [&pd, &tacit],
        &judged,
        assessment.as_ref(),
        &provenance,
    )?;
    Ok(Replication {
        engines: done,
        claims: judged.claims,
        assessment,
    })
}

/// The assessment of `config` on `engine` (`reach assess`'s).
fn assessment_of(config: &ValidConfig, engine: EngineKind) -> Result<Assessment, ReplicateError> {
    study::assess::assess(config, engine, config.metrics.energy).map_err(|source| {
        ReplicateError::Run {
            controller: ControllerKind::Tacit,
            engine: format!("{} (the assessment)", engine_label(engine, config)),
            source,
        }
    })
}

/// Table I of one engine's PD and tacit `runs` (table1{sfx}.csv) and its
/// summary (summary{sfx}.json) in `out`; returns the table.
fn write_tables(
    config: &ValidConfig,
    engine: EngineKind,
    runs: [&RunResult; 2],
    assessment: Option<&Assessment>,
    provenance: &Provenance,
    out: &Path,
) -> Result<Vec<TableRow>, ReplicateError> {
    let sfx = suffix(engine);
    let [pd, tacit] = runs;
    let table = experiment::table1(config, pd, tacit);
    experiment::write_table1(&out.join(format!("table1{sfx}.csv")), &table)?;
    let summary = Summary {
        versions: provenance,
        config,
        table1: &table,
        pd,
        tacit,
        assessment,
    };
    let mut json = serde_json::to_vec_pretty(&summary).expect("the summary serialises");
    json.push(b'\n');
    write_atomic(&out.join(format!("summary{sfx}.json")), &json)?;
    Ok(table)
}

/// Runs PD and tacit on `engine`, each time series complete but pending
/// (recorded in `pending`, renamed into place by the caller).
fn simulate(
    config: &ValidConfig,
    engine: EngineKind,
    out: &Path,
    pending: &mut Vec<PendingFile>,
    progress: &mut dyn FnMut(Progress),
) -> Result<[RunResult; 2], ReplicateError> {
    let sfx = suffix(engine);
    let mut run = |kind: ControllerKind| -> Result<RunResult, ReplicateError> {
        progress(Progress::Run {
            controller: kind,
            engine,
        });
        let done = out.join(format!("{}{sfx}.csv", kind.name()));
        // The series is left under its temporary name until the whole set
        // is complete: dropped on a failure, which removes it.
        let (r, file) =
            study::pending::run_pending(config, kind, engine, &done).map_err(|source| {
                ReplicateError::Run {
                    controller: kind,
                    engine: engine_label(engine, config),
                    source,
                }
            })?;
        pending.push(file);
        Ok(r)
    };
    let pd = run(ControllerKind::Pd)?;
    let tacit = run(ControllerKind::Tacit)?;
    Ok([pd, tacit])
}
