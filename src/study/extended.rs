//! Beyond the paper (`reach extended`): the mechanism the paper proposes
//! and the comparisons its discussion draws, measured for each preset.
//!
//! - **Mechanism.** The joint torques of PD and tacit learning decomposed
//!   into NET, MUS, GRAV and INT ([`crate::analysis::torques`]), the
//!   cancellation of the interaction torque per cycle, and claim C8
//!   ([`crate::analysis::compensation`]).
//! - **Load.** Learning for `learn_s`, a point mass of `load_kg` taken in
//!   the hand, and `after_s` more: energy, tracking error, feedback share
//!   and path curvature per cycle before and after, and the cycles tacit
//!   learning needs to come back within 5 % of its error before the load.
//!   The feedback share before and after is set beside the journal
//!   follow-up's 12 % and 16 %.
//! - **Lesion.** After `learn_s` of learning, the integral held (learning
//!   off) or reset (what was learned erased), against intact tacit learning
//!   and PD over the same time.
//! - **Speed.** The claims C1-C8 at each target frequency of `frequencies`.
//!
//! Every number comes from runs of the preset's configuration with only the
//! named keys changed ([`Config::load`], [`Config::lesion`],
//! `target.frequency`, `sim.duration`); nothing is fitted.

use serde::Serialize;

use crate::analysis::claims::{self, Verdict};
use crate::analysis::compensation::{self, C8Reading, CycleCompensation, C8};
use crate::analysis::measures::RunMeasures;
use crate::analysis::motion::feedback_share;
use crate::analysis::torques::{decompose, DecompositionError};
use crate::config::laws::Law;
use crate::config::{Config, ConfigError, ValidConfig};
use crate::experiment::RunError;
use crate::sim::control::Lesion;
use crate::sim::engine::EngineKind;
use crate::sim::series::Series;

/// What the extended experiments run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExtendedOptions {
    /// The presets, each measured in full.
    pub presets: Vec<String>,
    /// The engine every run is on.
    pub engine: EngineKind,
    /// The load's mass (kg).
    pub load_kg: f64,
    /// Learning before the load or the lesion (s).
    pub learn_s: f64,
    /// Time after the load or the lesion (s).
    pub after_s: f64,
    /// The target frequencies of the speed comparison (Hz).
    pub frequencies: Vec<f64>,
    /// `--set` overrides applied to every preset first (such as
    /// `sim.substeps=2`, to see how the numbers move with the step).
    pub set: Vec<String>,
}

impl Default for ExtendedOptions {
    fn default() -> Self {
        ExtendedOptions {
            presets: vec!["paper".into(), "paper-calibrated".into()],
            engine: EngineKind::Ode,
            load_kg: 0.5,
            learn_s: 60.0,
            after_s: 60.0,
            frequencies: vec![0.25, 0.5, 1.0],
            set: Vec::new(),
        }
    }
}

/// Why the extended experiments did not complete.
#[derive(Debug, thiserror::Error)]
pub enum ExtendedError {
    /// A preset or a changed key is not valid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A run failed.
    #[error("{what}: {source}")]
    Run {
        /// The run ("paper, tacit with the load").
        what: String,
        /// Why.
        source: RunError,
    },
    /// A series could not be decomposed.
    #[error(transparent)]
    Decomposition(#[from] DecompositionError),
    /// An option does not fit the preset (nothing has run).
    #[error("{0}")]
    Invalid(String),
}

/// The measures of one cycle of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleRow {
    /// The cycle, from 0.
    pub index: usize,
    /// Its end (s).
    pub t_end: f64,
    /// The energy E = 2 pi integral (J).
    pub energy_j: f64,
    /// RMS tracking error (m).
    pub rms_error_m: f64,
    /// The feedback share (1 for PD).
    pub feedback_share: f64,
    /// corr(MUS, -INT) at the shoulder and the elbow.
    pub cancellation: [f64; 2],
    /// corr(MUS + GRAV, -INT) at the shoulder and the elbow (C8's reading
    /// with gravity removed).
    pub cancellation_without_gravity: [f64; 2],
    /// RMS(MUS + INT + GRAV) / RMS(INT) at the shoulder and the elbow.
    pub residual_ratio: [f64; 2],
    /// Largest distance from the target's line over the excursion.
    pub path_curvature: f64,
}

