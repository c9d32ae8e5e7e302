//! `VectorSimulation`: `num_envs` arms of one configuration, each with its
//! own episode, stepped together in one call, on which the vector
//! environment (`tacit_reach.vector.ReachVectorEnv`) is built. On the rigid
//! engine with semi-implicit Euler and the paper's 3-segment arm, the arms
//! go four to a lane group of the batched engine
//! ([`tacit_reach::sim::batched::DrivenLanes`]) and the step releases the
//! GIL; otherwise (ODE, another arm or integrator) each arm is a lone
//! simulation's episode ([`crate::episode::Episode`]), stepped in turn with
//! the GIL held (an ODE arm's handles borrow their world and may not leave
//! its thread). Either way each arm's observations are the bits of a lone
//! `Simulation` under the same torques.

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use tacit_reach::sim::batched::{DrivenLanes, DrivenObservation, DrivenRun};
use tacit_reach::sim::driver::Timing;
use tacit_reach::sim::engine::{EngineKind, Integrator};
use tacit_reach::sim::kinematics::Kinematics;
use tacit_reach::sim::lanes::LANES;
use tacit_reach::ValidConfig;

use crate::config::PyConfig;
use crate::episode::{check_steppable, task, Episode};
use crate::runs::{chosen, simulation_error};

/// The most arms a vector simulation holds.
const MAX_ENVS: usize = 4096;

/// The arms: in lane groups of four, or each alone.
enum Arms {
    Lanes(Vec<DrivenLanes>),
    Alone(Vec<Option<Episode>>),
}

/// What a step gives back: each arm's new observation (its first after a
/// reset, its last when it failed), its reward, terminated and truncated,
/// cos and sin of its segments' absolute angles, its time and control step
/// (NaN and -1 when it failed), and the arms that failed with their
/// messages.
type Stepped<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Vec<(usize, String)>,
);

/// How actions become torques, the reward's weight and the episodes'
/// length: the vector environment's options.
#[derive(Debug, Clone, Copy)]
struct Options {
    /// The torque bound (N m).
    bound: f64,
    /// Actions in [-1, 1], scaled by the bound.
    normalize: bool,
    /// The reward's energy weight (m s per J).
    energy_weight: f64,
    /// Gymnasium's TimeLimit: control steps after which an episode is
    /// truncated.
    max_steps: Option<u64>,
}

impl Options {
    /// The torque of an action as the lone environment computes it:
    /// np.clip(action, -bound, bound), or np.clip(action, -1, 1) * bound.
    fn torque(&self, a: f64) -> f64 {
        if self.normalize {
            a.clamp(-1.0, 1.0) * self.bound
        } else {
            a.clamp(-self.bound, self.bound)
        }
    }
}

/// Every arm's observation, cos, sin, time and step.
type State<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
);

/// Each arm's last observation and where its episode is.
struct Rows {
    /// theta, omega, fingertip, target per arm (2n + 4 values).
    obs: Vec<f64>,
    cos: Vec<f64>,
    sin: Vec<f64>,
    t: Vec<f64>,
    step: Vec<i64>,
    /// At the final state (t = sim.duration).
    last: Vec<bool>,
    /// Has an episode that has not failed.
    live: Vec<bool>,
    /// Its episode ended at the last step: the next step resets it.
    pending: Vec<bool>,
    /// Control steps since its reset.
    elapsed: Vec<u64>,
    /// Pending, and already reset by the caller for the next step.
    fresh: Vec<bool>,
}

