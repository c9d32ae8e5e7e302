//! Cross-validation of the rigid engine against ODE: the same configuration
//! and controller run on both engines, and the trajectories and energy tables
//! compared sample by sample.
//!
//! Differences are taken at every control step k (the state at t_k and the
//! torque held over [t_k, t_k + dt)): the endpoint difference is the distance
//! |x_ode - x_rigid| (m, world frame); the angle and torque differences are
//! |theta_i,ode - theta_i,rigid| (rad) and |tau_i,ode - tau_i,rigid| (N m) over
//! every joint i. The energy difference is relative, per complete task cycle:
//! |E_rigid - E_ode| / |E_ode| of docs/model.md section 2's energy E, which
//! covers every row Table I can have.

use serde::Serialize;
use thiserror::Error;

use super::memory;
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::experiment::{self, RunError, RunOptions, RunResult};
use crate::sim::driver::{Observer, ObserverError, Sample};
use crate::sim::engine::{EngineKind, Integrator};
use crate::sim::series::Series;

/// Why two runs could not be compared.
#[derive(Debug, Error)]
pub enum XvalError {
    /// One of the runs failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The runs are not of the same length or arm.
    #[error("{0}")]
    Mismatch(String),
}

/// The largest difference a cross-validation accepts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// Endpoint distance (m): 1e-4 m, a tenth of a millimetre.
    pub endpoint_m: f64,
    /// Any joint angle (rad). 1e-3 rad: a 1e-4 m endpoint difference allows
    /// up to 1e-4 m / 0.10 m = 1e-3 rad in the wrist, the shortest segment.
    pub angle_rad: f64,
    /// Any joint torque (N m). 1e-2 N m: the attractive field turns a 1e-4 m
    /// endpoint difference into up to k |J| 1e-4 m = 100 N/m x 0.68 m x 1e-4 m
    /// = 6.8e-3 N m, and A and B add about 1e-3 N m more for differences of
    /// 1e-3 rad and 1e-3 rad/s.
    pub torque_nm: f64,
    /// Energy per cycle, relative: 0.1 %, well below the differences the
    /// claims turn on.
    pub energy_rel: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            endpoint_m: 1e-4,
            angle_rad: 1e-3,
            torque_nm: 1e-2,
            energy_rel: 1e-3,
        }
    }
}

/// Whether a difference is within its tolerance (a NaN never is).
pub fn within(difference: f64, tolerance: f64) -> bool {
    difference <= tolerance
}

/// Maximum and RMS of a difference, and where the maximum is.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct DiffStat {
    /// The largest difference.
    pub max: f64,
    /// The root mean square of the difference over every value compared.
    pub rms: f64,
    /// Time (s) of the largest difference (for the energy, the end of its cycle).
    pub at_t: f64,
    /// Number of values compared.
    pub count: usize,
}

#[derive(Default)]
struct Accum {
    max: f64,
    at_t: f64,
    sum2: f64,
    count: usize,
}

impl Accum {
    fn add(&mut self, d: f64, t: f64) {
        // A NaN difference must count as the largest.
        if d > self.max || d.is_nan() && !self.max.is_nan() {
            self.max = d;
            self.at_t = t;
        }
        self.sum2 += d * d;
        self.count += 1;
    }

    fn stat(&self) -> DiffStat {
        DiffStat {
            max: self.max,
            rms: if self.count > 0 {
                (self.sum2 / self.count as f64).sqrt()
            } else {
                0.0
            },
            at_t: self.at_t,
            count: self.count,
        }
    }
}

/// One cross-validation: a controller on ODE and on the rigid engine.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The controller.
    pub controller: Law,
    /// The rigid engine's integrator.
    pub integrator: Integrator,
    /// Endpoint distance (m).
    pub endpoint: DiffStat,
    /// Joint angles (rad).
    pub angles: DiffStat,
    /// Joint torques (N m).
    pub torques: DiffStat,
    /// Energy per cycle (relative).
    pub energy: DiffStat,
    /// The ODE run.
    pub ode: RunResult,
    /// The rigid run.
    pub rigid: RunResult,
}

/// A difference over its tolerance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exceeded {
    /// The controller.
    pub controller: Law,
    /// What differed: "endpoint", "angle", "torque" or "energy".
    pub quantity: &'static str,
    /// Its largest difference.
    pub max: f64,
    /// Its tolerance.
    pub tolerance: f64,
    /// The unit of both ("m", "rad", "N m" or "relative").
    pub unit: &'static str,
    /// Where the largest difference is (s).
    pub at_t: f64,
}

