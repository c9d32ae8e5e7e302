//! The extended study's files: `extended.json` (every number),
//! `extended.md` (the tables) and, per preset, three figures: the torque
//! decomposition and C8 (`PRESET_torques`), the load (`PRESET_load`) and
//! the lesions (`PRESET_lesion`), each as PNG and SVG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::figures::{write_lines_figure, Line, LinePanel, LinesFigure};
use super::provenance::Provenance;
use super::WriteError;
use crate::analysis::compensation::{C8_JOINTS, C8_MARGIN};
use crate::io::write_atomic;
use crate::paper;
use crate::study::extended::{CycleRow, Extended, MeasuredRun, PresetResult};

/// The file names the study writes for `presets` (for a staged folder).
pub fn output_names(presets: &[String]) -> Vec<String> {
    let mut names = vec!["extended.json".to_string(), "extended.md".to_string()];
    for p in presets {
        for fig in ["torques", "load", "lesion"] {
            for ext in ["png", "svg"] {
                names.push(format!("{p}_{fig}.{ext}"));
            }
        }
    }
    names
}

/// What `reach extended` owns in its folder: [`output_names`] for every
/// built-in preset, not only those run (a folder of an earlier run over
/// more presets keeps no stale figure beside the new ones; a user's file
/// of another name is kept).
pub fn owned() -> crate::io::staging::Owned {
    let all: Vec<String> = crate::config::PRESETS.map(String::from).to_vec();
    crate::io::staging::Owned::from(output_names(&all))
}

/// Writes every file into `dir`; returns the paths. extended.md ends with
/// the results' [`Provenance`].
///
/// # Errors
///
/// A [`WriteError`] naming the file.
pub fn write(dir: &Path, study: &Extended) -> Result<Vec<PathBuf>, WriteError> {
    let mut files = Vec::new();
    let mut json = serde_json::to_vec_pretty(study).expect("the study serialises");
    json.push(b'\n');
    let path = dir.join("extended.json");
    write_atomic(&path, &json)?;
    files.push(path);
    let path = dir.join("extended.md");
    let md = markdown(study) + &Provenance::current()?.markdown_line();
    write_atomic(&path, md.as_bytes())?;
    files.push(path);
    for p in &study.presets {
        files.extend(write_lines_figure(
            &torques_figure(p),
            &dir.join(format!("{}_torques", p.preset)),
        )?);
        files.extend(write_lines_figure(
            &load_figure(p),
            &dir.join(format!("{}_load", p.preset)),
        )?);
        files.extend(write_lines_figure(
            &lesion_figure(p),
            &dir.join(format!("{}_lesion", p.preset)),
        )?);
    }
    Ok(files)
}

fn per_cycle(run: &MeasuredRun, color: usize, f: impl Fn(&CycleRow) -> f64) -> Line {
    Line {
        label: run.label.clone(),
        color,
        dashed: false,
        points: run.cycles.iter().map(|c| (c.t_end, f(c))).collect(),
    }
}

fn cycles_panel(
    caption: &str,
    y_label: &str,
    runs: &[&MeasuredRun],
    marker: Option<f64>,
    f: impl Fn(&CycleRow) -> f64 + Copy,
) -> LinePanel {
    LinePanel {
        caption: caption.into(),
        x_label: "end of the cycle, t (s)".into(),
        y_label: y_label.into(),
        lines: runs
            .iter()
            .enumerate()
            .map(|(i, r)| per_cycle(r, i, f))
            .collect(),
        marker_x: marker,
    }
}