/// `num_envs` arms of `config` on `engine` ("ode" or "rigid"; default the
/// configuration's `sim.engine`), each with its own episode, with the
/// vector environment's options (the torque bound in N m, normalised
/// actions, the reward's energy weight in m s per J, the episodes' length in
/// control steps): `reset(i)` builds arm i anew (optionally from a
/// configuration that differs in `arm.initial_angles_deg` only); `step(a)`
/// resets the arms whose episode ended at the last step and holds the
/// torque of row i of the actions `a` over one control period on every
/// other arm i, giving what `ReachEnv.step` gives each, with Gymnasium's
/// TimeLimit, stacked (see `Stepped`); an arm that failed keeps its last
/// observation and is reset at the next step. Observations and rewards are
/// those of `Simulation` and `ReachEnv`.
#[pyclass(module = "tacit_reach._native", unsendable)]
pub struct VectorSimulation {
    config: PyConfig,
    kin: Kinematics,
    timing: Timing,
    options: Options,
    arms: Arms,
    rows: Rows,
    num_envs: usize,
}

/// Whether the arms of `c` go in the batched engine's lanes.
fn lane_run(c: &ValidConfig) -> Option<DrivenRun> {
    if c.sim.engine != EngineKind::Rigid || c.sim.integrator != Integrator::Sie {
        return None;
    }
    let run = DrivenRun {
        arm: c.arm().ok()?,
        gravity: c.world.gravity,
        target: task(c, 0.0).ok()?,
    };
    (run.batchable() && DrivenLanes::new(&c.timing(), &run).is_ok()).then_some(run)
}

/// The default reward of `ReachEnv` (`tacit_reach.env`) of the step from
/// the observation `o` under the torques `tau`, in the order of its
/// Python: -(sqrt(ex^2 + ey^2) + w sum_i |tau_i omega_i|) dt.
fn reward(o: &[f64], tau: &[f64], w: f64, dt: f64) -> f64 {
    let n = tau.len();
    let (ex, ey) = (o[2 * n] - o[2 * n + 2], o[2 * n + 1] - o[2 * n + 3]);
    let error = (ex * ex + ey * ey).sqrt();
    let mut power = 0.0;
    for j in 0..n {
        power += (tau[j] * o[n + j]).abs();
    }
    -(error + w * power) * dt
}

impl Rows {
    fn new(num_envs: usize, n: usize) -> Rows {
        Rows {
            obs: vec![0.0; num_envs * (2 * n + 4)],
            cos: vec![0.0; num_envs * n],
            sin: vec![0.0; num_envs * n],
            t: vec![0.0; num_envs],
            step: vec![0; num_envs],
            last: vec![false; num_envs],
            live: vec![false; num_envs],
            pending: vec![false; num_envs],
            elapsed: vec![0; num_envs],
            fresh: vec![false; num_envs],
        }
    }

    fn set_from_lane(&mut self, i: usize, o: &DrivenObservation, last: bool) {
        let row = &mut self.obs[i * 10..(i + 1) * 10];
        row[..3].copy_from_slice(&o.theta);
        row[3..6].copy_from_slice(&o.omega);
        row[6..8].copy_from_slice(&o.fingertip);
        row[8..10].copy_from_slice(&o.target);
        self.cos[i * 3..(i + 1) * 3].copy_from_slice(&o.cos);
        self.sin[i * 3..(i + 1) * 3].copy_from_slice(&o.sin);
        self.t[i] = o.t;
        self.step[i] = o.step as i64;
        self.last[i] = last;
        self.live[i] = true;
    }

    fn set_from_episode(&mut self, i: usize, e: &Episode) {
        let (w, n) = (e.observation.len(), e.cos.len());
        self.obs[i * w..(i + 1) * w].copy_from_slice(&e.observation);
        self.cos[i * n..(i + 1) * n].copy_from_slice(&e.cos);
        self.sin[i * n..(i + 1) * n].copy_from_slice(&e.sin);
        self.t[i] = e.t;
        self.step[i] = e.stepping.step() as i64;
        self.last[i] = e.stepping.is_final();
        self.live[i] = true;
    }
}

