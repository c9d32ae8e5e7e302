//! `reach optimal`'s files: `optimal.csv` (the exact-tracking optimum's
//! cycle in the run series' schema), `optimal.json` (every number),
//! `optimal.md` (the answer in a table) and `optimal_front.png`/`.svg`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::figures::{write_front_figure, FrontPath};
use super::provenance::Provenance;
use super::WriteError;
use crate::batch::optimal::Optimum;
use crate::io::{write_atomic, write_series};
use crate::sim::series::Series;

/// The files `reach optimal` writes, all of them every time.
pub const OUTPUT_NAMES: [&str; 5] = [
    "optimal.csv",
    "optimal.json",
    "optimal.md",
    "optimal_front.png",
    "optimal_front.svg",
];

/// What `reach optimal` owns in its folder.
pub fn owned() -> crate::io::staging::Owned {
    crate::io::staging::Owned::from(OUTPUT_NAMES.map(String::from).to_vec())
}

/// The exact optimum's cycle as a run series: time, fingertip, target,
/// angles, rates and torques.
pub fn series_of(o: &Optimum) -> Series {
    let c = &o.cycle;
    let mut cols: Vec<Vec<f64>> = vec![
        c.t.clone(),
        c.tip.iter().map(|p| p[0]).collect(),
        c.tip.iter().map(|p| p[1]).collect(),
        c.target.iter().map(|p| p[0]).collect(),
        c.target.iter().map(|p| p[1]).collect(),
    ];
    for rows in [&c.q, &c.qd, &c.tau] {
        for i in 0..3 {
            cols.push(rows.iter().map(|r| r[i]).collect());
        }
    }
    Series::from_columns(cols, 3)
}

/// The answer as markdown: the exact optimum, the front and each
/// controller's distance above it.
pub fn markdown(o: &Optimum) -> String {
    let mut s = String::new();
    let unit = o.options.criterion.unit();
    let _ = writeln!(
        s,
        "# The least-{} cycle of the task\n",
        o.options.criterion.name().replace('-', " ")
    );
    let _ = writeln!(
        s,
        "Criterion: {} ({unit}). Evidence: a computation on the configuration's arm; nothing \
         fitted, nothing selected. The bound is the least value that {} evaluations of CMA-ES \
         found over the family below: an upper estimate of the true least value.\n",
        o.options.criterion.name(),
        o.evaluations
    );
    let _ = writeln!(
        s,
        "Family: {}.\n\nOptimiser: {}.\n",
        o.parameterisation, o.optimiser
    );
    let e = &o.exact;
    let _ = writeln!(
        s,
        "**Exact tracking:** E = {:.3} J, criterion {:.4} {unit} ({} samples; {:.4} on twice as \
         many); {} starts, spread {:.3}; {}.\n",
        e.energy_j,
        e.value,
        o.options.samples,
        e.value_fine_grid,
        e.starts.len(),
        e.spread,
        infeasibility(e.range_excess_deg, e.unreachable_m)
    );
    let _ = writeln!(
        s,
        "| tolerance (m) | RMS error (m) | E (J) | criterion | spread | feasible |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for p in &o.front {
        let _ = writeln!(
            s,
            "| {:.4} | {:.4} | {:.3} | {:.4} | {:.3} | {} |",
            p.tolerance_m, p.rms_error_m, p.energy_j, p.value, p.spread, p.feasible
        );
    }
    let _ = writeln!(
        s,
        "\n| controller | last-cycle RMS error (m) | E (J) | bound at its error (J) | E / bound \
         | feedback share | learning time (cycles) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let shown = |v: f64, digits: usize| {
        if v.is_finite() {
            format!("{v:.digits$}")
        } else {
            "-".to_string()
        }
    };
    for c in &o.controllers {
        let _ = writeln!(
            s,
            "| {} | {:.4} | {:.3} | {} | {} | {:.3} | {} |",
            c.controller.label(),
            c.rms_error_m,
            c.energy_j,
            shown(c.bound_j, 3),
            shown(c.ratio, 2),
            c.feedback_share,
            c.learning_cycles
        );
    }
    let below: Vec<&str> = o
        .controllers
        .iter()
        .filter(|c| c.ratio < 1.0)
        .map(|c| c.controller.label())
        .collect();
    if !below.is_empty() {
        let _ = writeln!(
            s,
            "\n**The search fell short:** {} spend less than the bound at their own error, \
             which a bound cannot allow: the budget (`--evaluations`, `--front-evaluations`, \
             `--starts`) or the family (`--harmonics`) is too small for this arm.",
            below.join(", ")
        );
    }
    if o.options.criterion != crate::batch::optimal::Criterion::Energy {
        let _ = writeln!(
            s,
            "\nUnder this criterion the front bounds no energy: the controllers are shown \
             without a bound."
        );
    }
    let _ = writeln!(
        s,
        "\nThe bound at a controller's error is the front's least E at a tolerance no larger \
         than that error (the exact optimum's below the first tolerance). The learning time is \
         the first cycle from which E and the RMS error stay within 5 % of the last cycle's."
    );
    if let Some(r) = &o.replay {
        let _ = writeln!(
            s,
            "\n**Replay on {}** (the optimum's torques as feed-forward with a light PD, last of \
             4 cycles): joint RMS {:.4} rad, fingertip RMS error {:.4} m, E {:.3} J against the \
             optimum's {:.3} J, the PD's share of the torque {:.3}.",
            r.engine, r.joint_rms_rad, r.rms_error_m, r.energy_j, e.energy_j, r.feedback_share
        );
    }
    s
}

