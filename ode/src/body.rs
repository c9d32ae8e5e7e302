use super::world::{MAX_POSITION, MAX_SPEED};
use super::{check_finite3, Mass, OdeError, Vec3, World};

/// Checks that `v` is finite with magnitude <= `limit`, which `allowed`
/// states for the error message.
fn check_norm(
    what: &'static str,
    v: Vec3,
    limit: f64,
    allowed: &'static str,
) -> Result<(), OdeError> {
    check_finite3(what, v)?;
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if norm > limit {
        return Err(OdeError::OutOfRange {
            what,
            value: norm,
            allowed,
        });
    }
    Ok(())
}

/// A rigid body of a [`World`] (`dBodyID`), borrowed from it.
///
/// Positions are of the body's origin, which ODE requires to be its centre of
/// mass, in world coordinates (m); velocities are in m/s and rad/s.
#[derive(Clone, Copy, Debug)]
pub struct Body<'w> {
    id: ode_sys::dBodyID,
    world: &'w World,
}

impl PartialEq for Body<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
    }
}

impl<'w> Body<'w> {
    pub(crate) fn from_raw(id: ode_sys::dBodyID, world: &'w World) -> Body<'w> {
        Body { id, world }
    }

    pub(crate) fn id(&self) -> ode_sys::dBodyID {
        self.id
    }

    pub(crate) fn world_id(&self) -> ode_sys::dWorldID {
        // SAFETY: the body is live while its world is borrowed for 'w.
        unsafe { ode_sys::dBodyGetWorld(self.id) }
    }

    /// Sets the mass properties. [`Mass`] is checked at construction and has
    /// its centre of mass at the body origin, as `dBodySetMass` requires.
    pub fn set_mass(&self, mass: &Mass) {
        // SAFETY: live body; `mass` passed every check of dMassCheck.
        unsafe { ode_sys::dBodySetMass(self.id, mass.raw()) };
        self.world.conditioning_changed();
    }

    /// The mass properties.
    pub fn mass(&self) -> Mass {
        let mut raw = ode_sys::dMass::default();
        // SAFETY: live body; writes into a valid dMass.
        unsafe { ode_sys::dBodyGetMass(self.id, &mut raw) };
        Mass::from_checked_raw(raw)
    }

    /// Sets the position of the centre of mass (m, world frame).
    pub fn set_position(&self, p: Vec3) -> Result<(), OdeError> {
        check_norm("body position (m)", p, MAX_POSITION, "magnitude <= 1e9")?;
        // SAFETY: live body.
        unsafe { ode_sys::dBodySetPosition(self.id, p[0], p[1], p[2]) };
        Ok(())
    }

    /// The position of the centre of mass (m, world frame).
    pub fn position(&self) -> Vec3 {
        // SAFETY: live body; ODE returns a pointer to its dVector3 (>= 3 reals).
        let p = unsafe { std::slice::from_raw_parts(ode_sys::dBodyGetPosition(self.id), 3) };
        [p[0], p[1], p[2]]
    }

    /// Sets the orientation as a quaternion `[w, x, y, z]`; ODE normalises it.
    pub fn set_quaternion(&self, q: [f64; 4]) -> Result<(), OdeError> {
        if !q.iter().all(|c| c.is_finite()) {
            return Err(OdeError::NotFinite {
                what: "body quaternion",
            });
        }
        let norm2: f64 = q.iter().map(|c| c * c).sum();
        if norm2 <= 1e-12 {
            return Err(OdeError::ZeroVector {
                what: "body quaternion",
            });
        }
        // ODE normalises with 1/sqrt(|q|^2): if |q|^2 overflows to infinity it
        // silently stores q = 0, and the next step aborts in dNormalize4
        // (`set_quaternion([1e200, 0, 0, 0])`, found by tests/no_abort.rs).
        if norm2 > 1e300 {
            return Err(OdeError::OutOfRange {
                what: "body quaternion |q|^2",
                value: norm2,
                allowed: "1e-12 < |q|^2 <= 1e300",
            });
        }
        // SAFETY: live body; q is finite and 1e-12 < |q|^2 <= 1e300, so ODE's
        // normalisation neither asserts nor underflows or overflows to q = 0.
        unsafe { ode_sys::dBodySetQuaternion(self.id, q.as_ptr()) };
        Ok(())
    }

    /// The orientation as a unit quaternion `[w, x, y, z]`.
    pub fn quaternion(&self) -> [f64; 4] {
        // SAFETY: live body; ODE returns a pointer to its dQuaternion (4 reals).
        let q = unsafe { std::slice::from_raw_parts(ode_sys::dBodyGetQuaternion(self.id), 4) };
        [q[0], q[1], q[2], q[3]]
    }

    /// Sets the orientation from a rotation matrix (body to world, row-major),
    /// which must be orthonormal with determinant +1 to within 1e-9.
    pub fn set_rotation(&self, r: [[f64; 3]; 3]) -> Result<(), OdeError> {
        if !r.iter().flatten().all(|c| c.is_finite()) {
            return Err(OdeError::NotFinite {
                what: "body rotation",
            });
        }
        // R R^T = I and det R = +1: a proper rotation, so ODE's conversion to
        // a quaternion and its normalisation cannot fail.
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                if (dot - want).abs() > 1e-9 {
                    return Err(OdeError::OutOfRange {
                        what: "body rotation (R R^T - I)",
                        value: dot - want,
                        allowed: "orthonormal to within 1e-9",
                    });
                }
            }
        }
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        if (det - 1.0).abs() > 1e-9 {
            return Err(OdeError::OutOfRange {
                what: "body rotation determinant",
                value: det,
                allowed: "+1 (a proper rotation)",
            });
        }
        let m = [
            r[0][0], r[0][1], r[0][2], 0.0, r[1][0], r[1][1], r[1][2], 0.0, r[2][0], r[2][1],
            r[2][2], 0.0,
        ];
        // SAFETY: live body; ODE reads a dMatrix3 (12 reals), here a checked
        // proper rotation.
        unsafe { ode_sys::dBodySetRotation(self.id, m.as_ptr()) };
        Ok(())
    }

    /// The rotation matrix (body to world), row-major.
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        // SAFETY: live body; ODE returns its dMatrix3 (3 rows of 4 reals).
        let r = unsafe { std::slice::from_raw_parts(ode_sys::dBodyGetRotation(self.id), 12) };
        [[r[0], r[1], r[2]], [r[4], r[5], r[6]], [r[8], r[9], r[10]]]
    }

    /// Sets the linear velocity of the centre of mass (m/s, world frame).
    pub fn set_linear_velocity(&self, v: Vec3) -> Result<(), OdeError> {
        check_norm(
            "body linear velocity (m/s)",
            v,
            MAX_SPEED,
            "magnitude <= 1e6",
        )?;
        // SAFETY: live body.
        unsafe { ode_sys::dBodySetLinearVel(self.id, v[0], v[1], v[2]) };
        Ok(())
    }

    /// The linear velocity of the centre of mass (m/s, world frame).
    pub fn linear_velocity(&self) -> Vec3 {
        // SAFETY: live body; pointer to a dVector3.
        let v = unsafe { std::slice::from_raw_parts(ode_sys::dBodyGetLinearVel(self.id), 3) };
        [v[0], v[1], v[2]]
    }

    /// Sets the angular velocity (rad/s, world frame).
    pub fn set_angular_velocity(&self, w: Vec3) -> Result<(), OdeError> {
        check_norm(
            "body angular velocity (rad/s)",
            w,
            MAX_SPEED,
            "magnitude <= 1e6",
        )?;
        // SAFETY: live body.
        unsafe { ode_sys::dBodySetAngularVel(self.id, w[0], w[1], w[2]) };
        Ok(())
    }

    /// The angular velocity (rad/s, world frame).
    pub fn angular_velocity(&self) -> Vec3 {
        // SAFETY: live body; pointer to a dVector3.
        let w = unsafe { std::slice::from_raw_parts(ode_sys::dBodyGetAngularVel(self.id), 3) };
        [w[0], w[1], w[2]]
    }
}
