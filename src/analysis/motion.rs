//! How the arm moved, as a physiologist would check it: each joint's range
//! of motion over the run, the shoulder torque of the last cycle in each of
//! the readings of "torque amplitude" (claim C5), and the feedback share of
//! tacit learning per cycle (docs/fidelity.md). Pure functions of a recorded
//! series and the configuration that made it.

use serde::Serialize;

use super::stats;
use crate::config::Config;
use crate::sim::metrics::{windows, Extent};
use crate::sim::series::Series;

/// One joint's smallest and largest angle over a run (degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointRange {
    /// The smallest angle (deg).
    pub lo_deg: f64,
    /// The largest angle (deg).
    pub hi_deg: f64,
}

/// Each joint's range over every row of `s` (degrees).
pub fn joint_ranges(s: &Series) -> Vec<JointRange> {
    let extents: Vec<Extent> = s.theta.iter().map(|col| Extent::of(col)).collect();
    joint_ranges_of(&extents)
}

/// Each joint's range (degrees) from its angle's extent (rad) over a run:
/// [`joint_ranges`] of a run kept at its ends
/// ([`crate::sim::ends::SeriesEnds::theta_extents`]).
pub fn joint_ranges_of(extents: &[Extent]) -> Vec<JointRange> {
    extents
        .iter()
        .map(|e| JointRange {
            lo_deg: e.lo.to_degrees(),
            hi_deg: e.hi.to_degrees(),
        })
        .collect()
}

/// The shoulder torque tau1 over the last complete cycle, in the three fair
/// readings of C5's "torque amplitude", all declared before any search and
/// all reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShoulderTorque {
    /// Peak-to-peak (N m): the reading C5's verdict uses.
    pub p2p_nm: f64,
    /// Root mean square (N m).
    pub rms_nm: f64,
    /// Peak |tau1| (N m).
    pub peak_abs_nm: f64,
}

/// [`ShoulderTorque`] over the last complete cycle of `window_steps` rows;
/// `None` without a complete cycle or a joint.
pub fn shoulder_torque(s: &Series, window_steps: usize) -> Option<ShoulderTorque> {
    let r = windows(s.len(), window_steps).pop()?;
    let tau = &s.tau.first()?[r];
    let e = Extent::of(tau);
    let rms = stats::rms(tau.iter().copied());
    Some(ShoulderTorque {
        p2p_nm: e.span(),
        rms_nm: rms,
        peak_abs_nm: e.hi.abs().max(e.lo.abs()),
    })
}

/// The feedback share of each complete cycle of `s` (a run of `config`):
///
/// share = sum_i integral |u_i| dt / sum_i (integral |u_i| dt + integral |tau_i - u_i| dt),
///
/// where u = -J^T k (x - r) - A (theta - theta_n) - B thetadot is eq. (1)'s
/// feedback torque, rebuilt from the recorded state with the configuration's
/// gains, and tau - u is what the integral term (the learned part) adds. It
/// is 1 for PD by construction; for tacit learning it falls as the learned
/// torque takes over. Rebuilt rather than recorded, so any series of a run of
/// `config` can be measured; the rebuilt u matches the controller's to
/// round-off (tested).
pub fn feedback_share(s: &Series, config: &Config, window_steps: usize) -> Vec<f64> {
    super::learning::per_cycle(s, config, window_steps)
        .into_iter()
        .map(|c| c.shares.absolute)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_shoulder_readings() {
        let mut s = Series::with_capacity(1, 4);
        for (k, (th, tau)) in [(0.0, 1.0), (1.0, -3.0), (-0.5, 2.0), (0.2, 0.0)]
            .into_iter()
            .enumerate()
        {
            s.push(&crate::sim::driver::Sample {
                step: k,
                t: k as f64,
                fingertip: [0.0, 0.0],
                target: [0.0, 0.0],
                theta: &[th],
                omega: &[0.0],
                tau: &[tau],
            });
        }
        let r = joint_ranges(&s);
        assert_eq!(r[0].lo_deg, (-0.5f64).to_degrees());
        assert_eq!(r[0].hi_deg, 1f64.to_degrees());
        let t = shoulder_torque(&s, 4).unwrap();
        assert_eq!(t.p2p_nm, 5.0);
        assert_eq!(t.peak_abs_nm, 3.0);
        assert!((t.rms_nm - (14.0f64 / 4.0).sqrt()).abs() < 1e-15);
        assert!(shoulder_torque(&s, 5).is_none());
    }
}
