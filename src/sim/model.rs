//! The arm as a physical model, independent of any engine: segments with
//! length (m), mass (kg), moment of inertia about z through the centre of mass
//! (kg m^2) and centre-of-mass position, scale factors, and the initial posture.
//!
//! Frames and angles (docs/model.md section 2): origin at the shoulder, x forward,
//! y up, every hinge axis +z. theta1 is the upper arm's angle from the downward
//! vertical, counter-clockwise positive; theta2, theta3 are relative to the
//! parent segment. Segment i points along (sin phi_i, -cos phi_i) with
//! phi_i = theta1 + ... + theta_i.

use serde::{Deserialize, Serialize};

use super::param::{check_range, ParameterError};

/// One rigid segment of the arm, as configured (before scaling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Name, for messages and output.
    pub name: String,
    /// Length from the proximal to the distal joint (m).
    pub length: f64,
    /// Mass before `mass_scale` (kg).
    pub mass: f64,
    /// Moment of inertia about z through the centre of mass, before `inertia_scale` (kg m^2).
    pub inertia: f64,
    /// Centre of mass as a fraction of the length from the proximal joint, in [0, 1].
    pub com_fraction: f64,
}

/// The arm's parameters as configured; [`Arm::new`] checks them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Segments from the shoulder outwards.
    pub segments: Vec<Segment>,
    /// Factor applied to every mass (the paper uses 0.3).
    pub mass_scale: f64,
    /// Factor applied to every inertia (1 in our reading of the paper).
    pub inertia_scale: f64,
    /// Initial joint angles (degrees), one per segment.
    pub initial_angles_deg: Vec<f64>,
}

impl ArmConfig {
    /// The paper's arm: l = 0.31, 0.27, 0.10 m; I = 0.0141, 0.0120, 0.001 kg m^2;
    /// m = 1.93, 1.32, 0.35 kg scaled by 0.3; centres of mass at mid-segment;
    /// initial posture (0, 90, 0) degrees.
    pub fn paper() -> ArmConfig {
        let seg = |name: &str, length, mass, inertia| Segment {
            name: name.to_string(),
            length,
            mass,
            inertia,
            com_fraction: 0.5,
        };
        ArmConfig {
            segments: vec![
                seg("upper_arm", 0.31, 1.93, 0.0141),
                seg("forearm", 0.27, 1.32, 0.0120),
                seg("hand", 0.10, 0.35, 0.001),
            ],
            mass_scale: 0.3,
            inertia_scale: 1.0,
            initial_angles_deg: vec![0.0, 90.0, 0.0],
        }
    }
}

/// Largest number of segments an arm may have.
pub const MAX_SEGMENTS: usize = 16;

/// A checked arm: every length, mass, inertia and scale finite and positive,
/// centres of mass within their segments, one initial angle per segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    config: ArmConfig,
    lengths: Vec<f64>,
    masses: Vec<f64>,
    inertias: Vec<f64>,
    com: Vec<f64>,
    theta0: Vec<f64>,
}

impl Arm {
    /// Checks `config` and derives the effective (scaled) values.
    ///
    /// ```
    /// use tacit_reach::sim::model::{Arm, ArmConfig};
    ///
    /// let arm = Arm::new(ArmConfig::paper())?;
    /// assert_eq!(arm.len(), 3);
    /// // 30 % of the upper arm's 1.93 kg.
    /// assert!((arm.masses()[0] - 0.579).abs() < 1e-12);
    /// # Ok::<(), tacit_reach::sim::ParameterError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the first key out of range: no segment or
    /// more than [`MAX_SEGMENTS`]; a length, mass, inertia or scale not finite
    /// and positive; a centre of mass outside its segment; not one initial
    /// angle in -180 ..= 180 degrees per segment. What a particular engine
    /// cannot simulate is checked by that engine
    /// ([`crate::sim::engine::ode_arm::check_arm`]).
    pub fn new(config: ArmConfig) -> Result<Arm, ParameterError> {
        let n = config.segments.len();
        if n == 0 || n > MAX_SEGMENTS {
            return Err(ParameterError::new(
                "arm.segments",
                format!("{n} segments"),
                format!("between 1 and {MAX_SEGMENTS} segments"),
            ));
        }
        check_range("arm.mass_scale", config.mass_scale, 0.0, 1e3, true)?;
        check_range("arm.inertia_scale", config.inertia_scale, 0.0, 1e3, true)?;
        if config.initial_angles_deg.len() != n {
            return Err(ParameterError::new(
                "arm.initial_angles_deg",
                format!("{} values", config.initial_angles_deg.len()),
                format!("exactly one per segment ({n})"),
            ));
        }
        for (i, s) in config.segments.iter().enumerate() {
            let f = |name: &str| format!("arm.segments[{i}].{name}");
            crate::sim::param::check_name(&f("name"), &s.name)?;
            check_range(&f("length"), s.length, 0.0, 100.0, true)?;
            check_range(&f("mass"), s.mass, 0.0, 1e6, true)?;
            check_range(&f("inertia"), s.inertia, 0.0, 1e6, true)?;
            check_range(&f("com_fraction"), s.com_fraction, 0.0, 1.0, false)?;
        }
        for (i, a) in config.initial_angles_deg.iter().enumerate() {
            check_range(
                &format!("arm.initial_angles_deg[{i}]"),
                *a,
                -180.0,
                180.0,
                false,
            )?;
        }
        let lengths = config.segments.iter().map(|s| s.length).collect();
        let masses = config
            .segments
            .iter()
            .map(|s| s.mass * config.mass_scale)
            .collect();
        let inertias = config
            .segments
            .iter()
            .map(|s| s.inertia * config.inertia_scale)
            .collect();
        let com = config.segments.iter().map(|s| s.com_fraction).collect();
        let theta0 = config
            .initial_angles_deg
            .iter()
            .map(|d| d.to_radians())
            .collect();
        Ok(Arm {
            config,
            lengths,
            masses,
            inertias,
            com,
            theta0,
        })
    }

