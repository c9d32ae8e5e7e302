//! The dynamics of an N-link planar serial chain in reduced coordinates,
//! written with nalgebra: the model the rigid engine ([`super::rigid`])
//! integrates.
//!
//! Frames, angles and units follow docs/model.md section 2 and
//! [`crate::sim::model`]: the world frame has its origin at the shoulder (the
//! fixed first joint), x forward, y up, every hinge axis +z. The generalised
//! coordinates are the joint angles q (rad): q_1 is the first segment's angle
//! from the downward vertical, counter-clockwise positive, and q_i (i > 1) is
//! segment i relative to segment i - 1. Segment i has the absolute angle
//! phi_i = q_1 + ... + q_i and points along u_i = (sin phi_i, -cos phi_i);
//! e_i = (cos phi_i, sin phi_i) = du_i/dphi_i is its normal. Its centre of
//! mass lies at d_i = f_i l_i (m) from its proximal joint (f_i the configured
//! fraction).
//!
//! The equations of motion are M(q) qdd + c(q, qd) + g(q) = tau with the mass
//! matrix M (kg m^2), the Coriolis and centrifugal torques c (N m), the
//! gravity torques g (N m) and the joint torques tau (N m). Torque tau_i acts
//! +tau_i on segment i and -tau_i on its parent (the ground for i = 1), as an
//! ODE hinge torque does.
//!
//! Inverse dynamics is the recursive Newton-Euler algorithm
//! ([`PlanarChain::inverse_dynamics`]); the mass matrix is computed in closed
//! form from the segments' centres of mass (and checked against columns of
//! the recursive Newton-Euler algorithm with unit accelerations); forward
//! dynamics solves M qdd = tau - c - g by Cholesky. The segment
//! directions (the only trigonometry) are computed once per evaluation and
//! shared by all these passes. Every buffer is allocated when the chain is
//! built: nothing is allocated per step.

use nalgebra::{DMatrix, DVector, Vector2};

use super::EngineError;
use crate::sim::model::Arm;

/// Mechanical energy of the chain (J).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanicalEnergy {
    /// Kinetic energy, sum of 1/2 m_i |v_ci|^2 + 1/2 I_i w_i^2 (J).
    pub kinetic: f64,
    /// Potential energy in the gravity field, -sum m_i g . c_i, zero with
    /// every centre of mass at the shoulder's height (J).
    pub potential: f64,
}