/// One step of the lane groups (the GIL released): each active arm's
/// reward from its last observation, then its step; the failures.
fn step_lanes(
    groups: &mut [DrivenLanes],
    rows: &mut Rows,
    tau: &[f64],
    active: &[bool],
    (w, dt): (f64, f64),
    rewards: &mut [f64],
) -> Vec<(usize, String)> {
    let mut failed = Vec::new();
    let num = active.len();
    for (g, lanes) in groups.iter_mut().enumerate() {
        let mut held = [[0.0; 3]; LANES];
        let mut moving = [false; LANES];
        for l in 0..LANES {
            let i = g * LANES + l;
            if i < num && active[i] {
                held[l].copy_from_slice(&tau[i * 3..(i + 1) * 3]);
                moving[l] = true;
                rewards[i] = reward(&rows.obs[i * 10..(i + 1) * 10], &held[l], w, dt);
            }
        }
        let out = lanes.step(&held, moving);
        for (l, outcome) in out.into_iter().enumerate() {
            let i = g * LANES + l;
            if !moving[l] {
                continue;
            }
            match outcome {
                Ok(()) => {
                    let o = lanes
                        .observation(l)
                        .expect("a lane that stepped holds its run");
                    rows.set_from_lane(i, &o, lanes.is_final(l));
                }
                Err(e) => {
                    rows.live[i] = false;
                    failed.push((i, e.to_string()));
                }
            }
        }
    }
    failed
}

impl VectorSimulation {
    fn index(&self, i: usize) -> PyResult<usize> {
        if i < self.num_envs {
            Ok(i)
        } else {
            Err(PyValueError::new_err(format!(
                "index: {i} must be in 0..{} (num_envs)",
                self.num_envs
            )))
        }
    }

    /// `given`, checked to differ from this simulation's configuration in
    /// `arm.initial_angles_deg` at most.
    fn start_config(&self, given: Option<&PyConfig>) -> PyResult<ValidConfig> {
        let base = &self.config.inner;
        let Some(given) = given else {
            return Ok(base.clone());
        };
        // On this simulation's engine, as the lone Simulation puts its own
        // engine on the configuration it is given.
        let mut on_engine = given.inner.to_config();
        on_engine.sim.engine = base.sim.engine;
        let mut same = on_engine.clone();
        same.arm.initial_angles_deg = base.arm.initial_angles_deg.clone();
        if same != **base {
            return Err(PyValueError::new_err(
                "config: a reset's configuration may differ from the vector simulation's in arm.initial_angles_deg only",
            ));
        }
        on_engine
            .validated()
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Builds arm `i` anew from `c` (checked by the caller), its target
    /// started `phase_deg` into its cycle.
    fn start(&mut self, i: usize, c: &ValidConfig, phase_deg: f64) -> PyResult<()> {
        let target = task(c, phase_deg)?;
        self.rows.live[i] = false;
        self.rows.pending[i] = false;
        self.rows.fresh[i] = false;
        self.rows.elapsed[i] = 0;
        match &mut self.arms {
            Arms::Lanes(groups) => {
                let run = DrivenRun {
                    arm: c.arm().map_err(|e| PyValueError::new_err(e.to_string()))?,
                    gravity: c.world.gravity,
                    target,
                };
                let lanes = &mut groups[i / LANES];
                lanes
                    .load(i % LANES, &run)
                    .map_err(simulation_error)?
                    .map_err(simulation_error)?;
                let o = lanes.observation(i % LANES).expect("a loaded lane");
                self.rows.set_from_lane(i, &o, lanes.is_final(i % LANES));
            }
            Arms::Alone(episodes) => {
                episodes[i] = None;
                let e = Episode::start(c, &self.kin, target, &self.timing, false)?;
                self.rows.set_from_episode(i, &e);
                episodes[i] = Some(e);
            }
        }
        Ok(())
    }

    /// The torques of `actions` (N m, row by row), the arms that step (those
    /// not reset by this step), checked: an action of a stepping arm that
    /// is not finite is refused before anything moves.
    fn torques(&self, actions: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, Vec<bool>)> {
        let (num, n) = (self.num_envs, self.kin.joints());
        if actions.shape() != [num, n] {
            return Err(PyValueError::new_err(format!(
                "actions: shape {:?} must be ({num}, {n})",
                actions.shape()
            )));
        }
        let a = actions.as_array();
        let active: Vec<bool> = self.rows.pending.iter().map(|p| !p).collect();
        let mut tau = Vec::with_capacity(num * n);
        for i in 0..num {
            for j in 0..n {
                tau.push(self.options.torque(a[[i, j]]));
            }
            if active[i] && tau[i * n..].iter().any(|x| !x.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "actions: row {i} ({:?}) must be finite",
                    a.row(i).to_vec()
                )));
            }
            if active[i] && (!self.rows.live[i] || self.rows.last[i]) {
                return Err(PyRuntimeError::new_err(format!(
                    "arm {i} has no episode under way (never reset); call reset()"
                )));
            }
        }
        Ok((tau, active))
    }

    fn step_alone(
        &mut self,
        tau: &[f64],
        active: &[bool],
        (w, dt): (f64, f64),
        rewards: &mut [f64],
    ) -> Vec<(usize, String)> {
        let n = self.kin.joints();
        let width = 2 * n + 4;
        let Arms::Alone(episodes) = &mut self.arms else {
            unreachable!("called on arms alone")
        };
        let mut failed = Vec::new();
        for (i, slot) in episodes.iter_mut().enumerate() {
            let Some(e) = slot.as_mut().filter(|_| active[i]) else {
                continue;
            };
            let torque = &tau[i * n..(i + 1) * n];
            rewards[i] = reward(&self.rows.obs[i * width..(i + 1) * width], torque, w, dt);
            match e.advance(&self.kin, torque) {
                Ok(()) => self.rows.set_from_episode(i, e),
                Err(err) => {
                    *slot = None;
                    self.rows.live[i] = false;
                    failed.push((i, err.to_string()));
                }
            }
        }
        failed
    }
}

