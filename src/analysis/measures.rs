//! The claim measures of a recorded run (docs/model.md section 5): per
//! cycle, the numbers of [`crate::sim::metrics`] (taken by the same code) and
//! the path's horizontal excursion; over the last complete cycle, the shapes
//! of the joint phase portraits (self-intersections, claim C3) and of the
//! torque-pair clouds (alignment ratio, claim C4). Pure functions of the
//! time-series columns.

use serde::Serialize;

use super::stats::mean;
use crate::sim::ends::SeriesEnds;
use crate::sim::metrics::{windows, CycleMetrics, Extent, MetricsRecorder};
use crate::sim::series::Series;

/// The principal variances (larger, smaller) of the 2-D point cloud
/// (`a[k]`, `b[k]`): the eigenvalues of its covariance matrix, in the squared
/// unit of the data (N^2 m^2 for torques).
pub fn principal_variances(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(b.len());
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let nf = n as f64;
    let (ma, mb) = (mean(&a[..n]), mean(&b[..n]));
    let (mut saa, mut sbb, mut sab) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (da, db) = (a[k] - ma, b[k] - mb);
        saa += da * da;
        sbb += db * db;
        sab += da * db;
    }
    let (saa, sbb, sab) = (saa / nf, sbb / nf, sab / nf);
    // Eigenvalues of [[saa, sab], [sab, sbb]].
    let mean = 0.5 * (saa + sbb);
    let half_diff = 0.5 * (saa - sbb);
    let r = half_diff.hypot(sab);
    ((mean + r), (mean - r).max(0.0))
}

/// Torque alignment (C4): the smaller over the larger principal variance of
/// the (`a`, `b`) cloud, in [0, 1]; 0 means the points lie on one line (a
/// perfect synergy), 1 an isotropic cloud. `None` when the cloud is a single
/// point (no variance at all).
pub fn alignment_ratio(a: &[f64], b: &[f64]) -> Option<f64> {
    let (big, small) = principal_variances(a, b);
    // Variances below this fraction of the data's squared scale are rounding.
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    if big.is_nan() || big <= 1e-24 * scale * scale {
        return None;
    }
    let ratio = small / big;
    // Round-off in an exactly collinear cloud leaves ~1e-16.
    Some(if ratio < 1e-12 { 0.0 } else { ratio })
}

/// Orientation of the turn p -> q -> r: +1 counter-clockwise, -1 clockwise,
/// 0 collinear.
fn orient(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> i8 {
    let v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Whether segments ab and cd cross at a single interior point (touching
/// and collinear overlap do not count).
fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    o1 * o2 < 0 && o3 * o4 < 0
}

/// Number of self-intersections of the closed curve through `points` (C3):
/// the polyline p0, p1, ..., p(n-1), closed by the segment back to p0 (one
/// cycle of a periodic motion ends where it began, so that segment is about
/// one sample long). Two segments that share a vertex are never counted;
/// every other pair that crosses counts once. A circle has 0 and a figure
/// eight has 1. A crossing exactly through a sample point, or a collinear
/// overlap, is not counted (such coincidences have measure zero on real data).
///
/// Cost: the segments' bounding boxes sorted by their left edge and swept
/// (only pairs whose boxes overlap are tested), about n log n for a smooth
/// cycle; the count is the one every pair tested would give
/// ([`self_intersections_all_pairs`], which a curve with a non-finite point
/// falls back to).
pub fn self_intersections(points: &[[f64; 2]]) -> usize {
    let n = points.len();
    if n < 4 {
        return 0;
    }
    if !points.iter().flatten().all(|v| v.is_finite()) {
        return self_intersections_all_pairs(points);
    }
    let seg = |i: usize| (points[i], points[(i + 1) % n]);
    let boxes = segment_boxes(points);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| boxes[i][0].total_cmp(&boxes[j][0]).then(i.cmp(&j)));
    let mut count = 0;
    for (at, &i) in order.iter().enumerate() {
        let bi = boxes[i];
        for &j in &order[at + 1..] {
            let bj = boxes[j];
            // Sorted by the left edge: every later box starts right of this
            // one's left edge, so once one starts past its right edge, all do.
            if bj[0] > bi[1] {
                break;
            }
            if bj[2] > bi[3] || bj[3] < bi[2] {
                continue;
            }
            let (lo, hi) = (i.min(j), i.max(j));
            // Segments k and k + 1 share a vertex; so do segments 0 and n - 1.
            if hi == lo + 1 || (lo == 0 && hi == n - 1) {
                continue;
            }
            let ((a, b), (c, d)) = (seg(lo), seg(hi));
            if segments_cross(a, b, c, d) {
                count += 1;
            }
        }
    }
    count
}

/// Each segment's bounding box [x_lo, x_hi, y_lo, y_hi] (the closed
/// curve's: segment i runs from point i to point i + 1 mod n).
fn segment_boxes(points: &[[f64; 2]]) -> Vec<[f64; 4]> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (p, q) = (points[i], points[(i + 1) % n]);
            [
                p[0].min(q[0]),
                p[0].max(q[0]),
                p[1].min(q[1]),
                p[1].max(q[1]),
            ]
        })
        .collect()
}