fn torques_figure(p: &PresetResult) -> LinesFigure {
    let m = &p.mechanism;
    let names = ["NET", "MUS", "GRAV", "INT"];
    let torque_panel = |run: &MeasuredRun, j: usize| LinePanel {
        caption: format!("{}: {} torques, last cycle", run.label, C8_JOINTS[j].1),
        x_label: "t (s)".into(),
        y_label: "torque (N m)".into(),
        lines: names
            .iter()
            .enumerate()
            .map(|(n, name)| Line {
                label: (*name).into(),
                color: n,
                dashed: false,
                points: run.last_cycle_torques[j]
                    .iter()
                    .map(|r| (r[0], r[n + 1]))
                    .collect(),
            })
            .collect(),
        marker_x: None,
    };
    let measure_panel = |caption: &str, y: &str, f: fn(&CycleRow, usize) -> f64| LinePanel {
        caption: caption.into(),
        x_label: "end of the cycle, t (s)".into(),
        y_label: y.into(),
        lines: [&m.pd, &m.tacit]
            .iter()
            .enumerate()
            .flat_map(|(ci, run)| {
                (0..2).map(move |j| Line {
                    label: format!("{} {}", run.controller.name(), C8_JOINTS[j].1),
                    color: ci,
                    dashed: j == 1,
                    points: run.cycles.iter().map(|c| (c.t_end, f(c, j))).collect(),
                })
            })
            .collect(),
        marker_x: None,
    };
    LinesFigure {
        title: format!(
            "{}: joint torques NET = MUS + GRAV + INT, and C8 ({})",
            p.preset, m.c8.verdict
        ),
        panels: vec![
            torque_panel(&m.pd, 0),
            torque_panel(&m.tacit, 0),
            measure_panel(
                "cancellation corr(MUS, -INT) per cycle",
                "correlation",
                |c, j| c.cancellation[j],
            ),
            torque_panel(&m.pd, 1),
            torque_panel(&m.tacit, 1),
            measure_panel(
                "RMS(MUS + INT + GRAV) / RMS(INT) per cycle",
                "ratio",
                |c, j| c.residual_ratio[j],
            ),
        ],
        columns: 3,
    }
}

fn load_figure(p: &PresetResult) -> LinesFigure {
    let l = &p.load;
    let runs: Vec<&MeasuredRun> = l.runs.iter().collect();
    let at = Some(l.at_s);
    LinesFigure {
        title: format!(
            "{}: a {} kg load taken in the hand at {} s",
            p.preset, l.mass_kg, l.at_s
        ),
        panels: vec![
            cycles_panel("RMS tracking error", "error (m)", &runs, at, |c| {
                c.rms_error_m
            }),
            cycles_panel("energy per cycle E", "E (J)", &runs, at, |c| c.energy_j),
            cycles_panel("feedback share", "share", &runs, at, |c| c.feedback_share),
        ],
        columns: 3,
    }
}

fn lesion_figure(p: &PresetResult) -> LinesFigure {
    let l = &p.lesion;
    let runs: Vec<&MeasuredRun> = l.runs.iter().collect();
    let at = Some(l.at_s);
    LinesFigure {
        title: format!(
            "{}: lesions of the learned integral at {} s",
            p.preset, l.at_s
        ),
        panels: vec![
            cycles_panel("RMS tracking error", "error (m)", &runs, at, |c| {
                c.rms_error_m
            }),
            cycles_panel(
                "path curvature",
                "max |x - x_target| / excursion",
                &runs,
                at,
                |c| c.path_curvature,
            ),
            cycles_panel(
                "shoulder cancellation corr(MUS, -INT)",
                "correlation",
                &runs,
                at,
                |c| c.cancellation[0],
            ),
            cycles_panel("energy per cycle E", "E (J)", &runs, at, |c| c.energy_j),
        ],
        columns: 2,
    }
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} %", 100.0 * x)
    } else {
        "-".into()
    }
}

fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".into()
    }
}

/// The last cycle of `run` ending at or before `t` (s).
fn at_or_before(run: &MeasuredRun, t: f64) -> Option<&CycleRow> {
    run.cycles.iter().rev().find(|c| c.t_end <= t + 1e-9)
}

