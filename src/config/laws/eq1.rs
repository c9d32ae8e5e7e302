//! What PD and tacit learning share, both being the paper's eq. (1): the
//! checks of the feedback gains and the axes a search moves them along.

use crate::config::Config;
use crate::sim::param::{check_range, ParameterError};

use super::law::GainAxis;

/// Checks eq. (1)'s feedback gains: k, and A and B one value per joint, each
/// finite and in 0 ..= 1e9; the neutral posture empty (the initial posture)
/// or one angle per joint in -360 ..= 360 deg.
pub(super) fn check_feedback_gains(config: &Config) -> Result<(), ParameterError> {
    let c = &config.controller;
    check_range("controller.k", c.k, 0.0, 1e9, false)?;
    check_per_joint(config, "a", &c.a)?;
    check_per_joint(config, "b", &c.b)?;
    let n = config.arm.segments.len();
    if !c.neutral_deg.is_empty() && c.neutral_deg.len() != n {
        return Err(ParameterError::new(
            "controller.neutral_deg",
            format!("{} values", c.neutral_deg.len()),
            format!("empty (the initial posture) or exactly one per joint ({n})"),
        ));
    }
    for (i, x) in c.neutral_deg.iter().enumerate() {
        check_range(
            &format!("controller.neutral_deg[{i}]"),
            *x,
            -360.0,
            360.0,
            false,
        )?;
    }
    Ok(())
}

/// Checks `controller.{name}`: one value per joint, each finite and in
/// 0 ..= 1e9.
pub(super) fn check_per_joint(
    config: &Config,
    name: &str,
    v: &[f64],
) -> Result<(), ParameterError> {
    let n = config.arm.segments.len();
    if v.len() != n {
        return Err(ParameterError::new(
            format!("controller.{name}"),
            format!("{} values", v.len()),
            format!("exactly one per joint ({n})"),
        ));
    }
    for (i, x) in v.iter().enumerate() {
        check_range(&format!("controller.{name}[{i}]"), *x, 0.0, 1e9, false)?;
    }
    Ok(())
}

/// The attractive-field stiffness k (N/m), searched in 5 ..= 5000.
pub(super) const K: GainAxis = GainAxis {
    key: "controller.k",
    per_joint: false,
    lo: 5.0,
    hi: 5000.0,
    values: |c| std::slice::from_ref(&c.controller.k),
    values_mut: |c| std::slice::from_mut(&mut c.controller.k),
};

/// The joint stiffness A toward the neutral posture (N m/rad), searched in
/// 0.001 ..= 50.
pub(super) const A: GainAxis = GainAxis {
    key: "controller.a",
    per_joint: true,
    lo: 0.001,
    hi: 50.0,
    values: |c| &c.controller.a,
    values_mut: |c| &mut c.controller.a,
};

/// The joint damping B (N m s/rad), searched in 0.005 ..= 50.
pub(super) const B: GainAxis = GainAxis {
    key: "controller.b",
    per_joint: true,
    lo: 0.005,
    hi: 50.0,
    values: |c| &c.controller.b,
    values_mut: |c| &mut c.controller.b,
};

/// The integral gains C (1/s), searched in 0.001 ..= 30.
pub(super) const C: GainAxis = GainAxis {
    key: "controller.c",
    per_joint: true,
    lo: 0.001,
    hi: 30.0,
    values: |c| &c.controller.c,
    values_mut: |c| &mut c.controller.c,
};
