//! The study's search: the random phase, the local searches, the
//! shortlist and its confirmation, and the out-of-sample fits (the steps of
//! [`super`]'s documentation).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use super::objective::{self, Objective, Reading, Scored};
use super::{
    point_config, regime_config, Candidate, Fold, Options, Phase, Point, Study, INTERIOR_MARGIN_DEG,
};
use crate::batch::rng::{fnv1a64, SplitMix64};
use crate::batch::search::optimiser::nelder_mead;
use crate::batch::search::space::{base_point, candidate_at, params, Param, Space};
use crate::batch::search::SearchError;
use crate::batch::search::{CandidateConfig, SEARCH_LIMITS};
use crate::config::Config;
use crate::experiment::RunError;
use crate::sim::control::{ControllerKind, IntegralMode};
use crate::sim::engine::EngineKind;
use crate::sim::metrics::CycleLimits;
use crate::study::assess::{assess, gain_moves, grid_variants};
use crate::study::evaluation::{judge, record, EnergyReading};

struct Progress {
    runs: AtomicUsize,
    show: bool,
    start: Instant,
    last: Mutex<Instant>,
}

impl Progress {
    fn add(&self, n: usize, phase: &str) {
        let total = self.runs.fetch_add(n, Ordering::Relaxed) + n;
        if !self.show {
            return;
        }
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.elapsed().as_secs_f64() >= 5.0 {
            *last = Instant::now();
            eprintln!(
                "fidelity: {phase}: {total} runs, {:.0} s elapsed",
                self.start.elapsed().as_secs_f64()
            );
        }
    }
}

/// Runs PD and tacit in `integrals` of the configuration at `x`, scored
/// under every reading of those modes: (reading index, scores).
fn evaluate_point(
    base: &Config,
    ps: &[Param],
    x: &[f64],
    integrals: &[IntegralMode],
    engine: EngineKind,
    limits: Option<CycleLimits>,
) -> Vec<(usize, Scored)> {
    let run = |c: &CandidateConfig, kind| match c {
        Ok(c) => record(c, kind, engine, limits),
        Err(e) => Err(RunError::from(e.clone())),
    };
    let pd = run(
        &candidate_at(base, ps, x, IntegralMode::Feedback),
        ControllerKind::Pd,
    );
    let mut out = Vec::new();
    for &mode in integrals {
        let c = candidate_at(base, ps, x, mode);
        let tacit = run(&c, ControllerKind::Tacit);
        for (i, r) in Reading::ALL.iter().enumerate() {
            if r.integral != mode {
                continue;
            }
            let s = match (&pd, &tacit, &c) {
                (Ok(p), Ok(t), Ok(c)) => Scored::of(&judge(c, p, t), r.energy),
                _ => Scored::failed(),
            };
            out.push((i, s));
        }
    }
    out
}