fn row_of(out: &mut String, what: &str, c: Option<&CycleRow>) {
    let _ = match c {
        Some(c) => writeln!(
            out,
            "| {what} | {:.0} s | {} J | {} m | {} | {} / {} | {} |",
            c.t_end,
            num(c.energy_j, 2),
            num(c.rms_error_m, 4),
            pct(c.feedback_share),
            num(c.cancellation[0], 3),
            num(c.cancellation[1], 3),
            pct(c.path_curvature),
        ),
        None => writeln!(out, "| {what} | - | - | - | - | - | - |"),
    };
}

const HEADER: &str = "| run | cycle ending | E | RMS error | feedback share | cancellation (shoulder / elbow) | path curvature |\n|---|---|---|---|---|---|---|";

/// The study as Markdown.
pub fn markdown(study: &Extended) -> String {
    let o = &study.options;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Beyond the paper: mechanism, load, lesion and speed\n\n\
         Every run on {}, with the preset's configuration and only the named keys changed; \
         nothing here is fitted. The measures and the C8 rule are in docs/extended.md.\n",
        o.engine
    );
    for p in &study.presets {
        mechanism_section(&mut out, p);
        load_section(&mut out, p);
        lesion_section(&mut out, p);
        speed_section(&mut out, p);
    }
    out
}

/// A preset's mechanism: the decomposition's residual, C8's cancellations
/// and verdict, and C8 in its three readings.
fn mechanism_section(out: &mut String, p: &PresetResult) {
    let m = &p.mechanism;
    let _ = writeln!(
        out,
        "## {}\n\n### Mechanism: interaction torques (C8)\n",
        p.preset
    );
    let _ = writeln!(
        out,
        "Decomposition residual max |NET - (MUS + GRAV + INT)|: {:.2e} N m (PD) and {:.2e} N m \
         (tacit), against torques up to {:.2} N m.\n",
        m.pd.residual_max_nm, m.tacit.residual_max_nm, m.tacit.torque_max_nm
    );
    let _ = writeln!(
        out,
        "| joint | PD, last cycle | tacit, first cycle | tacit, last cycle | rule holds |\n|---|---|---|---|---|"
    );
    for (j, (_, name)) in C8_JOINTS.iter().enumerate() {
        let c = m.c8.cancellation[j];
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} |",
            num(c[0], 3),
            num(c[1], 3),
            num(c[2], 3),
            if m.c8.holds[j] { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        out,
        "\n**C8 ({}).** Rule: tacit's last-cycle cancellation corr(MUS, -INT) at least {C8_MARGIN} \
         above PD's and above its own first cycle's, at the shoulder and the elbow \
         (partly: at one). Figure: `{}_torques.png`.\n",
        m.c8.verdict, p.preset
    );
    let _ = writeln!(
        out,
        "C8 in its three declared readings (docs/model.md section 5; shoulder, elbow: PD's \
         last, tacit's baseline, tacit's last):\n"
    );
    for r in &m.c8_readings {
        let c = r.c8.cancellation;
        let _ = writeln!(
            out,
            "- {}: {} ({}, {}, {}; {}, {}, {})",
            r.reading,
            r.c8.verdict,
            num(c[0][0], 3),
            num(c[0][1], 3),
            num(c[0][2], 3),
            num(c[1][0], 3),
            num(c[1][1], 3),
            num(c[1][2], 3)
        );
    }
    let _ = writeln!(out);
}

