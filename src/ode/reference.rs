//! The C reference of `csrc/hinge_chain.c`: the same planar hinge chain as the
//! ODE arm, built and stepped through ODE's C API with no Rust in between. It
//! exists to check the safe wrapper bit for bit and to serve as the baseline of
//! the wrapper's overhead in benchmarks.

use std::ffi::{c_double, c_int};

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

extern "C" {
    fn hc_run(
        p: *const HcParams,
        dt: c_double,
        substeps: c_int,
        steps: usize,
        torques: *const c_double,
        out: *mut c_double,
    ) -> c_int;
}

/// The chain's parameters, per segment (all slices of equal length), already
/// scaled: the values that reach ODE.
#[derive(Debug, Clone)]
pub struct ChainParams<'a> {
    pub length: &'a [f64],
    pub mass: &'a [f64],
    pub inertia: &'a [f64],
    pub com_fraction: &'a [f64],
    pub theta0: &'a [f64],
    pub gravity: [f64; 3],
    pub erp: f64,
    pub cfm: f64,
    pub quick_step: bool,
}

/// Runs the C reference: `torques.len() / n` control periods of `substeps` ODE
/// steps of `dt` (s), torque row k held over period k. Returns the recorded
/// state, [`VALUES_PER_JOINT`] values per joint per period.
pub fn run_chain(
    p: &ChainParams<'_>,
    dt: f64,
    substeps: u32,
    torques: &[f64],
) -> Result<Vec<f64>, OdeError> {
    let n = p.length.len();
    if n == 0 || n > MAX_SEGMENTS {
        return Err(OdeError::OutOfRange {
            what: "segments",
            value: n as f64,
            allowed: "1 ..= 16",
        });
    }
    for s in [p.mass, p.inertia, p.com_fraction, p.theta0] {
        if s.len() != n {
            return Err(OdeError::OutOfRange {
                what: "per-segment slice length",
                value: s.len() as f64,
                allowed: "equal to the number of lengths",
            });
        }
    }
    // The reference builds with the same checked values the wrapper accepts.
    for i in 0..n {
        super::Mass::diagonal(p.mass[i], [p.inertia[i]; 3])?;
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(OdeError::OutOfRange {
            what: "step size (s)",
            value: dt,
            allowed: "> 0",
        });
    }
    if substeps == 0 || substeps > i32::MAX as u32 {
        return Err(OdeError::OutOfRange {
            what: "substeps",
            value: substeps as f64,
            allowed: ">= 1",
        });
    }
    if torques.len() % n != 0 || torques.iter().any(|t| !t.is_finite()) {
        return Err(OdeError::NotFinite {
            what: "torque sequence (finite, a multiple of the joint count)",
        });
    }
    let steps = torques.len() / n;
    let mut out = vec![0.0; steps * n * VALUES_PER_JOINT];
    let raw = HcParams {
        n: n as c_int,
        length: p.length.as_ptr(),
        mass: p.mass.as_ptr(),
        inertia: p.inertia.as_ptr(),
        com: p.com_fraction.as_ptr(),
        theta0: p.theta0.as_ptr(),
        gravity: p.gravity,
        erp: p.erp,
        cfm: p.cfm,
        quick_step: c_int::from(p.quick_step),
    };
    init();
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
    if rc != 0 {
        return Err(OdeError::Ode { call: "hc_run" });
    }
    Ok(out)
}
