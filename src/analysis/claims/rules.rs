//! The rules of C1-C7: each claim's measures, verdict and texts, for a
//! learner against a baseline named by their labels.

use super::{ratio, Claim, Comparison, Quantity, Verdict};
use crate::analysis::measures::RunMeasures;
use crate::config::laws::Law;
use crate::paper::thresholds::*;
use crate::paper::{self, DISPLACEMENT_RATIO};

/// The two runs a claim compares: the baseline's and the learner's
/// measures, and their laws.
pub(super) struct Sides<'a> {
    pub(super) laws: [Law; 2],
    pub(super) b: &'a RunMeasures,
    pub(super) l: &'a RunMeasures,
}

impl Sides<'_> {
    /// The baseline's and the learner's labels ("PD", "tacit").
    fn labels(&self) -> (&'static str, &'static str) {
        (self.laws[0].label(), self.laws[1].label())
    }

    /// A quantity of both runs.
    fn q(&self, name: &str, unit: &'static str, b: Option<f64>, l: Option<f64>) -> Quantity {
        Quantity {
            name: name.to_string(),
            unit,
            laws: self.laws,
            baseline: b,
            learner: l,
            paper_pd: None,
            paper_tacit: None,
        }
    }
}

fn cmp(name: &str, value: Option<f64>, paper: Option<f64>) -> Comparison {
    Comparison {
        name: name.to_string(),
        value,
        paper,
    }
}

/// The verdict of a claim whose measure needs `what`, a window the runs
/// lack: never judged, and the reason says which window.
fn not_measured(what: &str) -> (Verdict, String) {
    (
        Verdict::NotMeasured,
        format!("no {what}: the runs are too short"),
    )
}