/// A preset's load: each run before, just after and at the end, and tacit
/// learning's feedback share against the journal's.
fn load_section(out: &mut String, p: &PresetResult) {
    let l = &p.load;
    let _ = writeln!(
        out,
        "### Load: {} kg in the hand at {} s\n\n{HEADER}",
        l.mass_kg, l.at_s
    );
    for r in &l.runs {
        let name = r.controller.name();
        let first = r.cycles.iter().find(|c| c.t_end > l.at_s + 1e-9);
        row_of(out, &format!("{name}, before"), at_or_before(r, l.at_s));
        row_of(out, &format!("{name}, first cycle after"), first);
        row_of(out, &format!("{name}, end"), r.cycles.last());
    }
    let tacit = &l.runs[1];
    let share_before = at_or_before(tacit, l.at_s).map_or(f64::NAN, |c| c.feedback_share);
    let share_after = tacit.cycles.last().map_or(f64::NAN, |c| c.feedback_share);
    let _ = writeln!(
        out,
        "\nTacit learning's feedback share: {} before the load and {} at the end, against \
         the journal follow-up's {} without and {} with a 0.5 kg load. Tacit's tracking \
         error comes back within 5 % of its pre-load value {}. Figure: `{}_load.png`.\n",
        pct(share_before),
        pct(share_after),
        pct(paper::JOURNAL_FEEDBACK_SHARE),
        pct(paper::JOURNAL_FEEDBACK_SHARE_LOADED),
        l.tacit_recovery_cycles
            .map_or("within no cycle of the run".to_string(), |n| format!(
                "after {n} cycle{}",
                if n == 1 { "" } else { "s" }
            )),
        p.preset
    );

    let _ = writeln!(
        out,
        "At matched times, tacit learning's feedback share without a load, with the load \
         taken at {} s and with it in the hand from 0 s (the journal compares {} with {}, \
         at times it does not state):\n\n\
         | at (s) | no load | load taken at {} s | load from 0 s |\n|---:|---:|---:|---:|",
        l.at_s,
        pct(paper::JOURNAL_FEEDBACK_SHARE),
        pct(paper::JOURNAL_FEEDBACK_SHARE_LOADED),
        l.at_s
    );
    let opt = |x: Option<f64>| x.map_or("-".to_string(), pct);
    for sh in &l.shares {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            sh.t_s,
            opt(sh.no_load),
            opt(sh.load_taken),
            opt(sh.load_from_start)
        );
    }
    let _ = writeln!(out);
}

/// A preset's lesions: each run before, just after and at the end.
fn lesion_section(out: &mut String, p: &PresetResult) {
    let les = &p.lesion;
    let _ = writeln!(
        out,
        "### Lesion of the learned integral at {} s\n\n{HEADER}",
        les.at_s
    );
    // Before the lesion every tacit run is the intact one.
    for r in les.runs.iter().take(2) {
        row_of(
            out,
            &format!("{} (before)", r.label),
            at_or_before(r, les.at_s),
        );
    }
    for r in &les.runs {
        let after = r.cycles.iter().find(|c| c.t_end > les.at_s + 1e-9);
        row_of(out, &format!("{} (first cycle after)", r.label), after);
        row_of(out, &format!("{} (end)", r.label), r.cycles.last());
    }
    let _ = writeln!(
        out,
        "\n`hold`: learning off, the learned integral kept. `reset`: the integral set to \
         zero, learning goes on. Path curvature: the largest distance of the hand from the \
         target's vertical line over the cycle, over the 2 x amplitude excursion. Figure: \
         `{}_lesion.png`.\n",
        p.preset
    );
}

/// A preset's claims at each target frequency.
fn speed_section(out: &mut String, p: &PresetResult) {
    let _ = writeln!(
        out,
        "### Speed\n\n| frequency | C1 | C2 | C3 | C4 | C5 | C6 | C7 | C8 | E last (PD / tacit) | RMS error last (PD / tacit) |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for s in &p.speed {
        let verdicts: Vec<String> = s.verdicts.iter().map(|(_, v)| v.to_string()).collect();
        let _ = writeln!(
            out,
            "| {} Hz | {} | {} / {} J | {} / {} m |",
            s.frequency_hz,
            verdicts.join(" | "),
            num(s.last_energy_j[0], 2),
            num(s.last_energy_j[1], 2),
            num(s.last_rms_error_m[0], 4),
            num(s.last_rms_error_m[1], 4),
        );
    }
    let _ = writeln!(out);
}
