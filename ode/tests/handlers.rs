//! ODE's message handler reaches the `log` facade, and a logger that panics
//! inside it neither unwinds into C nor aborts the process. One test binary
//! of its own: the logger is global to the process.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Records every message; panics on one that contains "PANIC".
struct Capture {
    seen: Mutex<Vec<String>>,
    panics: AtomicUsize,
}

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, r: &log::Record<'_>) {
        let text = format!("{} {}", r.level(), r.args());
        let panic = text.contains("PANIC");
        self.seen.lock().unwrap().push(text);
        if panic {
            self.panics.fetch_add(1, Ordering::SeqCst);
            panic!("a logger that panics");
        }
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture {
    seen: Mutex::new(Vec::new()),
    panics: AtomicUsize::new(0),
};

#[test]
fn messages_reach_the_log_and_a_panicking_logger_is_contained() {
    log::set_logger(&CAPTURE).unwrap();
    log::set_max_level(log::LevelFilter::Trace);
    ode::send_message(42, "hello from a test, 100% routed").unwrap();
    let seen = CAPTURE.seen.lock().unwrap().clone();
    assert!(
        seen.iter()
            .any(|m| m == "WARN ODE message 42: hello from a test, 100% routed"),
        "{seen:?}"
    );
    // The handler is an `extern "C"` function called from ODE's C code: a
    // panic escaping it would abort this test process. It must be caught.
    ode::send_message(7, "PANIC in the logger").unwrap();
    assert_eq!(CAPTURE.panics.load(Ordering::SeqCst), 1);
    // ODE and the routing still work afterwards.
    ode::send_message(43, "after the panic").unwrap();
    let seen = CAPTURE.seen.lock().unwrap().clone();
    assert!(
        seen.iter()
            .any(|m| m == "WARN ODE message 43: after the panic"),
        "{seen:?}"
    );
    let world = ode::World::new().unwrap();
    world.step(1e-3).unwrap();
}
