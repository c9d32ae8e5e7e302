//! Warnings for configurations far outside the scale of a human arm: a
//! valid configuration may still describe a task the arm cannot do (a
//! target beyond its reach) or an arm no person has (a segment metres
//! long). Such a run is not refused, since a study may explore it on
//! purpose; every command that loads one configuration from its
//! `--config`/`--preset`/`--set` (run, replicate, assess, xval, calibrate,
//! fidelity, config, model, animate) prints these warnings before it runs
//! (docs/cli.md, "Bad input"); sweeps and `reach extended`, which build many,
//! do not.

use super::Config;

/// The longest segment (m) we take for a human arm's; the paper's longest
/// is 0.31 m.
pub const HUMAN_SEGMENT_MAX_M: f64 = 1.0;

impl Config {
    /// What is far outside a human arm's scale in this configuration, each
    /// naming its key: a segment longer than [`HUMAN_SEGMENT_MAX_M`], and a
    /// target whose path leaves the arm's reach from the shoulder (the
    /// origin). Empty for the presets.
    pub fn scale_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, s) in self.arm.segments.iter().enumerate() {
            if s.length > HUMAN_SEGMENT_MAX_M {
                out.push(format!(
                    "arm.segments[{i}].length = {} m is far beyond a human arm's segments \
                     (at most {HUMAN_SEGMENT_MAX_M} m here; the paper's are 0.10-0.31 m)",
                    s.length
                ));
            }
        }
        let reach: f64 = self.arm.segments.iter().map(|s| s.length).sum();
        let t = &self.target;
        let farthest = [t.center[1] - t.amplitude, t.center[1] + t.amplitude]
            .iter()
            .map(|y| t.center[0].hypot(*y))
            .fold(0.0, f64::max);
        if farthest > reach {
            out.push(format!(
                "the target's path (target.center, target.amplitude) comes {farthest:.3} m from \
                 the shoulder, beyond the arm's reach of {reach:.3} m: the fingertip cannot \
                 follow it"
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_presets_are_at_a_human_scale_and_far_cases_are_named() {
        for name in super::super::PRESETS {
            assert!(
                Config::preset(name).unwrap().scale_warnings().is_empty(),
                "{name}"
            );
        }
        let mut c = Config::paper();
        c.arm.segments[0].length = 31.0;
        let w = c.scale_warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("arm.segments[0].length = 31 m"), "{w:?}");
        let mut c = Config::paper();
        c.target.amplitude = 20.0;
        let w = c.scale_warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("beyond the arm's reach of 0.680 m"), "{w:?}");
    }
}
