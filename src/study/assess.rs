//! `reach assess`: whether a configuration's result can be trusted, measured
//! (docs/fidelity.md). Beside the configuration's own [`Evaluation`] (Table
//! I, the claims, range of motion, tracking and feedback share):
//!
//! - **convergence**: the same runs with the physics step halved (sub-steps
//!   doubled, the control law unchanged), and with the whole time grid
//!   (control period and physics step) halved and doubled;
//! - **engine agreement**: the same runs on the other engine, and `reach
//!   xval`'s sample-by-sample comparison;
//! - **robustness**: every gain moved by -10 % and +10 % one at a time (k,
//!   and A, B, C shared, or per joint when the joints' gains differ).
//!
//! Each variant is reported by its Table I residual, its verdicts and its
//! relative changes from the base; the rules that turn them into
//! "converged", "agrees" and "robust" are fixed here ([`rules`]) and in
//! docs/fidelity.md, before any search uses them. Variants run in parallel
//! on the current rayon pool; the result does not depend on its size.

use rayon::prelude::*;
use serde::Serialize;

use super::credibility::{credibility, Credibility};
use super::evaluation::{evaluate, EnergyReading, Evaluation};
use super::xval::{compare, Tolerances};
use crate::analysis::claims::{ratio, Verdict};
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::sim::driver::Sampling;
use crate::sim::engine::EngineKind;
use crate::sim::ParameterError;

/// The fixed rules of the assessment (docs/fidelity.md).
pub mod rules {
    /// Converged: with the physics step halved, and with the measures taken
    /// at every physics step where the run samples only the control grid,
    /// every Table I cell moves by at most this (relative), no verdict
    /// changes and plausibility does not change.
    pub const CONVERGED_CELL_CHANGE: f64 = 0.02;
    /// Agrees: on the other engine every Table I cell is within this
    /// (relative) and no verdict changes.
    pub const AGREE_CELL_CHANGE: f64 = 0.01;
    /// Robust: under every +-10 % move of one gain, no run fails, every
    /// claim replicated at the base stays replicated, a plausible base
    /// stays plausible, and Table I's RMS residual grows by at most this
    /// (absolute, 5 percentage points).
    pub const ROBUST_RMS_GROWTH: f64 = 0.05;
    /// The relative size of a robustness move.
    pub const GAIN_MOVE: f64 = 0.10;
}

/// One variant of the configuration and how it came out.
#[derive(Debug, Clone, Serialize)]
pub struct Variant {
    /// What changed, such as `controller.k +10%` or `physics step halved`.
    pub name: String,
    /// Whether the convergence rule judges it (the physics step halved, and
    /// the measures taken at every physics step where they were not); the
    /// time grid halved and doubled are reported only.
    pub judged: bool,
    /// The outcome, or why the runs failed.
    pub outcome: Result<VariantOutcome, String>,
}

/// A variant's numbers beside the base's.
#[derive(Debug, Clone, Serialize)]
pub struct VariantOutcome {
    /// Table I's RMS relative residual against the paper.
    pub table_rms: f64,
    /// The largest relative change of a Table I cell from the base.
    pub max_cell_change: f64,
    /// C1-C7's verdicts.
    pub verdicts: Vec<Verdict>,
    /// The claims whose verdict differs from the base's.
    pub changed: Vec<String>,
    /// Claims replicated at the base but not here.
    pub lost: Vec<String>,
    /// Relative change of the tacit/PD displacement ratio (C7).
    pub ratio_change: Option<f64>,
    /// Relative change of the tacit/PD shoulder peak-to-peak ratio (C5).
    pub shoulder_change: Option<f64>,
    /// Relative change of the last cycle's feedback share.
    pub share_change: Option<f64>,
    /// Whether the variant stays within the plausible ranges.
    pub plausible: bool,
}

/// The sample-by-sample cross-validation of one controller.
#[derive(Debug, Clone, Serialize)]
pub struct XvalSummary {
    /// `pd` or `tacit`.
    pub controller: &'static str,
    /// What exceeded `reach xval`'s tolerances (empty: it passes), or why
    /// the comparison failed.
    pub exceeded: Result<Vec<String>, String>,
}

