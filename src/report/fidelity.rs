//! The fidelity study's files: fidelity.md (the account), study.json (every
//! number but the points), points.csv (every evaluated point), chosen.toml
//! (or best.toml when no point is credible), and the compatibility figure.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::assessment_md::assessment_markdown;
use super::fidelity_choice::{
    choice_section, failures, mass_section, tiers_table, tradeoff_figure, tradeoff_section,
};
use super::fidelity_map::{claims_of, compatibility_map, map_pairs, points_csv};
use super::figures::{write_compatibility_figure, CompatibilityPoint};
use super::format::{format_change as pct, format_percent as rms_pct};
use super::provenance::Provenance;
use super::WriteError;
use crate::batch::fidelity::map::{self, Map};
use crate::batch::fidelity::objective::{residual_name, RATIO};
use crate::batch::fidelity::{self, Fold, Reading, Scored, Study};
use crate::config::Config;
use crate::io::write_atomic;
use crate::paper;
use crate::paper::JOURNAL_FEEDBACK_SHARE as JOURNAL_SHARE;
use crate::study::assess::Assessment;

fn gains(c: &Config) -> String {
    let v = |x: &[f64]| {
        x.iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let g = &c.controller;
    format!(
        "k = {} N/m, A = [{}] N m/rad, B = [{}] N m s/rad, C = [{}] 1/s",
        g.k,
        v(&g.a),
        v(&g.b),
        v(&g.c)
    )
}

#[derive(Serialize)]
struct StudyFile<'a> {
    seed: u64,
    engine: String,
    confirm: String,
    regimes: &'a [fidelity::Regime],
    parameters: &'a [Vec<String>],
    points: usize,
    runs: usize,
    candidates: &'a [fidelity::Candidate],
    chosen: Option<usize>,
    first_pass_choice: Option<usize>,
    power: &'a fidelity::Power,
    folds: &'a [Fold],
    mass_sensitivity: &'a [fidelity::MassPoint],
    map: &'a Map,
}

fn fold_rows(s: &mut String, folds: &[Fold], full: Option<&Scored>) {
    s.push_str(
        "| fit | predicts | paper | in-sample fit's residual | predicted residual (search) | predicted residual (confirmed) |\n\
         |---|---|---:|---:|---:|---:|\n",
    );
    for f in folds.iter().skip(1) {
        let i = f.held_out[0];
        let paper_value = match i {
            RATIO => paper::DISPLACEMENT_RATIO,
            i if i < 7 => paper::TABLE1[i].1,
            i => paper::TABLE1[i - 7].2,
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            f.objective.name,
            residual_name(i),
            paper_value,
            pct(full.and_then(|x| x.residuals[i])),
            pct(f.search.residuals[i]),
            pct(f.confirmed.residuals[i]),
        );
    }
    s.push('\n');
}

fn held_rms(s: &Scored, idx: &[usize]) -> f64 {
    crate::analysis::stats::rms_of_residuals(
        &idx.iter().map(|&i| s.residuals[i]).collect::<Vec<_>>(),
    )
}

/// fidelity.md: its sections in order.
fn markdown(study: &Study, m: &Map, figure: &str) -> String {
    let mut s = String::new();
    intro(&mut s, study);
    regime_bests_table(&mut s, study);
    table_only_table(&mut s, study);
    shortlist_table(&mut s, study);
    let reported = study.chosen;
    choice_section(&mut s, study);
    reported_point(&mut s, study, reported);
    if !study.folds.is_empty() {
        let full = reported.map(|i| &study.candidates[i].confirmed);
        out_of_sample(&mut s, study, full);
        leave_one_out(&mut s, study, full);
    }
    tiers_table(&mut s, study);
    tradeoff_section(&mut s, study, "p2_tradeoff.png");
    mass_section(&mut s, study);
    compatibility_map(&mut s, m, figure);
    map_pairs(&mut s, m);
    s
}

