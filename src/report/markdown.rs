//! report.md: the setup, Table I beside the paper's, the claims and the
//! figures (relative links to the PNGs beside it).

use std::fmt::Write as _;

use super::assessment_md::assessment_markdown;
use super::claims_md;
use super::figures::RUN_FIGURES;
use super::replicated::{claims_stem, ReplicationReport};
use crate::analysis::claims::Verdict;
use crate::analysis::JudgedRuns;
use crate::config::laws::Law;
use crate::config::Config;
use crate::experiment::{unmeasured_times, TableRow, NOT_MEASURED};

fn cell(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.2}"))
}

/// Our energy: [`NOT_MEASURED`] where the run lacks the window.
fn ours(v: Option<f64>) -> String {
    v.map_or(NOT_MEASURED.to_string(), |x| format!("{x:.2}"))
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A list in prose: `a`, `a and b`, `a, b and c`.
fn prose_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// report.md: the setup, Table I beside the paper's, the claims of each
/// learner against the baseline, the assessment and the figures (relative
/// links to the PNGs beside it).
pub fn report_markdown(r: &ReplicationReport<'_>) -> String {
    let laws = r.lineup.laws();
    let files: Vec<String> = laws.iter().map(|l| format!("`{}.csv`", l.name())).collect();
    let mut s = String::new();
    s += "# Replication report: vertical reaching by tacit learning\n\n";
    let _ = write!(
        s,
        "Hayashibe & Shimoda, \"Emergence of Motor Synergy in Vertical Reaching Task via Tacit \
         Learning\", replicated on the Open Dynamics Engine: a 3-joint planar arm tracks \
         r(t) = (0.3, -0.3 - 0.2 sin(2π f t)) m under PD control and under tacit learning \
         (eq. 1 with its integral term). Everything below is computed from {} in this \
         folder; the paper's numbers appear only beside ours.\n\n",
        prose_list(&files)
    );
    s += &setup(r.config);
    s += &table1_section(r.table, laws, r.config.sim.duration);
    for (i, judged) in r.judged.iter().enumerate() {
        s += &claims_section(i, judged, r.judged.len());
    }
    if let Some(a) = r.assessment {
        s += "\n";
        s += &assessment_markdown(a, 2);
        s += "\nThe same as [assessment.md](assessment.md) and [assessment.json](assessment.json).\n";
    }
    s += &figures_section(r.lineup.baseline(), r.lineup.learners());
    s
}

/// The setup paragraph: the time grid, the target and the gains.
fn setup(config: &Config) -> String {
    let c = &config.controller;
    format!(
        "Setup: {} s at a {} s control period ({} ODE sub-step(s) per period), target {} Hz; \
         gains k = {} N/m, A = [{}] N m/rad, B = [{}] N m s/rad, C = [{}] 1/s, integral mode \
         `{}`. The paper gives no gains; these are ours (docs/model.md section 4).\n\n",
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
    )
}

/// Table I: our column of each law, with the paper's beside PD's and tacit
/// learning's; a cell whose window the runs (of `duration` s) lack says
/// "not measured", and a line under the table says why.
fn table1_section(rows: &[TableRow], laws: &[Law], duration: f64) -> String {
    let mut s = String::from("## Table I: energy per cycle\n\n");
    s += "E = 2π Σᵢ ∫ |τᵢ θ̇ᵢ| dt over the 2-s window ending at each time (J).\n\n";
    let paper = |law: Law, r: &TableRow| {
        if law == Law::PD {
            Some(r.paper_pd_j)
        } else if law == Law::TACIT {
            Some(r.paper_tacit_j)
        } else {
            None
        }
    };
    let (mut head, mut rule) = ("| t (s) |".to_string(), "|---:|".to_string());
    for &law in laws {
        let _ = write!(head, " {}, ours |", law.label());
        rule += "---:|";
        if law == Law::PD || law == Law::TACIT {
            let _ = write!(head, " {}, paper |", law.label());
            rule += "---:|";
        }
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for r in rows {
        let _ = write!(s, "| {} |", r.time_s);
        for &law in laws {
            let _ = write!(s, " {} |", ours(r.energy(law)));
            if let Some(p) = paper(law, r) {
                let _ = write!(s, " {} |", cell(p));
            }
        }
        s += "\n";
    }
    let missing = unmeasured_times(rows);
    if !missing.is_empty() {
        let times: Vec<String> = missing.iter().map(|t| format!("{t}")).collect();
        let _ = writeln!(
            s,
            "\nNot measured at {} s: the runs ({duration} s) have no complete cycle ending \
             there (a window must lie wholly within the run).",
            prose_list(&times)
        );
    }
    let last = rows.iter().rev().find(|r| r.pd_j().is_some());
    if let Some(r) = last {
        if let (Some(p), Some(pp)) = (r.pd_j(), r.paper_pd_j) {
            let _ = writeln!(
                s,
                "\nAt {} s our PD energy is {:.0} % of the paper's.",
                r.time_s,
                100.0 * p / pp
            );
        }
    }
    let which = if laws.len() == 2 {
        "both controllers"
    } else {
        "every controller"
    };
    let _ = write!(
        s,
        "\n![Energy per cycle, {which}, with Table I's points](fig_energy.png)\n\n"
    );
    s
}

/// One learner's claims against the baseline: the count of verdicts, the
/// table and each reason (headed by the learner when there are several).
fn claims_section(i: usize, judged: &JudgedRuns, learners: usize) -> String {
    let claims = &judged.claims;
    let stem = claims_stem(i, judged.learner_law());
    let mut s = if learners == 1 {
        "## Claims\n\n".to_string()
    } else {
        format!(
            "## Claims: {} against {}\n\n",
            judged.laws[1].label(),
            judged.laws[0].label()
        )
    };
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "{} of {} claims replicated, {} partly, {} not replicated{}. Each verdict follows from \
         the numbers by the rule printed in [{stem}.md]({stem}.md) (machine-readable: \
         [{stem}.json]({stem}.json)).\n",
        count(Verdict::Replicated),
        claims.len(),
        count(Verdict::Partly),
        count(Verdict::NotReplicated),
        match count(Verdict::NotMeasured) {
            0 => String::new(),
            n => format!(", {n} not measured"),
        }
    );
    s += &claims_md::markdown_table(claims, judged.laws);
    s += "\n";
    for c in claims {
        let _ = writeln!(s, "- **{} ({})**: {}.", c.id, c.verdict, c.reason);
    }
    s
}

/// The figures, each with its caption (from the figures' registry).
fn figures_section(baseline: Law, learners: &[Law]) -> String {
    let mut s = String::from("\n## Figures\n\n");
    let names: Vec<String> = learners.iter().map(|l| l.title().to_string()).collect();
    let _ = write!(
        s,
        "As in the paper, time runs through a colour map: *cool* (cyan to magenta) for {}, \
         *jet* (blue to red) for {}, with a colour bar for time beside each panel. Each figure \
         is also here as SVG.\n\n",
        baseline.title(),
        prose_list(&names)
    );
    for f in &RUN_FIGURES {
        let _ = writeln!(
            s,
            "### {}\n\n![{}]({}.png)\n\n{} ([SVG]({}.svg))\n",
            f.title, f.title, f.name, f.caption, f.name
        );
    }
    s
}
