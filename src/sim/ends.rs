//! A run's series kept at its ends: the rows of its first and of its last
//! complete cycle, and of every other sample only the extents that the
//! measures of a search's record read (each cycle's fingertip x and target
//! y, each joint's angle over the whole run). It records a running
//! simulation, as [`Series`] does, in three cycles' rows (the first, the
//! last complete one, the one in progress) where a [`Series`] holds them
//! all; what grows with the run is two extents (32 bytes) a cycle.
//!
//! What is measured from it is the bits of the same measures of the whole
//! series: the rows kept are the series' own, and an extent taken sample by
//! sample is the one [`Extent::of`] takes of the column.

use super::driver::{Observer, ObserverError, Sample};
use super::metrics::Extent;
use super::series::Series;

/// A run's series kept at its ends ([the module](self)), in cycles of a
/// fixed number of samples (the metrics window).
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesEnds {
    /// Samples a cycle (0: no cycles, only the extents and times).
    window_steps: usize,
    /// Samples seen.
    len: usize,
    /// The first and the latest sample's time (s).
    t_first: f64,
    t_last: f64,
    /// The first cycle's rows (rows 0 to `window_steps`, fewer while it runs).
    first: Series,
    /// The last complete cycle's rows, when it is not the first.
    last: Series,
    /// The rows of the cycle in progress, after the first.
    current: Series,
    /// Fingertip x (m) and target y (m) of each complete cycle.
    x: Vec<Extent>,
    target_y: Vec<Extent>,
    /// The same in the cycle in progress.
    x_now: Extent,
    target_y_now: Extent,
    /// Each joint's angle (rad) over every sample.
    theta: Vec<Extent>,
}

impl SeriesEnds {
    /// An empty record of `joints` joints in cycles of `window_steps` samples.
    pub fn new(joints: usize, window_steps: usize) -> SeriesEnds {
        let rows = || Series::with_capacity(joints, window_steps);
        SeriesEnds {
            window_steps,
            len: 0,
            t_first: 0.0,
            t_last: 0.0,
            first: rows(),
            last: rows(),
            current: rows(),
            x: Vec::new(),
            target_y: Vec::new(),
            x_now: Extent::default(),
            target_y_now: Extent::default(),
            theta: vec![Extent::default(); joints],
        }
    }

    /// The ends of a recorded series `s`, in cycles of `window_steps` rows:
    /// what recording its run with a [`SeriesEnds`] would have kept.
    pub fn of(s: &Series, window_steps: usize) -> SeriesEnds {
        let mut ends = SeriesEnds::new(s.joints(), window_steps);
        s.replay(0..s.len(), &mut ends)
            .expect("the ends take every sample");
        ends
    }

    /// Appends one sample.
    ///
    /// # Panics
    ///
    /// If the sample has another number of joints than the record.
    pub fn push(&mut self, s: &Sample<'_>) {
        if self.len == 0 {
            self.t_first = s.t;
        }
        self.t_last = s.t;
        for (e, &v) in self.theta.iter_mut().zip(s.theta) {
            e.push(v);
        }
        self.x_now.push(s.fingertip[0]);
        self.target_y_now.push(s.target[1]);
        let w = self.window_steps;
        if w == 0 {
            assert_eq!(s.theta.len(), self.joints(), "a sample of another arm");
            self.len += 1;
            return;
        }
        if self.len < w {
            self.first.push(s);
        } else {
            self.current.push(s);
        }
        self.len += 1;
        if self.len % w == 0 {
            self.x.push(std::mem::take(&mut self.x_now));
            self.target_y.push(std::mem::take(&mut self.target_y_now));
            if self.len > w {
                std::mem::swap(&mut self.last, &mut self.current);
                self.current.clear();
            }
        }
    }