/// One run, measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredRun {
    /// What ran ("tacit, load at 60 s").
    pub label: String,
    /// The controller.
    pub controller: Law,
    /// Every complete cycle.
    pub cycles: Vec<CycleRow>,
    /// The largest |NET - (MUS + GRAV + INT)| (N m): round-off on the rigid
    /// engine, the integrators' difference on ODE.
    pub residual_max_nm: f64,
    /// The largest |MUS| (N m), the residual's scale.
    pub torque_max_nm: f64,
    /// The last cycle's decomposition at the shoulder and the elbow, for
    /// the figure: (t (s), NET, MUS, GRAV, INT) per sample, decimated.
    #[serde(skip)]
    pub last_cycle_torques: [Vec<[f64; 5]>; 2],
}

/// The mechanism: PD and tacit over the preset's own run, and C8.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mechanism {
    /// PD's run.
    pub pd: MeasuredRun,
    /// Tacit learning's run.
    pub tacit: MeasuredRun,
    /// C8, judged.
    pub c8: C8,
    /// C8 in its three readings (docs/model.md section 5), the first the
    /// same as `c8`.
    pub c8_readings: Vec<C8Reading>,
}

/// A load taken at `at_s`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadResult {
    /// The load's mass (kg).
    pub mass_kg: f64,
    /// When it was taken (s).
    pub at_s: f64,
    /// PD, then tacit learning.
    pub runs: [MeasuredRun; 2],
    /// The cycles after the load until tacit's tracking error is within
    /// 5 % of its last cycle before the load; `None` when it never is.
    pub tacit_recovery_cycles: Option<usize>,
    /// Tacit learning with the load in the hand from t = 0, as long.
    pub from_start: MeasuredRun,
    /// Tacit's feedback share at matched times: at the load's time and at
    /// the end, without a load (the lesion experiment's intact run), with
    /// the load taken at `at_s`, and with the load from the start.
    pub shares: Vec<LoadShare>,
}

/// Tacit learning's feedback share at one time, with and without a load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadShare {
    /// The end of the cycle compared (s).
    pub t_s: f64,
    /// Without a load.
    pub no_load: Option<f64>,
    /// With the load taken at the experiment's time.
    pub load_taken: Option<f64>,
    /// With the load from t = 0.
    pub load_from_start: Option<f64>,
}

/// The lesions at `at_s`, beside intact tacit learning and PD.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LesionResult {
    /// When the lesion was made (s).
    pub at_s: f64,
    /// PD, intact tacit, tacit held, tacit reset.
    pub runs: Vec<MeasuredRun>,
}

/// One target frequency: the claims C1-C8 on the preset's runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedResult {
    /// The target frequency (Hz).
    pub frequency_hz: f64,
    /// C1 ... C7 and C8 with their verdicts.
    pub verdicts: Vec<(String, Verdict)>,
    /// The last cycle's energy, PD then tacit (J).
    pub last_energy_j: [f64; 2],
    /// The last cycle's RMS tracking error, PD then tacit (m).
    pub last_rms_error_m: [f64; 2],
    /// The last cycle's cancellation at the shoulder and the elbow, PD then
    /// tacit.
    pub last_cancellation: [[f64; 2]; 2],
}

/// Everything measured for one preset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PresetResult {
    /// The preset's name.
    pub preset: String,
    /// The mechanism and C8.
    pub mechanism: Mechanism,
    /// The load experiment.
    pub load: LoadResult,
    /// The lesion experiment.
    pub lesion: LesionResult,
    /// The speed comparison, one per frequency.
    pub speed: Vec<SpeedResult>,
}

/// The whole extended study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Extended {
    /// What ran.
    pub options: ExtendedOptions,
    /// One per preset.
    pub presets: Vec<PresetResult>,
}

/// Samples kept per joint of the last cycle's torques for the figure.
const FIGURE_POINTS: usize = 500;

/// Runs `config` with `controller` and measures it.
fn measure(
    config: &ValidConfig,
    controller: Law,
    engine: EngineKind,
    label: String,
) -> Result<MeasuredRun, ExtendedError> {
    Ok(measure_series(config, controller, engine, label)?.0)
}

