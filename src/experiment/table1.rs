//! Table I: the energy of the cycle ending at each of the configured times,
//! PD beside tacit, beside the paper's where the paper has the time.

use std::path::Path;

use serde::Serialize;

use super::RunResult;
use crate::config::Config;
use crate::io::{write_csv, OutputError};
use crate::paper;
use crate::sim::metrics::window_ending_at;

/// One row of Table I: the energy of the window ending at `time_s`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRow {
    /// The end of the window (s).
    pub time_s: f64,
    /// PD's energy E of the window (J), if the run reached it.
    pub pd_j: Option<f64>,
    /// Tacit learning's energy E of the window (J), if the run reached it.
    pub tacit_j: Option<f64>,
    /// The paper's PD value (J), where Table I has the time.
    pub paper_pd_j: Option<f64>,
    /// The paper's tacit value (J), where Table I has the time.
    pub paper_tacit_j: Option<f64>,
}

/// Table I from a PD run and a tacit run, at the configured times, beside the
/// paper's values where the paper has the time, in the configuration's
/// reading of the energy (`metrics.energy`).
pub fn table1(config: &Config, pd: &RunResult, tacit: &RunResult) -> Vec<TableRow> {
    let dt = config.sample_period();
    let scale = config.metrics.energy.scale(1.0 / config.target.frequency);
    config
        .metrics
        .table_times
        .iter()
        .map(|&t| {
            let paper = paper::table1_at(t);
            TableRow {
                time_s: t,
                pd_j: window_ending_at(&pd.cycles, t, dt).map(|c| scale * c.energy_j),
                tacit_j: window_ending_at(&tacit.cycles, t, dt).map(|c| scale * c.energy_j),
                paper_pd_j: paper.map(|r| r.1),
                paper_tacit_j: paper.map(|r| r.2),
            }
        })
        .collect()
}

/// Writes Table I as CSV: `time_s,pd_j,tacit_j,paper_pd_j,paper_tacit_j`;
/// a missing value is an empty field.
///
/// # Errors
///
/// An [`OutputError`] naming the file (which then does not appear).
pub fn write_table1(path: &Path, rows: &[TableRow]) -> Result<(), OutputError> {
    write_csv(path, |w| {
        w.write_record(["time_s", "pd_j", "tacit_j", "paper_pd_j", "paper_tacit_j"])?;
        let cell = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
        for r in rows {
            w.write_record([
                format!("{}", r.time_s),
                cell(r.pd_j),
                cell(r.tacit_j),
                cell(r.paper_pd_j),
                cell(r.paper_tacit_j),
            ])?;
        }
        Ok(())
    })
}
