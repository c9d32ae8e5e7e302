//! An animated GIF of a run, or of two side by side (PD beside tacit
//! learning): the arm's segments at each frame, the target, and the
//! fingertip's trail over the last task cycle, drawn from time series and
//! the arm's segment lengths (`reach animate`). Frames are taken from the
//! series at the frame rate (decimated from the 1-ms samples), and their
//! number is bounded.

use std::path::Path;

use plotters::prelude::*;

use super::error::FigureError;
use super::font::init_font;
use super::gif_palette::{blend, Palette, Rgb};
use super::panel::{font, DESC_PX, LABEL_PX};
use crate::io::{AtomicFile, OutputError};
use crate::sim::model::Arm;
use crate::sim::series::Series;

/// The largest number of frames one animation may have.
pub const MAX_FRAMES: usize = 3000;

/// What to animate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationSpec {
    /// The first frame's time (s).
    pub from_s: f64,
    /// The last frame's time (s), at most the series' end.
    pub to_s: f64,
    /// Frames per second of simulated time (and of playback).
    pub fps: u32,
    /// The trail's length (s): one task cycle.
    pub trail_s: f64,
}

impl AnimationSpec {
    /// The number of frames, floor((to - from) fps) + 1; `None` when that
    /// is more than [`MAX_FRAMES`] or not a number. Counted in floating
    /// point before any conversion: a span of 1e308 s once saturated the
    /// count to `usize::MAX`, whose `+ 1` wrapped to 0 frames and an empty
    /// GIF.
    pub fn frame_count(&self) -> Option<usize> {
        let span = ((self.to_s - self.from_s) * f64::from(self.fps)).floor();
        (span >= 0.0 && span < MAX_FRAMES as f64).then(|| span as usize + 1)
    }

    /// The frames' times (s): from `from_s` at `1 / fps` steps (none when
    /// [`AnimationSpec::frame_count`] refuses).
    fn frame_times(&self) -> impl Iterator<Item = f64> + '_ {
        let n = self.frame_count().unwrap_or(0);
        (0..n).map(|f| self.from_s + f as f64 / f64::from(self.fps))
    }
}

/// The sample of `s` shown at time `t` (s): the first at or after it (to
/// round-off), or the last.
fn sample_at(s: &Series, t: f64) -> usize {
    s.t.partition_point(|&x| x < t - 1e-9).min(s.len() - 1)
}

const SIZE: u32 = 480;

/// The colours the animation draws with (and the palette's exact entries).
const WHITE_RGB: Rgb = [255, 255, 255];
const BLACK_RGB: Rgb = [0, 0, 0];
/// The arm's segments.
const ARM: Rgb = [31, 119, 180];
/// The fingertip's trail, drawn at [`TRAIL_ALPHA`].
const TRAIL: Rgb = [214, 39, 40];
const TRAIL_ALPHA: f64 = 0.6;
/// The target's cross.
const TARGET: Rgb = [44, 160, 44];
/// The grid's opacity (black over white).
const GRID_ALPHA: f64 = 0.1;

fn color(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// The palette of every frame: white, black, the grid, the inks and the
/// trail over each background exactly, then the blends of anti-aliased
/// edges: text and the joints' circles (black) over white and over the
/// arm, the cross and the arm's edges over white.
fn palette() -> Palette {
    let grid = blend(WHITE_RGB, BLACK_RGB, GRID_ALPHA);
    let trail = blend(WHITE_RGB, TRAIL, TRAIL_ALPHA);
    let exact = [
        WHITE_RGB,
        BLACK_RGB,
        grid,
        ARM,
        TARGET,
        trail,
        blend(grid, TRAIL, TRAIL_ALPHA),
        blend(trail, TRAIL, TRAIL_ALPHA),
    ];
    Palette::new(
        &exact,
        &[
            (WHITE_RGB, BLACK_RGB, 64),
            (ARM, BLACK_RGB, 16),
            (grid, BLACK_RGB, 16),
            (trail, BLACK_RGB, 16),
            (WHITE_RGB, TARGET, 16),
            (ARM, TARGET, 16),
            (trail, TARGET, 8),
            (WHITE_RGB, ARM, 16),
            (WHITE_RGB, TRAIL, 16),
        ],
    )
}

/// One run to animate.
#[derive(Debug, Clone, Copy)]
pub struct AnimatedRun<'a> {
    /// Its name in the panel's caption ("PD", "tacit").
    pub label: &'a str,
    /// Its series.
    pub series: &'a Series,
}

