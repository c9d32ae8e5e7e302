//! One configuration evaluated as the fidelity study sees it: a PD run and a
//! tacit run recorded, measured and judged together ([`evaluate`]), giving
//! Table I, the claims' verdicts and margins, C5's three readings, the range
//! of motion and tracking against [`crate::config::PlausibilityConfig`],
//! and tacit learning's feedback share per cycle. [`record`] and [`judge`]
//! are the two halves, so that one PD run serves several tacit runs.

use serde::Serialize;

use super::criteria::{damping_of, phenomenon_criteria, Criterion, Damping};
use crate::analysis::claims::{evaluate as evaluate_claims, ratio, Verdict};
use crate::analysis::learning::{self, CycleLearning};
use crate::analysis::margins::{margins, Margins};
use crate::analysis::measures::RunMeasures;
use crate::analysis::motion::{
    joint_ranges, joint_ranges_of, shoulder_torque, JointRange, ShoulderTorque,
};
use crate::analysis::stats::rms_of_residuals;
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::experiment::{self, Keep, Kept, RunError, RunResult, TableRow};
use crate::paper;
use crate::sim::ends::SeriesEnds;
use crate::sim::engine::EngineKind;
use crate::sim::metrics::CycleLimits;
pub use crate::sim::metrics::EnergyReading;
use crate::sim::series::Series;

/// One run, recorded and measured (the series itself is not kept).
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// The run's per-cycle metrics.
    pub result: RunResult,
    /// Its claim measures.
    pub measures: RunMeasures,
    /// Each joint's range over the run.
    pub ranges: Vec<JointRange>,
    /// The last cycle's shoulder torque readings.
    pub shoulder: Option<ShoulderTorque>,
    /// The phenomenon's measures (the feedback share among them), of
    /// every cycle or of the first and last only ([`Detail`]).
    pub learning: Learning,
}

/// How much of a run's phenomenon measures ([`learning::per_cycle`]) a
/// [`RunRecord`] takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detail {
    /// Every complete cycle's: what reports, the assessment and its long
    /// runs read.
    Full,
    /// The first and the last complete cycle's only, the same bits: all
    /// that a search's score reads (the fidelity study's `Scored`: PD's
    /// last cycle, tacit's first and last), without measuring the cycles
    /// between, which cost most of a search run's measuring.
    Score,
}

impl Detail {
    /// What a run must keep of its samples for a record of this detail:
    /// the whole series, or its ends.
    pub fn keep(self) -> Keep {
        match self {
            Detail::Full => Keep::Series,
            Detail::Score => Keep::Ends,
        }
    }
}

/// A run's phenomenon measures per cycle, as a [`Detail`] asked.
#[derive(Debug, Clone, Serialize)]
pub enum Learning {
    /// Every complete cycle's, in order ([`Detail::Full`]).
    Every(Vec<CycleLearning>),
    /// The first and the last complete cycle's (the same cycle twice when
    /// the run has one; `None` without one) ([`Detail::Score`]); boxed,
    /// as two cycles' measures are large beside a vector's handle.
    Ends(Box<(Option<CycleLearning>, Option<CycleLearning>)>),
}

impl Learning {
    /// The measures of `s`, a run of `config`, in cycles of `window_steps`
    /// samples, as `detail` asks.
    pub fn of(s: &Series, config: &Config, window_steps: usize, detail: Detail) -> Learning {
        match detail {
            Detail::Full => Learning::Every(learning::per_cycle(s, config, window_steps)),
            Detail::Score => Learning::of_ends(&SeriesEnds::of(s, window_steps), config),
        }
    }

    /// The first and last cycles' measures of a run of `config` kept at
    /// its ends ([`Detail::Score`]'s).
    pub fn of_ends(ends: &SeriesEnds, config: &Config) -> Learning {
        Learning::Ends(Box::new(learning::first_and_last(ends, config)))
    }

    /// The first complete cycle's measures.
    pub fn first(&self) -> Option<&CycleLearning> {
        match self {
            Learning::Every(v) => v.first(),
            Learning::Ends(ends) => ends.0.as_ref(),
        }
    }

    /// The last complete cycle's measures.
    pub fn last(&self) -> Option<&CycleLearning> {
        match self {
            Learning::Every(v) => v.last(),
            Learning::Ends(ends) => ends.1.as_ref(),
        }
    }

    /// Every complete cycle's measures, in order; `None` for a record of
    /// the ends only.
    pub fn every(&self) -> Option<&[CycleLearning]> {
        match self {
            Learning::Every(v) => Some(v),
            Learning::Ends(_) => None,
        }
    }
}

