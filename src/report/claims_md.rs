//! claims.md: the claims C1-C7 of a learner against a baseline as a
//! Markdown table and, for each, its measure, numbers, rule and reason;
//! the two laws' columns are headed by their labels.

use std::fmt::Write as _;

use super::format::{format_ratio, format_value};
use crate::analysis::claims::{Claim, Quantity};
use crate::config::laws::Law;

/// One table cell listing a claim's values for one side.
fn cell(claim: &Claim, pick: impl Fn(&Quantity) -> Option<f64>) -> String {
    claim
        .quantities
        .iter()
        .map(|q| format!("{}: {}", q.name, format_value(pick(q), q.unit)))
        .collect::<Vec<_>>()
        .join("<br>")
}

fn paper_cell(claim: &Claim) -> String {
    let mut parts = Vec::new();
    for q in &claim.quantities {
        if q.paper_pd.is_some() || q.paper_tacit.is_some() {
            parts.push(format!(
                "{}: PD {}, tacit {}",
                q.name,
                format_value(q.paper_pd, q.unit),
                format_value(q.paper_tacit, q.unit)
            ));
        }
    }
    for c in &claim.comparisons {
        if c.paper.is_some() {
            parts.push(format!("{}: {}", c.name, format_ratio(c.paper)));
        }
    }
    if parts.is_empty() {
        "(no number)".to_string()
    } else {
        parts.join("<br>")
    }
}

/// The summary table of the claims of the learner `laws[1]` against the
/// baseline `laws[0]`, as Markdown.
pub fn markdown_table(claims: &[Claim], laws: [Law; 2]) -> String {
    let mut s = format!(
        "| claim | the paper says | {} | {} | paper's numbers | verdict |\n|---|---|---|---|---|---|\n",
        laws[0].label(),
        laws[1].label()
    );
    for c in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | **{}** |",
            c.id,
            c.statement,
            cell(c, |q| q.baseline),
            cell(c, |q| q.learner),
            paper_cell(c),
            c.verdict
        );
    }
    s
}

/// claims.md of the learner `laws[1]` against the baseline `laws[0]`: the
/// summary table, then each claim's measure, comparisons, rule and reason.
pub fn markdown(claims: &[Claim], laws: [Law; 2]) -> String {
    let mut s = String::from("# Claims C1-C7: measured and judged\n\n");
    s += "Each verdict is computed by `src/analysis/claims.rs` from the numbers below by the rule printed \
          with it; none is set by hand. Measures are taken on the last complete 2-s cycle unless \
          said otherwise (docs/model.md section 5). Verdicts: **replicated** (the rule holds in full), \
          **partly** (the effect goes the paper's way but falls short), **not replicated** (absent \
          or reversed), **not measured** (the runs are too short).\n\n";
    s += &markdown_table(claims, laws);
    for c in claims {
        let _ = write!(
            s,
            "\n## {}: {}\n\n*The paper:* {}\n\n*Measure:* {}.\n\n",
            c.id, c.verdict, c.statement, c.measure
        );
        let _ = writeln!(
            s,
            "| quantity | {} | {} | paper PD | paper tacit |\n|---|---|---|---|---|",
            laws[0].label(),
            laws[1].label()
        );
        for q in &c.quantities {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                q.name,
                format_value(q.baseline, q.unit),
                format_value(q.learner, q.unit),
                format_value(q.paper_pd, q.unit),
                format_value(q.paper_tacit, q.unit)
            );
        }
        if !c.comparisons.is_empty() {
            s += "\n| comparison | measured | paper |\n|---|---|---|\n";
            for k in &c.comparisons {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} |",
                    k.name,
                    format_ratio(k.value),
                    format_ratio(k.paper)
                );
            }
        }
        let _ = write!(
            s,
            "\n*Rule:* {}.\n\n*Result:* {} ({}).\n",
            c.rule, c.verdict, c.reason
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::claims::{Comparison, Verdict};

    #[test]
    fn every_rule_and_reason_is_printed() {
        let claim = |id, rule: &str| Claim {
            id,
            statement: "A statement.",
            measure: "a measure".into(),
            quantities: vec![Quantity {
                name: "excursion".into(),
                unit: "m",
                laws: Law::PAPER,
                baseline: Some(0.3684),
                learner: Some(0.3717),
                paper_pd: None,
                paper_tacit: None,
            }],
            comparisons: vec![Comparison {
                name: "tacit / PD".into(),
                value: Some(1.009),
                paper: Some(1.25),
            }],
            rule: rule.to_string(),
            verdict: Verdict::Partly,
            reason: "the reason".into(),
        };
        let claims = [claim("C1", "rule one"), claim("C7", "rule seven")];
        let md = markdown(&claims, Law::PAPER);
        for c in &claims {
            assert!(md.contains(&c.rule), "claims.md prints every rule");
            assert!(md.contains(&format!("## {}: partly", c.id)));
        }
        assert!(md.contains("| C7 | A statement. | excursion: 0.3684 m |"));
        assert!(md.contains("tacit / PD: 1.250"));
    }
}
