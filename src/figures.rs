//! The paper's figures redrawn from our time series, each as PNG and SVG:
//! fig. 3 (endpoint path), fig. 4 (joint phase portraits), fig. 5 (torque
//! phase portraits), fig. 6 (shoulder torque) and the energy per cycle with
//! Table I's points. As in the paper, time is shown by colour: the "cool"
//! map for PD, "jet" for tacit learning, with a colour bar for time.
//!
//! Text is drawn with a TrueType font read at run time ([`init_font`]):
//! Debian's fonts-dejavu-core provides the default one. Every file is written
//! atomically ([`crate::output::write_atomic`]).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{anyhow, Context};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::claims::{alignment_ratio, decimate, format_number, windows};
use crate::output::write_atomic;
use crate::series::Series;

/// Where a sans-serif TrueType font is looked for, in order (after the file
/// named by the `REACH_FONT` environment variable).
pub const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
];

const FONT: &str = "sans-serif";

/// Loads the font for figure text once per process: the file named by
/// `$REACH_FONT` is tried first, then each of [`FONT_PATHS`]; the first that
/// reads and parses is used. An error says what to install.
pub fn init_font() -> anyhow::Result<()> {
    static FONT_STATE: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let state = FONT_STATE.get_or_init(|| {
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(p) = std::env::var_os("REACH_FONT") {
            candidates.push(PathBuf::from(p));
        }
        candidates.extend(FONT_PATHS.iter().map(PathBuf::from));
        for p in &candidates {
            if let Ok(bytes) = std::fs::read(p) {
                // The font table wants 'static bytes: one font per process.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok() {
                    return Ok(p.clone());
                }
            }
        }
        Err(format!(
            "no usable TrueType font for figure text: tried {} (install Debian's fonts-dejavu-core, \
             or set REACH_FONT to a .ttf file)",
            candidates
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    });
    state.as_ref().map(|_| ()).map_err(|e| anyhow!("{e}"))
}

/// A colour map from [0, 1] (start to end of the run) to a colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Colormap {
    /// Matlab's "cool": cyan to magenta (the paper's PD).
    Cool,
    /// Matlab's "jet": dark blue, cyan, yellow, red (the paper's tacit).
    Jet,
}

impl Colormap {
    /// The colour at `u` in [0, 1] (clamped).
    pub fn at(self, u: f64) -> RGBColor {
        let u = if u.is_finite() {
            u.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let byte = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        match self {
            Colormap::Cool => RGBColor(byte(u), byte(1.0 - u), 255),
            Colormap::Jet => {
                let f = |c: f64| 1.5 - (4.0 * u - c).abs();
                RGBColor(byte(f(3.0)), byte(f(2.0)), byte(f(1.0)))
            }
        }
    }

    /// One colour standing for the whole map (legends, solid lines).
    pub fn solid(self) -> RGBColor {
        match self {
            Colormap::Cool => self.at(0.8),
            Colormap::Jet => self.at(0.9),
        }
    }

    /// Its name, as in Matlab.
    pub fn name(self) -> &'static str {
        match self {
            Colormap::Cool => "cool",
            Colormap::Jet => "jet",
        }
    }
}

/// One run to draw.
#[derive(Debug, Clone, Copy)]
pub struct PlotRun<'a> {
    /// Its name in titles and legends ("PD", "tacit").
    pub label: &'a str,
    /// Its time series.
    pub series: &'a Series,
    /// Its time colour map.
    pub cmap: Colormap,
}

impl<'a> PlotRun<'a> {
    /// The paper's pair: PD in the cool map, tacit learning in jet.
    pub fn pd_and_tacit(pd: &'a Series, tacit: &'a Series) -> [PlotRun<'a>; 2] {
        [
            PlotRun {
                label: "PD",
                series: pd,
                cmap: Colormap::Cool,
            },
            PlotRun {
                label: "tacit",
                series: tacit,
                cmap: Colormap::Jet,
            },
        ]
    }
}

/// How finely curves are drawn: PNGs take many points cheaply, SVGs pay
/// for each.
#[derive(Debug, Clone, Copy)]
struct Detail {
    /// Points kept per curve.
    max_points: usize,
    /// Length (s) of a stretch of curve drawn in one colour.
    chunk_s: f64,
}

