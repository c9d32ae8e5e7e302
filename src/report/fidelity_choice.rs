//! The third pass's sections of fidelity.md (issue 33): the chosen point by
//! the declared order and what it fails, the best point per regime at each
//! tier, P2's trade-off with the tracking rule (a table and a figure), and
//! the mass sensitivity at the chosen point.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::fidelity_map::claims_of;
use super::figures::{write_tradeoff_figure, TradeoffFigurePoint};
use super::format::format_percent as rms_pct;
use super::WriteError;
use crate::batch::fidelity::objective::Objective;
use crate::batch::fidelity::standing::Standing;
use crate::batch::fidelity::tradeoff::{self, Band};
use crate::batch::fidelity::{map, Study};
use crate::config::PlausibilityConfig;
use crate::study::criteria::rules;

/// Level a's tracking cap (m) of `study`'s base: the allowed fraction of
/// the target's 0.4-m excursion (docs/fidelity.md).
fn tracking_cap_m(study: &Study) -> f64 {
    study.candidates.first().map_or_else(
        || PlausibilityConfig::default().max_rms_error_fraction * 0.4,
        |c| c.config.plausibility.max_rms_error_fraction * 2.0 * c.config.target.amplitude,
    )
}

/// What a standing fails, with each shortfall: `P2 (0.22), robust (0.12)`.
pub(super) fn failures(standing: &Standing) -> String {
    let f: Vec<String> = standing
        .tiers
        .iter()
        .filter(|t| !t.holds)
        .map(|t| format!("{} ({:.2})", t.name, t.shortfall))
        .collect();
    if f.is_empty() {
        "nothing".into()
    } else {
        f.join(", ")
    }
}

/// The declared order and the chosen point's place in it.
pub(super) fn choice_section(s: &mut String, study: &Study) {
    let Some(c) = study.chosen.map(|i| &study.candidates[i]) else {
        *s += "## The chosen point\n\nNothing was shortlisted: no point ran to the end.\n\n";
        return;
    };
    let st = &c.standing;
    let _ = writeln!(
        s,
        "## The chosen point\n\nThe third pass's rule (docs/fidelity.md, declared before this \
         study was run): the shortlisted point first in the declared order, whatever it fails. \
         The order: fewest of the nine tests failed on {} (plausible, converged, engines agree, \
         robust, settles, damped, P1, P2, P3), each failure weighted by its shortfall in \
         [0, 1]; then more claims replicated; then Table I's RMS residual. Shortlist #{} is \
         first. It {}: it fails {}. Claims replicated: {}; Table I RMS {}. Its configuration \
         is chosen.toml.\n",
        study.confirm,
        study.chosen.map_or(0, |i| i + 1),
        if st.passes_all() {
            "passes every test"
        } else {
            "does not pass every test"
        },
        failures(st),
        claims_of(&c.confirmed),
        rms_pct(st.table_rms),
    );
}

/// Per regime, how many of the search's points pass each tier of
/// `credible first` in turn (levels a and c, then P1, P3 and P2), and the
/// best Table I RMS among them: where the credible points are.
pub(super) fn tiers_table(s: &mut String, study: &Study) {
    *s += "## Per regime: the best point at each tier\n\nThe map's points (the default energy \
          reading, runs that ended, on the search engine), per regime, passing each tier in \
          turn; each cell: how many, and the best Table I RMS among them.\n\n\
          | regime | plausible | and damped | and P1 | and P3 | and P2 | best by `credible first` (failed tiers) |\n\
          |---|---:|---:|---:|---:|---:|---|\n";
    let credible = Objective::credible();
    for (ri, r) in study.regimes.iter().enumerate() {
        let pts: Vec<_> = study
            .points
            .iter()
            .filter(|p| p.regime == ri && map::on_map(p))
            .collect();
        let mut cells = Vec::new();
        let tests: [fn(&crate::batch::fidelity::Scored) -> bool; 5] = [
            |x| x.plausible,
            |x| x.damped(),
            |x| x.phenomenon[0],
            |x| x.phenomenon[2],
            |x| x.phenomenon[1],
        ];
        for k in 1..=tests.len() {
            let passing: Vec<_> = pts
                .iter()
                .filter(|p| tests[..k].iter().all(|t| t(&p.scored)))
                .collect();
            let best = passing
                .iter()
                .map(|p| p.scored.table_rms())
                .filter(|x| x.is_finite())
                .reduce(f64::min);
            cells.push(match best {
                Some(b) => format!("{} ({})", passing.len(), rms_pct(b)),
                None => passing.len().to_string(),
            });
        }
        let best = pts.iter().min_by(|a, b| {
            a.scored
                .value(&credible)
                .total_cmp(&b.scored.value(&credible))
        });
        let failed = best.map_or("-".into(), |p| {
            let names = ["plausible", "damped", "P1", "P2", "P3"];
            let f: Vec<&str> = p
                .scored
                .tiers()
                .iter()
                .zip(names)
                .filter(|((holds, _), _)| !holds)
                .map(|(_, n)| n)
                .collect();
            if f.is_empty() {
                "none".into()
            } else {
                f.join(", ")
            }
        });
        let _ = writeln!(s, "| {} | {} | {failed} |", r.name(), cells.join(" | "));
    }
    s.push('\n');
}

fn band_name(b: &Band) -> String {
    if b.hi_m.is_infinite() {
        format!("{:.2} m or more", b.lo_m)
    } else {
        format!("{:.2}-{:.2} m", b.lo_m, b.hi_m)
    }
}