    /// Samples seen.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no sample was seen.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.theta.len()
    }

    /// Samples a cycle.
    pub fn window_steps(&self) -> usize {
        self.window_steps
    }

    /// Complete cycles seen.
    pub fn cycles(&self) -> usize {
        self.x.len()
    }

    /// The sample period (s) as [`Series::dt`] gives it of the whole
    /// series: the mean time step over every sample (0 for one).
    pub fn dt(&self) -> f64 {
        if self.len > 1 {
            (self.t_last - self.t_first) / (self.len - 1) as f64
        } else {
            0.0
        }
    }

    /// The first complete cycle's rows.
    pub fn first_cycle(&self) -> Option<&Series> {
        (self.cycles() > 0).then_some(&self.first)
    }

    /// The last complete cycle's rows (the first's when it is the only one).
    pub fn last_cycle(&self) -> Option<&Series> {
        match self.cycles() {
            0 => None,
            1 => Some(&self.first),
            _ => Some(&self.last),
        }
    }

    /// Fingertip x's extent (m) in each complete cycle.
    pub fn x_extents(&self) -> &[Extent] {
        &self.x
    }

    /// Target y's extent (m) in each complete cycle.
    pub fn target_y_extents(&self) -> &[Extent] {
        &self.target_y
    }

    /// Each joint's angle extent (rad) over every sample.
    pub fn theta_extents(&self) -> &[Extent] {
        &self.theta
    }
}

/// Records every sample (a record in memory takes every one).
impl Observer for SeriesEnds {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        self.push(s);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::metrics::{peak_to_peak, windows};

    /// A one-joint series of `n` rows whose columns are distinct functions
    /// of the row.
    fn series(n: usize) -> Series {
        let mut s = Series::with_capacity(1, n);
        for k in 0..n {
            let f = k as f64;
            s.push(&Sample {
                step: k,
                t: 0.01 * f,
                fingertip: [(0.3 * f).sin(), 0.1 * f],
                target: [0.0, (0.7 * f).cos()],
                theta: &[(0.05 * f).sin() * f],
                omega: &[f],
                tau: &[-f],
            });
        }
        s
    }

    fn rows(s: &Series, r: std::ops::Range<usize>) -> Series {
        let mut out = Series::with_capacity(s.joints(), r.len());
        s.replay(r, &mut out).expect("a series takes every sample");
        out
    }

    #[test]
    fn the_ends_are_the_series_rows_and_extents() {
        for (n, w) in [(0, 4), (3, 4), (4, 4), (9, 4), (12, 4), (13, 4), (30, 7)] {
            let s = series(n);
            let e = SeriesEnds::of(&s, w);
            let wins = windows(n, w);
            assert_eq!((e.len(), e.cycles()), (n, wins.len()), "{n} rows of {w}");
            assert_eq!(e.dt().to_bits(), s.dt().to_bits());
            assert_eq!(
                e.first_cycle(),
                wins.first().map(|r| rows(&s, r.clone())).as_ref()
            );
            assert_eq!(
                e.last_cycle(),
                wins.last().map(|r| rows(&s, r.clone())).as_ref()
            );
            for (i, r) in wins.iter().enumerate() {
                let x = e.x_extents()[i].span();
                assert_eq!(x.to_bits(), peak_to_peak(&s.x[r.clone()]).to_bits());
                let ty = e.target_y_extents()[i].span();
                assert_eq!(ty.to_bits(), peak_to_peak(&s.target_y[r.clone()]).to_bits());
            }
            assert_eq!(e.theta_extents(), [Extent::of(&s.theta[0])]);
        }
    }

    #[test]
    fn without_cycles_only_the_extents_and_times_are_kept() {
        let s = series(5);
        let e = SeriesEnds::of(&s, 0);
        assert_eq!((e.len(), e.cycles(), e.first_cycle()), (5, 0, None));
        assert_eq!(e.dt().to_bits(), s.dt().to_bits());
        assert_eq!(e.theta_extents(), [Extent::of(&s.theta[0])]);
    }
}
