//! Why a sweep or a merge did not complete ([`SweepError`]).

use thiserror::Error;

use crate::io::OutputError;

/// Why a sweep or a merge did not complete.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The specification, or a configuration it makes, is not valid
    /// (nothing has run).
    #[error("{0}")]
    Spec(String),
    /// A folder's records or plan are missing, malformed or of another
    /// sweep.
    #[error("{0}")]
    Records(String),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The worker threads could not start.
    #[error("cannot start the worker threads: {0}")]
    Pool(String),
}

/// `error` as a specification error, after `context` (`"axis controller.k:
/// ..."`).
pub(super) fn in_context(context: &str, error: impl std::fmt::Display) -> SweepError {
    SweepError::Spec(format!("{context}: {error}"))
}
