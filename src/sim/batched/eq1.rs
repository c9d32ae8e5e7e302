//! The controller stage of the lanes: eq. (1) four runs at a time, each
//! lane the operations of [`TacitController::torque`] in their order (PD a
//! lane with no integral term), with each run's gains, integral mode and
//! learned integral in its lane.
//!
//! [`TacitController::torque`]: crate::sim::control::TacitController

use super::super::control::{IntegralMode, Lesion};
use super::super::lanes::{mask, mask_bits, set, F64x4, Real};
use super::Eq1Lane;

/// Eq. (1)'s constants and learned integral, lane by lane: -k, -A, B, C and
/// theta_n, and the PD and output-mode lanes as masks.
pub(super) struct Eq1Lanes {
    neg_k: F64x4,
    neg_a: [F64x4; 3],
    gain_b: [F64x4; 3],
    gain_c: [F64x4; 3],
    neutral: [F64x4; 3],
    pd: F64x4,
    output: F64x4,
    /// The integral over [0, t) (N m s), per joint.
    accumulated: [F64x4; 3],
    /// Whether each lane's integral accumulates (false after a hold).
    learning: [bool; 4],
}

/// What the controller sees of the lanes at one step: the posture's
/// direction cosines and sines (the Jacobian's columns), the segment
/// lengths, the fingertip and the target (m), the joint angles and rates.
pub(super) struct Seen<'a> {
    pub(super) cphi: &'a [F64x4; 3],
    pub(super) sphi: &'a [F64x4; 3],
    pub(super) len: &'a [F64x4; 3],
    pub(super) tip: [F64x4; 2],
    pub(super) target: [F64x4; 2],
    pub(super) q: &'a [F64x4; 3],
    pub(super) qd: &'a [F64x4; 3],
}

impl Eq1Lanes {
    pub(super) fn new() -> Eq1Lanes {
        let zero = [F64x4::splat(0.0); 3];
        Eq1Lanes {
            neg_k: F64x4::splat(0.0),
            neg_a: zero,
            gain_b: zero,
            gain_c: zero,
            neutral: zero,
            pd: F64x4::splat(0.0),
            output: F64x4::splat(0.0),
            accumulated: zero,
            learning: [false; 4],
        }
    }

    /// Sets the free lane `i` to `law`, nothing learned.
    pub(super) fn load(&mut self, i: usize, law: &Eq1Lane) {
        let g = &law.gains;
        set(&mut self.neg_k, i, -g.k);
        for j in 0..3 {
            set(&mut self.neg_a[j], i, -g.a[j]);
            set(&mut self.gain_b[j], i, g.b[j]);
            set(&mut self.gain_c[j], i, g.c[j]);
            set(&mut self.neutral[j], i, g.neutral[j]);
        }
        set(&mut self.pd, i, mask_bits(law.integral.is_none()));
        set(
            &mut self.output,
            i,
            mask_bits(law.integral == Some(IntegralMode::Output)),
        );
        self.rest(i);
        self.learning[i] = true;
    }

    /// Frees lane `i`: its integral empty and still, so that a lane with
    /// no run computes harmless values.
    pub(super) fn free(&mut self, i: usize) {
        self.rest(i);
        self.learning[i] = false;
    }

    /// Empties lane `i`'s integral.
    fn rest(&mut self, i: usize) {
        for a in self.accumulated.iter_mut() {
            set(a, i, 0.0);
        }
    }

    /// Applies `lesion` to lane `i` (as [`Controller::lesion`] does).
    ///
    /// [`Controller::lesion`]: crate::sim::control::Controller::lesion
    pub(super) fn lesion(&mut self, i: usize, lesion: Lesion) {
        match lesion {
            Lesion::None => {}
            Lesion::Hold => self.learning[i] = false,
            Lesion::Reset => self.rest(i),
        }
    }

    /// The torques (N m) of every lane for one control period of `dt`
    /// (`vdt` in every lane), the integrals advanced where they learn:
    /// [`TacitController::torque`]'s operations, in its order.
    ///
    /// [`TacitController::torque`]: crate::sim::control::TacitController
    pub(super) fn torque(&mut self, seen: &Seen<'_>, vdt: F64x4) -> [F64x4; 3] {
        let (c, s, len) = (seen.cphi, seen.sphi, seen.len);
        let (q, qd) = (seen.q, seen.qd);
        let dx = [seen.tip[0] - seen.target[0], seen.tip[1] - seen.target[1]];
        let force = [self.neg_k * dx[0], self.neg_k * dx[1]];
        // J^T force (Kinematics::jacobian_transpose_at): each segment's
        // share, summed from the hand inwards.
        let mut u: [F64x4; 3] =
            std::array::from_fn(|j| len[j] * (c[j] * force[0] + s[j] * force[1]));
        u[1] += u[2];
        u[0] += u[1];
        for j in 0..3 {
            u[j] += self.neg_a[j] * (q[j] - self.neutral[j]) - self.gain_b[j] * qd[j];
        }
        let learn = F64x4::and(mask(self.learning), !self.pd);
        let mut tau = [F64x4::splat(0.0); 3];
        for j in 0..3 {
            let acc = self.accumulated[j];
            tau[j] = F64x4::select(self.pd, u[j], u[j] + self.gain_c[j] * acc);
            let grown = acc + F64x4::select(self.output, tau[j], u[j]) * vdt;
            self.accumulated[j] = F64x4::select(learn, grown, acc);
        }
        tau
    }
}
