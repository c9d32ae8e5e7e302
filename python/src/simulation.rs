//! `Simulation`: the arm on ODE or the rigid engine, advanced one control
//! period at a time by torques from Python, through the driver's own
//! per-step loop ([`tacit_reach::sim::driver::Stepping`]), so that a
//! controller written in Python that computes `reach run`'s torques gets
//! `reach run`'s series bit for bit. The Gymnasium environment
//! (`tacit_reach.env.ReachEnv`) is built on it.

use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tacit_reach::sim::driver::Timing;
use tacit_reach::sim::kinematics::Kinematics;
use tacit_reach::Series;

use crate::config::PyConfig;
use crate::convert::series_to_dict;
use crate::episode::{check_steppable, task, Episode};
use crate::runs::{chosen, simulation_error};

/// The arm of a configuration on ODE or the rigid engine, stepped one
/// control period at a time: `reset()` builds it in its initial posture and
/// gives the observation at t = 0; `step(tau)` holds the joint torques `tau`
/// (N m) over one control period, as `reach run`'s driver does, and gives the
/// observation at the next control time. An observation is a float64 array
/// of theta (rad, docs/model.md's angles), omega (rad/s), the fingertip
/// (x, y in m) and the target (x, y in m). `pose()` gives cos and sin of
/// each segment's absolute angle as the engine computed them, for a
/// controller's Jacobian. An episode is the configuration's `sim.duration`;
/// `done` is True at its final state.
///
/// The per-cycle metrics of the episode (as `Run.cycles`) are always
/// measured; the series (as `Run.series`) is recorded with `record=True`.
/// Loads and lesions (`[load]`, `[lesion]`) and ODE's quick stepper (whose
/// random generator is process-wide) are refused: use `run` for them.
#[pyclass(module = "tacit_reach._native", unsendable)]
pub struct Simulation {
    config: PyConfig,
    kin: Kinematics,
    timing: Timing,
    record: bool,
    episode: Option<Episode>,
}

/// What a frame draws: the recorded samples of the last `trail_s` seconds
/// (none without recording), then the observation now (its torque 0: a
/// frame draws no torque).
fn trail_and_now(e: &Episode, joints: usize, trail_s: f64) -> Series {
    let recorded = e.recorder.series.as_ref();
    let from = recorded.map_or(0, |s| s.t.partition_point(|&t| t < e.t - trail_s));
    let rows = recorded.map_or(0, |s| s.len() - from);
    let mut out = Series::with_capacity(joints, rows + 1);
    if let Some(s) = recorded {
        out.t.extend_from_slice(&s.t[from..]);
        out.x.extend_from_slice(&s.x[from..]);
        out.y.extend_from_slice(&s.y[from..]);
        out.target_x.extend_from_slice(&s.target_x[from..]);
        out.target_y.extend_from_slice(&s.target_y[from..]);
        for j in 0..joints {
            out.theta[j].extend_from_slice(&s.theta[j][from..]);
            out.omega[j].extend_from_slice(&s.omega[j][from..]);
            out.tau[j].extend_from_slice(&s.tau[j][from..]);
        }
    }
    let o = &e.observation;
    out.t.push(e.t);
    out.x.push(o[2 * joints]);
    out.y.push(o[2 * joints + 1]);
    out.target_x.push(o[2 * joints + 2]);
    out.target_y.push(o[2 * joints + 3]);
    for j in 0..joints {
        out.theta[j].push(o[j]);
        out.omega[j].push(o[joints + j]);
        out.tau[j].push(0.0);
    }
    out
}

/// The episode under way, or why there is none.
fn under_way(episode: &mut Option<Episode>) -> PyResult<&mut Episode> {
    match episode {
        Some(e) if !e.failed => Ok(e),
        Some(_) => Err(PyRuntimeError::new_err(
            "the simulation failed at its last step; call reset()",
        )),
        None => Err(PyRuntimeError::new_err("call reset() before step()")),
    }
}

impl Simulation {
    fn episode(&mut self) -> PyResult<&mut Episode> {
        under_way(&mut self.episode)
    }
}

#[pymethods]
impl Simulation {
    /// A simulation of `config` on `engine` ("ode" or "rigid"; default the
    /// configuration's `sim.engine`), recording the series if `record`.
    #[new]
    #[pyo3(signature = (config, engine = None, record = false))]
    fn new(config: &PyConfig, engine: Option<&str>, record: bool) -> PyResult<Simulation> {
        let config = chosen(config, None, engine)?;
        let c = &config.inner;
        check_steppable(c)?;
        let arm = c.arm().map_err(|e| PyValueError::new_err(e.to_string()))?;
        if record {
            // The series and the arrays series() makes of it; without
            // recording an episode holds its per-cycle metrics only.
            crate::guard::check_memory(c, "an episode's series and its numpy arrays", |c| {
                use tacit_reach::study::memory::{recorded_bytes, series_bytes};
                recorded_bytes(c).saturating_add(series_bytes(c))
            })?;
        }
        Ok(Simulation {
            kin: Kinematics::new(arm.lengths()),
            timing: c.timing(),
            record,
            episode: None,
            config,
        })
    }

