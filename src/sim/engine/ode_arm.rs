//! The arm built in ODE as the original MatODE configuration: one body per
//! segment at its centre of mass in the initial posture, hinge joints with axis
//! +z attached (child, parent) and anchored at the joints, ERP and CFM set on
//! the world, `dWorldStep` by default.
//!
//! The construction follows the call order of the C reference
//! (`ode/csrc/hinge_chain.c`) exactly; a test checks that both give the same
//! bits.

use ode::{Body, Hinge, Mass, World};
use serde::{Deserialize, Serialize};

use super::{Engine, EngineError};
use crate::sim::model::Arm;
use crate::sim::param::{check_range, ParameterError};

/// ODE's step function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stepper {
    /// `dWorldStep`, the direct solver (MatODE's).
    Step,
    /// `dWorldQuickStep`, the iterative solver.
    Quick,
}

/// World settings for the ODE arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdeSettings {
    /// Gravity (m/s^2) in the x-y plane.
    pub gravity: [f64; 2],
    /// Error reduction parameter (MatODE: 0.2).
    pub erp: f64,
    /// Constraint force mixing (MatODE: 0).
    pub cfm: f64,
    /// Step function.
    pub stepper: Stepper,
    /// Iterations of the quick stepper.
    pub quick_iterations: u16,
}

impl Default for OdeSettings {
    /// MatODE's settings with gravity 9.81 m/s^2 along -y.
    fn default() -> Self {
        OdeSettings {
            gravity: [0.0, -9.81],
            erp: 0.2,
            cfm: 0.0,
            stepper: Stepper::Step,
            quick_iterations: 20,
        }
    }
}

/// Checks that ODE can simulate `arm`, as [`OdeArm::new`] builds it: every
/// scaled mass and inertia within the range the wrapper accepts
/// ([`ode::MASS_RANGE`], [`ode::INERTIA_RANGE`]), and the spread of the
/// segments' mobilities within [`ode::MAX_MOBILITY_RATIO`] (the engine gives
/// every segment the inertia [I, I, I]). Configuration validation calls this
/// so that such an arm is refused as bad input rather than at the first step.
///
/// # Errors
///
/// A [`ParameterError`] naming the segment's key, or `arm.segments` for the
/// spread.
pub fn check_arm(arm: &Arm) -> Result<(), ParameterError> {
    let n = arm.len();
    let (masses, inertias) = (arm.masses(), arm.inertias());
    for i in 0..n {
        check_range(
            &format!("arm.segments[{i}].mass * arm.mass_scale"),
            masses[i],
            ode::MASS_RANGE.0,
            ode::MASS_RANGE.1,
            false,
        )?;
        check_range(
            &format!("arm.segments[{i}].inertia * arm.inertia_scale"),
            inertias[i],
            ode::INERTIA_RANGE.0,
            ode::INERTIA_RANGE.1,
            false,
        )?;
    }
    let mut t_max = 0.0_f64; // max 1/m + lever^2 / I over the segments
    let (mut m_max, mut i_max, mut i_min) = (0.0_f64, 0.0_f64, f64::INFINITY);
    for i in 0..n {
        let (m, inertia) = (masses[i], inertias[i]);
        let (f, l) = (arm.com_fractions()[i], arm.lengths()[i]);
        let proximal = f * l;
        let distal = if i + 1 < n { (1.0 - f) * l } else { 0.0 };
        let lever = proximal.max(distal);
        t_max = t_max.max(1.0 / m + lever * lever / inertia);
        m_max = m_max.max(m);
        i_max = i_max.max(inertia);
        i_min = i_min.min(inertia);
    }
    let limit = ode::MAX_MOBILITY_RATIO;
    let spreads = [
        ("max(1/mass + lever^2/inertia) * max(mass)", t_max * m_max),
        ("3 max(inertia) / min(inertia)", 3.0 * i_max / i_min),
    ];
    for (what, spread) in spreads {
        if spread.is_nan() || spread > limit {
            return Err(ParameterError::new(
                "arm.segments",
                format!("{what} = {spread:e} (masses and inertias scaled, lever = distance from a centre of mass to a joint)"),
                format!(
                    "must be <= {limit:e}: ODE cannot solve the joints of segments so light, \
                     so small in inertia for their length, or so unlike each other"
                ),
            ));
        }
    }
    Ok(())
}

