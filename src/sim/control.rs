//! Controllers: what a control law computes at each control step
//! ([`Controller`]), and PD and tacit learning (the paper's eq. 1,
//! [`TacitController`]), and feedback-error learning beside them
//! ([`FelController`]); the laws that make them from a configuration are
//! [`crate::config::laws`].
//!
//! tau = -J^T(theta) k dx - A (theta - theta_n) - B thetadot + C * integral,
//! with dx = x - r (fingertip minus target, m). A controller sees only time,
//! joint angles and rates, the target and the arm's kinematics; it never knows
//! which engine runs the arm, and no dynamic parameter reaches it.

use serde::{Deserialize, Serialize};

use super::kinematics::{Kinematics, Pose};

mod fel;

pub use fel::{FelController, FEATURES as FEL_FEATURES};

/// What a controller observes at one control step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Time (s).
    pub t: f64,
    /// Joint angles (rad), docs/model.md section 2 convention.
    pub theta: &'a [f64],
    /// Joint rates (rad/s).
    pub omega: &'a [f64],
    /// The posture (segment directions and fingertip), from the kinematics.
    pub pose: &'a Pose,
    /// Target position (m).
    pub target: [f64; 2],
}

/// A joint-torque controller run at a fixed control period.
pub trait Controller {
    /// Writes the joint torques (N m) to hold over the next control period of
    /// `dt` seconds into `tau`, and advances any internal state by `dt`.
    fn torque(&mut self, obs: &Observation<'_>, kin: &Kinematics, dt: f64, tau: &mut [f64]);

    /// Applies `lesion` to what the controller has learned, from the next
    /// control step on. A controller that learns nothing has nothing to
    /// lesion: the default leaves it as it is.
    fn lesion(&mut self, _lesion: Lesion) {}
}

/// A boxed controller (what a control law makes) is a controller.
impl<C: Controller + ?Sized> Controller for Box<C> {
    #[inline]
    fn torque(&mut self, obs: &Observation<'_>, kin: &Kinematics, dt: f64, tau: &mut [f64]) {
        (**self).torque(obs, kin, dt, tau);
    }

    fn lesion(&mut self, lesion: Lesion) {
        (**self).lesion(lesion);
    }
}

/// What the integral term of tacit learning accumulates (docs/model.md section 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegralMode {
    /// tau = u + C * integral(u dt), u the feedback torque (our default reading).
    Feedback,
    /// tau = u + C * integral(tau dt), the literal recursion (positive feedback).
    Output,
}

/// A lesion of tacit learning's integral, applied part-way through a run
/// ([`Controller::lesion`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Lesion {
    /// No lesion.
    #[default]
    None,
    /// Learning stops: the integral holds what it has accumulated, so the
    /// learned torque C * integral stays as it was.
    Hold,
    /// What was learned is erased: the integral is set to zero and goes on
    /// accumulating from there.
    Reset,
}

/// Gains of eq. (1), per joint where the paper says so.
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// Attractive-field stiffness k (N/m).
    pub k: f64,
    /// Joint stiffness A toward the neutral posture (N m/rad), per joint.
    pub a: Vec<f64>,
    /// Joint damping B (N m s/rad), per joint.
    pub b: Vec<f64>,
    /// Integral gains C (1/s), per joint.
    pub c: Vec<f64>,
    /// Neutral posture theta_n for the A term (rad), per joint.
    pub neutral: Vec<f64>,
}

/// Tacit learning (eq. 1); with `integral: None` it is the paper's PD controller.
#[derive(Debug, Clone)]
pub struct TacitController {
    gains: Gains,
    integral: Option<IntegralMode>,
    /// The integral of the accumulated signal over [0, t) (N m s), per joint.
    accumulated: Vec<f64>,
    feedback: Vec<f64>,
    /// Whether the integral accumulates (false after a [`Lesion::Hold`]).
    learning: bool,
}

impl TacitController {
    /// PD control: the feedback terms of eq. (1) without the integral.
    pub fn pd(gains: Gains) -> TacitController {
        Self::with_integral(gains, None)
    }

    /// Tacit learning with the given reading of the integral term.
    pub fn tacit(gains: Gains, mode: IntegralMode) -> TacitController {
        Self::with_integral(gains, Some(mode))
    }

    fn with_integral(gains: Gains, integral: Option<IntegralMode>) -> TacitController {
        let n = gains.a.len();
        TacitController {
            gains,
            integral,
            accumulated: vec![0.0; n],
            feedback: vec![0.0; n],
            learning: true,
        }
    }

