//! What a sweep folder holds besides its summary: one record per completed
//! run (`runs/<id>.json`, written atomically, so that a killed sweep resumes
//! where it stopped) and the plan (`sweep.json`).

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::plan::{id_of, Plan, PlannedRun};
use super::shard::Shard;
use crate::batch::rng::fnv1a64;
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::experiment::{self, RunOptions};
use crate::io::{AtomicFile, OutputError};
use crate::sim::driver::DriverError;
use crate::sim::engine::EngineKind;
use crate::sim::metrics::{CycleLimits, CycleMetrics};

/// What a completed run leaves in `runs/<id>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run id ([`super::plan::run_id`] of `config`).
    pub id: String,
    /// The crate version that ran it.
    pub crate_version: String,
    /// The code that ran it: the crate version and a hash of the source
    /// that computes results (`code_version()` of this module); `--resume` reruns a record
    /// of other code. Empty in records older than the field.
    #[serde(default)]
    pub code_version: String,
    /// The engine that ran it: `ode <ODE's configuration string>` or
    /// `rigid <integrator>`. Empty in records older than the field.
    #[serde(default)]
    pub engine_identity: String,
    /// The controller.
    pub controller: Law,
    /// The engine.
    pub engine: EngineKind,
    /// `ok`, or the error that stopped the run.
    pub status: String,
    /// Wall-clock time of the run (s); not in the summary.
    pub wall_s: f64,
    /// Every complete cycle's metrics (none for a failed run).
    pub cycles: Vec<CycleMetrics>,
    /// The effective configuration, TOML (loadable by `--config`).
    pub config: String,
    /// [`checksum`] of the record's content: `--resume` runs again a record
    /// whose content no longer matches it (a metric changed by hand or by a
    /// damaged disk, which the id and the configuration do not show).
    /// Empty in records older than the field.
    #[serde(default)]
    pub checksum: String,
}

/// The code that makes a record: the crate version and the hash of the
/// source that computes results (recorded by build.rs).
pub fn code_version() -> String {
    format!(
        "{}+{}",
        env!("CARGO_PKG_VERSION"),
        env!("REACH_SOURCE_HASH")
    )
}

/// The identity of `engine` as it runs `config`.
pub fn engine_identity(engine: EngineKind, config: &Config) -> String {
    match engine {
        EngineKind::Ode => format!(
            "ode {} ({})",
            env!("REACH_LIBODE_VERSION"),
            ode::configuration().unwrap_or_else(|e| format!("configuration unavailable: {e}"))
        ),
        EngineKind::Rigid => format!(
            "rigid {}",
            serde_json::to_value(config.sim.integrator)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default()
        ),
    }
}

impl RunRecord {
    /// Whether the run finished without error.
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }

    /// Whether the record's content matches its [`checksum`] (false for a
    /// record without one).
    pub fn intact(&self) -> bool {
        !self.checksum.is_empty() && self.checksum == checksum(self)
    }
}

/// The checksum of a record: [`fnv1a64`] of its compact JSON with the
/// `checksum` field empty, as 16 hex digits (the hash of the run ids). Every
/// field is covered; the doubles are written and read back bit for bit
/// (serde_json's `float_roundtrip`), so a record read back hashes as it
/// was written.
pub fn checksum(record: &RunRecord) -> String {
    let unsummed = RunRecord {
        checksum: String::new(),
        ..record.clone()
    };
    let json = serde_json::to_vec(&unsummed).expect("a record serialises");
    format!("{:016x}", fnv1a64(&json))
}

/// The contents of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// Format version of this file.
    pub format: u32,
    /// The shard this folder holds.
    pub shard: Shard,
    /// The whole plan.
    pub plan: Plan,
}

pub(super) const PLAN_FORMAT: u32 = 1;

pub(super) fn record_path(out: &Path, id: &str) -> PathBuf {
    out.join("runs").join(format!("{id}.json"))
}

