//! The space the searches explore: k, A, B and C (shared by the joints or
//! per joint), optionally the inertia scale and the control period, each
//! bounded in its logarithm; and the configuration at a point of it.

use serde::Serialize;

use super::CandidateConfig;
use crate::analysis::stats::mean;
use crate::batch::rng::round_sig;
use crate::config::Config;
use crate::sim::control::IntegralMode;

/// What the search varies besides the shared k, A, B and C.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Space {
    /// A, B and C per joint instead of one value for all joints.
    pub per_joint: bool,
    /// The inertia scale factor (arm.inertia_scale), in [0.1, 3].
    pub inertia: bool,
    /// The control period (sim.control_period), one of [`STEPS`].
    pub step: bool,
}

/// The control periods (s) the step-size search chooses from (each divides
/// the 2-s cycle into whole steps).
pub const STEPS: [f64; 5] = [0.00025, 0.0005, 0.001, 0.002, 0.004];

/// One searched parameter, bounded in its logarithm.
#[derive(Debug, Clone)]
pub(crate) struct Param {
    pub(crate) name: String,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

pub(crate) fn params(space: Space, joints: usize) -> Vec<Param> {
    let p = |name: String, lo: f64, hi: f64| Param {
        name,
        lo: lo.ln(),
        hi: hi.ln(),
    };
    // Bounds: k in N/m, A in N m/rad, B in N m s/rad, C in 1/s.
    let mut v = vec![p("controller.k".into(), 5.0, 5000.0)];
    for (g, lo, hi) in [("a", 0.001, 50.0), ("b", 0.005, 50.0), ("c", 0.001, 30.0)] {
        if space.per_joint {
            v.extend((0..joints).map(|i| p(format!("controller.{g}[{i}]"), lo, hi)));
        } else {
            v.push(p(format!("controller.{g}"), lo, hi));
        }
    }
    if space.inertia {
        v.push(p("arm.inertia_scale".into(), 0.1, 3.0));
    }
    if space.step {
        v.push(p(
            "sim.control_period".into(),
            STEPS[0],
            STEPS[STEPS.len() - 1],
        ));
    }
    v
}

/// The base configuration's own point (clamped to the bounds).
pub(crate) fn base_point(base: &Config, ps: &[Param]) -> Vec<f64> {
    ps.iter()
        .map(|p| {
            let c = &base.controller;
            let joint = |v: &[f64], name: &str| -> f64 {
                match name.split_once('[') {
                    Some((_, i)) => v[i.trim_end_matches(']').parse::<usize>().unwrap_or(0)],
                    None => mean(v),
                }
            };
            let x = match p.name.as_str() {
                "controller.k" => c.k,
                "arm.inertia_scale" => base.arm.inertia_scale,
                "sim.control_period" => base.sim.control_period,
                n if n.starts_with("controller.a") => joint(&c.a, n),
                n if n.starts_with("controller.b") => joint(&c.b, n),
                _ => joint(&c.c, &p.name),
            };
            x.max(1e-300).ln().clamp(p.lo, p.hi)
        })
        .collect()
}

/// The configuration at point `x` (logarithms): values rounded to 6
/// significant digits, the control period snapped to [`STEPS`].
pub(crate) fn config_at(base: &Config, ps: &[Param], x: &[f64], integral: IntegralMode) -> Config {
    let mut c = base.clone();
    c.controller.integral = integral;
    for (p, &xi) in ps.iter().zip(x) {
        let v = round_sig(xi.clamp(p.lo, p.hi).exp(), 6);
        let set = |vec: &mut Vec<f64>, name: &str| match name.split_once('[') {
            Some((_, i)) => {
                let i: usize = i.trim_end_matches(']').parse().expect("a joint index");
                vec[i] = v;
            }
            None => vec.iter_mut().for_each(|e| *e = v),
        };
        match p.name.as_str() {
            "controller.k" => c.controller.k = v,
            "arm.inertia_scale" => c.arm.inertia_scale = v,
            "sim.control_period" => {
                c.sim.control_period = *STEPS
                    .iter()
                    .min_by(|a, b| (a.ln() - xi).abs().total_cmp(&(b.ln() - xi).abs()))
                    .expect("STEPS is not empty");
            }
            n if n.starts_with("controller.a") => set(&mut c.controller.a, n),
            n if n.starts_with("controller.b") => set(&mut c.controller.b, n),
            n => set(&mut c.controller.c, n),
        }
    }
    c
}

/// [`config_at`], validated: the candidate a search runs.
pub(crate) fn candidate_at(
    base: &Config,
    ps: &[Param],
    x: &[f64],
    integral: IntegralMode,
) -> CandidateConfig {
    config_at(base, ps, x, integral).validated()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_map_to_configurations() {
        let base = Config::paper();
        let ps = params(Space::default(), 3);
        assert_eq!(ps.len(), 4);
        let x = base_point(&base, &ps);
        let c = config_at(&base, &ps, &x, IntegralMode::Output);
        assert_eq!(c.controller.k, 100.0);
        assert_eq!(c.controller.a, vec![0.5; 3]);
        assert_eq!(c.controller.integral, IntegralMode::Output);
        let ps = params(
            Space {
                per_joint: true,
                inertia: true,
                step: true,
            },
            3,
        );
        assert_eq!(ps.len(), 12);
        let mut x = base_point(&base, &ps);
        *x.last_mut().unwrap() = 0.0021f64.ln();
        let c = config_at(&base, &ps, &x, IntegralMode::Feedback);
        assert_eq!(c.sim.control_period, 0.002);
        c.validate().unwrap();
    }
}
