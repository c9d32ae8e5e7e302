//! Fig. 3: the endpoint path (x, y), coloured by time, with the target's
//! path over the last cycle; equal scales on both axes.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure, PlotRun};
use super::panel::*;
use crate::analysis::measures::decimate;

pub(super) struct PathFigure<'a> {
    pub(super) runs: &'a [PlotRun<'a>],
    /// The task cycle (s): the target's path is drawn over the last one.
    pub(super) period_s: f64,
}

impl Figure for PathFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (width(560, self.runs.len()), 680)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let (root, span) = run_page(
            root,
            "Fig. 3: endpoint path (x, y), coloured by time; black: the target's path",
            self.runs,
            None,
        )?;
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