    /// The configuration this arm was built from.
    pub fn config(&self) -> &ArmConfig {
        &self.config
    }
    /// Number of segments (and joints).
    pub fn len(&self) -> usize {
        self.lengths.len()
    }
    /// Always false: an arm has at least one segment.
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Segment lengths (m).
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }
    /// Scaled masses (kg).
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }
    /// Scaled inertias about z through the centre of mass (kg m^2).
    pub fn inertias(&self) -> &[f64] {
        &self.inertias
    }
    /// Centre-of-mass fractions along each segment.
    pub fn com_fractions(&self) -> &[f64] {
        &self.com
    }
    /// Initial joint angles (rad).
    pub fn initial_angles(&self) -> &[f64] {
        &self.theta0
    }

    /// The arm with a point mass of `mass` kg fixed at the fingertip (the
    /// distal end of the last segment): the last segment becomes the
    /// combined rigid body, with the summed mass, the centre of mass of the
    /// two (still on the segment's axis) and the inertia about it by the
    /// parallel-axis theorem, I' = I + m d^2 + m_load d_load^2, d and d_load
    /// the distances of the segment's and the load's mass from the new
    /// centre. Lengths, the initial posture and every other segment are
    /// unchanged. The configuration is rewritten in unscaled terms, so that
    /// the scales still apply as configured.
    ///
    /// ```
    /// use tacit_reach::sim::model::{Arm, ArmConfig};
    ///
    /// let arm = Arm::new(ArmConfig::paper())?;
    /// let loaded = arm.with_tip_load(0.5)?;
    /// // The hand's 0.105 kg and the load's 0.5 kg, its centre of mass
    /// // moved toward the fingertip.
    /// assert!((loaded.masses()[2] - 0.605).abs() < 1e-12);
    /// assert!(loaded.com_fractions()[2] > arm.com_fractions()[2]);
    /// # Ok::<(), tacit_reach::sim::ParameterError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] for `load.mass` not finite and positive, or a
    /// combined segment out of range.
    pub fn with_tip_load(&self, mass: f64) -> Result<Arm, ParameterError> {
        check_range("load.mass", mass, 0.0, 1e6, true)?;
        let last = self.len() - 1;
        let (m, l, f, inertia) = (
            self.masses[last],
            self.lengths[last],
            self.com[last],
            self.inertias[last],
        );
        let total = m + mass;
        // Centre of the combined body, as a fraction of the length.
        let f_new = (m * f + mass) / total;
        let (d_seg, d_load) = ((f_new - f) * l, (1.0 - f_new) * l);
        let i_new = inertia + m * d_seg * d_seg + mass * d_load * d_load;
        let mut config = self.config.clone();
        if total / config.mass_scale > 1e6 || i_new / config.inertia_scale > 1e6 {
            return Err(ParameterError::new(
                "load.mass",
                crate::sim::param::float(mass),
                "too heavy for the arm: the hand and the load, unscaled by arm.mass_scale, \
                 must stay within a segment's 1e6 kg (and 1e6 kg m^2)",
            ));
        }
        let seg = &mut config.segments[last];
        seg.mass = total / config.mass_scale;
        seg.inertia = i_new / config.inertia_scale;
        seg.com_fraction = f_new.min(1.0);
        Arm::new(config)
    }

    /// Joint positions and centres of mass (m) in a posture `theta` (rad).
    /// The arithmetic is written in the same order as the C reference
    /// (`csrc/hinge_chain.c`), so that ODE receives identical bits from both.
    pub fn geometry(&self, theta: &[f64]) -> Geometry {
        let mut g = Geometry {
            joints: Vec::with_capacity(self.len()),
            coms: Vec::with_capacity(self.len()),
            tip: [0.0; 2],
        };
        let (mut phi, mut px, mut py) = (0.0_f64, 0.0_f64, 0.0_f64);
        for i in 0..self.len() {
            phi += theta[i];
            let ux = phi.sin();
            let uy = -phi.cos();
            let d = self.com[i] * self.lengths[i];
            g.joints.push([px, py]);
            g.coms.push([px + d * ux, py + d * uy]);
            px += self.lengths[i] * ux;
            py += self.lengths[i] * uy;
        }
        g.tip = [px, py];
        g
    }
}