    /// The accumulated integral (N m s) per joint; all zeros for PD.
    pub fn accumulated(&self) -> &[f64] {
        &self.accumulated
    }

    /// The feedback torque u = -J^T k dx - A (theta - theta_n) - B thetadot (N m).
    #[inline]
    fn feedback_torque(&mut self, obs: &Observation<'_>, kin: &Kinematics) {
        let g = &self.gains;
        let tip = obs.pose.fingertip();
        let dx = [tip[0] - obs.target[0], tip[1] - obs.target[1]];
        let force = [-g.k * dx[0], -g.k * dx[1]];
        kin.jacobian_transpose_at(obs.pose, force, &mut self.feedback);
        // Zipped rather than indexed: one pass with no bounds checks (this
        // runs every control step).
        let joints = g.a.iter().zip(&g.b).zip(&g.neutral);
        let state = obs.theta.iter().zip(obs.omega);
        for (u, (((a, b), n), (theta, omega))) in self.feedback.iter_mut().zip(joints.zip(state)) {
            *u += -a * (theta - n) - b * omega;
        }
    }
}

impl Controller for TacitController {
    #[inline]
    fn torque(&mut self, obs: &Observation<'_>, kin: &Kinematics, dt: f64, tau: &mut [f64]) {
        self.feedback_torque(obs, kin);
        let Some(mode) = self.integral else {
            tau.copy_from_slice(&self.feedback);
            return;
        };
        let integral = self.gains.c.iter().zip(self.accumulated.iter_mut());
        for ((t, &u), (c, acc)) in tau.iter_mut().zip(&self.feedback).zip(integral) {
            // The integral is over [0, t): it holds what was accumulated
            // before this step, so this step's torque depends on its own
            // feedback only through u.
            *t = u + c * *acc;
            if self.learning {
                *acc += match mode {
                    IntegralMode::Feedback => u,
                    IntegralMode::Output => *t,
                } * dt;
            }
        }
    }

