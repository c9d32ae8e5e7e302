//! The fidelity study's objective, fixed before any search
//! (docs/fidelity.md): Table I's 14 cells and the displacement ratio as
//! relative residuals, the claims' margins, and plausibility as a
//! constraint.
//!
//! objective = mean of the chosen residuals squared
//!           + CLAIM_WEIGHT x sum over C1-C7 of min(0, margin)^2   (when claims count)
//!           + (1 + violation)                                      (when implausible)
//!
//! An implausible point is pushed out of the search's way and is never
//! chosen; a run that failed or was abandoned scores infinity.

use serde::Serialize;

use crate::analysis::claims::Verdict;
use crate::analysis::margins::Margins;
use crate::paper::DISPLACEMENT_RATIO;
use crate::sim::control::IntegralMode;
use crate::study::evaluation::{EnergyReading, Evaluation};

/// The weight of a claim's squared negative margin: a claim missed by its
/// whole margin (-1) costs as much as a 10 % RMS error over Table I.
pub const CLAIM_WEIGHT: f64 = 0.01;

/// What a failed credibility level or phenomenon criterion costs in
/// [`Objective::credible`]: more than any Table I fit can gain.
pub const TIER: f64 = 100.0;

/// The weight of a failed tier's shortfall (in [0, 1]), which steers a
/// search toward it.
pub const TIER_SLOPE: f64 = 10.0;

/// The cap on the Table I and claims terms in [`Objective::credible`].
pub const LEVEL_CAP: f64 = 10.0;

/// Number of residuals: Table I's 14 cells (PD's column, then tacit's), then
/// the displacement ratio.
pub const RESIDUALS: usize = 15;

/// Index of the displacement ratio among the residuals.
pub const RATIO: usize = 14;

/// A reading of what the paper leaves open that a search chooses between:
/// the energy of a cell and what the integral term accumulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Reading {
    /// The energy reading.
    pub energy: EnergyReading,
    /// The integral mode.
    pub integral: IntegralMode,
}

impl Reading {
    /// The four readings.
    pub const ALL: [Reading; 4] = [
        Reading {
            energy: EnergyReading::TwoPiIntegral,
            integral: IntegralMode::Feedback,
        },
        Reading {
            energy: EnergyReading::TwoPiIntegral,
            integral: IntegralMode::Output,
        },
        Reading {
            energy: EnergyReading::TwoPiMeanPower,
            integral: IntegralMode::Feedback,
        },
        Reading {
            energy: EnergyReading::TwoPiMeanPower,
            integral: IntegralMode::Output,
        },
    ];

    /// `2pi-integral/feedback` and so on.
    pub fn name(&self) -> String {
        format!(
            "{}/{}",
            self.energy.name(),
            match self.integral {
                IntegralMode::Feedback => "feedback",
                IntegralMode::Output => "output",
            }
        )
    }
}

/// Which terms an objective counts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Objective {
    /// A name for reports (`full`, `pd+ratio`, `without pd@2s`).
    pub name: String,
    /// The residuals counted, indices below [`RESIDUALS`].
    pub residuals: Vec<usize>,
    /// Whether the claims' margins count.
    pub claims: bool,
    /// Whether implausible points are pushed out (every objective but
    /// [`Objective::table_only`]).
    pub constrained: bool,
    /// Whether credibility and the phenomenon come first
    /// ([`Scored::credibility_penalty`]; [`Objective::credible`]).
    pub credible: bool,
}

/// The name of residual `i`: `pd@2s`, `tacit@60s`, `ratio`.
pub fn residual_name(i: usize) -> String {
    let times = crate::paper::table1_times();
    match i {
        RATIO => "ratio".to_string(),
        i if i < 7 => format!("pd@{}s", times[i]),
        i => format!("tacit@{}s", times[i - 7]),
    }
}

impl Objective {
    /// Every residual and every claim: the study's objective.
    pub fn full() -> Objective {
        Objective {
            name: "full".into(),
            residuals: (0..RESIDUALS).collect(),
            claims: true,
            constrained: true,
            credible: false,
        }
    }

