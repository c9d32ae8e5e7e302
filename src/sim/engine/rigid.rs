//! The rigid engine: the arm with its state (q, qd), stepped by a chosen
//! [`Integrator`]. A 3-segment arm (the paper's) runs on the closed-form
//! dynamics of [`super::planar3`], with the posture's trigonometry computed
//! once per step and shared with the controller ([`Engine::pose`]); any
//! other arm on the general recursive dynamics of [`super::dynamics`]
//! ([`PlanarChain`]), which also stays the reference of the tests.
//!
//! Against ODE: semi-implicit Euler at 1 ms follows ODE's `dWorldStep` on the
//! paper's 60-s runs to about 1e-5 m of endpoint; RK4 differs from both by
//! about 4e-4 m, the first-order error of the two Euler-type steppers
//! (`reach xval`, [`crate::study::xval`]). Semi-implicit Euler on (q, qd)
//! is not symplectic when M depends on q: without torque its energy error is
//! first order in h and creeps over long runs (0.7 % at 10 s, 1.5 % at 20 s
//! on a free triple-pendulum swing at 1 ms), where ODE's stayed within 0.3 %.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::dynamics::{MechanicalEnergy, PlanarChain};
use super::planar3::{Planar3, Trig3};
use super::{Engine, EngineError};
use crate::sim::kinematics::{Kinematics, Pose};
use crate::sim::model::Arm;

/// How the rigid engine integrates the equations of motion over one step h.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: qd += h qdd(q, qd), then q += h qd
    /// with the new rate. First order; the integrator that matches ODE's
    /// `dWorldStep` (docs/model.md section 4).
    #[default]
    Sie,
    /// Classic fourth-order Runge-Kutta on (q, qd), the torque held constant
    /// over the step.
    Rk4,
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Integrator::Sie => "sie",
            Integrator::Rk4 => "rk4",
        })
    }
}

/// The arm on the rigid engine: its dynamics with its state (q, qd),
/// stepped by the chosen [`Integrator`].
#[derive(Debug, Clone)]
pub struct RigidArm {
    /// The general dynamics: the model of any arm other than 3 segments,
    /// and of the energy of every arm.
    chain: PlanarChain,
    integrator: Integrator,
    state: State,
}

/// The state, and the model that steps it.
#[derive(Debug, Clone)]
enum State {
    /// A 3-segment arm on the closed-form dynamics.
    Three {
        model: Planar3,
        /// Joint angles (rad) and rates (rad/s).
        q: [f64; 3],
        qd: [f64; 3],
        /// The trigonometry of `q`.
        trig: Trig3,
    },
    /// Any other arm on the general recursive dynamics of `chain`.
    General {
        /// Joint angles (rad) and rates (rad/s).
        q: DVector<f64>,
        qd: DVector<f64>,
        /// RK4 stages k_q (rates) and k_v (accelerations), and the
        /// intermediate state; k_v[0] is the SIE acceleration.
        kq: Box<[DVector<f64>; 4]>,
        kv: Box<[DVector<f64>; 4]>,
        q_mid: DVector<f64>,
        qd_mid: DVector<f64>,
    },
}

impl RigidArm {
    /// The arm at rest in its initial posture, in a gravity field `gravity`
    /// (m/s^2, world x-y), integrated by `integrator`.
    ///
    /// # Errors
    ///
    /// [`EngineError::NonFiniteGravity`] for a non-finite gravity.
    pub fn new(arm: &Arm, gravity: [f64; 2], integrator: Integrator) -> Result<Self, EngineError> {
        Self::build(arm, gravity, integrator, true)
    }

    /// [`RigidArm::new`] on the general recursive dynamics whatever the
    /// number of segments: the reference the closed form is checked against
    /// (about twice as slow for the paper's arm).
    ///
    /// # Errors
    ///
    /// As [`RigidArm::new`].
    pub fn with_general_dynamics(
        arm: &Arm,
        gravity: [f64; 2],
        integrator: Integrator,
    ) -> Result<Self, EngineError> {
        Self::build(arm, gravity, integrator, false)
    }

