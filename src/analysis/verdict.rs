//! The replication's answer in one column: for a learner against its
//! baseline, each claim's verdict and the number it rests on (C1-C7 as
//! judged by [`super::claims`], C8 by [`super::compensation`]), and Table
//! I's verdict by the rule here ([`table1_verdict`], its thresholds in
//! [`crate::paper::thresholds`]). The report renders columns side by side
//! (verdict.md; README's table is two of them).

use serde::Serialize;

use super::claims::{Claim, Verdict};
use super::compensation::C8;
use super::judged::JudgedRuns;
use crate::config::laws::Law;
use crate::paper::thresholds::{C9_WITHIN, TABLE1_CELL_WITHIN, TABLE1_PARTLY_RMS};
use crate::paper::{self, DISPLACEMENT_RATIO};

/// One row: a claim (or Table I), its verdict, and the number it rests on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerdictRow {
    /// `C1` ... `C8`, or `Table I`.
    pub id: &'static str,
    /// What the paper claims, in a few words.
    pub claim: &'static str,
    /// The verdict.
    pub verdict: Verdict,
    /// The measured number the verdict rests on, in words.
    pub measure: String,
}

/// The verdicts of one learner against its baseline, of one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerdictColumn {
    /// What the column is (the preset's name).
    pub label: String,
    /// The baseline's and the learner's laws.
    #[serde(skip)]
    pub laws: [Law; 2],
    /// C1-C8, then Table I.
    pub rows: Vec<VerdictRow>,
    /// C9, the learner against the least-energy bound ([`optimality_row`]);
    /// none where the bound was not computed.
    pub optimality: Option<VerdictRow>,
    /// Whether the runs are those of a credible arm showing the paper's
    /// phenomenon, as far as the runs themselves can tell (levels a and c,
    /// P1-P3; docs/fidelity.md); none where not judged.
    pub credibility: Option<CredibilityRow>,
}

/// The verdict table's last row: levels a and c and the phenomenon's
/// P1-P3, judged on the column's own runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CredibilityRow {
    /// Whether every one holds.
    pub holds: bool,
    /// What fails, each with its value and threshold, or that all hold.
    pub measure: String,
}

/// The credibility row's name and what it asks, in a few words.
pub const CREDIBILITY: (&str, &str) = (
    "credible",
    "a plausible, damped arm showing P1-P3, judged on these runs (convergence, robustness, settling: the assessment)",
);

/// The claims in a few words, in order (C1-C8, then Table I).
pub const CLAIMS: [(&str, &str); 9] = [
    ("C1", "PD's excursion falls short"),
    ("C2", "tacit learning corrects the path"),
    ("C3", "tacit's phase portraits close"),
    ("C4", "tacit's torque pairs align"),
    ("C5", "tacit's shoulder torque is much smaller"),
    ("C6", "tacit's energy falls below PD's"),
    ("C7", "tacit's excursion 25 % longer"),
    ("C8", "tacit cancels interaction torques"),
    ("Table I", "the energies of Table I"),
];

/// C9's name and what it asks, in a few words.
pub const OPTIMALITY: (&str, &str) = (
    "C9",
    "tacit learning finds energy-optimal solutions (the abstract)",
);

/// One controller's run against the least-energy bound of its task
/// (`batch::optimal`): its last cycle, and its first cycle's ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnergyGap {
    /// Its last cycle's RMS tracking error (m).
    pub rms_error_m: f64,
    /// Its last cycle's energy E (J).
    pub energy_j: f64,
    /// The least E the search found at that tracking error or less (J).
    pub bound_j: f64,
    /// Its first cycle's E over the bound at the first cycle's error: where
    /// its path over the run starts.
    pub first_ratio: f64,
}

impl EnergyGap {
    /// Its last cycle's E over the bound.
    pub fn ratio(&self) -> f64 {
        self.energy_j / self.bound_j
    }
}

/// C9 judged by a rule fixed with the bound (docs/extended.md, section
/// 9): **replicated** if the learner's last-cycle E is at most
/// 1 + [`C9_WITHIN`] times the least E found at its tracking error;
/// **partly** if not, but its ratio is below the baseline's (it sits
/// nearer the bound than the controller without learning); otherwise
/// **not replicated**; **not measured** without a last cycle or a bound.
pub fn optimality_row(
    laws: [Law; 2],
    baseline: Option<EnergyGap>,
    learner: Option<EnergyGap>,
) -> VerdictRow {
    let (b, l) = (laws[0].label(), laws[1].label());
    let (verdict, measure) = match learner.filter(|g| g.ratio().is_finite()) {
        None => (
            Verdict::NotMeasured,
            format!("no last cycle of {l}, or no bound at its error"),
        ),
        Some(g) => {
            let base = baseline.map(|g| g.ratio()).filter(|r| r.is_finite());
            let verdict = if g.ratio() <= 1.0 + C9_WITHIN {
                Verdict::Replicated
            } else if base.is_some_and(|r| g.ratio() < r) {
                Verdict::Partly
            } else {
                Verdict::NotReplicated
            };
            let mut m = format!(
                "{l}'s E {:.2}x the least found at its error ({:.2} J against {:.2} J at \
                 {:.3} m RMS; cycle 1: {:.2}x)",
                g.ratio(),
                g.energy_j,
                g.bound_j,
                g.rms_error_m,
                g.first_ratio
            );
            if let Some(r) = base {
                m += &format!(", {b}'s {r:.2}x");
            }
            (verdict, m)
        }
    };
    VerdictRow {
        id: OPTIMALITY.0,
        claim: OPTIMALITY.1,
        verdict,
        measure,
    }
}