/// P2's trade-off: the bands' table, what it asks of an arm, and the
/// figure.
pub(super) fn tradeoff_section(s: &mut String, study: &Study, figure: &str) {
    let bands = tradeoff::bands(&study.points);
    let cap = tracking_cap_m(study);
    let _ = writeln!(
        s,
        "## P2 against tracking: a measured trade-off\n\nThe map's points whose range of \
         motion is within the human ranges, whose closed loop is damped (level c) and whose PD \
         path is bent (P1), by PD's last-cycle RMS tracking error: the least bend ratio \
         (tacit's last-cycle bend over PD's; P2 asks at most {}). Level a caps the error at \
         {cap:.2} m; here it is the axis, not a filter. On the search engine.\n\n\
         | PD's RMS error | points | least bend ratio | points with ratio <= {} | points with P2 in full |\n|---|---:|---:|---:|---:|",
        rules::CORRECTED_CURVATURE_FRACTION,
        rules::CORRECTED_CURVATURE_FRACTION,
    );
    for b in &bands {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            band_name(b),
            b.points,
            b.best_bend_ratio.map_or("-".into(), |r| format!("{r:.3}")),
            b.corrected,
            b.p2
        );
    }
    let sum = tradeoff::summary(&bands, cap);
    let from = |m: Option<f64>| {
        m.map_or("in no band".into(), |m| {
            format!("from the band at {m:.2} m")
        })
    };
    let _ = writeln!(
        s,
        "\nWhat \"the trajectory is being corrected in time\" (P2) asks of an arm here: P2 in \
         full (C2 replicated, the ratio at most {} and the bend below tacit's first cycle's) \
         was found {} of PD's error; a ratio of at most {} alone {}; within level a's \
         {cap:.2} m the least ratio found is {}. A statement about the points evaluated, with \
         the search's budget and power above.\n\n![P2 against tracking]({figure})\n",
        rules::CORRECTED_CURVATURE_FRACTION,
        from(sum.first_p2_m),
        rules::CORRECTED_CURVATURE_FRACTION,
        from(sum.first_corrected_m),
        sum.best_within_cap
            .map_or("-".into(), |r| format!("{r:.3}")),
    );
}

/// The trade-off figure, `dir/p2_tradeoff.png` and `.svg`.
pub(super) fn tradeoff_figure(dir: &Path, study: &Study) -> Result<Vec<PathBuf>, WriteError> {
    let points: Vec<TradeoffFigurePoint> = tradeoff::tradeoff_points(&study.points)
        .iter()
        .map(|p| TradeoffFigurePoint {
            pd_rms_m: p.pd_rms_m,
            bend_ratio: p.bend_ratio,
        })
        .collect();
    let bands: Vec<(f64, f64, f64)> = tradeoff::bands(&study.points)
        .iter()
        .filter_map(|b| b.best_bend_ratio.map(|r| (b.lo_m, b.hi_m, r)))
        .collect();
    let chosen = study.chosen.and_then(|i| {
        let c = &study.candidates[i].confirmed;
        c.pd_last_rms_m.map(|m| TradeoffFigurePoint {
            pd_rms_m: m,
            bend_ratio: c.bend_ratio,
        })
    });
    Ok(write_tradeoff_figure(
        &points,
        &bands,
        chosen,
        tracking_cap_m(study),
        rules::CORRECTED_CURVATURE_FRACTION,
        &dir.join("p2_tradeoff"),
    )?)
}

/// The mass sensitivity at the chosen point.
pub(super) fn mass_section(s: &mut String, study: &Study) {
    if study.mass_sensitivity.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "## Mass sensitivity at the chosen point\n\nThe chosen point run again on {} with \
         `arm.mass_scale` set to each value, its gains and everything else kept: a \
         sensitivity, not a fit (nothing was searched or selected on it). The paper's sentence \
         \"the value of 30 percent of the above mass was used\" reads as 0.3 (M1, the literal \
         reading) or as the masses reduced by 30 %, 0.7 (M2).\n\n\
         | mass scale | Table I RMS | PD E at 60 s (J) | tacit E at 60 s (J) | plausible | worst joint beyond its range (deg) | PD last-cycle RMS error (m) | damped | P1-P3 | claims replicated |\n\
         |---:|---:|---:|---:|---|---:|---:|---|---|---|",
        study.confirm
    );
    for m in &study.mass_sensitivity {
        let x = &m.scored;
        let j = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2}"));
        let criteria: Vec<&str> = ["P1", "P2", "P3"]
            .iter()
            .zip(x.phenomenon)
            .filter(|(_, h)| *h)
            .map(|(n, _)| *n)
            .collect();
        let _ = writeln!(
            s,
            "| {:.1} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} |",
            m.mass_scale,
            rms_pct(x.table_rms()),
            j(m.last_cells_j[0]),
            j(m.last_cells_j[1]),
            if x.plausible { "yes" } else { "no" },
            (-x.range_margin_deg).max(0.0),
            x.pd_last_rms_m.map_or("-".into(), |v| format!("{v:.3}")),
            if x.damped() { "yes" } else { "no" },
            if criteria.is_empty() {
                "none".to_string()
            } else {
                criteria.join(", ")
            },
            m.error
                .as_deref()
                .map_or_else(|| claims_of(x), |e| format!("failed: {e}")),
        );
    }
    s.push('\n');
}
