//! What the two searches (the calibration and the fidelity study) share:
//! the space of gains they search and the configuration at a point of it
//! ([`space`]), the Nelder-Mead optimiser (`optimiser`), the limits past
//! which a candidate is abandoned ([`SEARCH_LIMITS`]), a candidate checked
//! once ([`CandidateConfig`]), their error type ([`SearchError`]) and their
//! checks.

pub(crate) mod optimiser;
pub mod space;

use thiserror::Error;

pub use space::{Space, STEPS};

use crate::config::{Config, ValidConfig};
use crate::paper;
use crate::sim::metrics::CycleLimits;
use crate::sim::ParameterError;

/// The limits of a search's candidates unless told otherwise: a cycle of
/// more than 1000 J (50 times the paper's cells; a candidate there cannot
/// fit Table I), or a joint beyond a full turn from the hanging posture (an
/// arm that spins): neither can be a reported point.
pub const SEARCH_LIMITS: CycleLimits = CycleLimits {
    max_energy_j: 1000.0,
    max_angle_rad: std::f64::consts::TAU,
};

/// A candidate configuration of a search, validated once where it is made
/// (`space::candidate_at`): a candidate out of range is a failed run that
/// scores infinity, not an error of the search.
pub type CandidateConfig = Result<ValidConfig, ParameterError>;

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
