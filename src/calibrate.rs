//! Calibration of the gains the paper leaves open: a search over k, A, B and C
//! (and, as options, per-joint gains, the inertia scaling and the step size)
//! for the configuration whose Table I best matches the paper's 14 cells and
//! whose tacit/PD vertical displacement ratio is closest to the paper's 1.25
//! (claim C7), under each reading of SPEC.md section 2:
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
//! the box by [`SplitMix64`] from the seed; each point costs three runs (PD,
//! tacit in feedback mode, tacit in output mode) and scores all four
//! readings. Then, for each reading, a Nelder-Mead search from its best point,
//! two runs (PD and tacit) per evaluation. Half the budget (in 60-s runs)
//! goes to each phase. Runs go in parallel on a local rayon pool; the result
//! depends only on the seed, the budget and the base configuration.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context};
use rayon::prelude::*;
use serde::Serialize;

use crate::config::{Config, ControllerKind, PAPER_TABLE1};
use crate::control::IntegralMode;
use crate::engine::EngineKind;
use crate::experiment;
use crate::metrics::window_ending_at;
use crate::sweep::{round_sig, SplitMix64};

/// The paper's tacit/PD vertical displacement ratio (claim C7: "about 25 %
/// longer").
pub const PAPER_RATIO: f64 = 1.25;

/// What a Table I cell measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// E = 2 pi W_abs (J), SPEC.md section 2's default reading.
    E,
    /// W_abs (J), the reading without the 2 pi factor.
    Wabs,
}

/// A reading of SPEC.md section 2: the energy measure and the integral mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Reading {
    /// The energy of a cell.
    pub measure: Measure,
    /// The integral term of the tacit controller.
    pub integral: IntegralMode,
}

impl Reading {
    /// The four readings, in the order of the reports.
    pub const ALL: [Reading; 4] = [
        Reading {
            measure: Measure::E,
            integral: IntegralMode::Feedback,
        },
        Reading {
            measure: Measure::E,
            integral: IntegralMode::Output,
        },
        Reading {
            measure: Measure::Wabs,
            integral: IntegralMode::Feedback,
        },
        Reading {
            measure: Measure::Wabs,
            integral: IntegralMode::Output,
        },
    ];

    /// `e-feedback`, `wabs-output`, ...: the reading's file name.
    pub fn name(&self) -> String {
        format!(
            "{}-{}",
            match self.measure {
                Measure::E => "e",
                Measure::Wabs => "wabs",
            },
            match self.integral {
                IntegralMode::Feedback => "feedback",
                IntegralMode::Output => "output",
            }
        )
    }
}

/// What the search varies besides the shared k, A, B and C.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Space {
    /// A, B and C per joint instead of one value for all joints.
    pub per_joint: bool,
    /// The inertia scale factor (arm.inertia_scale), in [0.1, 3].
    pub inertia: bool,
    /// The control period (sim.control_period), one of [`STEPS`].
    pub step: bool,
}

/// The control periods (s) the step-size search chooses from (each divides
/// the 2-s cycle into whole steps).
pub const STEPS: [f64; 5] = [0.00025, 0.0005, 0.001, 0.002, 0.004];

/// One searched parameter, bounded in its logarithm.
#[derive(Debug, Clone)]
struct Param {
    name: String,
    lo: f64,
    hi: f64,
}

fn params(space: Space, joints: usize) -> Vec<Param> {
    let p = |name: String, lo: f64, hi: f64| Param {
        name,
        lo: lo.ln(),
        hi: hi.ln(),
    };
    // Bounds: k in N/m, A in N m/rad, B in N m s/rad, C in 1/s.
    let mut v = vec![p("controller.k".into(), 5.0, 5000.0)];
    for (g, lo, hi) in [("a", 0.001, 50.0), ("b", 0.005, 50.0), ("c", 0.001, 30.0)] {
        if space.per_joint {
            v.extend((0..joints).map(|i| p(format!("controller.{g}[{i}]"), lo, hi)));
        } else {
            v.push(p(format!("controller.{g}"), lo, hi));
        }
    }
    if space.inertia {
        v.push(p("arm.inertia_scale".into(), 0.1, 3.0));
    }
    if space.step {
        v.push(p(
            "sim.control_period".into(),
            STEPS[0],
            STEPS[STEPS.len() - 1],
        ));
    }
    v
}

