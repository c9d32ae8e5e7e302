//! Whole runs: `run` (one controller on one engine, the series as numpy
//! arrays and the per-cycle metrics), `table1` of runs of several
//! controllers, `replicate` (the computation of `reach replicate`: every
//! controller's run, Table I, the claims, the verdicts and optionally the
//! assessment), `decompose` (the joint-torque decomposition of a series) and
//! `read_series` (a CSV that `reach run` wrote). Each simulation runs with
//! the GIL released.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList};
use tacit_reach::config::laws::{Law, Lineup};
use tacit_reach::experiment::RunResult;
use tacit_reach::replication;
use tacit_reach::sim::metrics::CycleMetrics;
use tacit_reach::{RunOptions, Series, ValidConfig};

use crate::config::PyConfig;
use crate::convert::{rows_to_array, series_from_dict, series_to_dict, to_python};
use crate::guard;
use crate::SimulationError;

/// A run's failure as a Python `SimulationError`.
pub fn simulation_error(e: impl std::fmt::Display) -> PyErr {
    SimulationError::new_err(e.to_string())
}

/// `config` with the controller and the engine of a call, when given, set
/// as `--set controller.kind=...` and `--set sim.engine=...` would.
pub fn chosen(
    config: &PyConfig,
    controller: Option<&str>,
    engine: Option<&str>,
) -> PyResult<PyConfig> {
    let mut sets = Vec::new();
    if let Some(c) = controller {
        sets.push((
            format!("controller.kind={c}"),
            "controller.kind".to_string(),
        ));
    }
    if let Some(e) = engine {
        sets.push((format!("sim.engine={e}"), "sim.engine".to_string()));
    }
    if sets.is_empty() {
        return Ok(config.clone());
    }
    config.overridden(&sets)
}

/// One run with its series recorded in memory, after the memory check
/// ([`guard::check_memory`]: the series, the metrics and the arrays made
/// of them), with the GIL released; Ctrl-C stops it within about
/// a tenth of a second as `KeyboardInterrupt` ([`guard::Interruptible`]).
fn simulate(py: Python<'_>, config: &ValidConfig) -> PyResult<(RunResult, Series)> {
    use tacit_reach::study::memory;
    guard::check_memory(config, "a time series and its numpy arrays", |c| {
        memory::recorded_bytes(c).saturating_add(memory::series_bytes(c))
    })?;
    let mut series = Series::with_capacity(config.arm.segments.len(), config.timing().samples());
    let mut observer = guard::Interruptible::new(py, &mut series);
    let result = py.detach(|| tacit_reach::run(config, RunOptions::new().observe(&mut observer)));
    if let Some(e) = observer.raised.take() {
        return Err(e);
    }
    let result = result.map_err(simulation_error)?;
    Ok((result, series))
}

/// One run of a controller on an engine: the time series as numpy arrays
/// (`series`, one float64 array per column of `reach run`'s CSV), the
/// per-cycle metrics (`cycles`, one array per measure) and the
/// configuration it ran (`config`).
#[pyclass(name = "Run", module = "tacit_reach._native", frozen)]
pub struct PyRun {
    config: PyConfig,
    result: RunResult,
    series: Series,
    columns: Py<PyDict>,
}

impl PyRun {
    fn new(py: Python<'_>, config: PyConfig, result: RunResult, series: Series) -> PyResult<PyRun> {
        let columns = series_to_dict(py, &series)?.unbind();
        Ok(PyRun {
            config,
            result,
            series,
            columns,
        })
    }
}

/// One measure of a cycle.
type Measure = fn(&CycleMetrics) -> f64;