/// Runs `config` with `kind` on `engine` and measures it; with `limits`, a
/// run that crosses them is abandoned (its record then has
/// `result.abandoned` set and the cycles up to there).
///
/// # Errors
///
/// As [`experiment::run`].
pub fn record(
    config: &ValidConfig,
    kind: Law,
    engine: EngineKind,
    limits: Option<CycleLimits>,
) -> Result<RunRecord, RunError> {
    let (result, s) = super::recorded(config, kind, engine, limits)?;
    Ok(record_of(config, result, &s, Detail::Full))
}

/// [`record`] of each (configuration, controller) of `runs` on `engine`:
/// the rigid engine's that can share lanes run batched, a lane that ends
/// taking the next run ([`experiment::run_all_kept`]), each measured as it
/// ends so that only the records in progress are held (a search's, of
/// [`Detail::Score`], keeps each run at its ends only); the same records as
/// [`record`] gives (with `detail`'s phenomenon measures).
pub fn record_all(
    runs: &[(&ValidConfig, Law)],
    engine: EngineKind,
    limits: Option<CycleLimits>,
    detail: Detail,
) -> Vec<Result<RunRecord, RunError>> {
    let configs: Vec<ValidConfig> = runs.iter().map(|(c, k)| c.for_run(*k, engine)).collect();
    experiment::run_all_kept(&configs, limits, detail.keep(), |i, r| {
        r.map(|(result, kept)| record_of_kept(runs[i].0, result, &kept))
    })
}

/// The record of a run of `config` already made, from what it kept of its
/// samples (`kept`, as [`Detail::keep`] asked): a [`Detail::Full`] record
/// of a whole series, a [`Detail::Score`] one of a run's ends.
pub fn record_of_kept(config: &Config, result: RunResult, kept: &Kept) -> RunRecord {
    match kept {
        Kept::Series(s) => record_of(config, result, s, Detail::Full),
        Kept::Ends(ends) => record_of_ends(config, result, ends),
    }
}

/// The record of a run of `config` already made: its `result` and its
/// series `s`, with `detail`'s phenomenon measures. A [`Detail::Score`]
/// record is [`record_of_ends`] of the series' ends, the bits a run kept at
/// its ends gives.
///
/// # Panics
///
/// For a [`Detail::Score`] record, as [`record_of_ends`]: if `result` has
/// fewer cycles than `s` has complete ones (they are not of one run).
pub fn record_of(config: &Config, result: RunResult, s: &Series, detail: Detail) -> RunRecord {
    let steps = config.window_steps();
    match detail {
        Detail::Full => RunRecord {
            learning: Learning::of(s, config, steps, detail),
            measures: RunMeasures::of_run(s, steps, config.sample_period(), Some(&result.cycles)),
            ranges: joint_ranges(s),
            shoulder: shoulder_torque(s, steps),
            result,
        },
        Detail::Score => record_of_ends(config, result, &SeriesEnds::of(s, steps)),
    }
}

/// The [`Detail::Score`] record of a run of `config` already made, kept at
/// its ends (`ends`, in the configuration's cycles): the bits
/// [`record_of`] gives of its whole series.
///
/// # Panics
///
/// If `result` has fewer cycles than `ends` has complete ones, or a cycle
/// is not a whole number of control periods
/// ([`RunMeasures::of_ends`], [`learning::first_and_last`]).
pub fn record_of_ends(config: &Config, result: RunResult, ends: &SeriesEnds) -> RunRecord {
    RunRecord {
        learning: Learning::of_ends(ends, config),
        measures: RunMeasures::of_ends(ends, config.sample_period(), &result.cycles),
        ranges: joint_ranges_of(ends.theta_extents()),
        shoulder: ends
            .last_cycle()
            .and_then(|last| shoulder_torque(last, last.len())),
        result,
    }
}

/// One joint's range of motion against its allowed range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointCheck {
    /// shoulder, elbow, wrist (or joint N).
    pub joint: String,
    /// The allowed range (deg), when the configuration has one for this arm.
    pub allowed_deg: Option<[f64; 2]>,
    /// PD's range over the run.
    pub pd: JointRange,
    /// Tacit learning's range over the run.
    pub tacit: JointRange,
    /// How far (deg) either run goes beyond the allowed range (0 within).
    pub excess_deg: f64,
}

