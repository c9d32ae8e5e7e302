//! Fig. 5: the shoulder-elbow and wrist-elbow torque portraits, coloured by
//! time, with the last cycle's alignment ratio.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure, PlotRun};
use super::panel::*;
use crate::analysis::measures::alignment_ratio;
use crate::report::format::format_number;
use crate::sim::metrics::windows;

pub(super) struct TorquePhaseFigure<'a> {
    pub(super) runs: &'a [PlotRun<'a>],
    pub(super) range_from_s: f64,
    /// Samples per cycle, for the last-cycle alignment ratio printed in
    /// each panel.
    pub(super) window_steps: usize,
}

impl Figure for TorquePhaseFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (width(520, self.runs.len()), 820)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let (root, span) = run_page(
            root,
            "Fig. 5: torque phase portraits, coloured by time",
            self.runs,
            Some(self.range_from_s),
        )?;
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