/// The arm in an ODE world borrowed for `'w`.
pub struct OdeArm<'w> {
    world: &'w World,
    bodies: Vec<Body<'w>>,
    hinges: Vec<Hinge<'w>>,
    stepper: Stepper,
    theta0: Vec<f64>,
    /// Whole turns to add to ODE's wrapped hinge angle, updated every step.
    turns: Vec<f64>,
    /// Last raw (wrapped) hinge angle read from ODE (rad).
    last_raw: Vec<f64>,
    /// Hinge rates (rad/s) before the current step, for the unwrapping.
    rate_before: Vec<f64>,
    /// The arm as built, or as last changed by
    /// [`Engine::change_mass_properties`].
    arm: Arm,
    /// Each segment's unit direction in its body's frame (the bodies are
    /// built unrotated, so the direction in the initial posture).
    directions: Vec<[f64; 2]>,
}

impl<'w> OdeArm<'w> {
    /// Builds `arm` in `world` (which should be empty) with `settings`.
    ///
    /// With the quick stepper this resets ODE's global random seed to 0, so
    /// that a run is reproducible (see [`ode::set_random_seed`]).
    ///
    /// # Errors
    ///
    /// [`EngineError::Arm`] for an arm ODE cannot simulate ([`check_arm`]),
    /// and [`EngineError::Ode`] for a setting the wrapper refuses.
    pub fn new(world: &'w World, arm: &Arm, settings: &OdeSettings) -> Result<Self, EngineError> {
        check_arm(arm)?;
        if settings.stepper == Stepper::Quick {
            ode::set_random_seed(0)?;
        }
        world.set_gravity([settings.gravity[0], settings.gravity[1], 0.0])?;
        world.set_erp(settings.erp)?;
        world.set_cfm(settings.cfm)?;
        world.set_quick_step_iterations(settings.quick_iterations)?;

        let geometry = arm.geometry(arm.initial_angles());
        let n = arm.len();
        let mut bodies = Vec::with_capacity(n);
        for i in 0..n {
            let body = world.create_body();
            // The inertia about z is the paper's; x and y get the same value,
            // which the hinges make irrelevant to the planar motion.
            let inertia = arm.inertias()[i];
            body.set_mass(&Mass::diagonal(arm.masses()[i], [inertia; 3])?);
            let c = geometry.coms[i];
            body.set_position([c[0], c[1], 0.0])?;
            bodies.push(body);
        }
        let mut hinges = Vec::with_capacity(n);
        for i in 0..n {
            let parent = if i > 0 { Some(bodies[i - 1]) } else { None };
            let hinge = world.create_hinge(bodies[i], parent)?;
            let p = geometry.joints[i];
            hinge.set_anchor([p[0], p[1], 0.0])?;
            hinge.set_axis([0.0, 0.0, 1.0])?;
            hinges.push(hinge);
        }
        Ok(OdeArm {
            world,
            bodies,
            hinges,
            stepper: settings.stepper,
            theta0: arm.initial_angles().to_vec(),
            turns: vec![0.0; n],
            last_raw: vec![0.0; n],
            rate_before: vec![0.0; n],
            directions: (0..n)
                .map(|i| {
                    let to = geometry.joints.get(i + 1).copied().unwrap_or(geometry.tip);
                    let l = arm.lengths()[i];
                    let from = geometry.joints[i];
                    [(to[0] - from[0]) / l, (to[1] - from[1]) / l]
                })
                .collect(),
            arm: arm.clone(),
        })
    }

    /// The bodies, shoulder outwards.
    pub fn bodies(&self) -> &[Body<'w>] {
        &self.bodies
    }

    /// The hinges, shoulder outwards.
    pub fn hinges(&self) -> &[Hinge<'w>] {
        &self.hinges
    }
}

