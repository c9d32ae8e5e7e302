//! Joining the folders of a sweep's shards into one folder whose summary is
//! the one a single-machine sweep writes.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use super::plan::Plan;
use super::record::{read_plan, read_record, record_path, write_plan};
use super::shard::Shard;
use super::summary::write_summary;
use super::SweepError;
use crate::io::{write_atomic, OutputError};

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// Rows of the merged summary.
    pub runs: usize,
    /// Rows whose status is not ok.
    pub failed: usize,
}

/// Joins the folders of a sweep's shards into `out`: one plan (they must all
/// hold the same), every record, and the summary of the whole sweep,
/// identical to that of a sweep run in one go. Every run must have a record
/// in one of the inputs.
///
/// # Errors
///
/// [`SweepError::Records`] for no inputs, folders of different sweeps, or a
/// run without a record (checked before anything is written);
/// [`SweepError::Output`] when the merged folder cannot be written.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeReport, SweepError> {
    if inputs.is_empty() {
        return Err(SweepError::Records("merge: no input folders".into()));
    }
    let mut plan: Option<Plan> = None;
    for dir in inputs {
        let file = read_plan(dir)?;
        match &plan {
            None => plan = Some(file.plan),
            Some(p) if *p != file.plan => {
                return Err(SweepError::Records(format!(
                    "{} holds a different sweep from {}: only shards of one sweep merge",
                    dir.display(),
                    inputs[0].display()
                )))
            }
            Some(_) => {}
        }
    }
    let plan = plan.expect("at least one input");
    let sources: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    // Check first, so that a missing shard writes nothing.
    let mut copied = HashSet::new();
    let mut records = Vec::new();
    for r in &plan.runs {
        if !copied.insert(r.id.as_str()) {
            continue;
        }
        if let Some((src, _)) = sources
            .iter()
            .find_map(|s| read_record(s, &r.id).map(|rec| (*s, rec)))
        {
            records.push((src, r.id.as_str()));
        }
    }
    if records.len() < copied.len() {
        let missing: Vec<&str> = copied
            .iter()
            .copied()
            .filter(|id| !records.iter().any(|(_, r)| r == id))
            .collect();
        let mut missing = missing;
        missing.sort_unstable();
        return Err(SweepError::Records(format!(
            "merge: {} run(s) have no complete record in the inputs, of {} (such as {}): a \
             shard is missing or incomplete; nothing was written",
            missing.len(),
            copied.len(),
            missing
                .iter()
                .take(3)
                .copied()
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    // Every record was read back whole before this: only now is `out` made.
    std::fs::create_dir_all(out.join("runs")).map_err(|source| OutputError::CreateDir {
        dir: out.to_path_buf(),
        source,
    })?;
    for (src, id) in records {
        let from = record_path(src, id);
        let to = record_path(out, id);
        if from != to {
            let bytes = std::fs::read(&from)
                .map_err(|e| SweepError::Records(format!("cannot read {}: {e}", from.display())))?;
            write_atomic(&to, &bytes)?;
        }
    }
    write_plan(out, &plan, Shard::ALL)?;
    let failed = write_summary(out, &plan, Shard::ALL, &[out])?;
    Ok(MergeReport {
        runs: plan.runs.len(),
        failed,
    })
}
