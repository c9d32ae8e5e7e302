//! The figures' entry points: figs. 3-6 of runs side by side, the energy
//! per cycle, the fidelity study's compatibility figure and any
//! [`LinesFigure`], each as PNG and SVG.

use std::path::{Path, PathBuf};

use super::compatibility::{CompatibilityFigure, CompatibilityPoint};
use super::energy::{EnergyCurve, EnergyFigure};
use super::error::FigureError;
use super::figure::{save, PlotRun};
use super::front::{FrontFigure, FrontPath};
use super::lines::LinesFigure;
use super::panel::{check_runs, AXIS_LIMIT};
use super::registry::{RunsInput, ENERGY_FIGURE, RUN_FIGURES};
use super::tradeoff::{TradeoffFigure, TradeoffFigurePoint};
use crate::sim::series::Series;

/// Draws figs. 3-6 for `runs` (one or several, side by side) into `dir`, as
/// `{prefix}fig3_path.png` and `.svg` and so on. `period_s` is the task
/// cycle (s): axes of the phase and torque figures fit the data after the
/// first cycle, and fig. 5 prints the last cycle's alignment ratio.
/// Returns the files written.
///
/// # Errors
///
/// A [`FigureError`]: runs that are not of the paper's 3 joints or shorter
/// than 2 rows (checked before anything is drawn), no font, or a file that
/// cannot be written.
pub fn write_run_figures(
    runs: &[PlotRun<'_>],
    period_s: f64,
    dir: &Path,
    prefix: &str,
) -> Result<Vec<PathBuf>, FigureError> {
    check_runs(runs, 3)?;
    // Values beyond the axes' limit are drawn at it: the drawing library's
    // pixel arithmetic overflows on coordinates near the largest double.
    let clamped: Vec<Option<Series>> = runs.iter().map(|r| clamp_series(r.series)).collect();
    let runs: Vec<PlotRun<'_>> = runs
        .iter()
        .zip(&clamped)
        .map(|(r, c)| PlotRun {
            series: c.as_ref().unwrap_or(r.series),
            ..*r
        })
        .collect();
    let runs = &runs[..];
    let dt = runs[0].series.dt();
    let window_steps = if dt > 0.0 {
        (period_s / dt).round().max(1.0) as usize
    } else {
        1
    };
    let input = RunsInput {
        runs,
        period_s,
        window_steps,
    };
    let mut out = Vec::new();
    for spec in &RUN_FIGURES {
        let draw = spec.draw.expect("a figure of runs is drawn from runs");
        out.extend(draw(&input, &dir.join(format!("{prefix}{}", spec.name)))?);
    }
    Ok(out)
}

/// `s` with every value clamped to +-[`AXIS_LIMIT`], or `None` when
/// none is beyond it (the common case: no copy).
fn clamp_series(s: &Series) -> Option<Series> {
    let lim = AXIS_LIMIT;
    let cols = || {
        [&s.x, &s.y, &s.target_x, &s.target_y]
            .into_iter()
            .chain(&s.theta)
            .chain(&s.omega)
            .chain(&s.tau)
    };
    if cols().all(|c| c.iter().all(|v| v.abs() <= lim || v.is_nan())) {
        return None;
    }
    let clamp = |c: &Vec<f64>| c.iter().map(|v| v.clamp(-lim, lim)).collect::<Vec<f64>>();
    let many = |cs: &Vec<Vec<f64>>| cs.iter().map(clamp).collect::<Vec<_>>();
    Some(Series {
        t: s.t.clone(),
        x: clamp(&s.x),
        y: clamp(&s.y),
        target_x: clamp(&s.target_x),
        target_y: clamp(&s.target_y),
        theta: many(&s.theta),
        omega: many(&s.omega),
        tau: many(&s.tau),
    })
}

/// Draws the energy per cycle of each curve, with the paper's points, as
/// `dir/fig_energy.png` and `.svg`. Returns the files written.
///
/// # Errors
///
/// As [`write_run_figures`].
pub fn write_energy_figure(
    curves: &[EnergyCurve<'_>],
    dir: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    save(&EnergyFigure { curves }, &dir.join(ENERGY_FIGURE.name))
}

/// Draws the fidelity study's compatibility figure as `base.png` and
/// `base.svg`. Returns the files written.
///
/// # Errors
///
/// No font, or a file that cannot be written.
pub fn write_compatibility_figure(
    points: &[CompatibilityPoint],
    chosen: Option<CompatibilityPoint>,
    base: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    save(&CompatibilityFigure { points, chosen }, base)
}

/// Draws a [`LinesFigure`] as `base.png` and `base.svg`. Returns the files
/// written.
///
/// # Errors
///
/// No font, or a file that cannot be written.
pub fn write_lines_figure(figure: &LinesFigure, base: &Path) -> Result<Vec<PathBuf>, FigureError> {
    save(figure, base)
}

/// Draws the fidelity study's P2 trade-off figure as `base.png` and
/// `base.svg`: the `points`, the least ratio of each band (lower edge m,
/// upper edge m, ratio), the `chosen` point, level a's tracking cap
/// `cap_m` (m) and P2's `threshold`. Returns the files written.
///
/// # Errors
///
/// No font, or a file that cannot be written.
pub fn write_tradeoff_figure(
    points: &[TradeoffFigurePoint],
    bands: &[(f64, f64, f64)],
    chosen: Option<TradeoffFigurePoint>,
    cap_m: f64,
    threshold: f64,
    base: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    save(
        &TradeoffFigure {
            points,
            bands,
            chosen,
            cap_m,
            threshold,
        },
        base,
    )
}

/// `reach optimal`'s figure ([`FrontPath`]): the front (the exact optimum
/// first) and each controller's per-cycle path, at `base`.png and .svg.
///
/// # Errors
///
/// A [`FigureError`] naming the file.
pub fn write_front_figure(
    front: &[(f64, f64)],
    paths: &[FrontPath],
    title: &str,
    base: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    save(
        &FrontFigure {
            front,
            paths,
            title,
        },
        base,
    )
}
