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

/// A periodic task started part-way through its cycle: at time t the
/// position of `inner` at t + `shift_s`. A shift of 0 gives `inner`'s bits
/// exactly (its position is then not recomputed at a shifted time). The
/// step-by-step simulations of the Python module start their episodes at a
/// drawn phase of the target this way; `reach`'s runs, whose measures are
/// taken from the paper's phase, do not use it.
#[derive(Debug, Clone, PartialEq)]
pub struct Shifted<T> {
    /// The task.
    pub inner: T,
    /// How far into its motion the task starts (s).
    pub shift_s: f64,
}

impl<T: Target> Shifted<T> {
    /// `inner` started at `phase_deg` degrees of its cycle (0 to 360), or
    /// unshifted when it is not periodic.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming `target_phase_deg` when it is not in
    /// [0, 360].
    pub fn at_phase(inner: T, phase_deg: f64) -> Result<Shifted<T>, ParameterError> {
        check_range("target_phase_deg", phase_deg, 0.0, 360.0, false)?;
        let shift_s = match inner.period() {
            Some(p) if phase_deg != 0.0 => phase_deg / 360.0 * p,
            _ => 0.0,
        };
        Ok(Shifted { inner, shift_s })
    }
}

impl<T: Target> Target for Shifted<T> {
    fn position(&self, t: f64) -> [f64; 2] {
        if self.shift_s == 0.0 {
            self.inner.position(t)
        } else {
            self.inner.position(t + self.shift_s)
        }
    }

    fn period(&self) -> Option<f64> {
        self.inner.period()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shifted_target_starts_part_way_through_its_cycle() {
        let paper = VerticalSine::paper();
        let none = Shifted::at_phase(paper.clone(), 0.0).unwrap();
        let quarter = Shifted::at_phase(paper.clone(), 90.0).unwrap();
        for t in [0.0, 0.123, 1.7, 59.999] {
            assert_eq!(none.position(t), paper.position(t));
            assert_eq!(quarter.position(t), paper.position(t + 0.5));
        }
        // A quarter of the 2-s cycle: the lowest point of the motion at t = 0.
        approx::assert_abs_diff_eq!(quarter.position(0.0)[1], -0.5, epsilon = 1e-12);
        assert_eq!(quarter.period(), Some(2.0));
        for bad in [-1.0, 360.5, f64::NAN] {
            let e = Shifted::at_phase(paper.clone(), bad).unwrap_err();
            assert_eq!(e.field, "target_phase_deg");
        }
    }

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