/// Draws run `s` at sample `k` into `area`.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    label: &str,
    s: &Series,
    arm: &Arm,
    k: usize,
    spec: &AnimationSpec,
    reach_m: f64,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let lim = reach_m * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{label}: t = {:.2} s", s.t[k]), font(DESC_PX))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(-lim..lim, -lim..lim)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(font(LABEL_PX))
        .bold_line_style(BLACK.mix(GRID_ALPHA))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let first = s.t.partition_point(|&t| t < s.t[k] - spec.trail_s);
    chart.draw_series(LineSeries::new(
        (first..=k).map(|i| (s.x[i], s.y[i])),
        color(TRAIL).mix(TRAIL_ALPHA).stroke_width(1),
    ))?;
    let theta: Vec<f64> = (0..s.joints()).map(|i| s.theta[i][k]).collect();
    let g = arm.geometry(&theta);
    let points: Vec<(f64, f64)> = g
        .joints
        .iter()
        .chain(std::iter::once(&g.tip))
        .map(|p| (p[0], p[1]))
        .collect();
    chart.draw_series(LineSeries::new(
        points.iter().copied(),
        color(ARM).stroke_width(4),
    ))?;
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, BLACK.filled())))?;
    chart.draw_series(std::iter::once(Cross::new(
        (s.target_x[k], s.target_y[k]),
        7,
        color(TARGET).stroke_width(2),
    )))?;
    Ok(())
}

