//! A replication written ([`write`]) and the whole command
//! ([`replicate`]): checked, computed, written into a staging folder and
//! swapped in.

use std::path::Path;

use super::compute::{compute, Progress, Replication, RunsByName, Summary};
use super::plan::{suffix, Plan, ReplicateError};
use crate::experiment;
use crate::io::{write_atomic, write_series, StagedFolder};
use crate::report::{self, ReplicationReport};

/// Replicates `plan` into its output folder ([`Plan::writing_to`], which
/// checked every output name there; its parent must exist), calling
/// `progress` before each simulation and before the assessment: the whole
/// set is computed ([`compute`]) and written ([`write`]) in a staging
/// folder beside the output folder, and swapped in at the end.
///
/// # Errors
///
/// A [`ReplicateError`] ([`ReplicateError::NoOutput`] for a plan without
/// an output folder); after any failure the folder is as it was.
pub fn replicate(
    plan: &Plan,
    progress: &mut dyn FnMut(Progress),
) -> Result<Replication, ReplicateError> {
    let out = plan.out().ok_or(ReplicateError::NoOutput)?;
    // The whole set is built in a staging folder beside `out` and swapped
    // in at the end: `out` is wholly old or wholly new after any failure.
    let staged = StagedFolder::create(out, Plan::owned_names())?;
    let rep = compute(plan, progress)?;
    write(&rep, staged.path())?;
    staged.commit()?;
    Ok(rep)
}

/// Writes `rep` into the folder `dir`: per engine each law's series
/// (`pd{suffix}.csv`, [`suffix`]), Table I (`table1{suffix}.csv`) and the
/// summary (`summary{suffix}.json`, the first engine's with the
/// assessment); then the first engine's claims, figures, report.md and
/// verdict.md ([`report::write_replication`]).
///
/// # Errors
///
/// A [`ReplicateError`] when a file cannot be written or a figure drawn.
pub fn write(rep: &Replication, dir: &Path) -> Result<(), ReplicateError> {
    let plan = &rep.plan;
    let config = plan.config();
    for (i, e) in rep.engines.iter().enumerate() {
        let sfx = suffix(e.engine);
        for r in &e.runs {
            write_series(&dir.join(format!("{}{sfx}.csv", r.law.name())), &r.series)?;
        }
        let table = dir.join(format!("table1{sfx}.csv"));
        experiment::write_table1(&table, plan.lineup().laws(), &e.table)?;
        // The assessment is the first engine's, in its summary.
        let summary = Summary {
            versions: &rep.provenance,
            config,
            table1: &e.table,
            runs: RunsByName(&e.runs),
            assessment: if i == 0 {
                rep.assessment.as_ref()
            } else {
                None
            },
        };
        let mut json = serde_json::to_vec_pretty(&summary).expect("the summary serialises");
        json.push(b'\n');
        write_atomic(&dir.join(format!("summary{sfx}.json")), &json)?;
    }
    let first = &rep.engines[0];
    let report = ReplicationReport {
        config,
        lineup: plan.lineup(),
        series: first.runs.iter().map(|r| &r.series).collect(),
        table: &first.table,
        judged: &rep.judged,
        verdict: &rep.verdict,
        assessment: rep.assessment.as_ref(),
        provenance: &rep.provenance,
    };
    report::write_replication(dir, &report)?;
    Ok(())
}
