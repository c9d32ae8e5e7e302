//! The study's search: the random phase, the local searches, the
//! shortlist and its confirmation, and the out-of-sample fits (the steps of
//! [`super`]'s documentation).
//!
//! [`run_study`] reads as those steps in order, each a function of its own
//! here or in [`confirm`] (the shortlist and everything run on the
//! confirmation engine); they share the regimes' spaces and base
//! configurations and the progress counter through a [`Context`].

mod confirm;
mod global;
mod runner;

pub use global::{PlantedTrial, Power, PLANTED_TOLERANCE};

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use super::objective::{Objective, Reading, Scored};
use super::{regime_config, Options, Phase, Point, Study};
use crate::batch::calibrate::CHUNK_POINTS;
use crate::batch::rng::{fnv1a64, SplitMix64};
use crate::batch::search::optimiser::nelder_mead;
use crate::batch::search::space::{base_point, candidate_at, params, Param, Space};
use crate::batch::search::SearchError;
use crate::batch::search::{CandidateConfig, SEARCH_LIMITS};
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::sim::control::{ControllerKind, IntegralMode};
use crate::sim::engine::EngineKind;
use crate::sim::metrics::CycleLimits;
use crate::study::evaluation::{judge, record_all, EnergyReading, RunRecord};
use runner::Runner;

/// The runs started so far, counted by every phase from every thread, and
/// (with `show`) a line on stderr at most every 5 s naming the phase.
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
            crate::io::console::note_line!(
                "fidelity: {phase}: {total} runs, {:.0} s elapsed",
                self.start.elapsed().as_secs_f64()
            );
        }
    }
}

/// What every phase reads: the options, each regime's searched parameters
/// and base configuration (by index into `opts.regimes`), every (regime,
/// reading) pair searched, and the runs counted so far.
struct Context<'a> {
    opts: &'a Options,
    spaces: Vec<Vec<Param>>,
    bases: Vec<Config>,
    /// Every (regime, reading) pair, regime-major: the local phase searches
    /// each, and the shortlist draws from each.
    searches: Vec<(usize, usize)>,
    progress: Progress,
}

