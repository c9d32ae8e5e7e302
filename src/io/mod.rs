//! Input and output: files that are complete or absent ([`atomic`]), and the
//! one time-series type, written and read in one module ([`series`]).

pub mod atomic;
pub mod series;

pub use atomic::{
    prepare_dir, remove_created_dirs, write_atomic, write_csv, AtomicFile, OutputError,
};
pub use series::{Series, SeriesError, SeriesWriter};