/// Everything `reach assess` measures about one configuration.
#[derive(Debug, Clone, Serialize)]
pub struct Assessment {
    /// The engine of the base runs.
    pub engine: EngineKind,
    /// The energy reading Table I's residuals are taken in.
    pub reading: EnergyReading,
    /// The configuration's own evaluation.
    pub base: Evaluation,
    /// Table I's RMS relative residual at the base.
    pub table_rms: f64,
    /// Physics step halved (and, where the run samples the control grid
    /// over several sub-steps, measured at every physics step); time grid
    /// halved; time grid doubled.
    pub convergence: Vec<Variant>,
    /// The other engine.
    pub other_engine: Variant,
    /// `reach xval`, PD and tacit.
    pub xval: Vec<XvalSummary>,
    /// Each gain -10 % and +10 %.
    pub robustness: Vec<Variant>,
    /// Whether range of motion and tracking are plausible.
    pub plausible: bool,
    /// [`rules::CONVERGED_CELL_CHANGE`] under the physics step halved.
    pub converged: bool,
    /// [`rules::AGREE_CELL_CHANGE`] on the other engine.
    pub agrees: bool,
    /// [`rules::ROBUST_RMS_GROWTH`] under every move.
    pub robust: bool,
    /// Credibility levels b and c and the phenomenon's criteria
    /// ([`super::credibility`]), or why they could not be measured.
    pub credibility: Result<Credibility, String>,
    /// Level a: range of motion and tracking (the same as `plausible`).
    pub level_range: bool,
    /// Level b: learning settles.
    pub level_settles: bool,
    /// Level c: every mode of the linearised closed loop damped.
    pub level_damped: bool,
    /// P1, P2 and P3 hold.
    pub phenomenon: bool,
}

const CLAIMS: [&str; 7] = ["C1", "C2", "C3", "C4", "C5", "C6", "C7"];

/// The relative change a / b - 1.
fn rel(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    ratio(a, b).map(|r| r - 1.0)
}

/// `v` measured against `base`.
fn outcome(base: &Evaluation, v: &Evaluation, reading: EnergyReading) -> VariantOutcome {
    let cells = |e: &Evaluation| {
        e.table
            .iter()
            .flat_map(|r| [r.pd_j(), r.tacit_j()])
            .collect::<Vec<_>>()
    };
    let max_cell_change = cells(base)
        .iter()
        .zip(cells(v))
        .map(|(a, b)| rel(b, *a).map_or(f64::INFINITY, f64::abs))
        .fold(0.0, f64::max);
    let pick = |f: fn(&Verdict, &Verdict) -> bool| -> Vec<String> {
        base.verdicts
            .iter()
            .zip(&v.verdicts)
            .zip(CLAIMS)
            .filter(|((a, b), _)| f(a, b))
            .map(|(_, id)| id.to_string())
            .collect()
    };
    VariantOutcome {
        table_rms: v.table_rms(reading),
        max_cell_change,
        verdicts: v.verdicts.clone(),
        changed: pick(|a, b| a != b),
        lost: pick(|a, b| *a == Verdict::Replicated && *b != Verdict::Replicated),
        ratio_change: rel(v.displacement_ratio, base.displacement_ratio),
        shoulder_change: rel(v.shoulder.p2p, base.shoulder.p2p),
        share_change: rel(v.settled_share(), base.settled_share()),
        plausible: v.plausibility.plausible,
    }
}

/// The variants of the robustness check: every gain moved by -10 % and
/// +10 %, one at a time; A, B and C as a whole when the joints share them,
/// else joint by joint.
pub fn gain_moves(config: &Config) -> Vec<(String, Config)> {
    let mut out = Vec::new();
    for sign in [-1.0, 1.0] {
        let f = 1.0 + sign * rules::GAIN_MOVE;
        let pct = format!("{:+.0}%", 100.0 * sign * rules::GAIN_MOVE);
        let mut c = config.clone();
        c.controller.k *= f;
        out.push((format!("controller.k {pct}"), c));
        for g in ["a", "b", "c"] {
            let values = match g {
                "a" => &config.controller.a,
                "b" => &config.controller.b,
                _ => &config.controller.c,
            };
            let shared = values.windows(2).all(|w| w[0] == w[1]);
            let joints: Vec<Option<usize>> = if shared {
                vec![None]
            } else {
                (0..values.len()).map(Some).collect()
            };
            for j in joints {
                let mut c = config.clone();
                let v = match g {
                    "a" => &mut c.controller.a,
                    "b" => &mut c.controller.b,
                    _ => &mut c.controller.c,
                };
                match j {
                    None => v.iter_mut().for_each(|x| *x *= f),
                    Some(j) => v[j] *= f,
                }
                let key = j.map_or(format!("controller.{g}"), |j| {
                    format!("controller.{g}[{j}]")
                });
                out.push((format!("{key} {pct}"), c));
            }
        }
    }
    out
}

