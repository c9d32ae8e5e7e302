//! Fig. 4: each joint's phase portrait (angle against angular velocity),
//! coloured by time.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure, PlotRun};
use super::panel::*;

pub(super) struct PhaseFigure<'a> {
    pub(super) runs: &'a [PlotRun<'a>],
    /// Axis ranges are taken from this time on (s), so that the start-up
    /// transient does not squeeze the steady loops.
    pub(super) range_from_s: f64,
}

impl Figure for PhaseFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (width(520, self.runs.len()), 1120)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let (root, span) = run_page(
            root,
            "Fig. 4: joint phase portraits, coloured by time",
            self.runs,
            Some(self.range_from_s),
        )?;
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
