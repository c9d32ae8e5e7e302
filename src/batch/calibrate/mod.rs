//! Calibration of the gains the paper leaves open: a search over k, A, B and C
//! (and, as options, per-joint gains, the inertia scaling and the step size)
//! for the configuration whose Table I best matches the paper's 14 cells and
//! whose tacit/PD vertical displacement ratio is closest to the paper's 1.25
//! (claim C7), under each reading of docs/model.md section 2:
//!
//! - the energy of a cell: E = 2 pi W_abs (`e`, our default) or W_abs
//!   (`wabs`), where W_abs = sum_i integral |tau_i thetadot_i| dt over the cycle;
//! - the integral term: `feedback` or `output` mode.
//!
//! The outputs are measured, never adjusted: only the gains are searched.
//!
//! # Objective
//!
//! For the 14 cells, the relative residual r = (model - paper) / paper; for
//! the ratio, r = ratio / 1.25 - 1; the loss is the mean of the 15 squared
//! residuals (its square root is the RMS relative error). A run that fails or
//! lacks a cell scores infinity.
//!
//! # Search
//!
//! In the logarithms of the parameters, inside fixed bounds. First a random
//! phase: the base configuration's own gains, then points drawn uniformly in
//! the box by [`crate::batch::rng::SplitMix64`] from the seed; each point costs three runs (PD,
//! tacit in feedback mode, tacit in output mode) and scores all four
//! readings. Then, for each reading, a Nelder-Mead search from its best point,
//! two runs (PD and tacit) per evaluation. Half the budget (in 60-s runs)
//! goes to each phase. Runs go in parallel on a local rayon pool; the result
//! depends only on the seed, the budget and the base configuration.
//!
//! # Assessment
//!
//! Then, unless skipped, each reading's reported configuration is assessed
//! as `reach assess` assesses its file ([`verdict`]), and the verdicts are
//! written beside the fits.

pub mod objective;
pub mod verdict;

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

pub use objective::{fit, measure, measure_all, Cell, Fit, Measure, ObjectiveInputs, Reading};
pub use verdict::{assess_reported, format_assessment, ReportedAssessment, Verdict};

use crate::batch::rng::{round_sig, SplitMix64};
use crate::batch::search::optimiser::nelder_mead;
use crate::batch::search::space::{base_point, candidate_at, config_at, params, Param, Space};
use crate::batch::search::{check_reaches_table1, search_pool, SearchError};
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::io::{write_atomic, write_csv, OutputError};
use crate::paper::{self, DISPLACEMENT_RATIO};
use crate::sim::control::IntegralMode;
use crate::sim::engine::EngineKind;
use crate::sim::lanes::LANES;
use crate::sim::metrics::CycleLimits;

/// Why a calibration did not run: [`SearchError`].
pub type CalibrateError = SearchError;

/// How to calibrate.
#[derive(Debug, Clone)]
pub struct Options {
    /// The configuration whose gains are searched (its duration must reach
    /// Table I's last time, 60 s).
    pub base: ValidConfig,
    /// The engine of every run.
    pub engine: EngineKind,
    /// The number of simulated runs (each sim.duration long) to spend.
    pub budget: usize,
    /// The seed of the random phase.
    pub seed: u64,
    /// Worker threads.
    pub jobs: usize,
    /// What is searched.
    pub space: Space,
    /// Progress lines on stderr.
    pub progress: bool,
    /// The bounds at which a candidate's run is abandoned (`None`: every
    /// run goes to the end).
    pub limits: Option<CycleLimits>,
    /// Another engine on which every reported point is run again, and its
    /// fit reported beside the search's (typically ODE after a search on
    /// the rigid engine).
    pub confirm: Option<EngineKind>,
}

/// The outcome for one reading.
#[derive(Debug, Clone, Serialize)]
pub struct ReadingResult {
    /// The reading.
    pub reading: Reading,
    /// `e-feedback` etc.
    pub name: String,
    /// The base configuration's gains under this reading.
    pub baseline: Fit,
    /// The best configuration found.
    pub best: Fit,
    /// The best configuration run again on the confirmation engine, if any.
    pub confirmed: Option<Fit>,
    /// The searched values of the best configuration.
    pub params: BTreeMap<String, f64>,
    /// Objective evaluations in the local search.
    pub local_evaluations: usize,
    /// `reach assess`'s verdict on the written configuration
    /// ([`assess_reported`]); `None` until assessed, and then not written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub assessment: Option<ReportedAssessment>,
    /// The best configuration, complete.
    #[serde(skip)]
    pub config: Config,
}

