//! `summary.csv`: one row per run of a folder's shard, in run order,
//! assembled from the records, so that its bytes depend only on the
//! specification, never on the number of workers, the shards or the
//! interruptions.

use std::collections::HashMap;
use std::path::Path;

use super::error::SweepError;
use super::plan::Plan;
use super::record::{read_record, RunRecord};
use super::shard::Shard;
use crate::config::Config;
use crate::io::write_csv;
use crate::sim::metrics::{window_ending_at, CycleMetrics};

/// The summary's header for a plan.
pub fn summary_header(plan: &Plan) -> Vec<String> {
    let mut h: Vec<String> = ["index", "id"].map(String::from).to_vec();
    h.extend(plan.params.iter().cloned());
    h.extend(
        [
            "controller",
            "engine",
            "status",
            "cycles",
            "t_end_s",
            "energy_j",
            "work_abs_j",
            "work_pos_j",
            "rms_error_m",
            "vertical_displacement_m",
            "shoulder_torque_p2p_nm",
        ]
        .map(String::from),
    );
    for t in &plan.table_times {
        h.push(format!("energy_at_{t}s_j"));
    }
    for t in &plan.table_times {
        h.push(format!("work_abs_at_{t}s_j"));
    }
    h
}

/// Writes `summary.csv` in `out` for the shard's runs, reading each record
/// from the first of `sources` that holds it; returns the number of rows whose
/// status is not ok. Every run must have a record.
///
/// # Errors
///
/// [`SweepError::Records`] naming the runs without a complete record (a
/// shard missing or unfinished) or a malformed record, before anything is
/// written; [`SweepError::Output`] when the summary cannot be written.
pub(super) fn write_summary(
    out: &Path,
    plan: &Plan,
    shard: Shard,
    sources: &[&Path],
) -> Result<usize, SweepError> {
    let mut cache: HashMap<&str, RunRecord> = HashMap::new();
    let mut missing = Vec::new();
    for r in plan.runs.iter().filter(|r| shard.owns(r.index)) {
        if cache.contains_key(r.id.as_str()) {
            continue;
        }
        match sources.iter().find_map(|s| read_record(s, &r.id)) {
            Some(rec) => {
                cache.insert(&r.id, rec);
            }
            None => missing.push(r.index),
        }
    }
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(SweepError::Records(format!(
            "{} run(s) have no complete record (runs {}{}): is a shard missing or unfinished?",
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    // Every row first, so that a malformed record writes nothing.
    let mut failed = 0;
    let mut rows = Vec::new();
    {
        let num = |x: f64| format!("{x}");
        for r in plan.runs.iter().filter(|r| shard.owns(r.index)) {
            let rec = &cache[r.id.as_str()];
            if !rec.ok() {
                failed += 1;
            }
            let dt = toml::from_str::<Config>(&rec.config)
                .map(|c| c.sample_period())
                .map_err(|e| {
                    SweepError::Records(format!("record {}: malformed configuration: {e}", r.id))
                })?;
            let mut row = vec![r.index.to_string(), r.id.clone()];
            row.extend(r.params.iter().cloned());
            row.extend([
                r.controller.name().to_string(),
                r.engine.to_string(),
                rec.status.clone(),
                rec.cycles.len().to_string(),
            ]);
            match rec.cycles.last() {
                Some(c) => row.extend(c.reported().map(num)),
                None => row.extend(std::iter::repeat(String::new()).take(CycleMetrics::REPORTED)),
            }
            let cells: Vec<Option<&CycleMetrics>> = plan
                .table_times
                .iter()
                .map(|&t| window_ending_at(&rec.cycles, t, dt))
                .collect();
            row.extend(
                cells
                    .iter()
                    .map(|c| c.map(|c| num(c.energy_j)).unwrap_or_default()),
            );
            row.extend(
                cells
                    .iter()
                    .map(|c| c.map(|c| num(c.work_abs_j)).unwrap_or_default()),
            );
            rows.push(row);
        }
    }
    write_csv(&out.join("summary.csv"), |w| {
        w.write_record(summary_header(plan))?;
        for row in &rows {
            w.write_record(row)?;
        }
        Ok(())
    })?;
    Ok(failed)
}
