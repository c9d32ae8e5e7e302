//! The declared thresholds of the credibility levels and the phenomenon
//! ([`rules`], docs/fidelity.md and docs/model.md section 5), and what is
//! judged on every evaluated configuration without extra runs: level c's
//! linearised closed loop ([`damping_of`]) and the criteria P1-P3
//! ([`phenomenon_criteria`]). Level b and the rest of the phenomenon's
//! measures need longer runs: [`super::credibility`].

use serde::Serialize;

use crate::analysis::impedance::{linearised, Impedance};
use crate::analysis::learning::CycleLearning;
use crate::config::Config;

/// The declared thresholds (docs/fidelity.md gives each one's source).
pub mod rules {
    /// Level b: the long runs are this many times the configuration's own
    /// (180 s for the paper's 60 s; the paper says its masses were chosen
    /// "to have the convergence of the learning within 60 s").
    pub const SETTLE_FACTOR: f64 = 3.0;
    /// Level b: the settled value is the mean of the long run's last this
    /// many cycles.
    pub const SETTLED_CYCLES: usize = 5;
    /// Level b: the energy at the run's end within this (relative) of the
    /// settled energy: the map's "within 5 %" of a Table I cell.
    pub const SETTLE_ENERGY_CHANGE: f64 = 0.05;
    /// Level b: the tracking error at the run's end within this fraction
    /// of the settled error ...
    pub const SETTLE_RMS_FRACTION: f64 = 0.25;
    /// ... plus this (m): 1 mm, a quarter of a percent of the 0.4-m
    /// excursion, so that an error settling near zero is not judged by
    /// its round-off.
    pub const SETTLE_RMS_FLOOR_M: f64 = 0.001;
    /// Level c: every mode's damping ratio at least this. At 0.1 an
    /// oscillation keeps 53 % of its amplitude from one period to the next
    /// (exp(-2 pi zeta / sqrt(1 - zeta^2))): a ringing a reaching arm does
    /// not show; human arm models put joint viscosity near 0.05 s times the
    /// joint stiffness, several times more (docs/fidelity.md).
    pub const MIN_DAMPING_RATIO: f64 = 0.1;
    /// P1: PD's last-cycle path leaves the target's line by at least this
    /// fraction of the excursion (2 cm of the paper's 0.4 m).
    pub const PD_BENT_CURVATURE: f64 = 0.05;
    /// P2: tacit's last-cycle bend at most this fraction of PD's.
    pub const CORRECTED_CURVATURE_FRACTION: f64 = 0.5;
    /// P3: the learned torque's peak-to-peak within tacit's last cycle at
    /// least this fraction of the feedback's.
    pub const LEARNED_DYNAMIC_MIN: f64 = 0.2;
}

/// Level c.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Damping {
    /// At the start posture.
    pub start: Impedance,
    /// At PD's mean posture over its last cycle.
    pub pd_mean: Impedance,
    /// At tacit's mean posture over its last cycle.
    pub tacit_mean: Impedance,
    /// The least damping ratio of the three, gravity's stiffness included
    /// (the arm's closed loop as it moves).
    pub least: f64,
    /// The same without gravity's stiffness (the controller's own).
    pub least_without_gravity: f64,
    /// `least` is at least [`rules::MIN_DAMPING_RATIO`].
    pub damped: bool,
}

/// One of the phenomenon's criteria.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Criterion {
    /// P1, P2, P3.
    pub id: &'static str,
    /// What it asks.
    pub rule: String,
    /// The measured value its rule reads.
    pub value: f64,
    /// Whether it holds.
    pub holds: bool,
}

/// Level c for `config`: the linearised closed loop at the start posture
/// and at PD's and tacit's mean postures over their last cycles (rad).
/// `None` when the arm is not valid.
pub fn damping_of(config: &Config, pd_mean: &[f64], tacit_mean: &[f64]) -> Option<Damping> {
    let arm = config.arm().ok()?;
    let gains = config.gains();
    let at = |q: &[f64]| linearised(&arm, config.world.gravity, &gains, q).ok();
    let (z0, zp, zt) = (at(arm.initial_angles())?, at(pd_mean)?, at(tacit_mean)?);
    let least = |f: fn(&Impedance) -> f64| {
        [&z0, &zp, &zt]
            .iter()
            .map(|z| f(z))
            .fold(f64::INFINITY, f64::min)
    };
    let with = least(|z| z.least_damping_with_gravity);
    let without = least(|z| z.least_damping);
    Some(Damping {
        start: z0,
        pd_mean: zp,
        tacit_mean: zt,
        least: with,
        least_without_gravity: without,
        damped: with >= rules::MIN_DAMPING_RATIO,
    })
}

