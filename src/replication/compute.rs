//! A replication computed ([`compute`]): every run recorded in memory, the
//! assessment, Table I per engine, each learner judged against the
//! baseline, C8 and the verdicts. Nothing is written here.

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use super::plan::{Plan, ReplicateError};
use crate::analysis::compensation::{self, C8};
use crate::analysis::torques::decompose;
use crate::analysis::verdict::{self, Table1Cells, VerdictColumn};
use crate::analysis::{judge_lineup, JudgedRuns};
use crate::batch::optimal;
use crate::config::laws::Law;
use crate::config::Config;
use crate::experiment::text::engine_label;
use crate::experiment::{self, RunResult, TableRow};
use crate::paper;
use crate::report::provenance::Provenance;
use crate::sim::engine::EngineKind;
use crate::sim::series::Series;
use crate::study::{self, assess::Assessment};

/// One law's run: its per-cycle metrics and its series.
#[derive(Debug, Clone)]
pub struct LawRun {
    /// The law.
    pub law: Law,
    /// Its per-cycle metrics.
    pub result: RunResult,
    /// Its time series.
    pub series: Series,
}

/// One engine's share of a replication.
#[derive(Debug, Clone)]
pub struct EngineRuns {
    /// The engine.
    pub engine: EngineKind,
    /// Each law's run, in the lineup's order.
    pub runs: Vec<LawRun>,
    /// Table I of the runs.
    pub table: Vec<TableRow>,
}

impl EngineRuns {
    /// The run of `law`.
    pub fn run_of(&self, law: Law) -> Option<&LawRun> {
        self.runs.iter().find(|r| r.law == law)
    }

    /// The per-cycle metrics of each run, in order.
    pub fn results(&self) -> impl Iterator<Item = &RunResult> {
        self.runs.iter().map(|r| &r.result)
    }
}

/// What a replication computed.
#[derive(Debug, Clone)]
pub struct Replication {
    /// What it ran.
    pub plan: Plan,
    /// Each engine's runs, in the order asked for.
    pub engines: Vec<EngineRuns>,
    /// Each learner judged against the baseline (C1-C7), on the first
    /// engine's runs.
    pub judged: Vec<JudgedRuns>,
    /// Each learner's C8 against the baseline, on the first engine's runs.
    pub c8: Vec<C8>,
    /// Each learner's verdicts (C1-C8, Table I).
    pub verdict: Vec<VerdictColumn>,
    /// The assessment of the configuration on the first engine, when asked
    /// for.
    pub assessment: Option<Assessment>,
    /// Where the results came from.
    pub provenance: Provenance,
}

impl Replication {
    /// C1-C7 of the first learner against the baseline.
    pub fn claims(&self) -> &[crate::analysis::Claim] {
        &self.judged[0].claims
    }
}

/// What a replication is about to do, for its caller to show: each
/// simulation, then the assessment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// One controller's run on one engine starts.
    Run {
        /// The controller.
        controller: Law,
        /// The engine.
        engine: EngineKind,
    },
    /// The least-energy bound's search starts (C9), after every
    /// simulation: at most `evaluations` evaluations of CMA-ES.
    Bounding {
        /// The search's budget in all.
        evaluations: usize,
    },
    /// The assessment starts, after every simulation: `runs` simulations
    /// ([`study::assess::run_count`]) on `engine` and the other engine.
    Assessing {
        /// The engine assessed (the first engine asked for).
        engine: EngineKind,
        /// How many simulations the assessment runs.
        runs: usize,
    },
}

/// Computes the replication `plan` describes, calling `progress` before each
/// simulation ([`Progress::Run`]) and before the assessment
/// ([`Progress::Assessing`]): every law's run on every engine, each series
/// recorded in memory; the assessment; Table I per engine; each learner
/// judged against the baseline on the first engine's series; C8 from their
/// torque decompositions; when the plan asks for C9, the least-energy
/// bound of the task (searched only where a learner's run holds a cycle);
/// and the verdicts.
///
/// # Errors
///
/// A [`ReplicateError`]: a run that failed, a decomposition that could
/// not be made, ODE's configuration unavailable.
pub fn compute(
    plan: &Plan,
    progress: &mut dyn FnMut(Progress),
) -> Result<Replication, ReplicateError> {
    compute_until(plan, progress, &AtomicBool::new(false))
}

