//! The fidelity study's compatibility figure: every evaluated point's Table
//! I RMS residual (log scale) against the number of claims it replicates,
//! plausible points in colour, the others grey, the chosen point marked.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure};
use super::legend::*;
use super::panel::*;

/// One point of the figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompatibilityPoint {
    /// Claims replicated (0-7).
    pub claims: usize,
    /// Table I's RMS relative residual (> 0).
    pub table_rms: f64,
    /// Whether range of motion and tracking are plausible.
    pub plausible: bool,
    /// Whether it is also damped (credibility level c) and shows the
    /// phenomenon's P1, P2 and P3.
    pub credible_with_phenomenon: bool,
}

pub(super) struct CompatibilityFigure<'a> {
    pub(super) points: &'a [CompatibilityPoint],
    pub(super) chosen: Option<CompatibilityPoint>,
}

/// A deterministic horizontal jitter in [-0.3, 0.3] from the point's index.
fn jitter(i: usize) -> f64 {
    // The golden ratio's fractional part spreads consecutive indices evenly.
    let f = (i as f64 * 0.618_033_988_749_895).fract();
    0.6 * f - 0.3
}

impl Figure for CompatibilityFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, _detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let root = page(
            root,
            "Which claims hold together: Table I residual against claims replicated",
        )?;
        // Residuals are clamped into the axis: 0.1 % .. 1000 %.
        let (lo, hi) = (1e-3f64, 10.0f64);
        let y = |v: f64| v.clamp(lo, hi);
        let mut chart = ChartBuilder::on(&root)
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(-0.5f64..7.5f64, (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("claims C1-C7 replicated (jittered)")
            .y_desc("Table I RMS relative residual (log)")
            .axis_desc_style(font(DESC_PX))
            .label_style(font(LABEL_PX))
            .x_labels(8)
            .x_label_formatter(&|v: &f64| format!("{v:.0}"))
            .y_label_formatter(&|v: &f64| format!("{:.1} %", 100.0 * v))
            .draw()?;
        let finite = |p: &&CompatibilityPoint| p.table_rms.is_finite() && p.table_rms > 0.0;
        let grey = RGBColor(170, 170, 170);
        let blue = RGBColor(31, 119, 180);
        chart
            .draw_series(
                self.points
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| finite(p) && !p.plausible)
                    .map(|(i, p)| {
                        Circle::new(
                            (p.claims as f64 + jitter(i), y(p.table_rms)),
                            2,
                            grey.filled(),
                        )
                    }),
            )?
            .label("implausible (range of motion or tracking)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, grey.filled()));
        chart
            .draw_series(
                self.points
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| finite(p) && p.plausible)
                    .map(|(i, p)| {
                        Circle::new(
                            (p.claims as f64 + jitter(i), y(p.table_rms)),
                            3,
                            blue.filled(),
                        )
                    }),
            )?
            .label("plausible")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
        let orange = RGBColor(230, 120, 20);
        chart
            .draw_series(
                self.points
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| finite(p) && p.credible_with_phenomenon)
                    .map(|(i, p)| {
                        Circle::new(
                            (p.claims as f64 + jitter(i), y(p.table_rms)),
                            5,
                            orange.filled(),
                        )
                    }),
            )?
            .label("plausible, damped and P1-P3")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, orange.filled()));
        if let Some(c) = self.chosen.filter(|c| c.table_rms.is_finite()) {
            chart
                .draw_series([TriangleMarker::new(
                    (c.claims as f64, y(c.table_rms)),
                    10,
                    RED.stroke_width(3),
                )])?
                .label("chosen (confirmed on ODE)")
                .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, RED.stroke_width(2)));
        }
        chart
            .draw_series(LineSeries::new(
                [(-0.5, 0.05), (7.5, 0.05)],
                BLACK.mix(0.4).stroke_width(1),
            ))?
            .label("5 % RMS")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.mix(0.4)));
        let drawn = self
            .points
            .iter()
            .enumerate()
            .filter(|(_, p)| finite(p))
            .map(|(i, p)| (p.claims as f64 + jitter(i), y(p.table_rms)))
            .chain(self.chosen.map(|c| (c.claims as f64, y(c.table_rms))))
            .chain(along(&[(-0.5, 0.05), (7.5, 0.05)], 32));
        let chosen = self.chosen.is_some_and(|c| c.table_rms.is_finite());
        let labels: Vec<&str> = [
            "implausible (range of motion or tracking)",
            "plausible",
            "plausible, damped and P1-P3",
        ]
        .into_iter()
        .chain(chosen.then_some("chosen (confirmed on ODE)"))
        .chain(["5 % RMS"])
        .collect();
        legend(&mut chart, DESC_PX, &labels, drawn)?;
        Ok(())
    }
}
