//! The standard streams, written without panicking: `println!` and
//! `eprintln!` panic when the stream fails (a full disk behind a
//! redirection, a closed pipe), which would end a command with status 101
//! in the middle of its work. Here a failed write to standard output is
//! remembered, so that the command ends with a clear status once its work
//! is done ([`stdout_failure`]); a failed write to standard error (where
//! only progress and notes go) is dropped.

use std::io::Write;
use std::sync::Mutex;

/// The first failure of standard output.
static STDOUT_FAILURE: Mutex<Option<std::io::ErrorKind>> = Mutex::new(None);

fn failure() -> std::sync::MutexGuard<'static, Option<std::io::ErrorKind>> {
    STDOUT_FAILURE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Writes `args` to standard output; after a failure, nothing more is
/// written.
pub fn out(args: std::fmt::Arguments<'_>) {
    let mut failed = failure();
    if failed.is_some() {
        return;
    }
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args) {
        *failed = Some(e.kind());
    }
}

/// Writes `bytes` to standard output, as [`out`].
pub fn out_bytes(bytes: &[u8]) {
    let mut failed = failure();
    if failed.is_some() {
        return;
    }
    if let Err(e) = std::io::stdout().lock().write_all(bytes) {
        *failed = Some(e.kind());
    }
}

/// Writes `args` to standard error, dropping a failure.
pub fn note(args: std::fmt::Arguments<'_>) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// Flushes standard output and returns how it failed, if it did.
pub fn stdout_failure() -> Option<std::io::ErrorKind> {
    let mut failed = failure();
    if failed.is_none() {
        if let Err(e) = std::io::stdout().lock().flush() {
            *failed = Some(e.kind());
        }
    }
    *failed
}

/// A line on standard error through [`note`]: `eprintln!` without its
/// panic.
macro_rules! note_line {
    ($($arg:tt)*) => {
        $crate::io::console::note(format_args!("{}\n", format_args!($($arg)*)))
    };
}
pub(crate) use note_line;
