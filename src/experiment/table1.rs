//! Table I: the energy of the cycle ending at each of the configured times,
//! one column per controller, beside the paper's PD and tacit values where
//! the paper has the time.

use std::path::Path;

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use super::RunResult;
use crate::config::laws::Law;
use crate::config::Config;
use crate::io::{write_csv, OutputError};
use crate::paper;
use crate::sim::metrics::window_ending_at;

/// One row of Table I: the energy of the window ending at `time_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The end of the window (s).
    pub time_s: f64,
    /// Each controller's energy E of the window (J), if its run reached it,
    /// in the order of the runs.
    pub energies: Vec<(Law, Option<f64>)>,
    /// The paper's PD value (J), where Table I has the time.
    pub paper_pd_j: Option<f64>,
    /// The paper's tacit value (J), where Table I has the time.
    pub paper_tacit_j: Option<f64>,
}

impl TableRow {
    /// `law`'s energy (J), if it ran and reached the window.
    pub fn energy(&self, law: Law) -> Option<f64> {
        self.energies
            .iter()
            .find(|(l, _)| *l == law)
            .and_then(|(_, e)| *e)
    }

    /// PD's energy (J), if PD ran and reached the window.
    pub fn pd_j(&self) -> Option<f64> {
        self.energy(Law::PD)
    }

    /// Tacit learning's energy (J), if it ran and reached the window.
    pub fn tacit_j(&self) -> Option<f64> {
        self.energy(Law::TACIT)
    }
}

impl Serialize for TableRow {
    /// `{"time_s", NAME_j for each controller, "paper_pd_j",
    /// "paper_tacit_j"}` (`pd_j`, `tacit_j`).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.energies.len() + 3))?;
        m.serialize_entry("time_s", &self.time_s)?;
        for (law, e) in &self.energies {
            m.serialize_entry(&column(*law), e)?;
        }
        m.serialize_entry("paper_pd_j", &self.paper_pd_j)?;
        m.serialize_entry("paper_tacit_j", &self.paper_tacit_j)?;
        m.end()
    }
}

/// The column of `law`'s energy: `pd_j`.
pub fn column(law: Law) -> String {
    format!("{}_j", law.name())
}

/// Table I from one run per controller (of one configuration), at the
/// configured times, beside the paper's values where the paper has the
/// time, in the configuration's reading of the energy (`metrics.energy`).
pub fn table1_of(config: &Config, runs: &[&RunResult]) -> Vec<TableRow> {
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
                energies: runs
                    .iter()
                    .map(|r| {
                        let e = window_ending_at(&r.cycles, t, dt).map(|c| scale * c.energy_j);
                        (r.controller, e)
                    })
                    .collect(),
                paper_pd_j: paper.map(|r| r.1),
                paper_tacit_j: paper.map(|r| r.2),
            }
        })
        .collect()
}

/// The times of `rows` at which some run has no energy: the windows the
/// runs lack (a run shorter than the time, or no cycle ending there),
/// whose cells read [`NOT_MEASURED`].
pub fn unmeasured_times(rows: &[TableRow]) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.energies.iter().any(|(_, e)| e.is_none()))
        .map(|r| r.time_s)
        .collect()
}

/// Table I from a PD run and a tacit run: the paper's comparison
/// ([`table1_of`] of the two).
pub fn table1(config: &Config, pd: &RunResult, tacit: &RunResult) -> Vec<TableRow> {
    table1_of(config, &[pd, tacit])
}

/// The text of a Table I cell a run did not measure: its window (the
/// complete cycle ending at the row's time) is not in the run, which ends
/// before the time or has no cycle ending there. A window only partly
/// inside the run is not measured either.
pub const NOT_MEASURED: &str = "not measured";

/// Writes Table I of the runs of `laws` as CSV: `time_s`, one `NAME_j`
/// column per controller (`pd_j,tacit_j`), `paper_pd_j,paper_tacit_j`. A
/// controller's energy the run did not measure is the text
/// [`NOT_MEASURED`]; a time the paper's table lacks is an empty field in
/// its columns. Every other field is a number.
///
/// # Errors
///
/// An [`OutputError`] naming the file (which then does not appear).
pub fn write_table1(path: &Path, laws: &[Law], rows: &[TableRow]) -> Result<(), OutputError> {
    write_csv(path, |w| {
        let mut header = vec!["time_s".to_string()];
        header.extend(laws.iter().map(|l| column(*l)));
        header.extend(["paper_pd_j".to_string(), "paper_tacit_j".to_string()]);
        w.write_record(&header)?;
        let cell = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
        let ours = |v: Option<f64>| v.map_or(NOT_MEASURED.to_string(), |x| format!("{x:.4}"));
        for r in rows {
            let mut record = vec![format!("{}", r.time_s)];
            record.extend(r.energies.iter().map(|(_, e)| ours(*e)));
            record.extend([cell(r.paper_pd_j), cell(r.paper_tacit_j)]);
            w.write_record(&record)?;
        }
        Ok(())
    })
}
