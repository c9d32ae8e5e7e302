//! Beyond the paper: the least criterion (by default the paper's energy E)
//! of the task's periodic cycle, at exact tracking and along a front of
//! tracking tolerances, and the realised controllers placed against it
//! (docs/extended.md, "Is tacit learning optimal?").
//!
//! The bound is a search's, not a proof's: it is the least value a stated
//! budget of CMA-ES found over a stated family of cycles ([`cycle`]), so it
//! is an upper estimate of the true least value; a controller below it
//! would say the family or the search falls short, and tests/optimal.rs
//! checks that none is. Evidence: nothing here is fitted to the paper;
//! the optimum is a computation on the configuration's arm.

pub mod cycle;
pub mod replay;
pub mod search;

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::learning;
use crate::config::laws::{Law, Lineup};
use crate::config::{Config, ValidConfig};
use crate::experiment::{self, RunError, RunOptions};
use crate::sim::engine::{EngineKind, PlanarChain};
use crate::sim::series::Series;
use crate::sim::ParameterError;

pub use cycle::{Criterion, CycleModel, Evaluation, Layout, Sampled};
pub use replay::Replay;
pub use search::{Budget, Found, StartOutcome};

/// What `reach optimal` computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Options {
    /// What a cycle is judged by.
    pub criterion: Criterion,
    /// Harmonics of every Fourier series (the hand angle; the fingertip's
    /// deviation on the front).
    pub harmonics: usize,
    /// Samples per cycle of the search's grid.
    pub samples: usize,
    /// The exact-tracking search's budget.
    pub exact: Budget,
    /// Each front tolerance's budget.
    pub front: Budget,
    /// The front's tracking tolerances (m), ascending.
    pub tolerances: Vec<f64>,
    /// The controllers placed on the front.
    #[serde(serialize_with = "laws_of")]
    pub lineup: Lineup,
    /// The engine the optimum is replayed on (`None`: no replay).
    pub replay: Option<EngineKind>,
}

impl Options {
    /// The defaults of `reach optimal`: energy, 4 harmonics on 400 samples,
    /// 4 starts of 3000 evaluations for exact tracking and 2 of 3000 per
    /// tolerance, tolerances 0.0025 to 0.14 m, PD, tacit learning and
    /// feedback-error learning, replayed on ODE.
    pub fn standard() -> Options {
        Options {
            criterion: Criterion::Energy,
            harmonics: 4,
            samples: 400,
            exact: Budget {
                evaluations: 3000,
                starts: 4,
                seed: 1,
            },
            front: Budget {
                evaluations: 3000,
                starts: 2,
                seed: 2,
            },
            tolerances: vec![
                0.0025, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12, 0.14,
            ],
            lineup: Lineup::new(
                ["pd", "tacit", "fel"]
                    .iter()
                    .filter_map(|n| Law::named(n))
                    .collect(),
            )
            .unwrap_or_else(|_| Lineup::paper()),
            replay: Some(EngineKind::Ode),
        }
    }

    /// Checks every value.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the option and its range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let bad = |name: &str, v: String, allowed: &str| Err(ParameterError::new(name, v, allowed));
        if !(1..=12).contains(&self.harmonics) {
            return bad("--harmonics", self.harmonics.to_string(), "1 ..= 12");
        }
        // Fewer than 16 samples per harmonic and the differences' error
        // moves the bound by a per cent or more (12 harmonics on 32
        // samples: 11.2 J against 12.8 J on twice as many).
        let least = (16 * self.harmonics).max(32);
        if !(least..=20_000).contains(&self.samples) {
            return bad(
                "--samples",
                self.samples.to_string(),
                &format!("{least} ..= 20000 (at least 16 per harmonic, 32 at least)"),
            );
        }
        for (name, b) in [
            ("--evaluations", self.exact),
            ("--front-evaluations", self.front),
        ] {
            if !(1..=10_000_000).contains(&b.evaluations) {
                return bad(name, b.evaluations.to_string(), "1 ..= 10000000");
            }
            if !(1..=64).contains(&b.starts) {
                return bad("--starts", b.starts.to_string(), "1 ..= 64");
            }
        }
        for (i, t) in self.tolerances.iter().enumerate() {
            let after = if i == 0 { 0.0 } else { self.tolerances[i - 1] };
            if !(t.is_finite() && *t > after && *t <= 10.0) {
                return bad(
                    "--tolerances",
                    format!("{t}"),
                    "positive, ascending, at most 10 m",
                );
            }
        }
        Ok(())
    }
}

