//! A run's time series in memory, one row per sample, by column: the one
//! time-series type of the project. It records a running simulation (it is
//! an [`Observer`] of the driver) and replays a recorded one to the same
//! measuring code. Writing it to a CSV file and reading it back is
//! [`crate::io::series`]'s (`Series::read`, `Series::parse`,
//! `SeriesWriter`); this module touches no file.

use super::driver::{Observer, ObserverError, Sample};

/// A run's time series, by column. All vectors have [`Series::len`] entries;
/// `theta[i]`, `omega[i]` and `tau[i]` are joint `i + 1` (shoulder, elbow,
/// wrist for the paper's arm).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Time (s), strictly increasing.
    pub t: Vec<f64>,
    /// Fingertip x (m).
    pub x: Vec<f64>,
    /// Fingertip y (m).
    pub y: Vec<f64>,
    /// Target x (m).
    pub target_x: Vec<f64>,
    /// Target y (m).
    pub target_y: Vec<f64>,
    /// Joint angles (rad), per joint.
    pub theta: Vec<Vec<f64>>,
    /// Joint angular velocities (rad/s), per joint.
    pub omega: Vec<Vec<f64>>,
    /// Joint torques (N m), per joint.
    pub tau: Vec<Vec<f64>>,
}

impl Series {
    /// An empty series of `joints` joints with room for `steps` rows.
    pub fn with_capacity(joints: usize, steps: usize) -> Series {
        let col = || Vec::with_capacity(steps);
        Series {
            t: col(),
            x: col(),
            y: col(),
            target_x: col(),
            target_y: col(),
            theta: (0..joints).map(|_| col()).collect(),
            omega: (0..joints).map(|_| col()).collect(),
            tau: (0..joints).map(|_| col()).collect(),
        }
    }

    /// The series of `joints` joints from its columns in the order of its
    /// CSV file: t, x, y, target_x, target_y, then theta, omega and tau
    /// joint by joint. The caller has checked their lengths.
    ///
    /// # Panics
    ///
    /// If there are not 5 + 3 `joints` columns.
    pub fn from_columns(columns: Vec<Vec<f64>>, joints: usize) -> Series {
        assert_eq!(
            columns.len(),
            5 + 3 * joints,
            "a series of {joints} joints has {} columns",
            5 + 3 * joints
        );
        let mut it = columns.into_iter();
        let mut take = || it.next().expect("the count was checked");
        let (t, x, y, target_x, target_y) = (take(), take(), take(), take(), take());
        let theta = (0..joints).map(|_| take()).collect();
        let omega = (0..joints).map(|_| take()).collect();
        let tau = (0..joints).map(|_| take()).collect();
        Series {
            t,
            x,
            y,
            target_x,
            target_y,
            theta,
            omega,
            tau,
        }
    }

    /// Appends one sample as a row.
    ///
    /// # Panics
    ///
    /// If the sample has another number of joints than the series.
    pub fn push(&mut self, s: &Sample<'_>) {
        assert_eq!(s.theta.len(), self.joints(), "a sample of another arm");
        self.t.push(s.t);
        self.x.push(s.fingertip[0]);
        self.y.push(s.fingertip[1]);
        self.target_x.push(s.target[0]);
        self.target_y.push(s.target[1]);
        for i in 0..self.joints() {
            self.theta[i].push(s.theta[i]);
            self.omega[i].push(s.omega[i]);
            self.tau[i].push(s.tau[i]);
        }
    }

    /// Removes every row, keeping the columns' room.
    pub fn clear(&mut self) {
        for col in [
            &mut self.t,
            &mut self.x,
            &mut self.y,
            &mut self.target_x,
            &mut self.target_y,
        ] {
            col.clear();
        }
        for col in self
            .theta
            .iter_mut()
            .chain(&mut self.omega)
            .chain(&mut self.tau)
        {
            col.clear();
        }
    }

    /// Hands rows `rows` to `observer` as the samples they were recorded
    /// from, in order: how a recorded series is measured by the same code
    /// that measures a running simulation.
    ///
    /// # Errors
    ///
    /// The observer's first error.
    pub fn replay<O: Observer + ?Sized>(
        &self,
        rows: std::ops::Range<usize>,
        observer: &mut O,
    ) -> Result<(), ObserverError> {
        let n = self.joints();
        let (mut theta, mut omega, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in rows {
            for i in 0..n {
                theta[i] = self.theta[i][k];
                omega[i] = self.omega[i][k];
                tau[i] = self.tau[i][k];
            }
            observer.observe(&Sample {
                step: k,
                t: self.t[k],
                fingertip: [self.x[k], self.y[k]],
                target: [self.target_x[k], self.target_y[k]],
                theta: &theta,
                omega: &omega,
                tau: &tau,
            })?;
        }
        Ok(())
    }

    /// Number of rows (control steps).
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.theta.len()
    }

    /// The control period (s): the mean time step over the series (0 for a
    /// single row).
    pub fn dt(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) if self.len() > 1 => (b - a) / (self.len() - 1) as f64,
            _ => 0.0,
        }
    }
}

/// Records every sample in memory, one row each.
impl Observer for Series {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        self.push(s);
        Ok(())
    }
}
