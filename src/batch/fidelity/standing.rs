//! The third pass's choice (issue 33): every shortlisted point ranked by
//! the tier order declared in docs/fidelity.md before the study was run
//! again, so that the study always names its best point and says what it
//! fails, instead of keeping an old point because nothing passes
//! everything.
//!
//! The order, compared in turn:
//!
//! 1. **tiers**: each of the nine tests of the assessment on the
//!    confirmation engine that fails (plausible = level a, converged,
//!    engines agree, robust, settles = level b, damped = level c, P1, P2,
//!    P3) costs [`TIER`] plus [`TIER_SLOPE`] times its shortfall in [0, 1]
//!    ([`Tier::shortfall`]): fewer failures always rank first, and among as
//!    many failures the smaller shortfalls;
//! 2. **claims**: more of C1-C7 replicated;
//! 3. **Table I**: the smaller RMS relative residual.
//!
//! The rules (thresholds) are the assessment's own ([`crate::study::assess::rules`],
//! [`crate::study::criteria::rules`]); nothing here is fitted.

use std::cmp::Ordering;

use serde::Serialize;

use super::objective::{Scored, TIER, TIER_SLOPE};
use crate::study::assess::{rules as assess_rules, Assessment, Variant};

/// One of the nine tests and how far it falls short.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tier {
    /// `plausible`, `converged`, `engines agree`, `robust`, `settles`,
    /// `damped`, `P1`, `P2` or `P3`.
    pub name: &'static str,
    /// Whether it holds.
    pub holds: bool,
    /// How far it falls short, in [0, 1] (0 when it holds; 1 when the
    /// shortfall cannot be measured):
    ///
    /// - plausible: the plausibility violation (docs/fidelity.md);
    /// - converged / engines agree: the largest judged cell change's excess
    ///   over the rule's threshold, as a fraction of it; 1 when a verdict
    ///   or plausibility changes;
    /// - robust: the share of the ±10 % moves that do not hold;
    /// - settles: the largest excess of a settling check over its
    ///   tolerance, as a fraction of it; 1 when the long runs are not
    ///   plausible;
    /// - damped, P1, P2, P3: the search's own shortfalls
    ///   ([`Scored::tiers`]).
    pub shortfall: f64,
}

/// A shortlisted point's place in the declared order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Standing {
    /// The nine tests, in the order above.
    pub tiers: Vec<Tier>,
    /// Σ over the failed tests of [`TIER`] + [`TIER_SLOPE`] × shortfall.
    pub tier_value: f64,
    /// C1-C7 replicated.
    pub claims: usize,
    /// Table I's RMS relative residual (infinite when a cell is missing).
    pub table_rms: f64,
}

impl Standing {
    /// The standing of a point whose assessment on the confirmation engine
    /// is `assessment` (its scores there `confirmed`); a failed assessment
    /// fails every test by its whole shortfall.
    pub fn of(assessment: Result<&Assessment, &String>, confirmed: &Scored) -> Standing {
        let tiers = match assessment {
            Ok(a) => tiers_of(a, confirmed),
            Err(_) => NAMES
                .iter()
                .map(|&name| Tier {
                    name,
                    holds: false,
                    shortfall: 1.0,
                })
                .collect(),
        };
        let tier_value = tier_value(&tiers);
        let table_rms = confirmed.table_rms();
        Standing {
            tiers,
            tier_value,
            claims: confirmed.replicated().iter().filter(|r| **r).count(),
            table_rms: if table_rms.is_nan() {
                f64::INFINITY
            } else {
                table_rms
            },
        }
    }

    /// The declared order: tiers, then claims (more first), then Table I.
    pub fn order(&self, other: &Standing) -> Ordering {
        self.tier_value
            .total_cmp(&other.tier_value)
            .then(other.claims.cmp(&self.claims))
            .then(self.table_rms.total_cmp(&other.table_rms))
    }

    /// The tests that fail, by name.
    pub fn failed(&self) -> Vec<&'static str> {
        self.tiers
            .iter()
            .filter(|t| !t.holds)
            .map(|t| t.name)
            .collect()
    }

    /// Whether every test holds.
    pub fn passes_all(&self) -> bool {
        self.tiers.iter().all(|t| t.holds)
    }
}

/// The tests' names, in the declared order.
pub const NAMES: [&str; 9] = [
    "plausible",
    "converged",
    "engines agree",
    "robust",
    "settles",
    "damped",
    "P1",
    "P2",
    "P3",
];

/// The tiers' part of the order: [`TIER`] plus [`TIER_SLOPE`] times the
/// shortfall for each failed test, summed.
fn tier_value(tiers: &[Tier]) -> f64 {
    tiers
        .iter()
        .filter(|t| !t.holds)
        .map(|t| TIER + TIER_SLOPE * t.shortfall)
        .sum()
}

/// `excess` over `threshold` as a fraction of it, in [0, 1]; 1 for NaN.
fn excess(value: f64, threshold: f64) -> f64 {
    let s = (value - threshold) / threshold;
    if s.is_nan() {
        1.0
    } else {
        s.clamp(0.0, 1.0)
    }
}

