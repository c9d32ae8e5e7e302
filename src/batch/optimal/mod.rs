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
pub mod placed;
pub mod replay;
pub mod search;

use serde::Serialize;

use crate::config::laws::{Law, Lineup};
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::sim::engine::{EngineKind, PlanarChain};
use crate::sim::ParameterError;

pub use cycle::{Criterion, CycleModel, Evaluation, Layout, Sampled};
pub use placed::{bound_at, learning_cycles, place, Placed, SETTLED_WITHIN};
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

    /// The most evaluations the searches may spend: every start of the
    /// exact-tracking search and of each tolerance at its full budget.
    pub fn most_evaluations(&self) -> usize {
        let per = |b: Budget| b.evaluations.saturating_mul(b.starts);
        per(self.exact).saturating_add(self.tolerances.len().saturating_mul(per(self.front)))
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

/// The cycle model of `config` ([`cycle_model`]), for a run whose
/// controllers are placed against it: their runs must hold a cycle.
///
/// # Errors
///
/// As [`cycle_model`]; also when the runs are shorter than one cycle of
/// the task.
pub fn model_of(config: &Config, samples: usize) -> Result<CycleModel, ParameterError> {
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
    cycle_model(config, samples)
}

/// The cycle model of `config`: its arm's chain, its target, its start
/// posture and its ranges of motion.
///
/// # Errors
///
/// When the arm has other than 3 segments or is out of range.
pub fn cycle_model(config: &Config, samples: usize) -> Result<CycleModel, ParameterError> {
    let n = config.arm.segments.len();
    if n != 3 {
        return Err(ParameterError::new(
            "arm.segments",
            format!("{n} segments"),
            "3 (the least-energy cycle is of the paper's 3-joint arm)",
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

/// The least criterion of a task's cycle: the exact-tracking optimum and
/// the front of tracking tolerances. Under the energy criterion, an upper
/// estimate of the least energy E (J) any periodic cycle needs at a given
/// tracking error ([`Bound::at`]).
#[derive(Debug, Clone)]
pub struct Bound {
    /// The exact-tracking search's best (the hand angle's coefficients).
    pub exact: Found,
    /// The front, one point per tolerance.
    pub front: Vec<FrontPoint>,
}

impl Bound {
    /// The exact optimum's energy E (J); NaN where it is infeasible.
    pub fn exact_j(&self) -> f64 {
        if self.exact.eval.feasible() {
            self.exact.eval.energy_j
        } else {
            f64::NAN
        }
    }

    /// The least E found for an RMS tracking error of at most `error` (m)
    /// ([`bound_at`]); NaN where none was found.
    pub fn at(&self, error: f64) -> f64 {
        bound_at(self.exact_j(), &self.front, error)
    }

    /// Evaluations spent in all.
    pub fn evaluations(&self) -> usize {
        self.exact
            .starts
            .iter()
            .map(|s| s.evaluations)
            .sum::<usize>()
            + self
                .front
                .iter()
                .flat_map(|p| &p.starts)
                .map(|s| s.evaluations)
                .sum::<usize>()
    }
}

/// The bound of `config`'s task under `options` (its criterion, family
/// and budgets; the lineup and the replay are not used): the search of
/// [`run`] without the controllers' runs or the replay. Under a criterion
/// other than the energy, [`Bound::at`] bounds that criterion's cycles'
/// E, not every cycle's.
///
/// # Errors
///
/// A [`ParameterError`] naming the option or key out of range.
pub fn bound(config: &Config, options: &Options) -> Result<Bound, ParameterError> {
    options.validate()?;
    Ok(search_bound(
        &cycle_model(config, options.samples)?,
        options,
    ))
}

/// The exact optimum, then the front started from it.
fn search_bound(model: &CycleModel, options: &Options) -> Bound {
    let exact_layout = Layout {
        harmonics: options.harmonics,
        deviates: false,
    };
    let exact = search::minimise(
        model,
        (exact_layout, 0.0),
        options.criterion,
        &[vec![0.0; exact_layout.coefficients()]],
        options.exact,
    );
    let front = front(model, options, &exact.x);
    Bound { exact, front }
}

/// Computes the exact optimum, the front and the controllers' places.
///
/// # Errors
///
/// As [`OptimalError`].
pub fn run(config: &ValidConfig, options: &Options) -> Result<Optimum, OptimalError> {
    options.validate()?;
    let model = model_of(config, options.samples)?;
    let bound = search_bound(&model, options);
    let (evaluations, exact_j) = (bound.evaluations(), bound.exact_j());
    let Bound { exact, front } = bound;
    let exact_layout = Layout {
        harmonics: options.harmonics,
        deviates: false,
    };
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