/// What keeps a cycle from being feasible, in words.
fn infeasibility(range_excess_deg: f64, unreachable_m: f64) -> String {
    match (range_excess_deg > 0.0, unreachable_m > 0.0) {
        (false, false) => "joints within their ranges".to_string(),
        (true, false) => format!(
            "INFEASIBLE: the joints leave their ranges by {range_excess_deg:.1} deg; the \
             figure and the bound leave it out"
        ),
        (_, true) => format!(
            "INFEASIBLE: postures out of the arm's reach ({unreachable_m:.3} m summed over \
             the samples), the joints {range_excess_deg:.1} deg out of range; the figure and \
             the bound leave it out"
        ),
    }
}

/// Writes every file into `dir`; returns the paths.
///
/// # Errors
///
/// A [`WriteError`] naming the file.
pub fn write(dir: &Path, o: &Optimum) -> Result<Vec<PathBuf>, WriteError> {
    let mut files = Vec::new();
    let path = dir.join("optimal.csv");
    write_series(&path, &series_of(o))?;
    files.push(path);
    let mut json = serde_json::to_vec_pretty(o).expect("the optimum serialises");
    json.push(b'\n');
    let path = dir.join("optimal.json");
    write_atomic(&path, &json)?;
    files.push(path);
    let path = dir.join("optimal.md");
    let md = markdown(o) + &Provenance::current()?.markdown_line();
    write_atomic(&path, md.as_bytes())?;
    files.push(path);
    let exact = o.exact.feasible.then_some((0.0, o.exact.energy_j));
    let front: Vec<(f64, f64)> = exact
        .into_iter()
        .chain(
            o.front
                .iter()
                .filter(|p| p.feasible)
                .map(|p| (p.rms_error_m, p.energy_j)),
        )
        .collect();
    let paths: Vec<FrontPath> = o
        .controllers
        .iter()
        .map(|c| FrontPath {
            label: c.controller.label().to_string(),
            cycles: c.path.iter().map(|p| (p[0], p[1])).collect(),
        })
        .collect();
    files.extend(write_front_figure(
        &front,
        &paths,
        "Least energy against tracking error, and the controllers as they learn",
        &dir.join("optimal_front"),
    )?);
    Ok(files)
}
