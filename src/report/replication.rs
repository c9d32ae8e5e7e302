//! A replication's reports, written from what it computed
//! ([`ReplicationReport`]): claims.json and claims.md (the first learner
//! against the baseline; claims_LEARNER.json and .md for each further one),
//! the figures, report.md, verdict.md and, when assessed, assessment.md and
//! assessment.json. Nothing is judged here.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::figures::{self, Colormap, EnergyCurve, FigureError, PlotRun};
use super::replicated::{claims_stem, ReplicationReport};
use super::{assessment_md, claims_md, markdown, verdict_md};
use crate::analysis::measures::RunMeasures;
use crate::config::laws::Law;
use crate::io::{write_atomic, OutputError};
use crate::paper;
use crate::sim::series::Series;

/// Why a report could not be made.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Why a set of output files (tables and figures, such as the fidelity
/// study's or the extended experiments') could not be written.
#[derive(Debug, Error)]
pub enum WriteError {
    /// A file.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// ODE's configuration, stated in the report, is unavailable.
    #[error(transparent)]
    Ode(#[from] ode::OdeError),
}

/// Writes claims.json, claims.md (and each further learner's), the
/// figures, report.md and verdict.md into `dir`; with an assessment, also
/// assessment.md and assessment.json, and its section in report.md.
/// report.md ends with the provenance. Returns the files written.
///
/// # Errors
///
/// A [`ReportError`] when a figure cannot be drawn or a file cannot be
/// written.
pub fn write_replication(
    dir: &Path,
    r: &ReplicationReport<'_>,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    let mut write = |name: String, bytes: &[u8]| -> Result<(), ReportError> {
        let p = dir.join(name);
        write_atomic(&p, bytes)?;
        files.push(p);
        Ok(())
    };
    for (i, judged) in r.judged.iter().enumerate() {
        let stem = claims_stem(i, judged.learner_law());
        let mut json = serde_json::to_vec_pretty(judged).expect("the claims serialise");
        json.push(b'\n');
        write(format!("{stem}.json"), &json)?;
        let md = claims_md::markdown(&judged.claims, judged.laws);
        write(format!("{stem}.md"), md.as_bytes())?;
    }
    let laws: Vec<(Law, &Series)> = r
        .lineup
        .laws()
        .iter()
        .copied()
        .zip(r.series.iter().copied())
        .collect();
    let runs = PlotRun::of_laws(&laws);
    let period_s = 1.0 / r.config.target.frequency;
    let mut figures = figures::write_run_figures(&runs, period_s, dir, "")?;
    figures.extend(figures::write_energy_figure(&energy_curves(r), dir)?);
    if let Some(a) = r.assessment {
        let mut json = serde_json::to_vec_pretty(a).expect("the assessment serialises");
        json.push(b'\n');
        write("assessment.json".into(), &json)?;
        write(
            "assessment.md".into(),
            assessment_md::assessment_markdown(a, 1).as_bytes(),
        )?;
    }
    let report = markdown::report_markdown(r) + &r.provenance.markdown_line();
    write("report.md".into(), report.as_bytes())?;
    write(
        "verdict.md".into(),
        verdict_md::verdict_markdown(r.verdict).as_bytes(),
    )?;
    files.extend(figures);
    Ok(files)
}

/// The energy per cycle of each law's run, with the paper's Table I
/// column beside PD's and tacit learning's.
fn energy_curves<'a>(r: &'a ReplicationReport<'_>) -> Vec<EnergyCurve<'a>> {
    let energy = |m: &RunMeasures| m.cycles.iter().map(|c| (c.t_end, c.energy_j)).collect();
    let measures = r
        .judged
        .first()
        .map(|j| &j.baseline)
        .into_iter()
        .chain(r.judged.iter().map(|j| &j.learner));
    r.lineup
        .laws()
        .iter()
        .zip(measures)
        .enumerate()
        .map(|(i, (&law, m))| EnergyCurve {
            label: law.label(),
            cmap: if i == 0 {
                Colormap::Cool
            } else {
                Colormap::Jet
            },
            points: energy(m),
            paper: paper_column(law),
        })
        .collect()
}

/// The paper's Table I column of `law`, (t (s), E (J)): PD's and tacit
/// learning's; none for a law the paper did not run.
fn paper_column(law: Law) -> Vec<(f64, f64)> {
    let column = |pick: usize| {
        paper::TABLE1
            .iter()
            .map(|r| (r.0, if pick == 1 { r.1 } else { r.2 }))
            .collect()
    };
    if law == Law::PD {
        column(1)
    } else if law == Law::TACIT {
        column(2)
    } else {
        Vec::new()
    }
}
