//! Figures of plain lines: a page of panels, each with labelled curves
//! against one x axis. The extended experiments draw with it: the torque
//! decomposition over a cycle, and measures per cycle before and after a
//! load or a lesion.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure};
use super::legend::*;
use super::panel::*;

/// One labelled curve.
#[derive(Debug, Clone)]
pub struct Line {
    /// Its name in the legend.
    pub label: String,
    /// Its colour, an index into a fixed palette (so that one condition
    /// keeps its colour in every panel).
    pub color: usize,
    /// Dashed (drawn thinner, in a lighter tone).
    pub dashed: bool,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

/// One panel of curves.
#[derive(Debug, Clone)]
pub struct LinePanel {
    /// The panel's caption.
    pub caption: String,
    /// The x axis' description, with its unit.
    pub x_label: String,
    /// The y axis' description, with its unit.
    pub y_label: String,
    /// The curves.
    pub lines: Vec<Line>,
    /// A vertical marker (the time of a load or a lesion), if any.
    pub marker_x: Option<f64>,
}

/// A page of [`LinePanel`]s in rows of `columns`.
#[derive(Debug, Clone)]
pub struct LinesFigure {
    /// The page's title.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<LinePanel>,
    /// Panels per row.
    pub columns: usize,
}

/// Distinct colours for up to eight conditions.
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

fn panel<DB: DrawingBackend>(area: &Area<DB>, p: &LinePanel) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let xs = || p.lines.iter().flat_map(|l| l.points.iter().map(|q| q.0));
    let ys = || p.lines.iter().flat_map(|l| l.points.iter().map(|q| q.1));
    let (x0, x1) = padded_range(xs());
    let (y0, y1) = padded_range(ys());
    let drawn: Vec<(f64, f64)> = p
        .lines
        .iter()
        .flat_map(|l| {
            let finite: Vec<(f64, f64)> = l
                .points
                .iter()
                .copied()
                .filter(|q| q.0.is_finite() && q.1.is_finite())
                .collect();
            along(&finite, 8)
        })
        .collect();
    let labels: Vec<&str> = p.lines.iter().map(|l| l.label.as_str()).collect();
    // Where every place for the legend holds data, the y axis rises to
    // make room above them. The plotting area is the panel less its
    // margins, label areas and caption (a close guess: the chart is not
    // built yet).
    let (aw, ah) = area.dim_in_pixel();
    let plot_w = (f64::from(aw) - 2.0 * 12.0 - 62.0).max(1.0);
    let plot_h = (f64::from(ah) - 2.0 * 12.0 - 42.0 - (DESC_PX + 10.0)).max(1.0);
    let (bw, bh) = legend_box(&labels, LABEL_PX);
    let y1 = legend_headroom(
        drawn.iter().copied(),
        (x0, x1),
        (y0, y1),
        (bw / plot_w, bh / plot_h),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(&p.caption, font(DESC_PX))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    axes(&mut chart, &p.x_label, &p.y_label)?;
    if let Some(m) = p.marker_x {
        chart.draw_series(LineSeries::new(
            [(m, y0), (m, y1)],
            BLACK.mix(0.5).stroke_width(1),
        ))?;
    }
    for l in &p.lines {
        let col = PALETTE[l.color % PALETTE.len()];
        let style = if l.dashed {
            col.mix(0.55).stroke_width(1)
        } else {
            col.stroke_width(2)
        };
        let clamp = |(x, y): (f64, f64)| (x.clamp(x0, x1), y.clamp(y0, y1));
        chart
            .draw_series(LineSeries::new(
                l.points
                    .iter()
                    .copied()
                    .filter(|q| q.0.is_finite() && q.1.is_finite())
                    .map(clamp),
                style,
            ))?
            .label(&l.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    legend(&mut chart, LABEL_PX, &labels, drawn)?;
    Ok(())
}

impl Figure for LinesFigure {
    fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        (cols as u32 * 560, rows as u32 * 420 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, _detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let root = page(root, &self.title)?;
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let areas = root.split_evenly((rows, cols));
        for (p, a) in self.panels.iter().zip(&areas) {
            panel(a, p)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{write_lines_figure, Line, LinePanel, LinesFigure};

    /// The legend's box (x, y of its upper left corner, px) in an SVG of
    /// one panel: the 85 % white rectangle.
    fn legend_box(svg: &str) -> (f64, f64) {
        let tag = svg
            .split("<rect")
            .find(|t| t.contains("opacity=\"0.85\""))
            .expect("a legend box");
        let attr = |name: &str| -> f64 {
            let pat = format!(" {name}=\"");
            let i = tag.find(&pat).unwrap() + pat.len();
            tag[i..i + tag[i..].find('"').unwrap()].parse().unwrap()
        };
        (attr("x"), attr("y"))
    }

    fn figure(points: Vec<(f64, f64)>) -> LinesFigure {
        LinesFigure {
            title: "t".into(),
            panels: vec![LinePanel {
                caption: "c".into(),
                x_label: "x (s)".into(),
                y_label: "y (m)".into(),
                lines: vec![
                    Line {
                        label: "data".into(),
                        color: 0,
                        dashed: false,
                        points,
                    },
                    // A cross spanning the axes through no corner: the
                    // corners are set by the data.
                    Line {
                        label: "frame".into(),
                        color: 1,
                        dashed: true,
                        points: vec![(5.0, 0.0), (5.0, 10.0)],
                    },
                    Line {
                        label: "frame".into(),
                        color: 1,
                        dashed: true,
                        points: vec![(0.0, 5.0), (10.0, 5.0)],
                    },
                ],
                marker_x: None,
            }],
            columns: 1,
        }
    }

    /// Data crowding the upper right sends the legend to the upper left;
    /// data along the bottom leaves it in the upper right.
    #[test]
    fn the_legend_avoids_the_data() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("f");
        let crowd = (0..40).map(|i| (6.0 + i as f64 / 10.0, 9.0)).collect();
        write_lines_figure(&figure(crowd), &base).unwrap();
        let svg = std::fs::read_to_string(base.with_extension("svg")).unwrap();
        let (x, y) = legend_box(&svg);
        assert!(x < 280.0 && y < 200.0, "legend at {x}, {y}");
        let low = (0..40).map(|i| (i as f64 / 4.0, 0.5)).collect();
        write_lines_figure(&figure(low), &base).unwrap();
        let svg = std::fs::read_to_string(base.with_extension("svg")).unwrap();
        let (x, y) = legend_box(&svg);
        assert!(x > 280.0 && y < 200.0, "legend at {x}, {y}");
    }
}