/// Range of motion and tracking against the configuration's
/// `[plausibility]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plausibility {
    /// Each joint.
    pub joints: Vec<JointCheck>,
    /// PD's last-cycle RMS tracking error (m).
    pub pd_last_rms_m: Option<f64>,
    /// Tacit's last-cycle RMS tracking error (m).
    pub tacit_last_rms_m: Option<f64>,
    /// The target's peak-to-peak vertical excursion (m).
    pub excursion_m: f64,
    /// The largest RMS error allowed (m).
    pub max_rms_m: f64,
    /// Whether every joint stays within its range.
    pub within_range: bool,
    /// Whether both last-cycle errors are within `max_rms_m`.
    pub tracks: bool,
    /// Both.
    pub plausible: bool,
    /// The smallest distance (deg) of any joint of either run from the end
    /// of its allowed range (negative when beyond it; infinite when no
    /// range is judged).
    pub range_margin_deg: f64,
    /// A continuous measure of the violation (0 when plausible): the range
    /// excess in units of 90 deg plus the tracking excess in units of the
    /// allowed error; what a search is steered back with.
    pub violation: f64,
}

/// C5's torque amplitude as tacit / PD in each reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShoulderRatios {
    /// Peak-to-peak (the verdict's reading).
    pub p2p: Option<f64>,
    /// RMS.
    pub rms: Option<f64>,
    /// Peak |tau1|.
    pub peak_abs: Option<f64>,
}

/// A PD run and a tacit run of one configuration, judged together.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// Table I at the configured times, in the configuration's reading.
    pub table: Vec<TableRow>,
    /// The configuration's reading of the energy (that of `table`).
    pub energy: EnergyReading,
    /// The length of a Table I window, the task period (s).
    pub window_s: f64,
    /// C1-C7's verdicts.
    pub verdicts: Vec<Verdict>,
    /// C1-C7's margins.
    pub margins: Margins,
    /// C5 in its three readings.
    pub shoulder: ShoulderRatios,
    /// Tacit over PD last-cycle vertical displacement (C7).
    pub displacement_ratio: Option<f64>,
    /// Range of motion and tracking.
    pub plausibility: Plausibility,
    /// Tacit learning's feedback share per cycle (empty when its record
    /// has the ends only, [`Detail::Score`]).
    pub feedback_share: Vec<f64>,
    /// The end (s) of each of tacit learning's complete cycles.
    pub cycle_end_s: Vec<f64>,
    /// PD's RMS tracking error per cycle (m).
    pub pd_rms_m: Vec<f64>,
    /// Tacit's RMS tracking error per cycle (m).
    pub tacit_rms_m: Vec<f64>,
    /// Whether either run was abandoned at its limits.
    pub abandoned: bool,
    /// PD's last complete cycle's phenomenon measures.
    pub pd_last: Option<CycleLearning>,
    /// Tacit's first complete cycle's.
    pub tacit_first: Option<CycleLearning>,
    /// Tacit's last complete cycle's.
    pub tacit_last: Option<CycleLearning>,
    /// Credibility level c: the linearised closed loop at the start posture
    /// and both last-cycle mean postures (`None` without complete cycles).
    pub damping: Option<Damping>,
    /// The phenomenon's criteria P1-P3 (empty without complete cycles).
    pub criteria: Vec<Criterion>,
}

impl Evaluation {
    /// The relative residuals (model - paper) / paper of Table I's 14 cells
    /// (PD's column, then tacit's) under `reading`; `None` for a cell the
    /// runs did not reach.
    pub fn residuals(&self, reading: EnergyReading) -> Vec<Option<f64>> {
        let value = |t: f64, pd: bool| {
            self.table
                .iter()
                .find(|r| (r.time_s - t).abs() < 1e-9)
                .and_then(|r| if pd { r.pd_j() } else { r.tacit_j() })
        };
        [true, false]
            .iter()
            .flat_map(|&pd| {
                paper::TABLE1.iter().map(move |row| {
                    let p = if pd { row.1 } else { row.2 };
                    let w = self.window_s;
                    let v = value(row.0, pd).map(|v| v / self.energy.scale(w) * reading.scale(w));
                    v.map(|v| (v - p) / p)
                })
            })
            .collect()
    }

    /// Table I's cells at the configuration's own times under `reading`
    /// (PD's column, then tacit's), then the displacement ratio: what a
    /// planted target is compared with (the fidelity study's power test).
    pub fn cells(&self, reading: EnergyReading) -> Vec<Option<f64>> {
        let w = self.window_s;
        let scale = |v: Option<f64>| v.map(|v| v / self.energy.scale(w) * reading.scale(w));
        self.table
            .iter()
            .map(|r| scale(r.pd_j()))
            .chain(self.table.iter().map(|r| scale(r.tacit_j())))
            .chain([self.displacement_ratio])
            .collect()
    }

