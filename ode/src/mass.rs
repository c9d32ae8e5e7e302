use super::OdeError;

/// Smallest and largest mass the wrapper passes to ODE (kg). Outside this range
/// ODE's inverse-mass arithmetic under- or overflows long before any physical use.
pub const MASS_RANGE: (f64, f64) = (1e-9, 1e9);
/// Bounds on the principal moments of inertia (kg m^2), checked through the
/// Cholesky pivots of the tensor.
pub const INERTIA_RANGE: (f64, f64) = (1e-12, 1e9);
/// Largest ratio of the trace of the inertia tensor to its smallest principal
/// moment (an upper bound on three times its condition number). ODE inverts
/// the tensor and rotates the inverse into the world frame at every step; for
/// a tensor with moments 3.9e-6 and 4.6e7 kg m^2 coupled by a product of
/// 13.4 kg m^2 (a condition number above 1e19), the inverse came out
/// indefinite, and a hinged body's step aborted (found by `tests/no_abort.rs`).
/// 1e8 leaves the inverse accurate to 1e-8 and still admits a thin rod of
/// radius 1e-4 of its length (condition number 1.7e7).
pub const MAX_INERTIA_RATIO: f64 = 1e8;

/// The mass properties of a rigid body: total mass and inertia tensor about the
/// centre of mass, which ODE requires to be the body's origin.
///
/// A `Mass` can only be built from checked values (finite, mass within
/// [`MASS_RANGE`], a symmetric inertia tensor that is positive definite with
/// margin, its principal moments within [`INERTIA_RANGE`] and its condition
/// bounded by [`MAX_INERTIA_RATIO`]), so `dBodySetMass` never sees a value that
/// would make ODE abort, and a body's step can be solved.
#[derive(Clone, Copy)]
pub struct Mass {
    raw: ode_sys::dMass,
}

impl std::fmt::Debug for Mass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mass")
            .field("mass", &self.mass())
            .field("inertia", &self.inertia())
            .finish()
    }
}

impl Mass {
    /// Mass `mass` (kg) with a diagonal inertia tensor `[ixx, iyy, izz]` (kg m^2)
    /// about the centre of mass, in body coordinates.
    ///
    /// # Errors
    ///
    /// As [`Mass::new`].
    pub fn diagonal(mass: f64, diagonal: [f64; 3]) -> Result<Mass, OdeError> {
        Mass::new(mass, diagonal, [0.0; 3])
    }

    /// Mass `mass` (kg) with the symmetric inertia tensor given by its diagonal
    /// `[ixx, iyy, izz]` and off-diagonal `[ixy, ixz, iyz]` elements (kg m^2), about
    /// the centre of mass, in body coordinates.
    ///
    /// # Errors
    ///
    /// [`OdeError::NotFinite`] or [`OdeError::OutOfRange`] for a mass outside
    /// [`MASS_RANGE`] or a non-finite element, and
    /// [`OdeError::InertiaNotPositiveDefinite`] for a tensor that is not
    /// positive definite with margin, whose principal moments leave
    /// [`INERTIA_RANGE`], or whose condition exceeds [`MAX_INERTIA_RATIO`].
    pub fn new(mass: f64, diagonal: [f64; 3], off_diagonal: [f64; 3]) -> Result<Mass, OdeError> {
        if !mass.is_finite() {
            return Err(OdeError::NotFinite { what: "mass" });
        }
        if !(MASS_RANGE.0..=MASS_RANGE.1).contains(&mass) {
            return Err(OdeError::OutOfRange {
                what: "mass (kg)",
                value: mass,
                allowed: "1e-9 ..= 1e9",
            });
        }
        if diagonal
            .iter()
            .chain(off_diagonal.iter())
            .any(|v| !v.is_finite())
        {
            return Err(OdeError::NotFinite { what: "inertia" });
        }
        let [ixx, iyy, izz] = diagonal;
        let [ixy, ixz, iyz] = off_diagonal;
        check_positive_definite([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])?;

        let mut raw = ode_sys::dMass::default();
        // SAFETY: `raw` is a valid, writable dMass; dMassSetParameters only
        // stores the given numbers (centre of mass at the origin).
        unsafe {
            ode_sys::dMassSetParameters(&mut raw, mass, 0.0, 0.0, 0.0, ixx, iyy, izz, ixy, ixz, iyz)
        };
        Ok(Mass { raw })
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.raw.mass
    }

