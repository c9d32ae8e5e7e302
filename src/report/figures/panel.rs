//! The panel helpers every figure shares: fonts and tick labels, axes,
//! ranges that fit the data, curves coloured by time, colour bars, and the
//! split of a figure into one column per run.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::colormap::Colormap;
use super::error::FigureError;
use super::figure::{Area, Detail, PlotRun};
use super::font::FONT;
use crate::analysis::measures::decimate;
use crate::sim::series::Series;

/// A chart with f64 axes.
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A white page under `title`: where every figure starts.
pub(super) fn page<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
) -> Result<Area<DB>, FigureError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    Ok(root.titled(title, font(TITLE_PX))?)
}

/// The page of a figure of runs (figs. 3-6) under `title`, and the runs'
/// time span: where those figures start. With `fit_from_s` the title says
/// that the axes fit the data from that time (s) on.
pub(super) fn run_page<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    runs: &[PlotRun<'_>],
    fit_from_s: Option<f64>,
) -> Result<(Area<DB>, (f64, f64)), FigureError>
where
    DB::ErrorType: 'static,
{
    let title = match fit_from_s {
        Some(t) => format!("{title} (axes fit t >= {t} s)"),
        None => title.to_string(),
    };
    Ok((page(root, &title)?, time_span(runs)))
}

pub(super) fn font(size: f64) -> FontDesc<'static> {
    (FONT, size).into_font()
}

/// A tick label: at most 4 decimals, trailing zeros dropped.
pub(super) fn tick(v: &f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Draws a chart's axes: tick labels, unit-bearing descriptions, a light
/// grid at the major ticks only.
pub(super) fn axes<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(font(LABEL_PX))
        .axis_desc_style(font(DESC_PX))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    Ok(())
}

/// The largest magnitude an axis reaches: values beyond it (finite, up to
/// 1.8e308) are drawn off the axis rather than stretching it, since the
/// drawing library's tick computation does not finish on spans near the
/// largest double.
pub(super) const AXIS_LIMIT: f64 = 1e100;

/// The range of `values` padded by 5 % each side (a unit range around a
/// constant), within +-[`AXIS_LIMIT`].
pub(super) fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-AXIS_LIMIT, AXIS_LIMIT))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let d = 0.1 * lo.abs().max(1e-3);
        return (lo - d, hi + d);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// The samples of `s` from time `t_from` (s) on (all of them if the run is
/// shorter).
pub(super) fn from_time(s: &Series, t_from: f64) -> usize {
    let k = s.t.partition_point(|&t| t < t_from);
    if k >= s.len() {
        0
    } else {
        k
    }
}

/// A range over several runs' columns, from `t_from` on.
pub(super) fn shared_range<'a>(
    runs: &'a [PlotRun<'a>],
    t_from: f64,
    col: impl Fn(&'a Series) -> &'a [f64],
) -> (f64, f64) {
    padded_range(runs.iter().flat_map(|r| {
        let k = from_time(r.series, t_from);
        col(r.series)[k..].iter().copied()
    }))
}

/// Draws the curve (`xs`, `ys`) coloured by time `t` with `cmap` over
/// [`t0`, `t1`], keeping to the chart's ranges (a stretch outside them is
/// left out rather than flattened onto the border).
#[allow(clippy::too_many_arguments)]
pub(super) fn time_colored_curve<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    t: &[f64],
    xs: &[f64],
    ys: &[f64],
    cmap: Colormap,
    (t0, t1): (f64, f64),
    width: u32,
    detail: Detail,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let xr = chart.x_range();
    let yr = chart.y_range();
    let inside = |x: f64, y: f64| x >= xr.start && x <= xr.end && y >= yr.start && y <= yr.end;
    let idx: Vec<usize> = decimate(&(0..t.len()).collect::<Vec<_>>(), detail.max_points);
    let span = (t1 - t0).max(1e-12);
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut run_t0 = f64::NAN;
    let mut flush =
        |run: &mut Vec<(f64, f64)>, tm: f64, keep_last: bool| -> Result<(), FigureError> {
            if run.len() >= 2 {
                let c = cmap.at((tm - t0) / span);
                chart.draw_series(LineSeries::new(run.iter().copied(), c.stroke_width(width)))?;
            }
            let last = run.last().copied();
            run.clear();
            if keep_last {
                run.extend(last);
            }
            Ok(())
        };
    for &k in &idx {
        let (x, y) = (xs[k], ys[k]);
        if !inside(x, y) {
            flush(&mut run, 0.5 * (run_t0 + t[k]), false)?;
            continue;
        }
        if run.is_empty() {
            run_t0 = t[k];
        }
        run.push((x, y));
        if t[k] - run_t0 >= detail.chunk_s {
            flush(&mut run, 0.5 * (run_t0 + t[k]), true)?;
            run_t0 = t[k];
        }
    }
    let t_last = idx.last().map_or(t0, |&k| t[k]);
    flush(&mut run, 0.5 * (run_t0 + t_last), false)?;
    Ok(())
}