/// The outcome of a calibration.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The seed.
    pub seed: u64,
    /// The budget (runs).
    pub budget: usize,
    /// Runs spent.
    pub runs: usize,
    /// Points of the random phase.
    pub random_points: usize,
    /// The engine.
    pub engine: EngineKind,
    /// The engine the reported points were confirmed on, if any.
    pub confirm: Option<EngineKind>,
    /// The candidates' limits, if any.
    pub limits: Option<CycleLimits>,
    /// Search runs abandoned at the limits.
    pub abandoned: usize,
    /// What was searched.
    pub space: Space,
    /// The names of the searched parameters.
    pub parameters: Vec<String>,
    /// One result per reading, in [`Reading::ALL`] order.
    pub readings: Vec<ReadingResult>,
}

/// Counts the runs spent and prints progress.
struct Counter {
    runs: usize,
    budget: usize,
    start: Instant,
    last: Instant,
    show: bool,
}

impl Counter {
    fn add(&mut self, n: usize) {
        self.runs += n;
        if self.show && (self.last.elapsed().as_secs_f64() >= 2.0 || self.runs >= self.budget) {
            self.last = Instant::now();
            let el = self.start.elapsed().as_secs_f64();
            let left = el / self.runs as f64 * self.budget.saturating_sub(self.runs) as f64;
            crate::io::console::note_line!(
                "calibrate: {}/{} runs, {:.0} s elapsed, about {:.0} s left",
                self.runs,
                self.budget,
                el,
                left
            );
        }
    }
}

/// The largest `--budget`: a million runs of 60 s, days of computing on
/// the rigid engine, a quarter of a gigabyte of points held.
pub const MAX_BUDGET: usize = 1_000_000;

/// Bytes held per point of the random phase: its coordinates (`params`
/// values) and its three runs' objective inputs with their vectors and
/// status text (an abandoned run's reason, some 100 bytes, counted).
fn point_bytes(params: usize) -> u64 {
    const ALLOC: usize = 16;
    let coords = std::mem::size_of::<Vec<f64>>() + params * 8 + ALLOC;
    let cells = 2 * (paper::TABLE1.len() * std::mem::size_of::<Option<f64>>() + ALLOC);
    let inputs = std::mem::size_of::<ObjectiveInputs>() + cells + 128 + ALLOC;
    (coords + 3 * inputs) as u64
}

/// The random points a worker hands the batched engine at once (their
/// three runs each): enough that a lane whose run is abandoned early takes
/// another run, few enough that both workers stay busy.
pub const CHUNK_POINTS: usize = 4 * LANES;

/// The most [`calibrate`] of `opts` holds at once (bytes, the process
/// itself not counted): the random phase's points, each with its three
/// runs' objective inputs, held to the end; and the cycles of a chunk of
/// runs ([`CHUNK_POINTS`] points' three runs) per worker (the runs record
/// no series).
pub fn peak_bytes(opts: &Options) -> u64 {
    let ps = params(opts.space, opts.base.arm.segments.len());
    let points = (opts.budget / 2 / 3).max(1) as u64;
    // Each worker holds a chunk of points' three runs at once.
    let held = opts.jobs.max(1) as u64 * 3 * CHUNK_POINTS as u64;
    let runs = crate::study::memory::run_bytes(&opts.base).saturating_mul(held);
    points
        .saturating_mul(point_bytes(ps.len()))
        .saturating_add(runs)
}

/// The three runs of a random point: PD, tacit learning in feedback mode
/// and in output mode.
type Triple = (ObjectiveInputs, ObjectiveInputs, ObjectiveInputs);

/// What the calibration's phases share: the options, the base
/// configuration on the search engine, its parameters, and the counts of
/// runs made and abandoned.
struct Search<'a> {
    opts: &'a Options,
    base: ValidConfig,
    ps: Vec<Param>,
    counter: Mutex<Counter>,
    abandoned: AtomicUsize,
}

