//! Legends placed where no data is: the box goes to the corner, or the
//! middle of a side, of the plotting area where it covers the fewest of
//! the points drawn (counted in the plot's own coordinates), the upper
//! right first among equals; a figure whose every place holds data can
//! raise its y axis to make room above them ([`legend_headroom`]). Why:
//! a legend fixed in the upper right hid the load figure's PD lines and
//! the torque figure's MUS curves.

use plotters::coord::CoordTranslate;
use plotters::prelude::*;

use super::error::FigureError;
use super::panel::font;

/// Where in a chart's plotting area a legend may go: a corner, or the
/// middle of a side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Place {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    MiddleRight,
    MiddleLeft,
    UpperMiddle,
    LowerMiddle,
}

/// Where a box lies along one axis: at its start (left or bottom), its
/// middle, or its end.
#[derive(Clone, Copy)]
enum Along {
    Start,
    Middle,
    End,
}

impl Along {
    /// Whether `v` (a fraction of the axis) is within a box of `size` so
    /// placed.
    fn covers(self, v: f64, size: f64) -> bool {
        match self {
            Along::Start => v <= size,
            Along::Middle => (v - 0.5).abs() <= 0.5 * size,
            Along::End => v >= 1.0 - size,
        }
    }
}

impl Place {
    /// The places in order of preference among equally empty ones: the
    /// corners first, the upper right first of all, where the legends
    /// always were.
    const ALL: [Place; 8] = [
        Place::UpperRight,
        Place::UpperLeft,
        Place::LowerRight,
        Place::LowerLeft,
        Place::MiddleRight,
        Place::MiddleLeft,
        Place::UpperMiddle,
        Place::LowerMiddle,
    ];

    /// (horizontal, vertical).
    fn along(self) -> (Along, Along) {
        use Along::*;
        match self {
            Place::UpperRight => (End, End),
            Place::UpperLeft => (Start, End),
            Place::LowerRight => (End, Start),
            Place::LowerLeft => (Start, Start),
            Place::MiddleRight => (End, Middle),
            Place::MiddleLeft => (Start, Middle),
            Place::UpperMiddle => (Middle, End),
            Place::LowerMiddle => (Middle, Start),
        }
    }

    fn position(self) -> SeriesLabelPosition {
        match self {
            Place::UpperRight => SeriesLabelPosition::UpperRight,
            Place::UpperLeft => SeriesLabelPosition::UpperLeft,
            Place::LowerRight => SeriesLabelPosition::LowerRight,
            Place::LowerLeft => SeriesLabelPosition::LowerLeft,
            Place::MiddleRight => SeriesLabelPosition::MiddleRight,
            Place::MiddleLeft => SeriesLabelPosition::MiddleLeft,
            Place::UpperMiddle => SeriesLabelPosition::UpperMiddle,
            Place::LowerMiddle => SeriesLabelPosition::LowerMiddle,
        }
    }
}

/// The place whose box, `w` by `h` (fractions of the plotting area's width
/// and height), covers the fewest of `points`, and that number; the first
/// in [`Place::ALL`]'s order among equals. Points are fractions of the
/// plotting area: x from its left (0) to its right (1), y from its bottom
/// (0) to its top (1); those outside it are not counted.
pub(super) fn emptiest_place(
    points: impl IntoIterator<Item = (f64, f64)>,
    (w, h): (f64, f64),
) -> (Place, usize) {
    let mut counts = [0usize; Place::ALL.len()];
    for (x, y) in points {
        if !((0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y)) {
            continue;
        }
        for (c, place) in counts.iter_mut().zip(Place::ALL) {
            let (ax, ay) = place.along();
            *c += usize::from(ax.covers(x, w) && ay.covers(y, h));
        }
    }
    let best = (0..counts.len())
        .min_by_key(|&i| (counts[i], i))
        .unwrap_or(0);
    (Place::ALL[best], counts[best])
}

