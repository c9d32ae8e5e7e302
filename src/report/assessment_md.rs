//! An [`Assessment`] as markdown: `reach assess`'s output, assessment.md,
//! and the assessment section of report.md.

use std::fmt::Write as _;

use super::format::format_ratio;
use crate::analysis::claims::Verdict;
use crate::study::assess::{rules, Assessment, Variant};

use super::format::{format_change as pct, format_percent as abs_pct};

use super::format::yes_or_bold_no as yes;

fn verdict_list(v: &[Verdict]) -> String {
    let n = v.iter().filter(|v| **v == Verdict::Replicated).count();
    format!("{n}/{}", v.len())
}

fn variant_rows(s: &mut String, variants: &[Variant]) {
    s.push_str(
        "| variant | Table I RMS | largest cell change | replicated | verdicts changed | change of C7 ratio | change of C5 ratio | change of feedback share | plausible |\n\
         |---|---:|---:|---:|---|---:|---:|---:|---|\n",
    );
    for v in variants {
        match &v.outcome {
            Ok(o) => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    v.name,
                    abs_pct(o.table_rms),
                    abs_pct(o.max_cell_change),
                    verdict_list(&o.verdicts),
                    if o.changed.is_empty() {
                        "none".to_string()
                    } else {
                        o.changed.join(", ")
                    },
                    pct(o.ratio_change),
                    pct(o.shoulder_change),
                    pct(o.share_change),
                    yes(o.plausible),
                );
            }
            Err(e) => {
                let _ = writeln!(s, "| {} | failed: {e} | | | | | | | |", v.name);
            }
        }
    }
    s.push('\n');
}

/// The assessment as markdown, headings from level `h` (2 for a file of
/// its own, 3 inside report.md).
pub fn assessment_markdown(a: &Assessment, h: usize) -> String {
    let hh = "#".repeat(h);
    let mut s = String::new();
    let b = &a.base;
    let _ = writeln!(
        s,
        "{hh} Assessment\n\nOn {}; Table I's residuals in the `{}` reading of the energy. The \
         rules are fixed in docs/fidelity.md.\n",
        a.engine,
        a.reading.name()
    );
    properties_table(&mut s, a);
    // The table's blank line goes after the levels' rows.
    s.pop();
    s.push_str(&super::credibility_md::level_rows(a));
    s.push('\n');
    let _ = writeln!(
        s,
        "Base: Table I RMS residual {}, {} claims replicated, tacit/PD displacement ratio {}, \
         C5's tacit/PD shoulder torque {} peak-to-peak, {} RMS, {} peak |τ₁|.\n",
        abs_pct(a.table_rms),
        verdict_list(&b.verdicts),
        format_ratio(b.displacement_ratio),
        format_ratio(b.shoulder.p2p),
        format_ratio(b.shoulder.rms),
        format_ratio(b.shoulder.peak_abs),
    );
    range_and_tracking(&mut s, a, &hh);
    s.push('\n');
    s.push_str(&super::credibility_md::credibility_sections(a, h));
    let _ = writeln!(s, "{hh}# Convergence\n");
    variant_rows(&mut s, &a.convergence);
    let _ = writeln!(s, "{hh}# Engine agreement\n");
    variant_rows(&mut s, std::slice::from_ref(&a.other_engine));
    for x in &a.xval {
        let _ = writeln!(
            s,
            "- `reach xval`, {}: {}",
            x.controller,
            match &x.exceeded {
                Ok(v) if v.is_empty() => "within every tolerance".to_string(),
                Ok(v) => format!("exceeds {}", v.join("; ")),
                Err(e) => format!("failed: {e}"),
            }
        );
    }
    let _ = writeln!(s, "\n{hh}# Robustness\n");
    variant_rows(&mut s, &a.robustness);
    s
}