/// [`compute`], stopping with [`ReplicateError::Stopped`] at the first of
/// its stages (each simulation, the bound's search, the assessment) that
/// begins after `stop` is set: how a caller on another thread (the Python
/// module, on Ctrl-C) ends a replication it no longer waits for.
///
/// # Errors
///
/// As [`compute`], and [`ReplicateError::Stopped`].
pub fn compute_until(
    plan: &Plan,
    progress: &mut dyn FnMut(Progress),
    stop: &AtomicBool,
) -> Result<Replication, ReplicateError> {
    let config = plan.config();
    let mut engines = Vec::new();
    for &engine in plan.engines() {
        let runs = simulate(plan, engine, progress, stop)?;
        let results: Vec<&RunResult> = runs.iter().map(|r| &r.result).collect();
        let table = experiment::table1_of(config, &results);
        engines.push(EngineRuns {
            engine,
            runs,
            table,
        });
    }
    // Searched only where a learner has a cycle to place against it.
    let placed = |e: &EngineRuns| e.runs[1..].iter().any(|r| r.result.last_cycle().is_some());
    let bound = match plan.optimality() {
        Some(options) if placed(&engines[0]) => {
            go_on(stop)?;
            progress(Progress::Bounding {
                evaluations: options.most_evaluations(),
            });
            Some(optimal::bound(config, options)?)
        }
        _ => None,
    };
    let assessment = if plan.assess() {
        let engine = plan.engines()[0];
        go_on(stop)?;
        progress(Progress::Assessing {
            engine,
            runs: plan.assessment_runs(),
        });
        Some(assessment_of(config, engine)?)
    } else {
        None
    };
    let provenance = Provenance::current()?;
    let first = &engines[0];
    let series: Vec<&Series> = first.runs.iter().map(|r| &r.series).collect();
    let judged = judge_lineup(plan.lineup(), &series, config);
    let c8 = c8_of_learners(config, &series)?;
    let verdict = judged
        .iter()
        .zip(&c8)
        .map(|(j, c8)| {
            let label = if judged.len() == 1 {
                plan.label().to_string()
            } else {
                format!("{}: {}", plan.label(), j.learner_law().label())
            };
            let mut column = verdict::column(&label, j, c8, &table1_cells(&first.table, j.laws));
            column.credibility = credibility_of(config, first, j.laws);
            column.optimality = plan.optimality().map(|_| {
                let gap = |law: Law| {
                    let b = bound.as_ref()?;
                    first.run_of(law).and_then(|r| energy_gap(b, &r.result))
                };
                verdict::optimality_row(j.laws, gap(j.laws[0]), gap(j.laws[1]))
            });
            column
        })
        .collect();
    Ok(Replication {
        plan: plan.clone(),
        engines,
        judged,
        c8,
        verdict,
        assessment,
        provenance,
    })
}

/// A run's last cycle against `bound`, and its first cycle's ratio; none
/// without a cycle.
fn energy_gap(bound: &optimal::Bound, result: &RunResult) -> Option<verdict::EnergyGap> {
    let (first, last) = (result.cycles.first()?, result.last_cycle()?);
    Some(verdict::EnergyGap {
        rms_error_m: last.rms_error_m,
        energy_j: last.energy_j,
        bound_j: bound.at(last.rms_error_m),
        first_ratio: first.energy_j / bound.at(first.rms_error_m),
    })
}

/// Levels a and c and P1-P3 of the baseline's and the learner's runs of
/// `runs` ([`study::credibility::credibility_row`]), from the runs themselves.
fn credibility_of(
    config: &Config,
    runs: &EngineRuns,
    laws: [Law; 2],
) -> Option<verdict::CredibilityRow> {
    let record = |law: Law| {
        runs.runs.iter().find(|r| r.law == law).map(|r| {
            study::evaluation::record_of(
                config,
                r.result.clone(),
                &r.series,
                study::evaluation::Detail::Full,
            )
        })
    };
    let (baseline, learner) = (record(laws[0])?, record(laws[1])?);
    let e = study::evaluation::judge(config, &baseline, &learner);
    Some(study::credibility::credibility_row(&e))
}

/// [`ReplicateError::Stopped`] once `stop` is set.
fn go_on(stop: &AtomicBool) -> Result<(), ReplicateError> {
    if stop.load(Ordering::Relaxed) {
        Err(ReplicateError::Stopped)
    } else {
        Ok(())
    }
}

