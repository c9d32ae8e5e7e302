//! The least criterion over cycles ([`CycleModel`]): CMA-ES (the `cmaes`
//! crate, already the fidelity study's global search: derivative-free,
//! which the energy's absolute values and the ranges' penalty need, and
//! seeded, so deterministic) from several starts, each start one sequence
//! of evaluations, so the result does not depend on the thread count.

use cmaes::{CMAESOptions, DVector};
use rayon::prelude::*;
use serde::Serialize;

use super::cycle::{projected, Criterion, CycleModel, Evaluation, Layout, Sampled};
use crate::batch::rng::{fnv1a64, SplitMix64};

/// The first step of every start, in units of each coefficient's scale
/// ([`coefficient_scale`]).
const START_STEP: f64 = 0.3;

/// What one search may spend.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Budget {
    /// Evaluations per start.
    pub evaluations: usize,
    /// Starts: the warm starts given, then random ones about them.
    pub starts: usize,
    /// The seed of the starts' random draws and of CMA-ES.
    pub seed: u64,
}

/// What one start reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartOutcome {
    /// CMA-ES's seed for this start.
    pub seed: u64,
    /// The least criterion among its feasible points (infinite when none).
    pub value: f64,
    /// Evaluations spent.
    pub evaluations: usize,
}

/// The best cycle of a search.
#[derive(Debug, Clone)]
pub struct Found {
    /// Its coefficients (the layout's).
    pub x: Vec<f64>,
    /// Its evaluation.
    pub eval: Evaluation,
    /// Each start's outcome, in order.
    pub starts: Vec<StartOutcome>,
}

impl Found {
    /// The spread of the starts' values: the largest finite value less the
    /// least (0 with one finite start).
    pub fn spread(&self) -> f64 {
        let v: Vec<f64> = self
            .starts
            .iter()
            .map(|s| s.value)
            .filter(|v| v.is_finite())
            .collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if v.is_empty() {
            f64::INFINITY
        } else {
            hi - lo
        }
    }
}

/// The scale of coefficient `i` of `layout`: 0.5 rad for the hand angle's,
/// 0.05 m for the fingertip deviation's (a quarter of the paper's
/// amplitude), so that one step means as much on each.
fn coefficient_scale(layout: Layout, i: usize) -> f64 {
    if i < layout.per_series() {
        0.5
    } else {
        0.05
    }
}

/// A search of `model`'s cycles laid out by `layout`, tracking within
/// `tolerance` (m), for the least `criterion`, from `warm` (each a start)
/// and `budget.starts - warm.len()` random starts about the first.
///
/// # Panics
///
/// When `warm` is empty or a warm start is not of the layout's length.
pub fn minimise(
    model: &CycleModel,
    (layout, tolerance): (Layout, f64),
    criterion: Criterion,
    warm: &[Vec<f64>],
    budget: Budget,
) -> Found {
    assert!(!warm.is_empty(), "a search needs a warm start");
    assert!(warm.iter().all(|w| w.len() == layout.coefficients()));
    let starts = budget.starts.max(warm.len());
    let found: Vec<(Best, StartOutcome)> = (0..starts)
        .into_par_iter()
        .map(|s| {
            let name = format!("{tolerance}/{s}");
            let mut rng = SplitMix64::new(budget.seed ^ fnv1a64(name.as_bytes()));
            let x0: Vec<f64> = match warm.get(s) {
                Some(w) => w.clone(),
                None => warm[0]
                    .iter()
                    .enumerate()
                    .map(|(i, w)| w + coefficient_scale(layout, i) * (rng.next_f64() - 0.5))
                    .collect(),
            };
            one_start(
                model.clone(),
                (layout, tolerance),
                criterion,
                &x0,
                (budget.evaluations, rng.next_u64()),
            )
        })
        .collect();
    let mut best: Best = None;
    let mut outcomes = Vec::with_capacity(starts);
    for (f, o) in found {
        if let Some((x, e)) = f {
            if improves(&best, e.value) {
                best = Some((x, e));
            }
        }
        outcomes.push(o);
    }
    let (x, eval) = best.unwrap_or_else(|| {
        // No start found a feasible cycle: the first warm start, as it is,
        // reported infeasible by its evaluation.
        let mut m = model.clone();
        (
            warm[0].clone(),
            m.evaluate(&warm[0], layout, tolerance, criterion),
        )
    });
    Found {
        x,
        eval,
        starts: outcomes,
    }
}

/// A start's best feasible cycle (its coefficients and evaluation), if any.
type Best = Option<(Vec<f64>, Evaluation)>;

/// Whether `value` improves on the best so far (or there is none).
fn improves(best: &Best, value: f64) -> bool {
    best.as_ref().map_or(true, |(_, e)| value < e.value)
}

/// One start of CMA-ES from `x0`, `evals` evaluations with `seed`: its
/// best feasible point, if any, and its outcome.
fn one_start(
    mut model: CycleModel,
    (layout, tolerance): (Layout, f64),
    criterion: Criterion,
    x0: &[f64],
    (evals, seed): (usize, u64),
) -> (Best, StartOutcome) {
    let scale: Vec<f64> = (0..layout.coefficients())
        .map(|i| coefficient_scale(layout, i))
        .collect();
    let mut scratch = Sampled::default();
    let first = model.evaluate_into(x0, layout, tolerance, criterion, &mut scratch);
    // A degree out of range costs as much as the starting cycle's value
    // (at least one unit), a centimetre out of reach a hundred times that.
    let weight = first.value.max(1.0);
    let mut best: Option<(Vec<f64>, Evaluation)> = first
        .feasible()
        .then(|| (projected(x0, layout, tolerance), first));
    let mut spent = 1;
    let mut objective = |z: &DVector<f64>| -> f64 {
        if spent >= evals {
            return f64::INFINITY;
        }
        spent += 1;
        let x: Vec<f64> = z.iter().zip(&scale).map(|(z, s)| z * s).collect();
        let e = model.evaluate_into(&x, layout, tolerance, criterion, &mut scratch);
        if e.feasible() && improves(&best, e.value) {
            best = Some((projected(&x, layout, tolerance), e));
        }
        e.value + weight * (e.range_excess_deg + 1e4 * e.unreachable_m)
    };
    if evals > 1 {
        let z0: Vec<f64> = x0.iter().zip(&scale).map(|(x, s)| x / s).collect();
        let mut run = CMAESOptions::new(z0, START_STEP)
            .max_function_evals(evals - 1)
            .seed(seed)
            .build(&mut objective)
            .expect("the CMA-ES options are valid: n > 0 and a positive step");
        run.run();
    }
    let value = best.as_ref().map_or(f64::INFINITY, |(_, e)| e.value);
    (
        best,
        StartOutcome {
            seed,
            value,
            evaluations: spent,
        },
    )
}