    /// Builds the arm anew in its initial posture (the recorded series and
    /// metrics start again) and returns the observation at t = 0; the
    /// target starts `target_phase_deg` (0 to 360) into its cycle, at the
    /// configuration's phase by default.
    #[pyo3(signature = (target_phase_deg = 0.0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        target_phase_deg: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.episode = None;
        let c = &self.config.inner;
        let target = task(c, target_phase_deg)?;
        let episode = Episode::start(c, &self.kin, target, &self.timing, self.record)?;
        let obs = PyArray1::from_slice(py, &episode.observation);
        self.episode = Some(episode);
        Ok(obs)
    }

    /// Holds the joint torques `tau` (N m, one per joint) over one control
    /// period and returns the observation at the next control time. Raises
    /// SimulationError if the arm diverges (the simulation must then be
    /// reset) and RuntimeError after the final state.
    fn step<'py>(&mut self, py: Python<'py>, tau: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.kin.joints();
        if tau.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} torques for {n} joints",
                tau.len()
            )));
        }
        let kin = &self.kin;
        let episode = under_way(&mut self.episode)?;
        if episode.stepping.is_final() {
            return Err(PyRuntimeError::new_err(
                "the episode is over (t = sim.duration); call reset()",
            ));
        }
        episode.advance(kin, &tau).map_err(simulation_error)?;
        Ok(PyArray1::from_slice(py, &episode.observation))
    }

    /// The observation at the current step (as `reset` and `step` return it).
    fn observation<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, &self.episode()?.observation))
    }

    /// cos and sin of each segment's absolute angle phi_i (shoulder outwards)
    /// at the current step, as two lists of floats: the posture's
    /// trigonometry as the engine computed it, which a controller written in
    /// Python needs for the Jacobian (J^T f = suffix sums of
    /// l_i (cos phi_i f_x + sin phi_i f_y)) to be `reach run`'s.
    fn pose(&mut self) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let e = self.episode()?;
        Ok((e.cos.clone(), e.sin.clone()))
    }

    /// Time (s) of the current step.
    #[getter]
    fn t(&mut self) -> PyResult<f64> {
        Ok(self.episode()?.t)
    }

    /// The current control step k (0 at reset, `steps` at the final state).
    #[getter]
    fn step_index(&mut self) -> PyResult<usize> {
        Ok(self.episode()?.stepping.step())
    }

    /// Whether the current step is the episode's final state.
    #[getter]
    fn done(&mut self) -> PyResult<bool> {
        Ok(self.episode()?.stepping.is_final())
    }

    /// Control steps in an episode (sim.duration / sim.control_period).
    #[getter]
    fn steps(&self) -> usize {
        self.timing.steps()
    }

    /// The control period (s).
    #[getter]
    fn control_period(&self) -> f64 {
        self.timing.control_period
    }

    /// The number of joints.
    #[getter]
    fn joints(&self) -> usize {
        self.kin.joints()
    }

    /// The segment lengths (m), shoulder outwards.
    #[getter]
    fn lengths(&self) -> Vec<f64> {
        self.kin.lengths().to_vec()
    }

    /// The configuration simulated.
    #[getter]
    fn config(&self) -> PyConfig {
        self.config.clone()
    }

    /// The engine: "ode" or "rigid".
    #[getter]
    fn engine(&self) -> String {
        self.config.inner.sim.engine.to_string()
    }

    /// Whether the series is recorded.
    #[getter]
    fn record(&self) -> bool {
        self.record
    }

    /// The series recorded since reset (as `Run.series`), or None when the
    /// simulation does not record.
    fn series<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let e = self
            .episode
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("call reset() before series()"))?;
        e.recorder
            .series
            .as_ref()
            .map(|s| series_to_dict(py, s))
            .transpose()
    }

    /// The arm at the last observation as `reach animate` draws it, with
    /// the target and, when recording, the fingertip's trail over the last
    /// task cycle: a (480, 480, 3) uint8 array, rows from the top.
    fn render<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        use tacit_reach::report::figures::animation::{last_frame, AnimatedRun};
        let trail_s = 1.0 / self.config.inner.target.frequency;
        let arm = self
            .config
            .inner
            .arm()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let e = self
            .episode
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("call reset() before render()"))?;
        let shown = trail_and_now(e, self.kin.joints(), trail_s);
        let run = AnimatedRun {
            label: "arm",
            series: &shown,
        };
        let (rgb, h, w) = last_frame(run, &arm, trail_s).map_err(simulation_error)?;
        let flat = PyArray1::from_vec(py, rgb);
        flat.call_method1("reshape", ((h as usize, w as usize, 3usize),))
    }

    /// Pickling and copying: a new simulation of the same configuration,
    /// engine and recording, without the episode under way (an ODE world
    /// cannot cross processes): call reset() on the copy.
    fn __reduce__<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (PyConfig, String, bool))> {
        let class = py.get_type::<Simulation>().into_any();
        Ok((class, (slf.config.clone(), slf.engine(), slf.record)))
    }

    /// The metrics of the cycles completed since reset (as `Run.cycles`).
    fn cycles<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self
            .episode
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("call reset() before cycles()"))?;
        crate::runs::cycles_dict(py, e.recorder.metrics.cycles())
    }
}
