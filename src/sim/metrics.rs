//! Measurements taken while a run goes (nothing holds the trajectory): per
//! window of one task cycle (2 s in the paper), the energy measures of
//! docs/model.md section 2, the RMS tracking error, the vertical displacement
//! and the shoulder torque's peak-to-peak. The claim measures of a recorded
//! series (`crate::analysis`) replay it through the same [`MetricsRecorder`],
//! so that a cycle's numbers are the same bits wherever they are reported.
//!
//! Everything is sampled where the driver samples (`sim.sampling`): by
//! default on the control grid, where the power of a control period is the
//! held torque times the joint rate at its start (a rectangle rule). With one
//! physics step per control period (the paper's 1 ms) that is the step's own
//! rate; with several sub-steps the rate inside the period is not seen, so
//! the energy integral is only as fine as the control period, unless the
//! run samples every physics step (`sampling = "physics"`).

use serde::{Deserialize, Serialize};

use super::driver::{Observer, ObserverError, Sample};

/// How a Table I cell's energy is read from a 2-s window (docs/fidelity.md): the
/// key `metrics.energy`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum EnergyReading {
    /// E = 2 pi sum_i integral |tau_i thetadot_i| dt over the window (our
    /// default reading of the paper's "2 pi tau thetadot").
    #[default]
    #[serde(rename = "2pi-integral")]
    TwoPiIntegral,
    /// 2 pi times the mean power over the window: pi times the integral.
    #[serde(rename = "2pi-mean-power")]
    TwoPiMeanPower,
}

impl EnergyReading {
    /// Both readings, the default first.
    pub const ALL: [EnergyReading; 2] =
        [EnergyReading::TwoPiIntegral, EnergyReading::TwoPiMeanPower];

    /// The factor on the default E (2 pi integral) for a window of
    /// `window_s` seconds (the mean power is the integral over the window's
    /// length: 0.5 for the paper's 2-s cycle).
    pub fn scale(self, window_s: f64) -> f64 {
        match self {
            EnergyReading::TwoPiIntegral => 1.0,
            EnergyReading::TwoPiMeanPower => 1.0 / window_s,
        }
    }

    /// Whether this is the default reading (then it is not printed).
    pub fn is_default(&self) -> bool {
        *self == EnergyReading::default()
    }

    /// The reading's short name.
    pub fn name(self) -> &'static str {
        match self {
            EnergyReading::TwoPiIntegral => "2pi-integral",
            EnergyReading::TwoPiMeanPower => "2pi-mean-power",
        }
    }
}

/// The measures of one window [t_start, t_end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleMetrics {
    /// Window index, from 0.
    pub index: usize,
    /// Start of the window (s).
    pub t_start: f64,
    /// End of the window (s): Table I's "time".
    pub t_end: f64,
    /// The paper's energy: E = 2 pi sum_i integral |tau_i thetadot_i| dt (J).
    pub energy_j: f64,
    /// Absolute work W_abs = sum_i integral |tau_i thetadot_i| dt (J).
    pub work_abs_j: f64,
    /// Positive work W_pos = sum_i integral max(tau_i thetadot_i, 0) dt (J).
    pub work_pos_j: f64,
    /// RMS of |x - r| over the window (m).
    pub rms_error_m: f64,
    /// Peak-to-peak fingertip y over the window (m).
    pub vertical_displacement_m: f64,
    /// Peak-to-peak shoulder torque over the window (N m).
    pub shoulder_torque_p2p_nm: f64,
}

impl CycleMetrics {
    /// How many measures [`CycleMetrics::reported`] gives.
    pub const REPORTED: usize = 7;

    /// The measures a cycle is reported by, in the order of the terminal's
    /// table and of a sweep summary's columns: the window's end, E, W_abs,
    /// W_pos, the RMS error, the vertical displacement and the shoulder
    /// torque's peak-to-peak.
    pub fn reported(&self) -> [f64; Self::REPORTED] {
        [
            self.t_end,
            self.energy_j,
            self.work_abs_j,
            self.work_pos_j,
            self.rms_error_m,
            self.vertical_displacement_m,
            self.shoulder_torque_p2p_nm,
        ]
    }
}

/// The smallest and largest of a stream of values: the one peak-to-peak
/// implementation, used while running and on recorded series alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    /// The smallest value so far (+infinity before any).
    pub lo: f64,
    /// The largest value so far (-infinity before any).
    pub hi: f64,
}