    /// The second pass's objective (issue 22), its order declared before
    /// the search: credibility and the phenomenon first, Table I's level
    /// second. Each of level a (plausible), level c (damped) and P1, P2, P3
    /// that fails costs [`TIER`] plus [`TIER_SLOPE`] times its shortfall (in
    /// [0, 1]); then the full objective's Table I and claims terms, capped
    /// at [`LEVEL_CAP`] so that they never outweigh a failed tier. Level b
    /// (learning settles) needs runs three times as long and is judged on
    /// the shortlist.
    pub fn credible() -> Objective {
        Objective {
            name: "credible first".into(),
            residuals: (0..RESIDUALS).collect(),
            claims: true,
            constrained: false,
            credible: true,
        }
    }

    /// Table I and the ratio alone, no claims, no plausibility: what
    /// `reach calibrate` fits, searched so that the map shows what such a
    /// fit implies.
    pub fn table_only() -> Objective {
        Objective {
            name: "Table I only".into(),
            residuals: (0..RESIDUALS).collect(),
            claims: false,
            constrained: false,
            credible: false,
        }
    }

    /// PD's column and the ratio, no claims: the fit from which tacit's
    /// column is predicted.
    pub fn pd_and_ratio() -> Objective {
        Objective {
            name: "pd+ratio".into(),
            residuals: (0..7).chain([RATIO]).collect(),
            claims: false,
            constrained: true,
            credible: false,
        }
    }

    /// The full objective without residual `i` (leave one out).
    pub fn leave_out(i: usize) -> Objective {
        Objective {
            name: format!("without {}", residual_name(i)),
            residuals: (0..RESIDUALS).filter(|&j| j != i).collect(),
            claims: true,
            constrained: true,
            credible: false,
        }
    }
}

/// What the search keeps of one evaluated point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scored {
    /// The 15 residuals ([`RESIDUALS`]).
    pub residuals: Vec<Option<f64>>,
    /// C1-C7's margins.
    pub margins: Margins,
    /// C1-C7's verdicts.
    pub verdicts: Vec<Verdict>,
    /// Whether range of motion and tracking are plausible.
    pub plausible: bool,
    /// The plausibility violation (0 when plausible).
    pub violation: f64,
    /// The smallest distance (deg) of a joint from the end of its range.
    pub range_margin_deg: f64,
    /// The last cycle's feedback share.
    pub share: Option<f64>,
    /// PD's last-cycle RMS tracking error (m).
    pub pd_last_rms_m: Option<f64>,
    /// Credibility level c's least damping ratio (gravity's stiffness
    /// included; NaN when not measured).
    pub least_damping: f64,
    /// The phenomenon's criteria P1, P2, P3.
    pub phenomenon: [bool; 3],
    /// PD's last-cycle path bend (P1's value; NaN when not measured).
    pub pd_bend: f64,
    /// The learned torque's within-cycle peak-to-peak over the feedback's
    /// in tacit's last cycle (P3's value; NaN when not measured).
    pub learned_dynamic: f64,
    /// Tacit's last-cycle path bend over PD's (P2's value; NaN when not
    /// measured).
    pub bend_ratio: f64,
    /// Table I's cells at the configuration's own times in this reading
    /// (PD's column, then tacit's) and the displacement ratio: what a
    /// planted target is compared with.
    pub cells: Vec<Option<f64>>,
    /// Whether a run was abandoned or failed.
    pub failed: bool,
}

impl Scored {
    /// The evaluation of a point read with `energy`.
    pub fn of(e: &Evaluation, energy: EnergyReading) -> Scored {
        let mut residuals = e.residuals(energy);
        residuals.push(e.displacement_ratio.map(|r| r / DISPLACEMENT_RATIO - 1.0));
        Scored {
            residuals,
            margins: e.margins,
            verdicts: e.verdicts.clone(),
            plausible: e.plausibility.plausible,
            violation: e.plausibility.violation,
            range_margin_deg: e.plausibility.range_margin_deg,
            share: e.settled_share(),
            pd_last_rms_m: e.plausibility.pd_last_rms_m,
            least_damping: e.damping.as_ref().map_or(f64::NAN, |d| d.least),
            phenomenon: std::array::from_fn(|i| e.criteria.get(i).is_some_and(|c| c.holds)),
            pd_bend: e.pd_last.as_ref().map_or(f64::NAN, |c| c.path_curvature),
            learned_dynamic: e
                .tacit_last
                .as_ref()
                .map_or(f64::NAN, |c| c.learned_dynamic),
            bend_ratio: e.criteria.get(1).map_or(f64::NAN, |c| c.value),
            cells: e.cells(energy),
            failed: e.abandoned,
        }
    }