/// A lineup as the list of its laws' names.
fn laws_of<S: serde::Serializer>(l: &Lineup, s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(l.laws())
}

/// One point of the front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontPoint {
    /// The tolerance searched (m).
    pub tolerance_m: f64,
    /// The RMS tracking error of the best cycle found (m, at most the
    /// tolerance).
    pub rms_error_m: f64,
    /// Its energy E (J).
    pub energy_j: f64,
    /// Its criterion's value.
    pub value: f64,
    /// Whether it keeps the joints in range (every reported point does,
    /// or says so here).
    pub feasible: bool,
    /// The spread of the starts' values.
    pub spread: f64,
    /// Each start's outcome.
    pub starts: Vec<StartOutcome>,
}

/// The exact-tracking optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exact {
    /// Its energy E (J).
    pub energy_j: f64,
    /// Its criterion's value.
    pub value: f64,
    /// The same cycle's value on a grid twice as fine: how much the number
    /// moves with the grid.
    pub value_fine_grid: f64,
    /// Whether it keeps the joints in range and every posture reachable.
    pub feasible: bool,
    /// How far the joints leave their ranges (deg; 0 when feasible).
    pub range_excess_deg: f64,
    /// How far the postures lie out of reach, summed over the samples (m;
    /// 0 when feasible).
    pub unreachable_m: f64,
    /// The spread of the starts' values.
    pub spread: f64,
    /// Each start's outcome.
    pub starts: Vec<StartOutcome>,
    /// The hand angle's coefficients (rad, about the start posture's).
    pub coefficients: Vec<f64>,
}

/// A realised controller on the front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Placed {
    /// The law.
    pub controller: Law,
    /// Its last cycle's RMS tracking error (m).
    pub rms_error_m: f64,
    /// Its last cycle's energy E (J).
    pub energy_j: f64,
    /// The front's least energy at a tolerance no larger than its error
    /// (J): what a periodic cycle tracking as well as it does needs at
    /// most (the exact optimum's when its error is below the first
    /// tolerance). NaN (null in JSON) under another criterion than the
    /// energy, whose front bounds no energy.
    pub bound_j: f64,
    /// Its energy over the bound.
    pub ratio: f64,
    /// The feedback's share of its last cycle's torque (the study's
    /// definition, sum |u| / (sum |u| + sum |learned|); 1 for PD).
    pub feedback_share: f64,
    /// Its learning time: the first cycle (from 1) from which every
    /// cycle's E and RMS error stay within 5 % of the last cycle's.
    pub learning_cycles: usize,
    /// Every cycle's (RMS error (m), E (J)), in order: the path it takes
    /// as it learns.
    pub path: Vec<[f64; 2]>,
}

/// The share of the last value within which a measure counts as settled
/// ([`Placed::learning_cycles`]).
pub const SETTLED_WITHIN: f64 = 0.05;

/// The first cycle (from 1) from which every one of `path`'s (error, E)
/// stays within [`SETTLED_WITHIN`] of the last's; 0 for an empty path.
pub fn learning_cycles(path: &[[f64; 2]]) -> usize {
    let Some(last) = path.last() else {
        return 0;
    };
    let near =
        |p: &[f64; 2]| (0..2).all(|i| (p[i] - last[i]).abs() <= SETTLED_WITHIN * last[i].abs());
    path.len() - path.iter().rev().take_while(|p| near(p)).count() + 1
}

/// What `reach optimal` found.
#[derive(Debug, Clone, Serialize)]
pub struct Optimum {
    /// The options it ran with.
    pub options: Options,
    /// The parameterisation, in words.
    pub parameterisation: String,
    /// The optimiser, in words.
    pub optimiser: String,
    /// Evaluations spent in all.
    pub evaluations: usize,
    /// The exact-tracking optimum.
    pub exact: Exact,
    /// The front, one point per tolerance.
    pub front: Vec<FrontPoint>,
    /// The controllers placed against it.
    pub controllers: Vec<Placed>,
    /// The optimum replayed on an engine.
    pub replay: Option<Replay>,
    /// The exact optimum's cycle, sampled.
    #[serde(skip)]
    pub cycle: Sampled,
    /// The task's period (s).
    pub period: f64,
}

