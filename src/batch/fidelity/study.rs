//! What the study is asked ([`Options`], its [`Regime`]s) and what it finds
//! ([`Study`]: the points, the confirmed candidates, the out-of-sample
//! folds, the power test), with the configurations of a regime and a point.

use serde::Serialize;

use super::objective::{Objective, Reading, Scored};
use super::standing::Standing;
use crate::batch::search::space::{config_at, params, Space};
use crate::batch::search::SearchError;
use crate::config::{Config, ValidConfig};
use crate::sim::engine::EngineKind;
use crate::study::assess::Assessment;

/// The control periods (s) the study searches; MatODE's examples use 10-50
/// ms, the paper's reading 1 ms.
pub const CONTROL_PERIODS: [f64; 5] = [0.001, 0.002, 0.005, 0.010, 0.020];

/// The physics step (s) of every regime: a control period of p runs p /
/// PHYSICS_STEP sub-steps.
pub const PHYSICS_STEP: f64 = 0.001;

/// Every file the study writes in its folder ([`crate::report::fidelity::write`]),
/// and `best.toml`, which the second pass wrote when no point passed every
/// test: an old folder's is not carried over.
pub const OUTPUT_NAMES: [&str; 9] = [
    "points.csv",
    "compatibility.png",
    "compatibility.svg",
    "p2_tradeoff.png",
    "p2_tradeoff.svg",
    "chosen.toml",
    "best.toml",
    "study.json",
    "fidelity.md",
];

/// How far (deg) inside every joint's range a point must stay to be
/// shortlisted as an interior point (a search heuristic, not a rule: the
/// rules are those of the assessment).
pub const INTERIOR_MARGIN_DEG: f64 = 10.0;

/// Why the study did not run: [`SearchError`].
pub type FidelityError = SearchError;

/// How to run the study.
#[derive(Debug, Clone)]
pub struct Options {
    /// The configuration whose gains and readings are searched (60 s or
    /// more).
    pub base: ValidConfig,
    /// The regimes searched ([`Regime::all`] for the study).
    pub regimes: Vec<Regime>,
    /// The engine of the search.
    pub engine: EngineKind,
    /// The engine every reported point is confirmed on.
    pub confirm: EngineKind,
    /// Configurations whose gains (clamped to the search's bounds) are
    /// evaluated in every regime beside the base's own, with a name for the
    /// reports: the standard study seeds the Table I fit (`table1-fit`), so
    /// that the map shows where it stands. A seed whose gains are for
    /// another number of joints than the base's arm is refused.
    pub seeds: Vec<(String, Config)>,
    /// Random points per regime (besides the base's own and the seeds).
    pub points: usize,
    /// Nelder-Mead evaluations per regime and reading, shared gains.
    pub local_evals: usize,
    /// The same, per-joint gains.
    pub local_evals_per_joint: usize,
    /// Nelder-Mead evaluations per out-of-sample fit.
    pub fold_evals: usize,
    /// CMA-ES evaluations per regime and integral mode in the global phase
    /// ([`Objective::credible`], under the default energy reading), shared
    /// gains.
    pub global_evals: usize,
    /// The same, per-joint gains.
    pub global_evals_per_joint: usize,
    /// Targets planted per regime for the power test (in the 1-ms
    /// regimes, shared and per-joint gains; none when 0).
    pub power_plants: usize,
    /// Points assessed in full on the confirmation engine.
    pub shortlist: usize,
    /// The mass scales (`arm.mass_scale`) the chosen point is run at on the
    /// confirmation engine afterwards: a sensitivity, not a fit (none when
    /// empty).
    pub mass_scales: Vec<f64>,
    /// The seed of the random phase.
    pub seed: u64,
    /// Worker threads.
    pub jobs: usize,
    /// Progress lines on stderr.
    pub progress: bool,
}

impl Options {
    /// The study `make fidelity` runs.
    ///
    /// # Panics
    ///
    /// If the built-in `table1-fit` preset does not load (a test checks it).
    pub fn standard(base: ValidConfig) -> Options {
        Options {
            base,
            regimes: Regime::all(),
            seeds: vec![(
                "table1-fit".into(),
                Config::preset("table1-fit")
                    .expect("the built-in table1-fit preset loads")
                    .into_inner(),
            )],
            engine: EngineKind::Rigid,
            confirm: EngineKind::Ode,
            points: 300,
            local_evals: 80,
            local_evals_per_joint: 160,
            fold_evals: 60,
            global_evals: 200,
            global_evals_per_joint: 600,
            power_plants: 4,
            shortlist: 20,
            mass_scales: STANDARD_MASS_SCALES.to_vec(),
            seed: 1,
            jobs: 1,
            progress: false,
        }
    }
}

