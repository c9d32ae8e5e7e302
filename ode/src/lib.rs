//! A safe wrapper over the parts of the Open Dynamics Engine (through
//! `ode-sys`) that a planar hinged arm needs: worlds, rigid bodies, masses and
//! hinge joints. Every `unsafe` block of the project lives in this crate, each
//! with a `// SAFETY:` line saying why it holds.
//!
//! ```
//! use ode::{Mass, World};
//!
//! // A pendulum: a 1-kg bob 0.5 m below a hinge to the environment.
//! let world = World::new()?;
//! world.set_gravity([0.0, -9.81, 0.0])?;
//! let bob = world.create_body();
//! bob.set_mass(&Mass::diagonal(1.0, [0.01; 3])?);
//! bob.set_position([0.5, 0.0, 0.0])?; // held out horizontally
//! let hinge = world.create_hinge(bob, None)?;
//! hinge.set_anchor([0.0, 0.0, 0.0])?;
//! hinge.set_axis([0.0, 0.0, 1.0])?;
//! for _ in 0..100 {
//!     world.step(0.001)?;
//! }
//! assert!(hinge.angle() < 0.0, "the bob falls clockwise");
//! # Ok::<(), ode::OdeError>(())
//! ```
//!
//! # Initialisation
//! ODE is initialised once per process, behind a `std::sync::OnceLock`, by
//! the first world ([`init`]); that first call also checks that the libode
//! loaded at run time is the double-precision build the bindings were
//! generated for ([`check_precision`]), and installs handlers that route
//! ODE's messages into the `log` facade without ever unwinding into C.
//!
//! # Ownership
//! A [`World`] owns every body and joint created in it; ODE frees them all in
//! `dWorldDestroy` when the world is dropped. [`Body`] and [`Hinge`] are
//! `Copy` handles that borrow their world (`Body<'w>` cannot outlive `&'w World`),
//! and no handle can destroy its object, so nothing is freed twice and no
//! handle dangles:
//!
//! ```compile_fail
//! use ode::World;
//! let body = {
//!     let world = World::new().unwrap();
//!     world.create_body()
//! }; // the world, and with it the body, is gone here
//! let _ = body.position();
//! ```
//!
//! # Threads
//! ODE keeps per-thread data (its memory arenas and, with the TLS manager,
//! collision caches) that `dAllocateODEDataForThread` must set up in each thread
//! that calls into ODE. The wrapper does this lazily for the current thread
//! whenever a world is created or stepped. A `World` may therefore be moved to
//! another thread (`Send`), but it is never shared between threads: it is
//! `!Sync`, because every method mutates ODE's state through `&self`.
//!
//! The same holds for joints:
//!
//! ```compile_fail
//! use ode::World;
//! let world = World::new().unwrap();
//! let body = world.create_body();
//! let hinge = world.create_hinge(body, None).unwrap();
//! drop(world); // cannot move out of `world` while `hinge` borrows it
//! let _ = hinge.angle();
//! ```
//!
//! ```compile_fail
//! fn shared<T: Sync>() {}
//! shared::<ode::World>();
//! ```
//!
//! # Checked values
//! ODE aborts the whole process on some invalid values (a bad mass, a zero
//! step, a joint attached to one body twice), and on some valid-looking ones
//! whose arithmetic overflows or divides by zero inside a step (a subnormal
//! step, a quaternion or axis whose squared length overflows, a loop of
//! hinges, bodies too unlike for double precision). Every value is checked
//! here in Rust first and rejected with an [`OdeError`] naming the quantity
//! and its allowed range; the hinges must form a tree, and a step is refused
//! when the hinged bodies' mobilities spread beyond [`MAX_MOBILITY_RATIO`].
//! This crate's `tests/no_abort.rs` drives all of it with arbitrary values.
//!
//! # The C reference
//! With the `reference` feature, [`reference`] builds and steps the same
//! chain through ODE's C API alone (`csrc/hinge_chain.c`): the tests compare
//! the wrapper with it bit for bit, and the benchmarks use it as the
//! baseline. It is for tests and benchmarks only.

// Numeric code indexes parallel arrays (matrix rows, joints); index loops
// say so plainly.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

mod body;
mod error;
mod init;
mod joint;
mod mass;
#[cfg(feature = "reference")]
pub mod reference;
#[cfg(feature = "reference")]
pub mod rigid_floor;
mod world;

pub use body::Body;
pub use error::OdeError;
pub use init::{
    check_precision, configuration, has_configuration, init, quick_step_run, send_message,
    set_random_seed, DOUBLE_PRECISION_TOKEN,
};
pub use joint::{Hinge, MAX_TORQUE};
pub use mass::{Mass, INERTIA_RANGE, MASS_RANGE, MAX_INERTIA_RATIO, SCALED_MINOR_MIN};
pub use world::{
    World, MAX_CFM, MAX_GRAVITY, MAX_MOBILITY_RATIO, MAX_POSITION, MAX_SPEED, MAX_STEP, MIN_STEP,
};

/// A 3-vector in world coordinates (m, m/s, rad/s or N m, as documented per method).
pub type Vec3 = [f64; 3];

/// Checks that every component of `v` is finite.
fn check_finite3(what: &'static str, v: Vec3) -> Result<(), OdeError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(OdeError::NotFinite { what })
    }
}

/// Checks that `x` is finite.
fn check_finite(what: &'static str, x: f64) -> Result<(), OdeError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(OdeError::NotFinite { what })
    }
}