/// [`measure`], returning the run's series too.
fn measure_series(
    config: &ValidConfig,
    controller: Law,
    engine: EngineKind,
    label: String,
) -> Result<(MeasuredRun, Series), ExtendedError> {
    let (result, s) =
        super::recorded(config, controller, engine, None).map_err(|source| ExtendedError::Run {
            what: label.clone(),
            source,
        })?;
    let window = config.window_steps();
    let d = decompose(&s, config)?;
    let comp: Vec<CycleCompensation> = compensation::per_cycle(&d, &s, config);
    let share = feedback_share(&s, config, window);
    let cycles = result
        .cycles
        .iter()
        .zip(&comp)
        .zip(&share)
        .map(|((m, c), &sh)| CycleRow {
            index: m.index,
            t_end: m.t_end,
            energy_j: m.energy_j,
            rms_error_m: m.rms_error_m,
            feedback_share: sh,
            cancellation: [c.joints[0].cancellation, c.joints[1].cancellation],
            cancellation_without_gravity: [
                c.joints[0].cancellation_without_gravity,
                c.joints[1].cancellation_without_gravity,
            ],
            residual_ratio: [c.joints[0].residual_ratio, c.joints[1].residual_ratio],
            path_curvature: c.path_curvature,
        })
        .collect();
    let from = d.t.len().saturating_sub(window.saturating_sub(1));
    let step = ((d.t.len() - from) / FIGURE_POINTS).max(1);
    let last = |i: usize| -> Vec<[f64; 5]> {
        (from..d.t.len())
            .step_by(step)
            .map(|k| [d.t[k], d.net[i][k], d.mus[i][k], d.grav[i][k], d.int[i][k]])
            .collect()
    };
    let run = MeasuredRun {
        label,
        controller,
        cycles,
        residual_max_nm: d.residual_max_nm,
        torque_max_nm: d.mus.iter().flatten().fold(0.0, |a: f64, v| a.max(v.abs())),
        last_cycle_torques: [last(0), last(1)],
    };
    Ok((run, s))
}

/// Each cycle's cancellation at the shoulder and the elbow, for C8.
fn cancellations(run: &MeasuredRun) -> Vec<[f64; 2]> {
    run.cycles.iter().map(|c| c.cancellation).collect()
}

