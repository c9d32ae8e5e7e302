//! ODE's process-wide initialisation, its per-thread data, and the routing of
//! its error handlers into the `log` facade.

use std::cell::Cell;
use std::ffi::{c_char, c_int, CStr};
use std::sync::{Mutex, MutexGuard, Once};

static INIT: Once = Once::new();

extern "C" {
    /// Installs the C trampolines of `csrc/handlers.c` as ODE's error, debug
    /// and message handlers.
    fn reach_install_ode_handlers();
}

/// Receives ODE's formatted messages from `csrc/handlers.c`.
///
/// ODE cannot recover from an error or a debug (internal) message: it calls
/// `exit` or `abort` as soon as the handler returns. The wrapper checks every
/// value first so that this never happens; when it does, the log is the
/// record of why.
#[no_mangle]
extern "C" fn reach_ode_log(kind: c_int, errnum: c_int, text: *const c_char) {
    let text = if text.is_null() {
        std::borrow::Cow::Borrowed("(null)")
    } else {
        // SAFETY: the trampoline passes a NUL-terminated buffer that lives for
        // the duration of this call.
        unsafe { CStr::from_ptr(text) }.to_string_lossy()
    };
    match kind {
        0 => {
            log::error!("ODE error {errnum}: {text}");
            eprintln!("ODE error {errnum}: {text} (ODE exits the process now)");
        }
        1 => {
            log::error!("ODE internal error {errnum}: {text}");
            eprintln!("ODE internal error {errnum}: {text} (ODE aborts the process now)");
        }
        _ => log::warn!("ODE message {errnum}: {text}"),
    }
}

/// Initialises ODE once per process (`dInitODE2`) and routes its handlers into
/// Rust. ODE is never closed: `dCloseODE` followed by another `dInitODE2` is not
/// supported, and the process ends soon enough.
///
/// Every constructor of the wrapper calls this; calling it directly is only
/// needed before using [`crate::ode::reference`] or `ode-sys` by hand.
pub fn init() {
    INIT.call_once(|| {
        // SAFETY: Once guarantees dInitODE2 runs exactly once per process, and
        // before any other ODE call made through this wrapper.
        let ok = unsafe { ode_sys::dInitODE2(0) };
        assert!(ok != 0, "dInitODE2 failed");
        // SAFETY: ODE is initialised; the handlers are plain C functions that
        // stay valid for the life of the process.
        unsafe { reach_install_ode_handlers() };
    });
    ensure_thread_data();
}

thread_local! {
    static THREAD_DATA: Cell<bool> = const { Cell::new(false) };
}

/// Allocates ODE's per-thread data for the calling thread, once per thread.
fn ensure_thread_data() {
    THREAD_DATA.with(|done| {
        if !done.get() {
            // SAFETY: ODE is initialised (INIT ran before this in `init`), and
            // allocating all data for the current thread is what ODE's
            // documentation asks of each thread that calls into it.
            let ok = unsafe {
                ode_sys::dAllocateODEDataForThread(
                    ode_sys::dAllocateODEDataFlags_dAllocateMaskAll as u32,
                )
            };
            assert!(ok != 0, "dAllocateODEDataForThread failed");
            done.set(true);
        }
    });
}

/// ODE's configuration string (`dGetConfiguration`), for instance
/// `"ODE ODE_double_precision ..."`.
pub fn configuration() -> String {
    init();
    // SAFETY: ODE is initialised; the returned pointer is a static C string.
    unsafe { CStr::from_ptr(ode_sys::dGetConfiguration()) }
        .to_string_lossy()
        .into_owned()
}

/// Whether ODE was built with the named configuration token (`dCheckConfiguration`).
pub fn has_configuration(token: &str) -> bool {
    init();
    let Ok(token) = std::ffi::CString::new(token) else {
        return false;
    };
    // SAFETY: ODE is initialised and `token` is a valid NUL-terminated string.
    unsafe { ode_sys::dCheckConfiguration(token.as_ptr()) == 1 }
}

/// Sends `text` through ODE's message handler (`dMessage`), as ODE does for
/// its warnings; it arrives in the `log` facade at level `warn` as
/// `ODE message {errnum}: {text}`. Useful to check the routing.
pub fn send_message(errnum: i32, text: &str) {
    init();
    let text = std::ffi::CString::new(text.replace('\0', " ")).expect("NULs were replaced");
    // SAFETY: ODE is initialised; "%s" with one valid C string argument is a
    // well-formed call of the variadic dMessage.
    unsafe { ode_sys::dMessage(errnum, c"%s".as_ptr(), text.as_ptr()) };
}

/// Serialises every use of ODE's process-global random generator (`dRand`,
/// which `dWorldQuickStep` draws from and which is not thread-safe), so that
/// no two threads touch it at once.
pub(crate) static RANDOM: Mutex<()> = Mutex::new(());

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
pub fn set_random_seed(seed: u64) {
    init();
    let _random = lock_random();
    // The C type is unsigned long (64 bits on the platforms Debian's libode
    // targets that this crate supports); truncation elsewhere is harmless.
    // SAFETY: ODE is initialised; dRandSetSeed only stores the value.
    unsafe { ode_sys::dRandSetSeed(seed as _) };
}
