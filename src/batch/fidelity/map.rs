//! The compatibility map: which of the paper's claims, its Table I,
//! plausibility (credibility level a), a damped closed loop (level c) and
//! the phenomenon's criteria P1-P3 any evaluated point satisfies together
//! (docs/fidelity.md). Level b (learning settles) needs runs three times as
//! long and is measured on the shortlist, with robustness.
//! Robustness, convergence and engine agreement are measured only on the
//! shortlist (they cost some 30 runs a point) and are reported there.

use serde::Serialize;

use super::objective::{Reading, Scored};
use super::study::Point;
use crate::study::evaluation::EnergyReading;

/// Table I "within" means every cell within this relative error.
pub const TABLE_TOLERANCE: f64 = 0.05;

/// The properties of the map, in its order.
pub const PROPERTIES: [&str; 13] = [
    "Table I 5 %",
    "C1",
    "C2",
    "C3",
    "C4",
    "C5",
    "C6",
    "C7",
    "plausible",
    "damped",
    "P1",
    "P2",
    "P3",
];

/// The properties a point satisfies, one bit each in [`PROPERTIES`] order.
pub fn properties(s: &Scored) -> u16 {
    let mut m = u16::from(s.table_within(TABLE_TOLERANCE));
    for (i, r) in s.replicated().iter().enumerate() {
        if *r {
            m |= 1 << (i + 1);
        }
    }
    if s.plausible {
        m |= 1 << 8;
    }
    if s.damped() {
        m |= 1 << 9;
    }
    for (i, holds) in s.phenomenon.iter().enumerate() {
        if *holds {
            m |= 1 << (10 + i);
        }
    }
    m
}

/// The names of the properties in `mask`.
pub fn names(mask: u16) -> Vec<&'static str> {
    PROPERTIES
        .iter()
        .enumerate()
        .filter(|(i, _)| mask & (1 << i) != 0)
        .map(|(_, n)| *n)
        .collect()
}

/// One combination of properties that some points satisfy exactly.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Combination {
    /// The properties (bit mask in [`PROPERTIES`] order).
    pub mask: u16,
    /// Their names.
    pub names: Vec<&'static str>,
    /// How many points satisfy exactly these.
    pub points: usize,
    /// The smallest Table I RMS residual among them.
    pub best_table_rms: f64,
    /// Whether no other found combination contains this one.
    pub maximal: bool,
}

/// The map over a set of points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Map {
    /// Points mapped (those whose runs completed).
    pub points: usize,
    /// Points satisfying each property.
    pub counts: Vec<usize>,
    /// Points satisfying both of each pair of properties.
    pub pairs: Vec<Vec<usize>>,
    /// Every combination found, most properties first.
    pub combinations: Vec<Combination>,
    /// Pairs of properties each satisfied by some point but never together.
    pub never_together: Vec<(&'static str, &'static str)>,
}

/// Whether a point is on the map: its runs completed, and it is read with
/// the default energy reading (each configuration and integral mode is then
/// one point, one pair of runs; the mean-power reading is reported apart).
pub fn on_map(p: &Point) -> bool {
    !p.scored.failed && Reading::ALL[p.reading].energy == EnergyReading::TwoPiIntegral
}