/// The title and what was searched: how many points, on which engines,
/// with which seed, and the objective (fixed before the search).
fn intro(s: &mut String, study: &Study) {
    *s += "# Fidelity study\n\n";
    let _ = writeln!(
        s,
        "A search for a credible regime of the paper's experiment (docs/fidelity.md): {} points \
         (configuration and reading) evaluated on the {} engine, seed {}, {} of them to the end \
         (the others were abandoned at the search's limits, 1000 J per cycle or a full turn, or \
         failed); {} runs started in all; every reported point confirmed on {}. The full \
         objective (fixed before the first pass): the mean squared relative residual of \
         Table I's 14 cells and the displacement ratio, plus {} x the sum of the claims' squared \
         negative margins; implausible points are pushed out and never chosen. The second \
         pass's objective, `credible first` (fixed before its search), puts credibility and the \
         phenomenon first: each of plausible (level a), damped (level c), P1, P2 and P3 that \
         fails costs {} plus {} x its shortfall, and the full objective's terms, capped at {}, \
         come after. The phases: the random phase, Nelder-Mead on the full objective and on \
         Table I alone, and CMA-ES with IPOP restarts on `credible first` ({} evaluations per \
         regime and integral mode with shared gains, {} per joint, from the best point so far; \
         the tiers do not depend on the energy reading). The chosen point (the third pass's \
         rule) is the shortlisted point first in the declared order on {}, whatever it fails: \
         see The chosen point below.\n",
        study.points.len(),
        study.engine,
        study.seed,
        study.points.iter().filter(|p| !p.scored.failed).count(),
        study.runs,
        study.confirm,
        fidelity::objective::CLAIM_WEIGHT,
        fidelity::objective::TIER,
        fidelity::objective::TIER_SLOPE,
        fidelity::objective::LEVEL_CAP,
        study.power.budgets[0],
        study.power.budgets[1],
        study.confirm,
    );
    power_section(s, study);
}

/// The power test: how often a search of the global phase's budget reached
/// a target planted at a known point.
fn power_section(s: &mut String, study: &Study) {
    let p = &study.power;
    if p.trials.is_empty() {
        return;
    }
    *s += "\n## Power of the search

Targets planted at known points: each the Table I cells \
          and displacement ratio of a point drawn uniformly in a 1-ms regime's bounds, then \
          searched for with the study's effort for one objective, knowing nothing of the point: \
          from the random phase's best point for the target, Nelder-Mead with the local phase's \
          budget, then CMA-ES with the global phase's. Reached: a point within \
          ";
    let _ = writeln!(
        s,
        "{:.0} % RMS of the planted cells.\n\n| regime | trial | evaluations | best RMS | reached |\n|---|---:|---:|---:|---|",
        100.0 * fidelity::PLANTED_TOLERANCE
    );
    for (j, t) in p.trials.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            study.regimes[t.regime].name(),
            j + 1,
            t.evals,
            rms_pct(t.best_rms),
            super::format::yes_or_bold_no(t.reached)
        );
    }
    for per_joint in [false, true] {
        let (hit, n) = p.reached(&study.regimes, per_joint);
        if n > 0 {
            let _ = writeln!(
                s,
                "\n{}: {hit} of {n} planted targets reached.",
                if per_joint {
                    "Per-joint gains"
                } else {
                    "Shared gains"
                }
            );
        }
    }
    s.push('\n');
}

/// One row of the per-regime tables for point `i` in regime `ri`: the
/// regime's name, the `lead` cells, the point's Table I RMS, ratio, claims
/// replicated and plausibility, the `tail` cells, and its Table I RMS on
/// the confirmation engine ([`Study::reported`]).
fn best_row(study: &Study, ri: usize, i: usize, lead: &[String], tail: &[String]) -> String {
    let p = &study.points[i].scored;
    let mut cells = vec![study.regimes[ri].name()];
    cells.extend_from_slice(lead);
    cells.extend([
        rms_pct(p.table_rms()),
        p.residuals[RATIO].map_or("-".into(), |x| {
            format!("{:.3}", (1.0 + x) * paper::DISPLACEMENT_RATIO)
        }),
        claims_of(p),
        (if p.plausible { "yes" } else { "no" }).to_string(),
    ]);
    cells.extend_from_slice(tail);
    cells.push(
        study
            .reported
            .get(&i)
            .map_or("-".into(), |c| rms_pct(c.table_rms())),
    );
    format!("| {} |", cells.join(" | "))
}