/// [`self_intersections`] by testing every pair of segments (after a
/// bounding-box check): O(n^2), the definition the sweep is held to.
pub fn self_intersections_all_pairs(points: &[[f64; 2]]) -> usize {
    let n = points.len();
    if n < 4 {
        return 0;
    }
    let seg = |i: usize| (points[i], points[(i + 1) % n]);
    let boxes = segment_boxes(points);
    let mut count = 0;
    for i in 0..n {
        let bi = boxes[i];
        let (a, b) = seg(i);
        // Segments i and i + 1 share a vertex; so do segments 0 and n - 1.
        let last = if i == 0 { n - 1 } else { n };
        for (j, bj) in boxes.iter().enumerate().take(last).skip(i + 2) {
            if bj[0] > bi[1] || bj[1] < bi[0] || bj[2] > bi[3] || bj[3] < bi[2] {
                continue;
            }
            let (c, d) = seg(j);
            if segments_cross(a, b, c, d) {
                count += 1;
            }
        }
    }
    count
}

/// Every `stride`-th point of a curve (at most `max_points` points kept: the
/// stride is raised as needed).
pub fn decimate<T: Copy>(v: &[T], max_points: usize) -> Vec<T> {
    if v.len() <= max_points || max_points == 0 {
        return v.to_vec();
    }
    let stride = v.len().div_ceil(max_points);
    v.iter().step_by(stride).copied().collect()
}

/// Points per cycle kept for the self-intersection count (a 2-s cycle at
/// 1 ms has 2000, so the paper's runs are counted at full resolution).
pub const INTERSECTION_POINTS: usize = 4000;

/// The measures of one window of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleMeasures {
    /// Window start (s).
    pub t_start: f64,
    /// Window end (s): Table I's time.
    pub t_end: f64,
    /// The paper's energy E (J).
    pub energy_j: f64,
    /// RMS tracking error (m).
    pub rms_error_m: f64,
    /// Peak-to-peak fingertip y (m).
    pub vertical_displacement_m: f64,
    /// Peak-to-peak fingertip x (m): how far the path bends off the vertical.
    pub horizontal_excursion_m: f64,
    /// Peak-to-peak target y (m).
    pub target_vertical_m: f64,
    /// Peak-to-peak shoulder torque (N m).
    pub shoulder_torque_p2p_nm: f64,
}

/// The measures of the last complete cycle that need the whole cycle's curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LastCycleShape {
    /// Self-intersections of each joint's (theta, thetadot) curve.
    pub phase_intersections: Vec<usize>,
    /// Alignment ratio of (tau1, tau2), shoulder-elbow.
    pub align_shoulder_elbow: Option<f64>,
    /// Alignment ratio of (tau3, tau2), wrist-elbow.
    pub align_wrist_elbow: Option<f64>,
}

