use thiserror::Error;

/// A value rejected before it could reach ODE.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OdeError {
    /// A quantity was NaN or infinite.
    #[error("{what} must be finite")]
    NotFinite {
        /// The quantity.
        what: &'static str,
    },
    /// A scalar was outside its allowed range.
    #[error("{what} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// The quantity, with its unit.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The inertia tensor was not symmetric positive definite (with margin).
    #[error("inertia tensor is not positive definite: {detail}")]
    InertiaNotPositiveDefinite {
        /// Which check failed, with the numbers.
        detail: String,
    },
    /// A direction vector had (near) zero length.
    #[error("{what} must have non-zero length")]
    ZeroVector {
        /// The vector.
        what: &'static str,
    },
    /// A joint was asked to attach a body to itself.
    #[error("a joint cannot attach a body to itself")]
    SelfAttachment,
    /// A hinge would close a loop of joints: a second hinge between the same
    /// two bodies (or a body and the environment), or a chain of hinges back to
    /// a body or the environment that the child already reaches.
    #[error(
        "a hinge between these bodies would close a kinematic loop; \
         the wrapper supports trees of hinges only"
    )]
    ClosedLoop,
    /// The hinged bodies' mobilities spread too far for ODE's solver to
    /// resolve their constraints in double precision (see
    /// [`crate::MAX_MOBILITY_RATIO`]).
    #[error(
        "the {what} mobilities of the hinged bodies spread over {value:e} (body {most} \
         most mobile, body {least} least), more than {limit:e}: ODE cannot solve their \
         constraints in double precision (a body too light or too small in inertia for \
         its distance to a hinge anchor, or beside a far heavier one)"
    )]
    IllConditioned {
        /// "translational" or "rotational".
        what: &'static str,
        /// The spread.
        value: f64,
        /// Its limit, [`crate::MAX_MOBILITY_RATIO`].
        limit: f64,
        /// The world's index of the most mobile body.
        most: usize,
        /// The world's index of the least mobile body.
        least: usize,
    },
    /// A handle from one world was used with another world.
    #[error("{what} belongs to a different world")]
    ForeignWorld {
        /// The handle.
        what: &'static str,
    },
    /// A body's state left the range in which ODE can step it safely: the
    /// simulation has diverged.
    #[error("body {body}: {what} = {value:e} exceeds {limit:e}; the simulation has diverged")]
    StateOutOfRange {
        /// The world's index of the body.
        body: usize,
        /// The quantity, with its unit.
        what: &'static str,
        /// Its magnitude.
        value: f64,
        /// The largest magnitude stepped.
        limit: f64,
    },
    /// The libode loaded at run time is not the double-precision build that
    /// the bindings were generated for (see [`crate::check_precision`]).
    #[error(
        "the libode loaded at run time is not the double-precision build this program was \
         compiled for (its configuration: {configuration:?}); install Debian's libode-dev \
         (double precision) or put that library first on the loader's path"
    )]
    WrongPrecision {
        /// The loaded library's configuration string (its first 200
        /// characters).
        configuration: String,
    },
    /// ODE itself reported failure (for example, out of memory in a step).
    #[error("ODE call {call} failed")]
    Ode {
        /// The ODE function.
        call: &'static str,
    },
}