impl MechanicalEnergy {
    /// Kinetic plus potential energy (J).
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// Scratch of the recursive Newton-Euler algorithm, one entry per segment.
#[derive(Debug, Clone)]
struct RneaScratch {
    /// Segment direction u_i of the current pose ([`pose`]).
    u: Vec<Vector2<f64>>,
    /// Segment normal e_i = du_i/dphi_i of the current pose.
    e: Vec<Vector2<f64>>,
    /// Position of joint i (m) in the current pose.
    joint: Vec<Vector2<f64>>,
    /// Position of the centre of mass of segment i (m) in the current pose.
    com: Vec<Vector2<f64>>,
    /// Absolute angular acceleration of segment i (rad/s^2).
    alpha: Vec<f64>,
    /// Linear acceleration of the centre of mass of segment i (m/s^2).
    acc_com: Vec<Vector2<f64>>,
}

/// The inertial and geometric parameters of the segments, shoulder outwards.
#[derive(Debug, Clone)]
struct Params {
    /// Segment lengths l_i (m).
    lengths: Vec<f64>,
    /// Distance d_i of each centre of mass from its proximal joint (m).
    com: Vec<f64>,
    /// Masses m_i (kg).
    masses: Vec<f64>,
    /// Moments of inertia about z through the centre of mass I_i (kg m^2).
    inertias: Vec<f64>,
}

/// The dynamics of a planar chain of rigid segments hinged in series to a
/// fixed base at the origin: a model without state, with preallocated scratch.
#[derive(Debug, Clone)]
pub struct PlanarChain {
    p: Params,
    /// Gravity (m/s^2) in the x-y plane.
    gravity: Vector2<f64>,
    scratch: RneaScratch,
    /// The mass matrix of the last forward dynamics (kg m^2); after a
    /// successful solve it holds the Cholesky factor.
    mass: DMatrix<f64>,
    /// Zero rates or accelerations.
    zeros: DVector<f64>,
    /// A unit acceleration e_j.
    unit: DVector<f64>,
    /// A column of the mass matrix.
    column: DVector<f64>,
    /// The right-hand side tau - c - g, then qdd.
    rhs: DVector<f64>,
}

impl PlanarChain {
    /// The chain of `arm`'s (scaled) segments in a gravity field `gravity`
    /// (m/s^2, world x-y).
    ///
    /// # Errors
    ///
    /// [`EngineError::NonFiniteGravity`] for a non-finite gravity.
    pub fn new(arm: &Arm, gravity: [f64; 2]) -> Result<PlanarChain, EngineError> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(EngineError::NonFiniteGravity(gravity));
        }
        let n = arm.len();
        let com = arm
            .lengths()
            .iter()
            .zip(arm.com_fractions())
            .map(|(l, f)| l * f)
            .collect();
        Ok(PlanarChain {
            p: Params {
                lengths: arm.lengths().to_vec(),
                com,
                masses: arm.masses().to_vec(),
                inertias: arm.inertias().to_vec(),
            },
            gravity: Vector2::new(gravity[0], gravity[1]),
            scratch: RneaScratch {
                u: vec![Vector2::zeros(); n],
                e: vec![Vector2::zeros(); n],
                joint: vec![Vector2::zeros(); n],
                com: vec![Vector2::zeros(); n],
                alpha: vec![0.0; n],
                acc_com: vec![Vector2::zeros(); n],
            },
            mass: DMatrix::zeros(n, n),
            zeros: DVector::zeros(n),
            unit: DVector::zeros(n),
            column: DVector::zeros(n),
            rhs: DVector::zeros(n),
        })
    }

    /// Number of joints (and segments).
    pub fn joints(&self) -> usize {
        self.p.lengths.len()
    }

    /// The segments' lengths (m).
    pub fn lengths(&self) -> &[f64] {
        &self.p.lengths
    }

    /// Gravity (m/s^2).
    pub fn gravity(&self) -> [f64; 2] {
        [self.gravity[0], self.gravity[1]]
    }

    /// Inverse dynamics by recursive Newton-Euler: the joint torques `tau`
    /// (N m) that give accelerations `qdd` (rad/s^2) at angles `q` (rad) and
    /// rates `qd` (rad/s), gravity included: tau = M qdd + c + g.
    pub fn inverse_dynamics(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        let g = self.gravity;
        pose(&self.p, &mut self.scratch, q);
        rnea(&self.p, &mut self.scratch, qd, qdd, g, tau);
    }

    /// The gravity torques g(q) (N m): what holds the chain still at `q`.
    pub fn gravity_torque(&mut self, q: &[f64], tau: &mut [f64]) {
        let g = self.gravity;
        let z = self.zeros.as_slice();
        pose(&self.p, &mut self.scratch, q);
        rnea(&self.p, &mut self.scratch, z, z, g, tau);
    }

    /// The bias torques c(q, qd) + g(q) (N m): inverse dynamics at zero
    /// acceleration.
    pub fn bias(&mut self, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        let g = self.gravity;
        let z = self.zeros.as_slice();
        pose(&self.p, &mut self.scratch, q);
        rnea(&self.p, &mut self.scratch, qd, z, g, tau);
    }

    /// Writes the mass matrix M(q) (kg m^2, symmetric positive definite) into
    /// `out` (n x n), column j being the torques of a unit acceleration of
    /// joint j at rest without gravity.
    pub fn mass_matrix(&mut self, q: &[f64], out: &mut DMatrix<f64>) {
        pose(&self.p, &mut self.scratch, q);
        self.mass_matrix_at_pose(out);
    }

    /// [`PlanarChain::mass_matrix`] at the pose already in the scratch.
    ///
    /// In closed form: a unit rate of joint i moves the centre of mass of
    /// every segment k >= i with velocity z x (c_k - p_i) and turns it at
    /// 1 rad/s, so the kinetic energy gives
    /// M_ij = sum over k >= max(i, j) of m_k (c_k - p_i) . (c_k - p_j) + I_k.
    fn mass_matrix_at_pose(&mut self, out: &mut DMatrix<f64>) {
        let n = self.joints();
        assert_eq!(out.shape(), (n, n), "the mass matrix is n x n");
        let s = &self.scratch;
        for i in 0..n {
            for j in i..n {
                let mut m = 0.0;
                for k in j..n {
                    let a = s.com[k] - s.joint[i];
                    let b = s.com[k] - s.joint[j];
                    m += self.p.masses[k] * a.dot(&b) + self.p.inertias[k];
                }
                out[(i, j)] = m;
                out[(j, i)] = m;
            }
        }
    }

    /// The mass matrix at `q` built column by column from the recursive
    /// Newton-Euler algorithm (zero rates, a unit acceleration, no gravity):
    /// an independent derivation that the tests compare with the closed form.
    pub fn mass_matrix_by_rnea(&mut self, q: &[f64], out: &mut DMatrix<f64>) {
        pose(&self.p, &mut self.scratch, q);
        let n = self.joints();
        assert_eq!(out.shape(), (n, n), "the mass matrix is n x n");
        for j in 0..n {
            self.unit.fill(0.0);
            self.unit[j] = 1.0;
            rnea(
                &self.p,
                &mut self.scratch,
                self.zeros.as_slice(),
                self.unit.as_slice(),
                Vector2::zeros(),
                self.column.as_mut_slice(),
            );
            out.set_column(j, &self.column);
        }
    }

    /// Forward dynamics: the accelerations `qdd` (rad/s^2) under joint torques
    /// `tau` (N m) at angles `q` (rad) and rates `qd` (rad/s), the solution of
    /// M(q) qdd = tau - c(q, qd) - g(q).
    ///
    /// # Errors
    ///
    /// [`EngineError::SingularMassMatrix`] if M is not positive definite
    /// (never for a valid arm at a finite state).
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), EngineError> {
        let n = self.joints();
        let g = self.gravity;
        // One pose (the only trigonometry) serves the bias and every column
        // of the mass matrix.
        pose(&self.p, &mut self.scratch, q);
        let z = self.zeros.as_slice();
        rnea(
            &self.p,
            &mut self.scratch,
            qd,
            z,
            g,
            self.rhs.as_mut_slice(),
        );
        for i in 0..n {
            self.rhs[i] = tau[i] - self.rhs[i];
        }
        let mut m = std::mem::replace(&mut self.mass, DMatrix::zeros(0, 0));
        self.mass_matrix_at_pose(&mut m);
        let solved = cholesky_solve(&mut m, self.rhs.as_mut_slice());
        self.mass = m;
        if !solved {
            return Err(EngineError::SingularMassMatrix { q: q.to_vec() });
        }
        qdd.copy_from_slice(self.rhs.as_slice());
        Ok(())
    }

    /// The mechanical energy (J) at angles `q` (rad) and rates `qd` (rad/s),
    /// from the segment velocities directly (independent of the mass matrix).
    pub fn energy(&self, q: &[f64], qd: &[f64]) -> MechanicalEnergy {
        let (mut phi, mut w) = (0.0, 0.0);
        let mut p = Vector2::zeros();
        let mut v = Vector2::zeros();
        let mut e = MechanicalEnergy {
            kinetic: 0.0,
            potential: 0.0,
        };
        for i in 0..self.joints() {
            phi += q[i];
            w += qd[i];
            let (s, c) = f64::sin_cos(phi);
            let u = Vector2::new(s, -c);
            let n = Vector2::new(c, s);
            let d = self.p.com[i];
            let pc = p + u * d;
            let vc = v + n * (w * d);
            e.kinetic +=
                0.5 * self.p.masses[i] * vc.norm_squared() + 0.5 * self.p.inertias[i] * w * w;
            e.potential -= self.p.masses[i] * self.gravity.dot(&pc);
            p += u * self.p.lengths[i];
            v += n * (w * self.p.lengths[i]);
        }
        e
    }
}

