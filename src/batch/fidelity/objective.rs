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
        }
    }

    /// The full objective without residual `i` (leave one out).
    pub fn leave_out(i: usize) -> Objective {
        Objective {
            name: format!("without {}", residual_name(i)),
            residuals: (0..RESIDUALS).filter(|&j| j != i).collect(),
            claims: true,
            constrained: true,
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
        v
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
