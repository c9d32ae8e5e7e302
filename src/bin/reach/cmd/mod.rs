//! One module per subcommand, and what they share: loading the
//! configuration, preparing output folders, the worker count.

pub mod assess;
pub mod calibrate;
pub mod config;
pub mod fidelity;
pub mod merge;
pub mod plot;
pub mod replicate;
pub mod run;
pub mod sweep;
pub mod xval;

use std::path::{Path, PathBuf};

use tacit_reach::config::Config;
use tacit_reach::io;

use crate::cli::ConfigArgs;
use crate::error::CliError;

/// What a command leaves to undo if it fails: the output folders it created.
#[derive(Default)]
pub struct Session {
    created: Vec<PathBuf>,
}

impl Session {
    /// Makes sure `dir` exists and can be written in, before anything runs
    /// (a folder that cannot be is bad input), remembering the folders made.
    pub fn prepare_dir(&mut self, dir: &Path) -> Result<(), CliError> {
        self.created.extend(io::prepare_dir(dir)?);
        Ok(())
    }

    /// Removes the folders this command created, where they are still empty.
    pub fn clean_up(&self) {
        io::remove_created_dirs(&self.created);
    }
}

/// The configuration of `args`, with `adjust` (the command's typed flags)
/// applied before validation.
pub fn load(args: &ConfigArgs, adjust: impl FnOnce(&mut Config)) -> Result<Config, CliError> {
    Ok(Config::load_adjusted(
        &args.preset,
        args.config.as_deref(),
        &args.set,
        adjust,
    )?)
}

/// Worker threads: `n`, or the number of CPUs.
pub fn jobs(n: Option<u16>) -> usize {
    n.map(usize::from).unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    })
}
