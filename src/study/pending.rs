//! A PD run and a tacit run of one configuration on one engine, each time
//! series written in full but left under its temporary name: how a set of
//! runs (`reach replicate`'s) appears together or not at all.

use std::path::Path;

use crate::config::laws::Law;
use crate::config::ValidConfig;
use crate::experiment::{self, RunError, RunOptions, RunResult};
use crate::io::{PendingFile, SeriesWriter};
use crate::sim::engine::EngineKind;

/// The run of `config` with `kind` on `engine`, its series written to
/// `csv` but pending: the returned [`PendingFile`] renames it into place on
/// commit and removes it if dropped (also when the run fails).
///
/// # Errors
///
/// A [`RunError`]: a series that cannot be created or completed, or a
/// simulation that stopped.
pub fn run_pending(
    config: &ValidConfig,
    kind: Law,
    engine: EngineKind,
    csv: &Path,
) -> Result<(RunResult, PendingFile), RunError> {
    let mut series = SeriesWriter::create(csv, config.arm.segments.len())?;
    let options = RunOptions::new().observe(&mut series);
    let result = experiment::run(&config.for_run(kind, engine), options)?;
    Ok((result, series.finish_pending()?))
}