    /// A point whose runs failed.
    pub fn failed() -> Scored {
        Scored {
            residuals: vec![None; RESIDUALS],
            margins: Margins([None; 7]),
            verdicts: Vec::new(),
            plausible: false,
            violation: f64::INFINITY,
            range_margin_deg: f64::NEG_INFINITY,
            share: None,
            pd_last_rms_m: None,
            least_damping: f64::NAN,
            phenomenon: [false; 3],
            pd_bend: f64::NAN,
            learned_dynamic: f64::NAN,
            bend_ratio: f64::NAN,
            cells: Vec::new(),
            failed: true,
        }
    }

    /// The value of `objective` at this point.
    pub fn value(&self, objective: &Objective) -> f64 {
        if self.failed {
            return f64::INFINITY;
        }
        let mut sum = 0.0;
        for &i in &objective.residuals {
            match self.residuals[i] {
                Some(r) if r.is_finite() => sum += r * r,
                _ => return f64::INFINITY,
            }
        }
        let mut v = sum / objective.residuals.len().max(1) as f64;
        if objective.claims {
            v += CLAIM_WEIGHT * self.margins.penalty();
        }
        if objective.constrained && !self.plausible {
            v += 1.0 + self.violation;
        }
        if objective.credible {
            v = v.min(LEVEL_CAP) + self.credibility_penalty();
        }
        v
    }

    /// The tiers of [`Objective::credible`]: for each of plausible (level
    /// a), damped (level c), P1, P2 and P3 that fails, [`TIER`] plus
    /// [`TIER_SLOPE`] times its shortfall in [0, 1] (1 when not measured).
    pub fn credibility_penalty(&self) -> f64 {
        self.tiers()
            .iter()
            .filter(|(holds, _)| !holds)
            .map(|(_, shortfall)| TIER + TIER_SLOPE * shortfall)
            .sum()
    }

    /// Plausible (level a), damped (level c), P1, P2 and P3, each as
    /// (holds, shortfall in [0, 1]): how far below its threshold, as a
    /// fraction of it (1 when not measured); plausibility's violation; for
    /// P2 the larger of C2's negative margin and the bend ratio's excess
    /// over 0.5, at least 0.1. The shortfall is given whether or not the
    /// test holds.
    pub fn tiers(&self) -> [(bool, f64); 5] {
        use crate::study::criteria::rules;
        // A shortfall below `threshold` as a fraction of it; 1 for NaN.
        let below = |value: f64, threshold: f64| {
            let s = (threshold - value) / threshold;
            if s.is_nan() {
                1.0
            } else {
                s.clamp(0.0, 1.0)
            }
        };
        let c2 = self.margins.0[1].map_or(1.0, |m| (-m).clamp(0.0, 1.0));
        let bend = (self.bend_ratio - rules::CORRECTED_CURVATURE_FRACTION)
            / rules::CORRECTED_CURVATURE_FRACTION;
        let bend = if bend.is_nan() {
            1.0
        } else {
            bend.clamp(0.0, 1.0)
        };
        [
            (self.plausible, self.violation.clamp(0.0, 1.0)),
            (
                self.damped(),
                below(self.least_damping, rules::MIN_DAMPING_RATIO),
            ),
            (
                self.phenomenon[0],
                below(self.pd_bend, rules::PD_BENT_CURVATURE),
            ),
            // P2 fails on C2, on the bend ratio or on the bend not falling
            // below tacit's first cycle's (then at least 0.1).
            (self.phenomenon[1], c2.max(bend).max(0.1)),
            (
                self.phenomenon[2],
                below(self.learned_dynamic, rules::LEARNED_DYNAMIC_MIN),
            ),
        ]
    }

