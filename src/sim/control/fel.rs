//! Feedback-error learning (Kawato & Gomi 1992, the paper's references [6]
//! and [7]): a feed-forward torque from an inverse model learned online, the
//! feedback command u of eq. (1) being the model's error signal.
//!
//! tau = u + W phi(r, rdot), dW/dt = eta u phi^T, per joint, with u PD's
//! torque (eq. 1 without its integral), phi a fixed basis of the target's
//! state and eta the learning rates (1/s). The controller is given what
//! tacit learning is given: the kinematics (for u's J^T) and the target; no
//! dynamic parameter reaches it. Its basis is generic (every monomial of
//! degree at most 2 in the target's displacement and velocity), so the
//! model has to learn the arm's torques rather than be told their form; a
//! basis written from the arm's equations of motion would be another law
//! (computed-torque learning) and is not this one.
//!
//! With the constant feature alone, dW/dt = eta u and tau = u + W is tacit
//! learning's feedback reading with C = eta (tau = u + C integral(u dt)):
//! tacit learning is feedback-error learning with the poorest basis, and
//! this law is that one with a richer one (tests/fel.rs holds the two
//! together).

use super::{Controller, Gains, Lesion, Observation, TacitController};
use crate::sim::kinematics::Kinematics;

/// The number of basis functions: 1, the 4 displacements and velocities,
/// and their 10 products of degree 2.
pub const FEATURES: usize = 15;

/// The time scale (s) that makes the target's velocity dimensionless
/// (v T / L): it puts the velocity's features on the order of the
/// displacement's for reaches of about a second. A scale of the basis, not
/// a model of the arm.
pub const VELOCITY_SCALE_S: f64 = 0.25;

/// Feedback-error learning over [`FEATURES`] basis functions.
#[derive(Debug, Clone)]
pub struct FelController {
    /// PD, whose torque is the feedback command u.
    feedback: TacitController,
    /// The learning rates eta (1/s), per joint.
    rates: Vec<f64>,
    /// The inverse model's weights (N m), per joint, [`FEATURES`] each.
    weights: Vec<[f64; FEATURES]>,
    /// How many of the features are used (1 ..= [`FEATURES`]): 1 keeps the
    /// constant only (tacit learning's integral).
    used: usize,
    /// The target at the first control step (m), the displacements' origin.
    origin: Option<[f64; 2]>,
    /// The target at the previous control step (m).
    previous: Option<[f64; 2]>,
    /// Whether the weights learn (false after a [`Lesion::Hold`]).
    learning: bool,
}

impl FelController {
    /// Feedback-error learning with eq. (1)'s feedback gains and the rates
    /// `gains.c` (1/s), over the full basis.
    pub fn new(gains: Gains) -> FelController {
        FelController::with_features(gains, FEATURES)
    }

    /// The same over the first `used` basis functions (1 ..= [`FEATURES`];
    /// 1 is the constant alone).
    ///
    /// # Panics
    ///
    /// When `used` is 0 or above [`FEATURES`].
    pub fn with_features(gains: Gains, used: usize) -> FelController {
        assert!((1..=FEATURES).contains(&used), "{used} features");
        let n = gains.a.len();
        FelController {
            rates: gains.c.clone(),
            feedback: TacitController::pd(gains),
            weights: vec![[0.0; FEATURES]; n],
            used,
            origin: None,
            previous: None,
            learning: true,
        }
    }

    /// The inverse model's weights (N m), per joint.
    pub fn weights(&self) -> &[[f64; FEATURES]] {
        &self.weights
    }

    /// The basis at target `r` (m) observed `dt` s after the previous one,
    /// with `reach` (m) the arm's length.
    fn basis(&mut self, r: [f64; 2], dt: f64, reach: f64) -> [f64; FEATURES] {
        let origin = *self.origin.get_or_insert(r);
        let previous = self.previous.replace(r).unwrap_or(r);
        let s = [
            (r[0] - origin[0]) / reach,
            (r[1] - origin[1]) / reach,
            (r[0] - previous[0]) / dt * VELOCITY_SCALE_S / reach,
            (r[1] - previous[1]) / dt * VELOCITY_SCALE_S / reach,
        ];
        let mut phi = [0.0; FEATURES];
        phi[0] = 1.0;
        phi[1..5].copy_from_slice(&s);
        let mut k = 5;
        for i in 0..4 {
            for j in i..4 {
                phi[k] = s[i] * s[j];
                k += 1;
            }
        }
        phi
    }
}