/// Positions (m) of an arm in one posture.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Joint i's position (joint 0 is the shoulder, at the origin).
    pub joints: Vec<[f64; 2]>,
    /// Segment i's centre of mass.
    pub coms: Vec<[f64; 2]>,
    /// The fingertip (distal end of the last segment).
    pub tip: [f64; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_arm_geometry() {
        let arm = Arm::new(ArmConfig::paper()).unwrap();
        assert_eq!(arm.len(), 3);
        approx::assert_abs_diff_eq!(arm.masses()[0], 0.579, epsilon = 1e-12);
        let g = arm.geometry(arm.initial_angles());
        // (0, 90 deg, 0): the upper arm hangs down, forearm and hand point forward.
        approx::assert_abs_diff_eq!(g.tip[0], 0.37, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(g.tip[1], -0.31, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(g.coms[0][1], -0.155, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(g.coms[1][0], 0.135, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_values_naming_the_field() {
        let mut c = ArmConfig::paper();
        c.segments[1].mass = -1.0;
        let e = Arm::new(c).unwrap_err();
        assert_eq!(e.field, "arm.segments[1].mass");

        let mut c = ArmConfig::paper();
        c.segments[0].length = f64::NAN;
        assert_eq!(Arm::new(c).unwrap_err().field, "arm.segments[0].length");

        let mut c = ArmConfig::paper();
        c.mass_scale = 0.0;
        assert_eq!(Arm::new(c).unwrap_err().field, "arm.mass_scale");

        let mut c = ArmConfig::paper();
        c.initial_angles_deg.pop();
        assert_eq!(Arm::new(c).unwrap_err().field, "arm.initial_angles_deg");

        let mut c = ArmConfig::paper();
        c.segments[2].com_fraction = 1.5;
        assert_eq!(
            Arm::new(c).unwrap_err().field,
            "arm.segments[2].com_fraction"
        );

        let mut c = ArmConfig::paper();
        c.segments[2].inertia = 0.0;
        assert_eq!(Arm::new(c).unwrap_err().field, "arm.segments[2].inertia");
    }

    /// The combined body of a tip load: its mass, centre and inertia about
    /// the shoulder's end of the hand are those of the two bodies summed.
    #[test]
    fn a_tip_load_combines_mass_centre_and_inertia() {
        let arm = Arm::new(ArmConfig::paper()).unwrap();
        let loaded = arm.with_tip_load(0.5).unwrap();
        let (m, l, f, i) = (arm.masses()[2], 0.10, 0.5, arm.inertias()[2]);
        let (m2, f2, i2) = (
            loaded.masses()[2],
            loaded.com_fractions()[2],
            loaded.inertias()[2],
        );
        approx::assert_relative_eq!(m2, m + 0.5, epsilon = 1e-12);
        // First moment about the wrist.
        approx::assert_relative_eq!(m2 * f2 * l, m * f * l + 0.5 * l, epsilon = 1e-12);
        // Second moment about the wrist: I + m (f l)^2 + m_load l^2.
        approx::assert_relative_eq!(
            i2 + m2 * (f2 * l).powi(2),
            i + m * (f * l).powi(2) + 0.5 * l * l,
            epsilon = 1e-12
        );
        assert_eq!(loaded.masses()[..2], arm.masses()[..2]);
        assert_eq!(loaded.lengths(), arm.lengths());
        assert_eq!(arm.with_tip_load(-1.0).unwrap_err().field, "load.mass");
        assert_eq!(arm.with_tip_load(f64::NAN).unwrap_err().field, "load.mass");
    }
}