/// The base configuration's own point (clamped to the bounds).
fn base_point(base: &Config, ps: &[Param]) -> Vec<f64> {
    ps.iter()
        .map(|p| {
            let c = &base.controller;
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let joint = |v: &[f64], name: &str| -> f64 {
                match name.split_once('[') {
                    Some((_, i)) => v[i.trim_end_matches(']').parse::<usize>().unwrap_or(0)],
                    None => mean(v),
                }
            };
            let x = match p.name.as_str() {
                "controller.k" => c.k,
                "arm.inertia_scale" => base.arm.inertia_scale,
                "sim.control_period" => base.sim.control_period,
                n if n.starts_with("controller.a") => joint(&c.a, n),
                n if n.starts_with("controller.b") => joint(&c.b, n),
                _ => joint(&c.c, &p.name),
            };
            x.max(1e-300).ln().clamp(p.lo, p.hi)
        })
        .collect()
}

/// The configuration at point `x` (logarithms): values rounded to 6
/// significant digits, the control period snapped to [`STEPS`].
fn config_at(base: &Config, ps: &[Param], x: &[f64], integral: IntegralMode) -> Config {
    let mut c = base.clone();
    c.controller.integral = integral;
    for (p, &xi) in ps.iter().zip(x) {
        let v = round_sig(xi.clamp(p.lo, p.hi).exp(), 6);
        let set = |vec: &mut Vec<f64>, name: &str| match name.split_once('[') {
            Some((_, i)) => {
                let i: usize = i.trim_end_matches(']').parse().expect("a joint index");
                vec[i] = v;
            }
            None => vec.iter_mut().for_each(|e| *e = v),
        };
        match p.name.as_str() {
            "controller.k" => c.controller.k = v,
            "arm.inertia_scale" => c.arm.inertia_scale = v,
            "sim.control_period" => {
                c.sim.control_period = *STEPS
                    .iter()
                    .min_by(|a, b| (a.ln() - xi).abs().total_cmp(&(b.ln() - xi).abs()))
                    .expect("STEPS is not empty");
            }
            n if n.starts_with("controller.a") => set(&mut c.controller.a, n),
            n if n.starts_with("controller.b") => set(&mut c.controller.b, n),
            n => set(&mut c.controller.c, n),
        }
    }
    c
}

/// The measures of one run that the objective needs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMeasures {
    /// E (J) of the windows ending at Table I's times.
    pub e: Vec<Option<f64>>,
    /// W_abs (J) of the same windows.
    pub wabs: Vec<Option<f64>>,
    /// Last-cycle vertical displacement (m).
    pub vertical_displacement_m: Option<f64>,
    /// `ok` or the error.
    pub status: String,
}

fn measure(config: &Config, kind: ControllerKind, engine: EngineKind) -> RunMeasures {
    match experiment::run(config, kind, engine, None) {
        Ok(r) => {
            let dt = config.sim.control_period;
            let cell = |t: f64| window_ending_at(&r.cycles, t, dt);
            RunMeasures {
                e: PAPER_TABLE1
                    .iter()
                    .map(|row| cell(row.0).map(|c| c.energy_j))
                    .collect(),
                wabs: PAPER_TABLE1
                    .iter()
                    .map(|row| cell(row.0).map(|c| c.work_abs_j))
                    .collect(),
                vertical_displacement_m: r.last_cycle().map(|c| c.vertical_displacement_m),
                status: "ok".into(),
            }
        }
        Err(e) => RunMeasures {
            e: vec![None; PAPER_TABLE1.len()],
            wabs: vec![None; PAPER_TABLE1.len()],
            vertical_displacement_m: None,
            status: format!("{e:#}"),
        },
    }
}

/// One cell of the fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// `pd` or `tacit`.
    pub controller: &'static str,
    /// Table I's time (s).
    pub time_s: f64,
    /// The simulated value (J), if the run reached it.
    pub model_j: Option<f64>,
    /// The paper's value (J).
    pub paper_j: f64,
    /// (model - paper) / paper.
    pub residual: Option<f64>,
}

/// How well a PD run and a tacit run match the paper under a reading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// The 14 cells, PD first.
    pub cells: Vec<Cell>,
    /// Tacit over PD last-cycle vertical displacement.
    pub ratio: Option<f64>,
    /// ratio / 1.25 - 1.
    pub ratio_residual: Option<f64>,
    /// Mean of the 15 squared residuals (infinite when one is missing).
    pub loss: f64,
}

impl Fit {
    /// The RMS relative residual, sqrt(loss).
    pub fn rms(&self) -> f64 {
        self.loss.sqrt()
    }
}

