//! Credibility in levels and the paper's phenomenon as measured criteria
//! (docs/fidelity.md, docs/model.md section 5), for any configuration; part
//! of `reach assess`. Every threshold is a constant of [`rules`], declared
//! (with its source) before any search used it.
//!
//! - **Level a, range of motion and tracking**: the configuration's own
//!   plausibility ([`super::evaluation::Plausibility`]).
//! - **Level b, learning settles**: the same runs made [`rules::SETTLE_FACTOR`]
//!   times as long; at the end of the configuration's own run, each
//!   controller's per-cycle energy and tracking error lie within a declared
//!   tolerance of their settled values (the mean of the long run's last
//!   [`rules::SETTLED_CYCLES`] cycles), and the long run is still plausible.
//! - **Level c, impedance**: the closed loop of eq. (1)'s feedback,
//!   linearised ([`crate::analysis::impedance`]) at the start posture and at
//!   each controller's mean posture of its last cycle, has every mode's
//!   damping ratio at least [`rules::MIN_DAMPING_RATIO`].
//!
//! The phenomenon: **P1** PD's path bent by gravity and the interaction
//! torques; **P2** tacit learning corrects it (C2, and the path's bend
//! falls); **P3** what it learns varies within the cycle (it is not a static
//! bias). Beside them: C8 in three readings, the feedback share in four
//! definitions at the run's end and settled, and how the learned torque's
//! parts deliver tacit's power.
//!
//! The long runs are the configuration's own runs continued: their first
//! cycles are the same bits as the configuration's (the driver does not
//! depend on the duration; tested), so the measures "at the run's end" are
//! read from them at the configuration's last cycle.

use serde::Serialize;

use super::criteria::rules;
use super::criteria::{Criterion, Damping};
use super::evaluation::{judge, record_of, Detail, Evaluation, Plausibility};
use crate::analysis::compensation::{self, C8Reading, CycleCompensation};
use crate::analysis::learning::CycleLearning;
use crate::analysis::torques::decompose;
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::sim::engine::EngineKind;

/// One controller's settling: its last cycle of the configuration's run
/// against the settled value of the long run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettleCheck {
    /// `pd` or `tacit`.
    pub controller: &'static str,
    /// E of the configuration's last cycle (J).
    pub energy_at_j: f64,
    /// The settled E (J).
    pub energy_settled_j: f64,
    /// energy_at / energy_settled - 1.
    pub energy_change: f64,
    /// The RMS tracking error of the configuration's last cycle (m).
    pub rms_at_m: f64,
    /// The settled RMS error (m).
    pub rms_settled_m: f64,
    /// Whether both lie within the tolerances.
    pub holds: bool,
}

/// Level b.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settling {
    /// The long runs' duration (s).
    pub duration_s: f64,
    /// The end of the configuration's own run (s), where "at" is read.
    pub at_s: f64,
    /// PD, then tacit.
    pub checks: Vec<SettleCheck>,
    /// Range of motion and tracking over the long runs.
    pub plausibility_at_end: Plausibility,
    /// Every check holds and the long runs are plausible.
    pub settles: bool,
}

/// The feedback share of tacit learning under one definition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShareRow {
    /// The definition's name (docs/fidelity.md).
    pub definition: &'static str,
    /// Over the last cycle of the configuration's run.
    pub at_end: f64,
    /// The mean over the long run's last [`rules::SETTLED_CYCLES`] cycles.
    pub settled: f64,
}

/// The phenomenon's measures and criteria.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Phenomenon {
    /// PD's last cycle of the configuration's run.
    pub pd: CycleLearning,
    /// Tacit's first cycle.
    pub tacit_first: CycleLearning,
    /// Tacit's last cycle of the configuration's run.
    pub tacit: CycleLearning,
    /// Tacit's last cycle of the long run.
    pub tacit_settled: CycleLearning,
    /// P1, P2, P3.
    pub criteria: Vec<Criterion>,
    /// C8 in its three readings, on the configuration's run.
    pub c8: Vec<C8Reading>,
    /// The feedback share in each definition.
    pub shares: Vec<ShareRow>,
    /// Every criterion holds.
    pub holds: bool,
}

/// Levels b and c and the phenomenon.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Credibility {
    /// Level b.
    pub settling: Settling,
    /// Level c.
    pub damping: Damping,
    /// The phenomenon.
    pub phenomenon: Phenomenon,
}

/// One long run and what is measured on it.
struct LongRun {
    compensation: Vec<CycleCompensation>,
    record: super::evaluation::RunRecord,
}

fn long_run(config: &ValidConfig, kind: Law, engine: EngineKind) -> Result<LongRun, RunError> {
    let (result, s) = super::recorded(config, kind, engine, None)?;
    let compensation = decompose(&s, config)
        .map(|d| compensation::per_cycle(&d, &s, config))
        .unwrap_or_default();
    Ok(LongRun {
        compensation,
        record: record_of(config, result, &s, Detail::Full),
    })
}