/// The variants of the convergence check: the physics step halved, and
/// (when the run samples the control grid over several sub-steps) the same
/// run sampled at every physics step, both judged; the whole time grid
/// halved and doubled, reported. A variant whose grid is invalid is
/// reported as failed.
pub fn grid_variants(config: &Config) -> Vec<(String, bool, Config)> {
    let mut physics = config.clone();
    physics.sim.substeps = config.sim.substeps.saturating_mul(2);
    let mut out = vec![("physics step halved".to_string(), true, physics)];
    if config.sim.substeps > 1 && config.sim.sampling == Sampling::Control {
        let mut fine = config.clone();
        fine.sim.sampling = Sampling::Physics;
        out.push(("measured at every physics step".to_string(), true, fine));
    }
    let mut halved = config.clone();
    halved.sim.control_period = config.sim.control_period / 2.0;
    let mut doubled = config.clone();
    doubled.sim.control_period = config.sim.control_period * 2.0;
    out.push(("time grid halved".to_string(), false, halved));
    out.push(("time grid doubled".to_string(), false, doubled));
    out
}

/// The simulations [`assess`] runs for `config`: PD and tacit learning of
/// the configuration itself, of each [`grid_variants`] and [`gain_moves`]
/// variant and on the other engine, both engines of each controller's
/// cross-validation, and the credibility levels' two long runs
/// ([`super::criteria::rules::SETTLE_FACTOR`] times as long). A variant out of range is counted though it fails in
/// place without running, so this is an upper bound.
pub fn run_count(config: &Config) -> usize {
    2 * (1 + grid_variants(config).len() + gain_moves(config).len() + 1) + 2 * 2 + 2
}

/// The most [`assess`] of `config` holds at once on `jobs` workers
/// (bytes, the process itself not counted): the base evaluation's peak, then
/// the variants in parallel (each holding one recorded run at a time; the
/// halved time grid twice the samples, the measures at every physics step
/// sub-steps times more), then the two controllers' cross-validations in
/// parallel. A variant whose grid is out of range (more than 1e9 steps or
/// 10000 sub-steps: the halved grid of a run of 1e9 steps) is not counted:
/// it fails in place without running. (Only the grid is checked, so that
/// the estimate of any duration can be taken.)
pub fn peak_bytes(config: &Config, jobs: usize) -> u64 {
    use super::memory::largest_sum;
    let base = super::evaluation::peak_bytes(config);
    // Each long run of the credibility levels: its series, decomposed.
    let long = super::credibility::long_config(config);
    let long_run = super::memory::recorded_bytes(&long)
        .saturating_add(super::memory::decomposition_bytes(&long));
    let variants: Vec<u64> = grid_variants(config)
        .iter()
        .map(|(_, _, c)| c)
        .filter(|c| c.sim.duration / c.sim.control_period <= 1e9 && c.sim.substeps <= 10_000)
        .chain(gain_moves(config).iter().map(|(_, c)| c))
        .chain([config])
        .map(super::evaluation::peak_bytes)
        .chain([long_run; 2])
        .collect();
    let xval = super::xval::peak_bytes(config).saturating_mul(jobs.clamp(1, 2) as u64);
    base.max(largest_sum(variants, jobs)).max(xval)
}

impl Assessment {
    /// How many of the robustness moves keep what the base has
    /// ([`holds_under_move`]): the count the report shows beside
    /// [`Assessment::robust`].
    pub fn moves_holding(&self) -> usize {
        self.robustness
            .iter()
            .filter(|v| holds_under_move(v, self.table_rms, self.plausible))
            .count()
    }
}

