//! The credibility levels and the phenomenon of an [`Assessment`] as
//! markdown: the sections assessment.md gives them after its summary.

use std::fmt::Write as _;

use super::format::format_percent as pct;
use crate::analysis::impedance::Impedance;
use crate::analysis::learning::CycleLearning;
use crate::study::assess::Assessment;
use crate::study::credibility::Credibility;
use crate::study::criteria::rules;

/// One of a cycle's phenomenon measures.
type Measure = fn(&CycleLearning) -> f64;

use super::format::yes_or_bold_no as yes;

/// A damping ratio as printed: 3 decimals, "unstable" below zero.
fn zeta(z: f64) -> String {
    if z == f64::NEG_INFINITY {
        "unstable".into()
    } else {
        format!("{z:.3}")
    }
}

/// The modes of one posture: `1.23 Hz (0.310)`, a mode that does not
/// oscillate as `real, 4.5 1/s`.
fn modes(z: &Impedance, with_gravity: bool) -> String {
    let m = if with_gravity {
        &z.modes_with_gravity
    } else {
        &z.modes
    };
    m.iter()
        .map(|m| match m.damping_ratio {
            Some(d) => format!("{:.2} Hz ({d:.3})", m.natural_hz),
            None => format!("real, {:.3} 1/s", m.decay_per_s),
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn posture(z: &Impedance) -> String {
    z.posture_deg
        .iter()
        .map(|d| format!("{d:.1}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The levels' summary rows (a, b, c and the phenomenon) for the
/// assessment's property table.
pub fn level_rows(a: &Assessment) -> String {
    let mut s = String::new();
    let why = |f: &dyn Fn(&Credibility) -> String| match &a.credibility {
        Ok(c) => f(c),
        Err(e) => format!("not measured: {e}"),
    };
    let _ = writeln!(
        s,
        "| level a: range and tracking | {} | as `plausible` |",
        yes(a.level_range)
    );
    let _ = writeln!(
        s,
        "| level b: learning settles | {} | {} |",
        yes(a.level_settles),
        why(&|c| {
            let st = &c.settling;
            format!(
                "at {} s against the mean of the last {} cycles of a {} s run: {}; plausible at \
                 the end: {} (rule: E within {:.0} %, RMS error within {:.0} % + {} mm)",
                st.at_s,
                rules::SETTLED_CYCLES,
                st.duration_s,
                st.checks
                    .iter()
                    .map(|k| format!(
                        "{} E {:+.1} %, RMS error {:.4} m against {:.4} m",
                        k.controller,
                        100.0 * k.energy_change,
                        k.rms_at_m,
                        k.rms_settled_m
                    ))
                    .collect::<Vec<_>>()
                    .join("; "),
                yes(st.plausibility_at_end.plausible),
                100.0 * rules::SETTLE_ENERGY_CHANGE,
                100.0 * rules::SETTLE_RMS_FRACTION,
                1000.0 * rules::SETTLE_RMS_FLOOR_M,
            )
        })
    );
    let _ = writeln!(
        s,
        "| level c: impedance damped | {} | {} |",
        yes(a.level_damped),
        why(&|c| format!(
            "least damping ratio of the linearised closed loop {} with gravity's stiffness, {} \
             without (rule: at least {} at the start posture and at both mean postures)",
            zeta(c.damping.least),
            zeta(c.damping.least_without_gravity),
            rules::MIN_DAMPING_RATIO
        ))
    );
    let _ = writeln!(
        s,
        "| phenomenon P1-P3 | {} | {} |",
        yes(a.phenomenon),
        why(&|c| c
            .phenomenon
            .criteria
            .iter()
            .map(|k| format!("{} {}", k.id, if k.holds { "holds" } else { "fails" }))
            .collect::<Vec<_>>()
            .join(", "))
    );
    s
}

/// The sections on levels b and c and the phenomenon, headings at level
/// `h` + 1.
pub fn credibility_sections(a: &Assessment, h: usize) -> String {
    let hh = "#".repeat(h + 1);
    let mut s = String::new();
    let c = match &a.credibility {
        Ok(c) => c,
        Err(e) => {
            let _ = writeln!(
                s,
                "{hh} Credibility levels and the phenomenon\n\nNot measured: {e}\n"
            );
            return s;
        }
    };
    impedance_section(&mut s, c, &hh);
    phenomenon_section(&mut s, c, &hh);
    s.push('\n');
    s
}

/// Level c: the linearised loop's stiffness, viscosity and modes at the
/// start posture and at each run's mean posture.
fn impedance_section(s: &mut String, c: &Credibility, hh: &str) {
    let d = &c.damping;
    let _ = writeln!(
        s,
        "{hh} Impedance (level c)\n\nEq. (1)'s feedback linearised: joint stiffness K = k JᵀJ + \
         A, viscosity B, the arm's mass matrix; each mode as natural frequency (damping ratio). \
         Published human values are in docs/fidelity.md.\n\n\
         | posture | angles (deg) | K diagonal (N m/rad) | B (N m s/rad) | modes with gravity's stiffness | modes without |\n|---|---|---|---|---|---|"
    );
    for (name, z) in [
        ("start", &d.start),
        ("PD's mean, last cycle", &d.pd_mean),
        ("tacit's mean, last cycle", &d.tacit_mean),
    ] {
        let diag: Vec<String> = (0..z.stiffness_nm_per_rad.len())
            .map(|i| format!("{:.3}", z.stiffness_nm_per_rad[i][i]))
            .collect();
        let b: Vec<String> = z
            .viscosity_nms_per_rad
            .iter()
            .map(|b| format!("{b:.4}"))
            .collect();
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} |",
            posture(z),
            diag.join(", "),
            b.join(", "),
            modes(z, true),
            modes(z, false)
        );
    }
}

/// The phenomenon's criteria and measures, C8's readings and the feedback
/// share's definitions.
fn phenomenon_section(s: &mut String, c: &Credibility, hh: &str) {
    let p = &c.phenomenon;
    let _ = writeln!(
        s,
        "\n{hh} The phenomenon\n\nRules fixed in docs/model.md section 5 before any search; the \
         values at the end of the configuration's run ({} s).\n\n| criterion | rule | value | holds |\n|---|---|---:|---|",
        c.settling.at_s
    );
    for k in &p.criteria {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {} |",
            k.id,
            k.rule,
            k.value,
            yes(k.holds)
        );
    }
    let _ = writeln!(
        s,
        "\n| measure | PD, last cycle | tacit, first cycle | tacit, last cycle | tacit, settled |\n|---|---:|---:|---:|---:|"
    );
    let rows: [(&str, Measure); 6] = [
        ("path bend (max distance from the line / excursion)", |c| {
            c.path_curvature
        }),
        ("learned torque within the cycle (p2p over u's p2p)", |c| {
            c.learned_dynamic
        }),
        (
            "learned torque's cycle mean (sum of abs over u's p2p)",
            |c| c.learned_static,
        ),
        ("energy of the cycle-mean torque on the motion / E", |c| {
            c.static_energy_fraction
        }),
        ("power of the learned mean / tacit's power", |c| {
            c.learned_static_power
        }),
        ("power of the learned variation / tacit's power", |c| {
            c.learned_dynamic_power
        }),
    ];
    for (name, f) in rows {
        let _ = writeln!(
            s,
            "| {name} | {:.3} | {:.3} | {:.3} | {:.3} |",
            f(&p.pd),
            f(&p.tacit_first),
            f(&p.tacit),
            f(&p.tacit_settled)
        );
    }
    let _ = writeln!(
        s,
        "\nThe power rows split tacit's |τ·θ̇| on its own recorded motion; they are not a run \
         made without the learned variation.\n\n**C8 in three readings** (declared before any \
         search; shoulder, elbow: PD's last, tacit's baseline, tacit's last cancellation):\n"
    );
    for r in &p.c8 {
        let cc = r.c8.cancellation;
        let _ = writeln!(
            s,
            "- {}: {} (shoulder {:.3}, {:.3}, {:.3}; elbow {:.3}, {:.3}, {:.3})",
            r.reading,
            r.c8.verdict.as_str(),
            cc[0][0],
            cc[0][1],
            cc[0][2],
            cc[1][0],
            cc[1][1],
            cc[1][2]
        );
    }
    let _ = writeln!(
        s,
        "\n**Feedback share** of tacit learning in four definitions (docs/fidelity.md; the \
         journal follow-up's own definition is not published in what we have, its value is {}):\n\n\
         | definition | at {} s | settled (last {} cycles of {} s) |\n|---|---:|---:|",
        pct(crate::paper::JOURNAL_FEEDBACK_SHARE),
        c.settling.at_s,
        rules::SETTLED_CYCLES,
        c.settling.duration_s
    );
    for r in &p.shares {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            r.definition,
            pct(r.at_end),
            pct(r.settled)
        );
    }
}