/// The table of the four properties, with their evidence.
fn properties_table(s: &mut String, a: &Assessment) {
    let p = &a.base.plausibility;
    let _ = writeln!(
        s,
        "| property | holds | evidence |\n|---|---|---|\n\
         | plausible | {} | range of motion within the human ranges: {}; last-cycle RMS error PD {} m, tacit {} m (allowed {:.3} m, {:.0} % of the {:.2} m excursion) |\n\
         | converged | {} | {} (rule: <= {:.0} %, none, plausibility unchanged) |\n\
         | engines agree | {} | {}: largest Table I change {}, verdicts changed: {} (rule: <= {:.0} %, none) |\n\
         | robust | {} | every gain -10 % and +10 % one at a time: {} of {} keep every replicated claim, plausibility and Table I RMS within {:.0} points of {} |\n",
        yes(a.plausible),
        yes(p.within_range),
        p.pd_last_rms_m.map_or("-".into(), |x| format!("{x:.4}")),
        p.tacit_last_rms_m.map_or("-".into(), |x| format!("{x:.4}")),
        p.max_rms_m,
        100.0 * p.max_rms_m / p.excursion_m,
        p.excursion_m,
        yes(a.converged),
        convergence_evidence(a),
        100.0 * rules::CONVERGED_CELL_CHANGE,
        yes(a.agrees),
        a.other_engine.name,
        a.other_engine
            .outcome
            .as_ref()
            .map_or("failed".into(), |o| abs_pct(o.max_cell_change)),
        a.other_engine.outcome.as_ref().map_or("-".into(), |o| {
            if o.changed.is_empty() {
                "none".into()
            } else {
                o.changed.join(", ")
            }
        }),
        100.0 * rules::AGREE_CELL_CHANGE,
        yes(a.robust),
        a.moves_holding(),
        a.robustness.len(),
        100.0 * rules::ROBUST_RMS_GROWTH,
        abs_pct(a.table_rms),
    );
}

/// The convergence variants judged, each with its largest Table I change
/// and the verdicts it changed.
fn convergence_evidence(a: &Assessment) -> String {
    a.convergence
        .iter()
        .filter(|v| v.judged)
        .map(|v| match &v.outcome {
            Ok(o) => format!(
                "{}: largest Table I change {}, verdicts changed: {}{}",
                v.name,
                abs_pct(o.max_cell_change),
                if o.changed.is_empty() {
                    "none".to_string()
                } else {
                    o.changed.join(", ")
                },
                if o.plausible == a.plausible {
                    ""
                } else {
                    ", plausibility changed"
                }
            ),
            Err(e) => format!("{}: failed ({e})", v.name),
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The range of motion per joint, and the tracking error and feedback
/// share per cycle.
fn range_and_tracking(s: &mut String, a: &Assessment, hh: &str) {
    let (b, p) = (&a.base, &a.base.plausibility);
    let _ = writeln!(
        s,
        "{hh}# Range of motion\n\n| joint | allowed (deg) | PD (deg) | tacit (deg) | beyond (deg) |\n|---|---|---|---|---:|"
    );
    for j in &p.joints {
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} .. {:.1} | {:.1} .. {:.1} | {:.1} |",
            j.joint,
            j.allowed_deg
                .map_or("not judged".into(), |[l, h]| format!("{l} .. {h}")),
            j.pd.lo_deg,
            j.pd.hi_deg,
            j.tacit.lo_deg,
            j.tacit.hi_deg,
            j.excess_deg
        );
    }
    let _ = writeln!(
        s,
        "\n{hh}# Tracking and feedback share per cycle\n\nThe feedback share is Σᵢ∫|uᵢ| / Σᵢ(∫|uᵢ| + ∫|τᵢ − uᵢ|) \
         per cycle, u the feedback terms of eq. (1): the part of tacit learning's torque not yet \
         learned (the authors' journal follow-up reports {:.0} % with no load at the hand).\n\n\
         | cycle ends (s) | PD RMS error (m) | tacit RMS error (m) | tacit feedback share |\n|---:|---:|---:|---:|",
        100.0 * crate::paper::JOURNAL_FEEDBACK_SHARE
    );
    let n = b.pd_rms_m.len().max(b.tacit_rms_m.len());
    for i in 0..n {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            b.cycle_end_s.get(i).map_or("-".into(), |t| format!("{t}")),
            b.pd_rms_m.get(i).map_or("-".into(), |x| format!("{x:.4}")),
            b.tacit_rms_m
                .get(i)
                .map_or("-".into(), |x| format!("{x:.4}")),
            b.feedback_share
                .get(i)
                .map_or("-".into(), |x| format!("{:.1} %", 100.0 * x)),
        );
    }
}
