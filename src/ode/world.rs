use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

use super::{check_finite, check_finite3, init, Body, Hinge, OdeError, Vec3};

/// Largest step size (s) the wrapper passes to ODE.
pub const MAX_STEP: f64 = 10.0;
/// Smallest step size (s) the wrapper passes to ODE: ODE divides by the step,
/// and a step of 1e-310 s aborts it in `dNormalize4` even for a body at rest.
pub const MIN_STEP: f64 = 1e-9;
/// Largest body speed (m/s) and angular speed (rad/s) with which a world may
/// be stepped, and largest distance of a body from the origin (m). Within these
/// bounds, and with the bounded masses, torques and steps the wrapper accepts,
/// one ODE step cannot overflow; beyond them ODE's quaternion update can reach
/// infinity, and ODE aborts the process in `dNormalize4` (seen with 0.16.2).
pub const MAX_SPEED: f64 = 1e6;
/// See [`MAX_SPEED`].
pub const MAX_POSITION: f64 = 1e9;

/// An ODE world (`dWorldID`): the gravity, the solver settings, and every body
/// and joint created in it, all freed together when the world is dropped.
///
/// `Send` (it may be moved to another thread, which gets ODE's per-thread data
/// on first use) but not `Sync`: all methods mutate ODE state through `&self`,
/// so that the handles borrowing the world can be used while it steps.
pub struct World {
    id: ode_sys::dWorldID,
    /// This world's own self-threaded stepping implementation. Without one,
    /// ODE steps every world through a single process-global implementation
    /// that is not thread-safe: two worlds stepped at once in two threads abort
    /// in `dxSelfWakeup::WaitWakeup` (seen with Debian's libode 0.16.2).
    threading: ode_sys::dThreadingImplementationID,
    /// Every body of the world, for the state check before each step.
    bodies: RefCell<Vec<ode_sys::dBodyID>>,
    // Makes World !Sync (Cell is !Sync) without affecting Send.
    _not_sync: PhantomData<Cell<()>>,
}

// SAFETY: a dWorld is a heap object with no affinity to the thread that made
// it; ODE only needs per-thread data in whichever thread calls into it, which
// `init()` allocates (every stepping method calls it). World is !Sync, and all
// handles borrowing it are !Send (they hold &World), so no two threads can
// touch the same world at once.
unsafe impl Send for World {}

impl Default for World {
    fn default() -> Self {
        World::new()
    }
}

impl World {
    /// A new, empty world with ODE's defaults (gravity zero, ERP 0.2, CFM 1e-10).
    pub fn new() -> World {
        init();
        // SAFETY: ODE is initialised; dWorldCreate returns a fresh world that
        // this value owns until Drop.
        let id = unsafe { ode_sys::dWorldCreate() };
        assert!(!id.is_null(), "dWorldCreate returned null");
        // SAFETY: ODE is initialised; the implementation is owned by this
        // World and freed in Drop after the world that uses it.
        let threading = unsafe { ode_sys::dThreadingAllocateSelfThreadedImplementation() };
        assert!(
            !threading.is_null(),
            "dThreadingAllocateSelfThreadedImplementation returned null"
        );
        // SAFETY: both objects are live; the functions table belongs to the
        // implementation and lives as long as it does.
        unsafe {
            let functions = ode_sys::dThreadingImplementationGetFunctions(threading);
            ode_sys::dWorldSetStepThreadingImplementation(id, functions, threading);
        }
        World {
            id,
            threading,
            bodies: RefCell::new(Vec::new()),
            _not_sync: PhantomData,
        }
    }

    /// Sets the gravity vector (m/s^2, world frame).
    pub fn set_gravity(&self, g: Vec3) -> Result<(), OdeError> {
        check_finite3("gravity", g)?;
        // SAFETY: `self.id` is a live world owned by self.
        unsafe { ode_sys::dWorldSetGravity(self.id, g[0], g[1], g[2]) };
        Ok(())
    }

    /// The gravity vector (m/s^2, world frame).
    pub fn gravity(&self) -> Vec3 {
        let mut g = [0.0; 4];
        // SAFETY: live world; dWorldGetGravity writes a dVector3 (4 reals).
        unsafe { ode_sys::dWorldGetGravity(self.id, g.as_mut_ptr()) };
        [g[0], g[1], g[2]]
    }

    /// Sets the global error reduction parameter, in [0, 1].
    pub fn set_erp(&self, erp: f64) -> Result<(), OdeError> {
        check_finite("ERP", erp)?;
        if !(0.0..=1.0).contains(&erp) {
            return Err(OdeError::OutOfRange {
                what: "ERP",
                value: erp,
                allowed: "0 ..= 1",
            });
        }
        // SAFETY: live world.
        unsafe { ode_sys::dWorldSetERP(self.id, erp) };
        Ok(())
    }

    /// The global error reduction parameter.
    pub fn erp(&self) -> f64 {
        // SAFETY: live world.
        unsafe { ode_sys::dWorldGetERP(self.id) }
    }

    /// Sets the global constraint force mixing, finite and >= 0 (0 makes the
    /// constraints hard, as MatODE does).
    pub fn set_cfm(&self, cfm: f64) -> Result<(), OdeError> {
        check_finite("CFM", cfm)?;
        if cfm < 0.0 {
            return Err(OdeError::OutOfRange {
                what: "CFM",
                value: cfm,
                allowed: ">= 0",
            });
        }
        // SAFETY: live world.
        unsafe { ode_sys::dWorldSetCFM(self.id, cfm) };
        Ok(())
    }

