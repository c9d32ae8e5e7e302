//! C1-C7 judged on synthetic runs.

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
    // A 10-s run's last window is the one ending at 10 s: C6 has no change
    // to measure (it compared the window with itself, "partly").
    let pd = RunMeasures::new(&synthetic(0.16, true, 1.0, 0.3, false, 10.0), 2000, 0.001);
    let tacit = RunMeasures::new(&synthetic(0.2, false, 0.4, 0.01, true, 10.0), 2000, 0.001);
    let c = evaluate(&pd, &tacit);
    assert_eq!(c[5].verdict, Verdict::NotMeasured, "{}", c[5].reason);
    assert!(c[5].reason.contains("after the one ending at 10 s"));
    assert_eq!(c[1].verdict, Verdict::Replicated, "{}", c[1].reason);
    // One complete cycle (3 s): C2's first cycle is its last.
    let pd = RunMeasures::new(&synthetic(0.16, true, 1.0, 0.3, false, 3.0), 2000, 0.001);
    let tacit = RunMeasures::new(&synthetic(0.2, false, 0.4, 0.01, true, 3.0), 2000, 0.001);
    let c = evaluate(&pd, &tacit);
    assert_eq!(c[1].verdict, Verdict::NotMeasured, "{}", c[1].reason);
    assert_eq!(c[0].verdict, Verdict::Replicated);
}