/// A vertical colour bar for time over [`t0`, `t1`] (s).
pub(super) fn colorbar<DB: DrawingBackend>(
    area: &Area<DB>,
    cmap: Colormap,
    (t0, t1): (f64, f64),
    top: u32,
    bottom: u32,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_right(8)
        .y_label_area_size(0)
        .right_y_label_area_size(52)
        .x_label_area_size(0)
        .build_cartesian_2d(0.0..1.0, t0..t1)?
        .set_secondary_coord(0.0..1.0, t0..t1);
    let bands = 120;
    chart.draw_series((0..bands).map(|i| {
        let a = t0 + (t1 - t0) * i as f64 / bands as f64;
        let b = t0 + (t1 - t0) * (i + 1) as f64 / bands as f64;
        let c = cmap.at((i as f64 + 0.5) / bands as f64);
        Rectangle::new([(0.0, a), (1.0, b)], c.filled())
    }))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .disable_y_axis()
        .draw()?;
    chart
        .configure_secondary_axes()
        .y_desc(format!("t (s), {}", cmap.name()))
        .y_label_formatter(&tick)
        .label_style(font(14.0))
        .axis_desc_style(font(15.0))
        .draw()?;
    Ok(())
}

/// Splits `root` into one column per run, each a panel area and a narrow
/// colour-bar area on its right.
pub(super) fn columns<DB: DrawingBackend>(root: &Area<DB>, n: usize) -> Vec<(Area<DB>, Area<DB>)> {
    root.split_evenly((1, n.max(1)))
        .into_iter()
        .map(|col| {
            let (w, _) = col.dim_in_pixel();
            col.split_horizontally(w as i32 - 80)
        })
        .collect()
}

/// The time span of the runs (s).
pub(super) fn time_span(runs: &[PlotRun<'_>]) -> (f64, f64) {
    let t0 = runs
        .iter()
        .filter_map(|r| r.series.t.first())
        .fold(f64::INFINITY, |a, &b| a.min(b));
    let t1 = runs
        .iter()
        .filter_map(|r| r.series.t.last())
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let (t0, t1) = (t0.max(-AXIS_LIMIT), t1.min(AXIS_LIMIT));
    // A span below round-off of its ends would give the axis no ticks.
    if t0.is_finite() && t1 > t0 && (t1 - t0) > 1e-12 * t0.abs().max(t1.abs()) {
        (t0, t1)
    } else {
        (0.0, 1.0)
    }
}

pub(super) fn check_runs(runs: &[PlotRun<'_>], joints: usize) -> Result<(), FigureError> {
    if runs.is_empty() {
        return Err(FigureError::Runs("no run to draw".into()));
    }
    for r in runs {
        if r.series.joints() != joints {
            return Err(FigureError::Runs(format!(
                "{}: the figures need the paper's {joints} joints, the series has {}",
                r.label,
                r.series.joints()
            )));
        }
        if r.series.len() < 2 {
            return Err(FigureError::Runs(format!(
                "{}: a series of at least 2 rows is needed",
                r.label
            )));
        }
    }
    Ok(())
}

/// A figure's width (px) for `n` columns of `column` px, wide enough for
/// its title.
pub(super) fn width(column: u32, n: usize) -> u32 {
    (column * n as u32 + 40).max(840)
}

pub(super) const JOINT_NAMES: [&str; 3] = ["shoulder", "elbow", "wrist"];

/// Caption fonts and sizes shared by the figures.
pub(super) const TITLE_PX: f64 = 24.0;
pub(super) const CAPTION_PX: f64 = 19.0;
pub(super) const LABEL_PX: f64 = 14.0;
pub(super) const DESC_PX: f64 = 16.0;
