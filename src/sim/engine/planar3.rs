//! The dynamics of the paper's arm, a 3-link planar chain, in closed form:
//! the hot path of the rigid engine, a few dozen floating-point operations
//! per evaluation beside three sines and cosines. The general recursive
//! Newton-Euler pass of [`super::dynamics`] stays as the reference the tests
//! hold this against.
//!
//! Frames and angles follow docs/model.md section 2. With the joint angles
//! q and the segments' absolute angles phi_1 = q_1, phi_2 = q_1 + q_2,
//! phi_3 = q_1 + q_2 + q_3, the kinetic energy is
//! T = 1/2 sum_jk D_jk phidot_j phidot_k in the absolute rates, with
//!
//!   D_jj = I_j + m_j d_j^2 + l_j^2 sum_{i > j} m_i,
//!   D_jk = a_jk cos(phi_j - phi_k),  a_jk = l_j (m_k d_k + l_k sum_{i > k} m_i)  (j < k),
//!
//! (d_j the distance of segment j's centre of mass from its proximal joint),
//! so that Lagrange's equations in absolute coordinates read
//!
//!   sum_k D_jk phiddot_k + sum_k a_jk sin(phi_j - phi_k) phidot_k^2 + G_j = Q_j,
//!   G_j = -b_j (g_x cos phi_j + g_y sin phi_j),  b_j = m_j d_j + l_j sum_{i > j} m_i,
//!
//! with the generalised forces of the joint torques Q_j = tau_j - tau_{j+1}
//! (tau_4 = 0): tau_j acts +tau_j on segment j and -tau_j on its parent. D
//! depends only on the relative angles q_2, q_3 and q_2 + q_3. In joint
//! coordinates (phi = S q with S lower triangular of ones) the mass matrix is
//! M = S^T D S, the velocity terms c = S^T h and the gravity torques
//! g = S^T G; the solve is done in absolute coordinates, where D is simpler,
//! by the unrolled adjugate of D. The same code steps four chains in lanes
//! ([`Planar3::lanes`], over [`Real`]), each lane the bits of its chain
//! alone.

use super::EngineError;
use crate::sim::lanes::{lanes, F64x4, Real, LANES};
use crate::sim::model::Arm;
use crate::sim::trig;

/// The trigonometry of one posture: the cosine and sine of each joint angle
/// (q_2 + q_3 included) and of each segment's absolute angle, from one sine
/// and one cosine per joint ([`trig::sin_cos`]) and the angle-sum
/// identities. `T` is `f64`, or [`F64x4`] for four postures in lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trig3<T = f64> {
    /// cos q_i, sin q_i.
    pub cq: [T; 3],
    /// See [`Trig3::cq`].
    pub sq: [T; 3],
    /// cos(q_2 + q_3), sin(q_2 + q_3).
    pub c23: T,
    /// See [`Trig3::c23`].
    pub s23: T,
    /// cos phi_i, sin phi_i: segment i points along (sin phi_i, -cos phi_i).
    pub cphi: [T; 3],
    /// See [`Trig3::cphi`].
    pub sphi: [T; 3],
}

impl Trig3 {
    /// The trigonometry of the joint angles `q` (rad).
    #[inline]
    pub fn new(q: &[f64; 3]) -> Trig3 {
        Trig3::from_sin_cos(q.map(trig::sin_cos))
    }
}

impl Trig3<F64x4> {
    /// [`Trig3::new`] of four postures in lanes: the same bits in each lane.
    #[inline]
    pub fn lanes(q: &[F64x4; 3]) -> Trig3<F64x4> {
        Trig3::from_sin_cos(q.map(trig::sin_cos_lanes))
    }

    /// The posture of lane `i`.
    pub fn lane(&self, i: usize) -> Trig3 {
        let at = |v: &[F64x4; 3]| v.map(|x| crate::sim::lanes::lane(x, i));
        Trig3 {
            cq: at(&self.cq),
            sq: at(&self.sq),
            c23: crate::sim::lanes::lane(self.c23, i),
            s23: crate::sim::lanes::lane(self.s23, i),
            cphi: at(&self.cphi),
            sphi: at(&self.sphi),
        }
    }
}