/// A regime: a control period and the shape of the gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Regime {
    /// The control period (s).
    pub control_period_s: f64,
    /// A, B, C per joint (else shared).
    pub per_joint: bool,
}

impl Regime {
    /// Every control period of [`CONTROL_PERIODS`], shared gains, then per
    /// joint.
    pub fn all() -> Vec<Regime> {
        [false, true]
            .iter()
            .flat_map(|&per_joint| {
                CONTROL_PERIODS.iter().map(move |&p| Regime {
                    control_period_s: p,
                    per_joint,
                })
            })
            .collect()
    }

    /// `5 ms, per joint` and so on.
    pub fn name(&self) -> String {
        format!(
            "{} ms, {}",
            self.control_period_s * 1e3,
            if self.per_joint {
                "per joint"
            } else {
                "shared"
            }
        )
    }
}

/// Which phase evaluated a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// The random phase.
    Random,
    /// A seed configuration's gains.
    Seed,
    /// The local search on the full objective.
    Local,
    /// The local search on Table I alone ([`Objective::table_only`]).
    TableFit,
    /// The global search (CMA-ES with restarts) on
    /// [`Objective::credible`].
    Global,
    /// An out-of-sample fit.
    Fold,
}

/// One evaluated point.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// Index into [`Study::regimes`].
    pub regime: usize,
    /// Index into [`Reading::ALL`].
    pub reading: usize,
    /// Which phase evaluated it.
    pub phase: Phase,
    /// The searched parameters' logarithms.
    pub x: Vec<f64>,
    /// Its scores.
    pub scored: Scored,
    /// The full objective.
    pub value: f64,
}

/// A shortlisted point, assessed on the confirmation engine.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// Index into [`Study::points`].
    pub point: usize,
    /// The configuration, complete.
    #[serde(skip)]
    pub config: Config,
    /// The full assessment on the confirmation engine, or why it failed.
    pub assessment: Result<Assessment, String>,
    /// Its scores there.
    pub confirmed: Scored,
    /// The full objective there.
    pub value: f64,
    /// Plausible, converged, agrees and robust, all on the confirmation
    /// engine (the first pass's rules).
    pub credible: bool,
    /// Also every credibility level (learning settles, the closed loop
    /// damped) and the phenomenon's P1-P3, on the confirmation engine: what
    /// the second pass chooses by.
    pub credible_and_phenomenon: bool,
    /// [`Objective::credible`] there.
    pub credible_value: f64,
    /// Its place in the third pass's declared order ([`Standing`]): what
    /// the study chooses by.
    pub standing: Standing,
}

/// An out-of-sample fit.
#[derive(Debug, Clone, Serialize)]
pub struct Fold {
    /// What was fitted.
    pub objective: Objective,
    /// The residuals it predicts (those the objective leaves out).
    pub held_out: Vec<usize>,
    /// Its best point's scores on the search engine.
    pub search: Scored,
    /// The same point on the confirmation engine.
    pub confirmed: Scored,
    /// The point's configuration.
    #[serde(skip)]
    pub config: Config,
}

/// The study's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    /// The seed.
    pub seed: u64,
    /// The search engine.
    pub engine: EngineKind,
    /// The confirmation engine.
    pub confirm: EngineKind,
    /// The regimes searched.
    pub regimes: Vec<Regime>,
    /// The searched parameters' names per regime.
    pub parameters: Vec<Vec<String>>,
    /// Every evaluated point.
    pub points: Vec<Point>,
    /// The shortlist, best [`Standing`] first.
    pub candidates: Vec<Candidate>,
    /// The index in `candidates` of the chosen point: the best by the
    /// declared order ([`Standing`]) whatever it fails, so 0 whenever there
    /// is a shortlist. Whether it passes every test is
    /// [`Standing::passes_all`].
    pub chosen: Option<usize>,
    /// The first pass's choice, kept for comparison: the best by the full
    /// objective among the candidates plausible, converged, agreeing and
    /// robust ([`Candidate::credible`]).
    pub first_pass_choice: Option<usize>,
    /// The power test: targets planted at known points, searched for with
    /// the global phase's budget.
    pub power: Power,
    /// The out-of-sample fits, in the regime and reading of the chosen (or
    /// the best shortlisted) point.
    pub folds: Vec<Fold>,
    /// The chosen point at every mass scale of [`Options::mass_scales`].
    pub mass_sensitivity: Vec<MassPoint>,
    /// Runs spent (search engine and confirmation engine).
    pub runs: usize,
    /// The points of the per-regime tables ([`regime_bests`],
    /// [`table_only_bests`]) run again on the confirmation engine, by index
    /// into `points`.
    pub reported: std::collections::BTreeMap<usize, Scored>,
}