/// Per-cycle metrics as a dict of numpy arrays, one per measure.
pub fn cycles_dict<'py>(py: Python<'py>, cycles: &[CycleMetrics]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let index: Vec<i64> = cycles.iter().map(|c| c.index as i64).collect();
    d.set_item("index", PyArray1::from_vec(py, index))?;
    let measures: [(&str, Measure); 8] = [
        ("t_start", |c| c.t_start),
        ("t_end", |c| c.t_end),
        ("energy_j", |c| c.energy_j),
        ("work_abs_j", |c| c.work_abs_j),
        ("work_pos_j", |c| c.work_pos_j),
        ("rms_error_m", |c| c.rms_error_m),
        ("vertical_displacement_m", |c| c.vertical_displacement_m),
        ("shoulder_torque_p2p_nm", |c| c.shoulder_torque_p2p_nm),
    ];
    for (name, f) in measures {
        let col: Vec<f64> = cycles.iter().map(f).collect();
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

#[pymethods]
impl PyRun {
    /// The controller that ran: a registered law's name ("pd", "tacit").
    #[getter]
    fn controller(&self) -> &'static str {
        self.result.controller.name()
    }

    /// The engine that ran it: "ode" or "rigid".
    #[getter]
    fn engine(&self) -> String {
        self.result.engine.to_string()
    }

    /// The configuration of the run.
    #[getter]
    fn config(&self) -> PyConfig {
        self.config.clone()
    }

    /// The time series: a dict of float64 numpy arrays named as the columns
    /// of `reach run`'s CSV (t in s; x, y, target_x, target_y in m; theta1..
    /// in rad; omega1.. in rad/s; tau1.. in N m), one row per sample, equal
    /// bit for bit to the CSV's numbers.
    #[getter]
    fn series<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.columns.bind(py).clone()
    }

    /// The per-cycle metrics, one entry per complete task cycle: a dict of
    /// numpy arrays (index; t_start, t_end in s; energy_j = 2 pi times
    /// work_abs_j, work_pos_j in J; rms_error_m, vertical_displacement_m in
    /// m; shoulder_torque_p2p_nm in N m).
    #[getter]
    fn cycles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        cycles_dict(py, &self.result.cycles)
    }

    /// The number of samples.
    fn __len__(&self) -> usize {
        self.series.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(controller={:?}, engine={:?}, samples={}, cycles={})",
            self.controller(),
            self.engine(),
            self.series.len(),
            self.result.cycles.len()
        )
    }
}

/// Runs `config` (its `controller.kind` on its `sim.engine`, unless
/// `controller` (a registered law: LAWS, such as "pd" or "tacit") or
/// `engine` ("ode" or "rigid") is given)
/// with the GIL released, and returns the Run: the series as numpy arrays and
/// the per-cycle metrics. Raises SimulationError if the run diverges.
#[pyfunction]
#[pyo3(signature = (config, controller = None, engine = None))]
pub fn run(
    py: Python<'_>,
    config: &PyConfig,
    controller: Option<&str>,
    engine: Option<&str>,
) -> PyResult<PyRun> {
    let config = chosen(config, controller, engine)?;
    let valid = &config.inner;
    let (result, series) = simulate(py, valid)?;
    PyRun::new(py, config, result, series)
}

/// Table I of Table rows as a numpy record array: time_s (s), one NAME_j
/// field per controller (J, NaN where a run did not reach the time),
/// paper_pd_j, paper_tacit_j (J, NaN where the paper has no value).
fn table_array<'py>(
    py: Python<'py>,
    rows: &[tacit_reach::TableRow],
) -> PyResult<Bound<'py, PyAny>> {
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let laws: Vec<Law> = rows
        .first()
        .map(|r| r.energies.iter().map(|(l, _)| *l).collect())
        .unwrap_or_default();
    let mut names = vec!["time_s".to_string()];
    let mut cols: Vec<Vec<f64>> = vec![rows.iter().map(|r| r.time_s).collect()];
    for (i, law) in laws.iter().enumerate() {
        names.push(tacit_reach::experiment::table1_column(*law));
        cols.push(rows.iter().map(|r| nan(r.energies[i].1)).collect());
    }
    names.extend(["paper_pd_j".to_string(), "paper_tacit_j".to_string()]);
    cols.push(rows.iter().map(|r| nan(r.paper_pd_j)).collect());
    cols.push(rows.iter().map(|r| nan(r.paper_tacit_j)).collect());
    let arrays = PyList::new(py, cols.into_iter().map(|c| PyArray1::from_vec(py, c)))?;
    py.import("numpy")?.getattr("rec")?.call_method(
        "fromarrays",
        (arrays,),
        Some(&[("names", names.join(","))].into_py_dict(py)?),
    )
}

/// Table I of runs of one configuration (the controller aside), one per
/// controller, such as `table1(pd, tacit)`: the energy E (J) of the cycle
/// ending at each of `metrics.table_times`, beside the paper's, as a numpy
/// record array with fields time_s, one NAME_j per run (pd_j, tacit_j),
/// paper_pd_j, paper_tacit_j (NaN where the paper has no value). Raises
/// ValueError for two runs of one controller, runs of different
/// configurations (naming the keys that differ, such as sim.duration), or
/// runs that lack a window of the table (a time past their end, or no
/// cycle ending there: set metrics.table_times to times they reach).
#[pyfunction]
#[pyo3(signature = (*runs))]
pub fn table1<'py>(py: Python<'py>, runs: Vec<PyRef<'py, PyRun>>) -> PyResult<Bound<'py, PyAny>> {
    let Some(first) = runs.first() else {
        return Err(PyValueError::new_err("table1 takes at least one run"));
    };
    let base = first.config.inner.for_run(Law::PD, first.result.engine);
    for (i, r) in runs.iter().enumerate() {
        if runs[..i]
            .iter()
            .any(|o| o.result.controller == r.result.controller)
        {
            return Err(PyValueError::new_err(format!(
                "table1 takes one run per controller, got {} twice",
                r.controller()
            )));
        }
        let other = r.config.inner.for_run(Law::PD, r.result.engine);
        if other != base {
            return Err(PyValueError::new_err(format!(
                "table1 takes runs of one configuration (the controller aside): {} and {} differ in {}",
                first.controller(),
                r.controller(),
                differing_keys(&base, &other).join(", ")
            )));
        }
    }
    let results: Vec<&RunResult> = runs.iter().map(|r| &r.result).collect();
    let rows = tacit_reach::experiment::table1_of(&first.config.inner, &results);
    let missing = tacit_reach::experiment::unmeasured_times(&rows);
    if !missing.is_empty() {
        let times: Vec<String> = missing.iter().map(|t| format!("{t}")).collect();
        return Err(PyValueError::new_err(format!(
            "table1: the runs (sim.duration = {} s) have no complete cycle ending at {} s, so \
             those cells cannot be measured; set metrics.table_times to times the runs reach",
            first.config.inner.sim.duration,
            times.join(", ")
        )));
    }
    table_array(py, &rows)
}

