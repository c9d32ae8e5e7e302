//! The plain-C floor of the rigid engine's step (`csrc/rigid_floor.c`): the
//! paper's 3-link arm on the closed-form dynamics under eq. (1), stepped by
//! semi-implicit Euler with the driver's checks, written in C with no Rust
//! in between. A benchmark baseline only (the `reference` feature): it
//! shares no code with the Rust engine, and its trigonometry is glibc's.

use std::ffi::{c_double, c_int};

/// One segment: length (m), mass (kg), inertia about the centre of mass
/// (kg m^2), centre of mass as a fraction of the length from the joint.
#[derive(Debug, Clone, Copy)]
pub struct Segment {
    /// Length (m).
    pub length: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Inertia about the centre of mass (kg m^2).
    pub inertia: f64,
    /// Centre of mass, a fraction of the length.
    pub com_fraction: f64,
}

/// The run: the arm, the controller and the target.
#[derive(Debug, Clone, Copy)]
pub struct FloorRun {
    /// The three segments, shoulder outwards.
    pub segments: [Segment; 3],
    /// Initial joint angles (rad).
    pub theta0: [f64; 3],
    /// Gravity (m/s^2, world x-y).
    pub gravity: [f64; 2],
    /// Eq. (1): k (N/m).
    pub k: f64,
    /// A (N m/rad), B (N m s/rad), C (1/s), theta_n (rad), per joint.
    pub a: [f64; 3],
    /// See [`FloorRun::a`].
    pub b: [f64; 3],
    /// See [`FloorRun::a`].
    pub c: [f64; 3],
    /// See [`FloorRun::a`].
    pub neutral: [f64; 3],
    /// The integral term: `None` for PD, `Some(false)` accumulating the
    /// feedback torque, `Some(true)` the output torque.
    pub integral_output: Option<bool>,
    /// The target's centre (m), amplitude (m) and frequency (Hz).
    pub center: [f64; 2],
    /// See [`FloorRun::center`].
    pub amplitude: f64,
    /// See [`FloorRun::center`].
    pub frequency: f64,
}

#[repr(C)]
struct RfParams {
    length: [c_double; 3],
    mass: [c_double; 3],
    inertia: [c_double; 3],
    com_fraction: [c_double; 3],
    theta0: [c_double; 3],
    gravity: [c_double; 2],
    k: c_double,
    a: [c_double; 3],
    b: [c_double; 3],
    c: [c_double; 3],
    neutral: [c_double; 3],
    integral: c_int,
    center: [c_double; 2],
    amplitude: c_double,
    frequency: c_double,
}

extern "C" {
    fn rf_run(p: *const RfParams, dt: c_double, steps: usize, state: *mut c_double) -> c_int;
}

/// Why the C loop stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FloorError {
    /// A state out of range (non-finite angle or |rate| > 1e4 rad/s).
    #[error("the C floor's state left its range")]
    State,
    /// A torque out of range (|tau| > 1e8 N m or not finite).
    #[error("the C floor's torque left its range")]
    Torque,
    /// The mass matrix was not positive definite.
    #[error("the C floor's mass matrix was not positive definite")]
    Singular,
    /// A step that is not finite and positive.
    #[error("the C floor's step must be finite and positive")]
    Step,
}

/// Runs `steps` control steps of `dt` (s) and returns the final angles
/// (rad) and rates (rad/s).
///
/// # Errors
///
/// A [`FloorError`] saying why the loop stopped.
pub fn run(r: &FloorRun, dt: f64, steps: usize) -> Result<[f64; 6], FloorError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(FloorError::Step);
    }
    let s = &r.segments;
    let p = RfParams {
        length: s.map(|x| x.length),
        mass: s.map(|x| x.mass),
        inertia: s.map(|x| x.inertia),
        com_fraction: s.map(|x| x.com_fraction),
        theta0: r.theta0,
        gravity: r.gravity,
        k: r.k,
        a: r.a,
        b: r.b,
        c: r.c,
        neutral: r.neutral,
        integral: match r.integral_output {
            None => 0,
            Some(false) => 1,
            Some(true) => 2,
        },
        center: r.center,
        amplitude: r.amplitude,
        frequency: r.frequency,
    };
    let mut state = [0.0; 6];
    // SAFETY: `p` is a valid, initialised RfParams that outlives the call;
    // `state` holds the six doubles rf_run writes; rf_run keeps no pointer.
    let rc = unsafe { rf_run(&p, dt, steps, state.as_mut_ptr()) };
    match rc {
        0 => Ok(state),
        1 => Err(FloorError::State),
        2 => Err(FloorError::Torque),
        _ => Err(FloorError::Singular),
    }
}
