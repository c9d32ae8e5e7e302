//! The space the searches explore: the gains the compared laws declare
//! ([`crate::config::laws::ControlLaw::axes`]: k, A, B and C for PD and
//! tacit learning), shared by the joints or per joint, optionally the
//! inertia scale and the control period, each bounded in its logarithm;
//! and the configuration at a point of it.

use serde::Serialize;

use super::CandidateConfig;
use crate::analysis::stats::mean;
use crate::batch::rng::round_sig;
use crate::config::laws::{GainAxis, Lineup};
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
    slot: Slot,
}

/// Where a parameter's value lives in a configuration.
#[derive(Debug, Clone, Copy)]
enum Slot {
    /// A law's gain: all its values (k, or a per-joint gain shared by the
    /// joints), or one joint's.
    Gain(GainAxis, Option<usize>),
    /// arm.inertia_scale.
    InertiaScale,
    /// sim.control_period, snapped to [`STEPS`].
    ControlPeriod,
}

/// The parameters of `space` for an arm of `joints` joints, for the
/// paper's comparison: PD's and tacit learning's gains.
pub(crate) fn params(space: Space, joints: usize) -> Vec<Param> {
    params_of(space, joints, &Lineup::paper().axes())
}

/// The parameters of `space` over the gain `axes` (a lineup's,
/// [`Lineup::axes`]) for an arm of `joints` joints.
pub(crate) fn params_of(space: Space, joints: usize, axes: &[GainAxis]) -> Vec<Param> {
    let p = |name: String, lo: f64, hi: f64, slot: Slot| Param {
        name,
        lo: lo.ln(),
        hi: hi.ln(),
        slot,
    };
    let mut v = Vec::new();
    for &a in axes {
        if a.per_joint && space.per_joint {
            v.extend((0..joints).map(|i| {
                p(
                    format!("{}[{i}]", a.key),
                    a.lo,
                    a.hi,
                    Slot::Gain(a, Some(i)),
                )
            }));
        } else {
            v.push(p(a.key.to_string(), a.lo, a.hi, Slot::Gain(a, None)));
        }
    }
    if space.inertia {
        v.push(p("arm.inertia_scale".into(), 0.1, 3.0, Slot::InertiaScale));
    }
    if space.step {
        v.push(p(
            "sim.control_period".into(),
            STEPS[0],
            STEPS[STEPS.len() - 1],
            Slot::ControlPeriod,
        ));
    }
    v
}

/// The base configuration's own point (clamped to the bounds): a gain
/// shared by the joints starts at their mean.
pub(crate) fn base_point(base: &Config, ps: &[Param]) -> Vec<f64> {
    ps.iter()
        .map(|p| {
            let x = match p.slot {
                Slot::Gain(a, Some(i)) => (a.values)(base)[i],
                Slot::Gain(a, None) => match (a.values)(base) {
                    [one] => *one,
                    many => mean(many),
                },
                Slot::InertiaScale => base.arm.inertia_scale,
                Slot::ControlPeriod => base.sim.control_period,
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
        match p.slot {
            Slot::Gain(a, Some(i)) => (a.values_mut)(&mut c)[i] = v,
            Slot::Gain(a, None) => (a.values_mut)(&mut c).iter_mut().for_each(|e| *e = v),
            Slot::InertiaScale => c.arm.inertia_scale = v,
            Slot::ControlPeriod => {
                c.sim.control_period = *STEPS
                    .iter()
                    .min_by(|a, b| (a.ln() - xi).abs().total_cmp(&(b.ln() - xi).abs()))
                    .expect("STEPS is not empty");
            }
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