/// Why `reach optimal` could not run.
#[derive(Debug, thiserror::Error)]
pub enum OptimalError {
    /// An option or the configuration is out of range.
    #[error(transparent)]
    Invalid(#[from] ParameterError),
    /// A controller's run or the replay stopped.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// The cycle model of `config`: its arm's chain, its target, its start
/// posture and its ranges of motion.
///
/// # Errors
///
/// When the arm has other than 3 segments or is out of range, or the runs
/// are shorter than one cycle of the task.
pub fn model_of(config: &Config, samples: usize) -> Result<CycleModel, ParameterError> {
    let n = config.arm.segments.len();
    if n != 3 {
        return Err(ParameterError::new(
            "arm.segments",
            format!("{n} segments"),
            "3 (the least-energy cycle is of the paper's 3-joint arm)",
        ));
    }
    let period = 1.0 / config.target.frequency;
    if config.sim.duration < period {
        // Checked before the search, which would otherwise be thrown away.
        return Err(ParameterError::new(
            "sim.duration",
            format!("{} s", config.sim.duration),
            format!(
                "at least one cycle of the task ({period} s), for the controllers' last cycles"
            ),
        ));
    }
    let arm = config.arm()?;
    let chain = PlanarChain::new(&arm, config.world.gravity)
        .map_err(|e| ParameterError::new("arm", e.to_string(), "an arm the rigid engine builds"))?;
    let a = &config.arm.initial_angles_deg;
    let start = [a[0].to_radians(), a[1].to_radians(), a[2].to_radians()];
    let ranges = config.plausibility.ranges_for(3).map(|r| {
        r.iter()
            .map(|[lo, hi]| [lo.to_radians(), hi.to_radians()])
            .collect()
    });
    Ok(CycleModel::new(
        chain,
        config.target.clone(),
        start,
        samples,
        ranges,
    ))
}

/// Computes the exact optimum, the front and the controllers' places.
///
/// # Errors
///
/// As [`OptimalError`].
pub fn run(config: &ValidConfig, options: &Options) -> Result<Optimum, OptimalError> {
    options.validate()?;
    let model = model_of(config, options.samples)?;
    let exact_layout = Layout {
        harmonics: options.harmonics,
        deviates: false,
    };
    let exact = search::minimise(
        &model,
        (exact_layout, 0.0),
        options.criterion,
        &[vec![0.0; exact_layout.coefficients()]],
        options.exact,
    );
    let front = front(&model, options, &exact.x);
    let mut cycle = Sampled::default();
    let mut m = model.clone();
    m.evaluate_into(&exact.x, exact_layout, 0.0, options.criterion, &mut cycle);
    let fine = model.with_samples(2 * options.samples).evaluate(
        &exact.x,
        exact_layout,
        0.0,
        options.criterion,
    );
    let period = model.period;
    let exact_j = if exact.eval.feasible() {
        exact.eval.energy_j
    } else {
        f64::NAN
    };
    let mut controllers = place(config, &options.lineup, exact_j, &front)?;
    if options.criterion != Criterion::Energy {
        // The front is of another criterion: its E is no bound on a
        // controller's E.
        for c in &mut controllers {
            c.bound_j = f64::NAN;
            c.ratio = f64::NAN;
        }
    }
    let replay = options
        .replay
        .map(|e| replay::replay(config, &cycle, period, e))
        .transpose()?;
    let evaluations = exact.starts.iter().map(|s| s.evaluations).sum::<usize>()
        + front
            .iter()
            .flat_map(|p| &p.starts)
            .map(|s| s.evaluations)
            .sum::<usize>();
    Ok(Optimum {
        parameterisation: format!(
            "the fingertip's path (the target plus a deviation, x and y, {h} harmonics each, \
             its RMS projected to at most the tolerance) and the hand's absolute angle \
             ({h} harmonics about the start posture's), the joints by inverse kinematics on \
             the start posture's elbow branch, rates and accelerations by periodic central \
             differences on {n} samples per cycle, torques by the rigid engine's inverse dynamics",
            h = options.harmonics,
            n = options.samples
        ),
        optimiser: "CMA-ES (the cmaes crate), seeded; several starts in parallel, the \
                    best feasible point of each; joint ranges as a penalty; each tolerance \
                    also started from the previous tolerance's best"
            .to_string(),
        evaluations,
        exact: Exact {
            energy_j: exact.eval.energy_j,
            value: exact.eval.value,
            value_fine_grid: fine.value,
            feasible: exact.eval.feasible(),
            range_excess_deg: exact.eval.range_excess_deg,
            unreachable_m: exact.eval.unreachable_m,
            spread: exact.spread(),
            starts: exact.starts.clone(),
            coefficients: exact.x.clone(),
        },
        front,
        controllers,
        replay,
        cycle,
        period,
        options: options.clone(),
    })
}

/// The front: for each tolerance, the least criterion within it, started
/// from the exact optimum (no deviation) and from the previous
/// tolerance's best (which is within the next, so the front never rises).
fn front(model: &CycleModel, options: &Options, exact: &[f64]) -> Vec<FrontPoint> {
    let layout = Layout {
        harmonics: options.harmonics,
        deviates: true,
    };
    let mut warm_exact = exact.to_vec();
    warm_exact.resize(layout.coefficients(), 0.0);
    let mut previous: Option<Vec<f64>> = None;
    let mut points = Vec::with_capacity(options.tolerances.len());
    for &tol in &options.tolerances {
        let mut warm = vec![warm_exact.clone()];
        warm.extend(previous.clone());
        let f = search::minimise(
            model,
            (layout, tol),
            options.criterion,
            &warm,
            options.front,
        );
        points.push(FrontPoint {
            tolerance_m: tol,
            rms_error_m: f.eval.rms_error_m,
            energy_j: f.eval.energy_j,
            value: f.eval.value,
            feasible: f.eval.feasible(),
            spread: f.spread(),
            starts: f.starts.clone(),
        });
        previous = Some(f.x);
    }
    points
}

/// The least energy the search found for a tracking error of at most
/// `error` (m): the exact optimum's (`exact_j`, NaN where it is
/// infeasible), or the front's feasible point at the largest tolerance
/// within `error`, whichever is less; NaN where there is none (no bound
/// found, which is not a bound of zero).
pub fn bound_at(exact_j: f64, front: &[FrontPoint], error: f64) -> f64 {
    front
        .iter()
        .filter(|p| p.feasible && p.tolerance_m <= error)
        .map(|p| p.energy_j)
        .chain(exact_j.is_finite().then_some(exact_j))
        .reduce(f64::min)
        .unwrap_or(f64::NAN)
}

/// Runs each controller of `lineup` on `config` and places its last cycle
/// against the bound of exact tracking `exact_j` (J) and `front` (of the
/// same arm and task).
///
/// # Errors
///
/// When a run stops.
pub fn place(
    config: &ValidConfig,
    lineup: &Lineup,
    exact_j: f64,
    front: &[FrontPoint],
) -> Result<Vec<Placed>, OptimalError> {
    let laws: Vec<Law> = lineup.laws().to_vec();
    let runs: Vec<Result<(experiment::RunResult, f64), RunError>> = laws
        .par_iter()
        .map(|law| {
            let mut c: Config = (**config).clone();
            c.controller.kind = *law;
            let c = c.validated()?;
            let mut series = Series::with_capacity(3, c.timing().samples());
            let r = experiment::run(&c, RunOptions::new().observe(&mut series))?;
            let shares = learning::per_cycle(&series, &c, c.window_steps());
            let share = shares.last().map_or(f64::NAN, |l| l.shares.absolute);
            Ok((r, share))
        })
        .collect();
    let mut placed = Vec::with_capacity(laws.len());
    for (law, r) in laws.iter().zip(runs) {
        let (r, feedback_share) = r?;
        let Some(last) = r.last_cycle() else {
            return Err(ParameterError::new(
                "sim.duration",
                format!("{} s", config.sim.duration),
                "at least one cycle of the task, for a controller's last cycle",
            )
            .into());
        };
        let bound = bound_at(exact_j, front, last.rms_error_m);
        let path: Vec<[f64; 2]> = r
            .cycles
            .iter()
            .map(|c| [c.rms_error_m, c.energy_j])
            .collect();
        placed.push(Placed {
            controller: *law,
            rms_error_m: last.rms_error_m,
            energy_j: last.energy_j,
            bound_j: bound,
            ratio: last.energy_j / bound,
            feedback_share,
            learning_cycles: learning_cycles(&path),
            path,
        });
    }
    Ok(placed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learning_time_is_the_first_cycle_that_stays_settled() {
        assert_eq!(learning_cycles(&[]), 0);
        assert_eq!(learning_cycles(&[[1.0, 10.0]]), 1);
        let p = [
            [2.0, 10.0],
            [1.2, 10.0],
            [1.0, 10.0],
            [1.04, 10.2],
            [1.0, 10.0],
        ];
        assert_eq!(learning_cycles(&p), 3);
        let q = [[1.0, 10.0], [1.0, 12.0], [1.0, 10.0]];
        assert_eq!(learning_cycles(&q), 3);
    }
}