/// The best point of each regime and reading for the full objective
/// ([`fidelity::regime_bests`]), found on the search engine.
fn regime_bests_table(s: &mut String, study: &Study) {
    let _ = writeln!(
        s,
        "## Best point per regime and reading\n\nFound on the {} engine; each point run \
         again on {} (its Table I RMS there in the last column).\n",
        study.engine, study.confirm
    );
    let _ = writeln!(
        s,
        "| regime | reading | objective | Table I RMS | ratio | claims replicated | plausible | Table I RMS on {} |\n|---|---|---:|---:|---:|---|---|---:|",
        study.confirm
    );
    for (ri, k, i) in fidelity::regime_bests(study) {
        let lead = [
            Reading::ALL[k].name(),
            format!("{:.4}", study.points[i].value),
        ];
        let _ = writeln!(s, "{}", best_row(study, ri, i, &lead, &[]));
    }
}

/// The best point of each regime and integral mode for Table I alone
/// ([`fidelity::table_only_bests`]: what `reach calibrate` fits), and what
/// else holds there.
fn table_only_table(s: &mut String, study: &Study) {
    let _ = writeln!(
        s,
        "\n## Table I alone\n\nThe best point of each regime for Table I and the ratio alone \
         (no claims, no plausibility: what `reach calibrate` fits), under the default energy \
         reading, and what else holds there; found on the {} engine, run again on {}.\n",
        study.engine, study.confirm
    );
    let _ = writeln!(
        s,
        "| regime | integral | Table I RMS | ratio | claims replicated | plausible | worst joint beyond its range (deg) | PD last-cycle RMS error (m) | Table I RMS on {} |\n|---|---|---:|---:|---|---|---:|---:|---:|",
        study.confirm
    );
    for (ri, k, i) in fidelity::table_only_bests(study) {
        let p = &study.points[i].scored;
        let integral = match Reading::ALL[k].integral {
            crate::sim::control::IntegralMode::Feedback => "feedback",
            crate::sim::control::IntegralMode::Output => "output",
        };
        let tail = [
            format!("{:.1}", (-p.range_margin_deg).max(0.0)),
            p.pd_last_rms_m.map_or("-".into(), |x| format!("{x:.3}")),
        ];
        let _ = writeln!(s, "{}", best_row(study, ri, i, &[integral.into()], &tail));
    }
}

/// The shortlist as the confirmation engine assessed it, best confirmed
/// objective first, with each test it passes or fails.
fn shortlist_table(s: &mut String, study: &Study) {
    *s += "\n## Shortlist, assessed on the confirmation engine\n\nIn the declared order \
          (The chosen point, below): failed tests with their shortfalls, then claims, then \
          Table I.\n\n";
    *s += "| # | regime | reading | fails (shortfall) | credible first | Table I RMS | claims replicated | plausible (level a) | settles (level b) | damped (level c) | P1-P3 | converged | engines agree | robust | feedback share |\n|---:|---|---|---|---:|---:|---|---|---|---|---|---|---|---|---:|\n";
    use super::format::yes_or_bold_no as yes;
    for (i, c) in study.candidates.iter().enumerate() {
        let p = &study.points[c.point];
        let (pl, cv, ag, rb) = c
            .assessment
            .as_ref()
            .map_or((false, false, false, false), |a| {
                (a.plausible, a.converged, a.agrees, a.robust)
            });
        let (settles, damped) = c
            .assessment
            .as_ref()
            .map_or((false, false), |a| (a.level_settles, a.level_damped));
        let criteria: String = ["P1", "P2", "P3"]
            .iter()
            .zip(c.confirmed.phenomenon)
            .filter(|(_, h)| *h)
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            i + 1,
            study.regimes[p.regime].name(),
            Reading::ALL[p.reading].name(),
            failures(&c.standing),
            c.credible_value,
            rms_pct(c.confirmed.table_rms()),
            claims_of(&c.confirmed),
            yes(pl),
            yes(settles),
            yes(damped),
            if criteria.is_empty() {
                "none"
            } else {
                &criteria
            },
            yes(cv),
            yes(ag),
            yes(rb),
            c.confirmed
                .share
                .map_or("-".into(), |x| format!("{:.1} %", 100.0 * x)),
        );
    }
    s.push('\n');
}

