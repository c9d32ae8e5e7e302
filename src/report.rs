//! The replication's results folder beyond the raw runs: the claims
//! (claims.json, claims.md), the figures and report.md, all made from the
//! time series that `reach replicate` wrote, read back with
//! [`crate::series`]; and `reach plot`'s single-run figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Serialize;

use crate::claims::{self, Claim, RunMeasures, Verdict};
use crate::config::{Config, PAPER_TABLE1};
use crate::experiment::TableRow;
use crate::figures::{self, Colormap, EnergyCurve, PlotRun};
use crate::output::write_atomic;
use crate::series::Series;

/// The claims file's content.
#[derive(Serialize)]
struct ClaimsFile<'a> {
    /// The task cycle the measures are cut into (s).
    period_s: f64,
    /// C1-C7.
    claims: &'a [Claim],
    /// The measures of the PD run.
    pd: &'a RunMeasures,
    /// The measures of the tacit run.
    tacit: &'a RunMeasures,
}

/// What [`write_replication`] made.
pub struct Replication {
    /// C1-C7 with their verdicts.
    pub claims: Vec<Claim>,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Writes claims.json, claims.md, the figures and report.md into `dir`,
/// from `dir/pd{suffix}.csv` and `dir/tacit{suffix}.csv` (as `reach replicate`
/// leaves them: `suffix` is "" for ODE, "_rigid" for the rigid engine)
/// and Table I's `rows`.
pub fn write_replication(
    dir: &Path,
    suffix: &str,
    config: &Config,
    rows: &[TableRow],
) -> anyhow::Result<Replication> {
    let pd = Series::read(&dir.join(format!("pd{suffix}.csv")))?;
    let tacit = Series::read(&dir.join(format!("tacit{suffix}.csv")))?;
    let period = 1.0 / config.target.frequency;
    let steps = config.window_steps();
    let dt = config.sim.control_period;
    let pd_m = RunMeasures::new(&pd, steps, dt);
    let tacit_m = RunMeasures::new(&tacit, steps, dt);
    let claims = claims::evaluate(&pd_m, &tacit_m);
    let mut files = Vec::new();

    let mut json = serde_json::to_vec_pretty(&ClaimsFile {
        period_s: period,
        claims: &claims,
        pd: &pd_m,
        tacit: &tacit_m,
    })?;
    json.push(b'\n');
    let p = dir.join("claims.json");
    write_atomic(&p, &json)?;
    files.push(p);
    let p = dir.join("claims.md");
    write_atomic(&p, claims::markdown(&claims).as_bytes())?;
    files.push(p);

    let runs = PlotRun::pd_and_tacit(&pd, &tacit);
    files.extend(figures::write_run_figures(&runs, period, dir, "")?);
    let energy = |m: &RunMeasures| m.cycles.iter().map(|c| (c.t_end, c.energy_j)).collect();
    let curves = [
        EnergyCurve {
            label: "PD",
            cmap: Colormap::Cool,
            points: energy(&pd_m),
            paper: PAPER_TABLE1.iter().map(|r| (r.0, r.1)).collect(),
        },
        EnergyCurve {
            label: "tacit",
            cmap: Colormap::Jet,
            points: energy(&tacit_m),
            paper: PAPER_TABLE1.iter().map(|r| (r.0, r.2)).collect(),
        },
    ];
    files.extend(figures::write_energy_figure(&curves, dir)?);

    let p = dir.join("report.md");
    write_atomic(&p, report_markdown(config, rows, &claims).as_bytes())?;
    files.push(p);
    Ok(Replication { claims, files })
}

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
pub fn report_markdown(config: &Config, rows: &[TableRow], claims: &[Claim]) -> String {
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
         `{}`. The paper gives no gains; these are ours (SPEC.md section 4).\n",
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
    s += &claims::markdown_table(claims);
    s += "\n";
    for c in claims {
        let _ = writeln!(s, "- **{} ({})**: {}.", c.id, c.verdict, c.reason);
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

/// `reach plot`: draws figs. 3-6 of one time series into `dir` as
/// `{stem}_fig3_path.png` and so on, `stem` being the CSV's file stem.
/// `period_s` is the task cycle (s). Returns the files written.
pub fn plot_csv(
    csv: &Path,
    dir: &Path,
    period_s: f64,
    cmap: Colormap,
) -> anyhow::Result<Vec<PathBuf>> {
    let series = Series::read(csv)?;
    plot_series(&series, &run_stem(csv), dir, period_s, cmap)
}

/// The name a run's figures take after its CSV: the file stem.
pub fn run_stem(csv: &Path) -> String {
    csv.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".to_string())
}

/// Draws figs. 3-6 of `series`, labelled `stem`, into `dir` as
/// `{stem}_fig3_path.png` and so on. Returns the files written.
pub fn plot_series(
    series: &Series,
    stem: &str,
    dir: &Path,
    period_s: f64,
    cmap: Colormap,
) -> anyhow::Result<Vec<PathBuf>> {
    let runs = [PlotRun {
        label: stem,
        series,
        cmap,
    }];
    figures::write_run_figures(&runs, period_s, dir, &format!("{stem}_"))
        .with_context(|| format!("drawing the figures of {stem}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ControllerKind;
    use crate::engine::EngineKind;
    use crate::experiment;

    /// The whole replicate pipeline on a short run (8 s): the series are
    /// read back, the claims' energies equal the running metrics', and
    /// every output appears.
    #[test]
    fn replication_outputs_from_a_short_run() {
        let dir = tempfile::tempdir().unwrap();
        let config = Config::load(None, &["sim.duration=8.0".to_string()]).unwrap();
        let mut results = Vec::new();
        for kind in [ControllerKind::Pd, ControllerKind::Tacit] {
            let csv = dir.path().join(format!("{}.csv", kind.name()));
            results.push(experiment::run(&config, kind, EngineKind::Ode, Some(&csv)).unwrap());
        }
        let rows = experiment::table1(&config, &results[0], &results[1]);
        let rep = write_replication(dir.path(), "", &config, &rows).unwrap();
        assert_eq!(rep.claims.len(), 7);
        // The window ending at 10 s is past the run: C6 is not measured.
        assert_eq!(rep.claims[5].verdict, Verdict::NotMeasured);
        for name in [
            "claims.json",
            "claims.md",
            "report.md",
            "fig3_path.png",
            "fig4_phase.svg",
            "fig5_torque_phase.png",
            "fig6_shoulder_torque.svg",
            "fig_energy.png",
        ] {
            assert!(dir.path().join(name).exists(), "{name}");
        }
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.path().join("claims.json")).unwrap())
                .unwrap();
        for (k, r) in [("pd", &results[0]), ("tacit", &results[1])] {
            let cycles = json[k]["cycles"].as_array().unwrap();
            assert_eq!(cycles.len(), r.cycles.len());
            for (c, m) in cycles.iter().zip(&r.cycles) {
                let e = c["energy_j"].as_f64().unwrap();
                approx::assert_relative_eq!(e, m.energy_j, max_relative = 1e-9);
                let rms = c["rms_error_m"].as_f64().unwrap();
                approx::assert_relative_eq!(rms, m.rms_error_m, max_relative = 1e-9);
            }
        }
        let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
        assert!(report.contains("](fig3_path.png)") && report.contains("| C7 |"));
        // reach plot on one of the series.
        let out = dir.path().join("plots");
        std::fs::create_dir(&out).unwrap();
        let files = plot_csv(&dir.path().join("tacit.csv"), &out, 2.0, Colormap::Jet).unwrap();
        assert_eq!(files.len(), 8);
        assert!(out.join("tacit_fig4_phase.png").exists());
    }
}
