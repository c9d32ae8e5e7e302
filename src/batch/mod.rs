//! Batch work over many runs: parameter [`sweep`]s (on one machine, or
//! sharded over many and merged), the [`calibrate`]d gains and the
//! [`fidelity`] study, all drawing from the one deterministic generator of
//! [`rng`]. The two searches share their error type and their checks
//! ([`SearchError`]).

pub mod calibrate;
pub mod fidelity;
pub mod rng;
pub mod sweep;

use thiserror::Error;

use crate::config::Config;
use crate::paper;

/// Why a search (a calibration or the fidelity study) did not run.
#[derive(Debug, Error)]
pub enum SearchError {
    /// What was asked for cannot be searched (nothing has run).
    #[error("{0}")]
    Invalid(String),
    /// The worker threads could not start.
    #[error("cannot start the worker threads: {0}")]
    Pool(String),
}

/// Checks that a search's base configuration reaches Table I's last time;
/// `what` names the search in the message.
pub(crate) fn check_reaches_table1(base: &Config, what: &str) -> Result<(), SearchError> {
    let last = paper::TABLE1[paper::TABLE1.len() - 1].0;
    if base.sim.duration + 0.5 * base.sim.control_period < last {
        return Err(SearchError::Invalid(format!(
            "sim.duration = {} s: {what} needs at least {last} s (Table I's last time)",
            base.sim.duration
        )));
    }
    Ok(())
}

/// A search's worker pool of `jobs` threads (at least one).
pub(crate) fn search_pool(jobs: usize) -> Result<rayon::ThreadPool, SearchError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| SearchError::Pool(e.to_string()))
}