/// Solves `m x = b` in place (`b` becomes x) for a symmetric positive definite
/// `m` (n x n), by Cholesky factorisation m = L L^T written into m's lower
/// triangle. Returns false, leaving `b` unspecified, if a pivot is not
/// positive. Hand-written because it is the hot path: for n = 3 it is a few
/// dozen operations, with no allocation and no moves of the matrix.
fn cholesky_solve(m: &mut DMatrix<f64>, b: &mut [f64]) -> bool {
    let n = b.len();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let l = d.sqrt();
        m[(j, j)] = l;
        for i in (j + 1)..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / l;
        }
    }
    // L y = b, then L^T x = y.
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= m[(i, k)] * b[k];
        }
        b[i] = s / m[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= m[(k, i)] * b[k];
        }
        b[i] = s / m[(i, i)];
    }
    true
}

/// The directions u_i = (sin phi_i, -cos phi_i), normals
/// e_i = (cos phi_i, sin phi_i), joint positions and centres of mass of the
/// segments at angles `q`.
fn pose(p: &Params, s: &mut RneaScratch, q: &[f64]) {
    let n = p.lengths.len();
    assert!(q.len() >= n);
    let mut phi = 0.0;
    let mut joint = Vector2::zeros();
    for i in 0..n {
        phi += q[i];
        let (sn, cs) = f64::sin_cos(phi);
        let u = Vector2::new(sn, -cs);
        s.u[i] = u;
        s.e[i] = Vector2::new(cs, sn);
        s.joint[i] = joint;
        s.com[i] = joint + u * p.com[i];
        joint += u * p.lengths[i];
    }
}