/// The configuration made [`rules::SETTLE_FACTOR`] times as long.
pub fn long_config(config: &Config) -> Config {
    let mut long = config.clone();
    long.sim.duration = config.sim.duration * rules::SETTLE_FACTOR;
    long
}

/// The mean of `f` over the last [`rules::SETTLED_CYCLES`] of `v`.
fn settled<T>(v: &[T], f: impl Fn(&T) -> f64) -> f64 {
    let from = v.len().saturating_sub(rules::SETTLED_CYCLES);
    let tail = &v[from..];
    tail.iter().map(f).sum::<f64>() / tail.len().max(1) as f64
}

/// Measures levels b and c and the phenomenon of `config` on `engine`,
/// `base` being its own evaluation there.
///
/// # Errors
///
/// Why not, when a long run fails or the configuration is not valid once
/// made longer, or the run has no complete cycle; the caller reports it in
/// the levels' place.
pub fn credibility(
    config: &ValidConfig,
    engine: EngineKind,
    base: &Evaluation,
) -> Result<Credibility, String> {
    let long = long_config(config)
        .validated()
        .map_err(|e| format!("the long runs: {e}"))?;
    let (pd, tacit) = rayon::join(
        || long_run(&long, Law::PD, engine),
        || long_run(&long, Law::TACIT, engine),
    );
    let failed = |e: RunError| format!("the long runs: {e}");
    let (pd, tacit) = (pd.map_err(failed)?, tacit.map_err(failed)?);
    // The configuration's own cycles, within the long runs.
    let own = base.cycle_end_s.len();
    let at = own
        .checked_sub(1)
        .ok_or("the run has no complete task cycle to measure")?;
    let missing = || "a long run ended before the configuration's own".to_string();
    let at_s = *base.cycle_end_s.last().ok_or_else(missing)?;

    let check = |name: &'static str, r: &LongRun| -> Result<SettleCheck, String> {
        let c = r.record.result.cycles.get(at).ok_or_else(missing)?;
        let (e, rms) = (
            settled(&r.record.result.cycles, |c| c.energy_j),
            settled(&r.record.result.cycles, |c| c.rms_error_m),
        );
        let energy_change = c.energy_j / e - 1.0;
        let holds = energy_change.abs() <= rules::SETTLE_ENERGY_CHANGE
            && (c.rms_error_m - rms).abs()
                <= rules::SETTLE_RMS_FRACTION * rms + rules::SETTLE_RMS_FLOOR_M;
        Ok(SettleCheck {
            controller: name,
            energy_at_j: c.energy_j,
            energy_settled_j: e,
            energy_change,
            rms_at_m: c.rms_error_m,
            rms_settled_m: rms,
            holds,
        })
    };
    let checks = vec![check("pd", &pd)?, check("tacit", &tacit)?];
    let plausibility_at_end = judge(&long, &pd.record, &tacit.record).plausibility;
    let settling = Settling {
        duration_s: long.sim.duration,
        at_s,
        settles: checks.iter().all(|c| c.holds) && plausibility_at_end.plausible,
        checks,
        plausibility_at_end,
    };

    let (pd_at, tacit_at, tacit_first) = match (&base.pd_last, &base.tacit_last, &base.tacit_first)
    {
        (Some(p), Some(t), Some(f)) => (p.clone(), t.clone(), f.clone()),
        _ => return Err(missing()),
    };
    let tacit_settled = tacit.record.learning.last().cloned().ok_or_else(missing)?;
    let damping = base
        .damping
        .clone()
        .ok_or("the linearised closed loop could not be formed")?;
    let criteria = base.criteria.clone();
    let own_cycles = |r: &LongRun| r.compensation[..own.min(r.compensation.len())].to_vec();
    let (pd_c, pd_g) = compensation::cancellations(&own_cycles(&pd));
    let (tacit_c, tacit_g) = compensation::cancellations(&own_cycles(&tacit));
    let c8 = compensation::judge_c8_readings((&pd_c, &tacit_c), (&pd_g, &tacit_g));
    let tail = tacit
        .record
        .learning
        .every()
        .expect("a long run's record has every cycle (Detail::Full)");
    let shares = vec![
        ShareRow {
            definition: "absolute",
            at_end: tacit_at.shares.absolute,
            settled: settled(tail, |c| c.shares.absolute),
        },
        ShareRow {
            definition: "of torque",
            at_end: tacit_at.shares.of_torque,
            settled: settled(tail, |c| c.shares.of_torque),
        },
        ShareRow {
            definition: "RMS",
            at_end: tacit_at.shares.rms,
            settled: settled(tail, |c| c.shares.rms),
        },
        ShareRow {
            definition: "power",
            at_end: tacit_at.shares.power,
            settled: settled(tail, |c| c.shares.power),
        },
    ];
    let holds = criteria.iter().all(|c| c.holds);
    Ok(Credibility {
        settling,
        damping,
        phenomenon: Phenomenon {
            pd: pd_at,
            tacit_first,
            tacit: tacit_at,
            tacit_settled,
            criteria,
            c8,
            shares,
            holds,
        },
    })
}

