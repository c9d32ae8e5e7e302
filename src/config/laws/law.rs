//! What a control law is to the rest of the program ([`ControlLaw`]), and
//! the handle every layer passes around ([`Law`]).

use std::fmt;

use serde::{Serialize, Serializer};

use crate::config::Config;
use crate::sim::batched::Eq1Lane;
use crate::sim::control::Controller;
use crate::sim::ParameterError;

/// A control law: one file that says everything the program needs to run,
/// search and report a controller. The configuration, the command line,
/// the sweep specification, the searches, the reports and the Python
/// module find a law through the registry ([`Law::all`]); none of them
/// names a law's type.
///
/// Only [`ControlLaw::name`], [`ControlLaw::label`],
/// [`ControlLaw::summary`], [`ControlLaw::keys`] and
/// [`ControlLaw::controller`] must be written; the rest have defaults that
/// suit a law with no checks of its own, no form in the batched engine's
/// lanes (its runs take the scalar path) and nothing for a search to move.
pub trait ControlLaw: Sync + 'static {
    /// The name in configurations (`controller.kind`), on the command line
    /// (`--controller`, `--controllers`), in file names (`pd.csv`) and in
    /// Table I's columns (`pd_j`): lowercase ASCII letters, digits and
    /// `-`, unique in the registry.
    fn name(&self) -> &'static str;

    /// The name in figures, tables and the claims' texts ("PD", "tacit").
    fn label(&self) -> &'static str;

    /// The name in prose ("tacit learning"); the label by default.
    fn title(&self) -> &'static str {
        self.label()
    }

    /// One line for `--help` and the documentation.
    fn summary(&self) -> &'static str;

    /// The configuration keys the law reads (`controller.k`).
    fn keys(&self) -> &'static [&'static str];

    /// Checks the values of [`ControlLaw::keys`] that the configuration's
    /// own schema does not: every registered law checks every
    /// configuration ([`Config::validate`]), so that a configuration valid
    /// for one law is valid for all, as it is on both engines.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the key and its allowed range.
    fn validate(&self, _config: &Config) -> Result<(), ParameterError> {
        Ok(())
    }

    /// A fresh controller of `config` for the scalar driver
    /// ([`crate::sim::driver::run_with`]), at rest: nothing learned yet.
    fn controller(&self, config: &Config) -> Box<dyn Controller>;

    /// The law's form in the batched engine's lanes
    /// ([`crate::sim::batched`], which computes eq. (1) with or without its
    /// integral term four runs at a time), bit for bit the scalar
    /// controller's; `None`, the default, runs every run of the law alone
    /// on the scalar path.
    fn lanes(&self, _config: &Config) -> Option<Eq1Lane> {
        None
    }

    /// The gains a search may move ([`GainAxis`]), in order; none by
    /// default.
    fn axes(&self) -> &'static [GainAxis] {
        &[]
    }
}

/// One gain a search may move: a configuration key holding one value
/// (`controller.k`) or one per joint (`controller.a`), searched in its
/// logarithm between `lo` and `hi`.
#[derive(Clone, Copy)]
pub struct GainAxis {
    /// The configuration key.
    pub key: &'static str,
    /// Whether the key holds one value per joint: a search with shared
    /// gains then moves all of them together (`controller.a`), a per-joint
    /// search each one (`controller.a[0]`, ...).
    pub per_joint: bool,
    /// The smallest value searched (in the key's unit, > 0).
    pub lo: f64,
    /// The largest value searched.
    pub hi: f64,
    /// The key's values in a configuration.
    pub values: fn(&Config) -> &[f64],
    /// The same, to change.
    pub values_mut: fn(&mut Config) -> &mut [f64],
}

impl fmt::Debug for GainAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GainAxis")
            .field("key", &self.key)
            .field("per_joint", &self.per_joint)
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .finish()
    }
}

/// A registered control law: a cheap, copyable handle (one pointer) that
/// compares, prints and serialises as the law's name.
#[derive(Clone, Copy)]
pub struct Law(&'static LawEntry);

/// What a [`Law`] points to: the law itself (the registry's entry).
#[doc(hidden)]
pub struct LawEntry(pub &'static dyn ControlLaw);

impl Law {
    /// The handle of the registry's `entry`.
    pub const fn of(entry: &'static LawEntry) -> Law {
        Law(entry)
    }

    /// See [`ControlLaw::name`].
    pub fn name(self) -> &'static str {
        self.0 .0.name()
    }

    /// See [`ControlLaw::label`].
    pub fn label(self) -> &'static str {
        self.0 .0.label()
    }

    /// See [`ControlLaw::title`].
    pub fn title(self) -> &'static str {
        self.0 .0.title()
    }

    /// See [`ControlLaw::summary`].
    pub fn summary(self) -> &'static str {
        self.0 .0.summary()
    }

    /// See [`ControlLaw::keys`].
    pub fn keys(self) -> &'static [&'static str] {
        self.0 .0.keys()
    }

    /// See [`ControlLaw::validate`].
    ///
    /// # Errors
    ///
    /// As [`ControlLaw::validate`].
    pub fn validate(self, config: &Config) -> Result<(), ParameterError> {
        self.0 .0.validate(config)
    }

    /// See [`ControlLaw::controller`].
    pub fn controller(self, config: &Config) -> Box<dyn Controller> {
        self.0 .0.controller(config)
    }

    /// See [`ControlLaw::lanes`].
    pub fn lanes(self, config: &Config) -> Option<Eq1Lane> {
        self.0 .0.lanes(config)
    }

    /// See [`ControlLaw::axes`].
    pub fn axes(self) -> &'static [GainAxis] {
        self.0 .0.axes()
    }
}

impl PartialEq for Law {
    fn eq(&self, other: &Law) -> bool {
        self.name() == other.name()
    }
}

impl Eq for Law {}

impl std::hash::Hash for Law {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.name().hash(state);
    }
}

impl fmt::Debug for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Law({})", self.name())
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Law {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}
