//! What can be wrong with a configuration.

use std::path::PathBuf;

use thiserror::Error;

use crate::sim::param::quote;
use crate::sim::ParameterError;

use super::PRESETS;

/// A configuration that cannot be loaded: every variant names what the user
/// gave (a file, a key, an override) and what is allowed.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The configuration file could not be read.
    #[error("cannot read configuration file {}: {source}", crate::sim::param::shown(&path))]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not TOML.
    #[error("malformed TOML{}: {message}", origin.as_ref().map(|p| format!(" in {}", crate::sim::param::shown(&p))).unwrap_or_default())]
    Malformed {
        /// The file, if the text came from one.
        origin: Option<PathBuf>,
        /// The parser's message, with the line and column.
        message: String,
    },
    /// No built-in preset has this name.
    #[error("unknown preset {}: expected one of {}", crate::sim::param::quoted(name), PRESETS.join(", "))]
    UnknownPreset {
        /// The name given.
        name: String,
    },
    /// A `--set` override that is not `KEY=VALUE` with a TOML value.
    #[error("--set {0}")]
    Override(String),
    /// A dotted key that names no value of the configuration, or a value of
    /// the wrong type for it. The key is shown through [`quote`]: it is the
    /// user's text, and may be huge or hold control characters.
    #[error("{}: {problem}", quote(key))]
    Key {
        /// The dotted key, such as `controller.a[0]`.
        key: String,
        /// What is wrong, with what is allowed.
        problem: String,
    },
    /// A key or a type the configuration does not have (from the TOML
    /// schema: unknown fields, a string where a number belongs).
    #[error("invalid configuration: {0}")]
    Schema(String),
    /// A value out of its allowed range.
    #[error(transparent)]
    Invalid(#[from] ParameterError),
}