impl<T: Real> Trig3<T> {
    /// From (sin q_i, cos q_i) of each joint.
    #[inline(always)]
    fn from_sin_cos(sc: [(T, T); 3]) -> Trig3<T> {
        let [(s1, c1), (s2, c2), (s3, c3)] = sc;
        // phi_2 = q_1 + q_2, phi_3 = phi_2 + q_3: rotations of (c, s).
        let (cp2, sp2) = (c1 * c2 - s1 * s2, s1 * c2 + c1 * s2);
        let (cp3, sp3) = (cp2 * c3 - sp2 * s3, sp2 * c3 + cp2 * s3);
        Trig3 {
            cq: [c1, c2, c3],
            sq: [s1, s2, s3],
            c23: c2 * c3 - s2 * s3,
            s23: s2 * c3 + c2 * s3,
            cphi: [c1, cp2, cp3],
            sphi: [s1, sp2, sp3],
        }
    }
}

/// The constants of a 3-link planar chain's equations of motion (see the
/// module documentation): its dynamics without state. `T` is `f64`, or
/// [`F64x4`] for four chains in lanes ([`Planar3::lanes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Planar3<T = f64> {
    /// D_11, D_22, D_33 (kg m^2).
    diag: [T; 3],
    /// a_12, a_13, a_23 (kg m^2).
    a12: T,
    a13: T,
    a23: T,
    /// b_j (kg m): the gravity moments.
    b: [T; 3],
    /// Gravity (m/s^2) in the x-y plane.
    gravity: [T; 2],
}

impl Planar3<F64x4> {
    /// Four chains' constants in lanes, lane i `chains[i]`'s.
    pub fn lanes(chains: [&Planar3; LANES]) -> Planar3<F64x4> {
        let v = |f: &dyn Fn(&Planar3) -> f64| lanes(chains.map(f));
        Planar3 {
            diag: std::array::from_fn(|j| v(&|p| p.diag[j])),
            a12: v(&|p| p.a12),
            a13: v(&|p| p.a13),
            a23: v(&|p| p.a23),
            b: std::array::from_fn(|j| v(&|p| p.b[j])),
            gravity: std::array::from_fn(|j| v(&|p| p.gravity[j])),
        }
    }
}

impl<T: Real> Planar3<T> {
    /// D, the mass matrix in absolute coordinates (kg m^2), at `t`.
    #[inline(always)]
    fn absolute_mass_matrix(&self, t: &Trig3<T>) -> [[T; 3]; 3] {
        let d12 = self.a12 * t.cq[1];
        let d13 = self.a13 * t.c23;
        let d23 = self.a23 * t.cq[2];
        [
            [self.diag[0], d12, d13],
            [d12, self.diag[1], d23],
            [d13, d23, self.diag[2]],
        ]
    }

    /// h, the velocity terms in absolute coordinates (N m), at `t` and the
    /// absolute rates `w` (rad/s).
    #[inline(always)]
    fn absolute_velocity_terms(&self, t: &Trig3<T>, w: &[T; 3]) -> [T; 3] {
        let (w1, w2, w3) = (w[0] * w[0], w[1] * w[1], w[2] * w[2]);
        let (s2, s3, s23) = (t.sq[1], t.sq[2], t.s23);
        [
            self.a12.neg() * s2 * w2 - self.a13 * s23 * w3,
            self.a12 * s2 * w1 - self.a23 * s3 * w3,
            self.a13 * s23 * w1 + self.a23 * s3 * w2,
        ]
    }

    /// G, the gravity terms in absolute coordinates (N m), at `t`.
    #[inline(always)]
    fn absolute_gravity(&self, t: &Trig3<T>) -> [T; 3] {
        let [gx, gy] = self.gravity;
        std::array::from_fn(|j| self.b[j].neg() * (gx * t.cphi[j] + gy * t.sphi[j]))
    }

    /// The joint accelerations qdd (rad/s^2) under joint torques `tau`
    /// (N m) at the posture `t` with joint rates `qd` (rad/s), and whether
    /// the mass matrix was positive definite (where it was not, the
    /// accelerations mean nothing): [`Planar3::accelerations`] in lanes.
    #[inline(always)]
    pub fn joint_accelerations(
        &self,
        t: &Trig3<T>,
        qd: &[T; 3],
        tau: &[T; 3],
    ) -> ([T; 3], T::Mask) {
        let w = [qd[0], qd[0] + qd[1], qd[0] + qd[1] + qd[2]];
        let d = self.absolute_mass_matrix(t);
        let h = self.absolute_velocity_terms(t, &w);
        let g = self.absolute_gravity(t);
        let rhs = [
            tau[0] - tau[1] - h[0] - g[0],
            tau[1] - tau[2] - h[1] - g[1],
            tau[2] - h[2] - g[2],
        ];
        let (alpha, ok) = solve_spd(&d, &rhs);
        ([alpha[0], alpha[1] - alpha[0], alpha[2] - alpha[1]], ok)
    }
}

