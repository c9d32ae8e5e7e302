//! The study's steps on the confirmation engine: the shortlist and its
//! assessment, the out-of-sample fits, and the tables' points run again.

use std::collections::BTreeMap;

use rayon::prelude::*;

use super::super::objective::{self, Objective, Reading, Scored};
use super::super::standing::Standing;
use super::super::study::{
    point_config, Candidate, Fold, Phase, Point, Study, INTERIOR_MARGIN_DEG,
};
use super::context::Context;
use super::local::local_search;
use crate::experiment::RunError;
use crate::study::assess::{assess, gain_moves, grid_variants};
use crate::study::evaluation::EnergyReading;

/// The shortlist, by index into `points`: half (at least one per regime)
/// from the best points by [`Objective::credible`] ([`credible_bests`]), a
/// quarter from the best
/// plausible points for Table I alone ([`table_bests`]), then half from
/// each regime and reading's best interior point (every joint at least
/// [`INTERIOR_MARGIN_DEG`] inside its range), then the rest from its best
/// plausible point ([`search_bests`]); no point twice, at most
/// `opts.shortlist`. An optimum pressed against a range's end is rarely
/// robust, hence the interior half.
pub(super) fn shortlist(ctx: &Context, points: &[Point]) -> Vec<usize> {
    let credible_best = credible_bests(ctx, points);
    let table_best = table_bests(ctx, points);
    let (plain, interior) = (
        search_bests(ctx, points, false),
        search_bests(ctx, points, true),
    );
    let shortlist = ctx.opts.shortlist;
    let quarter = shortlist.div_ceil(4);
    let half = shortlist.div_ceil(2);
    // Every regime's most credible point, even where that is more than
    // half of the shortlist (10 regimes, 16 places by default).
    let picks = credible_best
        .iter()
        .take(half.max(ctx.opts.regimes.len()))
        .chain(table_best.iter().take(quarter))
        .chain(interior.iter().take(half))
        .chain(plain.iter());
    let mut best: Vec<usize> = Vec::new();
    for i in picks {
        if best.len() < shortlist && !best.contains(i) {
            best.push(*i);
        }
    }
    best
}

/// Per (regime, reading) of the searches whose reading `reading` admits,
/// the point of `points` that `keep` admits with the least finite `value`
/// (the first of equals); those points best first, then by index.
fn bests_by(
    ctx: &Context,
    points: &[Point],
    reading: impl Fn(&Reading) -> bool,
    keep: impl Fn(&Point) -> bool,
    value: impl Fn(&Point) -> f64,
) -> Vec<usize> {
    let mut v: Vec<usize> = ctx
        .searches
        .iter()
        .filter(|&&(_, k)| reading(&Reading::ALL[k]))
        .filter_map(|&(ri, k)| {
            best_index(
                points,
                |p| p.regime == ri && p.reading == k && keep(p),
                &value,
            )
        })
        .collect();
    sort_by_value(&mut v, points, &value);
    v
}

