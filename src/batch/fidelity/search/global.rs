//! The global phase (issue 22's second pass): CMA-ES with IPOP restarts
//! (the population doubled at each restart) in every regime and integral
//! mode, on [`Objective::credible`]; and the power test, the same search aimed at
//! targets planted at known points, which says how often a search of this
//! budget reaches what is there.
//!
//! CMA-ES runs in the unit cube of the regime's logarithmic bounds: a
//! coordinate z in [0, 1] is the parameter lo + z (hi - lo), a sample outside
//! the cube is evaluated at its nearest point inside and costs its squared
//! distance on top (so the search is steered back). Each search is one
//! sequence of evaluations seeded by the study's seed and the search's
//! regime and reading, so the phase's points do not depend on the thread
//! count (the searches run in parallel, each in order).

use cmaes::restart::{RestartOptions, RestartStrategy, IPOP};
use cmaes::{CMAESOptions, DVector};

use super::super::objective::{Objective, Reading, Scored};
use super::super::study::{Phase, PlantedTrial, Point, Power, PLANTED_TOLERANCE};
use super::context::Context;
use super::runner::Runner;
use crate::batch::rng::{fnv1a64, SplitMix64};
use crate::batch::search::optimiser::nelder_mead;
use crate::study::evaluation::EnergyReading;

/// The seed of a search in regime `ri`: `index` (the reading of a study's
/// search, the trial of the power test) and `salt`, which tells the study's
/// searches from the power test's.
fn search_seed(ctx: &Context, ri: usize, index: usize, salt: &str) -> u64 {
    let name = format!("{}/{}/{salt}", ctx.opts.regimes[ri].name(), index);
    SplitMix64::new(ctx.opts.seed ^ fnv1a64(name.as_bytes())).next_u64()
}

/// The first CMA-ES run's step size in the unit cube, from a given start:
/// a fifth of every parameter's range, a search around the start that can
/// still leave its basin.
const START_STEP: f64 = 0.2;

/// Runs CMA-ES for at most `evals` evaluations in regime `ri` and reading
/// `k`, minimising `value` of each point's scores: from `start` (the
/// parameters' logarithms) with half the budget, then IPOP restarts from
/// random means for the rest (all of it without a start); returns every
/// point it evaluated, in order.
fn search(
    ctx: &Context,
    (ri, k): (usize, usize),
    value: &(dyn Fn(&Scored) -> f64 + Sync),
    phase: Phase,
    (evals, start): (usize, Option<&[f64]>),
    seed: u64,
    runner: &Runner,
) -> Vec<Point> {
    let ps = &ctx.spaces[ri];
    let n = ps.len();
    let mut found: Vec<Point> = Vec::new();
    if evals == 0 || n == 0 {
        return found;
    }
    let full = Objective::full();
    let mut objective = |z: &DVector<f64>| -> f64 {
        // Past the budget (IPOP checks it only between its runs) a sample
        // is not run.
        if found.len() >= evals {
            return f64::INFINITY;
        }
        let mut excess = 0.0;
        let x: Vec<f64> = ps
            .iter()
            .zip(z.iter())
            .map(|(p, &zi)| {
                let inside = zi.clamp(0.0, 1.0);
                excess += (zi - inside) * (zi - inside);
                p.lo + inside * (p.hi - p.lo)
            })
            .collect();
        let s = ctx.search_score(ri, &x, k, Some(runner));
        ctx.progress.add(2, "global search");
        let v = value(&s) + excess;
        found.push(Point {
            regime: ri,
            reading: k,
            phase,
            x,
            value: s.value(&full),
            scored: s,
        });
        v
    };
    let mut left = evals;
    if let Some(x0) = start {
        let z0: Vec<f64> = ps
            .iter()
            .zip(x0)
            .map(|(p, x)| ((x - p.lo) / (p.hi - p.lo)).clamp(0.0, 1.0))
            .collect();
        let first = evals.div_ceil(2);
        let mut run = CMAESOptions::new(z0, START_STEP)
            .max_function_evals(first)
            .seed(seed)
            .build(&mut objective)
            .expect("the CMA-ES options are valid: n > 0 and a positive step");
        run.run();
        left = evals - first;
    }
    if left > 0 {
        let restarter = RestartOptions::new(n, 0.0..=1.0, RestartStrategy::IPOP(IPOP::default()))
            .max_function_evals(left)
            // Two runs at least: the second with twice the population.
            .max_function_evals_per_run(left.div_ceil(2).max(1))
            .seed(seed ^ 1)
            .build()
            .expect("the restart options are valid: n > 0 and a unit search range");
        restarter.run_with_reuse(&mut objective);
    }
    found
}