impl Default for Extent {
    fn default() -> Self {
        Extent {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
}

impl Extent {
    /// The extent of `values`.
    pub fn of(values: &[f64]) -> Extent {
        let mut e = Extent::default();
        for &v in values {
            e.push(v);
        }
        e
    }

    /// Takes one value.
    pub fn push(&mut self, v: f64) {
        self.lo = self.lo.min(v);
        self.hi = self.hi.max(v);
    }

    /// Peak-to-peak, max - min (in the values' unit); NaN before any value.
    pub fn span(&self) -> f64 {
        if self.lo > self.hi {
            f64::NAN
        } else {
            self.hi - self.lo
        }
    }
}

/// Peak-to-peak value of `v`, max - min (in the unit of `v`); NaN for an empty slice.
pub fn peak_to_peak(v: &[f64]) -> f64 {
    Extent::of(v).span()
}

/// Bounds beyond which a run is not worth finishing: a search's candidate
/// that crosses one is abandoned at the end of the first cycle that shows it
/// ([`Abandoned`]), instead of running on to the end.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CycleLimits {
    /// Largest energy E of a cycle (J).
    pub max_energy_j: f64,
    /// Largest magnitude of any joint angle (rad) within a cycle.
    pub max_angle_rad: f64,
}

/// Why a run was abandoned: the cycle that crossed a [`CycleLimits`] bound.
#[derive(Debug, Clone, PartialEq, serde::Serialize, thiserror::Error)]
#[error("abandoned after cycle {index} (ending at {t_end} s): {what}")]
pub struct Abandoned {
    /// The cycle, from 0.
    pub index: usize,
    /// Its end (s).
    pub t_end: f64,
    /// The bound crossed, with the value.
    pub what: String,
}

/// The sums of one window while it is open (the batched engine keeps them
/// in lanes and hands each lane's over at the window's end).
#[derive(Debug, Clone, Default)]
pub(crate) struct Window {
    pub(crate) count: usize,
    /// Sums of |tau_i thetadot_i| dt and max(tau_i thetadot_i, 0) dt (J).
    pub(crate) work_abs: f64,
    pub(crate) work_pos: f64,
    /// Sum of |x - r|^2 (m^2).
    pub(crate) err2: f64,
    /// Fingertip y (m) and shoulder torque (N m).
    pub(crate) y: Extent,
    pub(crate) tau1: Extent,
    /// Largest |theta_i| (rad), kept only under limits.
    pub(crate) angle: f64,
}

/// Accumulates [`CycleMetrics`] over windows of a fixed number of control
/// steps: the one implementation of the per-cycle measures, fed by a running
/// simulation (as an [`Observer`]) or by a recorded series replayed through
/// it.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    window_steps: usize,
    dt: f64,
    done: Vec<CycleMetrics>,
    /// The first control step of the open window.
    start_step: usize,
    open: Window,
    limits: Option<CycleLimits>,
    /// Set when a cycle crossed `limits`.
    abandoned: Option<Abandoned>,
}

impl MetricsRecorder {
    /// Windows of `window_steps` control steps of `dt` seconds each, with
    /// room for `expected_windows` windows so that the run does not allocate.
    ///
    /// # Panics
    ///
    /// If `window_steps` is 0.
    pub fn with_capacity(window_steps: usize, dt: f64, expected_windows: usize) -> MetricsRecorder {
        MetricsRecorder {
            done: Vec::with_capacity(expected_windows),
            ..MetricsRecorder::new(window_steps, dt)
        }
    }

    /// Windows of `window_steps` control steps of `dt` seconds each.
    ///
    /// # Panics
    ///
    /// If `window_steps` is 0.
    pub fn new(window_steps: usize, dt: f64) -> MetricsRecorder {
        assert!(window_steps > 0, "a metrics window needs at least one step");
        MetricsRecorder {
            window_steps,
            dt,
            done: Vec::new(),
            start_step: 0,
            open: Window::default(),
            limits: None,
            abandoned: None,
        }
    }

    /// The same recorder, stopping the run at the end of the first cycle
    /// that crosses a bound of `limits`: its observation fails with
    /// [`Abandoned`] (the cycle itself is kept).
    pub fn with_limits(self, limits: CycleLimits) -> MetricsRecorder {
        MetricsRecorder {
            limits: Some(limits),
            ..self
        }
    }