/// The configurations of one preset's experiments, made before anything
/// runs so that a bad option stops the study first.
struct PresetConfigs {
    base: ValidConfig,
    /// The load taken at the end of learning.
    loaded: ValidConfig,
    /// As long as `loaded`, with no load or lesion.
    intact: ValidConfig,
    /// The load in the hand from 0 s.
    loaded_from_start: ValidConfig,
    /// Each lesion's word and configuration.
    lesioned: Vec<(&'static str, ValidConfig)>,
    /// Each frequency's configuration.
    at_speed: Vec<(f64, ValidConfig)>,
}

impl PresetConfigs {
    /// The configurations of preset `name` under `opts`.
    fn of(name: &str, opts: &ExtendedOptions) -> Result<PresetConfigs, ExtendedError> {
        let with = |sets: &[String]| -> Result<ValidConfig, ExtendedError> {
            let mut tree = crate::config::preset_tree(name)?;
            for s in opts.set.iter().chain(sets) {
                crate::config::apply_override(&mut tree, s)?;
            }
            Ok(Config::from_tree(tree)?)
        };
        let base = with(&[])?;
        let period = 1.0 / base.target.frequency;
        let cycles = opts.learn_s / period;
        if (cycles - cycles.round()).abs() > 1e-9 * cycles.max(1.0) || cycles.round() < 1.0 {
            return Err(ExtendedError::Invalid(format!(
                "--learn {} s must be a whole number of the {name} preset's {period} s task \
                 cycles, so that the load and the lesion fall between cycles",
                opts.learn_s
            )));
        }
        let long = format!("sim.duration={}", opts.learn_s + opts.after_s);
        let at = opts.learn_s;
        let load = |from: f64| {
            with(&[
                long.clone(),
                format!("load.mass={}", opts.load_kg),
                format!("load.at={from}"),
            ])
        };
        let loaded = load(at)?;
        let intact = with(std::slice::from_ref(&long))?;
        let loaded_from_start = with(&[
            long.clone(),
            format!("load.mass={}", opts.load_kg),
            "load.at=0".into(),
        ])?;
        let lesioned = [(Lesion::Hold, "hold"), (Lesion::Reset, "reset")]
            .into_iter()
            .map(|(kind, word)| {
                let c = with(&[
                    long.clone(),
                    format!("lesion.kind={word}"),
                    format!("lesion.at={at}"),
                ])?;
                debug_assert_eq!(c.lesion.kind, kind);
                Ok((word, c))
            })
            .collect::<Result<Vec<_>, ExtendedError>>()?;
        let at_speed = opts
            .frequencies
            .iter()
            .map(|&f| Ok((f, with(&[format!("target.frequency={f}")])?)))
            .collect::<Result<Vec<_>, ExtendedError>>()?;
        Ok(PresetConfigs {
            base,
            loaded,
            intact,
            loaded_from_start,
            lesioned,
            at_speed,
        })
    }
}

/// Runs every extended experiment on one preset.
///
/// # Errors
///
/// An [`ExtendedError`] naming the run that failed.
pub fn run_preset(name: &str, opts: &ExtendedOptions) -> Result<PresetResult, ExtendedError> {
    let configs = PresetConfigs::of(name, opts)?;
    let label = |what: &str| format!("{name}, {what}");
    let e = opts.engine;
    // The mechanism on the preset's own runs.
    let (pd, pd_series) = measure_series(&configs.base, Law::PD, e, label("pd"))?;
    let (tacit, tacit_series) = measure_series(&configs.base, Law::TACIT, e, label("tacit"))?;
    let mechanism = mechanism_of(pd, tacit);
    // Learning, then the load or the lesion, then more.
    let at = opts.learn_s;
    let what = |c: &str| label(&format!("{c} with {} kg at {at} s", opts.load_kg));
    let load_runs = [
        measure(&configs.loaded, Law::PD, e, what("pd"))?,
        measure(&configs.loaded, Law::TACIT, e, what("tacit"))?,
    ];
    let from_start = measure(
        &configs.loaded_from_start,
        Law::TACIT,
        e,
        label(&format!("tacit with {} kg from 0 s", opts.load_kg)),
    )?;
    let mut runs = vec![
        measure(&configs.intact, Law::PD, e, label("pd"))?,
        measure(&configs.intact, Law::TACIT, e, label("tacit, intact"))?,
    ];
    let load = load_result(opts, load_runs, from_start, &runs[1]);
    for (word, c) in &configs.lesioned {
        let what = label(&format!("tacit, {word} at {at} s"));
        runs.push(measure(c, Law::TACIT, e, what)?);
    }
    let lesion = LesionResult { at_s: at, runs };
    let mut speed = Vec::new();
    for (f, c) in &configs.at_speed {
        if *c == configs.base {
            // The preset's own frequency: the mechanism's runs are these.
            let (m, pd_s, tacit_s) = (&mechanism, &pd_series, &tacit_series);
            speed.push(speed_result(c, *f, (&m.pd, pd_s), (&m.tacit, tacit_s)));
            continue;
        }
        let pd = measure_series(c, Law::PD, e, label(&format!("pd at {f} Hz")))?;
        let tacit = measure_series(c, Law::TACIT, e, label(&format!("tacit at {f} Hz")))?;
        speed.push(speed_result(c, *f, (&pd.0, &pd.1), (&tacit.0, &tacit.1)));
    }
    Ok(PresetResult {
        preset: name.to_string(),
        mechanism,
        load,
        lesion,
        speed,
    })
}

/// The mechanism of PD's and tacit learning's runs: C8 in its reading and
/// in its three readings.
fn mechanism_of(pd: MeasuredRun, tacit: MeasuredRun) -> Mechanism {
    let c8 = compensation::judge_c8(&cancellations(&pd), &cancellations(&tacit));
    let beyond = |r: &MeasuredRun| -> Vec<[f64; 2]> {
        r.cycles
            .iter()
            .map(|c| c.cancellation_without_gravity)
            .collect()
    };
    let c8_readings = compensation::judge_c8_readings(
        (&cancellations(&pd), &cancellations(&tacit)),
        (&beyond(&pd), &beyond(&tacit)),
    );
    Mechanism {
        pd,
        tacit,
        c8,
        c8_readings,
    }
}

/// The load experiment from its runs: PD's and tacit's with the load taken,
/// tacit's with the load from the start, and intact tacit's (`no_load`):
/// tacit's recovery and its feedback share at matched times.
fn load_result(
    opts: &ExtendedOptions,
    runs: [MeasuredRun; 2],
    from_start: MeasuredRun,
    no_load: &MeasuredRun,
) -> LoadResult {
    let at = opts.learn_s;
    let total = opts.learn_s + opts.after_s;
    let before = runs[1].cycles.iter().rev().find(|c| c.t_end <= at + 1e-9);
    let first_after = runs[1].cycles.iter().position(|c| c.t_end > at + 1e-9);
    let errors: Vec<f64> = runs[1].cycles.iter().map(|c| c.rms_error_m).collect();
    let tacit_recovery_cycles = match (before, first_after) {
        (Some(b), Some(from)) => compensation::cycles_to_recover(&errors, from, b.rms_error_m),
        _ => None,
    };
    let share_at = |r: &MeasuredRun, t: f64| {
        r.cycles
            .iter()
            .find(|c| (c.t_end - t).abs() < 1e-6)
            .map(|c| c.feedback_share)
    };
    let shares = [at, total]
        .iter()
        .map(|&t| LoadShare {
            t_s: t,
            no_load: share_at(no_load, t),
            load_taken: share_at(&runs[1], t),
            load_from_start: share_at(&from_start, t),
        })
        .collect();
    LoadResult {
        mass_kg: opts.load_kg,
        at_s: at,
        runs,
        tacit_recovery_cycles,
        from_start,
        shares,
    }
}

/// The claims C1-C7 and C8 at one frequency, from PD's and tacit's runs
/// and series.
fn speed_result(
    config: &Config,
    frequency_hz: f64,
    (pd, pd_series): (&MeasuredRun, &Series),
    (tacit, tacit_series): (&MeasuredRun, &Series),
) -> SpeedResult {
    let window = config.window_steps();
    let dt = config.sample_period();
    let mp = RunMeasures::new(pd_series, window, dt);
    let mt = RunMeasures::new(tacit_series, window, dt);
    let mut verdicts: Vec<(String, Verdict)> = claims::evaluate(&mp, &mt)
        .into_iter()
        .map(|c| (c.id.to_string(), c.verdict))
        .collect();
    let c8 = compensation::judge_c8(&cancellations(pd), &cancellations(tacit));
    verdicts.push(("C8".into(), c8.verdict));
    let last = |r: &MeasuredRun, f: fn(&CycleRow) -> f64| r.cycles.last().map_or(f64::NAN, f);
    let cancel = |r: &MeasuredRun| r.cycles.last().map_or([f64::NAN; 2], |c| c.cancellation);
    SpeedResult {
        frequency_hz,
        verdicts,
        last_energy_j: [last(pd, |c| c.energy_j), last(tacit, |c| c.energy_j)],
        last_rms_error_m: [last(pd, |c| c.rms_error_m), last(tacit, |c| c.rms_error_m)],
        last_cancellation: [cancel(pd), cancel(tacit)],
    }
}

/// The most [`run`] of `opts` holds at once on `jobs` workers (bytes, the
/// process itself not counted): the presets in parallel, each holding at
/// its peak the mechanism's two series (kept for the speed comparison) and
/// the largest of: a run of its own length being decomposed, a run of
/// `learn_s + after_s` being decomposed, or a speed's two series, one
/// being decomposed; and every measured run's cycles.
///
/// # Errors
///
/// [`ExtendedError::Config`] for a preset or override that is not valid.
pub fn peak_bytes(opts: &ExtendedOptions, jobs: usize) -> Result<u64, ExtendedError> {
    use super::memory::{decomposition_bytes, largest_sum, run_bytes, series_bytes};
    let per_preset = opts
        .presets
        .iter()
        .map(|name| -> Result<u64, ExtendedError> {
            let mut tree = crate::config::preset_tree(name)?;
            for s in &opts.set {
                crate::config::apply_override(&mut tree, s)?;
            }
            let base: Config = Config::from_tree(tree)?.into();
            let mut long = base.clone();
            long.sim.duration = opts.learn_s + opts.after_s;
            let (sb, db) = (series_bytes(&base), decomposition_bytes(&base));
            let (sl, dl) = (series_bytes(&long), decomposition_bytes(&long));
            let held = sb.saturating_mul(2);
            let phase = db.max(sl.saturating_add(dl)).max(held.saturating_add(db));
            // The mechanism's 2 runs and each speed's 2, of the preset's
            // length; the load's 3 (PD and tacit with the load taken,
            // tacit with it from the start) and the lesion's 4, of the long
            // one.
            let speeds = 2 + 2 * opts.frequencies.len() as u64;
            let cycles = run_bytes(&base)
                .saturating_mul(speeds)
                .saturating_add(run_bytes(&long).saturating_mul(7));
            Ok(held.saturating_add(phase).saturating_add(cycles))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(largest_sum(per_preset, jobs))
}

/// Runs the extended experiments on every preset of `opts`, in parallel
/// over the presets (each run is deterministic, so the results do not
/// depend on the thread count).
///
/// # Errors
///
/// The first preset's error, in preset order.
pub fn run(opts: &ExtendedOptions) -> Result<Extended, ExtendedError> {
    use rayon::prelude::*;
    let presets = opts
        .presets
        .par_iter()
        .map(|p| run_preset(p, opts))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Extended {
        options: opts.clone(),
        presets,
    })
}