/// P1, P2 and P3 ([`rules`]) from PD's last cycle, tacit's first and last,
/// and whether C2 is replicated.
pub fn phenomenon_criteria(
    pd_last: &CycleLearning,
    tacit_first: &CycleLearning,
    tacit_last: &CycleLearning,
    c2: bool,
) -> Vec<Criterion> {
    let bend_ratio = tacit_last.path_curvature / pd_last.path_curvature;
    vec![
        Criterion {
            id: "P1",
            rule: format!(
                "PD's last-cycle path leaves the target's line by at least {:.0} % of the excursion",
                100.0 * rules::PD_BENT_CURVATURE
            ),
            value: pd_last.path_curvature,
            holds: pd_last.path_curvature >= rules::PD_BENT_CURVATURE,
        },
        Criterion {
            id: "P2",
            rule: format!(
                "C2 replicated, and tacit's last-cycle bend at most {:.0} % of PD's and below its \
                 own first cycle's",
                100.0 * rules::CORRECTED_CURVATURE_FRACTION
            ),
            value: bend_ratio,
            // Written so that a NaN fails.
            holds: c2
                && bend_ratio <= rules::CORRECTED_CURVATURE_FRACTION
                && tacit_last.path_curvature < tacit_first.path_curvature,
        },
        Criterion {
            id: "P3",
            rule: format!(
                "the learned torque's peak-to-peak within tacit's last cycle at least {:.0} % of \
                 the feedback's",
                100.0 * rules::LEARNED_DYNAMIC_MIN
            ),
            value: tacit_last.learned_dynamic,
            holds: tacit_last.learned_dynamic >= rules::LEARNED_DYNAMIC_MIN,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::learning::per_cycle;
    use crate::config::laws::Law;

    /// With several physics steps a period sampled, u is rebuilt at each
    /// control instant and held, as the controller holds it: PD's share is
    /// 1 to round-off (rebuilt at every physics step instead, the
    /// intermediate rows would read a state the controller never saw).
    #[test]
    fn pd_is_all_feedback_when_every_physics_step_is_sampled() {
        let mut config = Config::paper();
        config.sim.duration = 4.0;
        config.sim.control_period = 0.002;
        config.sim.substeps = 2;
        config.sim.sampling = crate::sim::driver::Sampling::Physics;
        let valid = config.clone().validated().unwrap();
        let (_, s) =
            crate::study::recorded(&valid, Law::PD, crate::sim::engine::EngineKind::Rigid, None)
                .unwrap();
        assert_eq!(s.len(), 4000);
        for cycle in per_cycle(&s, &config, config.window_steps()) {
            assert!((cycle.shares.absolute - 1.0).abs() < 1e-12);
            assert!(cycle.learned_dynamic < 1e-9, "{}", cycle.learned_dynamic);
        }
    }

    #[test]
    fn pd_is_all_feedback_and_the_paper_path_is_measured() {
        let mut config = Config::paper();
        config.sim.duration = 4.0;
        let valid = config.clone().validated().unwrap();
        let (_, s) =
            crate::study::recorded(&valid, Law::PD, crate::sim::engine::EngineKind::Rigid, None)
                .unwrap();
        let c = per_cycle(&s, &config, config.window_steps());
        assert_eq!(c.len(), 2);
        for cycle in &c {
            assert!((cycle.shares.absolute - 1.0).abs() < 1e-9);
            assert!((cycle.shares.of_torque - 1.0).abs() < 1e-9);
            assert!((cycle.shares.rms - 1.0).abs() < 1e-9);
            assert!((cycle.shares.power - 1.0).abs() < 1e-9);
            assert!(cycle.learned_dynamic < 1e-9 && cycle.learned_static < 1e-9);
            assert!(cycle.path_curvature > 0.0 && cycle.path_curvature < 1.0);
            assert!(cycle.horizontal_excursion <= 2.0 * cycle.path_curvature + 1e-12);
            assert!(cycle.static_energy_fraction > 0.0);
        }
        // Tacit learning: every definition falls below 1, and the total
        // lies between the joints' shares.
        let (_, s) = crate::study::recorded(
            &valid,
            Law::TACIT,
            crate::sim::engine::EngineKind::Rigid,
            None,
        )
        .unwrap();
        for c in per_cycle(&s, &config, config.window_steps()) {
            let sh = &c.shares;
            assert!(sh.absolute < 1.0 && sh.of_torque < 1.0 && sh.rms < 1.0 && sh.power < 1.0);
            assert!(c.learned_static > 0.0);
            let (lo, hi) = sh
                .per_joint
                .iter()
                .fold((1.0f64, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
            assert!(lo <= sh.absolute && sh.absolute <= hi);
        }
    }
}
