use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

use super::{check_finite, check_finite3, init, Body, Hinge, OdeError, Vec3};

/// Largest step size (s) the wrapper passes to ODE.
pub const MAX_STEP: f64 = 10.0;
/// Smallest step size (s) the wrapper passes to ODE. A step enters ODE's
/// constraint right-hand side as 1/dt (ERP * error / dt, v / dt): for a
/// subnormal dt, 1/dt is infinite, 0 * inf = NaN reaches the velocities, and
/// ODE aborts in `dNormalize4` (seen with dt = 5e-324, found by
/// `tests/no_abort.rs`). From 1e-9 s up, with the bounded state below, those
/// terms stay below 1e19.
pub const MIN_STEP: f64 = 1e-9;
/// Largest spread of the mobilities of the bodies that hinges connect, over
/// all of them: translational, `max(1/m + r^2/I_min) / min(1/m)`, and
/// rotational, `max(1/I_min) / min(1/trace I)`, where `m` is a body's mass,
/// `I_min` its smallest principal moment and `r` the distance from its centre
/// of mass to the anchor of a hinge on it.
///
/// `dWorldStep` factorises the constraint matrix `J M^-1 J^T`; eliminating a
/// row subtracts mobilities of one body from those of the rows it shares, to
/// leave the mobility of the next. When one is below `epsilon = 2.2e-16` of
/// the other the result rounds to zero, the factorisation divides by it, NaN
/// reaches the velocities, and ODE aborts in `dNormalize4`. Found by
/// `tests/no_abort.rs` and seen with ODE 0.16.2: one segment of 1e6 kg, 1e-9
/// kg m^2 and 100 m on a hinge to the environment (`m r^2 / I_min` between
/// 2.5e15, fine, and 7.5e15, abort); a body of 1e-12 kg m^2 hinged to one of
/// 4e4 kg m^2 (rotational spread 4e16); a body of 1e-12 kg m^2 whose hinge to
/// a 4 kg body is anchored 10 m away (translational spread 4e17). The limit
/// keeps more than six orders of magnitude from there; the paper's arm spreads
/// 7 (translational) and 42 (rotational).
pub const MAX_MOBILITY_RATIO: f64 = 1e9;
/// Largest global constraint force mixing. ODE adds CFM / dt to the diagonal
/// of the constraint matrix: with CFM near `f64::MAX` that is infinite, the
/// factorisation computes inf - inf, and a step aborted in `dNormalize4`
/// (found by `tests/no_abort.rs`). With CFM <= 1e6 and dt >= [`MIN_STEP`] the
/// term stays below 1e15.
pub const MAX_CFM: f64 = 1e6;
/// Largest magnitude of the gravity vector (m/s^2): with the largest mass,
/// gravity's force stays below 1e15 N, far from overflow in ODE's arithmetic.
pub const MAX_GRAVITY: f64 = 1e6;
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
    /// Whether the mobility spread must be checked before the next step.
    conditioning_unchecked: Cell<bool>,
    /// Every body of the world, for the state check before each step.
    bodies: RefCell<Vec<ode_sys::dBodyID>>,
    /// Every hinge of the world, for the conditioning check before each step.
    hinges: RefCell<Vec<ode_sys::dJointID>>,
    /// Union-find forest over the environment (node 0) and the bodies (node
    /// i + 1 for `bodies[i]`): two nodes share a root when hinges connect
    /// them, so that a hinge that would close a loop is refused.
    links: RefCell<Vec<usize>>,
    // Makes World !Sync (Cell is !Sync) without affecting Send.
    _not_sync: PhantomData<Cell<()>>,
}

// SAFETY: a dWorld is a heap object with no affinity to the thread that made
// it; ODE only needs per-thread data in whichever thread calls into it, which
// `init()` allocates (every stepping method calls it). World is !Sync, and all
// handles borrowing it are !Send (they hold &World), so no two threads can
// touch the same world at once.
unsafe impl Send for World {}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("id", &self.id)
            .field("bodies", &self.bodies.borrow().len())
            .finish()
    }
}

impl World {
    /// A new, empty world with ODE's defaults (gravity zero, ERP 0.2, CFM 1e-10).
    ///
    /// # Errors
    ///
    /// As [`crate::init`]: the first world of a process initialises ODE and
    /// checks the library's precision.
    ///
    /// # Panics
    ///
    /// If ODE returns a null world or threading implementation (it only does
    /// when out of memory).
    pub fn new() -> Result<World, OdeError> {
        init()?;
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
        Ok(World {
            id,
            threading,
            conditioning_unchecked: Cell::new(true),
            bodies: RefCell::new(Vec::new()),
            hinges: RefCell::new(Vec::new()),
            links: RefCell::new(vec![0]),
            _not_sync: PhantomData,
        })
    }