/// A grid or engine rule's shortfall: the largest cell change of `variants`
/// over `threshold`, or 1 when one of them changed a verdict or
/// plausibility or failed to run.
fn cell_rule_shortfall<'v>(
    variants: impl Iterator<Item = &'v Variant>,
    threshold: f64,
    plausible: bool,
) -> f64 {
    let mut worst: f64 = 0.0;
    for v in variants {
        match &v.outcome {
            Ok(o) if o.changed.is_empty() && o.plausible == plausible => {
                worst = worst.max(excess(o.max_cell_change, threshold));
            }
            _ => return 1.0,
        }
    }
    worst
}

fn tiers_of(a: &Assessment, confirmed: &Scored) -> Vec<Tier> {
    let tier = |name, holds: bool, shortfall: f64| Tier {
        name,
        holds,
        shortfall: if holds { 0.0 } else { shortfall },
    };
    let converged = cell_rule_shortfall(
        a.convergence.iter().filter(|v| v.judged),
        assess_rules::CONVERGED_CELL_CHANGE,
        a.plausible,
    );
    let agrees = cell_rule_shortfall(
        std::iter::once(&a.other_engine),
        assess_rules::AGREE_CELL_CHANGE,
        a.plausible,
    );
    let moves = a.robustness.len().max(1) as f64;
    let robust = (a.robustness.len() - a.moves_holding()) as f64 / moves;
    let settles = a.credibility.as_ref().map_or(1.0, |c| {
        use crate::study::criteria::rules as settle;
        if !c.settling.plausibility_at_end.plausible {
            return 1.0;
        }
        c.settling
            .checks
            .iter()
            .map(|k| {
                let rms_tolerance = settle::SETTLE_RMS_FRACTION * k.rms_settled_m.abs()
                    + settle::SETTLE_RMS_FLOOR_M;
                let rms = (k.rms_at_m - k.rms_settled_m).abs();
                excess(k.energy_change.abs(), settle::SETTLE_ENERGY_CHANGE)
                    .max(excess(rms, rms_tolerance))
            })
            .fold(0.0, f64::max)
    });
    let searched = confirmed.tiers();
    // A test the assessment fails while the base runs pass it (level c when
    // the credibility runs could not be made) fails by its whole shortfall.
    let unmeasured = |(holds, shortfall): (bool, f64)| if holds { 1.0 } else { shortfall };
    vec![
        tier(NAMES[0], a.plausible, confirmed.violation.clamp(0.0, 1.0)),
        tier(NAMES[1], a.converged, converged),
        tier(NAMES[2], a.agrees, agrees),
        tier(NAMES[3], a.robust, robust),
        tier(NAMES[4], a.level_settles, settles),
        tier(NAMES[5], a.level_damped, unmeasured(searched[1])),
        tier(NAMES[6], confirmed.phenomenon[0], searched[2].1),
        tier(NAMES[7], confirmed.phenomenon[1], searched[3].1),
        tier(NAMES[8], confirmed.phenomenon[2], searched[4].1),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standing(failed: &[(usize, f64)], claims: usize, table_rms: f64) -> Standing {
        let tiers: Vec<Tier> = NAMES
            .iter()
            .enumerate()
            .map(|(i, &name)| {
                let f = failed.iter().find(|(j, _)| *j == i);
                Tier {
                    name,
                    holds: f.is_none(),
                    shortfall: f.map_or(0.0, |(_, s)| *s),
                }
            })
            .collect();
        let tier_value = tier_value(&tiers);
        Standing {
            tiers,
            tier_value,
            claims,
            table_rms,
        }
    }

    #[test]
    fn fewer_failures_rank_first_then_shortfall_claims_and_table() {
        // One failure by its whole shortfall beats two failures by none.
        let one = standing(&[(7, 1.0)], 0, 0.9);
        let two = standing(&[(3, 0.0), (5, 0.0)], 7, 0.01);
        assert_eq!(one.order(&two), Ordering::Less);
        // As many failures: the smaller shortfall first.
        let near = standing(&[(7, 0.2)], 0, 0.9);
        assert_eq!(near.order(&one), Ordering::Less);
        // Equal tiers: more claims, then the smaller Table I residual.
        let more = standing(&[(7, 0.2)], 3, 0.9);
        assert_eq!(more.order(&near), Ordering::Less);
        let closer = standing(&[(7, 0.2)], 3, 0.1);
        assert_eq!(closer.order(&more), Ordering::Less);
        assert_eq!(closer.failed(), vec!["P2"]);
        assert!(!closer.passes_all());
        assert!(standing(&[], 0, 1.0).passes_all());
    }

    #[test]
    fn a_failed_assessment_fails_everything() {
        let s = Standing::of(Err(&"no".to_string()), &Scored::failed());
        assert_eq!(s.failed().len(), NAMES.len());
        assert_eq!(s.tier_value, NAMES.len() as f64 * (TIER + TIER_SLOPE));
        assert!(s.table_rms.is_infinite());
    }

    #[test]
    fn excess_is_a_clamped_fraction() {
        assert_eq!(excess(0.01, 0.02), 0.0);
        assert!((excess(0.03, 0.02) - 0.5).abs() < 1e-12);
        assert_eq!(excess(1.0, 0.02), 1.0);
        assert_eq!(excess(f64::NAN, 0.02), 1.0);
    }
}