    /// The RMS relative residual of the cells against a planted `target`
    /// (the same length; infinite when a cell is missing or the lengths
    /// differ).
    pub fn planted_rms(&self, target: &[f64]) -> f64 {
        if self.failed || self.cells.len() != target.len() {
            return f64::INFINITY;
        }
        let r: Vec<Option<f64>> = self
            .cells
            .iter()
            .zip(target)
            .map(|(c, t)| c.map(|c| (c - t) / t))
            .collect();
        crate::analysis::stats::rms_of_residuals(&r)
    }

    /// The RMS of Table I's 14 cell residuals.
    pub fn table_rms(&self) -> f64 {
        crate::analysis::stats::rms_of_residuals(&self.residuals[..RATIO])
    }

    /// Whether every Table I cell is within `tol` (relative).
    pub fn table_within(&self, tol: f64) -> bool {
        self.residuals[..RATIO]
            .iter()
            .all(|r| r.is_some_and(|r| r.abs() <= tol))
    }

    /// Whether credibility level c holds ([`crate::study::criteria::rules::MIN_DAMPING_RATIO`]).
    pub fn damped(&self) -> bool {
        self.least_damping >= crate::study::criteria::rules::MIN_DAMPING_RATIO
    }

    /// Which claims are replicated.
    pub fn replicated(&self) -> Vec<bool> {
        (0..7)
            .map(|i| self.verdicts.get(i) == Some(&Verdict::Replicated))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scored(r: f64) -> Scored {
        Scored {
            residuals: vec![Some(r); RESIDUALS],
            margins: Margins([Some(1.0); 7]),
            verdicts: vec![Verdict::Replicated; 7],
            plausible: true,
            violation: 0.0,
            range_margin_deg: 20.0,
            share: Some(0.12),
            pd_last_rms_m: Some(0.02),
            least_damping: 0.3,
            phenomenon: [true; 3],
            pd_bend: 0.1,
            learned_dynamic: 0.5,
            bend_ratio: 0.2,
            cells: Vec::new(),
            failed: false,
        }
    }

    #[test]
    fn the_objective_counts_what_it_names() {
        let s = scored(0.1);
        assert!((s.value(&Objective::full()) - 0.01).abs() < 1e-15);
        let mut s = scored(0.0);
        s.residuals[3] = Some(0.3);
        // Leaving the bad cell out gives a perfect score; PD+ratio sees it.
        assert_eq!(s.value(&Objective::leave_out(3)), 0.0);
        assert!((s.value(&Objective::pd_and_ratio()) - 0.09 / 8.0).abs() < 1e-15);
        assert_eq!(
            Objective::pd_and_ratio().residuals,
            vec![0, 1, 2, 3, 4, 5, 6, 14]
        );
        // A missed claim costs CLAIM_WEIGHT per unit margin squared.
        s.margins.0[4] = Some(-2.0);
        assert!((s.value(&Objective::leave_out(3)) - 4.0 * CLAIM_WEIGHT).abs() < 1e-15);
        assert_eq!(s.value(&Objective::pd_and_ratio()), 0.09 / 8.0);
        // Implausible: pushed out by more than any fit, except where the
        // objective is Table I's alone.
        s.plausible = false;
        s.violation = 0.5;
        assert!(s.value(&Objective::pd_and_ratio()) > 1.5);
        assert!(s.value(&Objective::table_only()) < 0.01);
        // A missing cell is infinite where counted.
        let mut s = scored(0.0);
        s.residuals[9] = None;
        assert!(s.value(&Objective::full()).is_infinite());
        assert!(s.value(&Objective::pd_and_ratio()).is_finite());
        assert!(Scored::failed()
            .value(&Objective::pd_and_ratio())
            .is_infinite());
    }

    #[test]
    fn names_and_tables() {
        assert_eq!(residual_name(0), "pd@2s");
        assert_eq!(residual_name(13), "tacit@60s");
        assert_eq!(residual_name(RATIO), "ratio");
        assert_eq!(Reading::ALL[3].name(), "2pi-mean-power/output");
        let mut s = scored(0.04);
        assert!(s.table_within(0.05));
        s.residuals[2] = Some(-0.06);
        assert!(!s.table_within(0.05));
        assert_eq!(s.replicated(), vec![true; 7]);
    }
}