/// Reads a record; `None` when it is absent, unreadable, malformed, or not
/// the record of `id` (a run cut off leaves no record: records are renamed
/// into place only once complete).
pub fn read_record(out: &Path, id: &str) -> Option<RunRecord> {
    let bytes = std::fs::read(record_path(out, id)).ok()?;
    let r: RunRecord = serde_json::from_slice(&bytes).ok()?;
    (r.id == id && id_of(&r.config) == id).then_some(r)
}

/// Runs one planned run into its record. A simulation that fails is a
/// result (its record says why); an output that cannot be written (its time
/// series, on a full disk) is an error that stops the sweep, never a run's
/// outcome.
///
/// # Errors
///
/// [`SweepError::Output`] when the run's series could not be written.
pub(super) fn run_one(
    run: &PlannedRun,
    config: &ValidConfig,
    out: &Path,
    series: bool,
    limits: Option<CycleLimits>,
) -> Result<RunRecord, SweepError> {
    let start = Instant::now();
    let csv = series.then(|| out.join("series").join(format!("{}.csv", run.id)));
    let result = std::panic::catch_unwind(AssertUnwindSafe(|| {
        // The configuration is the run's: its controller and engine.
        let options = RunOptions::new()
            .limits(limits)
            .write_series(csv.as_deref());
        experiment::run(config, options)
    }));
    into_record(run, config, out, csv, result, start)
}

/// [`run_one`] of each planned run of `runs` without their series, run
/// together so that the rigid engine's go batched
/// ([`experiment::run_all`]): the same records (but for the wall time,
/// each run's the batch's).
///
/// # Errors
///
/// As [`run_one`].
pub(super) fn run_batch(
    runs: &[(&PlannedRun, ValidConfig)],
    out: &Path,
    limits: Option<CycleLimits>,
) -> Result<Vec<RunRecord>, SweepError> {
    let start = Instant::now();
    let configs: Vec<ValidConfig> = runs.iter().map(|(_, c)| c.clone()).collect();
    let results =
        std::panic::catch_unwind(AssertUnwindSafe(|| experiment::run_all(&configs, limits)));
    match results {
        Ok(results) => runs
            .iter()
            .zip(results)
            .map(|((run, config), r)| into_record(run, config, out, None, Ok(r), start))
            .collect(),
        // A panic (never expected) is each run's alone, as without batches.
        Err(_) => runs
            .iter()
            .map(|(run, config)| run_one(run, config, out, false, limits))
            .collect(),
    }
}

/// What a run gives.
type Outcome = Result<experiment::RunResult, experiment::RunError>;

/// The text of a panic's payload.
fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown".into())
}

/// A run's record from its outcome (or panic), begun at `start`.
fn into_record(
    run: &PlannedRun,
    config: &ValidConfig,
    out: &Path,
    csv: Option<PathBuf>,
    result: std::thread::Result<Outcome>,
    start: Instant,
) -> Result<RunRecord, SweepError> {
    let (status, cycles) = match result {
        Ok(Ok(r)) => match &r.abandoned {
            None => ("ok".to_string(), r.cycles),
            Some(a) => (a.to_string(), r.cycles),
        },
        Ok(Err(experiment::RunError::Output(e))) => return Err(SweepError::Output(e)),
        // The sweep's only observers are the metrics (whose stop is not an
        // error) and the series writer: an observer's error is a write.
        Ok(Err(experiment::RunError::Simulation(DriverError::Observer { source, .. }))) => {
            let path = csv.clone().unwrap_or_else(|| record_path(out, &run.id));
            return Err(SweepError::Output(OutputError::Write {
                path,
                source: std::io::Error::other(source.to_string()),
            }));
        }
        Ok(Err(e)) => (e.to_string(), Vec::new()),
        Err(panic) => (format!("panicked: {}", panic_message(&panic)), Vec::new()),
    };
    let mut record = RunRecord {
        id: run.id.clone(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        code_version: code_version(),
        engine_identity: engine_identity(run.engine, config),
        controller: run.controller,
        engine: run.engine,
        status,
        wall_s: start.elapsed().as_secs_f64(),
        cycles,
        config: config.to_toml(),
        checksum: String::new(),
    };
    record.checksum = checksum(&record);
    Ok(record)
}

/// Writes a folder's `sweep.json`: the plan and the shard the folder holds.
///
/// # Errors
///
/// An [`OutputError`] naming the file.
pub(super) fn write_plan(out: &Path, plan: &Plan, shard: Shard) -> Result<(), OutputError> {
    /// [`PlanFile`] by reference: the plan is written as it stands, never
    /// copied (a plan may hold a million runs).
    #[derive(Serialize)]
    struct PlanFileRef<'a> {
        format: u32,
        shard: Shard,
        plan: &'a Plan,
    }
    let path = out.join("sweep.json");
    let mut file = AtomicFile::create(&path)?;
    let file_ref = PlanFileRef {
        format: PLAN_FORMAT,
        shard,
        plan,
    };
    serde_json::to_writer_pretty(file.writer(), &file_ref).map_err(|e| OutputError::Write {
        path: path.clone(),
        source: e.into(),
    })?;
    file.write_all(b"\n")?;
    file.commit()
}