    /// The global constraint force mixing.
    pub fn cfm(&self) -> f64 {
        // SAFETY: live world.
        unsafe { ode_sys::dWorldGetCFM(self.id) }
    }

    /// Sets the number of iterations of [`World::quick_step`] (ODE's default is 20).
    pub fn set_quick_step_iterations(&self, iterations: u16) -> Result<(), OdeError> {
        if iterations == 0 {
            return Err(OdeError::OutOfRange {
                what: "quick-step iterations",
                value: 0.0,
                allowed: "1 ..= 65535",
            });
        }
        // SAFETY: live world.
        unsafe { ode_sys::dWorldSetQuickStepNumIterations(self.id, iterations.into()) };
        Ok(())
    }

    /// Creates a body at the origin, at rest, with ODE's default mass (a unit
    /// sphere of density 1); set its [`crate::ode::Mass`] before stepping.
    pub fn create_body(&self) -> Body<'_> {
        // SAFETY: live world; the body is owned by the world and freed with it.
        let id = unsafe { ode_sys::dBodyCreate(self.id) };
        assert!(!id.is_null(), "dBodyCreate returned null");
        self.bodies.borrow_mut().push(id);
        Body::from_raw(id)
    }

    /// Creates a hinge joint attached to `child` (ODE's body 1) and `parent`
    /// (body 2), or to `child` and the static environment when `parent` is
    /// `None`. The hinge angle is measured as child relative to parent about
    /// the axis, and zero in the configuration the bodies have when the anchor
    /// and axis are set.
    pub fn create_hinge<'w>(
        &'w self,
        child: Body<'w>,
        parent: Option<Body<'w>>,
    ) -> Result<Hinge<'w>, OdeError> {
        if child.world_id() != self.id {
            return Err(OdeError::ForeignWorld { what: "child body" });
        }
        if let Some(p) = parent {
            if p.world_id() != self.id {
                return Err(OdeError::ForeignWorld {
                    what: "parent body",
                });
            }
            if p.id() == child.id() {
                return Err(OdeError::SelfAttachment);
            }
        }
        // SAFETY: live world; a null group puts the joint in the world's list.
        let id = unsafe { ode_sys::dJointCreateHinge(self.id, std::ptr::null_mut()) };
        assert!(!id.is_null(), "dJointCreateHinge returned null");
        let parent_id = parent.map_or(std::ptr::null_mut(), |p| p.id());
        // SAFETY: the joint and both bodies are live in this world (checked
        // above) and distinct, which is all dJointAttach asserts.
        unsafe { ode_sys::dJointAttach(id, child.id(), parent_id) };
        Ok(Hinge::from_raw(id))
    }

    /// Checks the step size and the state of every body before a step.
    fn check_step(&self, dt: f64) -> Result<(), OdeError> {
        check_finite("step size", dt)?;
        if !(MIN_STEP..=MAX_STEP).contains(&dt) {
            return Err(OdeError::OutOfRange {
                what: "step size (s)",
                value: dt,
                allowed: "1e-9 <= dt <= 10",
            });
        }
        for (i, body) in self.bodies.borrow().iter().enumerate() {
            let b = Body::from_raw(*body);
            let checks = [
                ("body position (m)", b.position(), MAX_POSITION),
                ("body linear velocity (m/s)", b.linear_velocity(), MAX_SPEED),
                (
                    "body angular velocity (rad/s)",
                    b.angular_velocity(),
                    MAX_SPEED,
                ),
            ];
            for (what, v, limit) in checks {
                let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if norm.is_nan() || norm > limit {
                    return Err(OdeError::StateOutOfRange {
                        body: i,
                        what,
                        value: norm,
                        limit,
                    });
                }
            }
        }
        Ok(())
    }

    /// Advances the world by `dt` seconds with the direct ("big matrix")
    /// solver, `dWorldStep`. Torques and forces added before the call are
    /// applied and then cleared by ODE.
    pub fn step(&self, dt: f64) -> Result<(), OdeError> {
        self.check_step(dt)?;
        init();
        // SAFETY: live world, dt in range and every body's state bounded
        // (checked), thread data allocated.
        let ok = unsafe { ode_sys::dWorldStep(self.id, dt) };
        if ok == 0 {
            return Err(OdeError::Ode { call: "dWorldStep" });
        }
        Ok(())
    }

    /// Advances the world by `dt` seconds with the iterative solver,
    /// `dWorldQuickStep`.
    pub fn quick_step(&self, dt: f64) -> Result<(), OdeError> {
        self.check_step(dt)?;
        init();
        // The quick stepper draws from ODE's global random generator.
        let _random = super::init::lock_random();
        // SAFETY: as in `step`; the generator is locked.
        let ok = unsafe { ode_sys::dWorldQuickStep(self.id, dt) };
        if ok == 0 {
            return Err(OdeError::Ode {
                call: "dWorldQuickStep",
            });
        }
        Ok(())
    }
}

impl Drop for World {
    fn drop(&mut self) {
        // SAFETY: `self.id` is live and owned; no handle borrows the world any
        // more (their lifetimes end before Drop), and dWorldDestroy frees the
        // bodies and joints with it exactly once.
        unsafe { ode_sys::dWorldDestroy(self.id) };
        // SAFETY: the only world using this implementation is destroyed, and
        // no thread serves a self-threaded implementation.
        unsafe { ode_sys::dThreadingFreeImplementation(self.threading) };
    }
}