    fn build(
        arm: &Arm,
        gravity: [f64; 2],
        integrator: Integrator,
        closed_form: bool,
    ) -> Result<Self, EngineError> {
        let n = arm.len();
        let chain = PlanarChain::new(arm, gravity)?;
        let model = Planar3::new(arm, gravity)?.filter(|_| closed_form);
        let state = match model {
            Some(model) => {
                let q = three(arm.initial_angles());
                State::Three {
                    model,
                    q,
                    qd: [0.0; 3],
                    trig: Trig3::new(&q),
                }
            }
            None => State::General {
                q: DVector::from_column_slice(arm.initial_angles()),
                qd: DVector::zeros(n),
                kq: Box::new(std::array::from_fn(|_| DVector::zeros(n))),
                kv: Box::new(std::array::from_fn(|_| DVector::zeros(n))),
                q_mid: DVector::zeros(n),
                qd_mid: DVector::zeros(n),
            },
        };
        Ok(RigidArm {
            chain,
            integrator,
            state,
        })
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Whether the arm runs on the closed-form 3-link dynamics (rather than
    /// the general recursive pass).
    pub fn closed_form(&self) -> bool {
        matches!(self.state, State::Three { .. })
    }

    /// The chain's general dynamics.
    pub fn chain(&self) -> &PlanarChain {
        &self.chain
    }

    /// The chain's general dynamics, for computations at any state (its
    /// scratch is mutable; the arm's state is not touched).
    pub fn chain_mut(&mut self) -> &mut PlanarChain {
        &mut self.chain
    }

    /// Sets the state: angles `q` (rad) and rates `qd` (rad/s).
    pub fn set_state(&mut self, q_new: &[f64], qd_new: &[f64]) {
        match &mut self.state {
            State::Three { q, qd, trig, .. } => {
                *q = three(q_new);
                *qd = three(qd_new);
                *trig = Trig3::new(q);
            }
            State::General { q, qd, .. } => {
                q.copy_from_slice(q_new);
                qd.copy_from_slice(qd_new);
            }
        }
    }

    /// The joint angles (rad) and rates (rad/s).
    fn state(&self) -> (&[f64], &[f64]) {
        match &self.state {
            State::Three { q, qd, .. } => (q, qd),
            State::General { q, qd, .. } => (q.as_slice(), qd.as_slice()),
        }
    }

    /// The mechanical energy of the current state (J).
    pub fn energy(&self) -> MechanicalEnergy {
        let (q, qd) = self.state();
        self.chain.energy(q, qd)
    }
}

impl State {
    /// One semi-implicit Euler step of `h` (s).
    fn step_sie(
        &mut self,
        chain: &mut PlanarChain,
        tau: &[f64],
        h: f64,
    ) -> Result<(), EngineError> {
        match self {
            State::Three { model, q, qd, trig } => {
                // The hot path: the posture's trigonometry is the one computed
                // at the end of the last step (and given to the controller);
                // the new posture's is computed once, here.
                let qdd = model.accelerations(trig, q, qd, &three(tau))?;
                for i in 0..3 {
                    qd[i] += h * qdd[i];
                    q[i] += h * qd[i];
                }
                *trig = Trig3::new(q);
            }
            State::General { q, qd, kv, .. } => {
                let qdd = &mut kv[0];
                chain.forward_dynamics(q.as_slice(), qd.as_slice(), tau, qdd.as_mut_slice())?;
                qd.axpy(h, qdd, 1.0);
                q.axpy(h, qd, 1.0);
            }
        }
        Ok(())
    }

    /// One classic fourth-order Runge-Kutta step of `h` (s).
    fn step_rk4(
        &mut self,
        chain: &mut PlanarChain,
        tau: &[f64],
        h: f64,
    ) -> Result<(), EngineError> {
        let w = h / 6.0;
        match self {
            State::Three { model, q, qd, trig } => {
                let tau = three(tau);
                let f = |qs: &[f64; 3], vs: &[f64; 3]| {
                    model.accelerations(&Trig3::new(qs), qs, vs, &tau)
                };
                let (mut kq, mut kv) = ([[0.0; 3]; 4], [[0.0; 3]; 4]);
                kq[0] = *qd;
                kv[0] = f(q, qd)?;
                // Stages 2..4 at q + c h k_q[s-1], qd + c h k_v[s-1], c = 1/2, 1/2, 1.
                for (st, c) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
                    let qm: [f64; 3] = std::array::from_fn(|i| q[i] + c * h * kq[st - 1][i]);
                    let vm: [f64; 3] = std::array::from_fn(|i| qd[i] + c * h * kv[st - 1][i]);
                    kq[st] = vm;
                    kv[st] = f(&qm, &vm)?;
                }
                for (k, c) in [(0, w), (1, 2.0 * w), (2, 2.0 * w), (3, w)] {
                    for i in 0..3 {
                        q[i] += c * kq[k][i];
                        qd[i] += c * kv[k][i];
                    }
                }
                *trig = Trig3::new(q);
            }
            State::General {
                q,
                qd,
                kq,
                kv,
                q_mid,
                qd_mid,
            } => {
                // Stage 1 at (q, qd).
                kq[0].copy_from(qd);
                chain.forward_dynamics(q.as_slice(), qd.as_slice(), tau, kv[0].as_mut_slice())?;
                // Stages 2..4 at q + c h k_q[s-1], qd + c h k_v[s-1], c = 1/2, 1/2, 1.
                for (st, c) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
                    q_mid.copy_from(q);
                    q_mid.axpy(c * h, &kq[st - 1], 1.0);
                    qd_mid.copy_from(qd);
                    qd_mid.axpy(c * h, &kv[st - 1], 1.0);
                    kq[st].copy_from(qd_mid);
                    chain.forward_dynamics(
                        q_mid.as_slice(),
                        qd_mid.as_slice(),
                        tau,
                        kv[st].as_mut_slice(),
                    )?;
                }
                for (k, c) in [(0, w), (1, 2.0 * w), (2, 2.0 * w), (3, w)] {
                    q.axpy(c, &kq[k], 1.0);
                    qd.axpy(c, &kv[k], 1.0);
                }
            }
        }
        Ok(())
    }
}