/// The claim measures of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMeasures {
    /// Control period (s).
    pub dt: f64,
    /// Samples per cycle.
    pub window_steps: usize,
    /// Every complete cycle.
    pub cycles: Vec<CycleMeasures>,
    /// The last complete cycle's shape measures (`None` without a complete
    /// cycle).
    pub last: Option<LastCycleShape>,
}

impl RunMeasures {
    /// Measures `s`, cut into cycles of `window_steps` samples of `dt` seconds.
    /// The per-cycle energy, tracking error, vertical displacement and
    /// shoulder peak-to-peak come from replaying the series through
    /// [`MetricsRecorder`], the measures a running simulation takes: a
    /// cycle's numbers here are the same bits as in the run's summary.
    pub fn new(s: &Series, window_steps: usize, dt: f64) -> RunMeasures {
        RunMeasures::of_run(s, window_steps, dt, None)
    }

    /// [`RunMeasures::new`] of a run's own series `s`, with the per-cycle
    /// metrics the run took as it went (`running`, its
    /// [`crate::RunResult::cycles`]) instead of replaying the series
    /// through a [`MetricsRecorder`]: the same bits (the recorder saw the
    /// samples the series holds), without the replay. The series is
    /// replayed all the same when `running` does not have one cycle per
    /// complete window of `s`: a run abandoned at its limits has the
    /// crossing cycle in `running` but not that cycle's last sample in `s`.
    pub fn of_run(
        s: &Series,
        window_steps: usize,
        dt: f64,
        running: Option<&[CycleMetrics]>,
    ) -> RunMeasures {
        let wins = windows(s.len(), window_steps);
        let replayed;
        let running = match running {
            Some(r) if r.len() == wins.len() => r,
            _ => {
                replayed = if wins.is_empty() || s.joints() == 0 {
                    Vec::new()
                } else {
                    let mut rec = MetricsRecorder::with_capacity(window_steps, dt, wins.len());
                    s.replay(0..wins.len() * window_steps, &mut rec)
                        .expect("the metrics recorder takes every sample");
                    rec.into_cycles()
                };
                &replayed[..]
            }
        };
        let cycles = wins
            .iter()
            .zip(running)
            .map(|(r, m)| {
                let x = Extent::of(&s.x[r.clone()]);
                cycle_measures(m, x, Extent::of(&s.target_y[r.clone()]))
            })
            .collect();
        RunMeasures {
            dt,
            window_steps,
            cycles,
            last: wins.last().map(|r| last_shape(s, r.clone())),
        }
    }

    /// [`RunMeasures::of_run`] of a run kept at its ends (`ends`, cycles of
    /// its [`SeriesEnds::window_steps`] samples of `dt` seconds), with the
    /// per-cycle metrics the run took as it went (`running`): the same bits
    /// as of the run's whole series. A run abandoned at its limits has the
    /// crossing cycle in `running` but not that cycle's last sample in
    /// `ends`; its complete cycles are `running`'s first, the cycles the
    /// whole series' replay gives (the metrics of a cycle are taken from
    /// its own and the earlier samples only).
    ///
    /// # Panics
    ///
    /// If `running` has fewer cycles than `ends` has complete ones (they
    /// are not of the same run).
    pub fn of_ends(ends: &SeriesEnds, dt: f64, running: &[CycleMetrics]) -> RunMeasures {
        let n = ends.cycles();
        assert!(
            running.len() >= n,
            "the run's {} cycles for {n} complete ones",
            running.len()
        );
        let cycles = running[..n]
            .iter()
            .zip(ends.x_extents().iter().zip(ends.target_y_extents()))
            .map(|(m, (x, target_y))| cycle_measures(m, *x, *target_y))
            .collect();
        RunMeasures {
            dt,
            window_steps: ends.window_steps(),
            cycles,
            last: ends.last_cycle().map(|s| last_shape(s, 0..s.len())),
        }
    }

