//! What every figure is: a drawing on any plotters backend ([`Figure`]) at
//! a detail per format, saved as PNG and SVG ([`save`]); and the runs a
//! figure of runs draws ([`PlotRun`]).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::colormap::Colormap;
use super::error::FigureError;
use super::font::init_font;
use crate::config::laws::Law;
use crate::io::write_atomic;
use crate::sim::series::Series;

/// A drawing area of any backend.
pub(super) type Area<DB> = DrawingArea<DB, Shift>;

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
    /// The runs of a comparison, each labelled by its law, in the paper's
    /// colours: the baseline (the paper's PD) in the cool map, every
    /// learner (tacit learning) in jet.
    pub fn of_laws(runs: &[(Law, &'a Series)]) -> Vec<PlotRun<'a>> {
        runs.iter()
            .enumerate()
            .map(|(i, (law, series))| PlotRun {
                label: law.label(),
                series,
                cmap: if i == 0 {
                    Colormap::Cool
                } else {
                    Colormap::Jet
                },
            })
            .collect()
    }

    /// The paper's pair: PD in the cool map, tacit learning in jet.
    pub fn pd_and_tacit(pd: &'a Series, tacit: &'a Series) -> Vec<PlotRun<'a>> {
        PlotRun::of_laws(&[(Law::PD, pd), (Law::TACIT, tacit)])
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