/// The index of the point of `points` that `keep` keeps with the least
/// finite `value` (the first of equals), if any.
fn best_index(
    points: &[Point],
    keep: impl Fn(&Point) -> bool,
    value: &impl Fn(&Point) -> f64,
) -> Option<usize> {
    points
        .iter()
        .enumerate()
        .filter(|(_, p)| keep(p))
        .map(|(i, p)| (i, value(p)))
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Sorts indices into `points` by `value`, least first, then by index.
fn sort_by_value(v: &mut [usize], points: &[Point], value: &impl Fn(&Point) -> f64) {
    v.sort_by(|&a, &b| {
        value(&points[a])
            .total_cmp(&value(&points[b]))
            .then(a.cmp(&b))
    });
}

/// Per regime and reading, the best plausible point of `points` with a
/// finite full objective (an interior one, with `interior`), best
/// objective first (then by index).
fn search_bests(ctx: &Context, points: &[Point], interior: bool) -> Vec<usize> {
    bests_by(
        ctx,
        points,
        |_| true,
        |p| p.scored.plausible && (!interior || p.scored.range_margin_deg >= INTERIOR_MARGIN_DEG),
        |p| p.value,
    )
}

/// Per regime, the best point of `points` by [`Objective::credible`] under
/// the default energy reading (either integral mode), where finite; best
/// first (then by index). One per regime, so that every regime's most
/// credible point is shortlisted before any regime's second (the third
/// pass, issue 33: the 1-ms per-joint regime's credible points had not been
/// reached); the tiers do not depend on the energy reading.
fn credible_bests(ctx: &Context, points: &[Point]) -> Vec<usize> {
    let credible = Objective::credible();
    let value = |p: &Point| p.scored.value(&credible);
    let mut v: Vec<usize> = (0..ctx.opts.regimes.len())
        .filter_map(|ri| {
            best_index(
                points,
                |p| {
                    p.regime == ri && Reading::ALL[p.reading].energy == EnergyReading::TwoPiIntegral
                },
                &value,
            )
        })
        .collect();
    sort_by_value(&mut v, points, &value);
    v
}

/// Per regime and integral mode, under the default energy reading, the
/// best plausible point of `points` for Table I alone, where finite; best
/// first (then by index).
fn table_bests(ctx: &Context, points: &[Point]) -> Vec<usize> {
    let table_only = Objective::table_only();
    bests_by(
        ctx,
        points,
        |r| r.energy == EnergyReading::TwoPiIntegral,
        |p| p.scored.plausible,
        |p| p.scored.value(&table_only),
    )
}

/// The shortlist (`best`, indices into `study.points`) assessed in full
/// on the confirmation engine, the candidates in parallel on the study's
/// workers (and each assessment's own runs in parallel within them: one
/// pool, so the runs at once stay `--jobs`), best [`Standing`] first (then
/// by point). Each candidate is the same whatever ran beside it, and the
/// order is a sort on what they hold, so the list is the same bits as one
/// after the other.
pub(super) fn confirm_shortlist(ctx: &Context, study: &Study, best: &[usize]) -> Vec<Candidate> {
    let mut candidates: Vec<Candidate> = best
        .par_iter()
        .with_max_len(1)
        .map(|&i| candidate(ctx, study, i))
        .collect();
    candidates.sort_by(|a, b| a.standing.order(&b.standing).then(a.point.cmp(&b.point)));
    candidates
}

/// Point `i` of `study` assessed on the confirmation engine
/// ([`assess`]): credible when plausible, converged, agreeing between the
/// engines and robust there.
fn candidate(ctx: &Context, study: &Study, i: usize) -> Candidate {
    let opts = ctx.opts;
    let config = {
        let mut c = point_config(&opts.base, study, &study.points[i]);
        c.sim.engine = opts.confirm;
        c
    };
    let energy = config.metrics.energy;
    let assessment = config
        .clone()
        .validated()
        .map_err(RunError::from)
        .and_then(|c| assess(&c, opts.confirm, energy))
        .map_err(|e| e.to_string());
    ctx.progress.add(
        2 * (2 + grid_variants(&config).len() + gain_moves(&config).len()) + 4,
        "confirmation",
    );
    let confirmed = assessment
        .as_ref()
        .map_or_else(|_| Scored::failed(), |a| Scored::of(&a.base, energy));
    let credible = assessment
        .as_ref()
        .is_ok_and(|a| a.plausible && a.converged && a.agrees && a.robust);
    let credible_and_phenomenon = credible
        && assessment
            .as_ref()
            .is_ok_and(|a| a.level_settles && a.level_damped && a.phenomenon);
    let standing = Standing::of(assessment.as_ref(), &confirmed);
    Candidate {
        point: i,
        config,
        value: confirmed.value(&Objective::full()),
        credible_value: confirmed.value(&Objective::credible()),
        standing,
        confirmed,
        assessment,
        credible,
        credible_and_phenomenon,
    }
}

/// The out-of-sample fits, in the chosen (or else the best shortlisted)
/// point's regime and reading: the fit to PD's column and the ratio, then
/// one leave-one-out fit per residual, run in parallel; each fit's points
/// join `study.points` and its [`Fold`] `study.folds`, in that order. No
/// shortlist, no fits.
pub(super) fn out_of_sample(ctx: &Context, study: &mut Study) {
    let Some(c) = study
        .chosen
        .or((!study.candidates.is_empty()).then_some(0))
        .map(|i| &study.candidates[i])
    else {
        return;
    };
    let p = &study.points[c.point];
    let (ri, k) = (p.regime, p.reading);
    let mut objectives = vec![Objective::pd_and_ratio()];
    objectives.extend((0..objective::RESIDUALS).map(Objective::leave_out));
    let shared: &Study = study;
    let folds: Vec<(Fold, Vec<Point>)> = objectives
        .par_iter()
        .with_max_len(1)
        .map(|obj| fold(ctx, shared, (ri, k), obj))
        .collect();
    for (fold, found) in folds {
        study.points.extend(found);
        study.folds.push(fold);
    }
}

/// One out-of-sample fit: Nelder-Mead on `obj` in regime `ri` and reading
/// `k` from the best random-phase point there (no point a search fitted
/// to the held-out residuals), its best point then run on the confirmation
/// engine; returns the fit and every point the search evaluated.
fn fold(
    ctx: &Context,
    study: &Study,
    (ri, k): (usize, usize),
    obj: &Objective,
) -> (Fold, Vec<Point>) {
    let opts = ctx.opts;
    let (found, best) = local_search(
        ctx,
        &study.points,
        (ri, k),
        obj,
        Phase::Fold,
        opts.fold_evals,
        true,
    );
    let best = best.expect("the regime and reading have points");
    let mut config = point_config(&opts.base, study, &best);
    config.sim.engine = opts.confirm;
    let confirmed = ctx.score(ri, &best.x, k, opts.confirm, None);
    ctx.progress.add(2, "out of sample");
    let held_out = (0..objective::RESIDUALS)
        .filter(|i| !obj.residuals.contains(i))
        .collect();
    let fold = Fold {
        objective: obj.clone(),
        held_out,
        search: best.scored.clone(),
        confirmed,
        config,
    };
    (fold, found)
}

/// Every point the per-regime tables report ([`super::super::regime_bests`],
/// [`super::super::table_only_bests`]) run again on the confirmation
/// engine, without the search's limits, so that the report can say how
/// each holds there.
pub(super) fn confirm_tables(ctx: &Context, study: &Study) -> BTreeMap<usize, Scored> {
    let mut reported: Vec<usize> = super::super::regime_bests(study)
        .into_iter()
        .chain(super::super::table_only_bests(study))
        .map(|(_, _, i)| i)
        .collect();
    reported.sort_unstable();
    reported.dedup();
    let confirmed: Vec<(usize, Scored)> = reported
        .par_iter()
        .with_max_len(1)
        .map(|&i| {
            let p = &study.points[i];
            let s = ctx.score(p.regime, &p.x, p.reading, ctx.opts.confirm, None);
            ctx.progress.add(2, "confirming the tables");
            (i, s)
        })
        .collect();
    confirmed.into_iter().collect()
}