/// Per regime and reading, the point with the best full objective (the
/// out-of-sample fits' points aside): (regime, reading, point index).
pub fn regime_bests(study: &Study) -> Vec<(usize, usize, usize)> {
    bests(study, |_| true, |p| p.phase != Phase::Fold, |p| p.value)
}

/// Per regime and integral mode, under the default energy reading, the point
/// with the best value for Table I alone ([`Objective::table_only`]), where
/// it is finite: (regime, reading, point index).
pub fn table_only_bests(study: &Study) -> Vec<(usize, usize, usize)> {
    let objective = Objective::table_only();
    bests(
        study,
        |r| r.energy == crate::study::evaluation::EnergyReading::TwoPiIntegral,
        |_| true,
        |p| p.scored.value(&objective),
    )
    .into_iter()
    .filter(|&(_, _, i)| study.points[i].scored.value(&objective).is_finite())
    .collect()
}

fn bests(
    study: &Study,
    reading: impl Fn(&Reading) -> bool,
    point: impl Fn(&Point) -> bool,
    value: impl Fn(&Point) -> f64,
) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    for ri in 0..study.regimes.len() {
        for (k, r) in Reading::ALL.iter().enumerate() {
            if !reading(r) {
                continue;
            }
            let best = study
                .points
                .iter()
                .enumerate()
                .filter(|(_, p)| p.regime == ri && p.reading == k && point(p))
                .min_by(|a, b| value(a.1).total_cmp(&value(b.1)));
            if let Some((i, _)) = best {
                out.push((ri, k, i));
            }
        }
    }
    out
}

/// The base configuration of a regime.
///
/// Every regime samples the metrics at every physics step
/// (`sim.sampling = "physics"`): with a control period of several steps the
/// energy integral is then as fine as the physics, not a rectangle rule on
/// the control grid (which moves the first cycle's energy by a third at
/// 20 ms).
pub fn regime_config(base: &Config, r: &Regime) -> Config {
    let mut c = base.clone();
    c.sim.control_period = r.control_period_s;
    c.sim.substeps = (r.control_period_s / PHYSICS_STEP).round().max(1.0) as u32;
    c.sim.sampling = crate::sim::driver::Sampling::Physics;
    c
}

/// The configuration of a point, its reading applied.
pub fn point_config(base: &Config, study: &Study, p: &Point) -> Config {
    let regime = &study.regimes[p.regime];
    let rc = regime_config(base, regime);
    let ps = params(
        Space {
            per_joint: regime.per_joint,
            ..Space::default()
        },
        base.arm.segments.len(),
    );
    let reading = Reading::ALL[p.reading];
    let mut c = config_at(&rc, &ps, &p.x, reading.integral);
    c.metrics.energy = reading.energy;
    c
}

/// A planted target is reached when the search finds a point within this
/// RMS relative residual of every planted cell: the map's "within 5 %".
pub const PLANTED_TOLERANCE: f64 = 0.05;

/// One planted target and what the search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantedTrial {
    /// Index into the study's regimes.
    pub regime: usize,
    /// The planted point (the parameters' logarithms), never shown to the
    /// search.
    pub planted: Vec<f64>,
    /// Evaluations the search spent (Nelder-Mead and CMA-ES; the random
    /// phase's, shared with the study, not counted).
    pub evals: usize,
    /// The best planted RMS residual it found.
    pub best_rms: f64,
    /// Whether that is within [`PLANTED_TOLERANCE`].
    pub reached: bool,
}

/// The power test's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Power {
    /// The evaluations each trial had (shared gains, per-joint gains): the
    /// global phase's own budgets.
    pub budgets: [usize; 2],
    /// Every trial.
    pub trials: Vec<PlantedTrial>,
}

impl Power {
    /// The trials in regimes with (`per_joint`) or without per-joint gains,
    /// and how many of them reached their target.
    pub fn reached(&self, regimes: &[Regime], per_joint: bool) -> (usize, usize) {
        let t: Vec<&PlantedTrial> = self
            .trials
            .iter()
            .filter(|t| regimes[t.regime].per_joint == per_joint)
            .collect();
        (t.iter().filter(|t| t.reached).count(), t.len())
    }
}

/// The mass scales of the standard study: 0.2 to 1.0 in steps of 0.1.
pub const STANDARD_MASS_SCALES: [f64; 9] = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// The chosen point at one mass scale ([`Study::mass_sensitivity`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassPoint {
    /// `arm.mass_scale`.
    pub mass_scale: f64,
    /// PD and tacit learning scored there, on the confirmation engine in
    /// the chosen point's energy reading.
    pub scored: Scored,
    /// PD's and tacit's E in Table I's last cell (J), where measured.
    pub last_cells_j: [Option<f64>; 2],
    /// Why it could not run, if it did not.
    pub error: Option<String>,
}
