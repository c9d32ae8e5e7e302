//! `reach optimal`'s figure: the least energy found against the tracking
//! tolerance (the front, from the exact-tracking optimum at zero error),
//! each controller's per-cycle (RMS error, energy) path as it learns, and
//! its last cycle marked.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure};
use super::legend::*;
use super::panel::*;

/// A controller's path on the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPath {
    /// The controller's label.
    pub label: String,
    /// Each cycle's (RMS error m, energy J), in order; the last is marked.
    pub cycles: Vec<(f64, f64)>,
}

pub(super) struct FrontFigure<'a> {
    /// (error m, energy J) of the front, the exact optimum first.
    pub(super) front: &'a [(f64, f64)],
    pub(super) paths: &'a [FrontPath],
    pub(super) title: &'a str,
}

const COLOURS: [RGBColor; 4] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

impl Figure for FrontFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, _detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let root = page(root, self.title)?;
        let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let all = || {
            self.front
                .iter()
                .chain(self.paths.iter().flat_map(|p| &p.cycles))
                .filter(|p| finite(p))
        };
        let x1 = all().map(|p| p.0).fold(0.01, f64::max) * 1.05;
        let y1 = all().map(|p| p.1).fold(1.0, f64::max) * 1.15;
        let mut chart = ChartBuilder::on(&root)
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(0.0f64..x1, 0.0f64..y1)?;
        chart
            .configure_mesh()
            .x_desc("RMS tracking error over the cycle (m)")
            .y_desc("energy E per cycle (J)")
            .axis_desc_style(font(DESC_PX))
            .label_style(font(LABEL_PX))
            .x_label_formatter(&|v: &f64| format!("{v:.2}"))
            .y_label_formatter(&|v: &f64| format!("{v:.0}"))
            .draw()?;
        let front: Vec<(f64, f64)> = self.front.iter().copied().filter(finite).collect();
        chart
            .draw_series(LineSeries::new(front.clone(), BLACK.stroke_width(3)))?
            .label("least energy found (the front)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(3)));
        chart.draw_series(front.iter().map(|&p| Circle::new(p, 4, BLACK.filled())))?;
        let mut labels = vec!["least energy found (the front)".to_string()];
        let mut drawn: Vec<(f64, f64)> = along(&front, 16);
        for (i, path) in self.paths.iter().enumerate() {
            let col = COLOURS[i % COLOURS.len()];
            let pts: Vec<(f64, f64)> = path.cycles.iter().copied().filter(finite).collect();
            let label = format!("{}: per cycle, last marked", path.label);
            chart
                .draw_series(LineSeries::new(pts.clone(), col.mix(0.6).stroke_width(1)))?
                .label(&label)
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 7, col.filled()));
            chart.draw_series(
                pts.iter()
                    .map(|&p| Circle::new(p, 2, col.mix(0.6).filled())),
            )?;
            if let Some(&last) = pts.last() {
                chart.draw_series([TriangleMarker::new(last, 9, col.filled())])?;
            }
            drawn.extend(along(&pts, 4));
            labels.push(label);
        }
        legend(&mut chart, DESC_PX, &labels, drawn)?;
        Ok(())
    }
}
