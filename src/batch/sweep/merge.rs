//! Joining the folders of a sweep's shards into one folder whose summary is
//! the one a single-machine sweep writes.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use super::error::SweepError;
use super::plan::Plan;
use super::record::{read_plan, read_record, record_path, write_plan};
use super::shard::Shard;
use super::summary::write_summary;
use crate::io::staging::Owned;
use crate::io::{write_atomic, OutputError, StagedFolder};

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
    // The merged folder is swapped in whole (wholly old or new after any
    // failure): taken, checked and locked before anything is read.
    let owned = Owned::from(vec!["sweep.json".to_string(), "summary.csv".to_string()])
        .with_folders(&["runs"]);
    let staged = StagedFolder::create(out, owned)?;
    let mut plan: Option<Plan> = None;
    for dir in inputs {
        let file = read_plan(dir)?;
        match &plan {
            None => plan = Some(file.plan),
            Some(p) if *p != file.plan => {
                return Err(SweepError::Records(format!(
                    "{} holds a different sweep from {}: only shards of one sweep merge",
                    crate::sim::param::shown(&dir),
                    crate::sim::param::shown(&inputs[0])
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
    // The code each record was made by: shards of different code are not
    // one sweep.
    let mut versions: BTreeMap<String, &Path> = BTreeMap::new();
    for r in &plan.runs {
        if !copied.insert(r.id.as_str()) {
            continue;
        }
        if let Some((src, rec)) = sources
            .iter()
            .find_map(|s| read_record(s, &r.id).map(|rec| (*s, rec)))
        {
            // A record changed since it was written is not merged (one of
            // this code without its checksum was changed too).
            let unchecked =
                rec.checksum.is_empty() && rec.code_version != super::record::code_version();
            if !rec.intact() && !unchecked {
                return Err(SweepError::Records(format!(
                    "merge: {} does not match its checksum (changed since it was written): run \
                     its shard again with --resume; nothing was written",
                    crate::sim::param::shown(&record_path(src, &r.id))
                )));
            }
            versions.entry(rec.code_version).or_insert(src);
            records.push((src, r.id.as_str()));
        }
    }
    if versions.len() > 1 {
        let listed: Vec<String> = versions
            .iter()
            .take(3)
            .map(|(v, dir)| format!("{v} (in {})", crate::sim::param::shown(&dir)))
            .collect();
        return Err(SweepError::Records(format!(
            "merge: the records were made by {} versions of the code: {}; rerun the older \
             shards with this build (`reach sweep --resume` reruns records of other code); \
             nothing was written",
            versions.len(),
            listed.join(", ")
        )));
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
    // Every record was read back whole before this: only now is the new
    // set made, in the staging folder.
    let new = staged.path();
    std::fs::create_dir_all(new.join("runs")).map_err(|source| OutputError::CreateDir {
        dir: new.to_path_buf(),
        source,
    })?;
    for (src, id) in records {
        let from = record_path(src, id);
        let bytes = std::fs::read(&from).map_err(|e| {
            SweepError::Records(format!(
                "cannot read {}: {e}",
                crate::sim::param::shown(&from)
            ))
        })?;
        write_atomic(&record_path(new, id), &bytes)?;
    }
    write_plan(new, &plan, Shard::ALL)?;
    let failed = write_summary(new, &plan, Shard::ALL, &[new])?;
    staged.commit()?;
    Ok(MergeReport {
        runs: plan.runs.len(),
        failed,
    })
}