    /// The window ending at `t_end` (s), to within half a step.
    pub fn cycle_ending_at(&self, t_end: f64) -> Option<&CycleMeasures> {
        self.cycles
            .iter()
            .find(|c| (c.t_end - t_end).abs() < 0.5 * self.dt)
    }

    /// The last complete cycle.
    pub fn last_cycle(&self) -> Option<&CycleMeasures> {
        self.cycles.last()
    }

    /// The first complete cycle.
    pub fn first_cycle(&self) -> Option<&CycleMeasures> {
        self.cycles.first()
    }
}

/// One cycle's measures from the run's metrics of it and the extents of its
/// fingertip x and target y (m).
fn cycle_measures(m: &CycleMetrics, x: Extent, target_y: Extent) -> CycleMeasures {
    CycleMeasures {
        t_start: m.t_start,
        t_end: m.t_end,
        energy_j: m.energy_j,
        rms_error_m: m.rms_error_m,
        vertical_displacement_m: m.vertical_displacement_m,
        horizontal_excursion_m: x.span(),
        target_vertical_m: target_y.span(),
        shoulder_torque_p2p_nm: m.shoulder_torque_p2p_nm,
    }
}

/// The shape measures of the cycle of rows `r` of `s`.
fn last_shape(s: &Series, r: std::ops::Range<usize>) -> LastCycleShape {
    let phase_intersections = (0..s.joints())
        .map(|i| {
            let pts: Vec<[f64; 2]> = s.theta[i][r.clone()]
                .iter()
                .zip(&s.omega[i][r.clone()])
                .map(|(a, w)| [*a, *w])
                .collect();
            self_intersections(&decimate(&pts, INTERSECTION_POINTS))
        })
        .collect();
    let pair = |a: usize, b: usize| match (s.tau.get(a), s.tau.get(b)) {
        (Some(ta), Some(tb)) => alignment_ratio(&ta[r.clone()], &tb[r.clone()]),
        _ => None,
    };
    LastCycleShape {
        phase_intersections,
        align_shoulder_elbow: pair(0, 1),
        align_wrist_elbow: pair(2, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use std::f64::consts::PI;

    /// n samples of a closed parametric curve at phases 2 pi (k + 1/2) / n
    /// (off the symmetric points, so no sample sits exactly on a crossing).
    fn curve(n: usize, f: impl Fn(f64) -> [f64; 2]) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| f(2.0 * PI * (k as f64 + 0.5) / n as f64))
            .collect()
    }

    /// The sweep counts what testing every pair counts: on random walks
    /// (many crossings), Lissajous figures, a curve with repeated points and
    /// collinear runs, and one with a non-finite point.
    #[test]
    fn sweep_counts_what_every_pair_counts() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut curves: Vec<Vec<[f64; 2]>> = Vec::new();
        for n in [4, 5, 17, 200, 1500] {
            curves.push((0..n).map(|_| [uniform(), uniform()]).collect());
            let mut p = [0.0, 0.0];
            curves.push(
                (0..n)
                    .map(|_| {
                        p = [p[0] + uniform(), p[1] + uniform()];
                        p
                    })
                    .collect(),
            );
        }
        for (a, b) in [(3.0, 2.0), (5.0, 4.0), (1.0, 3.0)] {
            curves.push(curve(3000, |s| [(a * s).sin(), (b * s).sin()]));
        }
        let mut flat = curve(400, |s| [s.cos(), (3.0 * s).sin()]);
        flat.extend([[0.0, 0.0], [0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [-1.0, 0.0]]);
        curves.push(flat.clone());
        flat[7][1] = f64::NAN;
        curves.push(flat);
        let mut crossings = 0;
        for c in &curves {
            let all = self_intersections_all_pairs(c);
            assert_eq!(self_intersections(c), all, "{} points", c.len());
            crossings += all;
        }
        assert!(crossings > 1000, "{crossings} crossings in all");
    }

    #[test]
    fn circle_has_no_self_intersection() {
        let c = curve(2000, |s| [s.cos(), s.sin()]);
        assert_eq!(self_intersections(&c), 0);
        // An ellipse at an odd scale, shifted: still none.
        let e = curve(500, |s| [0.3 + 0.01 * s.cos(), -2.0 + 5.0 * s.sin()]);
        assert_eq!(self_intersections(&e), 0);
    }

    #[test]
    fn figure_eight_has_one() {
        let c = curve(2000, |s| [s.sin(), (2.0 * s).sin()]);
        assert_eq!(self_intersections(&c), 1);
        // A double loop (limacon with an inner loop) crosses itself once.
        let l = curve(1000, |s| {
            let r = 0.5 + s.cos();
            [r * s.cos(), r * s.sin()]
        });
        assert_eq!(self_intersections(&l), 1);
        // A Lissajous 3:2 curve crosses itself 2pq - p - q = 7 times.
        let k = curve(3000, |s| [(3.0 * s).sin(), (2.0 * s).sin()]);
        assert_eq!(self_intersections(&k), 7);
    }

    #[test]
    fn degenerate_curves() {
        assert_eq!(self_intersections(&[]), 0);
        assert_eq!(self_intersections(&[[0.0, 0.0]; 3]), 0);
        // A point at rest: every segment has zero length.
        assert_eq!(self_intersections(&[[1.0, 1.0]; 50]), 0);
        // A line traced back and forth overlaps itself but never crosses.
        let back: Vec<[f64; 2]> = (0..100).map(|k| [(k as f64 / 10.0).sin(), 0.0]).collect();
        assert_eq!(self_intersections(&back), 0);
    }

    #[test]
    fn alignment_of_correlated_and_isotropic_clouds() {
        let a: Vec<f64> = (0..1000).map(|k| (k as f64 * 0.01).sin()).collect();
        let b: Vec<f64> = a.iter().map(|v| -3.0 * v + 0.7).collect();
        assert_eq!(alignment_ratio(&a, &b), Some(0.0));
        // Quadrature sines of equal amplitude: a circle, ratio 1.
        let n = 4000;
        let s: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * k as f64 / n as f64).sin())
            .collect();
        let c: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * k as f64 / n as f64).cos())
            .collect();
        assert_abs_diff_eq!(alignment_ratio(&s, &c).unwrap(), 1.0, epsilon = 1e-9);
        // An ellipse of semi-axes 2 and 1, rotated 30 degrees: ratio 1/4.
        let (ca, sa) = ((PI / 6.0).cos(), (PI / 6.0).sin());
        let x: Vec<f64> = (0..n).map(|k| ca * 2.0 * c[k] - sa * s[k]).collect();
        let y: Vec<f64> = (0..n).map(|k| sa * 2.0 * c[k] + ca * s[k]).collect();
        assert_abs_diff_eq!(alignment_ratio(&x, &y).unwrap(), 0.25, epsilon = 1e-9);
        let (big, small) = principal_variances(&x, &y);
        assert_abs_diff_eq!(big, 2.0, epsilon = 1e-9);
        assert_abs_diff_eq!(small, 0.5, epsilon = 1e-9);
        // A single point has no alignment.
        assert_eq!(alignment_ratio(&[1.0; 10], &[2.0; 10]), None);
    }

    #[test]
    fn windows_and_decimation() {
        let v: Vec<usize> = (0..10).collect();
        assert_eq!(decimate(&v, 5), vec![0, 2, 4, 6, 8]);
        assert_eq!(decimate(&v, 4), vec![0, 3, 6, 9]);
        assert_eq!(decimate(&v, 20), v);
    }
}