impl Search<'_> {
    /// Counts `runs`, and those of them abandoned at the limits.
    fn count(&self, runs: &[&ObjectiveInputs]) {
        let n = runs.iter().filter(|r| r.abandoned).count();
        self.abandoned.fetch_add(n, Ordering::Relaxed);
        self.counter
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .add(runs.len());
    }

    /// The random phase's points: the base's own, then draws uniform in the
    /// parameters' (logarithmic) bounds, `budget / 6` in all.
    fn random_points(&self) -> Vec<Vec<f64>> {
        let random_points = (self.opts.budget / 2 / 3).max(1);
        let mut rng = SplitMix64::new(self.opts.seed);
        let mut points = vec![base_point(&self.base, &self.ps)];
        while points.len() < random_points {
            points.push(
                self.ps
                    .iter()
                    .map(|p| p.lo + rng.next_f64() * (p.hi - p.lo))
                    .collect(),
            );
        }
        points
    }

    /// Every random point's three runs, measured, in order (on the current
    /// pool's workers).
    fn random_phase(&self, points: &[Vec<f64>]) -> Vec<Triple> {
        let (base, ps) = (&self.base, &self.ps[..]);
        // Sixteen points at a time: 48 runs streamed through the rigid
        // engine's lanes, a lane whose run ends early taking the next.
        points
            .par_chunks(CHUNK_POINTS)
            .with_max_len(1)
            .flat_map_iter(|chunk| {
                let candidates: Vec<_> = chunk
                    .iter()
                    .map(|x| {
                        (
                            candidate_at(base, ps, x, IntegralMode::Feedback),
                            candidate_at(base, ps, x, IntegralMode::Output),
                        )
                    })
                    .collect();
                let runs: Vec<_> = candidates
                    .iter()
                    .flat_map(|(fb, out)| [(fb, Law::PD), (fb, Law::TACIT), (out, Law::TACIT)])
                    .collect();
                let mut m = measure_all(&runs, self.opts.engine, self.opts.limits).into_iter();
                let triples: Vec<Triple> = (0..chunk.len())
                    .map(|_| {
                        let mut next = || m.next().expect("three runs a point");
                        let r = (next(), next(), next());
                        self.count(&[&r.0, &r.1, &r.2]);
                        r
                    })
                    .collect();
                triples
            })
            .collect()
    }

    /// The local phase of `reading`: Nelder-Mead from its best random point
    /// (the first of equal losses), `local_evals` evaluations; the reported
    /// point run again on the confirmation engine.
    fn local_phase(
        &self,
        reading: Reading,
        points: &[Vec<f64>],
        measured: &[Triple],
        local_evals: usize,
    ) -> ReadingResult {
        let (base, ps, opts) = (&self.base, &self.ps[..], self.opts);
        // The best point scored as it goes: a vector of every point's fit,
        // per reading at once, would hold 4 kB a point.
        let baseline = score(reading, &measured[0]);
        let (i0, f0) =
            measured
                .iter()
                .enumerate()
                .skip(1)
                .fold((0, baseline.clone()), |best, (i, m)| {
                    let f = score(reading, m);
                    if f.loss.total_cmp(&best.1.loss).is_lt() {
                        (i, f)
                    } else {
                        best
                    }
                });
        let mut best = (points[i0].clone(), f0.clone());
        let mut objective = |x: &[f64]| -> f64 {
            let c = candidate_at(base, ps, x, reading.integral);
            let both = [(&c, Law::PD), (&c, Law::TACIT)];
            let mut m = measure_all(&both, opts.engine, opts.limits).into_iter();
            let (pd, tacit) = (m.next().expect("PD"), m.next().expect("tacit"));
            self.count(&[&pd, &tacit]);
            let f = fit(reading.measure, &pd, &tacit);
            let loss = f.loss;
            if loss < best.1.loss {
                best = (x.to_vec(), f);
            }
            loss
        };
        let (_, _, used) = nelder_mead(&mut objective, &points[i0], f0.loss, 0.5, local_evals);
        let (x, best_fit) = best;
        let config = config_at(base, ps, &x, reading.integral);
        let params = ps
            .iter()
            .zip(&x)
            .map(|(p, &xi)| {
                let v = match p.name.as_str() {
                    "sim.control_period" => config.sim.control_period,
                    _ => round_sig(xi.clamp(p.lo, p.hi).exp(), 6),
                };
                (p.name.clone(), v)
            })
            .collect();
        // The reported point, run again to the end on the confirmation
        // engine.
        let (config, confirmed) = match opts.confirm {
            None => (config, None),
            Some(other) => {
                let mut c = config;
                c.sim.engine = other;
                let valid = c.clone().validated();
                let pd = measure(&valid, Law::PD, other, None);
                let tacit = measure(&valid, Law::TACIT, other, None);
                let f = fit(reading.measure, &pd, &tacit);
                (c, Some(f))
            }
        };
        ReadingResult {
            reading,
            name: reading.name(),
            baseline,
            best: best_fit,
            confirmed,
            params,
            local_evaluations: used,
            assessment: None,
            config,
        }
    }
}

