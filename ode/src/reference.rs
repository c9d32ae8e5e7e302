//! The C reference of `csrc/hinge_chain.c`: the same planar hinge chain as the
//! ODE arm, built and stepped through ODE's C API with no Rust in between. It
//! exists to check the safe wrapper bit for bit and to serve as the baseline of
//! the wrapper's overhead in benchmarks.

use std::ffi::{c_double, c_int};

use super::world::{check_mobility_spread, HingedSide};
use super::{init, OdeError};

/// Values recorded per joint and control period: raw hinge angle (rad), hinge
/// rate (rad/s), and the x and y (m) of the joint's child body.
pub const VALUES_PER_JOINT: usize = 4;
/// The C side's limit on the number of segments.
pub const MAX_SEGMENTS: usize = 16;

#[repr(C)]
struct HcParams {
    n: c_int,
    length: *const c_double,
    mass: *const c_double,
    inertia: *const c_double,
    com: *const c_double,
    theta0: *const c_double,
    gravity: [c_double; 3],
    erp: c_double,
    cfm: c_double,
    quick_step: c_int,
}

#[repr(C)]
struct HcController {
    k: c_double,
    a: *const c_double,
    b: *const c_double,
    c: *const c_double,
    neutral: *const c_double,
    integral: c_int,
    target_center: [c_double; 2],
    target_amplitude: c_double,
    target_frequency: c_double,
}

extern "C" {
    fn hc_run_controlled(
        p: *const HcParams,
        ctl: *const HcController,
        dt: c_double,
        steps: usize,
        final_theta: *mut c_double,
    ) -> c_int;
    fn hc_run(
        p: *const HcParams,
        dt: c_double,
        substeps: c_int,
        steps: usize,
        torques: *const c_double,
        out: *mut c_double,
    ) -> c_int;
}

/// What the C loops report when a joint rate passes 1e4 rad/s, or a torque
/// 1e9 N m: they stop before ODE could abort.
const C_LOOP_DIVERGED: OdeError = OdeError::StateOutOfRange {
    body: 0,
    what: "joint rate (rad/s) or torque (N m) in the C loop",
    value: f64::INFINITY,
    limit: 1e4,
};

/// The chain's parameters, per segment (all slices of equal length), already
/// scaled: the values that reach ODE.
#[derive(Debug, Clone)]
pub struct ChainParams<'a> {
    /// Segment lengths (m).
    pub length: &'a [f64],
    /// Masses (kg).
    pub mass: &'a [f64],
    /// Moments of inertia about the centre of mass (kg m^2), on every axis.
    pub inertia: &'a [f64],
    /// Centre of mass as a fraction of the length from the proximal joint.
    pub com_fraction: &'a [f64],
    /// Initial joint angles (rad).
    pub theta0: &'a [f64],
    /// Gravity (m/s^2).
    pub gravity: [f64; 3],
    /// ERP.
    pub erp: f64,
    /// CFM.
    pub cfm: f64,
    /// `dWorldQuickStep` instead of `dWorldStep`.
    pub quick_step: bool,
}

/// The controller and task of the C experiment loop (eq. 1 and the vertical
/// sine), per-joint slices of the chain's length.
#[derive(Debug, Clone)]
pub struct ControllerParams<'a> {
    /// Attractive-field stiffness (N/m).
    pub k: f64,
    /// Joint stiffness (N m/rad).
    pub a: &'a [f64],
    /// Joint damping (N m s/rad).
    pub b: &'a [f64],
    /// Integral gains (1/s).
    pub c: &'a [f64],
    /// Neutral posture (rad).
    pub neutral: &'a [f64],
    /// `None` for PD; `Some(false)` for the "feedback" integral, `Some(true)` for "output".
    pub integral_output: Option<bool>,
    /// Target centre (m).
    pub target_center: [f64; 2],
    /// Target amplitude (m).
    pub target_amplitude: f64,
    /// Target frequency (Hz).
    pub target_frequency: f64,
}

