//! `[load]` and `[lesion]`: what happens to a run part-way through. A point
//! mass taken in the hand ([`LoadConfig`]) and a lesion of the learned
//! integral ([`LesionConfig`]). Both sections are optional and left out of
//! printed configurations while they hold their defaults (no load, no
//! lesion), so adding them changed no existing configuration's text or run
//! id.

use serde::{Deserialize, Serialize};

use crate::sim::control::Lesion;
use crate::sim::model::Arm;
use crate::sim::param::{check_range, float, ParameterError};

/// A point mass fixed at the fingertip from time `at` on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadConfig {
    /// The load's mass (kg); 0 is no load. The experiment uses 0.5.
    pub mass: f64,
    /// When the load is taken (s from the start), a whole number of control
    /// periods, before `sim.duration`.
    pub at: f64,
}

impl Default for LoadConfig {
    fn default() -> Self {
        LoadConfig { mass: 0.0, at: 0.0 }
    }
}

impl LoadConfig {
    /// Whether this is the default (then it is not printed).
    pub fn is_default(&self) -> bool {
        *self == LoadConfig::default()
    }

    /// Whether a load is taken at all.
    pub fn is_active(&self) -> bool {
        self.mass > 0.0
    }

    /// Checks the values against a run of `duration` s at `control_period`.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming `load.mass` (0 ..= 100 kg) or `load.at`.
    pub fn validate(&self, duration: f64, control_period: f64) -> Result<(), ParameterError> {
        check_range("load.mass", self.mass, 0.0, 100.0, false)?;
        check_time("load.at", self.at, duration, control_period)
    }
}

/// A lesion of tacit learning's integral at time `at`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LesionConfig {
    /// What the lesion does: `"none"`, `"hold"` (learning stops, what was
    /// learned is kept) or `"reset"` (what was learned is erased, learning
    /// goes on). PD has no integral: a lesion leaves it unchanged.
    pub kind: Lesion,
    /// When (s from the start), a whole number of control periods, before
    /// `sim.duration`.
    pub at: f64,
}

impl Default for LesionConfig {
    fn default() -> Self {
        LesionConfig {
            kind: Lesion::None,
            at: 0.0,
        }
    }
}

impl LesionConfig {
    /// Whether this is the default (then it is not printed).
    pub fn is_default(&self) -> bool {
        *self == LesionConfig::default()
    }

    /// Checks the time against a run of `duration` s at `control_period`.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming `lesion.at`.
    pub fn validate(&self, duration: f64, control_period: f64) -> Result<(), ParameterError> {
        check_time("lesion.at", self.at, duration, control_period)
    }
}

impl super::Config {
    /// The arm from time `t` (s) on: with the load in the hand once it has
    /// been taken.
    ///
    /// # Errors
    ///
    /// As [`Arm::new`] and [`Arm::with_tip_load`].
    pub fn arm_at(&self, t: f64) -> Result<Arm, ParameterError> {
        let arm = self.arm()?;
        if self.load.is_active() && t >= self.load.at {
            arm.with_tip_load(self.load.mass)
        } else {
            Ok(arm)
        }
    }
}

/// The control step at which an event at `at` s happens.
pub fn step_of(at: f64, control_period: f64) -> usize {
    (at / control_period).round() as usize
}

fn check_time(
    key: &str,
    at: f64,
    duration: f64,
    control_period: f64,
) -> Result<(), ParameterError> {
    check_range(key, at, 0.0, duration, false)?;
    if at >= duration {
        // The last control step starts one period before the end.
        return Err(ParameterError::new(
            key,
            float(at),
            format!(
                "must be before the end of the run (sim.duration = {} s)",
                float(duration)
            ),
        ));
    }
    let steps = at / control_period;
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
        return Err(ParameterError::new(
            key,
            float(at),
            format!(
                "must be a whole number of control periods (sim.control_period = {} s)",
                float(control_period)
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_checked_naming_the_key() {
        let ok = LoadConfig {
            mass: 0.5,
            at: 60.0,
        };
        ok.validate(120.0, 0.001).unwrap();
        let e = LoadConfig {
            mass: -0.5,
            ..ok.clone()
        }
        .validate(120.0, 0.001)
        .unwrap_err();
        assert_eq!(e.field, "load.mass");
        let e = LoadConfig {
            at: 130.0,
            ..ok.clone()
        }
        .validate(120.0, 0.001)
        .unwrap_err();
        assert_eq!(e.field, "load.at");
        let e = LoadConfig { at: 60.0005, ..ok }
            .validate(120.0, 0.001)
            .unwrap_err();
        assert!(e.to_string().contains("whole number"), "{e}");
        let lesion = LesionConfig {
            kind: Lesion::Hold,
            at: f64::NAN,
        };
        assert_eq!(
            lesion.validate(120.0, 0.001).unwrap_err().field,
            "lesion.at"
        );
        assert_eq!(step_of(60.0, 0.001), 60_000);
    }
}