/// Reads a folder's `sweep.json`.
///
/// # Errors
///
/// [`SweepError::Records`] for a folder without one, a malformed one, or
/// one of another format.
pub fn read_plan(dir: &Path) -> Result<PlanFile, SweepError> {
    let path = dir.join("sweep.json");
    let bytes = std::fs::read(&path).map_err(|e| {
        SweepError::Records(format!(
            "cannot read {} (is it a sweep folder?): {e}",
            crate::sim::param::shown(&path)
        ))
    })?;
    let file: PlanFile = serde_json::from_slice(&bytes).map_err(|e| {
        SweepError::Records(format!(
            "malformed {}: {e}",
            crate::sim::param::shown(&path)
        ))
    })?;
    if file.format != PLAN_FORMAT {
        return Err(SweepError::Records(format!(
            "{}: format {} is not the supported {PLAN_FORMAT}",
            crate::sim::param::shown(&path),
            file.format
        )));
    }
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_atomic;

    /// A record read back holds the very doubles that were written. (These
    /// values came back one ulp off with serde_json's default float parser,
    /// which made a sweep's summary differ from its runs.)
    #[test]
    fn records_read_back_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("runs")).unwrap();
        let config = Config::paper().to_toml();
        let id = id_of(&config);
        let values = [11.884880214562147, 1.8915374342026314, 1.8828918129452235];
        let cycle = |v: f64| CycleMetrics {
            index: 0,
            t_start: 0.0,
            t_end: 2.0,
            energy_j: v,
            work_abs_j: v,
            work_pos_j: v,
            rms_error_m: v,
            vertical_displacement_m: v,
            shoulder_torque_p2p_nm: v,
        };
        let record = RunRecord {
            id: id.clone(),
            crate_version: "test".into(),
            code_version: code_version(),
            engine_identity: "ode test".into(),
            controller: Law::TACIT,
            engine: EngineKind::Ode,
            status: "ok".into(),
            wall_s: 0.0,
            cycles: values.iter().map(|&v| cycle(v)).collect(),
            config,
            checksum: String::new(),
        };
        let record = RunRecord {
            checksum: checksum(&record),
            ..record
        };
        let json = serde_json::to_vec_pretty(&record).unwrap();
        write_atomic(&record_path(dir.path(), &id), &json).unwrap();
        let back = read_record(dir.path(), &id).unwrap();
        for (c, v) in back.cycles.iter().zip(values) {
            assert_eq!(
                c.energy_j.to_bits(),
                v.to_bits(),
                "{} read back as {}",
                v,
                c.energy_j
            );
        }
        assert_eq!(back, record);
        // Read back, the record still matches its checksum; a changed
        // metric does not.
        assert!(back.intact());
        let mut tampered = back.clone();
        tampered.cycles[1].energy_j = f64::from_bits(values[1].to_bits() + 1);
        assert!(!tampered.intact());
        assert!(!RunRecord {
            checksum: String::new(),
            ..back
        }
        .intact());
    }
}