impl ChainParams<'_> {
    fn check(&self) -> Result<HcParams, OdeError> {
        let n = self.length.len();
        if n == 0 || n > MAX_SEGMENTS {
            return Err(OdeError::OutOfRange {
                what: "segments",
                value: n as f64,
                allowed: "1 ..= 16",
            });
        }
        check_lengths(
            "per-segment slice length",
            &[self.mass, self.inertia, self.com_fraction, self.theta0],
            n,
        )?;
        // The reference builds with the same checked values the wrapper
        // accepts, and the same limit on the hinged bodies' mobility spread
        // (segment i hangs from joint i at d_i = f_i l_i from its centre of
        // mass, and carries joint i + 1 at l_i - d_i).
        let mut sides = Vec::with_capacity(2 * n);
        for i in 0..n {
            let mass = super::Mass::diagonal(self.mass[i], [self.inertia[i]; 3])?;
            in_range("segment length (m)", self.length[i], 1e-6, 100.0)?;
            in_range("centre-of-mass fraction", self.com_fraction[i], 0.0, 1.0)?;
            in_range("initial angle (rad)", self.theta0[i], -10.0, 10.0)?;
            let d = self.com_fraction[i] * self.length[i];
            sides.push(HingedSide {
                body: i,
                mass,
                lever_arm_squared: d * d,
            });
            if i + 1 < n {
                let r = self.length[i] - d;
                sides.push(HingedSide {
                    body: i,
                    mass,
                    lever_arm_squared: r * r,
                });
            }
        }
        check_mobility_spread(&sides)?;
        for g in self.gravity {
            in_range("gravity (m/s^2)", g, -1e3, 1e3)?;
        }
        in_range("ERP", self.erp, 0.0, 1.0)?;
        in_range("CFM", self.cfm, 0.0, 1e6)?;
        Ok(HcParams {
            n: n as c_int,
            length: self.length.as_ptr(),
            mass: self.mass.as_ptr(),
            inertia: self.inertia.as_ptr(),
            com: self.com_fraction.as_ptr(),
            theta0: self.theta0.as_ptr(),
            gravity: self.gravity,
            erp: self.erp,
            cfm: self.cfm,
            quick_step: c_int::from(self.quick_step),
        })
    }
}

/// Checks that every slice has one value per segment (`n`).
fn check_lengths(what: &'static str, slices: &[&[f64]], n: usize) -> Result<(), OdeError> {
    match slices.iter().find(|s| s.len() != n) {
        Some(s) => Err(OdeError::OutOfRange {
            what,
            value: s.len() as f64,
            allowed: "one value per segment",
        }),
        None => Ok(()),
    }
}

/// Checks `lo <= x <= hi` (and so that `x` is finite).
fn in_range(what: &'static str, x: f64, lo: f64, hi: f64) -> Result<(), OdeError> {
    if x >= lo && x <= hi {
        Ok(())
    } else {
        Err(OdeError::OutOfRange {
            what,
            value: x,
            allowed: "the range of the C reference (see its documentation)",
        })
    }
}

fn check_dt(dt: f64) -> Result<(), OdeError> {
    if !(dt.is_finite() && (super::MIN_STEP..=super::MAX_STEP).contains(&dt)) {
        return Err(OdeError::OutOfRange {
            what: "step size (s)",
            value: dt,
            allowed: "1e-9 <= dt <= 10",
        });
    }
    Ok(())
}

