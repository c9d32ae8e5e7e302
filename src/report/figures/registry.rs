//! Every figure of a replication, once: its file name, title, caption and
//! how it is drawn. The writer ([`super::write_run_figures`]), report.md,
//! the lists of a replication's outputs and the tests all read this list.

use std::path::{Path, PathBuf};

use super::error::FigureError;
use super::figure::{save, PlotRun};
use super::path::PathFigure;
use super::phase::PhaseFigure;
use super::shoulder_torque::ShoulderTorqueFigure;
use super::torque_phase::TorquePhaseFigure;

/// What a figure of runs is drawn from: the runs side by side (already
/// checked and clamped to the axes' limit), the task cycle (s) and its
/// samples.
pub(super) struct RunsInput<'a> {
    pub(super) runs: &'a [PlotRun<'a>],
    pub(super) period_s: f64,
    pub(super) window_steps: usize,
}

/// Draws a figure of runs as `base.png` and `base.svg`.
pub(super) type DrawRuns = fn(&RunsInput<'_>, &Path) -> Result<Vec<PathBuf>, FigureError>;

/// One figure: its files' base name (`fig3_path.png`, `.svg`), its title
/// and its caption in report.md.
#[derive(Clone, Copy)]
pub struct FigureSpec {
    /// The files' base name, without extension.
    pub name: &'static str,
    /// The title (report.md's heading and the image's text).
    pub title: &'static str,
    /// What it shows, in report.md.
    pub caption: &'static str,
    /// How it is drawn, for a figure of runs.
    pub(super) draw: Option<DrawRuns>,
}

impl std::fmt::Debug for FigureSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

/// The paper's figures 3-6 of runs, in order.
pub const RUN_FIGURES: [FigureSpec; 4] = [
    FigureSpec {
        name: "fig3_path",
        title: "Fig. 3: endpoint path",
        caption: "The fingertip's (x, y) over the whole run; black is the target's vertical path \
                  (0.4 m). Equal scales on both axes.",
        draw: Some(|i, base| {
            let (runs, period_s) = (i.runs, i.period_s);
            save(&PathFigure { runs, period_s }, base)
        }),
    },
    FigureSpec {
        name: "fig4_phase",
        title: "Fig. 4: joint phase portraits",
        caption: "Angle against angular velocity for shoulder, elbow and wrist. Axes fit the \
                  data after the first cycle; the start-up transient runs off them.",
        draw: Some(|i, base| {
            let fig = PhaseFigure {
                runs: i.runs,
                range_from_s: i.period_s,
            };
            save(&fig, base)
        }),
    },
    FigureSpec {
        name: "fig5_torque_phase",
        title: "Fig. 5: torque phase portraits",
        caption: "Shoulder-elbow and wrist-elbow torque pairs, with the last cycle's alignment \
                  ratio (smaller = more aligned). Axes fit the data after the first cycle.",
        draw: Some(|i, base| {
            let fig = TorquePhaseFigure {
                runs: i.runs,
                range_from_s: i.period_s,
                window_steps: i.window_steps,
            };
            save(&fig, base)
        }),
    },
    FigureSpec {
        name: "fig6_shoulder_torque",
        title: "Fig. 6: shoulder torque",
        caption: "τ1 over the whole run (top) and over the last three cycles (bottom).",
        draw: Some(|i, base| {
            let fig = ShoulderTorqueFigure {
                runs: i.runs,
                range_from_s: i.period_s,
                zoom_s: 3.0 * i.period_s,
            };
            save(&fig, base)
        }),
    },
];

/// The energy per cycle of every run beside Table I's
/// ([`super::write_energy_figure`]).
pub const ENERGY_FIGURE: FigureSpec = FigureSpec {
    name: "fig_energy",
    title: "Energy per cycle, with Table I's points",
    caption: "Each controller's energy E per 2-s cycle, beside the paper's Table I.",
    draw: None,
};

/// Every figure a replication writes, in order: figs. 3-6, then the energy.
pub fn replication_figures() -> impl Iterator<Item = &'static FigureSpec> {
    RUN_FIGURES.iter().chain([&ENERGY_FIGURE])
}
