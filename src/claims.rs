//! The paper's claims C1-C7 (SPEC.md section 1) turned into numbers
//! (SPEC.md section 5), and a verdict for each computed from those numbers by
//! a rule written here, beside the claim, and printed with it.
//!
//! The measures are pure functions of the time-series columns; the paper's
//! own numbers enter only as a comparison column, never into a verdict except
//! where the claim itself is a number (C7's "25 % longer").

use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::ops::Range;

use serde::Serialize;

use crate::config::PAPER_TABLE1;
use crate::series::Series;

// ---------------------------------------------------------------------------
// Measures
// ---------------------------------------------------------------------------

/// Peak-to-peak value, max - min (in the unit of `v`); NaN for an empty slice.
pub fn peak_to_peak(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    hi - lo
}

/// Vertical displacement of the endpoint (m): the peak-to-peak of its y (m).
pub fn vertical_displacement(y: &[f64]) -> f64 {
    peak_to_peak(y)
}

/// RMS of the tracking error |x - r| (m) over the samples given: the
/// fingertip (`x`, `y`) against the target (`tx`, `ty`), all in m. NaN when
/// empty.
pub fn rms_tracking_error(x: &[f64], y: &[f64], tx: &[f64], ty: &[f64]) -> f64 {
    let n = x.len().min(y.len()).min(tx.len()).min(ty.len());
    if n == 0 {
        return f64::NAN;
    }
    let sum: f64 = (0..n)
        .map(|k| (x[k] - tx[k]).powi(2) + (y[k] - ty[k]).powi(2))
        .sum();
    (sum / n as f64).sqrt()
}

