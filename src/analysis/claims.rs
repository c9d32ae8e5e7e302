//! The paper's claims C1-C7 (docs/model.md section 1) turned into numbers
//! (section 5, [`super::measures`]), and a verdict for each computed from
//! those numbers by a rule written here, beside the claim, and printed with
//! it. The rules' thresholds are in [`crate::paper::thresholds`].
//!
//! The paper's own numbers enter only as a comparison column, never into a
//! verdict except where the claim itself is a number (C7's "25 % longer").

use serde::Serialize;

use super::measures::RunMeasures;
use crate::paper::thresholds::*;
use crate::paper::{self, DISPLACEMENT_RATIO};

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

/// a / b, when both are measured and b is not 0: how every tacit/PD
/// comparison of the claims, their margins and the assessment is taken.
pub(crate) fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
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
    let paper = paper::table1_at;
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
                format!("tacit / PD vertical displacement = {r:.3} (paper: {DISPLACEMENT_RATIO})");
            if (r - DISPLACEMENT_RATIO).abs() <= C7_TOLERANCE {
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
        comparisons: vec![cmp("tacit / PD", r, Some(DISPLACEMENT_RATIO))],
        rule: format!(
            "replicated if tacit / PD is within {DISPLACEMENT_RATIO} +- {C7_TOLERANCE}; partly if > 1; otherwise not replicated"
        ),
        verdict,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::series::Series;
    use approx::assert_abs_diff_eq;
    use std::f64::consts::PI;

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