impl std::fmt::Display for Exceeded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} difference {:.3e} {} exceeds the tolerance {:.1e} {} (at t = {:.3} s)",
            self.controller.name(),
            self.quantity,
            self.max,
            self.unit,
            self.tolerance,
            self.unit,
            self.at_t
        )
    }
}

impl Comparison {
    /// The rows of the comparison: (quantity, unit, statistic, tolerance).
    fn rows(&self, tol: &Tolerances) -> [(&'static str, &'static str, DiffStat, f64); 4] {
        [
            ("endpoint", "m", self.endpoint, tol.endpoint_m),
            ("angle", "rad", self.angles, tol.angle_rad),
            ("torque", "N m", self.torques, tol.torque_nm),
            ("energy", "relative", self.energy, tol.energy_rel),
        ]
    }

    /// Every difference whose maximum exceeds (or is not within) its tolerance.
    pub fn exceeded(&self, tol: &Tolerances) -> Vec<Exceeded> {
        self.rows(tol)
            .into_iter()
            .filter(|(_, _, s, t)| !within(s.max, *t))
            .map(|(quantity, unit, s, tolerance)| Exceeded {
                controller: self.controller,
                quantity,
                max: s.max,
                tolerance,
                unit,
                at_t: s.at_t,
            })
            .collect()
    }

    /// A table for the terminal.
    pub fn format(&self, tol: &Tolerances) -> String {
        let mut s = format!(
            "{}: ODE vs rigid ({}), {} control steps, {} cycles\n{:<18} {:>11} {:>11} {:>11} {:>9}  ok\n",
            self.controller.name(),
            self.integrator,
            self.endpoint.count,
            self.energy.count,
            "difference",
            "max",
            "rms",
            "tolerance",
            "at t (s)",
        );
        for (q, unit, st, t) in self.rows(tol) {
            s += &format!(
                "{:<18} {:>11.3e} {:>11.3e} {:>11.1e} {:>9.3}  {}\n",
                format!("{q} ({unit})"),
                st.max,
                st.rms,
                t,
                st.at_t,
                if within(st.max, t) { "yes" } else { "NO" }
            );
        }
        s
    }
}

/// Compares two recorded runs of the same configuration, `a` the reference:
/// the endpoint distance, the joint angles and the torques.
///
/// # Errors
///
/// [`XvalError::Mismatch`] for runs of different lengths or joint counts.
pub fn compare_series(a: &Series, b: &Series) -> Result<(DiffStat, DiffStat, DiffStat), XvalError> {
    if a.len() != b.len() || a.joints() != b.joints() {
        return Err(mismatch(a, b.len(), b.joints()));
    }
    let mut against = Against::new(a);
    b.replay(0..b.len(), &mut against)
        .expect("the comparison takes every sample");
    against.finish()
}

fn mismatch(a: &Series, len: usize, joints: usize) -> XvalError {
    XvalError::Mismatch(format!(
        "the runs differ in length: {} steps of {} joints against {} of {}",
        a.len(),
        a.joints(),
        len,
        joints
    ))
}

/// The differences of a run from a recorded reference, taken sample by
/// sample as the run goes: why [`compare`] holds one series, not two (an
/// `xval` of 1e9 steps would otherwise hold 224 GB).
struct Against<'a> {
    reference: &'a Series,
    tip: Accum,
    ang: Accum,
    tq: Accum,
    /// Samples seen.
    seen: usize,
    /// Joints of the first sample of another arm, if any.
    other_joints: Option<usize>,
}

impl<'a> Against<'a> {
    fn new(reference: &'a Series) -> Against<'a> {
        Against {
            reference,
            tip: Accum::default(),
            ang: Accum::default(),
            tq: Accum::default(),
            seen: 0,
            other_joints: None,
        }
    }

    /// The endpoint, angle and torque statistics.
    fn finish(self) -> Result<(DiffStat, DiffStat, DiffStat), XvalError> {
        let a = self.reference;
        if self.seen != a.len() || self.other_joints.is_some() {
            let joints = self.other_joints.unwrap_or(a.joints());
            return Err(mismatch(a, self.seen, joints));
        }
        Ok((self.tip.stat(), self.ang.stat(), self.tq.stat()))
    }
}

impl Observer for Against<'_> {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        let (a, k) = (self.reference, self.seen);
        self.seen += 1;
        if k >= a.len() || s.theta.len() != a.joints() || self.other_joints.is_some() {
            if s.theta.len() != a.joints() {
                self.other_joints = Some(s.theta.len());
            }
            return Ok(());
        }
        let t = a.t[k];
        let dx = a.x[k] - s.fingertip[0];
        let dy = a.y[k] - s.fingertip[1];
        self.tip.add(dx.hypot(dy), t);
        for i in 0..a.joints() {
            self.ang.add((a.theta[i][k] - s.theta[i]).abs(), t);
            self.tq.add((a.tau[i][k] - s.tau[i]).abs(), t);
        }
        Ok(())
    }
}

