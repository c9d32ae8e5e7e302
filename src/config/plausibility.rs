//! `[plausibility]`: what `reach assess` accepts as a human arm's motion.
//! The section is optional and left out of printed configurations while it
//! holds the defaults, so adding it changed no existing configuration's
//! text or run id.

use serde::{Deserialize, Serialize};

use crate::sim::param::{check_range, ParameterError};

/// The ranges a plausible arm stays within.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlausibilityConfig {
    /// Each joint's allowed angle range `[lo, hi]` (degrees, docs/model.md's
    /// convention: theta1 from the downward vertical, flexion forward
    /// positive; theta2 and theta3 relative to the parent segment). The
    /// defaults are the usual human ranges: shoulder flexion and extension
    /// -60..180, elbow 0..150, wrist -80..80.
    pub range_of_motion_deg: Vec<[f64; 2]>,
    /// The largest last-cycle RMS tracking error either controller may have,
    /// as a fraction of the target's peak-to-peak excursion (0.25 of the
    /// paper's 0.4 m is 0.1 m).
    pub max_rms_error_fraction: f64,
}

impl Default for PlausibilityConfig {
    fn default() -> Self {
        PlausibilityConfig {
            range_of_motion_deg: vec![[-60.0, 180.0], [0.0, 150.0], [-80.0, 80.0]],
            max_rms_error_fraction: 0.25,
        }
    }
}

impl PlausibilityConfig {
    /// Whether this is the default (then it is not printed).
    pub fn is_default(&self) -> bool {
        *self == PlausibilityConfig::default()
    }

    /// The ranges (degrees) for an arm of `joints` joints: `None` when the
    /// configured ranges are for another joint count.
    pub fn ranges_for(&self, joints: usize) -> Option<&[[f64; 2]]> {
        (self.range_of_motion_deg.len() == joints).then_some(&self.range_of_motion_deg[..])
    }

    /// Checks the ranges against an arm of `joints` joints. The default
    /// ranges are a human arm's three joints; an arm of another joint count
    /// with the default ranges passes, and its range of motion is not judged
    /// ([`PlausibilityConfig::ranges_for`]).
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the first key out of range.
    pub fn validate(&self, joints: usize) -> Result<(), ParameterError> {
        let r = &self.range_of_motion_deg;
        if r.len() != joints && !self.is_default() {
            return Err(ParameterError::new(
                "plausibility.range_of_motion_deg",
                format!("{} ranges", r.len()),
                format!("exactly one [lo, hi] per joint ({joints})"),
            ));
        }
        for (i, [lo, hi]) in r.iter().enumerate().take(joints) {
            let key = format!("plausibility.range_of_motion_deg[{i}]");
            check_range(&key, *lo, -360.0, 360.0, false)?;
            check_range(&key, *hi, -360.0, 360.0, false)?;
            if lo >= hi {
                return Err(ParameterError::new(
                    key,
                    format!(
                        "[{}, {}]",
                        crate::sim::param::float(*lo),
                        crate::sim::param::float(*hi)
                    ),
                    "must be [lo, hi] with lo < hi (degrees)",
                ));
            }
        }
        check_range(
            "plausibility.max_rms_error_fraction",
            self.max_rms_error_fraction,
            0.0,
            10.0,
            true,
        )
    }
}
