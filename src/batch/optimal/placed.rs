//! The realised controllers placed against the bound: each one's last
//! cycle, its energy over the least energy found at its tracking error,
//! and the path it takes there as it learns.

use rayon::prelude::*;
use serde::Serialize;

use super::{FrontPoint, OptimalError};
use crate::analysis::learning;
use crate::config::laws::{Law, Lineup};
use crate::config::{Config, ValidConfig};
use crate::experiment::{self, RunError, RunOptions};
use crate::sim::series::Series;
use crate::sim::ParameterError;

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
