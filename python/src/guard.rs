//! What keeps a long call from harming the interpreter: the memory it
//! would hold checked before anything is allocated, by `reach`'s own
//! estimate and limit (`REACH_MEMORY_LIMIT`, else half the machine's
//! memory), raising `MemoryError`; and Ctrl-C heard while a simulation
//! runs with the GIL released, raising `KeyboardInterrupt` within a
//! fraction of a second instead of at the run's end: in a run's own
//! observer ([`Interruptible`]), or, for a computation of many stages (the
//! replication), by running it on a thread of its own that a flag stops
//! ([`stoppable`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use tacit_reach::sim::driver::{Observer, ObserverError, Sample};
use tacit_reach::study::memory::{self, Refusal};
use tacit_reach::Config;

/// Raises `MemoryError` (or `ValueError` for an unreadable
/// `REACH_MEMORY_LIMIT`) when `estimate(sim.duration)` bytes of `config`'s
/// runs, `what` they hold, exceed the limit, naming `sim.duration` and the
/// largest duration that fits, as `reach` does.
pub fn check_memory(
    config: &Config,
    what: &str,
    estimate: impl Fn(&Config) -> u64,
) -> PyResult<()> {
    memory::check_need(
        "sim.duration",
        config.sim.duration,
        "s",
        format!("{what}, {}", memory::per_series(config)),
        |d| estimate(&memory::with_duration(config, d)),
    )
    .map_err(|e| match e {
        Refusal::Limit(m) => PyValueError::new_err(m),
        Refusal::Exceeded(e) => PyMemoryError::new_err(e.to_string()),
    })
}

/// Samples between two looks at the clock: a clock read (tens of
/// nanoseconds) every 16 samples costs well under 1 % of their steps.
const CLOCK_EVERY: usize = 16;

/// The least time between two runs of the signal handlers: a tenth of a
/// second, so that taking the GIL (which another busy Python thread may
/// hold for its switch interval, 5 ms by default) costs a run at most a
/// few per cent, and Ctrl-C is heard within a fraction of a second at any
/// `sim.substeps`.
const POLL_EVERY: Duration = Duration::from_millis(100);

/// Why an observer stopped a run: the interpreter has a signal to handle.
#[derive(Debug)]
struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted by a signal")
    }
}

impl std::error::Error for Interrupted {}

/// An observer that hands each sample to `inner` and, on the main thread
/// (where Python runs its signal handlers), runs the handlers every
/// [`POLL_EVERY`]; the first exception they raise (KeyboardInterrupt)
/// stops the run and is kept in `raised`. Off the main thread it only
/// hands samples on.
pub struct Interruptible<'a, O: Observer> {
    inner: &'a mut O,
    count: usize,
    /// When the handlers last ran; `None` off the main thread.
    polled: Option<Instant>,
    /// The exception a signal handler raised, which the caller raises.
    pub raised: Option<PyErr>,
}

/// Whether this is Python's main thread, where it runs signal handlers.
fn on_main_thread(py: Python<'_>) -> bool {
    py.import("threading")
        .and_then(|t| {
            let now = t.call_method0("current_thread")?;
            Ok(now.is(&t.call_method0("main_thread")?))
        })
        .unwrap_or(false)
}

/// How often a caller waiting for [`stoppable`]'s thread looks whether it
/// has finished.
const WAIT_STEP: Duration = Duration::from_millis(5);

/// Runs `work` on a thread of its own, the GIL released, and waits for it;
/// on Python's main thread the signal handlers run every [`POLL_EVERY`]
/// meanwhile, and the first exception they raise (KeyboardInterrupt) is
/// raised at once, the flag handed to `work` set so that it stops at its
/// next check (its result is then dropped on its thread). Off the main
/// thread it only waits.
///
/// # Errors
///
/// The handlers' exception, or `RuntimeError` if the thread could not be
/// started or panicked.
pub fn stoppable<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send + 'static,
) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let handle = std::thread::Builder::new()
        .name("tacit-reach".into())
        .spawn(move || work(&flag))
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
    let main = on_main_thread(py);
    loop {
        let finished = py.detach(|| {
            let since = Instant::now();
            while !handle.is_finished() && since.elapsed() < POLL_EVERY {
                std::thread::sleep(WAIT_STEP);
            }
            handle.is_finished()
        });
        if finished {
            return handle
                .join()
                .map_err(|_| PyRuntimeError::new_err("the computation's thread panicked"));
        }
        if main {
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                return Err(e);
            }
        }
    }
}

impl<'a, O: Observer> Interruptible<'a, O> {
    /// `inner`, interruptible when made on Python's main thread.
    pub fn new(py: Python<'_>, inner: &'a mut O) -> Interruptible<'a, O> {
        let main = on_main_thread(py);
        Interruptible {
            inner,
            count: 0,
            polled: main.then(Instant::now),
            raised: None,
        }
    }
}

impl<O: Observer> Observer for Interruptible<'_, O> {
    fn observe(&mut self, sample: &Sample<'_>) -> Result<(), ObserverError> {
        self.inner.observe(sample)?;
        self.count += 1;
        let Some(polled) = self.polled else {
            return Ok(());
        };
        if self.count % CLOCK_EVERY == 0 && polled.elapsed() >= POLL_EVERY {
            self.polled = Some(Instant::now());
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.raised = Some(e);
                return Err(ObserverError::new(Interrupted));
            }
        }
        Ok(())
    }
}