    /// Inertia tensor about the centre of mass (kg m^2), row-major.
    pub fn inertia(&self) -> [[f64; 3]; 3] {
        let i = &self.raw.I;
        // ODE stores a 3x3 matrix in rows of 4.
        [[i[0], i[1], i[2]], [i[4], i[5], i[6]], [i[8], i[9], i[10]]]
    }

    pub(crate) fn raw(&self) -> &ode_sys::dMass {
        &self.raw
    }

    /// Wraps a dMass that ODE already accepted for a body (so it passed the checks).
    pub(crate) fn from_checked_raw(raw: ode_sys::dMass) -> Mass {
        Mass { raw }
    }
}

/// Smallest leading principal minor (2x2 and 3x3) that the inertia tensor may
/// have once scaled to unit diagonal (`H = D^-1/2 A D^-1/2`): far enough from
/// singular that any floating-point Cholesky factorisation of the tensor,
/// ODE's own in `dMassCheck` included, succeeds whatever its rounding.
pub const SCALED_MINOR_MIN: f64 = 1e-9;

/// Checks that ODE's own Cholesky factorisation of the tensor (`dMassCheck`
/// in `dBodySetMass`, whose failure aborts the process) must succeed, whatever
/// its rounding:
///
/// 1. every pivot of our factorisation lies in [`INERTIA_RANGE`] (so no
///    principal moment is zero, negative or absurdly large), and
/// 2. the tensor scaled to unit diagonal, `H = D^-1/2 A D^-1/2`, has leading
///    principal minors `1 - h01^2` and `det H` of at least [`SCALED_MINOR_MIN`].
///
/// An absolute margin on the pivots alone is not enough: with a pivot near
/// 1e-12 beside a moment near 1e6, ODE (which multiplies by reciprocals where
/// we divide) rounds the last pivot to <= 0 and aborts; `Mass::new(1, [1,
/// 1.28e-12, 2.65e6], [0, 0, 1.85e-3])` did, found by `tests/no_abort.rs`.
/// Condition 2 is scale-free: the minors of H are computed from numbers of
/// magnitude <= 1 to within ~1e-15, and they give `lambda_min(H) >= det H /
/// lambda_max(H)^2 >= 1e-9 / 9`, five orders of magnitude above the bound
/// `n gamma_(n+1) ~ 1.3e-15` above which any floating-point Cholesky of A
/// runs to completion (Demmel; Higham, *Accuracy and Stability of Numerical
/// Algorithms*, Thm. 10.7), in whatever order it rounds.
fn check_positive_definite(a: [[f64; 3]; 3]) -> Result<(), OdeError> {
    let mut l = [[0.0_f64; 3]; 3];
    for j in 0..3 {
        let mut d = a[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if !(d.is_finite() && d >= INERTIA_RANGE.0 && d <= INERTIA_RANGE.1) {
            return Err(OdeError::InertiaNotPositiveDefinite {
                detail: format!(
                    "pivot {j} is {d:e}; every pivot must lie in 1e-12 ..= 1e9 kg m^2 \
                     (principal moments must be positive)"
                ),
            });
        }
        l[j][j] = d.sqrt();
        for i in (j + 1)..3 {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / l[j][j];
        }
    }
    let (minor2, det) = scaled_minors(a);
    if !(minor2 >= SCALED_MINOR_MIN && det >= SCALED_MINOR_MIN) {
        return Err(OdeError::InertiaNotPositiveDefinite {
            detail: format!(
                "too close to singular: scaled to unit diagonal, its leading minors are \
                 {minor2:e} and {det:e}; both must be >= 1e-9"
            ),
        });
    }
    // The pivots bound the diagonal, not the smallest principal moment: a
    // tensor with moments 5e-12 and 2685 and a product of 1.2e-4 between them
    // has every pivot >= 0.8e-12 but a smallest moment of 1.6e-15 kg m^2, and
    // a hinge on that body made dWorldStep divide by zero and abort (found by
    // tests/no_abort.rs).
    let lambda = smallest_moment(a);
    if lambda.is_nan() || lambda < INERTIA_RANGE.0 {
        return Err(OdeError::InertiaNotPositiveDefinite {
            detail: format!(
                "its smallest principal moment is about {lambda:e} kg m^2; \
                 it must be >= 1e-12 kg m^2"
            ),
        });
    }
    let ratio = (a[0][0] + a[1][1] + a[2][2]) / lambda;
    if ratio.is_nan() || ratio > MAX_INERTIA_RATIO {
        return Err(OdeError::InertiaNotPositiveDefinite {
            detail: format!(
                "too badly conditioned: trace / smallest principal moment = {ratio:e}; \
                 it must be <= 1e8"
            ),
        });
    }
    Ok(())
}

/// The leading principal minors `1 - h01^2` and `det H` of the tensor scaled to
/// unit diagonal, `H = D^-1/2 A D^-1/2`. Needs a positive diagonal.
fn scaled_minors(a: [[f64; 3]; 3]) -> (f64, f64) {
    let h = |i: usize, j: usize| a[i][j] / (a[i][i].sqrt() * a[j][j].sqrt());
    let (h01, h02, h12) = (h(0, 1), h(0, 2), h(1, 2));
    let minor2 = 1.0 - h01 * h01;
    let det = 1.0 + 2.0 * h01 * h02 * h12 - h01 * h01 - h02 * h02 - h12 * h12;
    (minor2, det)
}

/// The smallest principal moment of a tensor that passed
/// [`check_positive_definite`], or a lower bound within a factor of 3 of it:
/// exact for a diagonal tensor, otherwise `1 / trace(A^-1) = det A / (sum of
/// the principal 2x2 minors)`, evaluated in the scaled form so that a nearly
/// singular tensor does not lose it to cancellation.
pub(crate) fn smallest_moment(a: [[f64; 3]; 3]) -> f64 {
    let (d0, d1, d2) = (a[0][0], a[1][1], a[2][2]);
    if a[0][1] == 0.0 && a[0][2] == 0.0 && a[1][2] == 0.0 {
        return d0.min(d1).min(d2);
    }
    let h = |i: usize, j: usize| a[i][j] / (a[i][i].sqrt() * a[j][j].sqrt());
    let (h01, h02, h12) = (h(0, 1), h(0, 2), h(1, 2));
    let (_, det_h) = scaled_minors(a);
    let minors =
        d1 * d2 * (1.0 - h12 * h12) + d0 * d2 * (1.0 - h02 * h02) + d0 * d1 * (1.0 - h01 * h01);
    det_h * d0 * d1 * d2 / minors
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_physical_mass() {
        let m = Mass::diagonal(0.579, [0.0141; 3]).unwrap();
        assert_eq!(m.mass(), 0.579);
        assert_eq!(m.inertia()[2][2], 0.0141);
        assert_eq!(m.inertia()[0][1], 0.0);
    }

    #[test]
    fn rejects_bad_values() {
        assert!(matches!(
            Mass::diagonal(0.0, [1.0; 3]),
            Err(OdeError::OutOfRange { .. })
        ));
        assert!(matches!(
            Mass::diagonal(-1.0, [1.0; 3]),
            Err(OdeError::OutOfRange { .. })
        ));
        assert!(matches!(
            Mass::diagonal(f64::NAN, [1.0; 3]),
            Err(OdeError::NotFinite { .. })
        ));
        assert!(matches!(
            Mass::diagonal(1.0, [1.0, f64::INFINITY, 1.0]),
            Err(OdeError::NotFinite { .. })
        ));
        assert!(matches!(
            Mass::diagonal(1.0, [1.0, 0.0, 1.0]),
            Err(OdeError::InertiaNotPositiveDefinite { .. })
        ));
        // Symmetric but indefinite: eigenvalues 3 and -1.
        assert!(matches!(
            Mass::new(1.0, [1.0, 1.0, 1.0], [2.0, 0.0, 0.0]),
            Err(OdeError::InertiaNotPositiveDefinite { .. })
        ));
    }

    #[test]
    fn accepts_positive_definite_with_products() {
        let m = Mass::new(1.0, [2.0, 2.0, 2.0], [0.5, 0.1, -0.2]).unwrap();
        assert_eq!(m.inertia()[0][1], 0.5);
        assert_eq!(m.inertia()[1][0], 0.5);
    }

    /// Found by tests/no_abort.rs: every pivot of our factorisation is >= 1e-12,
    /// but ODE's dMassCheck rounded the last one to <= 0 and aborted.
    #[test]
    fn rejects_tensors_that_odes_factorisation_may_round_to_singular() {
        assert!(matches!(
            Mass::new(
                1.0,
                [1.0, 1.2847826373797876e-12, 2652990.873863797],
                [0.0, 0.0, 0.0018462168377163168]
            ),
            Err(OdeError::InertiaNotPositiveDefinite { .. })
        ));
        // Tiny and huge but well conditioned: accepted.
        Mass::diagonal(1e-9, [1e-12; 3]).unwrap();
        Mass::diagonal(1e9, [1e9; 3]).unwrap();
        Mass::new(1.0, [1e-3, 1e3, 1.0], [0.9, 0.0, 0.0]).unwrap();
    }

    /// Found by tests/no_abort.rs: moments 3.9e-6 and 4.6e7 kg m^2 coupled so
    /// that the condition number exceeds 1e19; ODE's inverse of it was garbage
    /// and a hinged body's step aborted.
    #[test]
    fn rejects_badly_conditioned_tensors() {
        let e = Mass::new(
            1.7159351674697305e-6,
            [
                3.882800292353443e-6,
                46129699.681743056,
                3.34395368109358e-8,
            ],
            [13.383276358456428, 0.0, 0.0],
        )
        .unwrap_err();
        assert!(
            matches!(e, OdeError::InertiaNotPositiveDefinite { .. }),
            "{e}"
        );
        // A thin rod, radius 1e-4 of its length: accepted.
        Mass::diagonal(1.0, [0.5e-8, 1.0 / 12.0, 1.0 / 12.0]).unwrap();
        // Diagonal, but a condition number of 1e21: refused.
        assert!(Mass::diagonal(1.0, [1e-12, 1e9, 1.0]).is_err());
    }

    /// Found by tests/no_abort.rs: every pivot >= 1e-12, the scaled minors
    /// fine, but a smallest principal moment of ~1.6e-15 kg m^2; with a hinge,
    /// dWorldStep divided by zero and aborted.
    #[test]
    fn rejects_a_tiny_smallest_moment_hidden_behind_large_pivots() {
        let e = Mass::new(
            1365.9541155877348,
            [5.476129051138774e-12, 2158.113026358593, 2685.317202793326],
            [0.0, 0.0001212487112516599, 0.0],
        )
        .unwrap_err();
        assert!(e.to_string().contains("smallest principal moment"), "{e}");
    }

    #[test]
    fn smallest_moment_is_a_tight_lower_bound() {
        assert_eq!(
            smallest_moment([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 1.5]]),
            1.5
        );
        // Eigenvalues 1, 3 (the 2x2 block [[2, 1], [1, 2]]) and 5.
        let l = smallest_moment([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        assert!((1.0 / 3.0..=1.0).contains(&l), "{l}");
    }
}
