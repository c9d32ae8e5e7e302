//! The arm as a physical model, independent of any engine: segments with
//! length (m), mass (kg), moment of inertia about z through the centre of mass
//! (kg m^2) and centre-of-mass position, scale factors, and the initial posture.
//!
//! Frames and angles (SPEC.md section 2): origin at the shoulder, x forward,
//! y up, every hinge axis +z. theta1 is the upper arm's angle from the downward
//! vertical, counter-clockwise positive; theta2, theta3 are relative to the
//! parent segment. Segment i points along (sin phi_i, -cos phi_i) with
//! phi_i = theta1 + ... + theta_i.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A value of the model outside its allowed range, named by its configuration key.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value}: {allowed}")]
pub struct ModelError {
    /// The configuration key, such as `arm.segments[1].mass`.
    pub field: String,
    /// The offending value, as written.
    pub value: String,
    /// The allowed range.
    pub allowed: String,
}

impl ModelError {
    pub fn new(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        ModelError {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Checks `x` finite and in `lo ..= hi` (or `lo < x` when `open_low`).
pub(crate) fn check_range(
    field: &str,
    x: f64,
    lo: f64,
    hi: f64,
    open_low: bool,
) -> Result<(), ModelError> {
    let ok = x.is_finite() && (if open_low { x > lo } else { x >= lo }) && x <= hi;
    if ok {
        Ok(())
    } else {
        let low = if open_low { "<" } else { "<=" };
        // Debug formatting keeps tiny and huge values short (1e-310, not
        // three hundred zeros).
        Err(ModelError::new(
            field,
            format!("{x:?}"),
            format!("must be finite and {lo:e} {low} value <= {hi:e}"),
        ))
    }
}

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
    pub fn new(config: ArmConfig) -> Result<Arm, ModelError> {
        let n = config.segments.len();
        if n == 0 || n > MAX_SEGMENTS {
            return Err(ModelError::new(
                "arm.segments",
                format!("{n} segments"),
                format!("between 1 and {MAX_SEGMENTS} segments"),
            ));
        }
        check_range("arm.mass_scale", config.mass_scale, 0.0, 1e3, true)?;
        check_range("arm.inertia_scale", config.inertia_scale, 0.0, 1e3, true)?;
        if config.initial_angles_deg.len() != n {
            return Err(ModelError::new(
                "arm.initial_angles_deg",
                format!("{} values", config.initial_angles_deg.len()),
                format!("exactly one per segment ({n})"),
            ));
        }
        for (i, s) in config.segments.iter().enumerate() {
            let f = |name: &str| format!("arm.segments[{i}].{name}");
            check_range(&f("length"), s.length, 0.0, 100.0, true)?;
            check_range(&f("mass"), s.mass, 0.0, 1e6, true)?;
            check_range(&f("inertia"), s.inertia, 0.0, 1e6, true)?;
            check_range(&f("com_fraction"), s.com_fraction, 0.0, 1.0, false)?;
            // The scaled values are what reaches an engine: they must stay in
            // the range the ODE wrapper accepts.
            let m = s.mass * config.mass_scale;
            check_range(
                &format!("arm.segments[{i}].mass * arm.mass_scale"),
                m,
                1e-9,
                1e9,
                false,
            )?;
            let inertia = s.inertia * config.inertia_scale;
            check_range(
                &format!("arm.segments[{i}].inertia * arm.inertia_scale"),
                inertia,
                1e-12,
                1e9,
                false,
            )?;
        }
        // The spread of the segments' mobilities, as the ODE wrapper checks it
        // at every step (crate::ode::MAX_MOBILITY_RATIO; the engine gives every
        // segment the inertia [I, I, I]): refused here as bad input rather
        // than at the first step.
        let mut t_max = 0.0_f64; // max 1/m + lever^2 / I over the segments
        let (mut m_max, mut i_max, mut i_min) = (0.0_f64, 0.0_f64, f64::INFINITY);
        for (i, s) in config.segments.iter().enumerate() {
            let m = s.mass * config.mass_scale;
            let inertia = s.inertia * config.inertia_scale;
            let proximal = s.com_fraction * s.length;
            let distal = if i + 1 < n {
                (1.0 - s.com_fraction) * s.length
            } else {
                0.0
            };
            let lever = proximal.max(distal);
            t_max = t_max.max(1.0 / m + lever * lever / inertia);
            m_max = m_max.max(m);
            i_max = i_max.max(inertia);
            i_min = i_min.min(inertia);
        }
        let limit = crate::ode::MAX_MOBILITY_RATIO;
        let spreads = [
            ("max(1/mass + lever^2/inertia) * max(mass)", t_max * m_max),
            ("3 max(inertia) / min(inertia)", 3.0 * i_max / i_min),
        ];
        for (what, spread) in spreads {
            if spread.is_nan() || spread > limit {
                return Err(ModelError::new(
                    "arm.segments",
                    format!("{what} = {spread:e} (masses and inertias scaled, lever = distance from a centre of mass to a joint)"),
                    format!(
                        "must be <= {limit:e}: ODE cannot solve the joints of segments so light, \
                         so small in inertia for their length, or so unlike each other"
                    ),
                ));
            }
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

    /// Found by tests/no_abort.rs: each value in range, but ODE aborted the
    /// process at the first step (mass * lever^2 / inertia = 2.5e18).
    #[test]
    fn rejects_a_segment_ode_cannot_solve() {
        let mut c = ArmConfig::paper();
        c.mass_scale = 1.0;
        c.segments[0].mass = 1e6;
        c.segments[0].inertia = 1e-9;
        c.segments[0].length = 100.0;
        let e = Arm::new(c).unwrap_err();
        assert_eq!(e.field, "arm.segments");
        assert!(e.allowed.contains("<= 1e9"), "{e}");
        // Each segment fine on its own, but 1e-9 kg m^2 beside 1e3 kg m^2.
        let mut c = ArmConfig::paper();
        c.segments[0].inertia = 1e-9;
        c.segments[1].inertia = 1e3;
        assert_eq!(Arm::new(c).unwrap_err().field, "arm.segments");
    }
}