impl<'a> Context<'a> {
    /// The regimes' parameters and base configurations, each base
    /// validated so that a regime that cannot run is refused before any run
    /// starts; the progress clock starts here.
    fn new(opts: &'a Options) -> Result<Context<'a>, SearchError> {
        let joints = opts.base.arm.segments.len();
        let regimes = &opts.regimes;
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
        for (b, r) in bases.iter().zip(regimes) {
            b.validate()
                .map_err(|e| SearchError::Invalid(format!("the regime {}: {e}", r.name())))?;
        }
        let progress = Progress {
            runs: AtomicUsize::new(0),
            show: opts.progress,
            start: Instant::now(),
            last: Mutex::new(Instant::now()),
        };
        let searches = (0..regimes.len())
            .flat_map(|ri| (0..Reading::ALL.len()).map(move |k| (ri, k)))
            .collect();
        Ok(Context {
            opts,
            spaces,
            bases,
            searches,
            progress,
        })
    }

    /// Runs PD and tacit at `x` in regime `ri` and scores them under
    /// reading `k` alone ([`evaluate_point`] in that reading's integral
    /// mode); a failed run scores as failed.
    fn score(
        &self,
        ri: usize,
        x: &[f64],
        k: usize,
        engine: EngineKind,
        limits: Option<CycleLimits>,
    ) -> Scored {
        self.score_on(ri, x, k, engine, limits, None)
    }

    /// Runs `search` for each of `jobs` on a thread of its own, their runs
    /// pooled into the lanes on the search engine within the search's
    /// limits ([`runner::pooled`] with `--jobs` workers); the results in
    /// `jobs`' order.
    fn pooled<J: Sync, T: Send>(
        &self,
        jobs: &[J],
        search: impl Fn(&J, &Runner) -> T + Sync,
    ) -> Vec<T> {
        let limits = (self.opts.engine, Some(SEARCH_LIMITS));
        runner::pooled(jobs, self.opts.jobs, limits, search)
    }

    /// The evaluations of regime `ri`'s searches: (Nelder-Mead, CMA-ES), the
    /// per-joint budgets where its gains are per joint.
    fn budgets(&self, ri: usize) -> (usize, usize) {
        let o = self.opts;
        if o.regimes[ri].per_joint {
            (o.local_evals_per_joint, o.global_evals_per_joint)
        } else {
            (o.local_evals, o.global_evals)
        }
    }

    /// A search's evaluation: [`Context::score_on`] on the search engine,
    /// within the search's limits.
    fn search_score(&self, ri: usize, x: &[f64], k: usize, runner: Option<&Runner>) -> Scored {
        self.score_on(ri, x, k, self.opts.engine, Some(SEARCH_LIMITS), runner)
    }

    /// [`Context::score`], the runs handed to `runner` when there is one
    /// (the same scores).
    fn score_on(
        &self,
        ri: usize,
        x: &[f64],
        k: usize,
        engine: EngineKind,
        limits: Option<CycleLimits>,
        runner: Option<&Runner>,
    ) -> Scored {
        let integral = Reading::ALL[k].integral;
        let point = (&self.bases[ri], &self.spaces[ri][..], x);
        let record = |runs: &[(&ValidConfig, ControllerKind)]| match runner {
            Some(r) => r.record(runs),
            None => record_all(runs, engine, limits),
        };
        evaluate_points(&[point], &[integral], &record)
            .pop()
            .expect("one point")
            .into_iter()
            .find(|(i, _)| *i == k)
            .map_or_else(Scored::failed, |(_, s)| s)
    }
}

/// What records a list of (configuration, controller) runs.
type Record<'r> =
    dyn Fn(&[(&ValidConfig, ControllerKind)]) -> Vec<Result<RunRecord, RunError>> + 'r;

/// Runs PD and tacit in `integrals` of the configuration at each (base,
/// space, x) of `points`, scored under every reading of those modes:
/// (reading index, scores) per point, in order. The runs are recorded
/// together by `record` ([`record_all`], or a [`Runner`]'s queue), so that
/// the rigid engine's go batched; the scores are the same either way.
fn evaluate_points(
    points: &[(&Config, &[Param], &[f64])],
    integrals: &[IntegralMode],
    record: &Record<'_>,
) -> Vec<Vec<(usize, Scored)>> {
    // Each candidate made and checked once: the feedback-mode one serves
    // PD and feedback-mode tacit learning; then one per other mode.
    let candidates: Vec<Vec<CandidateConfig>> = points
        .iter()
        .map(|&(base, ps, x)| {
            let feedback = candidate_at(base, ps, x, IntegralMode::Feedback);
            let mut v = vec![feedback];
            for &mode in integrals {
                if mode == IntegralMode::Output {
                    v.push(candidate_at(base, ps, x, mode));
                }
            }
            v
        })
        .collect();
    // The candidate (point, index) of each tacit run, in `integrals` order.
    let tacit_of = |mode: IntegralMode| usize::from(mode == IntegralMode::Output);
    let mut runs: Vec<(&ValidConfig, ControllerKind)> = Vec::new();
    for cs in &candidates {
        if let Ok(c) = &cs[0] {
            runs.push((c, ControllerKind::Pd));
        }
        for &mode in integrals {
            if let Ok(c) = &cs[tacit_of(mode)] {
                runs.push((c, ControllerKind::Tacit));
            }
        }
    }
    let mut records = record(&runs).into_iter();
    let mut next = |c: &CandidateConfig| match c {
        Ok(_) => records.next().expect("one record per run"),
        Err(e) => Err(RunError::from(e.clone())),
    };
    candidates
        .iter()
        .map(|cs| {
            let pd = next(&cs[0]);
            let mut out = Vec::new();
            for &mode in integrals {
                let c = &cs[tacit_of(mode)];
                let tacit = next(c);
                for (i, r) in Reading::ALL.iter().enumerate() {
                    if r.integral != mode {
                        continue;
                    }
                    let s = match (&pd, &tacit, c) {
                        (Ok(p), Ok(t), Ok(c)) => Scored::of(&judge(c, p, t), r.energy),
                        _ => Scored::failed(),
                    };
                    out.push((i, s));
                }
            }
            out
        })
        .collect()
}

/// The study ([`super::study`] without the checks it makes first): the
/// regimes set up, the random phase, the local phase, the shortlist and
/// its confirmation, the out-of-sample fits, and the tables' points
/// confirmed, in that order, each step reading what the ones before found.
pub(super) fn run_study(opts: &Options) -> Result<Study, SearchError> {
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
        runs: 0,
        reported: Default::default(),
    };
    let candidates = confirm::confirm_shortlist(&ctx, &study, &best);
    study.chosen = candidates.iter().position(|c| c.credible_and_phenomenon);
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
    study.runs = ctx.progress.runs.load(Ordering::Relaxed);
    Ok(study)
}