impl Controller for FelController {
    fn torque(&mut self, obs: &Observation<'_>, kin: &Kinematics, dt: f64, tau: &mut [f64]) {
        self.feedback.torque(obs, kin, dt, tau);
        let reach: f64 = kin.lengths().iter().sum();
        let phi = self.basis(obs.target, dt, reach);
        let phi = &phi[..self.used];
        for ((t, w), eta) in tau.iter_mut().zip(&mut self.weights).zip(&self.rates) {
            let u = *t;
            // The model as it stood before this step: the weights learn
            // from this step's u only from the next step on, as tacit
            // learning's integral over [0, t) does.
            *t = u + w.iter().zip(phi).map(|(w, p)| w * p).sum::<f64>();
            if self.learning {
                for (w, p) in w.iter_mut().zip(phi) {
                    *w += eta * u * p * dt;
                }
            }
        }
    }

    /// Hold freezes the model, reset erases it.
    fn lesion(&mut self, lesion: Lesion) {
        match lesion {
            Lesion::None => {}
            Lesion::Hold => self.learning = false,
            Lesion::Reset => self.weights.iter_mut().for_each(|w| w.fill(0.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::IntegralMode;

    fn gains() -> Gains {
        Gains {
            k: 50.0,
            a: vec![0.5; 3],
            b: vec![0.3; 3],
            c: vec![2.0, 1.0, 0.5],
            neutral: vec![0.3, 0.6, 0.1],
        }
    }

    fn drive(c: &mut dyn Controller, steps: usize) -> Vec<Vec<f64>> {
        let kin = Kinematics::new(&[0.3, 0.3, 0.1]);
        let mut pose = kin.new_pose();
        let (theta, omega) = ([0.2, 0.9, 0.3], [0.1, -0.2, 0.05]);
        kin.set_pose(&theta, &mut pose);
        (0..steps)
            .map(|k| {
                let t = k as f64 * 0.01;
                let obs = Observation {
                    t,
                    theta: &theta,
                    omega: &omega,
                    pose: &pose,
                    target: [0.3, -0.3 - 0.2 * (std::f64::consts::PI * t).sin()],
                };
                let mut tau = vec![0.0; 3];
                c.torque(&obs, &kin, 0.01, &mut tau);
                tau
            })
            .collect()
    }

    #[test]
    fn the_constant_alone_is_tacit_learning() {
        let fel = drive(&mut FelController::with_features(gains(), 1), 200);
        let tacit = drive(
            &mut TacitController::tacit(gains(), IntegralMode::Feedback),
            200,
        );
        for (a, b) in fel.iter().flatten().zip(tacit.iter().flatten()) {
            approx::assert_relative_eq!(a, b, max_relative = 1e-12, epsilon = 1e-12);
        }
    }

    #[test]
    fn the_first_step_is_pd_and_the_full_basis_differs_later() {
        let mut pd = TacitController::pd(gains());
        let full = drive(&mut FelController::new(gains()), 50);
        assert_eq!(full[0], drive(&mut pd, 1)[0]);
        let one = drive(&mut FelController::with_features(gains(), 1), 50);
        assert!(full[49].iter().zip(&one[49]).any(|(a, b)| a != b));
    }

    #[test]
    fn hold_freezes_and_reset_erases_the_model() {
        let mut c = FelController::new(gains());
        drive(&mut c, 20);
        let w = c.weights().to_vec();
        assert!(w.iter().flatten().any(|w| *w != 0.0));
        c.lesion(Lesion::Hold);
        drive(&mut c, 5);
        assert_eq!(c.weights(), &w[..]);
        c.lesion(Lesion::Reset);
        assert!(c.weights().iter().flatten().all(|w| *w == 0.0));
    }
}