const PNG_DETAIL: Detail = Detail {
    max_points: 30_000,
    chunk_s: 0.1,
};
const SVG_DETAIL: Detail = Detail {
    max_points: 3_000,
    chunk_s: 0.25,
};

type Area<DB> = DrawingArea<DB, Shift>;
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A figure that any plotters backend can draw.
trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static;
}

/// Writes `fig` as `base.png` and `base.svg`, returning both paths.
fn save(fig: &impl Figure, base: &Path) -> anyhow::Result<Vec<PathBuf>> {
    init_font()?;
    let (w, h) = fig.size();
    let png_path = base.with_extension("png");
    let svg_path = base.with_extension("svg");
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        fig.draw(&root, PNG_DETAIL)
            .with_context(|| format!("drawing {}", png_path.display()))?;
        root.present()?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&rgb)?;
        writer.finish()?;
    }
    write_atomic(&png_path, &png_bytes)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        fig.draw(&root, SVG_DETAIL)
            .with_context(|| format!("drawing {}", svg_path.display()))?;
        root.present()?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png_path, svg_path])
}

// ---------------------------------------------------------------------------
// Drawing helpers
// ---------------------------------------------------------------------------

fn font(size: f64) -> FontDesc<'static> {
    (FONT, size).into_font()
}

/// A tick label: at most 4 decimals, trailing zeros dropped.
fn tick(v: &f64) -> String {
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
fn axes<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x_desc: &str,
    y_desc: &str,
) -> anyhow::Result<()>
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

/// The range of `values` padded by 5 % each side (a unit range around a
/// constant).
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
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
fn from_time(s: &Series, t_from: f64) -> usize {
    let k = s.t.partition_point(|&t| t < t_from);
    if k >= s.len() {
        0
    } else {
        k
    }
}