/// The principal variances (larger, smaller) of the 2-D point cloud
/// (`a[k]`, `b[k]`): the eigenvalues of its covariance matrix, in the squared
/// unit of the data (N^2 m^2 for torques).
pub fn principal_variances(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(b.len());
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let nf = n as f64;
    let ma = a[..n].iter().sum::<f64>() / nf;
    let mb = b[..n].iter().sum::<f64>() / nf;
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
/// Cost: O(n^2) segment tests after a bounding-box check; call it on one
/// cycle (a few thousand points).
pub fn self_intersections(points: &[[f64; 2]]) -> usize {
    let n = points.len();
    if n < 4 {
        return 0;
    }
    let seg = |i: usize| (points[i], points[(i + 1) % n]);
    // Bounding boxes, for a cheap rejection before the orientation tests.
    let boxes: Vec<[f64; 4]> = (0..n)
        .map(|i| {
            let (p, q) = seg(i);
            [
                p[0].min(q[0]),
                p[0].max(q[0]),
                p[1].min(q[1]),
                p[1].max(q[1]),
            ]
        })
        .collect();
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

/// The paper's energy of a window (J): E = 2 pi sum_i sum_k |tau_i(k)
/// thetadot_i(k)| dt, the rectangle rule on the control grid as in
/// [`crate::metrics`]; `tau` in N m, `omega` in rad/s, `dt` in s.
pub fn energy(tau: &[&[f64]], omega: &[&[f64]], dt: f64) -> f64 {
    let work: f64 = tau
        .iter()
        .zip(omega)
        .map(|(t, w)| t.iter().zip(*w).map(|(t, w)| (t * w).abs()).sum::<f64>())
        .sum();
    TAU * work * dt
}

/// The sample ranges of the complete windows of `window_steps` samples.
pub fn windows(len: usize, window_steps: usize) -> Vec<Range<usize>> {
    if window_steps == 0 {
        return Vec::new();
    }
    (0..len / window_steps)
        .map(|w| w * window_steps..(w + 1) * window_steps)
        .collect()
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

// ---------------------------------------------------------------------------
// Per-run measures
// ---------------------------------------------------------------------------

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
    pub fn new(s: &Series, window_steps: usize, dt: f64) -> RunMeasures {
        let wins = windows(s.len(), window_steps);
        let cycles = wins
            .iter()
            .map(|r| {
                let r = r.clone();
                let tau: Vec<&[f64]> = s.tau.iter().map(|v| &v[r.clone()]).collect();
                let omega: Vec<&[f64]> = s.omega.iter().map(|v| &v[r.clone()]).collect();
                CycleMeasures {
                    t_start: s.t[r.start],
                    t_end: s.t[r.end - 1] + dt,
                    energy_j: energy(&tau, &omega, dt),
                    rms_error_m: rms_tracking_error(
                        &s.x[r.clone()],
                        &s.y[r.clone()],
                        &s.target_x[r.clone()],
                        &s.target_y[r.clone()],
                    ),
                    vertical_displacement_m: vertical_displacement(&s.y[r.clone()]),
                    horizontal_excursion_m: peak_to_peak(&s.x[r.clone()]),
                    target_vertical_m: peak_to_peak(&s.target_y[r.clone()]),
                    shoulder_torque_p2p_nm: s
                        .tau
                        .first()
                        .map(|t| peak_to_peak(&t[r.clone()]))
                        .unwrap_or(f64::NAN),
                }
            })
            .collect();
        let last = wins.last().map(|r| {
            let r = r.clone();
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
        });
        RunMeasures {
            dt,
            window_steps,
            cycles,
            last,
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

// ---------------------------------------------------------------------------
// Claims and verdicts
// ---------------------------------------------------------------------------

/// A claim's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// The measured numbers meet the rule in full.
    #[serde(rename = "replicated")]
    Replicated,
    /// The effect goes the paper's way but falls short of the rule.
    #[serde(rename = "partly")]
    Partly,
    /// The effect is absent or reversed.
    #[serde(rename = "not replicated")]
    NotReplicated,
    /// The runs are too short to take the measure.
    #[serde(rename = "not measured")]
    NotMeasured,
}

impl Verdict {
    /// The verdict as printed.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Replicated => "replicated",
            Verdict::Partly => "partly",
            Verdict::NotReplicated => "not replicated",
            Verdict::NotMeasured => "not measured",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One measured number, for PD and for tacit, with the paper's where it
/// gives one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantity {
    /// What it is.
    pub name: String,
    /// Its unit ("" for a count or a ratio).
    pub unit: &'static str,
    /// PD's value.
    pub pd: Option<f64>,
    /// Tacit's value.
    pub tacit: Option<f64>,
    /// The paper's PD value, where it gives one.
    pub paper_pd: Option<f64>,
    /// The paper's tacit value, where it gives one.
    pub paper_tacit: Option<f64>,
}

/// A number derived from both runs (such as a tacit/PD ratio).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// What it is.
    pub name: String,
    /// Its value.
    pub value: Option<f64>,
    /// The paper's value, where it gives one.
    pub paper: Option<f64>,
}

/// One claim, measured and judged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// C1 ... C7.
    pub id: &'static str,
    /// What the paper states.
    pub statement: &'static str,
    /// What we measure.
    pub measure: &'static str,
    /// The measured numbers.
    pub quantities: Vec<Quantity>,
    /// Numbers derived from both runs.
    pub comparisons: Vec<Comparison>,
    /// The verdict rule, in words, with its thresholds.
    pub rule: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Which part of the rule held or failed, with the numbers.
    pub reason: String,
}

/// C1: PD is "short" when its vertical excursion is below this fraction of
/// the target's.
pub const C1_SHORT_FRACTION: f64 = 0.95;
/// C2: tacit's last-cycle RMS error must be at most this fraction of its
/// first cycle's...
pub const C2_FALL_FRACTION: f64 = 0.5;
/// ... and at most this fraction of PD's last-cycle RMS error.
pub const C2_BELOW_PD_FRACTION: f64 = 0.9;
/// C4: "more aligned" means a tacit ratio at most this fraction of PD's.
pub const C4_MARGIN: f64 = 0.9;
/// C5: "much smaller" means a tacit/PD peak-to-peak ratio at most this.
pub const C5_MUCH_SMALLER: f64 = 0.5;
/// C6: the window (end time, s) after the start-up transient from which
/// the energy trend is read (Table I's second column).
pub const C6_FROM_S: f64 = 10.0;
/// C6: tacit's energy must fall by at least this fraction from
/// [`C6_FROM_S`] to the last window (the paper's fall is 9 %)...
pub const C6_MIN_FALL: f64 = 0.02;
/// ... while PD's changes by at most this fraction (the paper's, 1.5 %).
pub const C6_PD_FLAT: f64 = 0.02;
/// C7: the paper's ratio of tacit to PD vertical displacement.
pub const C7_PAPER_RATIO: f64 = 1.25;
/// C7: replicated within this of [`C7_PAPER_RATIO`].
pub const C7_TOLERANCE: f64 = 0.05;

fn q(name: &str, unit: &'static str, pd: Option<f64>, tacit: Option<f64>) -> Quantity {
    Quantity {
        name: name.to_string(),
        unit,
        pd,
        tacit,
        paper_pd: None,
        paper_tacit: None,
    }
}

fn cmp(name: &str, value: Option<f64>, paper: Option<f64>) -> Comparison {
    Comparison {
        name: name.to_string(),
        value,
        paper,
    }
}

fn not_measured(what: &str) -> (Verdict, String) {
    (
        Verdict::NotMeasured,
        format!("not measurable: {what} missing (the runs are too short)"),
    )
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b != 0.0 => Some(a / b),
        _ => None,
    }
}

/// Judges C1-C7 from the measures of a PD run and a tacit run.
pub fn evaluate(pd: &RunMeasures, tacit: &RunMeasures) -> Vec<Claim> {
    vec![
        c1(pd, tacit),
        c2(pd, tacit),
        c3(pd, tacit),
        c4(pd, tacit),
        c5(pd, tacit),
        c6(pd, tacit),
        c7(pd, tacit),
    ]
}

fn c1(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    let p = pd.last_cycle();
    let t = tacit.last_cycle();
    let pd_y = p.map(|c| c.vertical_displacement_m);
    let target = p.map(|c| c.target_vertical_m);
    let frac = ratio(pd_y, target);
    let (verdict, reason) = match (pd_y, target, frac) {
        (Some(y), Some(r), Some(f)) => {
            if f < C1_SHORT_FRACTION {
                (
                    Verdict::Replicated,
                    format!("PD's excursion {y:.4} m is {:.1} % of the target's {r:.4} m, below {:.0} %", 100.0 * f, 100.0 * C1_SHORT_FRACTION),
                )
            } else if f < 1.0 {
                (
                    Verdict::Partly,
                    format!("PD's excursion {y:.4} m is {:.1} % of the target's {r:.4} m: short, but by less than {:.0} %", 100.0 * f, 100.0 * (1.0 - C1_SHORT_FRACTION)),
                )
            } else {
                (
                    Verdict::NotReplicated,
                    format!("PD's excursion {y:.4} m reaches the target's {r:.4} m"),
                )
            }
        }
        _ => not_measured("a complete cycle"),
    };
    Claim {
        id: "C1",
        statement: "PD's endpoint path is bent by gravity and interaction torques; its vertical excursion falls short of the target's 0.4 m.",
        measure: "peak-to-peak endpoint y over the last complete cycle, against the target's; peak-to-peak x shows the bend",
        quantities: vec![
            q("vertical excursion", "m", pd_y, t.map(|c| c.vertical_displacement_m)),
            q("target vertical excursion", "m", target, t.map(|c| c.target_vertical_m)),
            q("horizontal excursion", "m", p.map(|c| c.horizontal_excursion_m), t.map(|c| c.horizontal_excursion_m)),
        ],
        comparisons: vec![cmp("PD excursion / target excursion", frac, None)],
        rule: format!(
            "replicated if PD's vertical excursion < {C1_SHORT_FRACTION} x the target's; partly if < 1 x; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

fn c2(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    let e_first = tacit.first_cycle().map(|c| c.rms_error_m);
    let e_last = tacit.last_cycle().map(|c| c.rms_error_m);
    let pd_first = pd.first_cycle().map(|c| c.rms_error_m);
    let pd_last = pd.last_cycle().map(|c| c.rms_error_m);
    let fall = ratio(e_last, e_first);
    let vs_pd = ratio(e_last, pd_last);
    let (verdict, reason) = match (fall, vs_pd) {
        (Some(f), Some(v)) => {
            let fell = f <= C2_FALL_FRACTION;
            let below = v <= C2_BELOW_PD_FRACTION;
            let text = format!(
                "tacit's last-cycle RMS error is {:.1} % of its first cycle's and {:.1} % of PD's last",
                100.0 * f,
                100.0 * v
            );
            if fell && below {
                (Verdict::Replicated, text)
            } else if v < 1.0 {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        _ => not_measured("a complete cycle"),
    };
    Claim {
        id: "C2",
        statement: "With tacit learning the endpoint path is corrected over time.",
        measure: "RMS of |x - r| per cycle: the first complete cycle against the last",
        quantities: vec![
            q("RMS error, first cycle", "m", pd_first, e_first),
            q("RMS error, last cycle", "m", pd_last, e_last),
        ],
        comparisons: vec![
            cmp("tacit last / tacit first", fall, None),
            cmp("tacit last / PD last", vs_pd, None),
        ],
        rule: format!(
            "replicated if tacit's last-cycle RMS error <= {C2_FALL_FRACTION} x its first cycle's and <= {C2_BELOW_PD_FRACTION} x PD's last; partly if it is below PD's last; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

fn c3(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    const JOINTS: [&str; 3] = ["shoulder", "elbow", "wrist"];
    let pi = pd.last.as_ref().map(|l| l.phase_intersections.clone());
    let ti = tacit.last.as_ref().map(|l| l.phase_intersections.clone());
    let n = pi
        .as_ref()
        .map(|v| v.len())
        .unwrap_or(0)
        .max(ti.as_ref().map(|v| v.len()).unwrap_or(0));
    let quantities = (0..n)
        .map(|i| {
            let name = format!(
                "{} (theta{}, thetadot{}) self-intersections",
                JOINTS.get(i).copied().unwrap_or("joint"),
                i + 1,
                i + 1
            );
            q(
                &name,
                "",
                pi.as_ref().and_then(|v| v.get(i)).map(|&c| c as f64),
                ti.as_ref().and_then(|v| v.get(i)).map(|&c| c as f64),
            )
        })
        .collect();
    let (verdict, reason) = match (&pi, &ti) {
        (Some(p), Some(t)) => {
            let tacit_clean = t.iter().all(|&c| c == 0);
            let pd_crossed = p.iter().any(|&c| c > 0);
            let (ps, ts): (usize, usize) = (p.iter().sum(), t.iter().sum());
            let text = format!(
                "self-intersections per joint: tacit {t:?} (total {ts}), PD {p:?} (total {ps})"
            );
            if tacit_clean && pd_crossed {
                (Verdict::Replicated, text)
            } else if tacit_clean || ts < ps {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        _ => not_measured("a complete cycle"),
    };
    Claim {
        id: "C3",
        statement: "Tacit joint phase portraits (angle vs. angular velocity) close into one loop per cycle; PD's do not.",
        measure: "self-intersections of each joint's (theta, thetadot) curve over the last complete cycle, closed; 0 = one clean loop",
        quantities,
        comparisons: Vec::new(),
        rule: "replicated if every tacit joint has 0 self-intersections and some PD joint has >= 1; partly if every tacit joint has 0 (PD too), or tacit has fewer in total than PD; otherwise not replicated".to_string(),
        verdict,
        reason,
    }
}

fn c4(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    let get = |m: &RunMeasures, se: bool| {
        m.last.as_ref().and_then(|l| {
            if se {
                l.align_shoulder_elbow
            } else {
                l.align_wrist_elbow
            }
        })
    };
    let (p_se, t_se) = (get(pd, true), get(tacit, true));
    let (p_we, t_we) = (get(pd, false), get(tacit, false));
    let r_se = ratio(t_se, p_se);
    let r_we = ratio(t_we, p_we);
    let (verdict, reason) = match (r_se, r_we) {
        (Some(a), Some(b)) => {
            let text = format!(
                "tacit's ratio is {:.1} % of PD's for shoulder-elbow and {:.1} % for wrist-elbow",
                100.0 * a,
                100.0 * b
            );
            if a <= C4_MARGIN && b <= C4_MARGIN {
                (Verdict::Replicated, text)
            } else if a < 1.0 || b < 1.0 {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        _ => not_measured("a complete cycle with torque variance"),
    };
    Claim {
        id: "C4",
        statement: "Tacit torque pairs (shoulder-elbow, wrist-elbow) are more aligned than PD's.",
        measure: "smaller / larger principal variance of the (tau_a, tau_b) cloud over the last complete cycle; 0 = on one line",
        quantities: vec![
            q("alignment ratio (tau1, tau2)", "", p_se, t_se),
            q("alignment ratio (tau3, tau2)", "", p_we, t_we),
        ],
        comparisons: vec![
            cmp("tacit / PD, shoulder-elbow", r_se, None),
            cmp("tacit / PD, wrist-elbow", r_we, None),
        ],
        rule: format!(
            "replicated if tacit's ratio <= {C4_MARGIN} x PD's for both pairs; partly if it is below PD's for at least one pair; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

fn c5(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    let p = pd.last_cycle().map(|c| c.shoulder_torque_p2p_nm);
    let t = tacit.last_cycle().map(|c| c.shoulder_torque_p2p_nm);
    let r = ratio(t, p);
    let (verdict, reason) = match r {
        Some(r) => {
            let text = format!(
                "tacit's shoulder torque peak-to-peak is {:.1} % of PD's",
                100.0 * r
            );
            if r <= C5_MUCH_SMALLER {
                (Verdict::Replicated, text)
            } else if r < 1.0 {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        None => not_measured("a complete cycle"),
    };
    Claim {
        id: "C5",
        statement: "Tacit shoulder torque amplitude is much smaller than PD's.",
        measure: "peak-to-peak tau1 over the last complete cycle",
        quantities: vec![q("shoulder torque peak-to-peak", "N m", p, t)],
        comparisons: vec![cmp("tacit / PD", r, None)],
        rule: format!(
            "replicated if tacit / PD <= {C5_MUCH_SMALLER}; partly if < 1; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

fn c6(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    let paper = |t: f64| PAPER_TABLE1.iter().find(|r| (r.0 - t).abs() < 1e-9);
    let e = |m: &RunMeasures, t: f64| m.cycle_ending_at(t).map(|c| c.energy_j);
    let p_from = e(pd, C6_FROM_S);
    let t_from = e(tacit, C6_FROM_S);
    let p_end = pd.last_cycle().map(|c| c.energy_j);
    let t_end = tacit.last_cycle().map(|c| c.energy_j);
    let end_time = tacit.last_cycle().map(|c| c.t_end);
    let end_label = end_time.map_or("last window".to_string(), |t| {
        format!("E, window ending at {t} s")
    });
    let mut q_from = q(
        &format!("E, window ending at {C6_FROM_S} s"),
        "J",
        p_from,
        t_from,
    );
    if let Some(r) = paper(C6_FROM_S) {
        (q_from.paper_pd, q_from.paper_tacit) = (Some(r.1), Some(r.2));
    }
    let mut q_end = q(&end_label, "J", p_end, t_end);
    if let Some(r) = end_time.and_then(paper) {
        (q_end.paper_pd, q_end.paper_tacit) = (Some(r.1), Some(r.2));
    }
    let tacit_change = ratio(t_end, t_from).map(|r| r - 1.0);
    let pd_change = ratio(p_end, p_from).map(|r| r - 1.0);
    let end_vs_pd = ratio(t_end, p_end);
    let (verdict, reason) = match (tacit_change, pd_change, end_vs_pd) {
        (Some(tc), Some(pc), Some(v)) => {
            let below = v < 1.0;
            let falls = tc <= -C6_MIN_FALL;
            let flat = pc.abs() <= C6_PD_FLAT;
            let text = format!(
                "tacit ends at {:.1} % of PD's ({}); tacit changes {:+.2} % from {C6_FROM_S} s to the end ({}); PD changes {:+.2} % ({})",
                100.0 * v,
                if below { "below" } else { "not below" },
                100.0 * tc,
                if falls { "falls" } else { "does not fall enough" },
                100.0 * pc,
                if flat { "flat" } else { "not flat" },
            );
            if below && falls && flat {
                (Verdict::Replicated, text)
            } else if below || falls {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        _ => not_measured(&format!("the window ending at {C6_FROM_S} s")),
    };
    let paper_fall = paper(C6_FROM_S)
        .zip(paper(60.0))
        .map(|(a, b)| b.2 / a.2 - 1.0);
    let paper_pd = paper(C6_FROM_S)
        .zip(paper(60.0))
        .map(|(a, b)| b.1 / a.1 - 1.0);
    Claim {
        id: "C6",
        statement: "Tacit energy per cycle falls over the 60 s and ends below PD's, which stays flat.",
        measure: "E = 2 pi sum_i integral |tau_i thetadot_i| dt per 2-s window (Table I), from the window ending at 10 s to the last",
        quantities: vec![q_from, q_end],
        comparisons: vec![
            cmp("tacit change from 10 s to the end", tacit_change, paper_fall),
            cmp("PD change from 10 s to the end", pd_change, paper_pd),
            cmp("tacit / PD, last window", end_vs_pd, paper(60.0).map(|r| r.2 / r.1)),
        ],
        rule: format!(
            "replicated if (a) tacit's last-window E < PD's, (b) tacit's E falls by >= {:.0} % from the window ending at {C6_FROM_S} s to the last, and (c) PD's changes by at most {:.0} %; partly if (a) or (b) holds; otherwise not replicated",
            100.0 * C6_MIN_FALL,
            100.0 * C6_PD_FLAT
        ),
        verdict,
        reason,
    }
}

fn c7(pd: &RunMeasures, tacit: &RunMeasures) -> Claim {
    let p = pd.last_cycle().map(|c| c.vertical_displacement_m);
    let t = tacit.last_cycle().map(|c| c.vertical_displacement_m);
    let r = ratio(t, p);
    let (verdict, reason) = match r {
        Some(r) => {
            let text =
                format!("tacit / PD vertical displacement = {r:.3} (paper: {C7_PAPER_RATIO})");
            if (r - C7_PAPER_RATIO).abs() <= C7_TOLERANCE {
                (Verdict::Replicated, text)
            } else if r > 1.0 {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        None => not_measured("a complete cycle"),
    };
    Claim {
        id: "C7",
        statement: "Tacit vertical displacement is about 25 % longer than PD's.",
        measure: "peak-to-peak endpoint y over the last complete cycle, tacit over PD",
        quantities: vec![q("vertical displacement", "m", p, t)],
        comparisons: vec![cmp("tacit / PD", r, Some(C7_PAPER_RATIO))],
        rule: format!(
            "replicated if tacit / PD is within {C7_PAPER_RATIO} +- {C7_TOLERANCE}; partly if > 1; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

// ---------------------------------------------------------------------------
// Formatting
// ---------------------------------------------------------------------------

/// A dimensionless number as printed: an integer as such, 4 decimals, or 3
/// significant digits in scientific notation below 0.001.
pub fn format_number(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e9 {
        format!("{x:.0}")
    } else if x.abs() < 1e-3 {
        format!("{x:.2e}")
    } else {
        format!("{x:.4}")
    }
}

/// A number as printed in the tables, with the precision its unit deserves.
pub fn format_value(v: Option<f64>, unit: &str) -> String {
    match v {
        None => "-".to_string(),
        Some(x) => match unit {
            "" => format_number(x),
            "J" => format!("{x:.2} J"),
            u => format!("{x:.4} {u}"),
        },
    }
}

fn format_ratio(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| {
        if x != 0.0 && x.abs() < 1e-3 {
            format!("{x:.2e}")
        } else {
            format!("{x:.3}")
        }
    })
}

/// One table cell listing a claim's values for one side.
fn cell(claim: &Claim, pick: impl Fn(&Quantity) -> Option<f64>) -> String {
    claim
        .quantities
        .iter()
        .map(|q| format!("{}: {}", q.name, format_value(pick(q), q.unit)))
        .collect::<Vec<_>>()
        .join("<br>")
}

fn paper_cell(claim: &Claim) -> String {
    let mut parts = Vec::new();
    for q in &claim.quantities {
        if q.paper_pd.is_some() || q.paper_tacit.is_some() {
            parts.push(format!(
                "{}: PD {}, tacit {}",
                q.name,
                format_value(q.paper_pd, q.unit),
                format_value(q.paper_tacit, q.unit)
            ));
        }
    }
    for c in &claim.comparisons {
        if c.paper.is_some() {
            parts.push(format!("{}: {}", c.name, format_ratio(c.paper)));
        }
    }
    if parts.is_empty() {
        "(no number)".to_string()
    } else {
        parts.join("<br>")
    }
}

/// The summary table of the claims, as Markdown.
pub fn markdown_table(claims: &[Claim]) -> String {
    let mut s = String::from("| claim | the paper says | PD | tacit | paper's numbers | verdict |\n|---|---|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | **{}** |",
            c.id,
            c.statement,
            cell(c, |q| q.pd),
            cell(c, |q| q.tacit),
            paper_cell(c),
            c.verdict
        );
    }
    s
}

/// claims.md: the summary table, then each claim's measure, comparisons,
/// rule and reason.
pub fn markdown(claims: &[Claim]) -> String {
    let mut s = String::from("# Claims C1-C7: measured and judged\n\n");
    s += "Each verdict is computed by `src/claims.rs` from the numbers below by the rule printed \
          with it; none is set by hand. Measures are taken on the last complete 2-s cycle unless \
          said otherwise (SPEC.md section 5). Verdicts: **replicated** (the rule holds in full), \
          **partly** (the effect goes the paper's way but falls short), **not replicated** (absent \
          or reversed), **not measured** (the runs are too short).\n\n";
    s += &markdown_table(claims);
    for c in claims {
        let _ = write!(
            s,
            "\n## {}: {}\n\n*The paper:* {}\n\n*Measure:* {}.\n\n",
            c.id, c.verdict, c.statement, c.measure
        );
        s += "| quantity | PD | tacit | paper PD | paper tacit |\n|---|---|---|---|---|\n";
        for q in &c.quantities {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                q.name,
                format_value(q.pd, q.unit),
                format_value(q.tacit, q.unit),
                format_value(q.paper_pd, q.unit),
                format_value(q.paper_tacit, q.unit)
            );
        }
        if !c.comparisons.is_empty() {
            s += "\n| comparison | measured | paper |\n|---|---|---|\n";
            for k in &c.comparisons {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} |",
                    k.name,
                    format_ratio(k.value),
                    format_ratio(k.paper)
                );
            }
        }
        let _ = write!(
            s,
            "\n*Rule:* {}.\n\n*Result:* {} ({}).\n",
            c.rule, c.verdict, c.reason
        );
    }
    s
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
    fn peak_to_peak_of_a_sine() {
        let a = 0.37;
        let v: Vec<f64> = (0..2000)
            .map(|k| 1.5 + a * (2.0 * PI * k as f64 / 2000.0).sin())
            .collect();
        assert_abs_diff_eq!(peak_to_peak(&v), 2.0 * a, epsilon = 1e-9);
        assert_abs_diff_eq!(vertical_displacement(&v), 2.0 * a, epsilon = 1e-9);
        assert!(peak_to_peak(&[]).is_nan());
    }

    #[test]
    fn rms_error_of_known_offsets() {
        let n = 100;
        let x = vec![0.3; n];
        let y = vec![-0.3; n];
        let tx = vec![0.0; n];
        let ty = vec![0.1; n];
        // |(0.3, -0.4)| = 0.5 everywhere.
        assert_abs_diff_eq!(rms_tracking_error(&x, &y, &tx, &ty), 0.5, epsilon = 1e-12);
    }

    #[test]
    fn energy_of_constant_power() {
        // tau * omega = -2 W on one joint for 2 s at 1 ms: E = 2 pi * 4 J.
        let tau = vec![1.0; 2000];
        let omega = vec![-2.0; 2000];
        assert_abs_diff_eq!(energy(&[&tau], &[&omega], 0.001), 8.0 * PI, epsilon = 1e-9);
    }

    #[test]
    fn windows_and_decimation() {
        assert_eq!(windows(4500, 2000), vec![0..2000, 2000..4000]);
        assert!(windows(10, 0).is_empty());
        let v: Vec<usize> = (0..10).collect();
        assert_eq!(decimate(&v, 5), vec![0, 2, 4, 6, 8]);
        assert_eq!(decimate(&v, 4), vec![0, 3, 6, 9]);
        assert_eq!(decimate(&v, 20), v);
    }

    /// A synthetic 3-joint run: a vertical sine of amplitude `amp` (m)
    /// around (0.3, -0.3), joint curves circles (or figure eights for
    /// `eight`), torques `tau1 = torque_amp sin`, `tau2 = 0.5 tau1 + spread
    /// cos`; with `learns`, a horizontal offset of 0.05 m decays with a 1-s
    /// time constant.
    fn synthetic(
        amp: f64,
        eight: bool,
        torque_amp: f64,
        spread: f64,
        learns: bool,
        seconds: f64,
    ) -> Series {
        let dt = 0.001;
        let n = (seconds / dt).round() as usize;
        let mut s = Series {
            t: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            target_x: Vec::new(),
            target_y: Vec::new(),
            theta: vec![Vec::new(); 3],
            omega: vec![Vec::new(); 3],
            tau: vec![Vec::new(); 3],
        };
        for k in 0..n {
            let t = k as f64 * dt;
            let ph = PI * (t + 0.5 * dt); // 0.5 Hz, off the symmetric points
            s.t.push(t);
            s.x.push(if learns { 0.3 + 0.05 * (-t).exp() } else { 0.3 });
            s.y.push(-0.3 - amp * ph.sin());
            s.target_x.push(0.3);
            s.target_y.push(-0.3 - 0.2 * ph.sin());
            for i in 0..3 {
                s.theta[i].push(ph.sin());
                s.omega[i].push(if eight { (2.0 * ph).sin() } else { ph.cos() });
            }
            let tau1 = torque_amp * ph.sin();
            s.tau[0].push(tau1);
            s.tau[1].push(0.5 * tau1 + spread * ph.cos());
            s.tau[2].push(0.2 * tau1 + spread * ph.cos());
        }
        s
    }

    #[test]
    fn claims_on_a_synthetic_pair() {
        // PD: short excursion, figure-eight portraits, loose torque pairs,
        // large shoulder torque. Tacit: the paper's picture.
        let pd = RunMeasures::new(&synthetic(0.16, true, 1.0, 0.3, false, 12.0), 2000, 0.001);
        let tacit = RunMeasures::new(&synthetic(0.2, false, 0.4, 0.01, true, 12.0), 2000, 0.001);
        assert_eq!(pd.cycles.len(), 6);
        assert_abs_diff_eq!(pd.cycles[5].t_end, 12.0, epsilon = 1e-9);
        assert_eq!(pd.last.as_ref().unwrap().phase_intersections, vec![1, 1, 1]);
        assert_eq!(
            tacit.last.as_ref().unwrap().phase_intersections,
            vec![0, 0, 0]
        );
        let claims = evaluate(&pd, &tacit);
        let v: Vec<(&str, Verdict)> = claims.iter().map(|c| (c.id, c.verdict)).collect();
        assert_eq!(v[0], ("C1", Verdict::Replicated), "{}", claims[0].reason);
        // Tacit's offset decays, PD's amplitude error stays.
        assert_eq!(v[1], ("C2", Verdict::Replicated), "{}", claims[1].reason);
        assert_eq!(v[2], ("C3", Verdict::Replicated));
        assert_eq!(v[3], ("C4", Verdict::Replicated));
        assert_eq!(v[4], ("C5", Verdict::Replicated));
        // 0.2 / 0.16 = 1.25 exactly.
        assert_eq!(v[6], ("C7", Verdict::Replicated), "{}", claims[6].reason);
        // Energy: synthetic omega/tau are stationary, so tacit does not fall.
        assert_eq!(v[5].0, "C6");
        assert_eq!(v[5].1, Verdict::Partly, "{}", claims[5].reason);
        let md = markdown(&claims);
        for c in &claims {
            assert!(md.contains(&c.rule), "claims.md prints every rule");
        }
        // Swapped roles reverse the verdicts.
        let rev = evaluate(&tacit, &pd);
        assert_eq!(rev[6].verdict, Verdict::NotReplicated);
        assert_eq!(rev[4].verdict, Verdict::NotReplicated);
        assert_eq!(rev[2].verdict, Verdict::NotReplicated);
        assert_eq!(rev[1].verdict, Verdict::NotReplicated);
        assert_eq!(rev[0].verdict, Verdict::NotReplicated);
    }

    #[test]
    fn short_runs_are_not_measured() {
        let pd = RunMeasures::new(&synthetic(0.16, true, 1.0, 0.3, false, 1.0), 2000, 0.001);
        let tacit = RunMeasures::new(&synthetic(0.2, false, 0.4, 0.01, true, 1.0), 2000, 0.001);
        assert!(pd.cycles.is_empty() && pd.last.is_none());
        for c in evaluate(&pd, &tacit) {
            assert_eq!(c.verdict, Verdict::NotMeasured, "{}", c.id);
        }
        // A 4-s run has cycles but no window ending at 10 s.
        let pd = RunMeasures::new(&synthetic(0.16, true, 1.0, 0.3, false, 4.0), 2000, 0.001);
        let tacit = RunMeasures::new(&synthetic(0.2, false, 0.4, 0.01, true, 4.0), 2000, 0.001);
        let c = evaluate(&pd, &tacit);
        assert_eq!(c[5].verdict, Verdict::NotMeasured);
        assert_eq!(c[0].verdict, Verdict::Replicated);
    }
}
