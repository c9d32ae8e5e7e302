//! What every phase of the search reads ([`Context`]): the options, each
//! regime's searched parameters and base configuration, the (regime,
//! reading) pairs searched and the progress counter; and the evaluation of
//! points, PD and tacit learning run and scored ([`evaluate_points`]).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use super::super::objective::{Reading, Scored};
use super::super::study::{regime_config, Options};
use super::runner::{self, Runner};
use crate::batch::search::space::{candidate_at, params, Param, Space};
use crate::batch::search::{CandidateConfig, SearchError, SEARCH_LIMITS};
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::sim::control::IntegralMode;
use crate::sim::engine::EngineKind;
use crate::sim::metrics::CycleLimits;
use crate::study::evaluation::{judge, record_all, Detail, RunRecord};

/// The runs started so far, counted by every phase from every thread, and
/// (with `show`) a line on stderr at most every 5 s naming the phase.
pub(super) struct Progress {
    pub(super) runs: AtomicUsize,
    show: bool,
    start: Instant,
    last: Mutex<Instant>,
}

impl Progress {
    pub(super) fn add(&self, n: usize, phase: &str) {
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
pub(super) struct Context<'a> {
    pub(super) opts: &'a Options,
    pub(super) spaces: Vec<Vec<Param>>,
    pub(super) bases: Vec<Config>,
    /// Every (regime, reading) pair, regime-major: the local phase searches
    /// each, and the shortlist draws from each.
    pub(super) searches: Vec<(usize, usize)>,
    pub(super) progress: Progress,
}

impl<'a> Context<'a> {
    /// The regimes' parameters and base configurations, each base
    /// validated so that a regime that cannot run is refused before any run
    /// starts; the progress clock starts here.
    pub(super) fn new(opts: &'a Options) -> Result<Context<'a>, SearchError> {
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
    pub(super) fn score(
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
    /// limits ([`super::runner::pooled`] with `--jobs` workers); the results in
    /// `jobs`' order.
    pub(super) fn pooled<J: Sync, T: Send>(
        &self,
        jobs: &[J],
        search: impl Fn(&J, &Runner) -> T + Sync,
    ) -> Vec<T> {
        let limits = (self.opts.engine, Some(SEARCH_LIMITS));
        runner::pooled(jobs, self.opts.jobs, limits, search)
    }

    /// The evaluations of regime `ri`'s searches: (Nelder-Mead, CMA-ES), the
    /// per-joint budgets where its gains are per joint.
    pub(super) fn budgets(&self, ri: usize) -> (usize, usize) {
        let o = self.opts;
        if o.regimes[ri].per_joint {
            (o.local_evals_per_joint, o.global_evals_per_joint)
        } else {
            (o.local_evals, o.global_evals)
        }
    }

    /// A search's evaluation: [`Context::score_on`] on the search engine,
    /// within the search's limits.
    pub(super) fn search_score(
        &self,
        ri: usize,
        x: &[f64],
        k: usize,
        runner: Option<&Runner>,
    ) -> Scored {
        self.score_on(ri, x, k, self.opts.engine, Some(SEARCH_LIMITS), runner)
    }

    /// [`Context::score`], the runs handed to `runner` when there is one
    /// (the same scores).
    pub(super) fn score_on(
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
        let record = |runs: &[(&ValidConfig, Law)]| match runner {
            Some(r) => r.record(runs),
            None => record_all(runs, engine, limits, Detail::Score),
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
type Record<'r> = dyn Fn(&[(&ValidConfig, Law)]) -> Vec<Result<RunRecord, RunError>> + 'r;

/// Runs PD and tacit in `integrals` of the configuration at each (base,
/// space, x) of `points`, scored under every reading of those modes:
/// (reading index, scores) per point, in order. The runs are recorded
/// together by `record` ([`record_all`], or a [`Runner`]'s queue), so that
/// the rigid engine's go batched; the scores are the same either way.
pub(super) fn evaluate_points(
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
    let mut runs: Vec<(&ValidConfig, Law)> = Vec::new();
    for cs in &candidates {
        if let Ok(c) = &cs[0] {
            runs.push((c, Law::PD));
        }
        for &mode in integrals {
            if let Ok(c) = &cs[tacit_of(mode)] {
                runs.push((c, Law::TACIT));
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