/// Scores a PD run and a tacit run under `measure`.
pub fn fit(measure: Measure, pd: &RunMeasures, tacit: &RunMeasures) -> Fit {
    let mut cells = Vec::with_capacity(2 * PAPER_TABLE1.len());
    for (name, run, col) in [("pd", pd, 1), ("tacit", tacit, 2)] {
        let values = match measure {
            Measure::E => &run.e,
            Measure::Wabs => &run.wabs,
        };
        for (row, v) in PAPER_TABLE1.iter().zip(values) {
            let paper = if col == 1 { row.1 } else { row.2 };
            cells.push(Cell {
                controller: name,
                time_s: row.0,
                model_j: *v,
                paper_j: paper,
                residual: v.map(|v| (v - paper) / paper),
            });
        }
    }
    let ratio = match (tacit.vertical_displacement_m, pd.vertical_displacement_m) {
        (Some(t), Some(p)) if p > 0.0 => Some(t / p),
        _ => None,
    };
    let ratio_residual = ratio.map(|r| r / PAPER_RATIO - 1.0);
    let residuals: Vec<Option<f64>> = cells
        .iter()
        .map(|c| c.residual)
        .chain([ratio_residual])
        .collect();
    let loss = if residuals.iter().all(|r| r.is_some_and(f64::is_finite)) {
        residuals.iter().map(|r| r.unwrap().powi(2)).sum::<f64>() / residuals.len() as f64
    } else {
        f64::INFINITY
    };
    Fit {
        cells,
        ratio,
        ratio_residual,
        loss,
    }
}

/// How to calibrate.
#[derive(Debug, Clone)]
pub struct Options {
    /// The configuration whose gains are searched (its duration must reach
    /// Table I's last time, 60 s).
    pub base: Config,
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
    /// The searched values of the best configuration.
    pub params: BTreeMap<String, f64>,
    /// Objective evaluations in the local search.
    pub local_evaluations: usize,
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
    /// What was searched.
    pub space: Space,
    /// The names of the searched parameters.
    pub parameters: Vec<String>,
    /// One result per reading, in [`Reading::ALL`] order.
    pub readings: Vec<ReadingResult>,
}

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
            eprintln!(
                "calibrate: {}/{} runs, {:.0} s elapsed, about {:.0} s left",
                self.runs, self.budget, el, left
            );
        }
    }
}

/// Nelder-Mead minimisation of `f` from `x0` with initial steps `step`, for
/// at most `evals` evaluations of `f`. Returns the best point and value.
fn nelder_mead(
    f: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    f0: f64,
    step: f64,
    evals: usize,
) -> (Vec<f64>, f64, usize) {
    let n = x0.len();
    let mut used = 0;
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(x0.to_vec(), f0)];
    for i in 0..n {
        if used >= evals {
            break;
        }
        let mut x = x0.to_vec();
        x[i] += step;
        let fx = f(&x);
        used += 1;
        simplex.push((x, fx));
    }
    let sort = |s: &mut Vec<(Vec<f64>, f64)>| s.sort_by(|a, b| a.1.total_cmp(&b.1));
    sort(&mut simplex);
    if simplex.len() < n + 1 {
        let (x, fx) = simplex.swap_remove(0);
        return (x, fx, used);
    }
    while used < evals {
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|p| p.0[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (c - w))
                .collect()
        };
        let xr = along(1.0);
        let fr = f(&xr);
        used += 1;
        if fr < simplex[0].1 {
            if used < evals {
                let xe = along(2.0);
                let fe = f(&xe);
                used += 1;
                simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
            } else {
                simplex[n] = (xr, fr);
            }
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            if used >= evals {
                break;
            }
            let (xc, fc) = if fr < worst.1 {
                let x = along(0.5);
                let fx = f(&x);
                (x, fx)
            } else {
                let x = along(-0.5);
                let fx = f(&x);
                (x, fx)
            };
            used += 1;
            if fc < worst.1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                // Shrink toward the best point.
                let best = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    if used >= evals {
                        break;
                    }
                    p.0 = best
                        .iter()
                        .zip(&p.0)
                        .map(|(b, x)| b + 0.5 * (x - b))
                        .collect();
                    p.1 = f(&p.0);
                    used += 1;
                }
            }
        }
        sort(&mut simplex);
    }
    let (x, fx) = simplex.swap_remove(0);
    (x, fx, used)
}