/// The first pass's choice beside the chosen point, then the `reported`
/// (chosen) point's gains and its full assessment.
fn reported_point(s: &mut String, study: &Study, reported: Option<usize>) {
    match study.first_pass_choice {
        Some(i) => {
            let c = &study.candidates[i];
            let _ = writeln!(
                s,
                "The first pass's rule (the best full objective among the plausible, converged, \
                 agreeing and robust, levels and phenomenon not asked) picks shortlist #{}: {}; \
                 control period {} s; Table I RMS {}; it fails {}.\n",
                i + 1,
                gains(&c.config),
                c.config.sim.control_period,
                rms_pct(c.confirmed.table_rms()),
                failures(&c.standing)
            );
        }
        None => *s += "No shortlisted point passes the first pass's rules.\n\n",
    }
    if let Some(i) = reported {
        let c = &study.candidates[i];
        let _ = writeln!(
            s,
            "The chosen point: {}; control period {} s ({} sub-steps); reading {}.\n",
            gains(&c.config),
            c.config.sim.control_period,
            c.config.sim.substeps,
            Reading::ALL[study.points[c.point].reading].name()
        );
        if let Ok(a) = &c.assessment {
            *s += &assessment_markdown(a, 3);
        }
    }
}

/// How the out-of-sample fits were made, and the first of them: PD's
/// column and the ratio fitted, tacit's column predicted, against the
/// `full` fit (the reported point's confirmed scores), which saw it.
fn out_of_sample(s: &mut String, study: &Study, full: Option<&Scored>) {
    *s += "## Out of sample\n\nEach fit below is a search of its own (Nelder-Mead from the best \
          random-phase point of the same regime and reading for its objective: no point a \
          search fitted to the held-out numbers), on the search engine; its point is then \
          run on the confirmation engine. The in-sample column is the full \
          fit's residual for the same cell, which saw it.\n\n";
    let f0 = &study.folds[0];
    let tacit: Vec<usize> = (7..14).collect();
    let fitted: Vec<usize> = f0.objective.residuals.clone();
    let _ = writeln!(
        s,
        "**PD's column and the ratio fitted, tacit's column predicted.** Fitted residuals: \
         RMS {} (confirmed {}). Predicted tacit column: RMS {} (confirmed {}); the full fit, \
         which saw it, has {}.\n",
        rms_pct(held_rms(&f0.search, &fitted)),
        rms_pct(held_rms(&f0.confirmed, &fitted)),
        rms_pct(held_rms(&f0.search, &tacit)),
        rms_pct(held_rms(&f0.confirmed, &tacit)),
        full.map_or("-".into(), |f| rms_pct(held_rms(f, &tacit))),
    );
}