/// Runs the whole experiment loop in C (`hc_run_controlled`): the chain driven
/// by eq. (1) at control period `dt` (s), one `dWorldStep` per period, for
/// `steps` periods. Returns the final joint angles (rad). The loop stops with
/// an error when a joint rate exceeds 1e4 rad/s (divergence), before ODE could
/// abort; it has no other checks (it is the benchmark baseline).
pub fn run_controlled(
    p: &ChainParams<'_>,
    ctl: &ControllerParams<'_>,
    dt: f64,
    steps: usize,
) -> Result<Vec<f64>, OdeError> {
    let raw = p.check()?;
    let n = p.length.len();
    check_dt(dt)?;
    if p.quick_step {
        return Err(OdeError::OutOfRange {
            what: "quick_step in the C experiment loop",
            value: 1.0,
            allowed: "false: the loop always uses dWorldStep",
        });
    }
    check_lengths(
        "per-joint gain slice length",
        &[ctl.a, ctl.b, ctl.c, ctl.neutral],
        n,
    )?;
    in_range("k (N/m)", ctl.k, 0.0, 1e9)?;
    for i in 0..n {
        in_range("A (N m/rad)", ctl.a[i], 0.0, 1e9)?;
        in_range("B (N m s/rad)", ctl.b[i], 0.0, 1e9)?;
        in_range("C (1/s)", ctl.c[i], 0.0, 1e9)?;
        in_range("neutral angle (rad)", ctl.neutral[i], -10.0, 10.0)?;
    }
    for x in ctl.target_center {
        in_range("target centre (m)", x, -1e3, 1e3)?;
    }
    in_range("target amplitude (m)", ctl.target_amplitude, 0.0, 1e3)?;
    in_range("target frequency (Hz)", ctl.target_frequency, 1e-9, 1e3)?;
    let c = HcController {
        k: ctl.k,
        a: ctl.a.as_ptr(),
        b: ctl.b.as_ptr(),
        c: ctl.c.as_ptr(),
        neutral: ctl.neutral.as_ptr(),
        integral: match ctl.integral_output {
            None => 0,
            Some(false) => 1,
            Some(true) => 2,
        },
        target_center: ctl.target_center,
        target_amplitude: ctl.target_amplitude,
        target_frequency: ctl.target_frequency,
    };
    let mut out = vec![0.0; n];
    init()?;
    // SAFETY: ODE is initialised for this thread; every pointer is valid for n
    // doubles, and the masses passed the wrapper's checks.
    let rc = unsafe { hc_run_controlled(&raw, &c, dt, steps, out.as_mut_ptr()) };
    if rc == -2 {
        return Err(C_LOOP_DIVERGED);
    }
    if rc != 0 {
        return Err(OdeError::Ode {
            call: "hc_run_controlled",
        });
    }
    Ok(out)
}

/// Runs the C reference: `torques.len() / n` control periods of `substeps` ODE
/// steps of `dt` (s), torque row k held over period k. Returns the recorded
/// state, [`VALUES_PER_JOINT`] values per joint per period. Every value is
/// checked first; the loop stops with an error when a joint rate passes
/// 1e4 rad/s, before ODE could abort. With the quick stepper the result
/// depends on ODE's global random generator: seed it and hold
/// [`crate::quick_step_run`] around a run that must be reproducible.
pub fn run_chain(
    p: &ChainParams<'_>,
    dt: f64,
    substeps: u32,
    torques: &[f64],
) -> Result<Vec<f64>, OdeError> {
    let raw = p.check()?;
    let n = p.length.len();
    check_dt(dt)?;
    if substeps == 0 || substeps > i32::MAX as u32 {
        return Err(OdeError::OutOfRange {
            what: "substeps",
            value: substeps as f64,
            allowed: ">= 1",
        });
    }
    if torques.len() % n != 0 {
        return Err(OdeError::OutOfRange {
            what: "torque sequence length",
            value: torques.len() as f64,
            allowed: "a multiple of the joint count",
        });
    }
    for t in torques {
        in_range("torque (N m)", *t, -super::MAX_TORQUE, super::MAX_TORQUE)?;
    }
    let steps = torques.len() / n;
    let mut out = vec![0.0; steps * n * VALUES_PER_JOINT];
    init()?;
    // The quick stepper draws from ODE's global random generator (see
    // `crate::quick_step_run` for whole-run reproducibility).
    let _random = p.quick_step.then(super::init::lock_random);
    // SAFETY: ODE is initialised for this thread; every pointer is valid for n
    // (params) or steps * n (torques) or steps * n * 4 (out) doubles, and the
    // masses passed the same checks as the wrapper's.
    let rc = unsafe {
        hc_run(
            &raw,
            dt,
            substeps as c_int,
            steps,
            torques.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    if rc == -2 {
        return Err(C_LOOP_DIVERGED);
    }
    if rc != 0 {
        return Err(OdeError::Ode { call: "hc_run" });
    }
    Ok(out)
}
