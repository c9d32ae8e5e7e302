//! The binary's printing macros: standard output and standard error
//! through `tacit_reach::io::console`, which never panics when a stream
//! fails (`println!` does).

/// A line on standard output that never panics
/// ([`tacit_reach::io::console`]): a failed write is remembered and ends
/// the command with a clear status once its work is done.
macro_rules! outln {
    () => {
        tacit_reach::io::console::out(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        tacit_reach::io::console::out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Text on standard output, as [`outln!`] without the newline.
macro_rules! out {
    ($($arg:tt)*) => {
        tacit_reach::io::console::out(format_args!($($arg)*))
    };
}

/// A line on standard error that never panics (a failure is dropped).
macro_rules! errln {
    ($($arg:tt)*) => {
        tacit_reach::io::console::note(format_args!("{}\n", format_args!($($arg)*)))
    };
}