/// [`super::power_test`]: the random phase, then the power test in every
/// regime of `opts`.
pub(super) fn run_power_test(opts: &Options) -> Result<Power, SearchError> {
    let ctx = Context::new(opts)?;
    let random = random_phase(&ctx);
    let all: Vec<usize> = (0..opts.regimes.len()).collect();
    Ok(global::power(&ctx, &random, &all, opts.power_plants))
}

/// The random phase's points, in order: in each regime, the base's own
/// point, each seed configuration's, then `opts.points` draws uniform in
/// the parameters' (logarithmic) bounds. Each regime has a generator of
/// its own, seeded by the study's seed and the regime's name, so that a
/// regime's draws do not depend on the other regimes.
fn random_draws(ctx: &Context) -> Vec<(usize, Phase, Vec<f64>)> {
    let opts = ctx.opts;
    opts.regimes
        .iter()
        .enumerate()
        .flat_map(|(ri, r)| {
            let ps = &ctx.spaces[ri];
            let mut rng = SplitMix64::new(opts.seed ^ fnv1a64(r.name().as_bytes()));
            let mut xs = vec![(ri, Phase::Random, base_point(&ctx.bases[ri], ps))];
            for (_, seed) in &opts.seeds {
                let mut c = ctx.bases[ri].clone();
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
        .collect()
}

/// The random phase: every point of [`random_draws`] run (PD and tacit in
/// both integral modes, on the search engine within the search's limits)
/// and scored under every reading, one [`Point`] per reading, in the
/// draws' order whatever the thread count.
fn random_phase(ctx: &Context) -> Vec<Point> {
    let both = [IntegralMode::Feedback, IntegralMode::Output];
    let draws = random_draws(ctx);
    // Sixteen points at a time: 48 runs streamed through the rigid
    // engine's lanes, a lane whose run ends early taking the next.
    draws
        .par_chunks(CHUNK_POINTS)
        .with_max_len(1)
        .flat_map_iter(|chunk| {
            let points: Vec<(&Config, &[Param], &[f64])> = chunk
                .iter()
                .map(|(ri, _, x)| (&ctx.bases[*ri], &ctx.spaces[*ri][..], &x[..]))
                .collect();
            let record = |runs: &[(&ValidConfig, ControllerKind)]| {
                record_all(runs, ctx.opts.engine, Some(SEARCH_LIMITS))
            };
            let scored = evaluate_points(&points, &both, &record);
            ctx.progress.add(3 * chunk.len(), "random phase");
            chunk
                .iter()
                .zip(scored)
                .flat_map(|((ri, phase, x), scored)| {
                    scored.into_iter().map(move |(reading, s)| Point {
                        regime: *ri,
                        reading,
                        phase: *phase,
                        x: x.clone(),
                        value: s.value(&Objective::full()),
                        scored: s,
                    })
                })
        })
        .collect()
}

/// The local phase: one Nelder-Mead search per regime and reading on the
/// full objective from its best point so far; and, under the default
/// energy reading, one on Table I alone ([`Phase::TableFit`]), so that the
/// map shows what a fit to Table I alone implies. Returns every point the
/// searches evaluated, in the searches' order.
fn local_phase(ctx: &Context, points: &[Point]) -> Vec<Point> {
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
fn local_search(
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