    /// Sets the gravity vector (m/s^2, world frame, magnitude at most
    /// [`MAX_GRAVITY`]).
    pub fn set_gravity(&self, g: Vec3) -> Result<(), OdeError> {
        check_finite3("gravity", g)?;
        let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if norm > MAX_GRAVITY {
            return Err(OdeError::OutOfRange {
                what: "gravity magnitude (m/s^2)",
                value: norm,
                allowed: "<= 1e6",
            });
        }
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

    /// Sets the global constraint force mixing, in 0 ..= [`MAX_CFM`] (0 makes
    /// the constraints hard, as MatODE does).
    pub fn set_cfm(&self, cfm: f64) -> Result<(), OdeError> {
        check_finite("CFM", cfm)?;
        if !(0.0..=MAX_CFM).contains(&cfm) {
            return Err(OdeError::OutOfRange {
                what: "CFM",
                value: cfm,
                allowed: "0 ..= 1e6",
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
    /// sphere of density 1); set its [`crate::Mass`] before stepping.
    pub fn create_body(&self) -> Body<'_> {
        // SAFETY: live world; the body is owned by the world and freed with it.
        let id = unsafe { ode_sys::dBodyCreate(self.id) };
        assert!(!id.is_null(), "dBodyCreate returned null");
        self.bodies.borrow_mut().push(id);
        let mut links = self.links.borrow_mut();
        let node = links.len();
        links.push(node);
        Body::from_raw(id, self)
    }

    /// Creates a hinge joint attached to `child` (ODE's body 1) and `parent`
    /// (body 2), or to `child` and the static environment when `parent` is
    /// `None`. The hinge angle is measured as child relative to parent about
    /// the axis, and zero in the configuration the bodies have when the anchor
    /// and axis are set.
    ///
    /// The hinges must form a tree (the environment counting as one node): a
    /// hinge that would close a loop is refused with [`OdeError::ClosedLoop`].
    /// A loop of hinges over-constrains the bodies in 3-D (two hinges on one
    /// body, say, remove 10 degrees of freedom of 6); with CFM 0, the default
    /// of MatODE and of this project, `dWorldStep`'s constraint matrix is then
    /// singular, its factorisation divides by zero, and ODE aborts in
    /// `dNormalize4` (found by `tests/no_abort.rs`).
    ///
    /// # Errors
    ///
    /// [`OdeError::ForeignWorld`] for a body of another world,
    /// [`OdeError::SelfAttachment`] for a child that is its own parent, and
    /// [`OdeError::ClosedLoop`].
    ///
    /// # Panics
    ///
    /// If ODE returns a null joint (only when out of memory).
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
        self.link(child, parent)?;
        // SAFETY: live world; a null group puts the joint in the world's list.
        let id = unsafe { ode_sys::dJointCreateHinge(self.id, std::ptr::null_mut()) };
        assert!(!id.is_null(), "dJointCreateHinge returned null");
        let parent_id = parent.map_or(std::ptr::null_mut(), |p| p.id());
        // SAFETY: the joint and both bodies are live in this world (checked
        // above) and distinct, which is all dJointAttach asserts.
        unsafe { ode_sys::dJointAttach(id, child.id(), parent_id) };
        self.hinges.borrow_mut().push(id);
        self.conditioning_changed();
        Ok(Hinge::from_raw(id, self))
    }

    /// Joins the union-find nodes of `child` and `parent` (the environment
    /// when `None`), or fails if they are already connected.
    fn link(&self, child: Body<'_>, parent: Option<Body<'_>>) -> Result<(), OdeError> {
        let node = |b: Body<'_>| {
            let bodies = self.bodies.borrow();
            let i = bodies.iter().position(|&id| id == b.id());
            // Every body of this world is in `bodies` (create_body is the only
            // way to make one, and the world check above passed).
            i.expect("a body of this world") + 1
        };
        let (a, b) = (node(child), parent.map_or(0, node));
        let mut links = self.links.borrow_mut();
        let root = |links: &mut Vec<usize>, mut x: usize| {
            while links[x] != x {
                links[x] = links[links[x]];
                x = links[x];
            }
            x
        };
        let (ra, rb) = (root(&mut links, a), root(&mut links, b));
        if ra == rb {
            return Err(OdeError::ClosedLoop);
        }
        links[ra] = rb;
        Ok(())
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
            let b = Body::from_raw(*body, self);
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
        if self.conditioning_unchecked.get() {
            self.check_conditioning()?;
            self.conditioning_unchecked.set(false);
        }
        Ok(())
    }

    /// Records that a mass, an anchor or a hinge changed, so that the next
    /// step checks the mobility spread again.
    pub(crate) fn conditioning_changed(&self) {
        self.conditioning_unchecked.set(true);
    }

    /// Checks [`MAX_MOBILITY_RATIO`] over every body at every hinge. The
    /// anchor is fixed in each body's frame, so the spread only changes with a
    /// new mass, anchor or hinge: those mark it unchecked, and the next step
    /// checks it (which covers every order of the setters).
    fn check_conditioning(&self) -> Result<(), OdeError> {
        let bodies = self.bodies.borrow();
        let index = |id| bodies.iter().position(|&b| b == id).unwrap_or(usize::MAX);
        let mut sides = Vec::new();
        for &joint in self.hinges.borrow().iter() {
            let mut anchors = [[0.0; 4]; 2];
            // SAFETY: live hinge of this world; each call writes a dVector3.
            unsafe {
                ode_sys::dJointGetHingeAnchor(joint, anchors[0].as_mut_ptr());
                ode_sys::dJointGetHingeAnchor2(joint, anchors[1].as_mut_ptr());
            }
            for (side, anchor) in anchors.iter().enumerate() {
                // SAFETY: live hinge; index 0 or 1; null for the environment.
                let id = unsafe { ode_sys::dJointGetBody(joint, side as std::ffi::c_int) };
                if id.is_null() {
                    continue;
                }
                let body = Body::from_raw(id, self);
                let p = body.position();
                let r2 = (0..3).map(|k| (anchor[k] - p[k]).powi(2)).sum::<f64>();
                sides.push(HingedSide {
                    body: index(id),
                    mass: body.mass(),
                    lever_arm_squared: r2,
                });
            }
        }
        check_mobility_spread(&sides)
    }

    /// Advances the world by `dt` seconds with the direct ("big matrix")
    /// solver, `dWorldStep`. Torques and forces added before the call are
    /// applied and then cleared by ODE. A refused step (an `Err`) leaves them
    /// accumulated: a later successful step applies them too.
    pub fn step(&self, dt: f64) -> Result<(), OdeError> {
        self.check_step(dt)?;
        init()?;
        // SAFETY: live world; thread data allocated. ODE aborts the process
        // when a step's arithmetic overflows into a NaN orientation, so every
        // input of the step is bounded: dt in [MIN_STEP, MAX_STEP] and every
        // body's position and velocities (checked here), masses, inertias,
        // gravity, CFM, anchors, axes and torques (checked by their setters),
        // the spread of the hinged bodies' mobilities (checked here), and the
        // hinges form a tree, so that the constraint matrix is not singular.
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
        init()?;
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

/// One body at one hinge, for [`check_mobility_spread`].
pub(crate) struct HingedSide {
    /// The body's index in its world, for the error message.
    pub body: usize,
    /// Its mass properties.
    pub mass: super::Mass,
    /// Squared distance (m^2) from its centre of mass to the hinge's anchor.
    pub lever_arm_squared: f64,
}

/// Checks [`MAX_MOBILITY_RATIO`] over every body at every hinge: the
/// translational spread `max(1/m + r^2/I_min) / min(1/m)` and the rotational
/// spread `max(1/I_min) / min(1/trace I)`. Shared by [`World`]'s step check
/// and the C reference's (`crate::reference`, with the `reference` feature), so that the two agree.
pub(crate) fn check_mobility_spread(sides: &[HingedSide]) -> Result<(), OdeError> {
    // The extremes, each with the body that has it.
    let mut t_max = (0.0_f64, 0); // max 1/m + r^2/I_min
    let mut m_max = (0.0_f64, 0); // max m, i.e. 1 / min(1/m)
    let mut w_max = (0.0_f64, 0); // max 1/I_min
    let mut tr_max = (0.0_f64, 0); // max trace, i.e. 1 / min(1/trace)
    let bump = |slot: &mut (f64, usize), value: f64, body: usize| {
        if value.is_nan() || value > slot.0 {
            *slot = (value, body);
        }
    };
    for side in sides {
        let inertia = side.mass.inertia();
        let i_min = super::mass::smallest_moment(inertia);
        let trace = inertia[0][0] + inertia[1][1] + inertia[2][2];
        let m = side.mass.mass();
        bump(
            &mut t_max,
            1.0 / m + side.lever_arm_squared / i_min,
            side.body,
        );
        bump(&mut m_max, m, side.body);
        bump(&mut w_max, 1.0 / i_min, side.body);
        bump(&mut tr_max, trace, side.body);
    }
    let spreads = [
        ("translational", t_max.0 * m_max.0, t_max.1, m_max.1),
        ("rotational", w_max.0 * tr_max.0, w_max.1, tr_max.1),
    ];
    for (what, value, most, least) in spreads {
        if value.is_nan() || value > MAX_MOBILITY_RATIO {
            return Err(OdeError::IllConditioned {
                what,
                value,
                limit: MAX_MOBILITY_RATIO,
                most,
                least,
            });
        }
    }
    Ok(())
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
