//! The verdict rules of [`super::claims`] made continuous: for each claim a
//! margin, positive when the claim is replicated and negative when it is
//! not, so that a search can be steered toward claims instead of only
//! counting them (docs/fidelity.md). A margin is measured in units of the
//! gap between the rule's "replicated" threshold and "no effect": -1 means
//! the measure sits where the effect is absent, -2 twice as far the wrong
//! way. Where a rule has several conditions the margin is the smallest.
//!
//! The margins use the numbers the verdicts use, computed from the same
//! [`RunMeasures`]; a test checks that margin >= 0 holds exactly when the
//! verdict is "replicated".

use serde::Serialize;

use super::claims::ratio;
use super::measures::RunMeasures;
use crate::paper::thresholds::*;
use crate::paper::DISPLACEMENT_RATIO;

/// C1-C7's margins; `None` where the runs are too short to measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins(pub [Option<f64>; 7]);

impl Margins {
    /// The sum of the squared negative margins (0 when every claim is
    /// replicated; a claim not measured, or measured as NaN, counts as a
    /// margin of -1).
    pub fn penalty(&self) -> f64 {
        self.0
            .iter()
            .map(|m| m.filter(|x| !x.is_nan()).unwrap_or(-1.0).min(0.0).powi(2))
            .sum()
    }

    /// How many claims have a margin >= 0.
    pub fn replicated(&self) -> usize {
        self.0
            .iter()
            .filter(|m| m.is_some_and(|m| m >= 0.0))
            .count()
    }
}

fn min2(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a?.min(b?))
}

/// The margins of C1-C7 for a PD run and a tacit run.
pub fn margins(pd: &RunMeasures, tacit: &RunMeasures) -> Margins {
    let last = |m: &RunMeasures| m.last_cycle().cloned();
    let (p, t) = (last(pd), last(tacit));
    // C1: PD's excursion below 0.95 of the target's; none at 1.
    // The rule is strict (f < 0.95): at the threshold the margin is just
    // below 0.
    let c1 = p.as_ref().and_then(|c| {
        ratio(Some(c.vertical_displacement_m), Some(c.target_vertical_m)).map(|f| {
            let m = (C1_SHORT_FRACTION - f) / (1.0 - C1_SHORT_FRACTION);
            if f < C1_SHORT_FRACTION {
                m
            } else {
                m - f64::MIN_POSITIVE
            }
        })
    });
    // C2: tacit's last RMS error <= 0.5 of its first and <= 0.9 of PD's last.
    let fall = ratio(
        t.as_ref().map(|c| c.rms_error_m),
        tacit.first_cycle().map(|c| c.rms_error_m),
    );
    let vs_pd = ratio(
        t.as_ref().map(|c| c.rms_error_m),
        p.as_ref().map(|c| c.rms_error_m),
    );
    let c2 = min2(
        fall.map(|f| (C2_FALL_FRACTION - f) / (1.0 - C2_FALL_FRACTION)),
        vs_pd.map(|v| (C2_BELOW_PD_FRACTION - v) / (1.0 - C2_BELOW_PD_FRACTION)),
    );
    // C3: integers; replicated (+1) or minus the share of tacit's crossings,
    // a further -1 when PD has none to lose.
    let c3 = match (&pd.last, &tacit.last) {
        (Some(pl), Some(tl)) => {
            let ts: usize = tl.phase_intersections.iter().sum();
            let ps: usize = pl.phase_intersections.iter().sum();
            Some(if ts == 0 && ps > 0 {
                1.0
            } else {
                -(ts as f64) / (1.0 + ts as f64) - if ps == 0 { 1.0 } else { 0.0 }
            })
        }
        _ => None,
    };
    // C4: tacit's alignment ratio <= 0.9 of PD's, both pairs.
    let pair = |f: fn(&super::measures::LastCycleShape) -> Option<f64>| {
        ratio(
            tacit.last.as_ref().and_then(f),
            pd.last.as_ref().and_then(f),
        )
        .map(|r| (C4_MARGIN - r) / (1.0 - C4_MARGIN))
    };
    let c4 = min2(
        pair(|l| l.align_shoulder_elbow),
        pair(|l| l.align_wrist_elbow),
    );
    // C5: tacit / PD shoulder peak-to-peak <= 0.5.
    let c5 = ratio(
        t.as_ref().map(|c| c.shoulder_torque_p2p_nm),
        p.as_ref().map(|c| c.shoulder_torque_p2p_nm),
    )
    .map(|r| (C5_MUCH_SMALLER - r) / (1.0 - C5_MUCH_SMALLER));
    // C6: (a) tacit ends below PD, (b) tacit falls >= 2 % from 10 s, (c) PD
    // changes <= 2 %. (a) has no separate "no effect" point: its unit is C6's
    // other thresholds' 2 %.
    let e = |m: &RunMeasures, at: Option<f64>| match at {
        Some(t) => m.cycle_ending_at(t).map(|c| c.energy_j),
        None => m.last_cycle().map(|c| c.energy_j),
    };
    let tc = ratio(e(tacit, None), e(tacit, Some(C6_FROM_S))).map(|r| r - 1.0);
    let pc = ratio(e(pd, None), e(pd, Some(C6_FROM_S))).map(|r| r - 1.0);
    let v = ratio(e(tacit, None), e(pd, None));
    let c6 = match (v, tc, pc) {
        (Some(v), Some(tc), Some(pc)) => {
            let below = if v < 1.0 {
                (1.0 - v) / C6_PD_FLAT
            } else {
                // v == 1 is not below: a margin just under 0.
                -(v - 1.0) / C6_PD_FLAT - f64::MIN_POSITIVE
            };
            let falls = (-tc - C6_MIN_FALL) / C6_MIN_FALL;
            let flat = (C6_PD_FLAT - pc.abs()) / C6_PD_FLAT;
            Some(below.min(falls).min(flat))
        }
        _ => None,
    };
    // C7: within 1.25 +- 0.05; the unit is the distance from 1.25 to 1 (no
    // lengthening at all).
    let c7 = ratio(
        t.as_ref().map(|c| c.vertical_displacement_m),
        p.as_ref().map(|c| c.vertical_displacement_m),
    )
    .map(|r| (C7_TOLERANCE - (r - DISPLACEMENT_RATIO).abs()) / (DISPLACEMENT_RATIO - 1.0));
    Margins([c1, c2, c3, c4, c5, c6, c7])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_penalty_counts_only_what_fails() {
        let m = Margins([
            Some(1.0),
            Some(-0.5),
            None,
            Some(0.0),
            Some(2.0),
            Some(-1.0),
            Some(0.3),
        ]);
        assert_eq!(m.penalty(), 0.25 + 1.0 + 1.0);
        assert_eq!(m.replicated(), 4);
        let nan = Margins([
            Some(f64::NAN),
            Some(1.0),
            Some(1.0),
            Some(1.0),
            Some(1.0),
            Some(1.0),
            Some(1.0),
        ]);
        assert_eq!(nan.penalty(), 1.0);
        assert_eq!(nan.replicated(), 6);
    }
}