pub(super) fn run_study(opts: &Options) -> Result<Study, SearchError> {
    let joints = opts.base.arm.segments.len();
    let regimes = opts.regimes.clone();
    if regimes.is_empty() {
        return Err(SearchError::Invalid("no regime to search".into()));
    }
    let spaces: Vec<Vec<Param>> = regimes
        .iter()
        .map(|r| {
            let space = Space {
                per_joint: r.per_joint,
                ..Space::default()
            };
            params(space, joints)
        })
        .collect();
    let bases: Vec<Config> = regimes
        .iter()
        .map(|r| regime_config(&opts.base, r))
        .collect();
    for (b, r) in bases.iter().zip(&regimes) {
        b.validate()
            .map_err(|e| SearchError::Invalid(format!("the regime {}: {e}", r.name())))?;
    }
    let progress = Progress {
        runs: AtomicUsize::new(0),
        show: opts.progress,
        start: Instant::now(),
        last: Mutex::new(Instant::now()),
    };
    let limits = Some(SEARCH_LIMITS);
    let both = [IntegralMode::Feedback, IntegralMode::Output];
    let full = Objective::full();

    // Random phase: the base's own point first, then seeded draws, in each
    // regime.
    let draws: Vec<(usize, Phase, Vec<f64>)> = regimes
        .iter()
        .enumerate()
        .flat_map(|(ri, r)| {
            let ps = &spaces[ri];
            let mut rng = SplitMix64::new(opts.seed ^ fnv1a64(r.name().as_bytes()));
            let mut xs = vec![(ri, Phase::Random, base_point(&bases[ri], ps))];
            for (_, seed) in &opts.seeds {
                let mut c = bases[ri].clone();
                c.controller = seed.controller.clone();
                xs.push((ri, Phase::Seed, base_point(&c, ps)));
            }
            for _ in 0..opts.points {
                xs.push((
                    ri,
                    Phase::Random,
                    ps.iter()
                        .map(|p| p.lo + rng.next_f64() * (p.hi - p.lo))
                        .collect(),
                ));
            }
            xs
        })
        .collect();
    let mut points: Vec<Point> = draws
        .par_iter()
        .with_max_len(1)
        .flat_map_iter(|(ri, phase, x)| {
            let scored = evaluate_point(&bases[*ri], &spaces[*ri], x, &both, opts.engine, limits);
            progress.add(3, "random phase");
            scored.into_iter().map(move |(reading, s)| Point {
                regime: *ri,
                reading,
                phase: *phase,
                x: x.clone(),
                value: s.value(&Objective::full()),
                scored: s,
            })
        })
        .collect();

    // Local phase: one search per regime and reading from its best point;
    // and, under the default energy reading, one on Table I alone.
    let searches: Vec<(usize, usize)> = (0..regimes.len())
        .flat_map(|ri| (0..Reading::ALL.len()).map(move |k| (ri, k)))
        .collect();
    let table_only = Objective::table_only();
    let jobs: Vec<(usize, usize, Phase)> = searches
        .iter()
        .map(|&(ri, k)| (ri, k, Phase::Local))
        .chain(
            searches
                .iter()
                .filter(|&&(_, k)| Reading::ALL[k].energy == EnergyReading::TwoPiIntegral)
                .map(|&(ri, k)| (ri, k, Phase::TableFit)),
        )
        .collect();
    let local: Vec<Point> = jobs
        .par_iter()
        .with_max_len(1)
        .flat_map_iter(|&(ri, k, phase)| {
            let evals = if regimes[ri].per_joint {
                opts.local_evals_per_joint
            } else {
                opts.local_evals
            };
            let objective = if phase == Phase::TableFit {
                &table_only
            } else {
                &full
            };
            let found = local_search(
                &points,
                (ri, k),
                objective,
                phase,
                &bases[ri],
                &spaces[ri],
                evals,
                opts.engine,
                &progress,
                false,
            );
            found.0.into_iter()
        })
        .collect();
    points.extend(local);

    // The shortlist: half from each regime and reading's best plausible
    // point, half from its best interior point (every joint at least
    // INTERIOR_MARGIN_DEG inside its range), best objective first in each
    // half: an optimum pressed against a range's end is rarely robust.
    let best_of = |interior: bool| -> Vec<usize> {
        let mut v: Vec<usize> = searches
            .iter()
            .filter_map(|&(ri, k)| {
                points
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| p.regime == ri && p.reading == k && p.scored.plausible)
                    .filter(|(_, p)| {
                        p.value.is_finite()
                            && (!interior || p.scored.range_margin_deg >= INTERIOR_MARGIN_DEG)
                    })
                    .min_by(|a, b| a.1.value.total_cmp(&b.1.value))
                    .map(|(i, _)| i)
            })
            .collect();
        v.sort_by(|&a, &b| points[a].value.total_cmp(&points[b].value).then(a.cmp(&b)));
        v
    };
    // And per regime and integral mode, the best plausible point for Table
    // I alone, under the default energy reading.
    let mut table_best: Vec<usize> = searches
        .iter()
        .filter(|&&(_, k)| Reading::ALL[k].energy == EnergyReading::TwoPiIntegral)
        .filter_map(|&(ri, k)| {
            points
                .iter()
                .enumerate()
                .filter(|(_, p)| p.regime == ri && p.reading == k && p.scored.plausible)
                .map(|(i, p)| (i, p.scored.value(&table_only)))
                .filter(|(_, v)| v.is_finite())
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i)
        })
        .collect();
    let table_value = |i: usize| points[i].scored.value(&table_only);
    table_best.sort_by(|&a, &b| table_value(a).total_cmp(&table_value(b)).then(a.cmp(&b)));
    let mut best: Vec<usize> = Vec::new();
    let (plain, interior) = (best_of(false), best_of(true));
    let quarter = opts.shortlist.div_ceil(4);
    let half = opts.shortlist.div_ceil(2);
    let picks = table_best
        .iter()
        .take(quarter)
        .chain(interior.iter().take(half))
        .chain(plain.iter());
    for i in picks {
        if best.len() < opts.shortlist && !best.contains(i) {
            best.push(*i);
        }
    }
    let mut study = Study {
        seed: opts.seed,
        engine: opts.engine,
        confirm: opts.confirm,
        parameters: spaces
            .iter()
            .map(|ps| ps.iter().map(|p| p.name.clone()).collect())
            .collect(),
        regimes,
        points,
        candidates: Vec::new(),
        chosen: None,
        folds: Vec::new(),
        runs: 0,
        reported: Default::default(),
    };
    let mut candidates: Vec<Candidate> = best
        .iter()
        .map(|&i| {
            let config = {
                let mut c = point_config(&opts.base, &study, &study.points[i]);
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
            progress.add(
                2 * (2 + grid_variants(&config).len() + gain_moves(&config).len()) + 4,
                "confirmation",
            );
            let confirmed = assessment
                .as_ref()
                .map_or_else(|_| Scored::failed(), |a| Scored::of(&a.base, energy));
            let credible = assessment
                .as_ref()
                .is_ok_and(|a| a.plausible && a.converged && a.agrees && a.robust);
            Candidate {
                point: i,
                config,
                value: confirmed.value(&full),
                confirmed,
                assessment,
                credible,
            }
        })
        .collect();
    candidates.sort_by(|a, b| a.value.total_cmp(&b.value).then(a.point.cmp(&b.point)));
    study.chosen = candidates.iter().position(|c| c.credible);
    study.candidates = candidates;

    // Out of sample, in the chosen (or best shortlisted) regime and reading.
    if let Some(c) = study
        .chosen
        .or((!study.candidates.is_empty()).then_some(0))
        .map(|i| &study.candidates[i])
    {
        let p = &study.points[c.point];
        let (ri, k) = (p.regime, p.reading);
        let mut objectives = vec![Objective::pd_and_ratio()];
        objectives.extend((0..objective::RESIDUALS).map(Objective::leave_out));
        let folds: Vec<(Fold, Vec<Point>)> = objectives
            .par_iter()
            .with_max_len(1)
            .map(|obj| {
                let (found, best) = local_search(
                    &study.points,
                    (ri, k),
                    obj,
                    Phase::Fold,
                    &bases[ri],
                    &spaces[ri],
                    opts.fold_evals,
                    opts.engine,
                    &progress,
                    true,
                );
                let best = best.expect("the regime and reading have points");
                let mut config = point_config(&opts.base, &study, &best);
                config.sim.engine = opts.confirm;
                let reading = Reading::ALL[k];
                let confirmed = evaluate_point(
                    &bases[ri],
                    &spaces[ri],
                    &best.x,
                    &[reading.integral],
                    opts.confirm,
                    None,
                )
                .into_iter()
                .find(|(i, _)| *i == k)
                .map_or_else(Scored::failed, |(_, s)| s);
                progress.add(2, "out of sample");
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
            })
            .collect();
        for (fold, found) in folds {
            study.points.extend(found);
            study.folds.push(fold);
        }
    }
    // Every point the per-regime tables report, confirmed too.
    let mut reported: Vec<usize> = super::regime_bests(&study)
        .into_iter()
        .chain(super::table_only_bests(&study))
        .map(|(_, _, i)| i)
        .collect();
    reported.sort_unstable();
    reported.dedup();
    let confirmed: Vec<(usize, Scored)> = reported
        .par_iter()
        .with_max_len(1)
        .map(|&i| {
            let p = &study.points[i];
            let integral = Reading::ALL[p.reading].integral;
            let (base, ps) = (&bases[p.regime], &spaces[p.regime]);
            let s = evaluate_point(base, ps, &p.x, &[integral], opts.confirm, None)
                .into_iter()
                .find(|(k, _)| *k == p.reading)
                .map_or_else(Scored::failed, |(_, s)| s);
            progress.add(2, "confirming the tables");
            (i, s)
        })
        .collect();
    study.reported = confirmed.into_iter().collect();
    study.runs = progress.runs.load(Ordering::Relaxed);
    Ok(study)
}

/// Nelder-Mead on `objective` in regime `ri` and reading `k`, from the best
/// of `points` there; returns every point it evaluated, and the best point
/// for `objective` among them and the start.
#[allow(clippy::too_many_arguments)]
fn local_search(
    points: &[Point],
    (ri, k): (usize, usize),
    objective: &Objective,
    phase: Phase,
    base: &Config,
    ps: &[Param],
    evals: usize,
    engine: EngineKind,
    progress: &Progress,
    random_starts_only: bool,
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
    let integral = Reading::ALL[k].integral;
    let mut found = Vec::new();
    let mut f = |x: &[f64]| -> f64 {
        let s = evaluate_point(base, ps, x, &[integral], engine, Some(SEARCH_LIMITS))
            .into_iter()
            .find(|(i, _)| *i == k)
            .map_or_else(Scored::failed, |(_, s)| s);
        progress.add(2, "local search");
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