/// The map of `points` ([`on_map`]).
pub fn map(points: &[Point]) -> Map {
    let n = PROPERTIES.len();
    let masks: Vec<(u16, f64)> = points
        .iter()
        .filter(|p| on_map(p))
        .map(|p| (properties(&p.scored), p.scored.table_rms()))
        .collect();
    let counts: Vec<usize> = (0..n)
        .map(|i| masks.iter().filter(|(m, _)| m & (1 << i) != 0).count())
        .collect();
    let pairs: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let both = (1u16 << i) | (1 << j);
                    masks.iter().filter(|(m, _)| m & both == both).count()
                })
                .collect()
        })
        .collect();
    let mut combos: std::collections::BTreeMap<u16, (usize, f64)> = Default::default();
    for &(m, rms) in &masks {
        let e = combos.entry(m).or_insert((0, f64::INFINITY));
        e.0 += 1;
        e.1 = e.1.min(rms);
    }
    let found: Vec<u16> = combos.keys().copied().collect();
    let mut combinations: Vec<Combination> = combos
        .into_iter()
        .map(|(mask, (count, rms))| Combination {
            mask,
            names: names(mask),
            points: count,
            best_table_rms: rms,
            maximal: !found.iter().any(|&o| o != mask && o & mask == mask),
        })
        .collect();
    combinations.sort_by(|a, b| {
        b.mask
            .count_ones()
            .cmp(&a.mask.count_ones())
            .then(b.points.cmp(&a.points))
            .then(a.mask.cmp(&b.mask))
    });
    let mut never_together = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if counts[i] > 0 && counts[j] > 0 && pairs[i][j] == 0 {
                never_together.push((PROPERTIES[i], PROPERTIES[j]));
            }
        }
    }
    Map {
        points: masks.len(),
        counts,
        pairs,
        combinations,
        never_together,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Phase, Point};
    use super::*;
    use crate::analysis::claims::Verdict;
    use crate::analysis::margins::Margins;

    fn point(table: f64, replicated: [bool; 7], plausible: bool) -> Point {
        Point {
            regime: 0,
            reading: 0,
            phase: Phase::Random,
            x: Vec::new(),
            value: 0.0,
            scored: Scored {
                residuals: vec![Some(table); 15],
                margins: Margins([Some(0.0); 7]),
                verdicts: replicated
                    .iter()
                    .map(|&r| {
                        if r {
                            Verdict::Replicated
                        } else {
                            Verdict::Partly
                        }
                    })
                    .collect(),
                plausible,
                violation: if plausible { 0.0 } else { 1.0 },
                range_margin_deg: 0.0,
                share: None,
                pd_last_rms_m: None,
                least_damping: f64::NAN,
                phenomenon: [false; 3],
                pd_bend: f64::NAN,
                learned_dynamic: f64::NAN,
                bend_ratio: f64::NAN,
                cells: Vec::new(),
                failed: false,
            },
        }
    }

    #[test]
    fn combinations_and_conflicts() {
        let t = true;
        let f = false;
        let pts = vec![
            // Table I and C1 together, implausible.
            point(0.01, [t, f, f, f, f, f, f], f),
            // C5 and C7, plausible, Table I off.
            point(0.2, [f, f, f, f, t, f, t], t),
            point(0.3, [f, f, f, f, t, f, t], t),
        ];
        let m = map(&pts);
        assert_eq!(m.points, 3);
        assert_eq!(m.counts, vec![1, 1, 0, 0, 0, 2, 0, 2, 2, 0, 0, 0, 0]);
        assert_eq!(m.pairs[5][7], 2);
        assert_eq!(m.pairs[0][1], 1);
        assert_eq!(m.combinations.len(), 2);
        assert_eq!(m.combinations[0].names, vec!["C5", "C7", "plausible"]);
        assert_eq!(m.combinations[0].points, 2);
        assert!((m.combinations[0].best_table_rms - 0.2).abs() < 1e-12);
        assert!(m.combinations.iter().all(|c| c.maximal));
        // Table I within 5 % never met plausibility, C5 or C7 here.
        assert!(m.never_together.contains(&("Table I 5 %", "plausible")));
        assert!(m.never_together.contains(&("Table I 5 %", "C7")));
        assert!(!m.never_together.contains(&("C5", "C7")));
        // The damped loop and the phenomenon's criteria are properties too.
        let mut p = point(0.2, [f, t, f, f, f, f, f], t);
        p.scored.least_damping = 0.25;
        p.scored.phenomenon = [t, f, t];
        assert_eq!(
            names(properties(&p.scored)),
            vec!["C2", "plausible", "damped", "P1", "P3"]
        );
        p.scored.least_damping = 0.05;
        assert!(!names(properties(&p.scored)).contains(&"damped"));
    }
}
