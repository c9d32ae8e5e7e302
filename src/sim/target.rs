//! Targets the fingertip is asked to follow.

use serde::{Deserialize, Serialize};

use super::param::{check_range, ParameterError};

/// A task: where the fingertip should be at time t.
pub trait Target {
    /// Target position (m) at time `t` (s).
    fn position(&self, t: f64) -> [f64; 2];
    /// The task's cycle length (s), over which per-cycle metrics are taken;
    /// `None` for a task that is not periodic.
    fn period(&self) -> Option<f64>;
}

/// The paper's task: r(t) = (cx, cy - amplitude sin(2 pi f t)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerticalSine {
    /// Centre of the motion (m).
    pub center: [f64; 2],
    /// Vertical amplitude (m).
    pub amplitude: f64,
    /// Frequency (Hz).
    pub frequency: f64,
}

impl VerticalSine {
    /// The paper's target: centre (0.3, -0.3) m, amplitude 0.2 m, 0.5 Hz.
    pub fn paper() -> VerticalSine {
        VerticalSine {
            center: [0.3, -0.3],
            amplitude: 0.2,
            frequency: 0.5,
        }
    }

    /// Checks every value (finite; frequency > 0; amplitude >= 0).
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the `target.*` key out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        check_range("target.center[0]", self.center[0], -1e3, 1e3, false)?;
        check_range("target.center[1]", self.center[1], -1e3, 1e3, false)?;
        check_range("target.amplitude", self.amplitude, 0.0, 1e3, false)?;
        check_range("target.frequency", self.frequency, 0.0, 1e3, true)?;
        Ok(())
    }
}

impl Target for VerticalSine {
    fn position(&self, t: f64) -> [f64; 2] {
        let s = (2.0 * std::f64::consts::PI * self.frequency * t).sin();
        [self.center[0], self.center[1] - self.amplitude * s]
    }

    fn period(&self) -> Option<f64> {
        Some(1.0 / self.frequency)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_target_values() {
        let t = VerticalSine::paper();
        assert_eq!(t.position(0.0), [0.3, -0.3]);
        approx::assert_abs_diff_eq!(t.position(0.5)[1], -0.5, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(t.position(1.5)[1], -0.1, epsilon = 1e-12);
        assert_eq!(t.period(), Some(2.0));
    }

    #[test]
    fn rejects_zero_frequency() {
        let mut t = VerticalSine::paper();
        t.frequency = 0.0;
        assert_eq!(t.validate().unwrap_err().field, "target.frequency");
    }
}