/// Whether a robustness move keeps what the base has ([`rules::ROBUST_RMS_GROWTH`]).
pub fn holds_under_move(v: &Variant, base_rms: f64, base_plausible: bool) -> bool {
    v.outcome.as_ref().is_ok_and(|o| {
        o.lost.is_empty()
            && o.table_rms <= base_rms + rules::ROBUST_RMS_GROWTH
            && (o.plausible || !base_plausible)
    })
}

/// Assesses `config` on `engine`, Table I read with `reading`.
///
/// # Errors
///
/// A [`RunError`] when the configuration's own runs fail (a failing or
/// invalid variant is reported in its place instead).
pub fn assess(
    config: &ValidConfig,
    engine: EngineKind,
    reading: EnergyReading,
) -> Result<Assessment, RunError> {
    let base = evaluate(config, engine)?;
    let other = match engine {
        EngineKind::Ode => EngineKind::Rigid,
        EngineKind::Rigid => EngineKind::Ode,
    };
    let grid = grid_variants(config);
    let n_grid = grid.len();
    let moves = gain_moves(config);
    // Every variant run, in parallel, in a fixed order; a variant out of
    // range is reported as its error.
    type Job = (
        String,
        bool,
        Result<ValidConfig, ParameterError>,
        EngineKind,
    );
    let jobs: Vec<Job> = grid
        .into_iter()
        .map(|(n, j, c)| (n, j, c.validated(), engine))
        .chain(
            moves
                .into_iter()
                .map(|(n, c)| (n, false, c.validated(), engine)),
        )
        .chain([(format!("{other} engine"), false, Ok(config.clone()), other)])
        .collect();
    let (mut variants, credibility): (Vec<Variant>, _) = rayon::join(
        || {
            jobs.par_iter()
                .map(|(name, judged, c, e)| Variant {
                    name: name.clone(),
                    judged: *judged,
                    outcome: c
                        .clone()
                        .map_err(RunError::from)
                        .and_then(|c| evaluate(&c, *e))
                        .map(|v| outcome(&base, &v, reading))
                        .map_err(|err| err.to_string()),
                })
                .collect()
        },
        || credibility(config, engine, &base),
    );
    let other_engine = variants.pop().expect("the other engine's variant");
    let robustness = variants.split_off(n_grid);
    let convergence = variants;
    let xval = [Law::PD, Law::TACIT]
        .par_iter()
        .map(|&k| XvalSummary {
            controller: k.name(),
            exceeded: compare(config, k)
                .map(|c| {
                    c.exceeded(&Tolerances::default())
                        .iter()
                        .map(|x| x.to_string())
                        .collect()
                })
                .map_err(|e| e.to_string()),
        })
        .collect();
    let plausible = base.plausibility.plausible;
    let ok = |v: &Variant, cell: f64| {
        v.outcome.as_ref().is_ok_and(|o| {
            o.max_cell_change <= cell && o.changed.is_empty() && o.plausible == plausible
        })
    };
    let table_rms = base.table_rms(reading);
    let robust = robustness
        .iter()
        .all(|v| holds_under_move(v, table_rms, plausible));
    let level = |f: fn(&Credibility) -> bool| credibility.as_ref().is_ok_and(f);
    Ok(Assessment {
        engine,
        reading,
        level_range: plausible,
        level_settles: level(|c| c.settling.settles),
        level_damped: level(|c| c.damping.damped),
        phenomenon: level(|c| c.phenomenon.holds),
        credibility,
        plausible,
        converged: convergence
            .iter()
            .filter(|v| v.judged)
            .all(|v| ok(v, rules::CONVERGED_CELL_CHANGE)),
        agrees: ok(&other_engine, rules::AGREE_CELL_CHANGE),
        robust,
        table_rms,
        base,
        convergence,
        other_engine,
        xval,
        robustness,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_are_shared_or_per_joint() {
        let config = Config::paper();
        let m = gain_moves(&config);
        assert_eq!(m.len(), 8);
        assert_eq!(m[0].0, "controller.k -10%");
        assert!((m[0].1.controller.k - 90.0).abs() < 1e-12);
        assert_eq!(m[7].0, "controller.c +10%");
        assert!(m[7].1.controller.c.iter().all(|c| (c - 1.1).abs() < 1e-12));
        let mut per = config.clone();
        per.controller.b = vec![1.0, 2.0, 3.0];
        let m = gain_moves(&per);
        assert_eq!(m.len(), 2 * (1 + 1 + 3 + 1));
        let b2 = m.iter().find(|(n, _)| n == "controller.b[2] +10%").unwrap();
        assert_eq!(b2.1.controller.b, vec![1.0, 2.0, 3.0 * 1.1]);
        let g = grid_variants(&config);
        assert_eq!(g.len(), 3);
        assert_eq!(g[0].2.sim.substeps, 2);
        assert!(g[0].1 && !g[1].1 && !g[2].1);
        assert_eq!(g[1].2.sim.control_period, 0.0005);
        assert_eq!(g[2].2.sim.control_period, 0.002);
        // Sub-steps sampled on the control grid: also measured at every step.
        let mut coarse = config.clone();
        coarse.sim.control_period = 0.02;
        coarse.sim.substeps = 20;
        let g = grid_variants(&coarse);
        assert_eq!(g.len(), 4);
        assert_eq!(g[1].0, "measured at every physics step");
        assert!(g[1].1 && g[1].2.sim.sampling == Sampling::Physics);
        // Two runs each: the base, 3 grid variants, 8 moves, the other
        // engine, the cross-validation's two engines per controller, and
        // the two long runs.
        assert_eq!(run_count(&config), 2 * (1 + 3 + 8 + 1) + 4 + 2);
        assert_eq!(run_count(&coarse), run_count(&config) + 2);
    }

    #[test]
    fn the_robustness_rule_asks_for_everything_the_base_has() {
        let o = |rms: f64, lost: &[&str], plausible: bool| Variant {
            name: "m".into(),
            judged: false,
            outcome: Ok(VariantOutcome {
                table_rms: rms,
                max_cell_change: 0.0,
                verdicts: Vec::new(),
                changed: Vec::new(),
                lost: lost.iter().map(|s| s.to_string()).collect(),
                ratio_change: None,
                shoulder_change: None,
                share_change: None,
                plausible,
            }),
        };
        assert!(holds_under_move(&o(0.24, &[], true), 0.2, true));
        // 5 points of Table I RMS is the limit.
        assert!(!holds_under_move(&o(0.26, &[], true), 0.2, true));
        assert!(!holds_under_move(&o(0.2, &["C4"], true), 0.2, true));
        // A plausible base must stay plausible; an implausible one need not.
        assert!(!holds_under_move(&o(0.2, &[], false), 0.2, true));
        assert!(holds_under_move(&o(0.2, &[], false), 0.2, false));
        let failed = Variant {
            name: "m".into(),
            judged: false,
            outcome: Err("diverged".into()),
        };
        assert!(!holds_under_move(&failed, 0.2, false));
    }

    #[test]
    fn a_short_assessment_reports_every_part() {
        let mut config = Config::paper();
        config.sim.duration = 4.0;
        config.metrics.table_times = vec![2.0, 4.0];
        let config = config.validated().unwrap();
        let a = assess(&config, EngineKind::Rigid, EnergyReading::TwoPiIntegral).unwrap();
        assert_eq!(a.convergence.len(), 3);
        assert_eq!(a.robustness.len(), 8);
        assert_eq!(a.xval.len(), 2);
        assert_eq!(a.other_engine.name, "ode engine");
        // The paper preset's engines agree to well inside 1 %.
        let o = a.other_engine.outcome.as_ref().unwrap();
        assert!(o.max_cell_change < 1e-3, "{}", o.max_cell_change);
        assert!(a.agrees);
        // Halving the physics step moves Table I, but little.
        let h = a.convergence[0].outcome.as_ref().unwrap();
        assert!(h.max_cell_change > 0.0 && h.max_cell_change < 0.02);
        // A 4-s run cannot reach Table I's 60-s cells: the residual is infinite.
        assert!(a.table_rms.is_infinite());
    }
}