#[pymethods]
impl VectorSimulation {
    #[new]
    #[pyo3(signature = (config, num_envs, engine = None, torque_bound = 20.0, normalize_actions = false, energy_weight = 0.01, max_episode_steps = None))]
    fn new(
        config: &PyConfig,
        num_envs: usize,
        engine: Option<&str>,
        torque_bound: f64,
        normalize_actions: bool,
        energy_weight: f64,
        max_episode_steps: Option<u64>,
    ) -> PyResult<Self> {
        if !(1..=MAX_ENVS).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs: {num_envs} must be in 1..={MAX_ENVS}"
            )));
        }
        if !(torque_bound.is_finite() && torque_bound > 0.0) {
            return Err(PyValueError::new_err(format!(
                "torque_bound: {torque_bound} must be finite and > 0 (N m)"
            )));
        }
        if !(energy_weight.is_finite() && energy_weight >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "energy_weight: {energy_weight} must be finite and >= 0 (m s/J)"
            )));
        }
        if max_episode_steps == Some(0) {
            return Err(PyValueError::new_err(
                "max_episode_steps: 0 must be at least 1 (or None)",
            ));
        }
        let config = chosen(config, None, engine)?;
        let c = &config.inner;
        check_steppable(c)?;
        let arm = c.arm().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let timing = c.timing();
        let arms = match lane_run(c) {
            Some(run) => {
                let group = DrivenLanes::new(&timing, &run).map_err(simulation_error)?;
                Arms::Lanes(vec![group; num_envs.div_ceil(LANES)])
            }
            None => Arms::Alone((0..num_envs).map(|_| None).collect()),
        };
        let kin = Kinematics::new(arm.lengths());
        Ok(VectorSimulation {
            rows: Rows::new(num_envs, kin.joints()),
            kin,
            timing,
            options: Options {
                bound: torque_bound,
                normalize: normalize_actions,
                energy_weight,
                max_steps: max_episode_steps,
            },
            arms,
            num_envs,
            config,
        })
    }

    /// Builds arm `index` anew in its initial posture (that of `config`,
    /// which may differ from this simulation's configuration in
    /// `arm.initial_angles_deg` only), at step 0 of a new episode.
    ///
    /// With `autoreset`, arm `index` must be one whose episode ended at the
    /// last step: the next step then takes this episode as its reset
    /// (leaving it at step 0, its action ignored) instead of resetting it
    /// from this simulation's configuration.
    ///
    /// Its target starts `target_phase_deg` (0 to 360) into its cycle.
    #[pyo3(signature = (index, config = None, autoreset = false, target_phase_deg = 0.0))]
    fn reset(
        &mut self,
        index: usize,
        config: Option<PyConfig>,
        autoreset: bool,
        target_phase_deg: f64,
    ) -> PyResult<()> {
        let i = self.index(index)?;
        if autoreset && !self.rows.pending[i] {
            return Err(PyRuntimeError::new_err(format!(
                "arm {i}: autoreset of an episode that did not end at the last step"
            )));
        }
        let c = self.start_config(config.as_ref())?;
        self.start(i, &c, target_phase_deg)?;
        self.rows.pending[i] = autoreset;
        self.rows.fresh[i] = autoreset;
        Ok(())
    }

    /// One step of every arm (see the class): the actions (shape
    /// (num_envs, joints), float64) are torques in N m, or in [-1, 1] with
    /// normalised actions.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Stepped<'py>> {
        let (tau, active) = self.torques(&actions)?;
        let num = self.num_envs;
        for i in (0..num).filter(|&i| !active[i]) {
            if !std::mem::take(&mut self.rows.fresh[i]) {
                let base = self.config.inner.clone();
                self.start(i, &base, 0.0)?;
            }
        }
        let (w, dt) = (self.options.energy_weight, self.timing.control_period);
        let mut rewards = vec![0.0; num];
        let failed = match &mut self.arms {
            Arms::Lanes(groups) => {
                let rows = &mut self.rows;
                py.detach(|| step_lanes(groups, rows, &tau, &active, (w, dt), &mut rewards))
            }
            Arms::Alone(_) => self.step_alone(&tau, &active, (w, dt), &mut rewards),
        };
        let r = &mut self.rows;
        let (mut terminated, mut truncated) = (vec![false; num], vec![false; num]);
        for i in (0..num).filter(|&i| active[i]) {
            r.elapsed[i] += 1;
            let limit = self.options.max_steps.is_some_and(|m| r.elapsed[i] >= m);
            truncated[i] = limit || (r.live[i] && r.last[i]);
        }
        for (i, _) in &failed {
            terminated[*i] = true;
            r.t[*i] = f64::NAN;
            r.step[*i] = -1;
        }
        for i in 0..num {
            r.pending[i] = terminated[i] || truncated[i];
        }
        let (obs, cos, sin, t, step) = self.state(py);
        Ok((
            obs,
            Array1::from_vec(rewards).into_pyarray(py),
            Array1::from_vec(terminated).into_pyarray(py),
            Array1::from_vec(truncated).into_pyarray(py),
            cos,
            sin,
            t,
            step,
            failed,
        ))
    }

    /// Every arm's last observation, cos and sin of its segments' absolute
    /// angles, its time and its control step, as `step` gives them.
    fn state<'py>(&self, py: Python<'py>) -> State<'py> {
        let (r, num, n) = (&self.rows, self.num_envs, self.kin.joints());
        let shape = |v: &[f64], cols: usize| {
            Array2::from_shape_vec((num, cols), v.to_vec())
                .expect("rows of the simulation")
                .into_pyarray(py)
        };
        (
            shape(&r.obs, 2 * n + 4),
            shape(&r.cos, n),
            shape(&r.sin, n),
            PyArray1::from_slice(py, &r.t),
            PyArray1::from_slice(py, &r.step),
        )
    }

    /// The number of arms.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Whether the arms step in the batched engine's lanes.
    #[getter]
    fn batched(&self) -> bool {
        matches!(self.arms, Arms::Lanes(_))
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

    /// Control steps in an episode (sim.duration / sim.control_period).
    #[getter]
    fn steps(&self) -> usize {
        self.timing.steps()
    }
}