/// A range over several runs' columns, from `t_from` on.
fn shared_range<'a>(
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
fn time_colored_curve<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    t: &[f64],
    xs: &[f64],
    ys: &[f64],
    cmap: Colormap,
    (t0, t1): (f64, f64),
    width: u32,
    detail: Detail,
) -> anyhow::Result<()>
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
    let mut flush = |run: &mut Vec<(f64, f64)>, tm: f64, keep_last: bool| -> anyhow::Result<()> {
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
fn colorbar<DB: DrawingBackend>(
    area: &Area<DB>,
    cmap: Colormap,
    (t0, t1): (f64, f64),
    top: u32,
    bottom: u32,
) -> anyhow::Result<()>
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
fn columns<DB: DrawingBackend>(root: &Area<DB>, n: usize) -> Vec<(Area<DB>, Area<DB>)> {
    root.split_evenly((1, n.max(1)))
        .into_iter()
        .map(|col| {
            let (w, _) = col.dim_in_pixel();
            col.split_horizontally(w as i32 - 80)
        })
        .collect()
}

/// The time span of the runs (s).
fn time_span(runs: &[PlotRun<'_>]) -> (f64, f64) {
    let t0 = runs
        .iter()
        .filter_map(|r| r.series.t.first())
        .fold(f64::INFINITY, |a, &b| a.min(b));
    let t1 = runs
        .iter()
        .filter_map(|r| r.series.t.last())
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    if t0.is_finite() && t1 > t0 {
        (t0, t1)
    } else {
        (0.0, 1.0)
    }
}

fn check_runs(runs: &[PlotRun<'_>], joints: usize) -> anyhow::Result<()> {
    if runs.is_empty() {
        anyhow::bail!("no run to draw");
    }
    for r in runs {
        if r.series.joints() != joints {
            anyhow::bail!(
                "{}: the figures need the paper's {joints} joints, the series has {}",
                r.label,
                r.series.joints()
            );
        }
        if r.series.len() < 2 {
            anyhow::bail!("{}: a series of at least 2 rows is needed", r.label);
        }
    }
    Ok(())
}

/// A figure's width (px) for `n` columns of `column` px, wide enough for
/// its title.
fn width(column: u32, n: usize) -> u32 {
    (column * n as u32 + 40).max(840)
}

const JOINT_NAMES: [&str; 3] = ["shoulder", "elbow", "wrist"];

/// Caption fonts and sizes shared by the figures.
const TITLE_PX: f64 = 24.0;
const CAPTION_PX: f64 = 19.0;
const LABEL_PX: f64 = 14.0;
const DESC_PX: f64 = 16.0;

// ---------------------------------------------------------------------------
// Fig. 3: endpoint path
// ---------------------------------------------------------------------------

struct PathFigure<'a> {
    runs: &'a [PlotRun<'a>],
    /// The task cycle (s): the target's path is drawn over the last one.
    period_s: f64,
}

impl Figure for PathFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (width(560, self.runs.len()), 680)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(
            "Fig. 3: endpoint path (x, y), coloured by time; black: the target's path",
            font(TITLE_PX),
        )?;
        let span = time_span(self.runs);
        let (mut x0, mut x1) = padded_range(
            self.runs
                .iter()
                .flat_map(|r| r.series.x.iter().chain(&r.series.target_x).copied()),
        );
        let (mut y0, mut y1) = padded_range(
            self.runs
                .iter()
                .flat_map(|r| r.series.y.iter().chain(&r.series.target_y).copied()),
        );
        let cols = columns(&root, self.runs.len());
        // Equal scales on both axes: widen the narrower range to the
        // plotting area's aspect ratio.
        let (pw, ph) = cols[0].0.dim_in_pixel();
        let (plot_w, plot_h) = (pw as f64 - 90.0, ph as f64 - 100.0);
        let (sx, sy) = ((x1 - x0) / plot_w, (y1 - y0) / plot_h);
        if sx < sy {
            let grow = 0.5 * (sy * plot_w - (x1 - x0));
            (x0, x1) = (x0 - grow, x1 + grow);
        } else {
            let grow = 0.5 * (sx * plot_h - (y1 - y0));
            (y0, y1) = (y0 - grow, y1 + grow);
        }
        for (run, (panel, bar)) in self.runs.iter().zip(&cols) {
            let s = run.series;
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!("{} ({} map)", run.label, run.cmap.name()),
                    font(CAPTION_PX),
                )
                .margin(10)
                .x_label_area_size(45)
                .y_label_area_size(65)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            axes(&mut chart, "x (m)", "y (m)")?;
            let k = from_time(s, s.t[s.len() - 1] - self.period_s);
            let target: Vec<(f64, f64)> = decimate(
                &s.target_x[k..]
                    .iter()
                    .zip(&s.target_y[k..])
                    .map(|(x, y)| (*x, *y))
                    .collect::<Vec<_>>(),
                400,
            );
            // Dots rather than a wide line: plotters draws wide vertical
            // lines hollow.
            chart.draw_series(
                target
                    .into_iter()
                    .map(|p| Circle::new(p, 2, BLACK.filled())),
            )?;
            time_colored_curve(&mut chart, &s.t, &s.x, &s.y, run.cmap, span, 2, detail)?;
            colorbar(bar, run.cmap, span, 10 + 30, 10 + 45)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Fig. 4: joint phase portraits
// ---------------------------------------------------------------------------

struct PhaseFigure<'a> {
    runs: &'a [PlotRun<'a>],
    /// Axis ranges are taken from this time on (s), so that the start-up
    /// transient does not squeeze the steady loops.
    range_from_s: f64,
}

impl Figure for PhaseFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (width(520, self.runs.len()), 1120)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!(
                "Fig. 4: joint phase portraits, coloured by time (axes fit t >= {} s)",
                self.range_from_s
            ),
            font(TITLE_PX),
        )?;
        let span = time_span(self.runs);
        let cols = columns(&root, self.runs.len());
        let ranges: Vec<((f64, f64), (f64, f64))> = (0..3)
            .map(|j| {
                (
                    shared_range(self.runs, self.range_from_s, |s| &s.theta[j]),
                    shared_range(self.runs, self.range_from_s, |s| &s.omega[j]),
                )
            })
            .collect();
        for (run, (panel, bar)) in self.runs.iter().zip(&cols) {
            let s = run.series;
            let rows = panel.split_evenly((3, 1));
            for (j, area) in rows.iter().enumerate() {
                let ((a0, a1), (w0, w1)) = ranges[j];
                let mut chart = ChartBuilder::on(area)
                    .caption(
                        format!("{}: {}", run.label, JOINT_NAMES[j]),
                        font(CAPTION_PX),
                    )
                    .margin(8)
                    .x_label_area_size(42)
                    .y_label_area_size(62)
                    .build_cartesian_2d(a0..a1, w0..w1)?;
                axes(
                    &mut chart,
                    &format!("θ{} (rad)", j + 1),
                    &format!("dθ{}/dt (rad/s)", j + 1),
                )?;
                time_colored_curve(
                    &mut chart,
                    &s.t,
                    &s.theta[j],
                    &s.omega[j],
                    run.cmap,
                    span,
                    1,
                    detail,
                )?;
            }
            colorbar(bar, run.cmap, span, 40, 50)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Fig. 5: torque phase portraits
// ---------------------------------------------------------------------------

struct TorquePhaseFigure<'a> {
    runs: &'a [PlotRun<'a>],
    range_from_s: f64,
    /// Samples per cycle, for the last-cycle alignment ratio printed in
    /// each panel.
    window_steps: usize,
}

