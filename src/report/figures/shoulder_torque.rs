//! Fig. 6: the shoulder torque over time, the whole run and the last cycles.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure, PlotRun};
use super::legend::*;
use super::panel::*;
use crate::analysis::measures::decimate;

pub(super) struct ShoulderTorqueFigure<'a> {
    pub(super) runs: &'a [PlotRun<'a>],
    pub(super) range_from_s: f64,
    /// Length of the zoomed last stretch (s).
    pub(super) zoom_s: f64,
}

impl Figure for ShoulderTorqueFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 820)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let (root, span) = run_page(
            root,
            "Fig. 6: shoulder torque τ1 over time",
            self.runs,
            Some(self.range_from_s),
        )?;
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
        let mut drawn = Vec::new();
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
            drawn.extend(along(&pts, 4));
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
                .label(run.label.to_string())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
        let labels: Vec<&str> = self.runs.iter().map(|r| r.label).collect();
        legend(&mut chart, DESC_PX, &labels, drawn)?;
        Ok(())
    }
}
