//! The paper's figures redrawn from our time series, each as PNG and SVG:
//! fig. 3 (endpoint path, `path.rs`), fig. 4 (joint phase portraits,
//! `phase.rs`), fig. 5 (torque phase portraits, `torque_phase.rs`), fig. 6
//! (shoulder torque, `shoulder_torque.rs`) and the energy per cycle with
//! Table I's points (`energy.rs`), all drawn with the shared helpers of
//! `panel.rs`. As in the paper, time is shown by colour: the "cool" map for
//! PD, "jet" for tacit learning ([`colormap`]), with a colour bar for time.
//!
//! Text is drawn with a TrueType font read at run time ([`font`]). Every
//! file is written atomically ([`crate::io::write_atomic`]).

pub mod animation;
pub mod colormap;
mod compatibility;
mod energy;
pub mod font;
mod gif_palette;
mod legend;
mod lines;
mod panel;
mod path;
mod phase;
mod shoulder_torque;
mod torque_phase;

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use thiserror::Error;

pub use colormap::Colormap;
pub use compatibility::CompatibilityPoint;
pub use energy::EnergyCurve;
pub use font::{init_font, FONT_PATHS};
pub use lines::{Line, LinePanel, LinesFigure};

use crate::io::{write_atomic, OutputError};
use crate::sim::series::Series;
use compatibility::CompatibilityFigure;
use energy::EnergyFigure;
use panel::{check_runs, Area};
use path::PathFigure;
use phase::PhaseFigure;
use shoulder_torque::ShoulderTorqueFigure;
use torque_phase::TorquePhaseFigure;

/// Why a figure could not be made.
#[derive(Debug, Error)]
pub enum FigureError {
    /// No usable font for the text.
    #[error("{0}")]
    Font(String),
    /// The runs cannot be drawn as these figures (checked first).
    #[error("{0}")]
    Runs(String),
    /// The drawing library failed.
    #[error("drawing{}: {message}", file.as_ref().map(|f| format!(" {}", f.display())).unwrap_or_default())]
    Draw {
        /// The file being drawn, when known.
        file: Option<PathBuf>,
        /// The library's message.
        message: String,
    },
    /// The PNG could not be encoded.
    #[error("encoding a PNG: {0}")]
    Encode(#[from] png::EncodingError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// One of the above, while drawing the figures of a named run.
    #[error("drawing the figures of {stem}: {source}")]
    Of {
        /// The run (its CSV's file stem).
        stem: String,
        /// What went wrong.
        source: Box<FigureError>,
    },
}

impl FigureError {
    /// The error, naming `file` if it is a drawing error.
    fn in_file(self, file: &Path) -> FigureError {
        match self {
            FigureError::Draw { message, .. } => FigureError::Draw {
                file: Some(file.to_path_buf()),
                message,
            },
            other => other,
        }
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for FigureError {
    fn from(e: DrawingAreaErrorKind<E>) -> FigureError {
        FigureError::Draw {
            file: None,
            message: e.to_string(),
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
pub(super) struct Detail {
    /// Points kept per curve.
    pub(super) max_points: usize,
    /// Length (s) of a stretch of curve drawn in one colour.
    pub(super) chunk_s: f64,
}

const PNG_DETAIL: Detail = Detail {
    max_points: 30_000,
    chunk_s: 0.1,
};
const SVG_DETAIL: Detail = Detail {
    max_points: 3_000,
    chunk_s: 0.25,
};

/// A figure that any plotters backend can draw.
pub(super) trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static;
}

/// Writes `fig` as `base.png` and `base.svg`, returning both paths.
pub(super) fn save(fig: &impl Figure, base: &Path) -> Result<Vec<PathBuf>, FigureError> {
    init_font()?;
    let (w, h) = fig.size();
    let png_path = base.with_extension("png");
    let svg_path = base.with_extension("svg");
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        fig.draw(&root, PNG_DETAIL)
            .map_err(|e| e.in_file(&png_path))?;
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
            .map_err(|e| e.in_file(&svg_path))?;
        root.present()?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png_path, svg_path])
}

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

/// `s` with every value clamped to +-[`panel::AXIS_LIMIT`], or `None` when
/// none is beyond it (the common case: no copy).
fn clamp_series(s: &Series) -> Option<Series> {
    let lim = panel::AXIS_LIMIT;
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
    save(&EnergyFigure { curves }, &dir.join(ENERGY_FIGURE))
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

#[cfg(test)]
mod tests {
    use super::energy::EnergyFigure;
    use super::panel::padded_range;
    use super::path::PathFigure;
    use super::phase::PhaseFigure;
    use super::torque_phase::TorquePhaseFigure;
    use super::*;
    use plotters::style::RGBColor;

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