impl Engine for RigidArm {
    fn joints(&self) -> usize {
        self.state().0.len()
    }

    fn angles(&self, out: &mut [f64]) {
        copy(out, self.state().0);
    }

    fn rates(&self, out: &mut [f64]) {
        copy(out, self.state().1);
    }

    fn pose(&self, kin: &Kinematics, theta: &[f64], pose: &mut Pose) {
        match &self.state {
            // The trigonometry the next step's dynamics will use.
            State::Three { trig, .. } => kin.set_pose_from_directions(&trig.cphi, &trig.sphi, pose),
            State::General { .. } => kin.set_pose(theta, pose),
        }
    }

    fn change_mass_properties(&mut self, arm: &Arm) -> Result<(), EngineError> {
        super::check_same_kinematics(self.chain.lengths(), arm)?;
        let (q, qd) = self.state();
        let (q, qd) = (q.to_vec(), qd.to_vec());
        let closed_form = self.closed_form();
        *self = Self::build(arm, self.chain.gravity(), self.integrator, closed_form)?;
        self.set_state(&q, &qd);
        Ok(())
    }

    fn step(&mut self, tau: &[f64], dt: f64) -> Result<(), EngineError> {
        let joints = self.joints();
        if tau.len() != joints {
            return Err(EngineError::TorqueCount {
                torques: tau.len(),
                joints,
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(EngineError::InvalidStep(dt));
        }
        if let Some(i) = tau.iter().position(|t| !t.is_finite()) {
            return Err(EngineError::NonFiniteTorque {
                joint: i + 1,
                value: tau[i],
            });
        }
        match self.integrator {
            Integrator::Sie => self.state.step_sie(&mut self.chain, tau, dt),
            Integrator::Rk4 => self.state.step_rk4(&mut self.chain, tau, dt),
        }
    }
}

/// `out = v` for the few values of a joint vector: element by element, which
/// compiles to moves where `copy_from_slice` calls `memmove`.
#[inline]
fn copy(out: &mut [f64], v: &[f64]) {
    assert_eq!(out.len(), v.len(), "one value per joint");
    for (o, x) in out.iter_mut().zip(v) {
        *o = *x;
    }
}

/// The first three values of `v` (a 3-segment arm's angles, rates or torques).
fn three(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::ArmConfig;

    #[test]
    fn rejects_bad_inputs() {
        let arm = Arm::new(ArmConfig::paper()).unwrap();
        assert!(PlanarChain::new(&arm, [f64::NAN, -9.81]).is_err());
        let mut e = RigidArm::new(&arm, [0.0, -9.81], Integrator::Sie).unwrap();
        assert!(e.step(&[0.0; 2], 1e-3).is_err());
        assert!(e.step(&[0.0, f64::INFINITY, 0.0], 1e-3).is_err());
        assert!(e.step(&[0.0; 3], 0.0).is_err());
        assert!(e.step(&[0.0; 3], f64::NAN).is_err());
        e.step(&[0.0; 3], 1e-3).unwrap();
    }

    #[test]
    fn starts_at_rest_in_the_initial_posture() {
        let arm = Arm::new(ArmConfig::paper()).unwrap();
        let e = RigidArm::new(&arm, [0.0, -9.81], Integrator::Rk4).unwrap();
        let (mut q, mut w) = ([1.0; 3], [1.0; 3]);
        e.angles(&mut q);
        e.rates(&mut w);
        assert_eq!(q, [0.0, std::f64::consts::FRAC_PI_2, 0.0]);
        assert_eq!(w, [0.0; 3]);
        assert_eq!(e.integrator(), Integrator::Rk4);
        assert_eq!(e.joints(), 3);
    }

    /// The closed-form 3-link engine follows the general recursive one over
    /// a run of the paper's arm and controller, with either integrator: they
    /// differ only by round-off.
    #[test]
    fn the_closed_form_engine_follows_the_general_one() {
        use crate::sim::control::{Controller, Gains, Observation, TacitController};
        use crate::sim::target::{Target, VerticalSine};
        let arm = Arm::new(ArmConfig::paper()).unwrap();
        let kin = Kinematics::new(arm.lengths());
        for integrator in [Integrator::Sie, Integrator::Rk4] {
            let mut fast = RigidArm::new(&arm, [0.0, -9.81], integrator).unwrap();
            let mut general =
                RigidArm::with_general_dynamics(&arm, [0.0, -9.81], integrator).unwrap();
            assert!(fast.closed_form() && !general.closed_form());
            let gains = Gains {
                k: 100.0,
                a: vec![0.5; 3],
                b: vec![1.0; 3],
                c: vec![1.0; 3],
                neutral: arm.initial_angles().to_vec(),
            };
            let mut ctrl =
                TacitController::tacit(gains, crate::sim::control::IntegralMode::Feedback);
            let target = VerticalSine::paper();
            let (mut q, mut w, mut tau) = ([0.0; 3], [0.0; 3], [0.0; 3]);
            let mut pose = kin.new_pose();
            let mut worst = 0.0_f64;
            for k in 0..4000 {
                let t = k as f64 * 1e-3;
                fast.angles(&mut q);
                fast.rates(&mut w);
                fast.pose(&kin, &q, &mut pose);
                let obs = Observation {
                    t,
                    theta: &q,
                    omega: &w,
                    pose: &pose,
                    target: target.position(t),
                };
                ctrl.torque(&obs, &kin, 1e-3, &mut tau);
                fast.step(&tau, 1e-3).unwrap();
                general.step(&tau, 1e-3).unwrap();
                let (mut qg, mut qf) = ([0.0; 3], [0.0; 3]);
                general.angles(&mut qg);
                fast.angles(&mut qf);
                for i in 0..3 {
                    worst = worst.max((qg[i] - qf[i]).abs());
                }
            }
            assert!(
                worst < 1e-11,
                "{integrator}: angles differ by up to {worst:e} rad"
            );
        }
    }
}