/// The dotted keys (such as `sim.duration`) where two configurations
/// differ, each with both values.
fn differing_keys(a: &ValidConfig, b: &ValidConfig) -> Vec<String> {
    fn walk(path: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        use serde_json::Value::Object;
        match (a, b) {
            (Object(x), Object(y)) => {
                for (k, v) in x {
                    let key = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(&key, v, y.get(k).unwrap_or(&serde_json::Value::Null), out);
                }
                for (k, v) in y.iter().filter(|(k, _)| !x.contains_key(*k)) {
                    walk(&format!("{path}.{k}"), &serde_json::Value::Null, v, out);
                }
            }
            _ if a != b => out.push(format!("{path} ({a} and {b})")),
            _ => {}
        }
    }
    let json = |c: &ValidConfig| serde_json::to_value(&**c).unwrap_or_default();
    let mut out = Vec::new();
    walk("", &json(a), &json(b), &mut out);
    if out.is_empty() {
        out.push("their configuration".to_string());
    }
    out
}

/// The controllers of a call: the registered laws named, the baseline
/// first; the paper's PD and tacit learning by default.
fn lineup_of(controllers: Option<Vec<String>>) -> PyResult<Lineup> {
    match controllers {
        None => Ok(Lineup::paper()),
        Some(names) => Lineup::parse(&names.join(","))
            .map_err(|e| PyValueError::new_err(e.to_string().replace("--controllers: ", ""))),
    }
}