/// Runs the calibration.
pub fn calibrate(opts: &Options) -> anyhow::Result<Calibration> {
    let last = PAPER_TABLE1[PAPER_TABLE1.len() - 1].0;
    if opts.base.sim.duration + 0.5 * opts.base.sim.control_period < last {
        bail!(
            "sim.duration = {} s: calibration needs at least {last} s (Table I's last time)",
            opts.base.sim.duration
        );
    }
    if opts.budget < 6 {
        bail!("--budget {}: at least 6 runs are needed", opts.budget);
    }
    let mut base = opts.base.clone();
    base.sim.engine = opts.engine;
    base.validate().context("the base configuration")?;
    let ps = params(opts.space, base.arm.segments.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .context("cannot start the worker threads")?;
    let counter = Mutex::new(Counter {
        runs: 0,
        budget: opts.budget,
        start: Instant::now(),
        last: Instant::now(),
        show: opts.progress,
    });
    let count = |n: usize| counter.lock().unwrap_or_else(|e| e.into_inner()).add(n);

    // Random phase.
    let random_points = (opts.budget / 2 / 3).max(1);
    let mut rng = SplitMix64::new(opts.seed);
    let mut points = vec![base_point(&base, &ps)];
    while points.len() < random_points {
        points.push(
            ps.iter()
                .map(|p| p.lo + rng.next_f64() * (p.hi - p.lo))
                .collect(),
        );
    }
    let engine = opts.engine;
    type Triple = (RunMeasures, RunMeasures, RunMeasures);
    let measured: Vec<Triple> = pool.install(|| {
        points
            .par_iter()
            .with_max_len(1)
            .map(|x| {
                let fb = config_at(&base, &ps, x, IntegralMode::Feedback);
                let out = config_at(&base, &ps, x, IntegralMode::Output);
                let r = (
                    measure(&fb, ControllerKind::Pd, engine),
                    measure(&fb, ControllerKind::Tacit, engine),
                    measure(&out, ControllerKind::Tacit, engine),
                );
                count(3);
                r
            })
            .collect()
    });
    let score = |r: Reading, m: &Triple| -> Fit {
        let tacit = match r.integral {
            IntegralMode::Feedback => &m.1,
            IntegralMode::Output => &m.2,
        };
        fit(r.measure, &m.0, tacit)
    };

    // Local phase, the readings in parallel.
    let spent = 3 * points.len();
    let local_evals = opts.budget.saturating_sub(spent) / Reading::ALL.len() / 2;
    let results: Vec<ReadingResult> = pool.install(|| {
        Reading::ALL
            .par_iter()
            .map(|&reading| {
                let fits: Vec<Fit> = measured.iter().map(|m| score(reading, m)).collect();
                let baseline = fits[0].clone();
                let (i0, f0) = fits
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.loss.total_cmp(&b.1.loss))
                    .map(|(i, f)| (i, f.clone()))
                    .expect("at least one point");
                let mut best = (points[i0].clone(), f0.clone());
                let mut objective = |x: &[f64]| -> f64 {
                    let c = config_at(&base, &ps, x, reading.integral);
                    let pd = measure(&c, ControllerKind::Pd, engine);
                    let tacit = measure(&c, ControllerKind::Tacit, engine);
                    count(2);
                    let f = fit(reading.measure, &pd, &tacit);
                    let loss = f.loss;
                    if loss < best.1.loss {
                        best = (x.to_vec(), f);
                    }
                    loss
                };
                let (_, _, used) =
                    nelder_mead(&mut objective, &points[i0], f0.loss, 0.5, local_evals);
                let (x, best_fit) = best;
                let config = config_at(&base, &ps, &x, reading.integral);
                let params = ps
                    .iter()
                    .map(|p| {
                        let v = match p.name.as_str() {
                            "sim.control_period" => config.sim.control_period,
                            _ => round_sig(
                                x[ps.iter().position(|q| q.name == p.name).unwrap()]
                                    .clamp(p.lo, p.hi)
                                    .exp(),
                                6,
                            ),
                        };
                        (p.name.clone(), v)
                    })
                    .collect();
                ReadingResult {
                    reading,
                    name: reading.name(),
                    baseline,
                    best: best_fit,
                    params,
                    local_evaluations: used,
                    config,
                }
            })
            .collect()
    });
    let runs = counter.lock().unwrap_or_else(|e| e.into_inner()).runs;
    Ok(Calibration {
        seed: opts.seed,
        budget: opts.budget,
        runs,
        random_points: points.len(),
        engine,
        space: opts.space,
        parameters: ps.iter().map(|p| p.name.clone()).collect(),
        readings: results,
    })
}

/// Formats one reading's fit beside the paper's Table I.
pub fn format_fit(r: &ReadingResult) -> String {
    let f = &r.best;
    let unit = match r.reading.measure {
        Measure::E => "E = 2 pi W_abs",
        Measure::Wabs => "W_abs",
    };
    let mut s = format!(
        "{}: loss {:.5} (RMS relative residual {:.1} %), baseline loss {:.5}\n  {}\n",
        r.name,
        f.loss,
        100.0 * f.rms(),
        r.baseline.loss,
        r.params
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += &format!(
        "  {:>6} {:>9} {:>9} {:>8} {:>9} {:>9} {:>8}   ({unit}, J)\n",
        "t (s)", "PD", "paper", "resid", "tacit", "paper", "resid"
    );
    let n = PAPER_TABLE1.len();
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
        "  tacit/PD vertical displacement ratio {} (paper {PAPER_RATIO}, residual {}%)\n",
        v(f.ratio, 3),
        v(f.ratio_residual.map(|r| 100.0 * r), 1)
    );
    s
}

