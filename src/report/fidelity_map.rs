//! The fidelity study's map and points as fidelity.md's last sections and
//! points.csv: how many evaluated points satisfy each property, the
//! combinations and pairs found together, and every point's numbers.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::format::format_percent as rms_pct;
use super::WriteError;
use crate::batch::fidelity::map::{self, Map, PROPERTIES};
use crate::batch::fidelity::objective::RATIO;
use crate::batch::fidelity::{point_config, Reading, Scored, Study};
use crate::config::Config;
use crate::io::write_csv;
use crate::paper;

/// The claims `s` replicates: `C2 C4`, or `none`.
pub(super) fn claims_of(s: &Scored) -> String {
    let r: Vec<String> = s
        .replicated()
        .iter()
        .enumerate()
        .filter(|(_, r)| **r)
        .map(|(i, _)| format!("C{}", i + 1))
        .collect();
    if r.is_empty() {
        "none".into()
    } else {
        r.join(" ")
    }
}

/// The compatibility map ([`map`]): the figure, how many points satisfy
/// each property, and the combinations of properties found together.
pub(super) fn compatibility_map(s: &mut String, m: &Map, figure: &str) {
    *s += "## Compatibility map\n\n";
    let _ = writeln!(
        s,
        "Over the {} evaluated points whose runs completed, read with the default energy \
         reading (one point = one configuration and integral mode = one pair of runs): which \
         properties hold together (Table I within {:.0} % in every cell, each claim replicated, \
         plausible (level a), every mode of the linearised closed loop damped (level c), the \
         phenomenon's P1, P2, P3). Learning settling (level b), robustness, convergence and \
         agreement are measured on the shortlist only (above).\n\n![compatibility]({figure})\n",
        m.points,
        100.0 * map::TABLE_TOLERANCE
    );
    *s += "| property | points |\n|---|---:|\n";
    for (n, c) in PROPERTIES.iter().zip(&m.counts) {
        let _ = writeln!(s, "| {n} | {c} |");
    }
    *s += "\nThe combinations found, most properties first (maximal: no found combination contains it):\n\n";
    *s += "| properties | points | best Table I RMS | maximal |\n|---|---:|---:|---|\n";
    for c in m.combinations.iter().take(25) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            if c.names.is_empty() {
                "none".to_string()
            } else {
                c.names.join(", ")
            },
            c.points,
            rms_pct(c.best_table_rms),
            if c.maximal { "yes" } else { "" }
        );
    }
}

/// The map's pairs: how many points satisfy each pair of properties, and
/// the pairs never satisfied together.
pub(super) fn map_pairs(s: &mut String, m: &Map) {
    *s += "\nPoints satisfying both of each pair:\n\n| |";
    for n in PROPERTIES {
        let _ = write!(s, " {n} |");
    }
    *s += "\n|---|";
    *s += &"---:|".repeat(PROPERTIES.len());
    s.push('\n');
    for (i, n) in PROPERTIES.iter().enumerate() {
        let _ = write!(s, "| {n} |");
        for j in 0..PROPERTIES.len() {
            let _ = write!(s, " {} |", m.pairs[i][j]);
        }
        s.push('\n');
    }
    if m.never_together.is_empty() {
        *s += "\nEvery pair of properties that some point satisfies is satisfied together by some point.\n";
    } else {
        *s += "\nNever satisfied together (each by some point, never both): ";
        *s += &m
            .never_together
            .iter()
            .map(|(a, b)| format!("{a} & {b}"))
            .collect::<Vec<_>>()
            .join("; ");
        *s += ".\n";
    }
}

/// points.csv: every evaluated point, its gains, scores and margins.
pub(super) fn points_csv(dir: &Path, study: &Study, base: &Config) -> Result<PathBuf, WriteError> {
    let points_csv = dir.join("points.csv");
    write_csv(&points_csv, |w| {
        let mut header = vec![
            "regime".to_string(),
            "reading".into(),
            "phase".into(),
            "k".into(),
        ];
        for g in ["a", "b", "c"] {
            header.extend((0..base.arm.segments.len()).map(|i| format!("{g}{i}")));
        }
        header.extend(
            [
                "completed",
                "objective",
                "table1_rms",
                "table1_max_abs",
                "ratio",
            ]
            .map(String::from),
        );
        header.extend((1..=7).map(|i| format!("margin_c{i}")));
        header.extend(
            [
                "replicated",
                "plausible",
                "violation",
                "range_margin_deg",
                "pd_last_rms_m",
                "feedback_share",
                "least_damping",
                "pd_bend",
                "learned_dynamic",
                "bend_ratio",
                "p1",
                "p2",
                "p3",
            ]
            .map(String::from),
        );
        w.write_record(&header)?;
        for p in &study.points {
            let c = point_config(base, study, p);
            let mut row = vec![
                study.regimes[p.regime].name(),
                Reading::ALL[p.reading].name(),
                format!("{:?}", p.phase).to_lowercase(),
                format!("{}", c.controller.k),
            ];
            for v in [&c.controller.a, &c.controller.b, &c.controller.c] {
                row.extend(v.iter().map(|x| format!("{x}")));
            }
            let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
            row.push(format!("{}", !p.scored.failed));
            row.push(format!("{}", p.value));
            row.push(format!("{}", p.scored.table_rms()));
            let max_abs = p.scored.residuals[..RATIO]
                .iter()
                .map(|r| r.map_or(f64::INFINITY, f64::abs))
                .fold(0.0, f64::max);
            row.push(format!("{max_abs}"));
            row.push(opt(
                p.scored.residuals[RATIO].map(|r| (1.0 + r) * paper::DISPLACEMENT_RATIO)
            ));
            row.extend(p.scored.margins.0.iter().map(|m| opt(*m)));
            row.push(claims_of(&p.scored));
            row.push(format!("{}", p.scored.plausible));
            row.push(format!("{}", p.scored.violation));
            row.push(format!("{}", p.scored.range_margin_deg));
            row.push(opt(p.scored.pd_last_rms_m));
            row.push(opt(p.scored.share));
            let finite = |x: f64| opt(Some(x).filter(|x| x.is_finite()));
            row.push(finite(p.scored.least_damping));
            row.push(finite(p.scored.pd_bend));
            row.push(finite(p.scored.learned_dynamic));
            row.push(finite(p.scored.bend_ratio));
            row.extend(p.scored.phenomenon.iter().map(|h| format!("{h}")));
            w.write_record(&row)?;
        }
        Ok(())
    })?;
    Ok(points_csv)
}