    /// Hold stops the integral where it stands, reset zeroes it. PD has no
    /// integral, so a lesion leaves it as it is.
    fn lesion(&mut self, lesion: Lesion) {
        match lesion {
            Lesion::None => {}
            Lesion::Hold => self.learning = false,
            Lesion::Reset => self.accumulated.fill(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> Gains {
        Gains {
            k: 100.0,
            a: vec![0.5; 3],
            b: vec![1.0; 3],
            c: vec![1.0; 3],
            neutral: vec![0.0, std::f64::consts::FRAC_PI_2, 0.0],
        }
    }

    fn kin() -> Kinematics {
        Kinematics::new(&[0.31, 0.27, 0.10])
    }

    fn pose_of(theta: &[f64]) -> Pose {
        let mut pose = kin().new_pose();
        kin().set_pose(theta, &mut pose);
        pose
    }

    fn obs_at<'a>(
        theta: &'a [f64],
        omega: &'a [f64],
        pose: &'a Pose,
        target: [f64; 2],
    ) -> Observation<'a> {
        Observation {
            t: 0.0,
            theta,
            omega,
            pose,
            target,
        }
    }

    #[test]
    fn zero_error_and_rates_give_zero_torque() {
        let theta = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
        let omega = [0.0; 3];
        let pose = pose_of(&theta);
        let obs = obs_at(&theta, &omega, &pose, pose.fingertip());
        for mut c in [
            TacitController::pd(gains()),
            TacitController::tacit(gains(), IntegralMode::Feedback),
            TacitController::tacit(gains(), IntegralMode::Output),
        ] {
            let mut tau = [1.0; 3];
            for _ in 0..10 {
                c.torque(&obs, &kin(), 0.001, &mut tau);
                assert_eq!(tau, [0.0; 3]);
            }
            assert_eq!(c.accumulated(), &[0.0; 3]);
        }
    }

    #[test]
    fn pd_has_no_integral() {
        let theta = [0.1, 1.2, 0.0];
        let omega = [0.0; 3];
        let pose = pose_of(&theta);
        let obs = obs_at(&theta, &omega, &pose, [0.3, -0.3]);
        let mut c = TacitController::pd(gains());
        let mut first = [0.0; 3];
        c.torque(&obs, &kin(), 0.001, &mut first);
        let mut later = [0.0; 3];
        for _ in 0..1000 {
            c.torque(&obs, &kin(), 0.001, &mut later);
        }
        assert_eq!(
            first, later,
            "PD torque must not change for a constant state"
        );
        assert_eq!(c.accumulated(), &[0.0; 3]);
        assert!(first.iter().any(|t| t.abs() > 1e-3));
    }

    #[test]
    fn feedback_mode_accumulates_u() {
        let theta = [0.1, 1.2, 0.0];
        let omega = [0.2, -0.1, 0.3];
        let pose = pose_of(&theta);
        let obs = obs_at(&theta, &omega, &pose, [0.3, -0.3]);
        let mut pd = TacitController::pd(gains());
        let mut u = [0.0; 3];
        pd.torque(&obs, &kin(), 0.01, &mut u);

        let mut c = TacitController::tacit(gains(), IntegralMode::Feedback);
        let mut tau = [0.0; 3];
        let steps = 50;
        for k in 0..steps {
            c.torque(&obs, &kin(), 0.01, &mut tau);
            for i in 0..3 {
                // Before step k the integral holds k * u * dt.
                let expect = u[i] + gains().c[i] * (k as f64) * u[i] * 0.01;
                approx::assert_relative_eq!(tau[i], expect, max_relative = 1e-12);
            }
        }
        for i in 0..3 {
            approx::assert_relative_eq!(
                c.accumulated()[i],
                steps as f64 * u[i] * 0.01,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn output_mode_is_the_literal_recursion() {
        let theta = [0.1, 1.2, 0.0];
        let omega = [0.0; 3];
        let pose = pose_of(&theta);
        let obs = obs_at(&theta, &omega, &pose, [0.3, -0.3]);
        let mut pd = TacitController::pd(gains());
        let mut u = [0.0; 3];
        pd.torque(&obs, &kin(), 0.01, &mut u);

        let mut c = TacitController::tacit(gains(), IntegralMode::Output);
        let mut tau = [0.0; 3];
        let dt = 0.01;
        let mut s = [0.0; 3];
        for _ in 0..100 {
            c.torque(&obs, &kin(), dt, &mut tau);
            for i in 0..3 {
                let expect = u[i] + s[i];
                approx::assert_relative_eq!(tau[i], expect, max_relative = 1e-12);
                s[i] += expect * dt; // C = 1
            }
        }
        // Positive feedback: the integral grows like (1 + C dt)^k, faster than linear.
        for i in 0..3 {
            assert!(c.accumulated()[i].abs() > 100.0 * u[i].abs() * dt * 1.5);
        }
    }

    /// Hold stops the integral where it stands; reset zeroes it and it
    /// accumulates again; PD is untouched by either.
    #[test]
    fn lesions_hold_or_reset_the_integral() {
        let theta = [0.1, 1.2, 0.0];
        let omega = [0.0; 3];
        let pose = pose_of(&theta);
        let obs = obs_at(&theta, &omega, &pose, [0.3, -0.3]);
        let mut tau = [0.0; 3];
        let run = |c: &mut TacitController, steps: usize, tau: &mut [f64; 3]| {
            for _ in 0..steps {
                c.torque(&obs, &kin(), 0.01, tau);
            }
        };
        let mut held = TacitController::tacit(gains(), IntegralMode::Feedback);
        run(&mut held, 10, &mut tau);
        let learned = held.accumulated().to_vec();
        assert!(learned.iter().any(|a| a.abs() > 0.0));
        held.lesion(Lesion::Hold);
        run(&mut held, 10, &mut tau);
        assert_eq!(held.accumulated(), &learned[..]);

        let mut reset = TacitController::tacit(gains(), IntegralMode::Feedback);
        run(&mut reset, 10, &mut tau);
        reset.lesion(Lesion::Reset);
        assert!(reset.accumulated().iter().all(|&a| a == 0.0));
        run(&mut reset, 10, &mut tau);
        for (a, l) in reset.accumulated().iter().zip(&learned) {
            approx::assert_relative_eq!(a, l, max_relative = 1e-12);
        }

        let mut pd = TacitController::pd(gains());
        let mut before = [0.0; 3];
        pd.torque(&obs, &kin(), 0.01, &mut before);
        pd.lesion(Lesion::Reset);
        pd.lesion(Lesion::Hold);
        pd.torque(&obs, &kin(), 0.01, &mut tau);
        assert_eq!(tau, before);
    }
}
