//! P2's conflict with the tracking rule, measured (issue 33): over the
//! map's points (the default energy reading, runs that ended) whose range
//! of motion is within the human ranges and whose closed loop is damped
//! (level c), the best bend ratio (tacit's last-cycle path bend over PD's,
//! P2's value) in bands of PD's last-cycle RMS tracking error. Level a's
//! tracking cap (0.1 m) is the axis here, not a filter, so that the table
//! shows what P2 asks of the tracking.
//!
//! A ratio is counted only where PD's path is bent (P1), since without a
//! bend the ratio divides round-off.

use serde::Serialize;

use super::map;
use super::study::Point;
use crate::study::criteria::rules;

/// The bands' edges (m) of PD's last-cycle RMS error; the last band is
/// open.
pub const BAND_EDGES_M: [f64; 12] = [
    0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12, 0.15, 0.20, 0.25, 0.30, 0.40,
];

/// One band of PD's tracking error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Band {
    /// The band's lower edge (m), included.
    pub lo_m: f64,
    /// Its upper edge (m), excluded; infinite for the last.
    pub hi_m: f64,
    /// Points in the band (range within, damped, P1).
    pub points: usize,
    /// The least bend ratio among them.
    pub best_bend_ratio: Option<f64>,
    /// Its point, by index into the study's points.
    pub best_point: Option<usize>,
    /// How many of them have a ratio at most P2's 0.5.
    pub corrected: usize,
    /// How many of them pass P2 in full (C2 replicated, the ratio at most
    /// 0.5 and the bend below tacit's first cycle's).
    pub p2: usize,
}

/// One point of the trade-off figure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TradeoffPoint {
    /// PD's last-cycle RMS error (m).
    pub pd_rms_m: f64,
    /// Tacit's bend over PD's.
    pub bend_ratio: f64,
}

/// Whether point `p` counts: on the map, range within, damped, PD bent,
/// both measures finite.
fn counts(p: &Point) -> Option<TradeoffPoint> {
    let s = &p.scored;
    let pd_rms_m = s.pd_last_rms_m?;
    (map::on_map(p)
        && s.range_margin_deg >= 0.0
        && s.damped()
        && s.pd_bend >= rules::PD_BENT_CURVATURE
        && pd_rms_m.is_finite()
        && s.bend_ratio.is_finite())
    .then_some(TradeoffPoint {
        pd_rms_m,
        bend_ratio: s.bend_ratio,
    })
}

/// The points that count, in order.
pub fn tradeoff_points(points: &[Point]) -> Vec<TradeoffPoint> {
    points.iter().filter_map(counts).collect()
}

/// The bands of [`BAND_EDGES_M`] over `points`.
pub fn bands(points: &[Point]) -> Vec<Band> {
    let mut out: Vec<Band> = BAND_EDGES_M
        .iter()
        .enumerate()
        .map(|(i, &lo_m)| Band {
            lo_m,
            hi_m: BAND_EDGES_M.get(i + 1).copied().unwrap_or(f64::INFINITY),
            points: 0,
            best_bend_ratio: None,
            best_point: None,
            corrected: 0,
            p2: 0,
        })
        .collect();
    for (i, p) in points.iter().enumerate() {
        let Some(t) = counts(p) else { continue };
        let Some(b) = out
            .iter_mut()
            .find(|b| t.pd_rms_m >= b.lo_m && t.pd_rms_m < b.hi_m)
        else {
            continue;
        };
        b.points += 1;
        b.p2 += usize::from(p.scored.phenomenon[1]);
        if t.bend_ratio <= rules::CORRECTED_CURVATURE_FRACTION {
            b.corrected += 1;
        }
        if b.best_bend_ratio.map_or(true, |r| t.bend_ratio < r) {
            b.best_bend_ratio = Some(t.bend_ratio);
            b.best_point = Some(i);
        }
    }
    out
}

/// What the bands say of P2: the lower edge of the first band where P2
/// holds in full, of the first band with a ratio at most 0.5, and the
/// least ratio in the bands below `cap_m` (level a's tracking cap).
pub fn summary(bands: &[Band], cap_m: f64) -> Summary {
    Summary {
        first_p2_m: bands.iter().find(|b| b.p2 > 0).map(|b| b.lo_m),
        first_corrected_m: bands.iter().find(|b| b.corrected > 0).map(|b| b.lo_m),
        best_within_cap: bands
            .iter()
            .filter(|b| b.hi_m <= cap_m + 1e-12)
            .filter_map(|b| b.best_bend_ratio)
            .reduce(f64::min),
    }
}

/// [`summary`]'s answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// The lower edge (m) of the first band where P2 holds in full.
    pub first_p2_m: Option<f64>,
    /// The lower edge (m) of the first band with a ratio at most 0.5.
    pub first_corrected_m: Option<f64>,
    /// The least ratio below level a's cap.
    pub best_within_cap: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_every_error_once() {
        for w in BAND_EDGES_M.windows(2) {
            assert!(w[0] < w[1]);
        }
        let b = bands(&[]);
        assert_eq!(b.len(), BAND_EDGES_M.len());
        assert!(b.last().unwrap().hi_m.is_infinite());
        let none = summary(&b, 0.1);
        assert_eq!(
            (
                none.first_p2_m,
                none.first_corrected_m,
                none.best_within_cap
            ),
            (None, None, None)
        );
        let mut b = b;
        b[3].best_bend_ratio = Some(0.7);
        b[4].best_bend_ratio = Some(0.6);
        b[7].best_bend_ratio = Some(0.4);
        b[7].corrected = 1;
        b[8].p2 = 1;
        let s = summary(&b, 0.1);
        assert_eq!(
            (s.first_p2_m, s.first_corrected_m, s.best_within_cap),
            (Some(0.2), Some(0.15), Some(0.6))
        );
    }
}