    /// The RMS of Table I's residuals (infinite when a cell is missing).
    pub fn table_rms(&self, reading: EnergyReading) -> f64 {
        rms_of_residuals(&self.residuals(reading))
    }

    /// The feedback share of tacit learning's last complete cycle.
    pub fn settled_share(&self) -> Option<f64> {
        self.tacit_last.as_ref().map(|c| c.shares.absolute)
    }
}

/// Range of motion and tracking of a PD record and a tacit record of
/// `config` against its `[plausibility]`.
fn plausibility(config: &Config, pd: &RunRecord, tacit: &RunRecord) -> Plausibility {
    const NAMES: [&str; 3] = ["shoulder", "elbow", "wrist"];
    let p = &config.plausibility;
    let n = config.arm.segments.len();
    let allowed = p.ranges_for(n);
    let joints: Vec<JointCheck> = (0..n)
        .map(|i| {
            let (pr, tr) = (pd.ranges.get(i), tacit.ranges.get(i));
            let nan = JointRange {
                lo_deg: f64::NAN,
                hi_deg: f64::NAN,
            };
            let (pr, tr) = (pr.copied().unwrap_or(nan), tr.copied().unwrap_or(nan));
            let a = allowed.map(|r| r[i]);
            let excess = a.map_or(0.0, |[lo, hi]| {
                [pr, tr]
                    .iter()
                    .map(|r| (lo - r.lo_deg).max(r.hi_deg - hi).max(0.0))
                    .fold(0.0, f64::max)
            });
            JointCheck {
                joint: NAMES
                    .get(i)
                    .map_or(format!("joint {}", i + 1), |s| s.to_string()),
                allowed_deg: a,
                pd: pr,
                tacit: tr,
                excess_deg: excess,
            }
        })
        .collect();
    let last_rms = |r: &RunRecord| r.measures.last_cycle().map(|c| c.rms_error_m);
    let (pd_rms, tacit_rms) = (last_rms(pd), last_rms(tacit));
    let excursion = 2.0 * config.target.amplitude;
    let max_rms = p.max_rms_error_fraction * excursion;
    let abandoned = pd.result.abandoned.is_some() || tacit.result.abandoned.is_some();
    let excess: f64 = joints.iter().map(|j| j.excess_deg).sum();
    let range_margin_deg = joints
        .iter()
        .filter_map(|j| {
            let [lo, hi] = j.allowed_deg?;
            Some(
                [j.pd, j.tacit]
                    .iter()
                    .map(|r| (r.lo_deg - lo).min(hi - r.hi_deg))
                    .fold(f64::INFINITY, f64::min),
            )
        })
        .fold(f64::INFINITY, f64::min);
    let within_range =
        !abandoned && excess == 0.0 && joints.iter().all(|j| j.pd.lo_deg.is_finite());
    let track_excess = [pd_rms, tacit_rms]
        .iter()
        .map(|e| e.map_or(1.0, |e| ((e - max_rms) / max_rms).max(0.0)))
        .sum::<f64>();
    let tracks = !abandoned && track_excess == 0.0;
    let violation = if within_range && tracks {
        0.0
    } else {
        (excess / 90.0 + track_excess).max(f64::MIN_POSITIVE)
    };
    Plausibility {
        joints,
        pd_last_rms_m: pd_rms,
        tacit_last_rms_m: tacit_rms,
        excursion_m: excursion,
        max_rms_m: max_rms,
        within_range,
        range_margin_deg,
        tracks,
        plausible: within_range && tracks,
        violation,
    }
}

