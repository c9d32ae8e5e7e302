//! The fidelity study's P2 trade-off figure (issue 33): every counted
//! point's bend ratio (tacit's last-cycle path bend over PD's) against PD's
//! last-cycle RMS tracking error, the least ratio of each band of the error
//! as steps, level a's tracking cap and P2's 0.5 as lines, the chosen point
//! marked.

use plotters::prelude::*;

use super::error::FigureError;
use super::figure::{Area, Detail, Figure};
use super::legend::*;
use super::panel::*;

/// One point of the figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TradeoffFigurePoint {
    /// PD's last-cycle RMS error (m).
    pub pd_rms_m: f64,
    /// Tacit's bend over PD's.
    pub bend_ratio: f64,
}

pub(super) struct TradeoffFigure<'a> {
    pub(super) points: &'a [TradeoffFigurePoint],
    /// (lower edge m, upper edge m, least ratio) per band with points.
    pub(super) bands: &'a [(f64, f64, f64)],
    pub(super) chosen: Option<TradeoffFigurePoint>,
    pub(super) cap_m: f64,
    pub(super) threshold: f64,
}

/// The axes' extents: the error 0-0.5 m, the ratio 0-1.5; points beyond
/// are drawn at the edge.
const X_MAX: f64 = 0.5;
const Y_MAX: f64 = 1.5;

fn clamp(p: (f64, f64)) -> (f64, f64) {
    (p.0.clamp(0.0, X_MAX), p.1.clamp(0.0, Y_MAX))
}

impl Figure for TradeoffFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, _detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let root = page(
            root,
            "P2 against tracking: tacit's bend over PD's against PD's RMS error",
        )?;
        let mut chart = ChartBuilder::on(&root)
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(0.0f64..X_MAX, 0.0f64..Y_MAX)?;
        chart
            .configure_mesh()
            .x_desc("PD's last-cycle RMS tracking error (m)")
            .y_desc("bend ratio, tacit / PD (last cycle)")
            .axis_desc_style(font(DESC_PX))
            .label_style(font(LABEL_PX))
            .x_label_formatter(&|v: &f64| format!("{v:.2}"))
            .y_label_formatter(&|v: &f64| format!("{v:.1}"))
            .draw()?;
        let blue = RGBColor(31, 119, 180);
        let finite = |p: &&TradeoffFigurePoint| p.pd_rms_m.is_finite() && p.bend_ratio.is_finite();
        chart
            .draw_series(self.points.iter().filter(finite).map(|p| {
                Circle::new(clamp((p.pd_rms_m, p.bend_ratio)), 2, blue.mix(0.5).filled())
            }))?
            .label("range within, damped, PD bent")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
        let orange = RGBColor(230, 120, 20);
        let steps: Vec<(f64, f64)> = self
            .bands
            .iter()
            .flat_map(|&(lo, hi, r)| [clamp((lo, r)), clamp((hi.min(X_MAX), r))])
            .collect();
        chart
            .draw_series(LineSeries::new(steps.clone(), orange.stroke_width(3)))?
            .label("least ratio per band of the error")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], orange.stroke_width(3))
            });
        let cap = [(self.cap_m, 0.0), (self.cap_m, Y_MAX)];
        let threshold = [(0.0, self.threshold), (X_MAX, self.threshold)];
        chart
            .draw_series(LineSeries::new(cap, BLACK.stroke_width(2)))?
            .label("level a's tracking cap")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(threshold, BLACK.mix(0.5).stroke_width(1)))?
            .label("P2: ratio at most 0.5")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.mix(0.5)));
        let chosen = self
            .chosen
            .filter(|c| c.pd_rms_m.is_finite() && c.bend_ratio.is_finite());
        if let Some(c) = chosen {
            chart
                .draw_series([TriangleMarker::new(
                    clamp((c.pd_rms_m, c.bend_ratio)),
                    10,
                    RED.stroke_width(3),
                )])?
                .label("chosen (confirmed on ODE)")
                .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, RED.stroke_width(2)));
        }
        let drawn = self
            .points
            .iter()
            .filter(finite)
            .map(|p| clamp((p.pd_rms_m, p.bend_ratio)))
            .chain(chosen.map(|c| clamp((c.pd_rms_m, c.bend_ratio))))
            .chain(along(&steps, 8))
            .chain(along(&cap, 32))
            .chain(along(&threshold, 32));
        let labels: Vec<&str> = [
            "range within, damped, PD bent",
            "least ratio per band of the error",
            "level a's tracking cap",
            "P2: ratio at most 0.5",
        ]
        .into_iter()
        .chain(chosen.is_some().then_some("chosen (confirmed on ODE)"))
        .collect();
        legend(&mut chart, DESC_PX, &labels, drawn)?;
        Ok(())
    }
}