/// The most [`compare`] of `config` holds at once (bytes, the process
/// itself not counted): the ODE run's series, which the rigid run is
/// compared against as it goes, and both runs' metrics.
pub fn peak_bytes(config: &Config) -> u64 {
    memory::recorded_bytes(config).saturating_add(memory::run_bytes(config))
}

/// The relative energy difference per cycle of two runs, `a` the reference.
///
/// # Errors
///
/// [`XvalError::Mismatch`] for runs with different numbers of cycles.
pub fn compare_energy(a: &RunResult, b: &RunResult) -> Result<DiffStat, XvalError> {
    if a.cycles.len() != b.cycles.len() {
        return Err(XvalError::Mismatch(format!(
            "the runs have {} and {} complete cycles",
            a.cycles.len(),
            b.cycles.len()
        )));
    }
    let mut acc = Accum::default();
    for (ca, cb) in a.cycles.iter().zip(&b.cycles) {
        let scale = ca.energy_j.abs();
        let d = (cb.energy_j - ca.energy_j).abs();
        let rel = if scale > 0.0 {
            d / scale
        } else if d == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        acc.add(rel, ca.t_end);
    }
    Ok(acc.stat())
}

/// Runs `controller` on `config` with ODE and with the rigid engine (the
/// integrator of `config.sim.integrator`, semi-implicit Euler by default) and
/// compares them: the comparison sets both the controller and the engine of
/// each run, whatever `config` says.
///
/// # Errors
///
/// [`XvalError::Run`] when either run fails.
pub fn compare(config: &ValidConfig, controller: Law) -> Result<Comparison, XvalError> {
    let (ode, ta) = super::recorded(config, controller, EngineKind::Ode, None)?;
    let mut against = Against::new(&ta);
    let rigid = experiment::run(
        &config.for_run(controller, EngineKind::Rigid),
        RunOptions::new().observe(&mut against),
    )?;
    let (endpoint, angles, torques) = against.finish()?;
    let energy = compare_energy(&ode, &rigid)?;
    Ok(Comparison {
        controller,
        integrator: config.sim.integrator,
        endpoint,
        angles,
        torques,
        energy,
        ode,
        rigid,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(offset: f64) -> Series {
        let mut t = Series::with_capacity(2, 3);
        for k in 0..3 {
            let theta = [0.1 * k as f64 + offset, -0.2];
            let s = Sample {
                step: k,
                t: k as f64 * 0.001,
                fingertip: [0.3 + offset, -0.3],
                target: [0.3, -0.3],
                theta: &theta,
                omega: &[0.0, 0.0],
                tau: &[1.0, 2.0 + offset],
            };
            t.push(&s);
        }
        t
    }

    #[test]
    fn identical_runs_differ_by_nothing() {
        let (e, a, q) = compare_series(&traj(0.0), &traj(0.0)).unwrap();
        for s in [e, a, q] {
            assert_eq!(s.max, 0.0);
            assert_eq!(s.rms, 0.0);
        }
        assert_eq!(e.count, 3);
        assert_eq!(a.count, 6);
    }

    #[test]
    fn differences_are_measured_and_judged() {
        let (e, a, q) = compare_series(&traj(0.0), &traj(2e-4)).unwrap();
        approx::assert_abs_diff_eq!(e.max, 2e-4, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(a.max, 2e-4, epsilon = 1e-12);
        // One of the two joints differs: RMS over both is max / sqrt(2).
        approx::assert_abs_diff_eq!(a.rms, 2e-4 / 2f64.sqrt(), epsilon = 1e-12);
        approx::assert_abs_diff_eq!(q.max, 2e-4, epsilon = 1e-12);
        let tol = Tolerances::default();
        assert!(e.max > tol.endpoint_m && a.max < tol.angle_rad);

        let mut short = traj(0.0);
        short = Series {
            t: short.t[..2].to_vec(),
            ..short
        };
        assert!(compare_series(&traj(0.0), &short).is_err());
    }

    #[test]
    fn a_nan_difference_is_the_largest() {
        let mut acc = Accum::default();
        acc.add(1.0, 0.0);
        acc.add(f64::NAN, 1.0);
        acc.add(2.0, 2.0);
        let s = acc.stat();
        assert!(s.max.is_nan());
        assert_eq!(s.at_t, 1.0);
        assert!(!within(s.max, 1e-4), "a NaN must fail every tolerance");
    }
}
