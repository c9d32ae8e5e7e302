//! The study's steps in order ([`run_study`]), and the power test alone
//! ([`run_power_test`]).

use std::sync::atomic::Ordering;

use super::super::study::{Options, Power, Study};
use super::confirm;
use super::context::Context;
use super::global;
use super::local::local_phase;
use super::random::random_phase;
use super::sensitivity;
use crate::batch::search::SearchError;

/// The study ([`crate::batch::fidelity::study()`] without the checks it makes first): the
/// regimes set up, the random phase, the local phase, the shortlist and
/// its confirmation, the out-of-sample fits, and the tables' points
/// confirmed, in that order, each step reading what the ones before found.
pub(crate) fn run_study(opts: &Options) -> Result<Study, SearchError> {
    let ctx = Context::new(opts)?;
    let mut points = random_phase(&ctx);
    let local = local_phase(&ctx, &points);
    points.extend(local);
    let global = global::global_phase(&ctx, &points);
    points.extend(global);
    let power_regimes: Vec<usize> = opts
        .regimes
        .iter()
        .enumerate()
        .filter(|(_, r)| (r.control_period_s - 0.001).abs() < 1e-12)
        .map(|(i, _)| i)
        .collect();
    let power = global::power(&ctx, &points, &power_regimes, opts.power_plants);
    let best = confirm::shortlist(&ctx, &points);
    let mut study = Study {
        seed: opts.seed,
        engine: opts.engine,
        confirm: opts.confirm,
        parameters: ctx
            .spaces
            .iter()
            .map(|ps| ps.iter().map(|p| p.name.clone()).collect())
            .collect(),
        regimes: opts.regimes.clone(),
        points,
        candidates: Vec::new(),
        chosen: None,
        first_pass_choice: None,
        power,
        folds: Vec::new(),
        mass_sensitivity: Vec::new(),
        runs: 0,
        reported: Default::default(),
    };
    let candidates = confirm::confirm_shortlist(&ctx, &study, &best);
    // The third pass's rule: the best by the declared order, whatever it
    // fails (the candidates are sorted by it).
    study.chosen = (!candidates.is_empty()).then_some(0);
    // The first pass's rule: the best full objective among the credible.
    study.first_pass_choice = (0..candidates.len())
        .filter(|&i| candidates[i].credible)
        .min_by(|&a, &b| {
            candidates[a]
                .value
                .total_cmp(&candidates[b].value)
                .then(a.cmp(&b))
        });
    study.candidates = candidates;
    confirm::out_of_sample(&ctx, &mut study);
    study.reported = confirm::confirm_tables(&ctx, &study);
    study.mass_sensitivity = sensitivity::mass_sensitivity(&ctx, opts, &study);
    study.runs = ctx.progress.runs.load(Ordering::Relaxed);
    Ok(study)
}

/// [`crate::batch::fidelity::power_test`]: the random phase, then the power test in every
/// regime of `opts`.
pub(crate) fn run_power_test(opts: &Options) -> Result<Power, SearchError> {
    let ctx = Context::new(opts)?;
    let random = random_phase(&ctx);
    let all: Vec<usize> = (0..opts.regimes.len()).collect();
    Ok(global::power(&ctx, &random, &all, opts.power_plants))
}
