//! The control laws: each one file that implements [`ControlLaw`], found by
//! every other part of the program through the registry below ([`Law::all`],
//! [`Law::named`], and a law's name read from text): the configuration's `controller.kind`, the command
//! line's `--controller` and `--controllers`, a sweep's `controllers`, a
//! search's gain axes, the reports' columns and the Python module.
//!
//! A law is one file and one line: write `mylaw.rs` beside `pd.rs` (a unit
//! struct implementing [`ControlLaw`]) and add `mylaw::MyLaw` to the list
//! below. Why a trait and a registry rather than an enum of the laws: an
//! enum's variants are named in every `match` over them (today's code had
//! about 25 files of them), while a trait keeps each law's name, keys,
//! checks, construction, lane form and gain axes in its own file, and the
//! registry is the one place that lists the laws. docs/architecture.md
//! walks through adding one.

use std::fmt;
use std::sync::OnceLock;

use serde::{Deserialize, Deserializer};

mod eq1;
mod law;
mod lineup;

pub use law::{ControlLaw, GainAxis, Law, LawEntry};
pub use lineup::{Lineup, LineupError};

/// Declares each law's module and lists the laws, in order, as the
/// registry.
macro_rules! registry {
    ($($(#[$attr:meta])* $module:ident :: $law:ident,)*) => {
        $($(#[$attr])* mod $module;)*

        /// Every registered law, PD first (the baseline of the paper's
        /// comparison).
        static REGISTRY: &[Law] = &[$($(#[$attr])* Law::of(&LawEntry(&$module::$law)),)*];
    };
}

registry! {
    pd::Pd,
    tacit::Tacit,
    fel::Fel,
    #[cfg(feature = "toy-law")]
    zero::Zero,
}

impl Law {
    /// Every registered law, in the registry's order (PD first).
    pub fn all() -> &'static [Law] {
        REGISTRY
    }

    /// The registered law named `name`.
    pub fn named(name: &str) -> Option<Law> {
        Law::all().iter().copied().find(|l| l.name() == name)
    }

    /// The names of every registered law, in the registry's order.
    pub fn names() -> &'static [&'static str] {
        static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
        NAMES.get_or_init(|| Law::all().iter().map(|l| l.name()).collect())
    }

    /// The registered names as a list for a message: `pd, tacit`.
    pub fn names_listed() -> String {
        Law::names().join(", ")
    }

    /// PD control, the paper's baseline.
    pub const PD: Law = Law::of(&LawEntry(&pd::Pd));
    /// Tacit learning, the paper's learner.
    pub const TACIT: Law = Law::of(&LawEntry(&tacit::Tacit));
    /// The paper's two laws, PD first: the comparison of every study.
    pub const PAPER: [Law; 2] = [Law::PD, Law::TACIT];
}

impl std::str::FromStr for Law {
    type Err = String;

    /// A registered law by name; the error lists the registered names.
    fn from_str(s: &str) -> Result<Law, String> {
        Law::named(s).ok_or_else(|| {
            format!(
                "unknown controller {}: expected one of {}",
                crate::sim::param::quoted(s),
                Law::names_listed()
            )
        })
    }
}

impl<'de> Deserialize<'de> for Law {
    /// A registered law's name; another string is an unknown variant, as an
    /// enum's would be (`unknown variant `pid`, expected `pd` or `tacit``).
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Law, D::Error> {
        struct Name;
        impl serde::de::Visitor<'_> for Name {
            type Value = Law;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a controller name ({})", Law::names_listed())
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Law, E> {
                Law::named(v).ok_or_else(|| E::unknown_variant(v, Law::names()))
            }
        }
        d.deserialize_str(Name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn names_are_unique_and_well_formed() {
        let names = Law::names();
        assert!(names.starts_with(&["pd", "tacit"]), "{names:?}");
        for (i, n) in names.iter().enumerate() {
            assert!(!names[..i].contains(n), "{n} twice");
            assert!(
                !n.is_empty()
                    && n.bytes()
                        .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-'),
                "{n}"
            );
            assert_eq!(Law::named(n).map(Law::name), Some(*n));
        }
        assert_eq!(Law::named("pid"), None);
    }

    #[test]
    fn a_law_is_its_name_in_text() {
        let t: Law = serde_json::from_str("\"tacit\"").unwrap();
        assert_eq!(t, Law::TACIT);
        assert_eq!(serde_json::to_string(&Law::PD).unwrap(), "\"pd\"");
        let e = serde_json::from_str::<Law>("\"pid\"").unwrap_err();
        assert!(
            e.to_string().contains("unknown variant `pid`, expected"),
            "{e}"
        );
        assert_eq!("pd".parse::<Law>().unwrap(), Law::PD);
        assert!("x".parse::<Law>().unwrap_err().contains("pd, tacit"));
    }

    #[test]
    fn every_law_checks_the_paper_preset_and_reads_real_keys() {
        let c = Config::paper();
        let text = c.to_toml();
        for law in Law::all() {
            law.validate(&c).unwrap();
            for key in law.keys() {
                let (table, name) = key.split_once('.').unwrap();
                assert!(
                    text.contains(&format!("[{table}]")) && text.contains(&format!("\n{name} = ")),
                    "{} reads {key}",
                    law.name()
                );
            }
            for axis in law.axes() {
                assert!(law.keys().contains(&axis.key), "{}", axis.key);
                assert!(0.0 < axis.lo && axis.lo < axis.hi, "{axis:?}");
            }
        }
    }
}
