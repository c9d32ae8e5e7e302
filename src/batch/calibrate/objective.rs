//! The calibration's objective: how well a PD run and a tacit run match the
//! paper's Table I (14 cells) and its tacit/PD vertical displacement ratio,
//! under a reading of the energy and of the integral term.

use serde::Serialize;

use crate::batch::search::CandidateConfig;
use crate::config::laws::Law;

use crate::analysis::stats::mean_square_of_residuals;
use crate::experiment::{self, RunError};
use crate::paper::{self, DISPLACEMENT_RATIO};
use crate::sim::control::IntegralMode;
use crate::sim::engine::EngineKind;
use crate::sim::metrics::{window_ending_at, CycleLimits};

/// What a Table I cell measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// E = 2 pi W_abs (J), docs/model.md section 2's default reading.
    E,
    /// W_abs (J), the reading without the 2 pi factor.
    Wabs,
}

/// A reading of docs/model.md section 2: the energy measure and the integral mode.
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

/// The measures of one run that the objective needs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectiveInputs {
    /// E (J) of the windows ending at Table I's times.
    pub e: Vec<Option<f64>>,
    /// W_abs (J) of the same windows.
    pub wabs: Vec<Option<f64>>,
    /// Last-cycle vertical displacement (m).
    pub vertical_displacement_m: Option<f64>,
    /// `ok`, the error, or why the run was abandoned.
    pub status: String,
    /// Whether the run was abandoned at its limits.
    pub abandoned: bool,
}

/// Runs `config` with `kind` on `engine` and takes what the objective needs;
/// a candidate out of range or a failed run keeps its error in `status`,
/// and a run abandoned at `limits` (crossed by a cycle, [`CycleLimits`]) the
/// reason: all score infinity.
pub fn measure(
    config: &CandidateConfig,
    kind: Law,
    engine: EngineKind,
    limits: Option<CycleLimits>,
) -> ObjectiveInputs {
    measure_all(&[(config, kind)], engine, limits)
        .pop()
        .expect("one run")
}

/// [`measure`] of every (candidate, controller) of `runs`, run together
/// so that the rigid engine's go batched ([`experiment::run_all`]): the
/// same inputs, in order.
pub fn measure_all(
    runs: &[(&CandidateConfig, Law)],
    engine: EngineKind,
    limits: Option<CycleLimits>,
) -> Vec<ObjectiveInputs> {
    let failed = |status: String, abandoned: bool| ObjectiveInputs {
        e: vec![None; paper::TABLE1.len()],
        wabs: vec![None; paper::TABLE1.len()],
        vertical_displacement_m: None,
        status,
        abandoned,
    };
    let valid: Vec<_> = runs
        .iter()
        .filter_map(|(c, kind)| c.as_ref().ok().map(|c| c.for_run(*kind, engine)))
        .collect();
    let mut results = experiment::run_all(&valid, limits).into_iter();
    runs.iter()
        .map(|(config, _)| {
            let config = match config {
                Ok(c) => c,
                Err(e) => return failed(RunError::from(e.clone()).to_string(), false),
            };
            match results.next().expect("one result per valid candidate") {
                Ok(r) => {
                    if let Some(a) = &r.abandoned {
                        return failed(a.to_string(), true);
                    }
                    let dt = config.sample_period();
                    let cell = |t: f64| window_ending_at(&r.cycles, t, dt);
                    ObjectiveInputs {
                        e: paper::TABLE1
                            .iter()
                            .map(|row| cell(row.0).map(|c| c.energy_j))
                            .collect(),
                        wabs: paper::TABLE1
                            .iter()
                            .map(|row| cell(row.0).map(|c| c.work_abs_j))
                            .collect(),
                        vertical_displacement_m: r.last_cycle().map(|c| c.vertical_displacement_m),
                        status: "ok".into(),
                        abandoned: false,
                    }
                }
                Err(e) => failed(e.to_string(), false),
            }
        })
        .collect()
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
pub fn fit(measure: Measure, pd: &ObjectiveInputs, tacit: &ObjectiveInputs) -> Fit {
    let mut cells = Vec::with_capacity(2 * paper::TABLE1.len());
    for (name, run, col) in [("pd", pd, 1), ("tacit", tacit, 2)] {
        let values = match measure {
            Measure::E => &run.e,
            Measure::Wabs => &run.wabs,
        };
        for (row, v) in paper::TABLE1.iter().zip(values) {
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
    let ratio_residual = ratio.map(|r| r / DISPLACEMENT_RATIO - 1.0);
    let residuals: Vec<Option<f64>> = cells
        .iter()
        .map(|c| c.residual)
        .chain([ratio_residual])
        .collect();
    let loss = mean_square_of_residuals(&residuals);
    Fit {
        cells,
        ratio,
        ratio_residual,
        loss,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_runs_fit_exactly() {
        let run = |col: usize, dy: f64| ObjectiveInputs {
            e: paper::TABLE1
                .iter()
                .map(|r| Some(if col == 1 { r.1 } else { r.2 }))
                .collect(),
            wabs: vec![None; 7],
            vertical_displacement_m: Some(dy),
            status: "ok".into(),
            abandoned: false,
        };
        let f = fit(Measure::E, &run(1, 0.4), &run(2, 0.5));
        assert!(f.loss.abs() < 1e-20, "{}", f.loss);
        assert_eq!(f.cells.len(), 14);
        let f = fit(Measure::Wabs, &run(1, 0.4), &run(2, 0.5));
        assert!(f.loss.is_infinite());
    }
}