/// The point of `points` in regime `ri` and reading `k` with the least
/// `value`, where finite: its parameters and that value.
fn best_start<'a>(
    points: impl IntoIterator<Item = &'a Point>,
    (ri, k): (usize, usize),
    value: &dyn Fn(&Scored) -> f64,
) -> Option<(&'a [f64], f64)> {
    points
        .into_iter()
        .filter(|p| p.regime == ri && p.reading == k)
        .map(|p| (p.x.as_slice(), value(&p.scored)))
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The global phase: one search per regime and integral mode, under the
/// default energy reading, on [`Objective::credible`],
/// `opts.global_evals` evaluations each (or
/// `opts.global_evals_per_joint` for per-joint gains), its first run from
/// the best of `points` (the phases before) by that objective. Returns
/// every point evaluated, in the searches' order.
pub(super) fn global_phase(ctx: &Context, points: &[Point]) -> Vec<Point> {
    let credible = Objective::credible();
    let value = |s: &Scored| s.value(&credible);
    // The tiers do not depend on how a cell's energy is read, only the
    // Table I level after them does: one search per regime and integral
    // mode, under the default energy reading.
    let searches: Vec<(usize, usize)> = ctx
        .searches
        .iter()
        .copied()
        .filter(|&(_, k)| Reading::ALL[k].energy == EnergyReading::TwoPiIntegral)
        .collect();
    // Every search on its own thread, their runs pooled into batches.
    ctx.pooled(&searches, |&(ri, k), runner| {
        let evals = ctx.budgets(ri).1;
        let seed = search_seed(ctx, ri, k, "global");
        let start = best_start(points, (ri, k), &value).map(|(x, _)| x);
        let budget = (evals, start);
        search(ctx, (ri, k), &value, Phase::Global, budget, seed, runner)
    })
    .into_iter()
    .flatten()
    .collect()
}

/// The power test: in each of `regimes` (indices into the study's),
/// `plants` targets, each the Table I cells and displacement ratio of a
/// point drawn uniformly in the regime's bounds (drawn again, at most 20
/// times, until its runs complete), searched for with the study's effort
/// for one objective, under the default reading (`2pi-integral`, feedback
/// integral), on the RMS residual against the planted cells: from the best
/// point of the random phase (`random`, scored against the target without
/// running anything again), Nelder-Mead with the local phase's budget, then
/// CMA-ES from its best with the global phase's budget.
pub(super) fn power(ctx: &Context, random: &[Point], regimes: &[usize], plants: usize) -> Power {
    let k = Reading::ALL
        .iter()
        .position(|r| r.energy == EnergyReading::TwoPiIntegral)
        .expect("the default reading is one of the four");
    let jobs: Vec<(usize, usize)> = regimes
        .iter()
        .flat_map(|&ri| (0..plants).map(move |j| (ri, j)))
        .collect();
    // Every trial on its own thread, their runs pooled into batches.
    let trials = ctx
        .pooled(&jobs, |&(ri, j), runner| {
            let ps = &ctx.spaces[ri];
            let mut rng = SplitMix64::new(search_seed(ctx, ri, j, "plant"));
            let (planted, target) = (0..20).find_map(|_| {
                let x: Vec<f64> = ps
                    .iter()
                    .map(|p| p.lo + rng.next_f64() * (p.hi - p.lo))
                    .collect();
                let s = ctx.search_score(ri, &x, k, Some(runner));
                ctx.progress.add(2, "power test");
                let cells: Option<Vec<f64>> = s.cells.iter().copied().collect();
                cells
                    .filter(|c| !s.failed && c.iter().all(|v| v.is_finite() && *v != 0.0))
                    .map(|c| (x, c))
            })?;
            let (local_evals, evals) = ctx.budgets(ri);
            let value = |s: &Scored| s.planted_rms(&target).powi(2);
            let seed = search_seed(ctx, ri, j, "power");
            let random_phase = random.iter().filter(|p| p.phase == Phase::Random);
            let (start, f0) = best_start(random_phase, (ri, k), &value)?;
            let start = start.to_vec();
            // The study's effort for one objective: Nelder-Mead from the
            // random phase's best, as the local phase searches ...
            let mut local: Vec<(Vec<f64>, f64)> = Vec::new();
            let mut f = |x: &[f64]| -> f64 {
                let s = ctx.search_score(ri, x, k, Some(runner));
                ctx.progress.add(2, "power test");
                let r = s.planted_rms(&target);
                local.push((x.to_vec(), r));
                r * r
            };
            if local_evals > 0 {
                nelder_mead(&mut f, &start, f0, 0.3, local_evals);
            }
            let (cma_start, local_best) = local
                .iter()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, r)| r.powi(2) < f0)
                .map_or((start.clone(), f0.sqrt()), |(x, r)| (x.clone(), *r));
            // ... then CMA-ES from its best, as the global phase does.
            let found = search(
                ctx,
                (ri, k),
                &value,
                Phase::Global,
                (evals, Some(&cma_start)),
                seed,
                runner,
            );
            let best_rms = found
                .iter()
                .map(|p| p.scored.planted_rms(&target))
                .fold(local_best, f64::min);
            Some(PlantedTrial {
                regime: ri,
                planted,
                evals: local.len() + found.len(),
                best_rms,
                reached: best_rms <= PLANTED_TOLERANCE,
            })
        })
        .into_iter()
        .flatten()
        .collect();
    Power {
        budgets: [ctx.opts.global_evals, ctx.opts.global_evals_per_joint],
        trials,
    }
}
