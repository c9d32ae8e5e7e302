//! Input and output, by one discipline every command follows
//! (docs/outputs.md): what an output path may be, checked before any work
//! ([`kinds`]); files that are complete or absent, only ever regular files,
//! through exclusive temporaries ([`atomic`]); what is live, and what is
//! removed when a command is interrupted ([`cleanup`]); one writer per
//! folder ([`lock`]); folders of results swapped in whole ([`staging`]),
//! or, in a folder other files share, renamed in only once all are
//! complete ([`fileset`]), both completed in hidden folders (`hidden`);
//! standard streams that never panic ([`console`]); and the time series
//! ([`crate::sim::series::Series`]) written to and read from its CSV
//! ([`series`]), and written as an OpenSim motion file ([`motion`]).

pub mod atomic;
pub mod cleanup;
pub mod console;
pub mod fileset;
mod hidden;
pub mod kinds;
pub mod lock;
pub mod motion;
pub mod series;
pub mod staging;

pub use atomic::{
    check_destination, prepare_dir, remove_created_dirs, write_atomic, write_csv, AtomicFile,
    OutputError, PendingFile,
};
pub use fileset::FileSet;
pub use lock::{Access, FolderLock};
pub use series::{write_series, SeriesError, SeriesWriter};
pub use staging::StagedFolder;

#[cfg(test)]
mod testing {
    /// The names in `dir`, sorted: what the tests of staged folders and file
    /// sets compare.
    pub(super) fn names(dir: &std::path::Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}