/// Writes the calibration to `dir`: `<reading>.toml` (a complete
/// configuration, loadable by `--config`, with the fit in its comments),
/// `calibration.csv` (every cell's residual per reading), `calibration.json`
/// and `calibration.txt` (the tables).
pub fn write(dir: &std::path::Path, cal: &Calibration) -> anyhow::Result<()> {
    use crate::output::{write_atomic, AtomicFile};
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    let mut text = String::new();
    for r in &cal.readings {
        let table = format_fit(r);
        text += &table;
        text.push('\n');
        let mut toml = format!(
            "# reach calibrate, reading {} (seed {}, budget {} runs, engine {}).\n\
             # Searched: {}. Loss {:.6} (RMS relative residual {:.2} %).\n#\n",
            r.name,
            cal.seed,
            cal.budget,
            cal.engine,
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
    let mut json = serde_json::to_vec_pretty(cal)?;
    json.push(b'\n');
    write_atomic(&dir.join("calibration.json"), &json)?;
    let mut f = AtomicFile::create(&dir.join("calibration.csv"))?;
    {
        let mut w = csv::Writer::from_writer(f.writer());
        w.write_record([
            "reading", "cell", "time_s", "model", "paper", "residual", "loss",
        ])?;
        let o = |x: Option<f64>| x.map(|x| format!("{x}")).unwrap_or_default();
        for r in &cal.readings {
            for c in &r.best.cells {
                w.write_record([
                    r.name.clone(),
                    format!("{}_j", c.controller),
                    format!("{}", c.time_s),
                    o(c.model_j),
                    format!("{}", c.paper_j),
                    o(c.residual),
                    format!("{}", r.best.loss),
                ])?;
            }
            w.write_record([
                r.name.clone(),
                "vertical_displacement_ratio".into(),
                String::new(),
                o(r.best.ratio),
                format!("{PAPER_RATIO}"),
                o(r.best.ratio_residual),
                format!("{}", r.best.loss),
            ])?;
        }
        w.flush()?;
    }
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_a_quadratic_minimum() {
        let mut f = |x: &[f64]| (x[0] - 1.0).powi(2) + 2.0 * (x[1] + 0.5).powi(2);
        let f0 = f(&[0.0, 0.0]);
        let (x, fx, used) = nelder_mead(&mut f, &[0.0, 0.0], f0, 0.5, 200);
        assert!(used <= 200);
        assert!(fx < 1e-6, "{fx} at {x:?}");
    }

    #[test]
    fn perfect_runs_fit_exactly() {
        let run = |col: usize, dy: f64| RunMeasures {
            e: PAPER_TABLE1
                .iter()
                .map(|r| Some(if col == 1 { r.1 } else { r.2 }))
                .collect(),
            wabs: vec![None; 7],
            vertical_displacement_m: Some(dy),
            status: "ok".into(),
        };
        let f = fit(Measure::E, &run(1, 0.4), &run(2, 0.5));
        assert!(f.loss.abs() < 1e-20, "{}", f.loss);
        assert_eq!(f.cells.len(), 14);
        let f = fit(Measure::Wabs, &run(1, 0.4), &run(2, 0.5));
        assert!(f.loss.is_infinite());
    }

    #[test]
    fn points_map_to_configurations() {
        let base = Config::paper();
        let ps = params(Space::default(), 3);
        assert_eq!(ps.len(), 4);
        let x = base_point(&base, &ps);
        let c = config_at(&base, &ps, &x, IntegralMode::Output);
        assert_eq!(c.controller.k, 100.0);
        assert_eq!(c.controller.a, vec![0.5; 3]);
        assert_eq!(c.controller.integral, IntegralMode::Output);
        let ps = params(
            Space {
                per_joint: true,
                inertia: true,
                step: true,
            },
            3,
        );
        assert_eq!(ps.len(), 12);
        let mut x = base_point(&base, &ps);
        *x.last_mut().unwrap() = 0.0021f64.ln();
        let c = config_at(&base, &ps, &x, IntegralMode::Feedback);
        assert_eq!(c.sim.control_period, 0.002);
        c.validate().unwrap();
    }
}