pub(super) fn c1(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, _) = x.labels();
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
                    format!("{base}'s excursion {y:.4} m is {:.1} % of the target's {r:.4} m, below {:.0} %", 100.0 * f, 100.0 * C1_SHORT_FRACTION),
                )
            } else if f < 1.0 {
                (
                    Verdict::Partly,
                    format!("{base}'s excursion {y:.4} m is {:.1} % of the target's {r:.4} m: short, but by less than {:.0} %", 100.0 * f, 100.0 * (1.0 - C1_SHORT_FRACTION)),
                )
            } else {
                (
                    Verdict::NotReplicated,
                    format!("{base}'s excursion {y:.4} m reaches the target's {r:.4} m"),
                )
            }
        }
        _ => not_measured("complete cycle"),
    };
    Claim {
        id: "C1",
        statement: "PD's endpoint path is bent by gravity and interaction torques; its vertical excursion falls short of the target's 0.4 m.",
        measure: "peak-to-peak endpoint y over the last complete cycle, against the target's; peak-to-peak x shows the bend".into(),
        quantities: vec![
            x.q("vertical excursion", "m", pd_y, t.map(|c| c.vertical_displacement_m)),
            x.q("target vertical excursion", "m", target, t.map(|c| c.target_vertical_m)),
            x.q("horizontal excursion", "m", p.map(|c| c.horizontal_excursion_m), t.map(|c| c.horizontal_excursion_m)),
        ],
        comparisons: vec![cmp(&format!("{base} excursion / target excursion"), frac, None)],
        rule: format!(
            "replicated if {base}'s vertical excursion < {C1_SHORT_FRACTION} x the target's; partly if < 1 x; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

pub(super) fn c2(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, learner) = x.labels();
    let e_first = tacit.first_cycle().map(|c| c.rms_error_m);
    let e_last = tacit.last_cycle().map(|c| c.rms_error_m);
    let pd_first = pd.first_cycle().map(|c| c.rms_error_m);
    let pd_last = pd.last_cycle().map(|c| c.rms_error_m);
    // With one cycle the first is the last: no change over time to judge.
    let fall = ratio(e_last, e_first).filter(|_| tacit.cycles.len() >= 2);
    let vs_pd = ratio(e_last, pd_last);
    let (verdict, reason) = match (fall, vs_pd) {
        (Some(f), Some(v)) => {
            let fell = f <= C2_FALL_FRACTION;
            let below = v <= C2_BELOW_PD_FRACTION;
            let text = format!(
                "{learner}'s last-cycle RMS error is {:.1} % of its first cycle's and {:.1} % of {base}'s last",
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
        _ => not_measured("second complete cycle (the first cycle is the last)"),
    };
    Claim {
        id: "C2",
        statement: "With tacit learning the endpoint path is corrected over time.",
        measure: "RMS of |x - r| per cycle: the first complete cycle against the last".into(),
        quantities: vec![
            x.q("RMS error, first cycle", "m", pd_first, e_first),
            x.q("RMS error, last cycle", "m", pd_last, e_last),
        ],
        comparisons: vec![
            cmp(&format!("{learner} last / {learner} first"), fall, None),
            cmp(&format!("{learner} last / {base} last"), vs_pd, None),
        ],
        rule: format!(
            "replicated if {learner}'s last-cycle RMS error <= {C2_FALL_FRACTION} x its first cycle's and <= {C2_BELOW_PD_FRACTION} x {base}'s last; partly if it is below {base}'s last; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

pub(super) fn c3(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, learner) = x.labels();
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
            x.q(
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
                "self-intersections per joint: {learner} {t:?} (total {ts}), {base} {p:?} (total {ps})"
            );
            if tacit_clean && pd_crossed {
                (Verdict::Replicated, text)
            } else if tacit_clean || ts < ps {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        _ => not_measured("complete cycle"),
    };
    Claim {
        id: "C3",
        statement: "Tacit joint phase portraits (angle vs. angular velocity) close into one loop per cycle; PD's do not.",
        measure: "self-intersections of each joint's (theta, thetadot) curve over the last complete cycle, closed; 0 = one clean loop".into(),
        quantities,
        comparisons: Vec::new(),
        rule: format!("replicated if every {learner} joint has 0 self-intersections and some {base} joint has >= 1; partly if every {learner} joint has 0 ({base} too), or {learner} has fewer in total than {base}; otherwise not replicated"),
        verdict,
        reason,
    }
}

pub(super) fn c4(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, learner) = x.labels();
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
                "{learner}'s ratio is {:.1} % of {base}'s for shoulder-elbow and {:.1} % for wrist-elbow",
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
        _ => not_measured("complete cycle with torque variance"),
    };
    Claim {
        id: "C4",
        statement: "Tacit torque pairs (shoulder-elbow, wrist-elbow) are more aligned than PD's.",
        measure: "smaller / larger principal variance of the (tau_a, tau_b) cloud over the last complete cycle; 0 = on one line".into(),
        quantities: vec![
            x.q("alignment ratio (tau1, tau2)", "", p_se, t_se),
            x.q("alignment ratio (tau3, tau2)", "", p_we, t_we),
        ],
        comparisons: vec![
            cmp(&format!("{learner} / {base}, shoulder-elbow"), r_se, None),
            cmp(&format!("{learner} / {base}, wrist-elbow"), r_we, None),
        ],
        rule: format!(
            "replicated if {learner}'s ratio <= {C4_MARGIN} x {base}'s for both pairs; partly if it is below {base}'s for at least one pair; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

pub(super) fn c5(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, learner) = x.labels();
    let p = pd.last_cycle().map(|c| c.shoulder_torque_p2p_nm);
    let t = tacit.last_cycle().map(|c| c.shoulder_torque_p2p_nm);
    let r = ratio(t, p);
    let (verdict, reason) = match r {
        Some(r) => {
            let text = format!(
                "{learner}'s shoulder torque peak-to-peak is {:.1} % of {base}'s",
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
        None => not_measured("complete cycle"),
    };
    Claim {
        id: "C5",
        statement: "Tacit shoulder torque amplitude is much smaller than PD's.",
        measure: "peak-to-peak tau1 over the last complete cycle".into(),
        quantities: vec![x.q("shoulder torque peak-to-peak", "N m", p, t)],
        comparisons: vec![cmp(&format!("{learner} / {base}"), r, None)],
        rule: format!(
            "replicated if {learner} / {base} <= {C5_MUCH_SMALLER}; partly if < 1; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

pub(super) fn c6(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, learner) = x.labels();
    let paper = paper::table1_at;
    let e = |m: &RunMeasures, t: f64| m.cycle_ending_at(t).map(|c| c.energy_j);
    let p_from = e(pd, C6_FROM_S);
    let t_from = e(tacit, C6_FROM_S);
    // The last window, if it ends after the one ending at C6_FROM_S: a run
    // that ends there has no change to measure (never the window against
    // itself).
    let after = |m: &RunMeasures| {
        m.last_cycle()
            .filter(|c| c.t_end > C6_FROM_S + 0.5 * m.dt)
            .map(|c| (c.t_end, c.energy_j))
    };
    let p_end = after(pd).map(|c| c.1);
    let t_end = after(tacit).map(|c| c.1);
    let end_time = after(tacit).map(|c| c.0);
    let end_label = end_time.map_or(format!("E, last window after {C6_FROM_S} s"), |t| {
        format!("E, window ending at {t} s")
    });
    let mut q_from = x.q(
        &format!("E, window ending at {C6_FROM_S} s"),
        "J",
        p_from,
        t_from,
    );
    if let Some(r) = paper(C6_FROM_S) {
        (q_from.paper_pd, q_from.paper_tacit) = (Some(r.1), Some(r.2));
    }
    let mut q_end = x.q(&end_label, "J", p_end, t_end);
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
                "{learner} ends at {:.1} % of {base}'s ({}); {learner} changes {:+.2} % from {C6_FROM_S} s to the end ({}); {base} changes {:+.2} % ({})",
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
        _ if p_from.is_none() || t_from.is_none() => {
            not_measured(&format!("window ending at {C6_FROM_S} s"))
        }
        _ if p_end.is_none() || t_end.is_none() => {
            not_measured(&format!("window after the one ending at {C6_FROM_S} s"))
        }
        _ => (
            Verdict::NotMeasured,
            "an energy of 0 J: the changes and the ratio are undefined".to_string(),
        ),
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
        measure: "E = 2 pi sum_i integral |tau_i thetadot_i| dt per 2-s window (Table I), from the window ending at 10 s to the last".into(),
        quantities: vec![q_from, q_end],
        comparisons: vec![
            cmp(&format!("{learner} change from 10 s to the end"), tacit_change, paper_fall),
            cmp(&format!("{base} change from 10 s to the end"), pd_change, paper_pd),
            cmp(&format!("{learner} / {base}, last window"), end_vs_pd, paper(60.0).map(|r| r.2 / r.1)),
        ],
        rule: format!(
            "replicated if (a) {learner}'s last-window E < {base}'s, (b) {learner}'s E falls by >= {:.0} % from the window ending at {C6_FROM_S} s to the last, and (c) {base}'s changes by at most {:.0} %; partly if (a) or (b) holds; otherwise not replicated",
            100.0 * C6_MIN_FALL,
            100.0 * C6_PD_FLAT
        ),
        verdict,
        reason,
    }
}

pub(super) fn c7(x: &Sides<'_>) -> Claim {
    let (pd, tacit) = (x.b, x.l);
    let (base, learner) = x.labels();
    let p = pd.last_cycle().map(|c| c.vertical_displacement_m);
    let t = tacit.last_cycle().map(|c| c.vertical_displacement_m);
    let r = ratio(t, p);
    let (verdict, reason) = match r {
        Some(r) => {
            let text = format!(
                "{learner} / {base} vertical displacement = {r:.3} (paper: {DISPLACEMENT_RATIO})"
            );
            if (r - DISPLACEMENT_RATIO).abs() <= C7_TOLERANCE {
                (Verdict::Replicated, text)
            } else if r > 1.0 {
                (Verdict::Partly, text)
            } else {
                (Verdict::NotReplicated, text)
            }
        }
        None => not_measured("complete cycle"),
    };
    Claim {
        id: "C7",
        statement: "Tacit vertical displacement is about 25 % longer than PD's.",
        measure: format!("peak-to-peak endpoint y over the last complete cycle, {learner} over {base}"),
        quantities: vec![x.q("vertical displacement", "m", p, t)],
        comparisons: vec![cmp(&format!("{learner} / {base}"), r, Some(DISPLACEMENT_RATIO))],
        rule: format!(
            "replicated if {learner} / {base} is within {DISPLACEMENT_RATIO} +- {C7_TOLERANCE}; partly if > 1; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}
