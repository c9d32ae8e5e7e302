//! report.md: the setup, Table I beside the paper's, the claims and the
//! figures (relative links to the PNGs beside it).

use std::fmt::Write as _;

use super::assessment_md::assessment_markdown;
use super::claims_md;
use crate::analysis::claims::{Claim, Verdict};
use crate::config::Config;
use crate::experiment::TableRow;
use crate::study::assess::Assessment;

fn cell(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.2}"))
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// report.md: the setup, Table I beside the paper's, the claims and the
/// figures (relative links to the PNGs beside it).
pub fn report_markdown(
    config: &Config,
    rows: &[TableRow],
    claims: &[Claim],
    assessment: Option<&Assessment>,
) -> String {
    let c = &config.controller;
    let mut s = String::new();
    s += "# Replication report: vertical reaching by tacit learning\n\n";
    s += "Hayashibe & Shimoda, \"Emergence of Motor Synergy in Vertical Reaching Task via Tacit \
          Learning\", replicated on the Open Dynamics Engine: a 3-joint planar arm tracks \
          r(t) = (0.3, -0.3 - 0.2 sin(2π f t)) m under PD control and under tacit learning \
          (eq. 1 with its integral term). Everything below is computed from `pd.csv` and \
          `tacit.csv` in this folder; the paper's numbers appear only beside ours.\n\n";
    let _ = writeln!(
        s,
        "Setup: {} s at a {} s control period ({} ODE sub-step(s) per period), target {} Hz; \
         gains k = {} N/m, A = [{}] N m/rad, B = [{}] N m s/rad, C = [{}] 1/s, integral mode \
         `{}`. The paper gives no gains; these are ours (docs/model.md section 4).\n",
        config.sim.duration,
        config.sim.control_period,
        config.sim.substeps,
        config.target.frequency,
        c.k,
        list(&c.a),
        list(&c.b),
        list(&c.c),
        serde_json::to_value(c.integral)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
    );

    s += "## Table I: energy per cycle\n\n";
    s += "E = 2π Σᵢ ∫ |τᵢ θ̇ᵢ| dt over the 2-s window ending at each time (J).\n\n";
    s += "| t (s) | PD, ours | PD, paper | tacit, ours | tacit, paper |\n|---:|---:|---:|---:|---:|\n";
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.time_s,
            cell(r.pd_j),
            cell(r.paper_pd_j),
            cell(r.tacit_j),
            cell(r.paper_tacit_j)
        );
    }
    let last = rows.iter().rev().find(|r| r.pd_j.is_some());
    if let Some(r) = last {
        if let (Some(p), Some(pp)) = (r.pd_j, r.paper_pd_j) {
            let _ = writeln!(
                s,
                "\nAt {} s our PD energy is {:.0} % of the paper's.",
                r.time_s,
                100.0 * p / pp
            );
        }
    }
    s += "\n![Energy per cycle, both controllers, with Table I's points](fig_energy.png)\n\n";

    s += "## Claims\n\n";
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "{} of {} claims replicated, {} partly, {} not replicated{}. Each verdict follows from \
         the numbers by the rule printed in [claims.md](claims.md) (machine-readable: \
         [claims.json](claims.json)).\n",
        count(Verdict::Replicated),
        claims.len(),
        count(Verdict::Partly),
        count(Verdict::NotReplicated),
        match count(Verdict::NotMeasured) {
            0 => String::new(),
            n => format!(", {n} not measured"),
        }
    );
    s += &claims_md::markdown_table(claims);
    s += "\n";
    for c in claims {
        let _ = writeln!(s, "- **{} ({})**: {}.", c.id, c.verdict, c.reason);
    }

    if let Some(a) = assessment {
        s += "\n";
        s += &assessment_markdown(a, 2);
        s += "\nThe same as [assessment.md](assessment.md) and [assessment.json](assessment.json).\n";
    }

    s += "\n## Figures\n\n";
    s += "As in the paper, time runs through a colour map: *cool* (cyan to magenta) for PD, \
          *jet* (blue to red) for tacit learning, with a colour bar for time beside each panel. \
          Each figure is also here as SVG.\n\n";
    let figs = [
        (
            "fig3_path",
            "Fig. 3: endpoint path",
            "The fingertip's (x, y) over the whole run; black is the target's vertical path \
             (0.4 m). Equal scales on both axes.",
        ),
        (
            "fig4_phase",
            "Fig. 4: joint phase portraits",
            "Angle against angular velocity for shoulder, elbow and wrist. Axes fit the data \
             after the first cycle; the start-up transient runs off them.",
        ),
        (
            "fig5_torque_phase",
            "Fig. 5: torque phase portraits",
            "Shoulder-elbow and wrist-elbow torque pairs, with the last cycle's alignment \
             ratio (smaller = more aligned). Axes fit the data after the first cycle.",
        ),
        (
            "fig6_shoulder_torque",
            "Fig. 6: shoulder torque",
            "τ1 over the whole run (top) and over the last three cycles (bottom).",
        ),
    ];
    for (file, title, caption) in figs {
        let _ = writeln!(
            s,
            "### {title}\n\n![{title}]({file}.png)\n\n{caption} ([SVG]({file}.svg))\n"
        );
    }
    s
}