/// The size (px) of a legend's box of `labels` in text of `size` px, a
/// little generous: the drawing library's box (a marker 24 px wide, the
/// text, padding) and its offset from the corner, so that the points
/// counted are those the box would cover.
pub(super) fn legend_box<S: AsRef<str>>(labels: &[S], size: f64) -> (f64, f64) {
    let chars = labels
        .iter()
        .map(|l| l.as_ref().chars().count())
        .max()
        .unwrap_or(0);
    // The text is drawn at about 0.8 of `size`, DejaVu Sans' characters
    // about 0.55 of that wide on average.
    let w = 56.0 + 0.5 * size * chars as f64;
    let h = 24.0 + labels.len() as f64 * (size + 4.0);
    (w, h)
}

/// The top of a y axis over `y0 .. y1` raised so that a legend box fits
/// above the data, when no place for the box (`w` by `h`, fractions of the
/// plotting area) is free of `points` (data coordinates, over `x0 .. x1`
/// and `y0 .. y1`); `y1` when one is. The data then keep the lower `1 - h`
/// of the height (at least half), and the box the strip above them.
pub(super) fn legend_headroom(
    points: impl IntoIterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (w, h): (f64, f64),
) -> f64 {
    let (sx, sy) = (
        (x1 - x0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let fractions = points
        .into_iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|(x, y)| ((x - x0) / sx, (y - y0) / sy));
    if emptiest_place(fractions, (w, h)).1 == 0 {
        return y1;
    }
    y0 + (y1 - y0) / (1.0 - h.clamp(0.0, 0.5))
}

/// `line`'s vertices and `per_segment - 1` points evenly between each two,
/// so that a line of few vertices counts where it passes
/// ([`emptiest_place`]).
pub(super) fn along(line: &[(f64, f64)], per_segment: usize) -> Vec<(f64, f64)> {
    let n = per_segment.max(1);
    let mut out: Vec<(f64, f64)> = line
        .windows(2)
        .flat_map(|w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            (0..n).map(move |i| {
                let f = i as f64 / n as f64;
                (x0 + f * (x1 - x0), y0 + f * (y1 - y0))
            })
        })
        .collect();
    out.extend(line.last());
    out
}