/// Draws the frame at time `t` (s) of `runs`, side by side, into `rgb`
/// (3 bytes a pixel, [`SIZE`] high and `SIZE` wide per run).
fn render(
    rgb: &mut [u8],
    runs: &[AnimatedRun<'_>],
    arm: &Arm,
    spec: &AnimationSpec,
    t: f64,
    reach_m: f64,
) -> Result<(), FigureError> {
    let (w, h) = (SIZE * runs.len() as u32, SIZE);
    let root = BitMapBackend::with_buffer(rgb, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    for (r, area) in runs.iter().zip(root.split_evenly((1, runs.len()))) {
        let k = sample_at(r.series, t);
        panel(&area, r.label, r.series, arm, k, spec, reach_m)?;
    }
    root.present()?;
    Ok(())
}

/// One frame of `run` (a run of `arm`) at its last sample, as `reach
/// animate` draws it, the fingertip's trail over the last `trail_s`
/// seconds: `SIZE` by `SIZE` pixels (the returned height and width),
/// 3 bytes a pixel, rows from the top. What an environment's
/// `render()` shows.
///
/// # Errors
///
/// [`FigureError`] for a series of another arm or without rows, or no
/// font.
pub fn last_frame(
    run: AnimatedRun<'_>,
    arm: &Arm,
    trail_s: f64,
) -> Result<(Vec<u8>, u32, u32), FigureError> {
    let s = run.series;
    if s.joints() != arm.len() || s.is_empty() {
        return Err(FigureError::Draw {
            file: None,
            message: format!(
                "{}: the series has {} joints and {} rows; the arm has {} joints",
                run.label,
                s.joints(),
                s.len(),
                arm.len()
            ),
        });
    }
    init_font()?;
    let t = s.t[s.len() - 1];
    let spec = AnimationSpec {
        from_s: t,
        to_s: t,
        fps: 1,
        trail_s,
    };
    let mut rgb = vec![255u8; (SIZE * SIZE * 3) as usize];
    let reach_m: f64 = arm.lengths().iter().sum();
    render(&mut rgb, &[run], arm, &spec, t, reach_m)?;
    Ok((rgb, SIZE, SIZE))
}

/// Writes the animation of `runs` (runs of `arm`), side by side, to `path`
/// as a GIF; each run shows its sample at each frame's time, so runs of
/// other lengths or steps are drawn over the span they share. Calls
/// `progress(done, total)` after each frame. Returns the number of frames.
///
/// # Errors
///
/// [`FigureError`] for no run, a series of another arm or without rows, a
/// span outside any series or of more than [`MAX_FRAMES`] frames, no font,
/// or a file that cannot be written (it then does not appear).
pub fn write_animation(
    runs: &[AnimatedRun<'_>],
    arm: &Arm,
    spec: &AnimationSpec,
    path: &Path,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<usize, FigureError> {
    let bad = |message: String| FigureError::Draw {
        file: Some(path.to_path_buf()),
        message,
    };
    if runs.is_empty() {
        return Err(bad("no run to animate".into()));
    }
    for r in runs {
        let s = r.series;
        if s.joints() != arm.len() || s.is_empty() {
            return Err(bad(format!(
                "{}: the series has {} joints and {} rows; the arm has {} joints",
                r.label,
                s.joints(),
                s.len(),
                arm.len(),
            )));
        }
        let (start, end) = (s.t[0], s.t[s.len() - 1]);
        let ok_span = spec.from_s.is_finite()
            && spec.to_s.is_finite()
            && spec.from_s >= start - 1e-9
            && spec.to_s <= end + 1e-9
            && spec.from_s <= spec.to_s;
        if !ok_span {
            return Err(bad(format!(
                "{}: the span {} .. {} s must lie within the series' {start} .. {end} s",
                r.label, spec.from_s, spec.to_s
            )));
        }
    }
    let Some(total) = spec.frame_count() else {
        return Err(bad(format!(
            "{:.0} frames, more than {MAX_FRAMES}: shorten the span or lower the frame rate",
            ((spec.to_s - spec.from_s) * f64::from(spec.fps)).floor() + 1.0
        )));
    };
    init_font()?;
    let reach_m: f64 = arm.lengths().iter().sum();
    let mut pal = palette();
    let mut file = AtomicFile::create(path)?;
    let write_err = |e: gif::EncodingError| {
        FigureError::Output(OutputError::Write {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })
    };
    {
        let (w, h) = (SIZE * runs.len() as u32, SIZE);
        let mut enc = gif::Encoder::new(file.writer(), w as u16, h as u16, &pal.table())
            .map_err(write_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(write_err)?;
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        let mut indices = Vec::new();
        // GIF delays are in hundredths of a second.
        let delay = (100 / spec.fps.max(1)).max(1) as u16;
        for (done, t) in spec.frame_times().enumerate() {
            render(&mut rgb, runs, arm, spec, t, reach_m)?;
            pal.map_frame(&rgb, &mut indices);
            let f = gif::Frame {
                width: w as u16,
                height: h as u16,
                delay,
                buffer: std::borrow::Cow::Borrowed(&indices),
                ..gif::Frame::default()
            };
            enc.write_frame(&f).map_err(write_err)?;
            progress(done + 1, total);
        }
    }
    file.commit()?;
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::report::figures::tests::synthetic;

    /// Every pixel of a few frames of a run and of two comes back from the
    /// palette: the drawing's own colours exactly, the rest (blends over
    /// blends) within a small distance.
    #[test]
    fn the_palette_holds_the_frames_colours() {
        init_font().unwrap();
        let arm = Config::preset("paper").unwrap().arm().unwrap();
        let (a, b) = (synthetic(4.0, 0.01, 0.3), synthetic(3.0, 0.01, 0.0));
        let spec = AnimationSpec {
            from_s: 1.0,
            to_s: 2.9,
            fps: 2,
            trail_s: 2.0,
        };
        let reach_m: f64 = arm.lengths().iter().sum();
        let mut pal = palette();
        let exact: Vec<Rgb> = pal.colors().to_vec();
        let (mut far, mut worst, mut pixels) = (0usize, 0u32, 0usize);
        for runs in [
            &[AnimatedRun {
                label: "a",
                series: &a,
            }][..],
            &[
                AnimatedRun {
                    label: "a",
                    series: &a,
                },
                AnimatedRun {
                    label: "b",
                    series: &b,
                },
            ],
        ] {
            let mut rgb = vec![0u8; (SIZE * SIZE * 3) as usize * runs.len()];
            for t in spec.frame_times() {
                render(&mut rgb, runs, &arm, &spec, t, reach_m).unwrap();
                for p in rgb.chunks_exact(3) {
                    let c = [p[0], p[1], p[2]];
                    let q = exact[pal.index(c) as usize];
                    if exact.contains(&c) {
                        assert_eq!(q, c);
                    }
                    let d = (0..3).map(|i| q[i].abs_diff(c[i]) as u32).max().unwrap();
                    worst = worst.max(d);
                    far += usize::from(d > 8);
                    pixels += 1;
                }
            }
        }
        assert!(worst <= 32, "a pixel is {worst} off in a channel");
        assert!(
            far * 10_000 < pixels,
            "{far} of {pixels} pixels are more than 8 off"
        );
    }
}
