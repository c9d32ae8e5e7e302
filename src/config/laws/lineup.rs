//! Which laws a comparison sets side by side ([`Lineup`]): a baseline and
//! one or more learners, each judged against the baseline.

use std::fmt;

use super::law::{GainAxis, Law};
use crate::sim::param::quoted;

/// The laws of a comparison, in order: the baseline first (the paper's PD),
/// then one or more learners (the paper's tacit learning), each registered
/// and none twice.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lineup(Vec<Law>);

/// A lineup that cannot be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--controllers: {0}")]
pub struct LineupError(String);

impl Lineup {
    /// The paper's comparison: PD, then tacit learning.
    pub fn paper() -> Lineup {
        Lineup(Law::PAPER.to_vec())
    }

    /// The lineup of `laws`, the first the baseline.
    ///
    /// # Errors
    ///
    /// A [`LineupError`] for fewer than two laws or a law given twice.
    pub fn new(laws: Vec<Law>) -> Result<Lineup, LineupError> {
        if laws.len() < 2 {
            return Err(LineupError(format!(
                "a comparison needs a baseline and at least one learner, not {} law(s)",
                laws.len()
            )));
        }
        for (i, l) in laws.iter().enumerate() {
            if laws[..i].contains(l) {
                return Err(LineupError(format!("{} is given twice", quoted(l.name()))));
            }
        }
        Ok(Lineup(laws))
    }

    /// The lineup a comma-separated list of registered names gives
    /// (`pd,tacit`), the first the baseline.
    ///
    /// # Errors
    ///
    /// A [`LineupError`] naming an unknown law (and the registered ones),
    /// a law given twice, or fewer than two laws.
    pub fn parse(text: &str) -> Result<Lineup, LineupError> {
        let laws = text
            .split(',')
            .map(|name| {
                let name = name.trim();
                Law::named(name).ok_or_else(|| {
                    LineupError(format!(
                        "unknown controller {}: the registered ones are {}",
                        quoted(name),
                        Law::names_listed()
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Lineup::new(laws)
    }

    /// The baseline.
    pub fn baseline(&self) -> Law {
        self.0[0]
    }

    /// The learners, each judged against the baseline.
    pub fn learners(&self) -> &[Law] {
        &self.0[1..]
    }

    /// Every law, the baseline first.
    pub fn laws(&self) -> &[Law] {
        &self.0
    }

    /// Whether `law` is one of the lineup's.
    pub fn contains(&self, law: Law) -> bool {
        self.0.contains(&law)
    }

    /// The gains a search of this comparison may move: every law's axes, in
    /// order, each key once.
    pub fn axes(&self) -> Vec<GainAxis> {
        let mut out: Vec<GainAxis> = Vec::new();
        for axis in self.0.iter().flat_map(|l| l.axes()) {
            if !out.iter().any(|a| a.key == axis.key) {
                out.push(*axis);
            }
        }
        out
    }
}

impl fmt::Display for Lineup {
    /// The names, comma-separated (`pd,tacit`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.0.iter().map(|l| l.name()).collect();
        f.write_str(&names.join(","))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lineups_parse_and_refuse() {
        let l = Lineup::parse("pd, tacit").unwrap();
        assert_eq!(l, Lineup::paper());
        assert_eq!((l.baseline(), l.learners()), (Law::PD, &[Law::TACIT][..]));
        assert_eq!(l.to_string(), "pd,tacit");
        let keys: Vec<&str> = l.axes().iter().map(|a| a.key).collect();
        assert_eq!(
            keys,
            [
                "controller.k",
                "controller.a",
                "controller.b",
                "controller.c"
            ]
        );
        let e = Lineup::parse("pd,pid").unwrap_err().to_string();
        assert!(e.contains("\"pid\"") && e.contains("pd, tacit"), "{e}");
        let e = Lineup::parse("tacit").unwrap_err().to_string();
        assert!(e.contains("at least one learner"), "{e}");
        let e = Lineup::parse("pd,tacit,pd").unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
    }
}