impl Planar3 {
    /// The closed-form dynamics of `arm`'s (scaled) segments in a gravity
    /// field `gravity` (m/s^2, world x-y); `None` unless the arm has exactly
    /// three segments.
    ///
    /// # Errors
    ///
    /// [`EngineError::NonFiniteGravity`] for a non-finite gravity.
    pub fn new(arm: &Arm, gravity: [f64; 2]) -> Result<Option<Planar3>, EngineError> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(EngineError::NonFiniteGravity(gravity));
        }
        if arm.len() != 3 {
            return Ok(None);
        }
        let (l, m, inertia) = (arm.lengths(), arm.masses(), arm.inertias());
        let d: Vec<f64> = l
            .iter()
            .zip(arm.com_fractions())
            .map(|(l, f)| l * f)
            .collect();
        // Mass carried beyond each joint's segment: sum_{i > j} m_i.
        let beyond = [m[1] + m[2], m[2], 0.0];
        let b: [f64; 3] = std::array::from_fn(|j| m[j] * d[j] + l[j] * beyond[j]);
        Ok(Some(Planar3 {
            diag: std::array::from_fn(|j| {
                inertia[j] + m[j] * d[j] * d[j] + l[j] * l[j] * beyond[j]
            }),
            a12: l[0] * b[1],
            a13: l[0] * m[2] * d[2],
            a23: l[1] * b[2],
            b,
            gravity,
        }))
    }

    /// The joint accelerations qdd (rad/s^2) under joint torques `tau`
    /// (N m) at the posture `t` with joint rates `qd` (rad/s): the solution
    /// of M(q) qdd = tau - c(q, qd) - g(q).
    ///
    /// # Errors
    ///
    /// [`EngineError::SingularMassMatrix`] when a pivot of the factorisation
    /// is not positive (never for a valid arm at a finite state); `q` is
    /// reported as the cumulative angles' arguments are not kept, so the
    /// caller's angles are passed in.
    #[inline(always)]
    pub fn accelerations(
        &self,
        t: &Trig3,
        q: &[f64; 3],
        qd: &[f64; 3],
        tau: &[f64; 3],
    ) -> Result<[f64; 3], EngineError> {
        match self.joint_accelerations(t, qd, tau) {
            (qdd, true) => Ok(qdd),
            (_, false) => Err(EngineError::SingularMassMatrix { q: q.to_vec() }),
        }
    }

    /// M(q), the mass matrix in joint coordinates (kg m^2): S^T D S.
    pub fn mass_matrix(&self, t: &Trig3) -> [[f64; 3]; 3] {
        let d = self.absolute_mass_matrix(t);
        // (S^T D S)_ij = sum over a >= i, b >= j of D_ab.
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let mut s = 0.0;
                for row in d.iter().skip(i) {
                    s += row.iter().skip(j).sum::<f64>();
                }
                s
            })
        })
    }

    /// c(q, qd), the velocity (Coriolis and centrifugal) torques in joint
    /// coordinates (N m): S^T h.
    pub fn velocity_torques(&self, t: &Trig3, qd: &[f64; 3]) -> [f64; 3] {
        let w = [qd[0], qd[0] + qd[1], qd[0] + qd[1] + qd[2]];
        suffix_sums(self.absolute_velocity_terms(t, &w))
    }

    /// g(q), the gravity torques in joint coordinates (N m): S^T G, what
    /// holds the arm still at `t`.
    pub fn gravity_torques(&self, t: &Trig3) -> [f64; 3] {
        suffix_sums(self.absolute_gravity(t))
    }
}

/// (v_1 + v_2 + v_3, v_2 + v_3, v_3): multiplication by S^T.
fn suffix_sums(v: [f64; 3]) -> [f64; 3] {
    [v[0] + v[1] + v[2], v[1] + v[2], v[2]]
}