/// Our Table I at the paper's times ([`paper::TABLE1`]'s rows, in order):
/// the baseline's and the learner's energy (J), where their runs reached
/// the time.
pub type Table1Cells = Vec<[Option<f64>; 2]>;

/// The verdict column of `judged` (C1-C7), `c8` and Table I's `cells`, all
/// of one configuration, labelled `label`.
pub fn column(label: &str, judged: &JudgedRuns, c8: &C8, cells: &Table1Cells) -> VerdictColumn {
    let laws = judged.laws;
    let mut out: Vec<VerdictRow> = judged
        .claims
        .iter()
        .zip(CLAIMS)
        .map(|(c, (id, claim))| VerdictRow {
            id,
            claim,
            verdict: c.verdict,
            measure: claim_measure(c, laws),
        })
        .collect();
    out.push(VerdictRow {
        id: CLAIMS[7].0,
        claim: CLAIMS[7].1,
        verdict: c8.verdict,
        measure: c8_measure(c8, laws),
    });
    let (verdict, measure) = table1_verdict(cells);
    out.push(VerdictRow {
        id: CLAIMS[8].0,
        claim: CLAIMS[8].1,
        verdict,
        measure,
    });
    VerdictColumn {
        label: label.to_string(),
        laws,
        rows: out,
        optimality: None,
        credibility: None,
    }
}

/// The comparison `i` of a claim, if measured.
fn cmp(c: &Claim, i: usize) -> Option<f64> {
    c.comparisons.get(i).and_then(|k| k.value)
}

/// The number a claim's verdict rests on, in words; for a claim not
/// measured, its reason (the window the runs lack).
fn claim_measure(c: &Claim, laws: [Law; 2]) -> String {
    if c.verdict == Verdict::NotMeasured {
        return c.reason.clone();
    }
    let (b, l) = (laws[0].label(), laws[1].label());
    let pct = |v: f64| format!("{:.0} %", 100.0 * v);
    let text = match c.id {
        "C1" => {
            cmp(c, 0).map(|f| format!("{b} reaches {:.1} % of the target's excursion", 100.0 * f))
        }
        "C2" => cmp(c, 0).zip(cmp(c, 1)).map(|(f, v)| {
            format!(
                "{l}'s last-cycle error {} of its first, {} of {b}'s",
                pct(f),
                pct(v)
            )
        }),
        "C3" => {
            let total = |side: fn(&super::claims::Quantity) -> Option<f64>| {
                c.quantities.iter().map(side).sum::<Option<f64>>()
            };
            total(|q| q.learner)
                .zip(total(|q| q.baseline))
                .map(|(t, p)| format!("self-intersections: {l} {t}, {b} {p}"))
        }
        "C4" => cmp(c, 0).zip(cmp(c, 1)).map(|(a, w)| {
            format!(
                "{l}'s alignment ratio {} (shoulder-elbow) and {} (wrist-elbow) of {b}'s",
                pct(a),
                pct(w)
            )
        }),
        "C5" => cmp(c, 0).map(|r| format!("{l}'s shoulder torque {} of {b}'s", pct(r))),
        "C6" => cmp(c, 0).zip(cmp(c, 2)).map(|(fall, end)| {
            format!(
                "{l}'s energy {:+.1} % from 10 s, ending at {} of {b}'s",
                100.0 * fall,
                pct(end)
            )
        }),
        "C7" => cmp(c, 0).map(|r| format!("{l} / {b} = {r:.3} (paper {DISPLACEMENT_RATIO})")),
        _ => None,
    };
    text.unwrap_or_else(|| "not measured".to_string())
}

/// C8's numbers in words: the cancellation corr(MUS, -INT) at the shoulder
/// and the elbow, the baseline's last cycle against the learner's first
/// and last.
fn c8_measure(c8: &C8, laws: [Law; 2]) -> String {
    if c8.verdict == Verdict::NotMeasured {
        return "not measured".to_string();
    }
    let (b, l) = (laws[0].label(), laws[1].label());
    let joint = |name: &str, [p, first, last]: [f64; 3]| {
        format!("{name} {b} {p:.2}, {l} {first:.2} to {last:.2}")
    };
    format!(
        "cancellation {}; {}",
        joint("shoulder", c8.cancellation[0]),
        joint("elbow", c8.cancellation[1])
    )
}

