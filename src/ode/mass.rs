use super::OdeError;

/// Smallest and largest mass the wrapper passes to ODE (kg). Outside this range
/// ODE's inverse-mass arithmetic under- or overflows long before any physical use.
pub const MASS_RANGE: (f64, f64) = (1e-9, 1e9);
/// Bounds on the principal moments of inertia (kg m^2), checked through the
/// Cholesky pivots of the tensor.
pub const INERTIA_RANGE: (f64, f64) = (1e-12, 1e9);

/// The mass properties of a rigid body: total mass and inertia tensor about the
/// centre of mass, which ODE requires to be the body's origin.
///
/// A `Mass` can only be built from checked values (finite, mass within
/// [`MASS_RANGE`], a symmetric inertia tensor that is positive definite with
/// margin), so `dBodySetMass` never sees a value that would make ODE abort.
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
    pub fn diagonal(mass: f64, diagonal: [f64; 3]) -> Result<Mass, OdeError> {
        Mass::new(mass, diagonal, [0.0; 3])
    }

    /// Mass `mass` (kg) with the symmetric inertia tensor given by its diagonal
    /// `[ixx, iyy, izz]` and off-diagonal `[ixy, ixz, iyz]` elements (kg m^2), about
    /// the centre of mass, in body coordinates.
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

/// Cholesky factorisation with a margin: every pivot must lie in
/// [`INERTIA_RANGE`], so that ODE's own factorisation (in `dMassCheck`) of the
/// same matrix, whatever its rounding, also succeeds.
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
    Ok(())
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
}