/// The credibility a replication's own runs can tell (levels a and c and
/// P1-P3; levels b, convergence, agreement and robustness need runs of
/// their own, `reach assess`'s) as one verdict-table row: whether all hold,
/// and in words each that fails with its value against its threshold, or
/// that all hold.
pub fn credibility_row(
    e: &super::evaluation::Evaluation,
) -> crate::analysis::verdict::CredibilityRow {
    let mut failed: Vec<String> = Vec::new();
    let p = &e.plausibility;
    if !p.within_range {
        failed.push(format!(
            "level a: a joint {:.1} deg beyond its range",
            (-p.range_margin_deg).max(0.0)
        ));
    }
    if !p.tracks {
        let worst = p
            .pd_last_rms_m
            .into_iter()
            .chain(p.tacit_last_rms_m)
            .fold(f64::NAN, f64::max);
        failed.push(format!(
            "level a: RMS error {worst:.3} m (at most {:.3} m)",
            p.max_rms_m
        ));
    }
    match &e.damping {
        Some(d) if d.damped => {}
        Some(d) => failed.push(format!(
            "level c: least damping ratio {:.2} (at least {})",
            d.least,
            rules::MIN_DAMPING_RATIO
        )),
        None => failed.push("level c: not measured".into()),
    }
    let thresholds = [
        ("PD's bend", rules::PD_BENT_CURVATURE, "at least"),
        (
            "bend ratio tacit / PD",
            rules::CORRECTED_CURVATURE_FRACTION,
            "at most",
        ),
        (
            "learned / feedback within the cycle",
            rules::LEARNED_DYNAMIC_MIN,
            "at least",
        ),
    ];
    if e.criteria.is_empty() {
        failed.push("P1-P3: not measured".into());
    }
    for (c, (what, threshold, side)) in e.criteria.iter().zip(thresholds) {
        if c.holds {
            continue;
        }
        let within = if side == "at least" {
            c.value >= threshold
        } else {
            c.value <= threshold
        };
        failed.push(if within {
            // P2 with its ratio met: C2, or the bend not falling below
            // tacit's first cycle's, is what fails.
            format!(
                "{}: C2 not replicated or the bend not below tacit's first cycle's ({what} {:.2})",
                c.id, c.value
            )
        } else {
            format!("{}: {what} {:.2} ({side} {threshold})", c.id, c.value)
        });
    }
    let holds = failed.is_empty();
    crate::analysis::verdict::CredibilityRow {
        holds,
        measure: if holds {
            let least = e.damping.as_ref().map_or(f64::NAN, |d| d.least);
            format!("plausible, least damping ratio {least:.2}, P1-P3 hold")
        } else {
            format!("fails {}", failed.join("; "))
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::evaluation::evaluate;

    #[test]
    fn a_longer_run_begins_with_the_same_bits() {
        let mut config = Config::paper();
        config.sim.duration = 4.0;
        config.metrics.table_times = vec![2.0, 4.0];
        let short = config.clone().validated().unwrap();
        let long = long_config(&config).validated().unwrap();
        for kind in Law::PAPER {
            let (a, _) = crate::study::recorded(&short, kind, EngineKind::Rigid, None).unwrap();
            let (b, _) = crate::study::recorded(&long, kind, EngineKind::Rigid, None).unwrap();
            assert_eq!(b.cycles.len(), 3 * a.cycles.len());
            assert_eq!(a.cycles[..], b.cycles[..a.cycles.len()]);
        }
    }

    #[test]
    fn the_levels_and_the_phenomenon_are_measured() {
        let mut config = Config::paper();
        config.sim.duration = 6.0;
        config.metrics.table_times = vec![2.0, 6.0];
        let config = config.validated().unwrap();
        let base = evaluate(&config, EngineKind::Rigid).unwrap();
        let c = credibility(&config, EngineKind::Rigid, &base).unwrap();
        let s = &c.settling;
        assert_eq!((s.duration_s, s.at_s), (18.0, 6.0));
        assert_eq!(s.checks.len(), 2);
        // "At" is the configuration's own last cycle, to the bit.
        let pd_last = base.pd_rms_m.last().unwrap();
        assert_eq!(s.checks[0].rms_at_m, *pd_last);
        assert_eq!(
            s.settles,
            s.checks.iter().all(|c| c.holds) && s.plausibility_at_end.plausible
        );
        let d = &c.damping;
        assert_eq!(d.damped, d.least >= rules::MIN_DAMPING_RATIO);
        assert!(d.least.is_finite() && d.least > 0.0);
        let p = &c.phenomenon;
        assert_eq!(p.criteria.len(), 3);
        assert_eq!(p.c8.len(), 3);
        assert_eq!(p.shares.len(), 4);
        assert!((p.tacit.shares.absolute - base.feedback_share.last().unwrap()).abs() < 1e-12);
        // PD learns nothing.
        assert!(p.pd.learned_dynamic < 1e-9);
        assert_eq!(p.holds, p.criteria.iter().all(|c| c.holds));
    }
}