impl Figure for TorquePhaseFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (width(520, self.runs.len()), 820)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!(
                "Fig. 5: torque phase portraits, coloured by time (axes fit t >= {} s)",
                self.range_from_s
            ),
            font(TITLE_PX),
        )?;
        let span = time_span(self.runs);
        let cols = columns(&root, self.runs.len());
        // (x joint, y joint): shoulder-elbow, wrist-elbow.
        let pairs = [(0usize, 1usize), (2, 1)];
        let ranges: Vec<((f64, f64), (f64, f64))> = pairs
            .iter()
            .map(|&(a, b)| {
                (
                    shared_range(self.runs, self.range_from_s, |s| &s.tau[a]),
                    shared_range(self.runs, self.range_from_s, |s| &s.tau[b]),
                )
            })
            .collect();
        for (run, (panel, bar)) in self.runs.iter().zip(&cols) {
            let s = run.series;
            let last = windows(s.len(), self.window_steps).pop();
            let rows = panel.split_evenly((2, 1));
            for (p, area) in rows.iter().enumerate() {
                let (a, b) = pairs[p];
                let ((x0, x1), (y0, y1)) = ranges[p];
                let mut chart = ChartBuilder::on(area)
                    .caption(
                        format!("{}: {}-{}", run.label, JOINT_NAMES[a], JOINT_NAMES[b]),
                        font(CAPTION_PX),
                    )
                    .margin(8)
                    .x_label_area_size(42)
                    .y_label_area_size(62)
                    .build_cartesian_2d(x0..x1, y0..y1)?;
                axes(
                    &mut chart,
                    &format!("τ{} {} torque (N m)", a + 1, JOINT_NAMES[a]),
                    &format!("τ{} {} torque (N m)", b + 1, JOINT_NAMES[b]),
                )?;
                time_colored_curve(
                    &mut chart, &s.t, &s.tau[a], &s.tau[b], run.cmap, span, 1, detail,
                )?;
                let text = match last
                    .clone()
                    .and_then(|r| alignment_ratio(&s.tau[a][r.clone()], &s.tau[b][r]))
                {
                    Some(q) => format!("last-cycle alignment ratio {}", format_number(q)),
                    None => "no complete cycle".to_string(),
                };
                chart.draw_series(std::iter::once(Text::new(
                    text,
                    (x0 + 0.03 * (x1 - x0), y1 - 0.04 * (y1 - y0)),
                    font(LABEL_PX),
                )))?;
            }
            colorbar(bar, run.cmap, span, 40, 50)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Fig. 6: shoulder torque over time
// ---------------------------------------------------------------------------

struct ShoulderTorqueFigure<'a> {
    runs: &'a [PlotRun<'a>],
    range_from_s: f64,
    /// Length of the zoomed last stretch (s).
    zoom_s: f64,
}