/// The fit of a random point's runs under `r`: PD with tacit learning in
/// the reading's integral mode.
fn score(r: Reading, m: &Triple) -> Fit {
    let tacit = match r.integral {
        IntegralMode::Feedback => &m.1,
        IntegralMode::Output => &m.2,
    };
    fit(r.measure, &m.0, tacit)
}

/// Runs the calibration.
///
/// # Errors
///
/// [`SearchError::Invalid`] for a base configuration too short for Table
/// I, or a budget below 6 runs or above [`MAX_BUDGET`] (nothing runs);
/// [`SearchError::Pool`] when the workers cannot start. A run that fails
/// scores infinity and is not an error.
pub fn calibrate(opts: &Options) -> Result<Calibration, CalibrateError> {
    check_reaches_table1(&opts.base, "calibration")?;
    if !(6..=MAX_BUDGET).contains(&opts.budget) {
        return Err(SearchError::Invalid(format!(
            "--budget {} must be in 6 ..= {MAX_BUDGET} runs",
            opts.budget
        )));
    }
    let base = opts.base.with_engine(opts.engine);
    let ps = params(opts.space, base.arm.segments.len());
    let pool = search_pool(opts.jobs)?;
    let search = Search {
        opts,
        base,
        ps,
        counter: Mutex::new(Counter {
            runs: 0,
            budget: opts.budget,
            start: Instant::now(),
            last: Instant::now(),
            show: opts.progress,
        }),
        abandoned: AtomicUsize::new(0),
    };
    let points = search.random_points();
    let measured = pool.install(|| search.random_phase(&points));
    // The local phase, the readings in parallel.
    let spent = 3 * points.len();
    let local_evals = opts.budget.saturating_sub(spent) / Reading::ALL.len() / 2;
    let results: Vec<ReadingResult> = pool.install(|| {
        Reading::ALL
            .par_iter()
            .map(|&reading| search.local_phase(reading, &points, &measured, local_evals))
            .collect()
    });
    let runs = search
        .counter
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .runs;
    Ok(Calibration {
        seed: opts.seed,
        budget: opts.budget,
        runs,
        random_points: points.len(),
        engine: opts.engine,
        confirm: opts.confirm,
        limits: opts.limits,
        abandoned: search.abandoned.into_inner(),
        space: opts.space,
        parameters: search.ps.iter().map(|p| p.name.clone()).collect(),
        readings: results,
    })
}

/// Formats one reading's fit beside the paper's Table I: the search's, then
/// the confirmation's when there is one.
pub fn format_fit(r: &ReadingResult, cal: &Calibration) -> String {
    let mut s = format!(
        "{}: loss {:.5} (RMS relative residual {:.1} %) on {}, baseline loss {:.5}\n  {}\n",
        r.name,
        r.best.loss,
        100.0 * r.best.rms(),
        cal.engine,
        r.baseline.loss,
        r.params
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += &format_table(r.reading, &r.best, cal.engine);
    if let (Some(f), Some(other)) = (&r.confirmed, cal.confirm) {
        s += &format!(
            "  confirmed on {other}: loss {:.5} (RMS relative residual {:.1} %)\n",
            f.loss,
            100.0 * f.rms()
        );
        s += &format_table(r.reading, f, other);
    }
    s
}

/// One fit's table of Table I's cells and the displacement ratio.
fn format_table(reading: Reading, f: &Fit, engine: EngineKind) -> String {
    let unit = match reading.measure {
        Measure::E => "E = 2 pi W_abs",
        Measure::Wabs => "W_abs",
    };
    let mut s = format!(
        "  {:>6} {:>9} {:>9} {:>8} {:>9} {:>9} {:>8}   ({unit}, J, {engine})\n",
        "t (s)", "PD", "paper", "resid", "tacit", "paper", "resid"
    );
    let n = paper::TABLE1.len();
    let v = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |x| format!("{x:.p$}"));
    for i in 0..n {
        let (pd, ta) = (&f.cells[i], &f.cells[n + i]);
        s += &format!(
            "  {:>6} {:>9} {:>9.1} {:>7}% {:>9} {:>9.1} {:>7}%\n",
            pd.time_s,
            v(pd.model_j, 2),
            pd.paper_j,
            v(pd.residual.map(|r| 100.0 * r), 1),
            v(ta.model_j, 2),
            ta.paper_j,
            v(ta.residual.map(|r| 100.0 * r), 1),
        );
    }
    s += &format!(
        "  tacit/PD vertical displacement ratio {} (paper {DISPLACEMENT_RATIO}, residual {}%)\n",
        v(f.ratio, 3),
        v(f.ratio_residual.map(|r| 100.0 * r), 1)
    );
    s
}

