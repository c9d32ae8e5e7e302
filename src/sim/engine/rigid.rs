//! The rigid engine: the arm as a [`PlanarChain`] (the reduced-coordinate
//! dynamics of [`super::dynamics`]) with its state (q, qd), stepped by a
//! chosen [`Integrator`].
//!
//! Against ODE: semi-implicit Euler at 1 ms follows ODE's `dWorldStep` on the
//! paper's 60-s runs to about 1e-5 m of endpoint; RK4 differs from both by
//! about 4e-4 m, the first-order error of the two Euler-type steppers
//! (`reach xval`, [`crate::analysis::xval`]). Semi-implicit Euler on (q, qd)
//! is not symplectic when M depends on q: without torque its energy error is
//! first order in h and creeps over long runs (0.7 % at 10 s, 1.5 % at 20 s
//! on a free triple-pendulum swing at 1 ms), where ODE's stayed within 0.3 %.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::dynamics::{MechanicalEnergy, PlanarChain};
use super::{Engine, EngineError};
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

/// The arm on the rigid engine: a [`PlanarChain`] with its state (q, qd),
/// stepped by the chosen [`Integrator`].
#[derive(Debug, Clone)]
pub struct RigidArm {
    chain: PlanarChain,
    integrator: Integrator,
    /// Joint angles (rad).
    q: DVector<f64>,
    /// Joint rates (rad/s).
    qd: DVector<f64>,
    // Integrator scratch: RK4 stages k_q (rates) and k_v (accelerations),
    // and the intermediate state.
    kq: [DVector<f64>; 4],
    kv: [DVector<f64>; 4],
    q_mid: DVector<f64>,
    qd_mid: DVector<f64>,
}

impl RigidArm {
    /// The arm at rest in its initial posture, in a gravity field `gravity`
    /// (m/s^2, world x-y), integrated by `integrator`.
    ///
    /// # Errors
    ///
    /// [`EngineError::NonFiniteGravity`] for a non-finite gravity.
    pub fn new(arm: &Arm, gravity: [f64; 2], integrator: Integrator) -> Result<Self, EngineError> {
        let n = arm.len();
        let chain = PlanarChain::new(arm, gravity)?;
        Ok(RigidArm {
            chain,
            integrator,
            q: DVector::from_column_slice(arm.initial_angles()),
            qd: DVector::zeros(n),
            kq: std::array::from_fn(|_| DVector::zeros(n)),
            kv: std::array::from_fn(|_| DVector::zeros(n)),
            q_mid: DVector::zeros(n),
            qd_mid: DVector::zeros(n),
        })
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// The chain's dynamics.
    pub fn chain(&self) -> &PlanarChain {
        &self.chain
    }

    /// The chain's dynamics, for computations at any state (its scratch is
    /// mutable; the arm's state is not touched).
    pub fn chain_mut(&mut self) -> &mut PlanarChain {
        &mut self.chain
    }

    /// Sets the state: angles `q` (rad) and rates `qd` (rad/s).
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) {
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
    }

    /// The mechanical energy of the current state (J).
    pub fn energy(&self) -> MechanicalEnergy {
        self.chain.energy(self.q.as_slice(), self.qd.as_slice())
    }

    fn step_sie(&mut self, tau: &[f64], h: f64) -> Result<(), EngineError> {
        let qdd = &mut self.kv[0];
        self.chain.forward_dynamics(
            self.q.as_slice(),
            self.qd.as_slice(),
            tau,
            qdd.as_mut_slice(),
        )?;
        self.qd.axpy(h, qdd, 1.0);
        self.q.axpy(h, &self.qd, 1.0);
        Ok(())
    }

    fn step_rk4(&mut self, tau: &[f64], h: f64) -> Result<(), EngineError> {
        // Stage 1 at (q, qd).
        self.kq[0].copy_from(&self.qd);
        self.chain.forward_dynamics(
            self.q.as_slice(),
            self.qd.as_slice(),
            tau,
            self.kv[0].as_mut_slice(),
        )?;
        // Stages 2..4 at q + c h k_q[s-1], qd + c h k_v[s-1], c = 1/2, 1/2, 1.
        for (s, c) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
            self.q_mid.copy_from(&self.q);
            self.q_mid.axpy(c * h, &self.kq[s - 1], 1.0);
            self.qd_mid.copy_from(&self.qd);
            self.qd_mid.axpy(c * h, &self.kv[s - 1], 1.0);
            self.kq[s].copy_from(&self.qd_mid);
            self.chain.forward_dynamics(
                self.q_mid.as_slice(),
                self.qd_mid.as_slice(),
                tau,
                self.kv[s].as_mut_slice(),
            )?;
        }
        let w = h / 6.0;
        for (k, c) in [(0, w), (1, 2.0 * w), (2, 2.0 * w), (3, w)] {
            self.q.axpy(c, &self.kq[k], 1.0);
            self.qd.axpy(c, &self.kv[k], 1.0);
        }
        Ok(())
    }
}

impl Engine for RigidArm {
    fn joints(&self) -> usize {
        self.q.len()
    }

    fn angles(&self, out: &mut [f64]) {
        out.copy_from_slice(self.q.as_slice());
    }

    fn rates(&self, out: &mut [f64]) {
        out.copy_from_slice(self.qd.as_slice());
    }

    fn step(&mut self, tau: &[f64], dt: f64) -> Result<(), EngineError> {
        if tau.len() != self.q.len() {
            return Err(EngineError::TorqueCount {
                torques: tau.len(),
                joints: self.q.len(),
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
            Integrator::Sie => self.step_sie(tau, dt),
            Integrator::Rk4 => self.step_rk4(tau, dt),
        }
    }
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
}