impl Figure for ShoulderTorqueFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 820)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!(
                "Fig. 6: shoulder torque τ1 over time (axes fit t >= {} s)",
                self.range_from_s
            ),
            font(TITLE_PX),
        )?;
        let span = time_span(self.runs);
        let (y0, y1) = shared_range(self.runs, self.range_from_s, |s| &s.tau[0]);
        let (top, bottom) = root.split_vertically(410);
        let names: Vec<String> = self
            .runs
            .iter()
            .map(|r| format!("{} ({})", r.label, r.cmap.name()))
            .collect();
        let mut chart = ChartBuilder::on(&top)
            .caption(
                format!("whole run, coloured by time: {}", names.join(", ")),
                font(CAPTION_PX),
            )
            .margin(10)
            .x_label_area_size(42)
            .y_label_area_size(70)
            .build_cartesian_2d(span.0..span.1, y0..y1)?;
        axes(&mut chart, "t (s)", "τ1 (N m)")?;
        for run in self.runs {
            let s = run.series;
            time_colored_curve(&mut chart, &s.t, &s.t, &s.tau[0], run.cmap, span, 1, detail)?;
        }
        let z0 = (span.1 - self.zoom_s).max(span.0);
        let mut chart = ChartBuilder::on(&bottom)
            .caption(format!("the last {} s", self.zoom_s), font(CAPTION_PX))
            .margin(10)
            .x_label_area_size(42)
            .y_label_area_size(70)
            .build_cartesian_2d(z0..span.1, y0..y1)?;
        axes(&mut chart, "t (s)", "τ1 (N m)")?;
        for run in self.runs {
            let s = run.series;
            let k = s.t.partition_point(|&t| t < z0);
            let pts: Vec<(f64, f64)> = decimate(
                &s.t[k..]
                    .iter()
                    .zip(&s.tau[0][k..])
                    .map(|(t, v)| (*t, *v))
                    .collect::<Vec<_>>(),
                detail.max_points / 4,
            );
            let c = run.cmap.solid();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
                .label(run.label.to_string())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .label_font(font(DESC_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Energy per cycle
// ---------------------------------------------------------------------------

/// One run's energy per cycle: (window end (s), E (J)).
pub struct EnergyCurve<'a> {
    /// Name in the legend.
    pub label: &'a str,
    /// Its colour map (the solid colour is used).
    pub cmap: Colormap,
    /// (t_end (s), E (J)) per window.
    pub points: Vec<(f64, f64)>,
    /// The paper's (t (s), E (J)) for this controller, if any.
    pub paper: Vec<(f64, f64)>,
}

struct EnergyFigure<'a> {
    curves: &'a [EnergyCurve<'a>],
}

impl EnergyFigure<'_> {
    /// One panel: our curves, and the paper's points when `paper`; the
    /// energy axis from 0 (`paper`) or fitted to our curves.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        caption: &str,
        paper: bool,
    ) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        let pts = || {
            self.curves.iter().flat_map(move |c| {
                c.points
                    .iter()
                    .chain(if paper { &c.paper[..] } else { &[][..] })
            })
        };
        let t1 = pts().map(|p| p.0).fold(2.0f64, f64::max);
        let (e0, e1) = if paper {
            (0.0, pts().map(|p| p.1).fold(1.0f64, f64::max) * 1.1)
        } else {
            padded_range(pts().map(|p| p.1))
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, font(CAPTION_PX))
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(0.0..t1 + 1.0, e0..e1)?;
        axes(
            &mut chart,
            "end of the 2-s window, t (s)",
            "energy per cycle E (J)",
        )?;
        for c in self.curves {
            let col = c.cmap.solid();
            chart
                .draw_series(LineSeries::new(
                    c.points.iter().copied(),
                    col.stroke_width(2),
                ))?
                .label(format!("{} (ours)", c.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(2))
                });
            chart.draw_series(c.points.iter().map(|&p| Circle::new(p, 3, col.filled())))?;
            if paper && !c.paper.is_empty() {
                chart.draw_series(LineSeries::new(
                    c.paper.iter().copied(),
                    col.mix(0.6).stroke_width(1),
                ))?;
                chart
                    .draw_series(
                        c.paper
                            .iter()
                            .map(|&p| TriangleMarker::new(p, 7, col.stroke_width(2))),
                    )?
                    .label(format!("{} (paper, Table I)", c.label))
                    .legend(move |(x, y)| TriangleMarker::new((x + 12, y), 7, col.stroke_width(2)));
            }
        }
        chart
            .configure_series_labels()
            .label_font(font(DESC_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        Ok(())
    }
}

impl Figure for EnergyFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1300, 620)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, _detail: Detail) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(
            "Energy per 2-s cycle, E = 2π Σ ∫ |τ dθ/dt| dt (Table I)",
            font(TITLE_PX),
        )?;
        let (left, right) = root.split_horizontally(700);
        self.panel(&left, "ours beside the paper's Table I", true)?;
        self.panel(&right, "ours, energy axis zoomed", false)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Public entry points