/// Every file [`write()`] may write in its folder.
pub fn output_names() -> Vec<String> {
    let mut v: Vec<String> = Reading::ALL
        .iter()
        .map(|r| format!("{}.toml", r.name()))
        .collect();
    v.extend(["calibration.txt", "calibration.json", "calibration.csv"].map(String::from));
    v
}

/// Writes the calibration to `dir`: `<reading>.toml` (a complete
/// configuration, loadable by `--config`, with the fit in its comments),
/// `calibration.csv` (every cell's residual per reading), `calibration.json`
/// and `calibration.txt` (the tables), the last two with each reading's
/// assessment when [`assess_reported`] has run (the TOML and CSV files are
/// the same either way).
///
/// # Errors
///
/// An [`OutputError`] naming the file or folder that cannot be written.
pub fn write(dir: &Path, cal: &Calibration) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let mut text = String::new();
    for r in &cal.readings {
        let table = format_fit(r, cal);
        text += &table;
        // Named as it lies beside calibration.txt, in the same folder.
        let here = format!("{}.toml", r.name);
        text += &format_assessment(r, &here).unwrap_or_default();
        text.push('\n');
        let mut toml = format!(
            "# reach calibrate, reading {} (seed {}, budget {} runs, searched on {}{}).\n\
             # Searched: {}. Loss {:.6} (RMS relative residual {:.2} %).\n#\n",
            r.name,
            cal.seed,
            cal.budget,
            cal.engine,
            cal.confirm
                .map_or(String::new(), |e| format!(", confirmed on {e}")),
            cal.parameters.join(", "),
            r.best.loss,
            100.0 * r.best.rms()
        );
        for line in table.lines() {
            toml += &format!("# {line}\n");
        }
        toml += "\n";
        toml += &r.config.to_toml();
        write_atomic(&dir.join(format!("{}.toml", r.name)), toml.as_bytes())?;
    }
    write_atomic(&dir.join("calibration.txt"), text.as_bytes())?;
    let mut json = serde_json::to_vec_pretty(cal).expect("a calibration serialises");
    json.push(b'\n');
    write_atomic(&dir.join("calibration.json"), &json)?;
    write_csv(&dir.join("calibration.csv"), |w| {
        w.write_record([
            "reading", "engine", "cell", "time_s", "model", "paper", "residual", "loss",
        ])?;
        let o = |x: Option<f64>| x.map(|x| format!("{x}")).unwrap_or_default();
        for r in &cal.readings {
            let fits =
                std::iter::once((cal.engine, &r.best)).chain(cal.confirm.zip(r.confirmed.as_ref()));
            for (engine, f) in fits {
                for c in &f.cells {
                    w.write_record([
                        r.name.clone(),
                        engine.to_string(),
                        format!("{}_j", c.controller),
                        format!("{}", c.time_s),
                        o(c.model_j),
                        format!("{}", c.paper_j),
                        o(c.residual),
                        format!("{}", f.loss),
                    ])?;
                }
                w.write_record([
                    r.name.clone(),
                    engine.to_string(),
                    "vertical_displacement_ratio".into(),
                    String::new(),
                    o(f.ratio),
                    format!("{DISPLACEMENT_RATIO}"),
                    o(f.ratio_residual),
                    format!("{}", f.loss),
                ])?;
            }
        }
        Ok(())
    })
}
