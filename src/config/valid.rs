//! A configuration that has been checked: [`ValidConfig`] can only be made
//! by [`Config::validated`] (which every loader of this module calls), so a
//! function that takes one needs no check of its own, and a configuration is
//! validated once per command rather than once per consumer.

use std::ops::Deref;

use serde::Serialize;

use super::Config;
use crate::config::laws::Law;
use crate::sim::engine::EngineKind;
use crate::sim::ParameterError;

/// A [`Config`] whose every value [`Config::validate`] accepted. It reads as
/// a `Config` (it dereferences to one) but cannot be changed in place: to
/// change a value, take the `Config` out ([`ValidConfig::into_inner`] or
/// [`Clone`] and [`ValidConfig::to_config`]), change it and validate again.
/// Only the controller and the engine, which every value of their types
/// suits, can be chosen on a valid configuration directly
/// ([`ValidConfig::for_run`], [`ValidConfig::with_engine`]).
///
/// ```
/// use tacit_reach::Config;
///
/// let mut c = Config::paper();
/// c.controller.k = -1.0;
/// let e = c.validated().unwrap_err();
/// assert_eq!(e.field, "controller.k");
/// let valid = Config::paper().validated()?;
/// assert_eq!(valid.controller.k, 100.0);
/// # Ok::<(), tacit_reach::ParameterError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct ValidConfig(Config);

impl Config {
    /// This configuration, checked ([`Config::validate`]).
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the first key out of range.
    pub fn validated(self) -> Result<ValidConfig, ParameterError> {
        self.validate()?;
        Ok(ValidConfig(self))
    }
}

impl ValidConfig {
    /// The configuration itself, to change and validate again.
    pub fn into_inner(self) -> Config {
        self.0
    }

    /// A copy of the configuration, to change and validate again.
    pub fn to_config(&self) -> Config {
        self.0.clone()
    }

    /// This configuration with `sim.engine` set to `engine`.
    pub fn with_engine(&self, engine: EngineKind) -> ValidConfig {
        let mut c = self.0.clone();
        c.sim.engine = engine;
        ValidConfig(c)
    }

    /// This configuration with both the controller and the engine chosen:
    /// the run that [`crate::experiment::run`] makes of it.
    pub fn for_run(&self, controller: Law, engine: EngineKind) -> ValidConfig {
        let mut c = self.0.clone();
        c.controller.kind = controller;
        c.sim.engine = engine;
        ValidConfig(c)
    }
}

impl Deref for ValidConfig {
    type Target = Config;

    fn deref(&self) -> &Config {
        &self.0
    }
}

impl AsRef<Config> for ValidConfig {
    fn as_ref(&self) -> &Config {
        &self.0
    }
}

impl From<ValidConfig> for Config {
    fn from(v: ValidConfig) -> Config {
        v.0
    }
}

impl PartialEq<Config> for ValidConfig {
    fn eq(&self, other: &Config) -> bool {
        self.0 == *other
    }
}
