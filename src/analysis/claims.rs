//! The paper's claims C1-C7 (docs/model.md section 1) turned into numbers
//! (section 5, [`super::measures`]), and a verdict for each computed from
//! those numbers by a rule written beside the claim (`claims/rules.rs`) and
//! printed with it. The rules' thresholds are in
//! [`crate::paper::thresholds`].
//!
//! A claim compares a learner with a baseline: the paper's tacit learning
//! with its PD control ([`evaluate`]), or any two registered laws
//! ([`judge`]), each named in the claims' texts by its label and in their
//! numbers by its name. The paper's own numbers enter only as a comparison
//! column (the paper's PD and tacit values, whichever laws are compared),
//! never into a verdict except where the claim itself is a number (C7's
//! "25 % longer").

mod rules;
#[cfg(test)]
mod tests;

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use super::measures::RunMeasures;
use crate::config::laws::Law;

/// A claim's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// The measured numbers meet the rule in full.
    #[serde(rename = "replicated")]
    Replicated,
    /// The effect goes the paper's way but falls short of the rule.
    #[serde(rename = "partly")]
    Partly,
    /// The effect is absent or reversed.
    #[serde(rename = "not replicated")]
    NotReplicated,
    /// The runs are too short to take the measure.
    #[serde(rename = "not measured")]
    NotMeasured,
}

impl Verdict {
    /// The verdict as printed.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Replicated => "replicated",
            Verdict::Partly => "partly",
            Verdict::NotReplicated => "not replicated",
            Verdict::NotMeasured => "not measured",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One measured number, for the baseline and for the learner, with the
/// paper's where it gives one.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// What it is.
    pub name: String,
    /// Its unit ("" for a count or a ratio).
    pub unit: &'static str,
    /// The baseline's and the learner's laws: the keys their values are
    /// written under (`"pd"`, `"tacit"`).
    pub laws: [Law; 2],
    /// The baseline's value.
    pub baseline: Option<f64>,
    /// The learner's value.
    pub learner: Option<f64>,
    /// The paper's PD value, where it gives one.
    pub paper_pd: Option<f64>,
    /// The paper's tacit value, where it gives one.
    pub paper_tacit: Option<f64>,
}

impl Serialize for Quantity {
    /// `{"name", "unit", BASELINE, LEARNER, "paper_pd", "paper_tacit"}`, the
    /// values under their laws' names.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(6))?;
        m.serialize_entry("name", &self.name)?;
        m.serialize_entry("unit", self.unit)?;
        m.serialize_entry(self.laws[0].name(), &self.baseline)?;
        m.serialize_entry(self.laws[1].name(), &self.learner)?;
        m.serialize_entry("paper_pd", &self.paper_pd)?;
        m.serialize_entry("paper_tacit", &self.paper_tacit)?;
        m.end()
    }
}

/// A number derived from both runs (such as a learner/baseline ratio).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// What it is.
    pub name: String,
    /// Its value.
    pub value: Option<f64>,
    /// The paper's value, where it gives one.
    pub paper: Option<f64>,
}

/// One claim, measured and judged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// C1 ... C7.
    pub id: &'static str,
    /// What the paper states.
    pub statement: &'static str,
    /// What we measure.
    pub measure: String,
    /// The measured numbers.
    pub quantities: Vec<Quantity>,
    /// Numbers derived from both runs.
    pub comparisons: Vec<Comparison>,
    /// The verdict rule, in words, with its thresholds.
    pub rule: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Which part of the rule held or failed, with the numbers.
    pub reason: String,
}

/// a / b, when both are measured and b is not 0: how every learner/baseline
/// comparison of the claims, their margins and the assessment is taken.
pub(crate) fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b != 0.0 => Some(a / b),
        _ => None,
    }
}

/// Judges C1-C7 from the measures of a PD run and a tacit run: the paper's
/// comparison ([`judge`] of [`Law::PAPER`]).
pub fn evaluate(pd: &RunMeasures, tacit: &RunMeasures) -> Vec<Claim> {
    judge(Law::PAPER, pd, tacit)
}

/// Judges C1-C7 for the learner `laws[1]` against the baseline `laws[0]`,
/// from the measures of their runs: the paper's claims about tacit learning
/// and PD, asked of these two laws.
pub fn judge(laws: [Law; 2], baseline: &RunMeasures, learner: &RunMeasures) -> Vec<Claim> {
    let sides = rules::Sides {
        laws,
        b: baseline,
        l: learner,
    };
    vec![
        rules::c1(&sides),
        rules::c2(&sides),
        rules::c3(&sides),
        rules::c4(&sides),
        rules::c5(&sides),
        rules::c6(&sides),
        rules::c7(&sides),
    ]
}
