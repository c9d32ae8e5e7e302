//! The energy per cycle of each run, beside the paper's Table I.

use plotters::prelude::*;

use super::colormap::Colormap;
use super::error::FigureError;
use super::figure::{Area, Detail, Figure};
use super::legend::*;
use super::panel::*;

/// One run's energy per cycle: (window end (s), E (J)).
pub struct EnergyCurve<'a> {
    /// Name in the legend.
    pub label: &'a str,
    /// Its colour map (the solid colour is used).
    pub cmap: Colormap,
    /// (t_end (s), E (J)) per window.
    pub points: Vec<(f64, f64)>,
    /// The paper's (t (s), E (J)) for this controller, if any.
    pub paper: Vec<(f64, f64)>,
}

pub(super) struct EnergyFigure<'a> {
    pub(super) curves: &'a [EnergyCurve<'a>],
}

impl EnergyFigure<'_> {
    /// One panel: our curves, and the paper's points when `paper`; the
    /// energy axis from 0 (`paper`) or fitted to our curves.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        caption: &str,
        paper: bool,
    ) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let pts = || {
            self.curves.iter().flat_map(move |c| {
                c.points
                    .iter()
                    .chain(if paper { &c.paper[..] } else { &[][..] })
            })
        };
        let t1 = pts().map(|p| p.0).fold(2.0f64, f64::max);
        let (e0, e1) = if paper {
            (0.0, pts().map(|p| p.1).fold(1.0f64, f64::max) * 1.1)
        } else {
            padded_range(pts().map(|p| p.1))
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, font(CAPTION_PX))
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(0.0..t1 + 1.0, e0..e1)?;
        axes(
            &mut chart,
            "end of the 2-s window, t (s)",
            "energy per cycle E (J)",
        )?;
        for c in self.curves {
            let col = c.cmap.solid();
            chart
                .draw_series(LineSeries::new(
                    c.points.iter().copied(),
                    col.stroke_width(2),
                ))?
                .label(format!("{} (ours)", c.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(2))
                });
            chart.draw_series(c.points.iter().map(|&p| Circle::new(p, 3, col.filled())))?;
            if paper && !c.paper.is_empty() {
                chart.draw_series(LineSeries::new(
                    c.paper.iter().copied(),
                    col.mix(0.6).stroke_width(1),
                ))?;
                chart
                    .draw_series(
                        c.paper
                            .iter()
                            .map(|&p| TriangleMarker::new(p, 7, col.stroke_width(2))),
                    )?
                    .label(format!("{} (paper, Table I)", c.label))
                    .legend(move |(x, y)| TriangleMarker::new((x + 12, y), 7, col.stroke_width(2)));
            }
        }
        let drawn = self.curves.iter().flat_map(|c| {
            let mut v = along(&c.points, 8);
            if paper {
                v.extend(along(&c.paper, 8));
            }
            v
        });
        let labels: Vec<String> = self
            .curves
            .iter()
            .flat_map(|c| {
                let ours = format!("{} (ours)", c.label);
                let table =
                    (paper && !c.paper.is_empty()).then(|| format!("{} (paper, Table I)", c.label));
                std::iter::once(ours).chain(table)
            })
            .collect();
        legend(&mut chart, DESC_PX, &labels, drawn)?;
        Ok(())
    }
}

impl Figure for EnergyFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1300, 620)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, _detail: Detail) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        let root = page(
            root,
            "Energy per 2-s cycle, E = 2π Σ ∫ |τ dθ/dt| dt (Table I)",
        )?;
        let (left, right) = root.split_horizontally(700);
        self.panel(&left, "ours beside the paper's Table I", true)?;
        self.panel(&right, "ours, energy axis zoomed", false)?;
        Ok(())
    }
}
