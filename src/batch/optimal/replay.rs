//! The check that an optimum is a motion the arm can make: its torques,
//! replayed on an engine (ODE by default) as a feed-forward torque with a
//! light PD around its own joint trajectory, must reproduce the trajectory
//! and its energy. The optimum's torques come from the rigid engine's
//! inverse dynamics on a sampled grid; a replay that drifts from it says the
//! grid, the engine or the model disagree.

use serde::Serialize;

use super::cycle::Sampled;
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::sim::control::{Controller, Observation};
use crate::sim::driver;
use crate::sim::engine::{EngineError, EngineKind, OdeArm, RigidArm, Stepper};
use crate::sim::kinematics::Kinematics;
use crate::sim::metrics::MetricsRecorder;

/// The PD around the optimum's trajectory: stiffness (N m/rad) and
/// damping (N m s/rad) per joint, light beside the torques it corrects
/// (the paper arm's gravity torques are several N m).
pub const REPLAY_GAINS: [f64; 2] = [5.0, 0.5];

/// Cycles replayed; the last one is measured (the first ones take the arm
/// from rest onto the cycle).
pub const REPLAY_CYCLES: usize = 4;

/// The control and physics step of a replay (s): the optimum's grid is
/// interpolated at each step, so the step is small beside it.
pub const REPLAY_STEP_S: f64 = 0.001;

/// What a replay measured over its last cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Replay {
    /// The engine.
    pub engine: EngineKind,
    /// RMS over joints and samples of the angle's distance from the
    /// optimum's (rad).
    pub joint_rms_rad: f64,
    /// RMS fingertip distance from the target (m).
    pub rms_error_m: f64,
    /// The paper's E of the torques applied (feed-forward and PD) (J).
    pub energy_j: f64,
    /// The share of the applied torques that the PD gave: RMS of the PD's
    /// torque over RMS of the total.
    pub feedback_share: f64,
}

/// Feed-forward torques of a sampled cycle plus a PD around its angles,
/// interpolated linearly and periodically on its grid.
struct FeedForward<'a> {
    s: &'a Sampled,
    period: f64,
    /// Measures from this time on (s).
    from: f64,
    sq_joint: f64,
    sq_pd: f64,
    sq_total: f64,
    count: usize,
}

impl FeedForward<'_> {
    /// Row `k` of `rows` and the next one (periodically) mixed by `f`.
    fn lerp(rows: &[[f64; 3]], k: usize, f: f64) -> [f64; 3] {
        let (a, b) = (rows[k], rows[(k + 1) % rows.len()]);
        std::array::from_fn(|i| a[i] + f * (b[i] - a[i]))
    }
}

impl Controller for FeedForward<'_> {
    fn torque(&mut self, obs: &Observation<'_>, _: &Kinematics, _: f64, tau: &mut [f64]) {
        let n = self.s.t.len();
        let pos = obs.t.rem_euclid(self.period) / self.period * n as f64;
        let k = (pos.floor() as usize).min(n - 1);
        let f = pos - k as f64;
        // The last row's successor is the first a period on: its angles
        // differ from the first row's by the turns the cycle unwrapped,
        // none for the cycles a search returns.
        let (ff, q, qd) = (
            Self::lerp(&self.s.tau, k, f),
            Self::lerp(&self.s.q, k, f),
            Self::lerp(&self.s.qd, k, f),
        );
        let [kp, kd] = REPLAY_GAINS;
        let measured = obs.t >= self.from;
        for i in 0..3 {
            let pd = kp * (q[i] - obs.theta[i]) + kd * (qd[i] - obs.omega[i]);
            tau[i] = ff[i] + pd;
            if measured {
                self.sq_joint += (q[i] - obs.theta[i]).powi(2);
                self.sq_pd += pd * pd;
                self.sq_total += tau[i] * tau[i];
            }
        }
        self.count += usize::from(measured);
    }
}

/// Replays `cycle` (sampled on one period of `config`'s task) on `engine`,
/// from rest at its first posture, for [`REPLAY_CYCLES`] cycles.
///
/// # Errors
///
/// When the replay's configuration is out of range (a posture an arm
/// cannot start in) or the engine stops.
pub fn replay(
    config: &Config,
    cycle: &Sampled,
    period: f64,
    engine: EngineKind,
) -> Result<Replay, RunError> {
    let mut c = config.clone();
    c.sim.engine = engine;
    c.sim.duration = period * REPLAY_CYCLES as f64;
    c.sim.control_period = REPLAY_STEP_S;
    c.sim.substeps = 1;
    c.sim.sampling = Default::default();
    c.load = Default::default();
    c.lesion = Default::default();
    c.arm.initial_angles_deg = cycle.q[0].iter().map(|q| q.to_degrees()).collect();
    let c: ValidConfig = c.validated()?;
    let arm = c.arm()?;
    let kin = Kinematics::new(arm.lengths());
    let timing = c.timing();
    let mut metrics = MetricsRecorder::new(c.window_steps(), timing.sample_period());
    let mut ff = FeedForward {
        s: cycle,
        period,
        from: period * (REPLAY_CYCLES - 1) as f64,
        sq_joint: 0.0,
        sq_pd: 0.0,
        sq_total: 0.0,
        count: 0,
    };
    let mut drive = |e: &mut dyn crate::sim::engine::Engine| {
        driver::run(e, &mut ff, &c.target, &kin, &timing, &mut metrics)
    };
    let _quick =
        (engine == EngineKind::Ode && c.world.stepper == Stepper::Quick).then(ode::quick_step_run);
    match engine {
        EngineKind::Ode => {
            let world = ode::World::new().map_err(EngineError::from)?;
            let mut a = OdeArm::new(&world, &arm, &c.ode_settings())?;
            drive(&mut a)?;
        }
        EngineKind::Rigid => {
            let mut a = RigidArm::new(&arm, c.world.gravity, c.sim.integrator)?;
            drive(&mut a)?;
        }
    }
    let last = metrics.cycles().last().cloned();
    let last = last.ok_or_else(|| {
        RunError::Invalid(crate::sim::ParameterError::new(
            "sim.duration",
            format!("{} s", c.sim.duration),
            "a replay long enough to complete a task cycle",
        ))
    })?;
    Ok(Replay {
        engine,
        joint_rms_rad: (ff.sq_joint / (3 * ff.count.max(1)) as f64).sqrt(),
        rms_error_m: last.rms_error_m,
        energy_j: last.energy_j,
        feedback_share: (ff.sq_pd / ff.sq_total.max(f64::MIN_POSITIVE)).sqrt(),
    })
}