    /// The complete windows so far; an incomplete last window is left out.
    pub fn cycles(&self) -> &[CycleMetrics] {
        &self.done
    }

    /// Consumes the recorder, returning the complete windows.
    pub fn into_cycles(self) -> Vec<CycleMetrics> {
        self.done
    }

    /// The cycle that crossed the limits, if one did.
    pub fn abandoned(&self) -> Option<&Abandoned> {
        self.abandoned.as_ref()
    }

    /// Whether the recorder has limits (then the largest angle counts).
    pub(crate) fn has_limits(&self) -> bool {
        self.limits.is_some()
    }

    fn close_window(&mut self) -> Result<(), ObserverError> {
        let w = std::mem::take(&mut self.open);
        self.push_window(w)
    }

    /// Closes the window `w` as if its samples had been observed here: its
    /// cycle is kept, then checked against the limits.
    pub(crate) fn push_window(&mut self, w: Window) -> Result<(), ObserverError> {
        let index = self.done.len();
        let t_start = self.start_step as f64 * self.dt;
        let t_end = (self.start_step + w.count) as f64 * self.dt;
        self.done.push(CycleMetrics {
            index,
            t_start,
            t_end,
            energy_j: std::f64::consts::TAU * w.work_abs,
            work_abs_j: w.work_abs,
            work_pos_j: w.work_pos,
            rms_error_m: (w.err2 / w.count as f64).sqrt(),
            vertical_displacement_m: w.y.span(),
            shoulder_torque_p2p_nm: w.tau1.span(),
        });
        self.start_step += w.count;
        let Some(limits) = self.limits else {
            return Ok(());
        };
        let c = &self.done[index];
        // A NaN crosses every bound.
        let beyond = |x: f64, bound: f64| x.is_nan() || x > bound;
        let what = if beyond(c.energy_j, limits.max_energy_j) {
            format!("energy {} J > {} J", c.energy_j, limits.max_energy_j)
        } else if beyond(w.angle, limits.max_angle_rad) {
            format!(
                "a joint angle reached {} rad > {} rad",
                w.angle, limits.max_angle_rad
            )
        } else {
            return Ok(());
        };
        let a = Abandoned { index, t_end, what };
        self.abandoned = Some(a.clone());
        Err(ObserverError::new(a))
    }
}

impl Observer for MetricsRecorder {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        let w = &mut self.open;
        for (tau, omega) in s.tau.iter().zip(s.omega) {
            // Power of joint i over [t_k, t_k + dt): the held torque times the
            // rate at t_k (rectangle rule on the control grid).
            let p = tau * omega;
            w.work_abs += p.abs() * self.dt;
            w.work_pos += p.max(0.0) * self.dt;
        }
        let ex = s.fingertip[0] - s.target[0];
        let ey = s.fingertip[1] - s.target[1];
        w.err2 += ex * ex + ey * ey;
        w.y.push(s.fingertip[1]);
        w.tau1.push(s.tau[0]);
        if self.limits.is_some() {
            for a in s.theta {
                // A NaN is kept (f64::max would drop it).
                if a.is_nan() || a.abs() > w.angle {
                    w.angle = a.abs();
                }
            }
        }
        w.count += 1;
        if w.count == self.window_steps {
            self.close_window()?;
        }
        Ok(())
    }
}

/// The sample ranges of the complete windows of `window_steps` samples in a
/// series of `len` samples (none when `window_steps` is 0).
pub fn windows(len: usize, window_steps: usize) -> Vec<std::ops::Range<usize>> {
    if window_steps == 0 {
        return Vec::new();
    }
    (0..len / window_steps)
        .map(|w| w * window_steps..(w + 1) * window_steps)
        .collect()
}

