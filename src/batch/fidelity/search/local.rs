//! The local phase: Nelder-Mead per regime and reading from the best point
//! so far, on the full objective and on Table I alone.

use super::super::objective::{Objective, Reading};
use super::super::study::{Phase, Point};
use super::context::Context;
use super::runner::Runner;
use crate::batch::search::optimiser::nelder_mead;
use crate::study::evaluation::EnergyReading;

/// The local phase: one Nelder-Mead search per regime and reading on the
/// full objective from its best point so far; and, under the default
/// energy reading, one on Table I alone ([`Phase::TableFit`]), so that the
/// map shows what a fit to Table I alone implies. Returns every point the
/// searches evaluated, in the searches' order.
pub(super) fn local_phase(ctx: &Context, points: &[Point]) -> Vec<Point> {
    let (full, table_only) = (Objective::full(), Objective::table_only());
    let jobs: Vec<(usize, usize, Phase)> = ctx
        .searches
        .iter()
        .map(|&(ri, k)| (ri, k, Phase::Local))
        .chain(
            ctx.searches
                .iter()
                .filter(|&&(_, k)| Reading::ALL[k].energy == EnergyReading::TwoPiIntegral)
                .map(|&(ri, k)| (ri, k, Phase::TableFit)),
        )
        .collect();
    // Every search on its own thread, their runs pooled into batches by
    // `jobs` workers (runner.rs); the points in the searches' order.
    let found = ctx.pooled(&jobs, |&(ri, k, phase), runner| {
        let evals = ctx.budgets(ri).0;
        let objective = if phase == Phase::TableFit {
            &table_only
        } else {
            &full
        };
        let search = (ri, k, phase, evals);
        local_search_on(ctx, points, search, objective, false, Some(runner)).0
    });
    found.into_iter().flatten().collect()
}

/// Nelder-Mead on `objective` in regime `ri` and reading `k`, from the best
/// of `points` there (of the random phase's only, with
/// `random_starts_only`); returns every point it evaluated, and the best
/// point for `objective` among them and the start.
pub(super) fn local_search(
    ctx: &Context,
    points: &[Point],
    (ri, k): (usize, usize),
    objective: &Objective,
    phase: Phase,
    evals: usize,
    random_starts_only: bool,
) -> (Vec<Point>, Option<Point>) {
    let search = (ri, k, phase, evals);
    local_search_on(ctx, points, search, objective, random_starts_only, None)
}

/// [`local_search`] of (regime, reading, phase, evaluations), its runs
/// handed to `runner` when there is one.
fn local_search_on(
    ctx: &Context,
    points: &[Point],
    (ri, k, phase, evals): (usize, usize, Phase, usize),
    objective: &Objective,
    random_starts_only: bool,
    runner: Option<&Runner>,
) -> (Vec<Point>, Option<Point>) {
    let start = points
        .iter()
        .filter(|p| p.regime == ri && p.reading == k)
        .filter(|p| !random_starts_only || p.phase == Phase::Random)
        .min_by(|a, b| {
            a.scored
                .value(objective)
                .total_cmp(&b.scored.value(objective))
        });
    let Some(start) = start else {
        return (Vec::new(), None);
    };
    let mut found = Vec::new();
    let mut f = |x: &[f64]| -> f64 {
        let s = ctx.search_score(ri, x, k, runner);
        ctx.progress.add(2, "local search");
        let v = s.value(objective);
        found.push(Point {
            regime: ri,
            reading: k,
            phase,
            x: x.to_vec(),
            value: s.value(&Objective::full()),
            scored: s,
        });
        v
    };
    let f0 = start.scored.value(objective);
    if evals > 0 && f0.is_finite() {
        let x0 = start.x.clone();
        nelder_mead(&mut f, &x0, f0, 0.3, evals);
    }
    let best = found
        .iter()
        .chain([start])
        .min_by(|a, b| {
            a.scored
                .value(objective)
                .total_cmp(&b.scored.value(objective))
        })
        .cloned();
    (found, best)
}