/// The leave-one-out fits, each against the `full` fit's residual for the
/// cell it predicts, their RMS, and the feedback share, which no fit saw.
fn leave_one_out(s: &mut String, study: &Study, full: Option<&Scored>) {
    *s += "**Leave one out.**\n\n";
    fold_rows(s, &study.folds, full);
    let preds: Vec<Option<f64>> = study
        .folds
        .iter()
        .skip(1)
        .map(|f| f.confirmed.residuals[f.held_out[0]])
        .collect();
    let _ = writeln!(
        s,
        "Leave-one-out RMS of the predicted residuals (confirmed): {}; of the in-sample \
         residuals: {}.\n",
        rms_pct(crate::analysis::stats::rms_of_residuals(&preds)),
        full.map_or("-".into(), |f| rms_pct(
            crate::analysis::stats::rms_of_residuals(&f.residuals)
        )),
    );
    if let Some(f) = full {
        let _ = writeln!(
            s,
            "**Feedback share**, fitted by nobody: {} in the last cycle, against the \
             journal follow-up's {:.0} % with no load at the hand.\n",
            f.share
                .map_or("-".into(), |x| format!("{:.1} %", 100.0 * x)),
            100.0 * JOURNAL_SHARE
        );
    }
}

/// Writes the study's files into `dir` (which must exist); returns them.
/// fidelity.md ends with the results' [`Provenance`].
///
/// # Errors
///
/// A [`WriteError`] naming the file.
pub fn write(dir: &Path, study: &Study, base: &Config) -> Result<Vec<PathBuf>, WriteError> {
    let m = map::map(&study.points);
    let mut files = vec![points_csv(dir, study, base)?];
    files.extend(compatibility_figure(dir, study)?);
    files.extend(tradeoff_figure(dir, study)?);
    files.extend(reported_toml(dir, study)?);
    files.push(study_json(dir, study, &m)?);
    let md = markdown(study, &m, "compatibility.png") + &Provenance::current()?.markdown_line();
    let path = dir.join("fidelity.md");
    write_atomic(&path, md.as_bytes())?;
    files.push(path);
    Ok(files)
}

/// The compatibility figure (PNG and SVG): the points on the map, the
/// chosen one marked.
fn compatibility_figure(dir: &Path, study: &Study) -> Result<Vec<PathBuf>, WriteError> {
    let point = |s: &Scored| CompatibilityPoint {
        claims: s.replicated().iter().filter(|r| **r).count(),
        table_rms: s.table_rms(),
        plausible: s.plausible,
        credible_with_phenomenon: s.plausible && s.damped() && s.phenomenon.iter().all(|h| *h),
    };
    let pts: Vec<CompatibilityPoint> = study
        .points
        .iter()
        .filter(|p| map::on_map(p))
        .map(|p| point(&p.scored))
        .collect();
    let chosen = study.chosen.map(|i| point(&study.candidates[i].confirmed));
    Ok(write_compatibility_figure(
        &pts,
        chosen,
        &dir.join("compatibility"),
    )?)
}

/// chosen.toml (the chosen point); nothing without a shortlist.
fn reported_toml(dir: &Path, study: &Study) -> Result<Option<PathBuf>, WriteError> {
    if let Some(i) = study.chosen {
        let path = dir.join("chosen.toml");
        write_atomic(&path, study.candidates[i].config.to_toml().as_bytes())?;
        return Ok(Some(path));
    }
    Ok(None)
}

/// study.json: every number of the study.
fn study_json(dir: &Path, study: &Study, m: &Map) -> Result<PathBuf, WriteError> {
    let file = StudyFile {
        seed: study.seed,
        engine: study.engine.to_string(),
        confirm: study.confirm.to_string(),
        regimes: &study.regimes,
        parameters: &study.parameters,
        points: study.points.len(),
        runs: study.runs,
        candidates: &study.candidates,
        chosen: study.chosen,
        first_pass_choice: study.first_pass_choice,
        power: &study.power,
        folds: &study.folds,
        mass_sensitivity: &study.mass_sensitivity,
        map: m,
    };
    let mut json = serde_json::to_vec_pretty(&file).expect("the study serialises");
    json.push(b'\n');
    let path = dir.join("study.json");
    write_atomic(&path, &json)?;
    Ok(path)
}

/// The assessment of the chosen point, if any.
pub fn chosen_assessment(study: &Study) -> Option<&Assessment> {
    study
        .chosen
        .and_then(|i| study.candidates[i].assessment.as_ref().ok())
}