/// The window ending at `t_end` (s), if one does (to within half a step).
pub fn window_ending_at(cycles: &[CycleMetrics], t_end: f64, dt: f64) -> Option<&CycleMetrics> {
    cycles.iter().find(|c| (c.t_end - t_end).abs() < 0.5 * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(rec: &mut MetricsRecorder, steps: usize, dt: f64, f: impl Fn(f64) -> (f64, f64, f64)) {
        for k in 0..steps {
            let t = k as f64 * dt;
            let (y, tau, omega) = f(t);
            let theta = [0.0];
            let s = Sample {
                step: k,
                t,
                fingertip: [0.3, y],
                target: [0.3, -0.3],
                theta: &theta,
                omega: &[omega],
                tau: &[tau],
            };
            rec.observe(&s).unwrap();
        }
    }

    #[test]
    fn constant_power_integrates_exactly() {
        let dt = 0.001;
        let mut rec = MetricsRecorder::new(2000, dt);
        // tau * omega = -2 W for 2 s: |work| = 4 J, positive work 0.
        feed(&mut rec, 4500, dt, |_| (-0.3, 1.0, -2.0));
        let c = rec.cycles();
        assert_eq!(c.len(), 2, "the incomplete third window is left out");
        approx::assert_relative_eq!(c[0].work_abs_j, 4.0, max_relative = 1e-9);
        approx::assert_relative_eq!(
            c[0].energy_j,
            8.0 * std::f64::consts::PI,
            max_relative = 1e-9
        );
        assert_eq!(c[0].work_pos_j, 0.0);
        assert_eq!(c[0].rms_error_m, 0.0);
        approx::assert_abs_diff_eq!(c[1].t_end, 4.0, epsilon = 1e-12);
    }

    #[test]
    fn sine_displacement_and_error() {
        let dt = 0.001;
        let mut rec = MetricsRecorder::new(2000, dt);
        let w = std::f64::consts::PI; // 0.5 Hz
        feed(&mut rec, 2000, dt, |t| {
            (-0.3 + 0.1 * (w * t).sin(), 0.0, 0.0)
        });
        let c = &rec.cycles()[0];
        approx::assert_abs_diff_eq!(c.vertical_displacement_m, 0.2, epsilon = 1e-6);
        // RMS of 0.1 sin over whole cycles is 0.1 / sqrt 2.
        approx::assert_abs_diff_eq!(c.rms_error_m, 0.1 / 2f64.sqrt(), epsilon = 1e-6);
    }

    #[test]
    fn extents_and_windows() {
        let a = 0.37;
        let v: Vec<f64> = (0..2000)
            .map(|k| 1.5 + a * (std::f64::consts::TAU * k as f64 / 2000.0).sin())
            .collect();
        approx::assert_abs_diff_eq!(peak_to_peak(&v), 2.0 * a, epsilon = 1e-9);
        assert!(peak_to_peak(&[]).is_nan());
        assert_eq!(Extent::of(&[2.0, -1.0, 0.5]), Extent { lo: -1.0, hi: 2.0 });
        assert_eq!(windows(4500, 2000), vec![0..2000, 2000..4000]);
        assert!(windows(10, 0).is_empty());
    }

    #[test]
    fn limits_abandon_at_the_first_cycle_that_crosses_them() {
        let dt = 0.001;
        let limits = CycleLimits {
            max_energy_j: 30.0,
            max_angle_rad: 10.0,
        };
        // |tau omega| = 2 W: E = 2 pi * 4 J = 25.1 J per 2-s cycle, within.
        let mut rec = MetricsRecorder::new(2000, dt).with_limits(limits);
        feed(&mut rec, 6000, dt, |_| (-0.3, 1.0, -2.0));
        assert_eq!(rec.cycles().len(), 3);
        // The power grows after 3 s: the second cycle crosses 30 J.
        let mut rec = MetricsRecorder::new(2000, dt).with_limits(limits);
        let mut failed = None;
        for k in 0..6000 {
            let t = k as f64 * dt;
            let s = Sample {
                step: k,
                t,
                fingertip: [0.3, -0.3],
                target: [0.3, -0.3],
                theta: &[0.0],
                omega: &[if t < 3.0 { 2.0 } else { 4.0 }],
                tau: &[1.0],
            };
            if let Err(e) = rec.observe(&s) {
                failed = Some((k, e.to_string()));
                break;
            }
        }
        let (k, text) = failed.expect("abandoned");
        assert_eq!(k, 3999, "at the end of the second cycle");
        assert!(
            text.contains("abandoned after cycle 1") && text.contains("> 30 J"),
            "{text}"
        );
        // An angle beyond the bound, or a NaN, crosses too.
        let mut rec = MetricsRecorder::new(10, dt).with_limits(limits);
        let s = Sample {
            step: 0,
            t: 0.0,
            fingertip: [0.0, 0.0],
            target: [0.0, 0.0],
            theta: &[f64::NAN],
            omega: &[0.0],
            tau: &[0.0],
        };
        let errs = (0..10).filter(|_| rec.observe(&s).is_err()).count();
        assert_eq!(errs, 1);
    }
}