/// Draws the chart's legend of `labels` (those given to its series, for
/// the box's size), in text of `size` px, in the corner of its plotting
/// area (a corner, or the middle of a side) where the box covers the
/// fewest of `points` (the data drawn, in
/// the chart's coordinates), so that it hides as little as it can.
pub(super) fn legend<'a, DB, CT, S: AsRef<str>>(
    chart: &mut ChartContext<'a, DB, CT>,
    size: f64,
    labels: &[S],
    points: impl IntoIterator<Item = (f64, f64)>,
) -> Result<(), FigureError>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let area = chart.plotting_area();
    let (xs, ys) = area.get_pixel_range();
    let (w, h) = (
        f64::from((xs.end - xs.start).max(1)),
        f64::from((ys.end - ys.start).max(1)),
    );
    let fractions: Vec<(f64, f64)> = points
        .into_iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|p| {
            let (px, py) = area.map_coordinate(&p);
            (f64::from(px - xs.start) / w, f64::from(ys.end - py) / h)
        })
        .collect();
    let (bw, bh) = legend_box(labels, size);
    chart
        .configure_series_labels()
        .label_font(font(size))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(emptiest_place(fractions, (bw / w, bh / h)).0.position())
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A legend box of 40 % of the area's width and 35 % of its height.
    const BOX: (f64, f64) = (0.4, 0.35);

    /// A cloud of `n` points around (`cx`, `cy`) (fractions of the area).
    fn cloud(cx: f64, cy: f64, n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let a = i as f64 * 2.399_963; // the golden angle (rad)
                let r = 0.1 * (i as f64 / n as f64).sqrt();
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .collect()
    }

    #[test]
    fn the_legend_goes_where_the_data_is_not() {
        // Data in the upper right: the legend moves to the next empty
        // corner in the order of preference, the upper left.
        assert_eq!(
            emptiest_place(cloud(0.85, 0.85, 500), BOX).0,
            Place::UpperLeft
        );
        // Upper corners both full: the lower right.
        let both_top = [cloud(0.85, 0.85, 300), cloud(0.15, 0.85, 300)].concat();
        assert_eq!(emptiest_place(both_top, BOX).0, Place::LowerRight);
        // Every corner holds data, the middles too: the one with the
        // fewest points.
        let all = [
            cloud(0.85, 0.85, 300),
            cloud(0.15, 0.85, 300),
            cloud(0.85, 0.15, 300),
            cloud(0.15, 0.15, 40),
            cloud(0.85, 0.5, 300),
            cloud(0.15, 0.5, 300),
            cloud(0.5, 0.85, 300),
            cloud(0.5, 0.15, 300),
        ]
        .concat();
        assert_eq!(emptiest_place(all, BOX), (Place::LowerLeft, 40));
        // Lines along the top and the bottom (a share near 1 and one near
        // 0.1): the middle of the right side.
        let bands: Vec<(f64, f64)> = (0..=100)
            .flat_map(|i| [(i as f64 / 100.0, 0.95), (i as f64 / 100.0, 0.05)])
            .collect();
        assert_eq!(emptiest_place(bands, BOX), (Place::MiddleRight, 0));
        // No data, or data only in the middle or outside the area: the
        // upper right, where legends always were.
        assert_eq!(emptiest_place([], BOX).0, Place::UpperRight);
        let mid_and_out = [cloud(0.5, 0.5, 200), cloud(1.5, 1.5, 200)].concat();
        assert_eq!(emptiest_place(mid_and_out, BOX).0, Place::UpperRight);
    }

    #[test]
    fn a_line_counts_where_it_passes() {
        // Two vertices outside the upper right region, the line between
        // them through it.
        let line = [(0.5, 0.95), (0.95, 0.5)];
        assert_eq!(emptiest_place(line, BOX).0, Place::UpperRight);
        assert_eq!(emptiest_place(along(&line, 8), BOX).0, Place::UpperLeft);
        assert_eq!(along(&line, 4).len(), 5);
        assert_eq!(along(&[], 4), []);
    }

    #[test]
    fn headroom_only_when_no_place_is_free() {
        // A line across the middle of 0 .. 10 leaves the corners free: the
        // axis stays.
        let mid: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, 5.0)).collect();
        assert_eq!(legend_headroom(mid, (0.0, 10.0), (0.0, 10.0), BOX), 10.0);
        // Data everywhere: the top rises so that the data keep the lower
        // 65 % of the height.
        let grid: Vec<(f64, f64)> = (0..=100)
            .map(|i| ((i % 10) as f64 + 0.5, (i / 10) as f64))
            .collect();
        let top = legend_headroom(grid, (0.0, 10.0), (0.0, 10.0), BOX);
        assert!((top - 10.0 / 0.65).abs() < 1e-12, "{top}");
    }

    #[test]
    fn a_small_box_fits_beside_data_a_large_one_would_cover() {
        // Data in the lower left, 20 % in from the corner: a box of 10 %
        // fits there, one of 40 % does not.
        let data = cloud(0.25, 0.25, 200);
        let full = [data, cloud(0.85, 0.85, 100), cloud(0.15, 0.85, 100)].concat();
        let full = [full, cloud(0.85, 0.15, 100)].concat();
        assert_eq!(emptiest_place(full.clone(), (0.1, 0.1)).0, Place::LowerLeft);
        assert_ne!(emptiest_place(full, BOX).0, Place::LowerLeft);
        // The box grows with its labels' length and number.
        let (w1, h1) = legend_box(&["PD"], 16.0);
        let (w2, h2) = legend_box(&["PD", "tacit learning"], 16.0);
        assert!(w2 > w1 && h2 > h1);
    }
}