impl Engine for OdeArm<'_> {
    fn joints(&self) -> usize {
        self.hinges.len()
    }

    fn angles(&self, out: &mut [f64]) {
        for i in 0..self.hinges.len() {
            let raw = self.last_raw[i] + std::f64::consts::TAU * self.turns[i];
            out[i] = self.theta0[i] + raw;
        }
    }

    fn rates(&self, out: &mut [f64]) {
        for (o, h) in out.iter_mut().zip(&self.hinges) {
            *o = h.angle_rate();
        }
    }

    /// Each changed segment's body takes the new mass and inertia and moves
    /// to the new centre of mass (ODE keeps a body's centre at its
    /// position), with the velocity of that point of the moving body; the
    /// hinges at both ends are anchored again at their current points. ODE
    /// measures a hinge's angle from the posture where its anchor was last
    /// set, so the angles' offsets are carried over: the joint state reads
    /// the same before and after.
    fn change_mass_properties(&mut self, arm: &Arm) -> Result<(), EngineError> {
        super::check_same_kinematics(self.arm.lengths(), arm)?;
        check_arm(arm)?;
        let n = self.hinges.len();
        let mut angles = vec![0.0; n];
        self.angles(&mut angles);
        let mut reanchored = vec![false; n];
        for i in 0..n {
            let (f_old, f_new) = (self.arm.com_fractions()[i], arm.com_fractions()[i]);
            let unchanged = f_old == f_new
                && self.arm.masses()[i] == arm.masses()[i]
                && self.arm.inertias()[i] == arm.inertias()[i];
            if unchanged {
                continue;
            }
            let ends: Vec<usize> = (i..n.min(i + 2)).collect();
            let anchors: Vec<[f64; 3]> = ends.iter().map(|&j| self.hinges[j].anchor()).collect();
            let body = self.bodies[i];
            let (p, r, v, w) = (
                body.position(),
                body.rotation(),
                body.linear_velocity(),
                body.angular_velocity(),
            );
            let d = self.directions[i];
            let shift = (f_new - f_old) * arm.lengths()[i];
            let delta: [f64; 3] =
                std::array::from_fn(|k| shift * (r[k][0] * d[0] + r[k][1] * d[1]));
            body.set_position([p[0] + delta[0], p[1] + delta[1], p[2] + delta[2]])?;
            // v + w x delta: the velocity of the new centre on the old body.
            body.set_linear_velocity([
                v[0] + w[1] * delta[2] - w[2] * delta[1],
                v[1] + w[2] * delta[0] - w[0] * delta[2],
                v[2] + w[0] * delta[1] - w[1] * delta[0],
            ])?;
            let inertia = arm.inertias()[i];
            body.set_mass(&Mass::diagonal(arm.masses()[i], [inertia; 3])?);
            for (&j, a) in ends.iter().zip(&anchors) {
                self.hinges[j].set_anchor(*a)?;
                reanchored[j] = true;
            }
        }
        for j in (0..n).filter(|&j| reanchored[j]) {
            let raw = self.hinges[j].angle();
            self.theta0[j] = angles[j] - raw;
            self.turns[j] = 0.0;
            self.last_raw[j] = raw;
        }
        self.arm = arm.clone();
        Ok(())
    }

    fn step(&mut self, tau: &[f64], dt: f64) -> Result<(), EngineError> {
        for (r, h) in self.rate_before.iter_mut().zip(&self.hinges) {
            *r = h.angle_rate();
        }
        for (h, t) in self.hinges.iter().zip(tau) {
            h.add_torque(*t)?;
        }
        match self.stepper {
            Stepper::Step => self.world.step(dt)?,
            Stepper::Quick => self.world.quick_step(dt)?,
        }
        // ODE wraps the hinge angle into [-pi, pi]. The true change over the
        // step is close to rate * dt (exact to O(dt^2)); the wrapped change
        // differs from it by whole turns, which are counted. This holds at
        // any rate, not only below pi per step.
        for i in 0..self.hinges.len() {
            let raw = self.hinges[i].angle();
            let wrapped = raw - self.last_raw[i];
            let predicted = 0.5 * (self.rate_before[i] + self.hinges[i].angle_rate()) * dt;
            self.turns[i] += ((predicted - wrapped) / std::f64::consts::TAU).round();
            self.last_raw[i] = raw;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::ArmConfig;

    /// Found by tests/no_abort.rs: each value in range, but ODE aborted the
    /// process at the first step (mass * lever^2 / inertia = 2.5e18).
    #[test]
    fn rejects_a_segment_ode_cannot_solve() {
        let mut c = ArmConfig::paper();
        c.mass_scale = 1.0;
        c.segments[0].mass = 1e6;
        c.segments[0].inertia = 1e-9;
        c.segments[0].length = 100.0;
        let e = check_arm(&Arm::new(c).unwrap()).unwrap_err();
        assert_eq!(e.field, "arm.segments");
        assert!(e.allowed.contains("<= 1e9"), "{e}");
        // Each segment fine on its own, but 1e-9 kg m^2 beside 1e3 kg m^2.
        let mut c = ArmConfig::paper();
        c.segments[0].inertia = 1e-9;
        c.segments[1].inertia = 1e3;
        let arm = Arm::new(c).unwrap();
        assert_eq!(check_arm(&arm).unwrap_err().field, "arm.segments");
        let world = World::new().unwrap();
        assert!(matches!(
            OdeArm::new(&world, &arm, &OdeSettings::default()),
            Err(EngineError::Arm(_))
        ));
        // A scaled mass below ODE's range.
        let mut c = ArmConfig::paper();
        c.mass_scale = 1e-12;
        let e = check_arm(&Arm::new(c).unwrap()).unwrap_err();
        assert_eq!(e.field, "arm.segments[0].mass * arm.mass_scale");
        check_arm(&Arm::new(ArmConfig::paper()).unwrap()).unwrap();
    }
}
