//! ODE's process-wide initialisation, the run-time check of the loaded
//! library's precision, its per-thread data, and the routing of its error
//! handlers into the `log` facade.

use std::cell::Cell;
use std::ffi::{c_char, c_int, CStr};
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, MutexGuard, OnceLock};

use crate::OdeError;

extern "C" {
    /// Installs the C trampolines of `csrc/handlers.c` as ODE's error, debug
    /// and message handlers.
    fn reach_install_ode_handlers();
}

/// The configuration token of a double-precision libode (`dGetConfiguration`).
pub const DOUBLE_PRECISION_TOKEN: &str = "ODE_double_precision";

/// Checks that a libode configuration string (as `dGetConfiguration` returns
/// it) names the double-precision build. The bindings were generated for
/// `dReal = double`; a single-precision library loaded at run time (another
/// `libode.so` first on the loader's path, say) would read every `f64` this
/// crate passes as two floats.
///
/// # Errors
///
/// [`OdeError::WrongPrecision`] when the token [`DOUBLE_PRECISION_TOKEN`] is
/// not among the configuration's words.
pub fn check_precision(configuration: &str) -> Result<(), OdeError> {
    if configuration
        .split_whitespace()
        .any(|w| w == DOUBLE_PRECISION_TOKEN)
    {
        Ok(())
    } else {
        Err(OdeError::WrongPrecision {
            configuration: configuration.chars().take(200).collect(),
        })
    }
}

/// The outcome of the one-time initialisation, shared by every caller.
static INIT: OnceLock<Result<(), OdeError>> = OnceLock::new();

/// Receives ODE's formatted messages from `csrc/handlers.c`.
///
/// ODE cannot recover from an error or a debug (internal) message: it calls
/// `exit` or `abort` as soon as the handler returns. The wrapper checks every
/// value first so that this never happens; when it does, the log is the
/// record of why.
///
/// This function never unwinds into C (which would abort the process
/// instead of letting ODE report): a logger that panics is caught, and the
/// direct writes to stderr ignore their errors instead of panicking as
/// `eprintln!` would.
#[no_mangle]
extern "C" fn reach_ode_log(kind: c_int, errnum: c_int, text: *const c_char) {
    let text = if text.is_null() {
        std::borrow::Cow::Borrowed("(null)")
    } else {
        // SAFETY: the trampoline passes a NUL-terminated buffer that lives for
        // the duration of this call.
        unsafe { CStr::from_ptr(text) }.to_string_lossy()
    };
    let logged = catch_unwind(AssertUnwindSafe(|| forward_to_log(kind, errnum, &text)));
    let mut err = std::io::stderr().lock();
    if logged.is_err() {
        let _ = writeln!(
            err,
            "ODE message {errnum} could not be logged (the logger panicked): {text}"
        );
    }
    match kind {
        0 => {
            let _ = writeln!(
                err,
                "ODE error {errnum}: {text} (ODE exits the process now)"
            );
        }
        1 => {
            let _ = writeln!(
                err,
                "ODE internal error {errnum}: {text} (ODE aborts the process now)"
            );
        }
        _ => {}
    }
}

/// The `log` side of [`reach_ode_log`], which may run a logger that panics.
fn forward_to_log(kind: c_int, errnum: c_int, text: &str) {
    match kind {
        0 => log::error!("ODE error {errnum}: {text}"),
        1 => log::error!("ODE internal error {errnum}: {text}"),
        _ => log::warn!("ODE message {errnum}: {text}"),
    }
}

/// Initialises ODE once per process (`dInitODE2`), checks that the library
/// loaded at run time is the double-precision build
/// ([`check_precision`]), routes its handlers into Rust, and allocates ODE's
/// data for the calling thread. ODE is never closed: `dCloseODE` followed by
/// another `dInitODE2` is not supported, and the process ends soon enough.
///
/// Every constructor and stepping method of the wrapper calls this; calling
/// it directly is only needed before using `ode-sys` by hand.
///
/// # Errors
///
/// [`OdeError::WrongPrecision`] for a single-precision library (every later
/// call fails the same way: nothing else reaches that library), and
/// [`OdeError::Ode`] when ODE's initialisation or its per-thread allocation
/// fails.
pub fn init() -> Result<(), OdeError> {
    let first = INIT.get_or_init(|| {
        // SAFETY: OnceLock runs this exactly once per process, before any
        // other ODE call made through this wrapper.
        let ok = unsafe { ode_sys::dInitODE2(0) };
        if ok == 0 {
            return Err(OdeError::Ode { call: "dInitODE2" });
        }
        // SAFETY: ODE is initialised; the returned pointer is a static C string.
        let conf = unsafe { CStr::from_ptr(ode_sys::dGetConfiguration()) }.to_string_lossy();
        check_precision(&conf)?;
        // SAFETY: ODE is initialised; the handlers are plain C functions that
        // stay valid for the life of the process.
        unsafe { reach_install_ode_handlers() };
        Ok(())
    });
    first.clone()?;
    ensure_thread_data()
}

thread_local! {
    static THREAD_DATA: Cell<bool> = const { Cell::new(false) };
}