/// Table I judged against the paper's by a rule fixed with the verdict
/// table, before any of its columns was computed: **replicated** if every
/// cell (the baseline's energy against the paper's PD, the learner's
/// against the paper's tacit, at the paper's seven times) is within
/// [`TABLE1_CELL_WITHIN`] of the paper's value; **partly** if the RMS of the
/// cells' relative residuals is at most [`TABLE1_PARTLY_RMS`]; otherwise
/// **not replicated**; **not measured** when a cell is missing (the runs
/// lack its window), never judged on the cells that remain. Also the
/// measure in words: the RMS residual and the cells within, or the times
/// not measured.
pub fn table1_verdict(cells: &Table1Cells) -> (Verdict, String) {
    let mut residuals = Vec::new();
    for side in 0..2 {
        for (row, cell) in paper::TABLE1.iter().zip(cells) {
            let theirs = if side == 0 { row.1 } else { row.2 };
            residuals.push(cell[side].map(|e| (e - theirs) / theirs));
        }
    }
    let Some(r) = residuals
        .iter()
        .copied()
        .collect::<Option<Vec<f64>>>()
        .filter(|_| cells.len() >= paper::TABLE1.len())
    else {
        let missing: Vec<String> = paper::TABLE1
            .iter()
            .enumerate()
            .filter(|(i, _)| !cells.get(*i).is_some_and(|c| c.iter().all(Option::is_some)))
            .map(|(_, row)| format!("{}", row.0))
            .collect();
        return (
            Verdict::NotMeasured,
            format!(
                "no window ending at {} s in the runs: Table I is not judged on the rest",
                missing.join(", ")
            ),
        );
    };
    let rms = (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt();
    let within = r.iter().filter(|x| x.abs() <= TABLE1_CELL_WITHIN).count();
    let verdict = if within == r.len() {
        Verdict::Replicated
    } else if rms <= TABLE1_PARTLY_RMS {
        Verdict::Partly
    } else {
        Verdict::NotReplicated
    };
    let text = format!(
        "RMS residual {:.1} %, {within} of {} cells within {:.0} %",
        100.0 * rms,
        r.len(),
        100.0 * TABLE1_CELL_WITHIN
    );
    (verdict, text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(scale_pd: f64, scale_tacit: f64) -> Table1Cells {
        paper::TABLE1
            .iter()
            .map(|&(_, pd, tacit)| [Some(scale_pd * pd), Some(scale_tacit * tacit)])
            .collect()
    }

    #[test]
    fn the_table1_rule() {
        let v = |a, b| table1_verdict(&cells(a, b)).0;
        assert_eq!(v(1.0, 1.0), Verdict::Replicated);
        assert_eq!(v(1.04, 0.96), Verdict::Replicated);
        // 6 % off in every cell: none within 5 %, RMS 6 %.
        assert_eq!(v(1.06, 1.06), Verdict::Partly);
        assert_eq!(v(0.55, 0.55), Verdict::NotReplicated);
        let (verdict, text) = table1_verdict(&cells(0.5, 0.5));
        assert_eq!(verdict, Verdict::NotReplicated);
        assert_eq!(text, "RMS residual 50.0 %, 0 of 14 cells within 5 %");
        let mut short = cells(1.0, 1.0);
        short[6][1] = None;
        assert_eq!(table1_verdict(&short).0, Verdict::NotMeasured);
        assert_eq!(
            table1_verdict(&short).1,
            "no window ending at 60 s in the runs: Table I is not judged on the rest"
        );
        let (verdict, text) = table1_verdict(&short[..3].to_vec());
        assert_eq!(verdict, Verdict::NotMeasured);
        assert!(
            text.starts_with("no window ending at 30, 40, 50, 60 s"),
            "{text}"
        );
    }

    #[test]
    fn the_optimality_rule() {
        let gap = |energy_j: f64, bound_j: f64| EnergyGap {
            rms_error_m: 0.04,
            energy_j,
            bound_j,
            first_ratio: 2.0,
        };
        let laws = [Law::PD, Law::TACIT];
        let pd = Some(gap(10.0, 4.0));
        let judge = |learner| optimality_row(laws, pd, learner).verdict;
        assert_eq!(judge(Some(gap(4.2, 4.0))), Verdict::Replicated);
        assert_eq!(judge(Some(gap(4.4, 4.0))), Verdict::Replicated);
        assert_eq!(judge(Some(gap(4.5, 4.0))), Verdict::Partly);
        assert_eq!(judge(Some(gap(9.9, 4.0))), Verdict::Partly);
        assert_eq!(judge(Some(gap(10.5, 4.0))), Verdict::NotReplicated);
        // No bound found (NaN) or no cycle: not measured, never a verdict.
        assert_eq!(judge(Some(gap(9.9, f64::NAN))), Verdict::NotMeasured);
        assert_eq!(judge(None), Verdict::NotMeasured);
        // Without the baseline's ratio, only the bound itself can judge.
        let alone = optimality_row(laws, None, Some(gap(9.9, 4.0)));
        assert_eq!(alone.verdict, Verdict::NotReplicated);
        let row = optimality_row(laws, pd, Some(gap(9.0, 4.0)));
        assert_eq!(row.id, "C9");
        assert!(
            row.measure.contains("2.25x") && row.measure.contains("PD's 2.50x"),
            "{}",
            row.measure
        );
    }
}