/// Solves `d x = b` for a symmetric positive definite 3 x 3 `d` by its
/// adjugate: the cofactors and the determinant in parallel, then one
/// division (a factorisation would chain three). `None` unless the leading
/// minors are all positive (Sylvester's criterion for a positive definite
/// matrix), as the mask beside the solution. For the arm's mass matrix, whose condition number is small, this
/// is as accurate as a factorisation (the tests hold it to 1e-12 of the
/// general pass's Cholesky solve).
#[inline(always)]
fn solve_spd<T: Real>(d: &[[T; 3]; 3], b: &[T; 3]) -> ([T; 3], T::Mask) {
    let (a, e, c) = (d[0][0], d[1][1], d[2][2]);
    let (d01, d12, d02) = (d[0][1], d[1][2], d[0][2]);
    let adj00 = e * c - d12 * d12;
    let adj11 = a * c - d02 * d02;
    let adj22 = a * e - d01 * d01;
    let adj01 = d02 * d12 - d01 * c;
    let adj02 = d01 * d12 - e * d02;
    let adj12 = d01 * d02 - a * d12;
    let det = a * adj00 + d01 * adj01 + d02 * adj02;
    let zero = T::splat(0.0);
    let ok = T::and(T::and(a.gt(zero), adj22.gt(zero)), det.gt(zero));
    let inv = T::splat(1.0) / det;
    (
        [
            (adj00 * b[0] + adj01 * b[1] + adj02 * b[2]) * inv,
            (adj01 * b[0] + adj11 * b[1] + adj12 * b[2]) * inv,
            (adj02 * b[0] + adj12 * b[1] + adj22 * b[2]) * inv,
        ],
        ok,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::engine::dynamics::PlanarChain;
    use crate::sim::model::ArmConfig;
    use nalgebra::DMatrix;

    fn arm() -> Arm {
        Arm::new(ArmConfig::paper()).unwrap()
    }

    /// States spread over the arm's range, with fast rates.
    fn states() -> Vec<([f64; 3], [f64; 3])> {
        let mut v = vec![
            ([0.0, 1.5, 0.0], [0.0; 3]),
            ([0.3, 0.9, -0.4], [1.0, -2.0, 3.0]),
            ([-1.0, 2.0, 0.7], [-4.0, 0.5, 6.0]),
        ];
        // A deterministic spread: angles in (-pi, pi), rates in (-10, 10).
        let mut x = 0.1234_f64;
        let mut next = || {
            x = (x * 997.0 + 0.31).fract();
            x
        };
        for _ in 0..50 {
            let q = std::array::from_fn(|_| (next() - 0.5) * 6.2);
            let qd = std::array::from_fn(|_| (next() - 0.5) * 20.0);
            v.push((q, qd));
        }
        v
    }

    #[test]
    fn trigonometry_matches_the_direct_functions() {
        for (q, _) in states() {
            let t = Trig3::new(&q);
            let phi = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
            for i in 0..3 {
                approx::assert_abs_diff_eq!(t.cphi[i], phi[i].cos(), epsilon = 1e-15);
                approx::assert_abs_diff_eq!(t.sphi[i], phi[i].sin(), epsilon = 1e-15);
            }
            approx::assert_abs_diff_eq!(t.c23, (q[1] + q[2]).cos(), epsilon = 1e-15);
            approx::assert_abs_diff_eq!(t.s23, (q[1] + q[2]).sin(), epsilon = 1e-15);
        }
    }

    #[test]
    fn closed_form_terms_equal_the_general_recursive_pass() {
        let arm = arm();
        for gravity in [[0.0, -9.81], [0.3, -9.81], [2.0, 1.0]] {
            let p3 = Planar3::new(&arm, gravity).unwrap().unwrap();
            let mut chain = PlanarChain::new(&arm, gravity).unwrap();
            let mut m = DMatrix::zeros(3, 3);
            for (q, qd) in states() {
                let t = Trig3::new(&q);
                chain.mass_matrix_by_rnea(&q, &mut m);
                let closed = p3.mass_matrix(&t);
                for i in 0..3 {
                    for j in 0..3 {
                        approx::assert_relative_eq!(closed[i][j], m[(i, j)], max_relative = 1e-12);
                    }
                }
                let (mut g, mut bias) = ([0.0; 3], [0.0; 3]);
                chain.gravity_torque(&q, &mut g);
                chain.bias(&q, &qd, &mut bias);
                let gc = p3.gravity_torques(&t);
                let vc = p3.velocity_torques(&t, &qd);
                let scale = bias.iter().chain(&g).fold(1.0_f64, |a, x| a.max(x.abs()));
                for i in 0..3 {
                    approx::assert_abs_diff_eq!(gc[i], g[i], epsilon = 1e-13 * scale);
                    approx::assert_abs_diff_eq!(vc[i] + gc[i], bias[i], epsilon = 1e-13 * scale);
                }
            }
        }
    }

    #[test]
    fn closed_form_accelerations_equal_the_general_forward_dynamics() {
        let arm = arm();
        let p3 = Planar3::new(&arm, [0.0, -9.81]).unwrap().unwrap();
        let mut chain = PlanarChain::new(&arm, [0.0, -9.81]).unwrap();
        for (k, (q, qd)) in states().into_iter().enumerate() {
            let tau = [0.4 - 0.01 * k as f64, -0.2, 0.1 + 0.02 * k as f64];
            let fast = p3.accelerations(&Trig3::new(&q), &q, &qd, &tau).unwrap();
            let mut general = [0.0; 3];
            chain.forward_dynamics(&q, &qd, &tau, &mut general).unwrap();
            let scale = general.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
            for i in 0..3 {
                approx::assert_abs_diff_eq!(fast[i], general[i], epsilon = 1e-12 * scale);
            }
        }
    }

    /// Four states and four chains (other gravities and a load) in lanes
    /// give each lane the bits of its own computation.
    #[test]
    fn lanes_give_the_bits_of_each_chain_alone() {
        let loaded = arm().with_tip_load(0.5).unwrap();
        let chains = [
            Planar3::new(&arm(), [0.0, -9.81]).unwrap().unwrap(),
            Planar3::new(&loaded, [0.0, -9.81]).unwrap().unwrap(),
            Planar3::new(&arm(), [0.3, -9.81]).unwrap().unwrap(),
            Planar3::new(&loaded, [2.0, 1.0]).unwrap().unwrap(),
        ];
        let lanes4 = Planar3::lanes([&chains[0], &chains[1], &chains[2], &chains[3]]);
        let v = |x: [f64; 4]| lanes(x);
        for group in states().chunks_exact(LANES) {
            let q: [F64x4; 3] = std::array::from_fn(|j| v(std::array::from_fn(|i| group[i].0[j])));
            let qd: [F64x4; 3] = std::array::from_fn(|j| v(std::array::from_fn(|i| group[i].1[j])));
            let tau = [
                v([0.4, -1.0, 2.0, 0.0]),
                v([-0.2; 4]),
                v([0.1, 0.3, -0.5, 1.0]),
            ];
            let t = Trig3::lanes(&q);
            let (qdd, ok) = lanes4.joint_accelerations(&t, &qd, &tau);
            assert!(ok.all());
            for (i, (qs, qds)) in group.iter().enumerate() {
                let ts = Trig3::new(qs);
                assert_eq!(t.lane(i), ts);
                let taus = tau.map(|x| crate::sim::lanes::lane(x, i));
                let alone = chains[i].accelerations(&ts, qs, qds, &taus).unwrap();
                for j in 0..3 {
                    assert_eq!(
                        crate::sim::lanes::lane(qdd[j], i).to_bits(),
                        alone[j].to_bits()
                    );
                }
            }
        }
    }

    #[test]
    fn only_three_segment_arms_have_a_closed_form() {
        let mut c = ArmConfig::paper();
        c.segments.pop();
        c.initial_angles_deg.pop();
        let two = Arm::new(c).unwrap();
        assert!(Planar3::new(&two, [0.0, -9.81]).unwrap().is_none());
        assert!(Planar3::new(&arm(), [f64::NAN, 0.0]).is_err());
    }

    #[test]
    fn the_solve_refuses_a_matrix_that_is_not_positive_definite() {
        let bad = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(!solve_spd(&bad, &[1.0; 3]).1);
        let nan = [[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(!solve_spd(&nan, &[1.0; 3]).1);
        let (x, ok) = solve_spd(
            &[[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]],
            &[1.0, 2.0, 3.0],
        );
        assert!(ok);
        let back = [
            4.0 * x[0] + 1.0 * x[1] + 0.5 * x[2],
            1.0 * x[0] + 3.0 * x[1] + 0.2 * x[2],
            0.5 * x[0] + 0.2 * x[1] + 2.0 * x[2],
        ];
        for (b, e) in back.iter().zip([1.0, 2.0, 3.0]) {
            approx::assert_abs_diff_eq!(*b, e, epsilon = 1e-14);
        }
    }
}