/// Allocates ODE's per-thread data for the calling thread, once per thread.
fn ensure_thread_data() -> Result<(), OdeError> {
    THREAD_DATA.with(|done| {
        if !done.get() {
            // SAFETY: ODE is initialised (`init` checked it before calling
            // this), and allocating all data for the current thread is what
            // ODE's documentation asks of each thread that calls into it.
            let ok = unsafe {
                ode_sys::dAllocateODEDataForThread(
                    ode_sys::dAllocateODEDataFlags_dAllocateMaskAll as u32,
                )
            };
            if ok == 0 {
                return Err(OdeError::Ode {
                    call: "dAllocateODEDataForThread",
                });
            }
            done.set(true);
        }
        Ok(())
    })
}

/// ODE's configuration string (`dGetConfiguration`), for instance
/// `"ODE ODE_double_precision ..."`.
///
/// # Errors
///
/// As [`init`].
pub fn configuration() -> Result<String, OdeError> {
    init()?;
    // SAFETY: ODE is initialised; the returned pointer is a static C string.
    Ok(unsafe { CStr::from_ptr(ode_sys::dGetConfiguration()) }
        .to_string_lossy()
        .into_owned())
}

/// Whether ODE was built with the named configuration token
/// (`dCheckConfiguration`); false for a token with a NUL byte.
///
/// # Errors
///
/// As [`init`].
pub fn has_configuration(token: &str) -> Result<bool, OdeError> {
    init()?;
    let Ok(token) = std::ffi::CString::new(token) else {
        return Ok(false);
    };
    // SAFETY: ODE is initialised and `token` is a valid NUL-terminated string.
    Ok(unsafe { ode_sys::dCheckConfiguration(token.as_ptr()) == 1 })
}

/// Sends `text` through ODE's message handler (`dMessage`), as ODE does for
/// its warnings; it arrives in the `log` facade at level `warn` as
/// `ODE message {errnum}: {text}`. Useful to check the routing.
///
/// # Errors
///
/// As [`init`].
pub fn send_message(errnum: i32, text: &str) -> Result<(), OdeError> {
    init()?;
    let text = std::ffi::CString::new(text.replace('\0', " ")).expect("NULs were replaced");
    // SAFETY: ODE is initialised; "%s" with one valid C string argument is a
    // well-formed call of the variadic dMessage.
    unsafe { ode_sys::dMessage(errnum, c"%s".as_ptr(), text.as_ptr()) };
    Ok(())
}

/// Serialises every use of ODE's process-global random generator (`dRand`,
/// which `dWorldQuickStep` draws from and which is not thread-safe), so that
/// no two threads touch it at once.
static RANDOM: Mutex<()> = Mutex::new(());

/// Held for a whole quick-step run (see [`quick_step_run`]).
static QUICK_RUN: Mutex<()> = Mutex::new(());

pub(crate) fn lock_random() -> MutexGuard<'static, ()> {
    RANDOM.lock().unwrap_or_else(|e| e.into_inner())
}

/// Makes runs that use the quick stepper take turns, process-wide: hold the
/// guard for the whole run, and set the seed at its start. Each run then draws
/// ODE's random numbers alone, in the same order, so its result does not
/// depend on how many other runs go on in other threads. (`dWorldStep`, the
/// default, uses no random numbers and needs none of this.) Do not take it
/// twice in one thread.
pub fn quick_step_run() -> MutexGuard<'static, ()> {
    QUICK_RUN.lock().unwrap_or_else(|e| e.into_inner())
}

/// Sets ODE's process-global random seed (`dRandSetSeed`).
///
/// `dWorldQuickStep` reorders constraints at random from this generator, so a
/// quick-step run is reproducible only from a known seed, and runs that step
/// with the quick stepper in several threads at once would interleave their
/// draws (see [`quick_step_run`]). `dWorldStep`, the default, uses no random
/// numbers.
///
/// # Errors
///
/// As [`init`].
pub fn set_random_seed(seed: u64) -> Result<(), OdeError> {
    init()?;
    let _random = lock_random();
    // The C type is unsigned long (64 bits on the platforms Debian's libode
    // targets that this crate supports); truncation elsewhere is harmless.
    // SAFETY: ODE is initialised; dRandSetSeed only stores the value.
    unsafe { ode_sys::dRandSetSeed(seed as _) };
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_precision_check_reads_the_configuration_words() {
        assert!(check_precision("ODE ODE_double_precision ODE_EXT_no_debug").is_ok());
        let e = check_precision("ODE ODE_single_precision ODE_EXT_trimesh").unwrap_err();
        let text = e.to_string();
        assert!(text.contains("double-precision") && text.contains("ODE_single_precision"));
        // A token inside another word does not count.
        assert!(check_precision("ODE_double_precisionX").is_err());
        assert!(check_precision("").is_err());
    }

    #[test]
    fn the_loaded_library_passes_the_precision_check() {
        init().unwrap();
        assert!(has_configuration(DOUBLE_PRECISION_TOKEN).unwrap());
        check_precision(&configuration().unwrap()).unwrap();
    }
}
