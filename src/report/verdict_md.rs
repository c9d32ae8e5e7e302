//! verdict.md: the replication's answer as one table, a row per claim
//! (C1-C8) and one for Table I, a column per configuration or learner,
//! each cell the verdict and the number it rests on. README's verdict
//! table is this table of the paper and paper-calibrated presets.

use std::fmt::Write as _;

use crate::analysis::verdict::{VerdictColumn, CLAIMS, CREDIBILITY};

/// The table of `columns` side by side (Markdown), under a one-line key.
pub fn verdict_table(columns: &[VerdictColumn]) -> String {
    let mut s = String::from("| | the paper claims |");
    let mut rule = String::from("|---|---|");
    for c in columns {
        let _ = write!(s, " {} |", c.label);
        rule += "---|";
    }
    let _ = writeln!(s, "\n{rule}");
    for (i, (id, claim)) in CLAIMS.iter().enumerate() {
        let _ = write!(s, "| {id} | {claim} |");
        for c in columns {
            match c.rows.get(i) {
                Some(r) => {
                    let _ = write!(s, " **{}**: {} |", r.verdict, r.measure);
                }
                None => s += " - |",
            }
        }
        s += "\n";
    }
    if let Some(first) = columns.iter().find_map(|c| c.optimality.as_ref()) {
        let _ = write!(s, "| {} | {} |", first.id, first.claim);
        for c in columns {
            match &c.optimality {
                Some(r) => {
                    let _ = write!(s, " **{}**: {} |", r.verdict, r.measure);
                }
                None => s += " - |",
            }
        }
        s += "\n";
    }
    if columns.iter().any(|c| c.credibility.is_some()) {
        let _ = write!(s, "| {} | {} |", CREDIBILITY.0, CREDIBILITY.1);
        for c in columns {
            match &c.credibility {
                Some(r) => {
                    let _ = write!(
                        s,
                        " **{}**: {} |",
                        if r.holds { "yes" } else { "no" },
                        r.measure
                    );
                }
                None => s += " - |",
            }
        }
        s += "\n";
    }
    s
}

/// verdict.md: a title, the key to the verdicts, and [`verdict_table`].
pub fn verdict_markdown(columns: &[VerdictColumn]) -> String {
    let mut s = String::from("# Does the paper hold? The verdicts\n\n");
    s += "Each claim judged by its written rule (claims.md; C8 in docs/extended.md; Table I's \
          rule: every cell within 5 % of the paper's, or partly an RMS residual of at most \
          10 %), with the number it rests on. **replicated**: the rule holds in full; \
          **partly**: the effect goes the paper's way but falls short; **not replicated**: \
          absent or reversed; **not measured**: the runs are too short.\n\n";
    s += &verdict_table(columns);
    s
}