/// Judges a PD record and a tacit record of `config` together.
pub fn judge(config: &Config, pd: &RunRecord, tacit: &RunRecord) -> Evaluation {
    let plausibility = plausibility(config, pd, tacit);
    let abandoned = pd.result.abandoned.is_some() || tacit.result.abandoned.is_some();
    let claims = evaluate_claims(&pd.measures, &tacit.measures);
    let (pd_last, tacit_first, tacit_last) = (
        pd.learning.last().cloned(),
        tacit.learning.first().cloned(),
        tacit.learning.last().cloned(),
    );
    let damping = match (&pd_last, &tacit_last) {
        (Some(p), Some(t)) => damping_of(config, &p.mean_posture_rad, &t.mean_posture_rad),
        _ => None,
    };
    let criteria = match (&pd_last, &tacit_first, &tacit_last) {
        (Some(p), Some(f), Some(t)) => {
            let c2 = claims
                .get(1)
                .is_some_and(|c| c.verdict == Verdict::Replicated);
            phenomenon_criteria(p, f, t, c2)
        }
        _ => Vec::new(),
    };
    let sh = |f: fn(&ShoulderTorque) -> f64| {
        ratio(tacit.shoulder.as_ref().map(f), pd.shoulder.as_ref().map(f))
    };
    Evaluation {
        table: experiment::table1(config, &pd.result, &tacit.result),
        energy: config.metrics.energy,
        window_s: 1.0 / config.target.frequency,
        verdicts: claims.iter().map(|c| c.verdict).collect(),
        margins: margins(&pd.measures, &tacit.measures),
        shoulder: ShoulderRatios {
            p2p: sh(|s| s.p2p_nm),
            rms: sh(|s| s.rms_nm),
            peak_abs: sh(|s| s.peak_abs_nm),
        },
        displacement_ratio: ratio(
            tacit
                .measures
                .last_cycle()
                .map(|c| c.vertical_displacement_m),
            pd.measures.last_cycle().map(|c| c.vertical_displacement_m),
        ),
        plausibility,
        feedback_share: tacit
            .learning
            .every()
            .map_or_else(Vec::new, |v| v.iter().map(|c| c.shares.absolute).collect()),
        cycle_end_s: tacit.measures.cycles.iter().map(|c| c.t_end).collect(),
        pd_rms_m: pd.measures.cycles.iter().map(|c| c.rms_error_m).collect(),
        tacit_rms_m: tacit
            .measures
            .cycles
            .iter()
            .map(|c| c.rms_error_m)
            .collect(),
        abandoned,
        pd_last,
        tacit_first,
        tacit_last,
        damping,
        criteria,
    }
}

/// The most [`evaluate`] of `config` holds at once (bytes, the process
/// itself not counted): one recorded run at a time ([`record`] keeps only
/// the measures of the series), and both runs' measures.
pub fn peak_bytes(config: &Config) -> u64 {
    super::memory::recorded_bytes(config).saturating_add(super::memory::run_bytes(config))
}

/// Runs PD and tacit learning of `config` on `engine` and judges them.
///
/// # Errors
///
/// As [`experiment::run`].
pub fn evaluate(config: &ValidConfig, engine: EngineKind) -> Result<Evaluation, RunError> {
    let pd = record(config, Law::PD, engine, None)?;
    let tacit = record(config, Law::TACIT, engine, None)?;
    Ok(judge(config, &pd, &tacit))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_evaluated() {
        let mut config = Config::paper();
        config.sim.duration = 12.0;
        let e = evaluate(&config.validated().unwrap(), EngineKind::Rigid).unwrap();
        assert_eq!(e.verdicts.len(), 7);
        assert_eq!(e.pd_rms_m.len(), 6);
        assert_eq!(e.feedback_share.len(), 6);
        // 12 s reach Table I's 2 and 10 s only: the rest are missing.
        let r = e.residuals(EnergyReading::TwoPiIntegral);
        assert_eq!(r.len(), 14);
        assert!(r[0].is_some() && r[1].is_some() && r[2].is_none());
        assert!(e.table_rms(EnergyReading::TwoPiIntegral).is_infinite());
        // The mean-power reading halves every cell.
        let half = e.residuals(EnergyReading::TwoPiMeanPower);
        let e2 = e.table[0].pd_j().unwrap();
        assert!((half[0].unwrap() - (0.5 * e2 / 30.1 - 1.0)).abs() < 1e-12);
        assert!((r[0].unwrap() - (e2 / 30.1 - 1.0)).abs() < 1e-12);
        let p = &e.plausibility;
        assert_eq!(p.joints.len(), 3);
        assert_eq!(p.joints[1].allowed_deg, Some([0.0, 150.0]));
        assert!((p.excursion_m - 0.4).abs() < 1e-12);
        assert_eq!(p.plausible, p.violation == 0.0);
    }

    #[test]
    fn a_narrow_range_is_a_violation() {
        let mut config = Config::paper();
        config.sim.duration = 4.0;
        config.plausibility.range_of_motion_deg = vec![[-1.0, 1.0], [0.0, 150.0], [-80.0, 80.0]];
        let e = evaluate(&config.clone().validated().unwrap(), EngineKind::Rigid).unwrap();
        let p = &e.plausibility;
        assert!(!p.within_range && !p.plausible);
        assert!(p.joints[0].excess_deg > 1.0 && p.violation > 0.0);
        // A tight tracking bound fails tracking too.
        config.plausibility.max_rms_error_fraction = 1e-6;
        let e = evaluate(&config.validated().unwrap(), EngineKind::Rigid).unwrap();
        assert!(!e.plausibility.tracks);
    }
}