/// Runs every law of the plan's lineup on `engine`, each series recorded.
fn simulate(
    plan: &Plan,
    engine: EngineKind,
    progress: &mut dyn FnMut(Progress),
    stop: &AtomicBool,
) -> Result<Vec<LawRun>, ReplicateError> {
    let config = plan.config();
    plan.lineup()
        .laws()
        .iter()
        .map(|&law| {
            go_on(stop)?;
            progress(Progress::Run {
                controller: law,
                engine,
            });
            let (result, series) =
                study::recorded(config, law, engine, None).map_err(|source| {
                    ReplicateError::Run {
                        controller: law,
                        engine: engine_label(engine, config),
                        source,
                    }
                })?;
            Ok(LawRun {
                law,
                result,
                series,
            })
        })
        .collect()
}

/// The assessment of `config` on `engine` (`reach assess`'s).
fn assessment_of(
    config: &crate::config::ValidConfig,
    engine: EngineKind,
) -> Result<Assessment, ReplicateError> {
    study::assess::assess(config, engine, config.metrics.energy).map_err(|source| {
        ReplicateError::Run {
            controller: Law::TACIT,
            engine: format!("{} (the assessment)", engine_label(engine, config)),
            source,
        }
    })
}

/// C8 of each learner against the baseline (`series[0]`), from each run's
/// torque decomposition: the cancellation per cycle at the shoulder and
/// the elbow.
fn c8_of_learners(config: &Config, series: &[&Series]) -> Result<Vec<C8>, ReplicateError> {
    let cancellation = |s: &Series| -> Result<Vec<[f64; 2]>, ReplicateError> {
        let d = decompose(s, config)?;
        let cycles = compensation::per_cycle(&d, s, config);
        Ok(compensation::cancellations(&cycles).0)
    };
    let baseline = cancellation(series[0])?;
    series[1..]
        .iter()
        .map(|s| Ok(compensation::judge_c8(&baseline, &cancellation(s)?)))
        .collect()
}

/// Table I's cells at the paper's times: the baseline's and the learner's
/// energy of `laws`.
fn table1_cells(table: &[TableRow], laws: [Law; 2]) -> Table1Cells {
    paper::TABLE1
        .iter()
        .map(|&(t, _, _)| {
            let row = table.iter().find(|r| (r.time_s - t).abs() < 1e-9);
            laws.map(|law| row.and_then(|r| r.energy(law)))
        })
        .collect()
}

/// summary.json: where the results came from, the configuration, Table I,
/// each law's per-cycle metrics under its name, and the assessment.
#[derive(Serialize)]
pub(super) struct Summary<'a> {
    pub(super) versions: &'a Provenance,
    pub(super) config: &'a Config,
    pub(super) table1: &'a [TableRow],
    #[serde(flatten)]
    pub(super) runs: RunsByName<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) assessment: Option<&'a Assessment>,
}

/// Each law's per-cycle metrics under its name (`"pd"`, `"tacit"`).
pub(super) struct RunsByName<'a>(pub(super) &'a [LawRun]);

impl Serialize for RunsByName<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for r in self.0 {
            m.serialize_entry(r.law.name(), &r.result)?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::laws::Lineup;

    fn plan() -> Plan {
        let c = Config::load_preset("paper", None, &["sim.duration=2".into()]).unwrap();
        Plan::new(c, Lineup::paper(), vec![EngineKind::Rigid], false, "paper").unwrap()
    }

    /// A stop asked before the replication begins runs nothing; one asked
    /// during the first run lets that run end and stops before the next.
    #[test]
    fn a_replication_stops_at_the_next_stage_once_asked() {
        let stop = AtomicBool::new(true);
        let mut seen = Vec::new();
        let out = compute_until(&plan(), &mut |p| seen.push(p), &stop);
        assert!(matches!(out, Err(ReplicateError::Stopped)) && seen.is_empty());

        let stop = AtomicBool::new(false);
        let mut stages = 0;
        let out = compute_until(
            &plan(),
            &mut |_| {
                stages += 1;
                stop.store(true, Ordering::Relaxed);
            },
            &stop,
        );
        assert!(matches!(out, Err(ReplicateError::Stopped)));
        assert_eq!(stages, 1);
        assert!(compute_until(&plan(), &mut |_| {}, &AtomicBool::new(false)).is_ok());
    }
}
