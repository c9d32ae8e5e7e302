//! An animated GIF of a run, or of two side by side (PD beside tacit
//! learning): the arm's segments at each frame, the target, and the
//! fingertip's trail over the last task cycle, drawn from time series and
//! the arm's segment lengths (`reach animate`). Frames are taken from the
//! series at the frame rate (decimated from the 1-ms samples), and their
//! number is bounded.

use std::path::Path;

use plotters::prelude::*;

use super::panel::{font, DESC_PX, LABEL_PX};
use super::{init_font, FigureError};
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

    /// The frames' sample indices in `s` (none when
    /// [`AnimationSpec::frame_count`] refuses).
    fn frames(&self, s: &Series) -> Vec<usize> {
        let n = self.frame_count().unwrap_or(0);
        (0..n)
            .map(|f| self.from_s + f as f64 / f64::from(self.fps))
            .map(|t| s.t.partition_point(|&x| x < t - 1e-9).min(s.len() - 1))
            .collect()
    }
}

const SIZE: u32 = 480;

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
        .bold_line_style(BLACK.mix(0.1))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let first = s.t.partition_point(|&t| t < s.t[k] - spec.trail_s);
    chart.draw_series(LineSeries::new(
        (first..=k).map(|i| (s.x[i], s.y[i])),
        RGBColor(214, 39, 40).mix(0.6).stroke_width(1),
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
        RGBColor(31, 119, 180).stroke_width(4),
    ))?;
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, BLACK.filled())))?;
    chart.draw_series(std::iter::once(Cross::new(
        (s.target_x[k], s.target_y[k]),
        7,
        RGBColor(44, 160, 44).stroke_width(2),
    )))?;
    Ok(())
}

/// Writes the animation of `runs` (runs of `arm` on one time grid), side by
/// side, to `path` as a GIF. Returns the number of frames.
///
/// # Errors
///
/// [`FigureError`] for no run, a series of another arm or another length,
/// a span outside the series or of more than [`MAX_FRAMES`] frames, no
/// font, or a file that cannot be written (it then does not appear).
pub fn write_animation(
    runs: &[AnimatedRun<'_>],
    arm: &Arm,
    spec: &AnimationSpec,
    path: &Path,
) -> Result<usize, FigureError> {
    let bad = |message: String| FigureError::Draw {
        file: Some(path.to_path_buf()),
        message,
    };
    let Some(first) = runs.first() else {
        return Err(bad("no run to animate".into()));
    };
    let s = first.series;
    for r in runs {
        if r.series.joints() != arm.len() || r.series.is_empty() || r.series.len() != s.len() {
            return Err(bad(format!(
                "{}: the series has {} joints and {} rows; the arm has {} joints and the first \
                 series {} rows",
                r.label,
                r.series.joints(),
                r.series.len(),
                arm.len(),
                s.len()
            )));
        }
    }
    let end = s.t[s.len() - 1];
    let ok_span = spec.from_s.is_finite()
        && spec.to_s.is_finite()
        && spec.from_s >= s.t[0] - 1e-9
        && spec.to_s <= end + 1e-9
        && spec.from_s <= spec.to_s;
    if !ok_span {
        return Err(bad(format!(
            "the span {} .. {} s must lie within the series' {} .. {end} s",
            spec.from_s, spec.to_s, s.t[0]
        )));
    }
    if spec.frame_count().is_none() {
        return Err(bad(format!(
            "{:.0} frames, more than {MAX_FRAMES}: shorten the span or lower the frame rate",
            ((spec.to_s - spec.from_s) * f64::from(spec.fps)).floor() + 1.0
        )));
    }
    let frames = spec.frames(s);
    init_font()?;
    let reach_m: f64 = arm.lengths().iter().sum();
    let mut file = AtomicFile::create(path)?;
    let write_err = |e: gif::EncodingError| {
        FigureError::Output(OutputError::Write {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })
    };
    {
        let (w, h) = (SIZE * runs.len() as u32, SIZE);
        let mut enc =
            gif::Encoder::new(file.writer(), w as u16, h as u16, &[]).map_err(write_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(write_err)?;
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        // GIF delays are in hundredths of a second.
        let delay = (100 / spec.fps.max(1)).max(1) as u16;
        for &k in &frames {
            {
                let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                root.fill(&WHITE)?;
                for (r, area) in runs.iter().zip(root.split_evenly((1, runs.len()))) {
                    panel(&area, r.label, r.series, arm, k, spec, reach_m)?;
                }
                root.present()?;
            }
            let mut f = gif::Frame::from_rgb_speed(w as u16, h as u16, &rgb, 10);
            f.delay = delay;
            enc.write_frame(&f).map_err(write_err)?;
        }
    }
    file.commit()?;
    Ok(frames.len())
}