/// The paper's replication of `config` in memory (no file is written), as
/// `reach replicate` computes it: every controller of `controllers` (the
/// baseline first; default ["pd", "tacit"]) on `engine` (default: the
/// configuration's), run one after the other with the GIL released;
/// Table I; the claims C1-C7 of each learner against the baseline, C8 and
/// the verdicts. With `assess=True`, also the assessment of `reach assess`
/// (range of motion, tracking, feedback share, convergence, engine
/// agreement, robustness, the credibility levels and the phenomenon): it
/// runs dozens of further simulations on both engines (several seconds for
/// the 60-s paper preset in a release build), so it is off by default.
/// With `optimal=True`, also C9 (each verdict's "optimality": the learner
/// against the task's least-energy bound, `reach optimal`'s search at its
/// defaults, about 12 s on 2 cores), which `reach replicate` computes
/// unless `--no-optimal`; off by default for the same reason.
///
/// Returns a dict: "controllers" (their names, in order), "table1" (numpy
/// record array, as `table1`), "claims" (the first learner's: a list of
/// dicts: id, statement, verdict, reason, the quantities),
/// "claims_by_learner" (each learner's, by name), "measures" (period_s and
/// each run's claim measures, by name), "verdict" (each learner's verdict
/// rows C1-C8 and Table I, and "optimality", C9's row or None),
/// "assessment" (dict, or None), and each run by
/// its controller's name ("pd", "tacit").
#[pyfunction]
#[pyo3(signature = (config, engine = None, assess = false, controllers = None, optimal = false))]
pub fn replicate<'py>(
    py: Python<'py>,
    config: &PyConfig,
    engine: Option<&str>,
    assess: bool,
    controllers: Option<Vec<String>>,
    optimal: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let lineup = lineup_of(controllers)?;
    let chosen = chosen(config, None, engine)?;
    let valid = chosen.inner.clone();
    let engine = valid.sim.engine;
    // The assessment runs on rayon's global pool (RAYON_NUM_THREADS, else
    // the CPUs).
    let jobs = rayon::current_num_threads();
    let laws = lineup.laws().len();
    // The replication's own peak, then each run's copy and its numpy
    // arrays, made while the replication is still held.
    guard::check_memory(
        &valid,
        &format!("{laws} series held until judged, each copied and made arrays"),
        |c| {
            let copies =
                tacit_reach::study::memory::series_bytes(c).saturating_mul(2 * laws as u64);
            replication::peak_bytes(c, laws, 1, assess, jobs).saturating_add(copies)
        },
    )?;
    let plan = replication::Plan::new(valid, lineup, vec![engine], assess, "python")
        .and_then(|p| {
            if optimal {
                p.with_optimality(tacit_reach::batch::optimal::Options::standard())
            } else {
                Ok(p)
            }
        })
        .map_err(simulation_error)?;
    // On a thread of its own, so that Ctrl-C is raised at once; the
    // replication then stops at its next stage.
    let (plan, rep) = guard::stoppable(py, move |stop| {
        let rep = replication::compute_until(&plan, &mut |_| {}, stop);
        (plan, rep)
    })?;
    let rep = rep.map_err(simulation_error)?;
    let d = PyDict::new(py);
    let names: Vec<&str> = plan.lineup().laws().iter().map(|l| l.name()).collect();
    d.set_item("controllers", names)?;
    let first = &rep.engines[0];
    d.set_item("table1", table_array(py, &first.table)?)?;
    d.set_item("claims", to_python(py, &rep.judged[0].claims)?)?;
    let by_learner = PyDict::new(py);
    let measures = PyDict::new(py);
    measures.set_item("period_s", rep.judged[0].period_s)?;
    measures.set_item(
        plan.lineup().baseline().name(),
        to_python(py, &rep.judged[0].baseline)?,
    )?;
    for j in &rep.judged {
        by_learner.set_item(j.learner_law().name(), to_python(py, &j.claims)?)?;
        measures.set_item(j.learner_law().name(), to_python(py, &j.learner)?)?;
    }
    d.set_item("claims_by_learner", by_learner)?;
    d.set_item("measures", measures)?;
    d.set_item("verdict", to_python(py, &rep.verdict)?)?;
    match &rep.assessment {
        Some(a) => d.set_item("assessment", to_python(py, a)?)?,
        None => d.set_item("assessment", py.None())?,
    }
    for r in &first.runs {
        let run_config = PyConfig {
            inner: plan.config().for_run(r.law, engine),
        };
        let run = PyRun::new(py, run_config, r.result.clone(), r.series.clone())?;
        d.set_item(r.law.name(), run)?;
    }
    Ok(d)
}

/// The joint-torque decomposition of a series (docs/extended.md): per joint
/// and sample, NET = M(q) qdd (from the recorded motion), GRAV (gravity),
/// INT (the interaction torques of the other joints' motion) and
/// MUS = tau, the controller's torque, with NET = MUS + GRAV + INT.
///
/// `series` is a Run (its configuration is used unless `config` is given)
/// or a dict of columns as `Run.series` and `read_series` give (then
/// `config` is required). Returns a dict: "t" (s, one sample fewer than the
/// series: qdd needs the next sample), "net", "grav", "int", "mus" (N m,
/// arrays of joints x samples) and "residual_max_nm".
#[pyfunction]
#[pyo3(signature = (series, config = None))]
pub fn decompose<'py>(
    py: Python<'py>,
    series: &Bound<'py, PyAny>,
    config: Option<&PyConfig>,
) -> PyResult<Bound<'py, PyDict>> {
    let (owned, config) = match (series.cast::<PyRun>(), config) {
        (Ok(run), c) => {
            let run = run.get();
            (
                run.series.clone(),
                c.cloned().unwrap_or_else(|| run.config.clone()),
            )
        }
        (Err(_), Some(c)) => (series_from_dict(series, c.joints_count())?, c.clone()),
        (Err(_), None) => {
            return Err(PyTypeError::new_err(
                "decompose takes a Run, or a dict of columns with config=...",
            ))
        }
    };
    let valid = &config.inner;
    let owned_ref = &owned;
    let dec = py
        .detach(|| tacit_reach::decompose(owned_ref, valid))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_slice(py, &dec.t))?;
    d.set_item("net", rows_to_array(py, &dec.net)?)?;
    d.set_item("grav", rows_to_array(py, &dec.grav)?)?;
    d.set_item("int", rows_to_array(py, &dec.int)?)?;
    d.set_item("mus", rows_to_array(py, &dec.mus)?)?;
    d.set_item("residual_max_nm", dec.residual_max_nm)?;
    Ok(d)
}

/// The time series in the CSV `path` (as `reach run --out` writes it) as a
/// dict of float64 numpy arrays, named as its columns.
#[pyfunction]
pub fn read_series<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let s = py
        .detach(|| Series::read(&path))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    series_to_dict(py, &s)
}