// ---------------------------------------------------------------------------

/// The base names (without extension) of the single-run figures, in order.
pub const RUN_FIGURES: [&str; 4] = [
    "fig3_path",
    "fig4_phase",
    "fig5_torque_phase",
    "fig6_shoulder_torque",
];

/// The base name of the energy figure.
pub const ENERGY_FIGURE: &str = "fig_energy";

/// Draws figs. 3-6 for `runs` (one or several, side by side) into `dir`, as
/// `{prefix}fig3_path.png` and `.svg` and so on. `period_s` is the task
/// cycle (s): axes of the phase and torque figures fit the data after the
/// first cycle, and fig. 5 prints the last cycle's alignment ratio.
/// Returns the files written.
pub fn write_run_figures(
    runs: &[PlotRun<'_>],
    period_s: f64,
    dir: &Path,
    prefix: &str,
) -> anyhow::Result<Vec<PathBuf>> {
    check_runs(runs, 3)?;
    let dt = runs[0].series.dt();
    let window_steps = if dt > 0.0 {
        (period_s / dt).round().max(1.0) as usize
    } else {
        1
    };
    let base = |name: &str| dir.join(format!("{prefix}{name}"));
    let mut out = Vec::new();
    out.extend(save(&PathFigure { runs, period_s }, &base(RUN_FIGURES[0]))?);
    out.extend(save(
        &PhaseFigure {
            runs,
            range_from_s: period_s,
        },
        &base(RUN_FIGURES[1]),
    )?);
    out.extend(save(
        &TorquePhaseFigure {
            runs,
            range_from_s: period_s,
            window_steps,
        },
        &base(RUN_FIGURES[2]),
    )?);
    out.extend(save(
        &ShoulderTorqueFigure {
            runs,
            range_from_s: period_s,
            zoom_s: 3.0 * period_s,
        },
        &base(RUN_FIGURES[3]),
    )?);
    Ok(out)
}

/// Draws the energy per cycle of each curve, with the paper's points, as
/// `dir/fig_energy.png` and `.svg`. Returns the files written.
pub fn write_energy_figure(curves: &[EnergyCurve<'_>], dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    save(&EnergyFigure { curves }, &dir.join(ENERGY_FIGURE))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3-joint series of `seconds` at `dt`: sines at 0.5 Hz.
    pub(crate) fn synthetic(seconds: f64, dt: f64, phase: f64) -> Series {
        let n = (seconds / dt).round() as usize;
        let w = std::f64::consts::PI;
        let col = |f: &dyn Fn(f64) -> f64| (0..n).map(|k| f(k as f64 * dt)).collect::<Vec<_>>();
        Series {
            t: col(&|t| t),
            x: col(&|t| 0.3 + 0.02 * (w * t + phase).cos()),
            y: col(&|t| -0.3 - 0.18 * (w * t).sin()),
            target_x: col(&|_| 0.3),
            target_y: col(&|t| -0.3 - 0.2 * (w * t).sin()),
            theta: (0..3)
                .map(|i| col(&|t| 0.2 * (i + 1) as f64 * (w * t + phase).sin()))
                .collect(),
            omega: (0..3)
                .map(|i| col(&|t| 0.2 * w * (i + 1) as f64 * (w * t + phase).cos()))
                .collect(),
            tau: (0..3)
                .map(|i| {
                    col(&|t| {
                        0.5 / (i + 1) as f64 * (w * t).sin()
                            + 0.1 * (2.0 * w * t).cos() * (-t).exp()
                    })
                })
                .collect(),
        }
    }

    /// (width, height) from a PNG's IHDR chunk, after checking the magic.
    pub(crate) fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert!(bytes.len() > 33, "PNG too short");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&bytes[12..16], b"IHDR", "IHDR first");
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        (be(&bytes[16..20]), be(&bytes[20..24]))
    }

    /// (width, height) attributes of an SVG's root element.
    pub(crate) fn svg_size(text: &str) -> (u32, u32) {
        let start = text.find("<svg").expect("an <svg element");
        let tag = &text[start..start + text[start..].find('>').expect("tag end")];
        let attr = |name: &str| -> u32 {
            let pat = format!(" {name}=\"");
            let i = tag.find(&pat).unwrap_or_else(|| panic!("{name} in {tag}")) + pat.len();
            let j = tag[i..].find('"').unwrap() + i;
            tag[i..j].trim_end_matches("px").parse().unwrap()
        };
        assert!(text.trim_end().ends_with("</svg>"), "SVG closed");
        (attr("width"), attr("height"))
    }

    #[test]
    fn colormaps_span_their_ends() {
        assert_eq!(Colormap::Cool.at(0.0), RGBColor(0, 255, 255));
        assert_eq!(Colormap::Cool.at(1.0), RGBColor(255, 0, 255));
        assert_eq!(Colormap::Jet.at(0.0), RGBColor(0, 0, 128));
        assert_eq!(Colormap::Jet.at(0.5), RGBColor(128, 255, 128));
        assert_eq!(Colormap::Jet.at(1.0), RGBColor(128, 0, 0));
        assert_eq!(Colormap::Jet.at(f64::NAN), Colormap::Jet.at(0.0));
    }

    #[test]
    fn padded_ranges() {
        assert_eq!(padded_range([0.0, 10.0].into_iter()), (-0.5, 10.5));
        let (lo, hi) = padded_range([2.0, 2.0].into_iter());
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(padded_range(std::iter::empty()), (-1.0, 1.0));
    }

    #[test]
    fn figures_are_valid_png_and_svg_of_the_expected_size() {
        let dir = tempfile::tempdir().unwrap();
        let pd = synthetic(6.0, 0.004, 0.3);
        let tacit = synthetic(6.0, 0.004, 0.0);
        let runs = PlotRun::pd_and_tacit(&pd, &tacit);
        let files = write_run_figures(&runs, 2.0, dir.path(), "").unwrap();
        let curves = [EnergyCurve {
            label: "PD",
            cmap: Colormap::Cool,
            points: vec![(2.0, 11.0), (4.0, 10.0), (6.0, 10.0)],
            paper: vec![(2.0, 30.1), (10.0, 20.3)],
        }];
        let energy = write_energy_figure(&curves, dir.path()).unwrap();
        assert_eq!(files.len(), 8);
        let expected = [
            (
                PathFigure {
                    runs: &runs,
                    period_s: 2.0,
                }
                .size(),
                "fig3_path",
            ),
            (
                PhaseFigure {
                    runs: &runs,
                    range_from_s: 2.0,
                }
                .size(),
                "fig4_phase",
            ),
            (
                TorquePhaseFigure {
                    runs: &runs,
                    range_from_s: 2.0,
                    window_steps: 500,
                }
                .size(),
                "fig5_torque_phase",
            ),
            ((1200, 820), "fig6_shoulder_torque"),
            (EnergyFigure { curves: &curves }.size(), "fig_energy"),
        ];
        for (size, name) in expected {
            let png = std::fs::read(dir.path().join(format!("{name}.png"))).unwrap();
            assert_eq!(png_size(&png), size, "{name}.png");
            let svg = std::fs::read_to_string(dir.path().join(format!("{name}.svg"))).unwrap();
            assert_eq!(svg_size(&svg), size, "{name}.svg");
            assert!(svg.len() < 2_000_000, "{name}.svg is {} bytes", svg.len());
            // Text made it into the picture.
            assert!(svg.contains("<text"), "{name}.svg has text");
        }
        assert!(files.iter().chain(&energy).all(|p| p.exists()));
        // Nothing but the figures is left behind (no temporary files).
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 10);
    }

    #[test]
    fn single_run_with_prefix_and_wrong_joint_count() {
        let dir = tempfile::tempdir().unwrap();
        let s = synthetic(3.0, 0.01, 0.0);
        let runs = [PlotRun {
            label: "run",
            series: &s,
            cmap: Colormap::Jet,
        }];
        let files = write_run_figures(&runs, 2.0, dir.path(), "run_").unwrap();
        assert!(files.iter().all(|p| p
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("run_fig")));
        let mut two = s.clone();
        two.theta.pop();
        two.omega.pop();
        two.tau.pop();
        let err = write_run_figures(
            &[PlotRun {
                label: "two",
                series: &two,
                cmap: Colormap::Jet,
            }],
            2.0,
            dir.path(),
            "",
        )
        .unwrap_err();
        assert!(err.to_string().contains("3 joints"), "{err}");
    }
}