/// 2-D cross product a x b (the z component).
fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The recursive Newton-Euler algorithm for the planar chain, in the world
/// frame. Outward pass: absolute rates w_i = sum qd, accelerations
/// alpha_i = sum qdd, and linear accelerations of the joints and centres of
/// mass (the base is fixed). Inward pass: with f_i the force (N) and n_i the
/// couple (N m) that segment i - 1 (or the ground) exerts on segment i at
/// joint i,
///   f_i = m_i (a_ci - g) + f_{i+1},
///   n_i = I_i alpha_i + n_{i+1} + d_i u_i x f_i + (l_i - d_i) u_i x f_{i+1},
/// and tau_i = n_i. The pose (u_i, e_i) must be in the scratch ([`pose`]).
fn rnea(
    p: &Params,
    s: &mut RneaScratch,
    qd: &[f64],
    qdd: &[f64],
    gravity: Vector2<f64>,
    tau: &mut [f64],
) {
    let n = p.lengths.len();
    assert!(qd.len() >= n && qdd.len() >= n && tau.len() >= n);
    let (mut w, mut alpha) = (0.0, 0.0);
    let mut acc_joint = Vector2::zeros();
    for i in 0..n {
        w += qd[i];
        alpha += qdd[i];
        let (u, e) = (s.u[i], s.e[i]);
        // d^2/dt^2 (r u) = r (alpha e - w^2 u) for a point at distance r.
        let rel = e * alpha - u * (w * w);
        s.alpha[i] = alpha;
        s.acc_com[i] = acc_joint + rel * p.com[i];
        acc_joint += rel * p.lengths[i];
    }
    let mut f_next = Vector2::zeros();
    let mut n_next = 0.0;
    for i in (0..n).rev() {
        let u = s.u[i];
        let f = (s.acc_com[i] - gravity) * p.masses[i] + f_next;
        let d = p.com[i];
        let couple = p.inertias[i] * s.alpha[i]
            + n_next
            + d * cross(&u, &f)
            + (p.lengths[i] - d) * cross(&u, &f_next);
        tau[i] = couple;
        f_next = f;
        n_next = couple;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::ArmConfig;

    fn chain() -> PlanarChain {
        PlanarChain::new(&Arm::new(ArmConfig::paper()).unwrap(), [0.3, -9.81]).unwrap()
    }

    const STATES: [([f64; 3], [f64; 3]); 3] = [
        ([0.0, 1.5, 0.0], [0.0, 0.0, 0.0]),
        ([0.3, 0.9, -0.4], [1.0, -2.0, 3.0]),
        ([-1.0, 2.0, 0.7], [-4.0, 0.5, 6.0]),
    ];

    #[test]
    fn closed_form_mass_matrix_equals_the_rnea_columns() {
        let mut c = chain();
        let (mut a, mut b) = (DMatrix::zeros(3, 3), DMatrix::zeros(3, 3));
        for (q, _) in STATES {
            c.mass_matrix(&q, &mut a);
            c.mass_matrix_by_rnea(&q, &mut b);
            for (x, y) in a.iter().zip(b.iter()) {
                approx::assert_relative_eq!(x, y, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_and_gives_the_kinetic_energy() {
        let mut c = chain();
        let mut m = DMatrix::zeros(3, 3);
        for (q, qd) in STATES {
            c.mass_matrix(&q, &mut m);
            for i in 0..3 {
                assert!(m[(i, i)] > 0.0);
                for j in 0..3 {
                    approx::assert_abs_diff_eq!(m[(i, j)], m[(j, i)], epsilon = 1e-15);
                }
            }
            assert!(m.clone().cholesky().is_some());
            let v = DVector::from_column_slice(&qd);
            let ke = 0.5 * v.dot(&(&m * &v));
            approx::assert_abs_diff_eq!(c.energy(&q, &qd).kinetic, ke, epsilon = 1e-13);
        }
    }

    /// The power balance dE/dt = tau . qd along the forward dynamics, with
    /// dE/dt from finite differences of the energy (which is computed from
    /// the segment velocities, independently of the recursion): it checks the
    /// Coriolis, centrifugal and gravity terms together.
    #[test]
    fn power_balance_checks_the_velocity_terms() {
        let mut c = chain();
        let tau = [0.4, -0.2, 0.1];
        for (q, qd) in STATES {
            let mut qdd = [0.0; 3];
            c.forward_dynamics(&q, &qd, &tau, &mut qdd).unwrap();
            let eps = 1e-6;
            let at = |s: f64| {
                let qs: Vec<f64> = (0..3).map(|i| q[i] + s * qd[i]).collect();
                let vs: Vec<f64> = (0..3).map(|i| qd[i] + s * qdd[i]).collect();
                c.energy(&qs, &vs).total()
            };
            let de_dt = (at(eps) - at(-eps)) / (2.0 * eps);
            let power: f64 = (0..3).map(|i| tau[i] * qd[i]).sum();
            approx::assert_abs_diff_eq!(de_dt, power, epsilon = 1e-7);
        }
    }

    #[test]
    fn bias_splits_into_velocity_and_gravity_terms() {
        let mut c = chain();
        let (q, qd) = STATES[2];
        let (mut b, mut g, mut id) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        c.bias(&q, &qd, &mut b);
        c.gravity_torque(&q, &mut g);
        c.inverse_dynamics(&q, &qd, &[0.0; 3], &mut id);
        assert_eq!(b, id);
        // The velocity terms are quadratic in the rates.
        let qd2 = qd.map(|x| 2.0 * x);
        let mut b2 = [0.0; 3];
        c.bias(&q, &qd2, &mut b2);
        for i in 0..3 {
            approx::assert_abs_diff_eq!(b2[i] - g[i], 4.0 * (b[i] - g[i]), epsilon = 1e-12);
        }
    }
}
