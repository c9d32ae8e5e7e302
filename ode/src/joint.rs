use super::world::MAX_POSITION;
use super::{check_finite, check_finite3, OdeError, Vec3, World};

/// Largest torque (N m) one call may add to a hinge.
pub const MAX_TORQUE: f64 = 1e9;

/// A hinge joint of a [`World`] (`dJointID` of type hinge), borrowed from it.
///
/// Attached at creation ([`World::create_hinge`]) to a child body (ODE's body
/// 1) and a parent body or the static environment (body 2).
#[derive(Clone, Copy, Debug)]
pub struct Hinge<'w> {
    id: ode_sys::dJointID,
    world: &'w World,
}

impl<'w> Hinge<'w> {
    pub(crate) fn from_raw(id: ode_sys::dJointID, world: &'w World) -> Hinge<'w> {
        Hinge { id, world }
    }

    /// Sets the anchor point (m, world frame, at most [`MAX_POSITION`] from the
    /// origin, like a body). The hinge angle is zero in the configuration of
    /// the bodies when the anchor and axis are set.
    pub fn set_anchor(&self, p: Vec3) -> Result<(), OdeError> {
        check_finite3("hinge anchor", p)?;
        let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        // A far anchor makes the lever arms of the constraint rows huge: with
        // an anchor at 1e300 m the step's constraint matrix overflows to NaN,
        // the angular velocity with it, and ODE aborts in dNormalize4 (found by
        // tests/no_abort.rs). Bounded like body positions, the lever arms stay
        // below 2e9 m and the matrix entries far from overflow.
        if norm > MAX_POSITION {
            return Err(OdeError::OutOfRange {
                what: "hinge anchor distance from the origin (m)",
                value: norm,
                allowed: "<= 1e9",
            });
        }
        // SAFETY: live joint of a live world; the anchor is finite and bounded.
        unsafe { ode_sys::dJointSetHingeAnchor(self.id, p[0], p[1], p[2]) };
        self.world.conditioning_changed();
        Ok(())
    }

    /// The anchor point on the child body (m, world frame).
    pub fn anchor(&self) -> Vec3 {
        let mut p = [0.0; 4];
        // SAFETY: live joint; writes a dVector3.
        unsafe { ode_sys::dJointGetHingeAnchor(self.id, p.as_mut_ptr()) };
        [p[0], p[1], p[2]]
    }

    /// Sets the hinge axis (world frame); ODE normalises it.
    pub fn set_axis(&self, a: Vec3) -> Result<(), OdeError> {
        check_finite3("hinge axis", a)?;
        let norm2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        if norm2 <= 1e-12 {
            return Err(OdeError::ZeroVector { what: "hinge axis" });
        }
        // ODE normalises with 1/sqrt(|a|^2): if |a|^2 overflows it stores a
        // zero axis, the hinge's rotational rows vanish, the constraint matrix
        // is singular, and the next step aborts in dNormalize4 (an axis of
        // [0, 0.1, 1e200], found by tests/no_abort.rs).
        if norm2 > 1e300 {
            return Err(OdeError::OutOfRange {
                what: "hinge axis |a|^2",
                value: norm2,
                allowed: "1e-12 < |a|^2 <= 1e300",
            });
        }
        // SAFETY: live joint; the axis is finite and 1e-12 < |a|^2 <= 1e300,
        // so ODE's normalisation neither asserts nor overflows to zero.
        unsafe { ode_sys::dJointSetHingeAxis(self.id, a[0], a[1], a[2]) };
        Ok(())
    }

    /// The unit hinge axis (world frame).
    pub fn axis(&self) -> Vec3 {
        let mut a = [0.0; 4];
        // SAFETY: live joint; writes a dVector3.
        unsafe { ode_sys::dJointGetHingeAxis(self.id, a.as_mut_ptr()) };
        [a[0], a[1], a[2]]
    }

    /// The hinge angle (rad), child relative to parent about the axis, wrapped
    /// by ODE into [-pi, pi].
    pub fn angle(&self) -> f64 {
        // SAFETY: live joint.
        unsafe { ode_sys::dJointGetHingeAngle(self.id) }
    }

    /// The hinge angle rate (rad/s): axis . (w_child - w_parent).
    pub fn angle_rate(&self) -> f64 {
        // SAFETY: live joint.
        unsafe { ode_sys::dJointGetHingeAngleRate(self.id) }
    }

    /// Adds torque `t` (N m, |t| <= [`MAX_TORQUE`]) about the axis: +t on the
    /// child, -t on the parent. ODE clears accumulated torques after every step.
    pub fn add_torque(&self, t: f64) -> Result<(), OdeError> {
        check_finite("hinge torque", t)?;
        if t.abs() > MAX_TORQUE {
            return Err(OdeError::OutOfRange {
                what: "hinge torque (N m)",
                value: t,
                allowed: "|t| <= 1e9",
            });
        }
        // SAFETY: live joint.
        unsafe { ode_sys::dJointAddHingeTorque(self.id, t) };
        Ok(())
    }
}
