//! Studies: what runs simulations to answer a question about a
//! configuration, built from [`crate::experiment::run`] and judged with
//! [`crate::analysis`]'s pure functions. One configuration's PD and tacit
//! runs recorded and judged ([`evaluation`]); whether its result can be
//! trusted ([`assess`]: convergence, engine agreement, robustness); the
//! engines compared sample by sample ([`xval`]); and the experiments beyond
//! the paper ([`extended`]: the mechanism, a load, lesions, speed); and a
//! set of runs whose series appear together or not at all ([`pending`],
//! `reach replicate`'s). What they hold in memory is estimated before they
//! run ([`memory`]). Writing their reports is [`crate::report`]'s.

use crate::config::laws::Law;
use crate::config::ValidConfig;
use crate::experiment::{self, RunError, RunOptions, RunResult};
use crate::sim::engine::EngineKind;
use crate::sim::metrics::CycleLimits;
use crate::sim::series::Series;

pub mod assess;
pub mod credibility;
pub mod criteria;
pub mod evaluation;
pub mod extended;
pub mod memory;
pub mod pending;
pub mod xval;

/// The run of `config` with `kind` on `engine`, every sample recorded in
/// memory: what each study measures its runs from. With `limits`, a run
/// that crosses them is abandoned (its result says so; the series holds the
/// rows up to there).
///
/// # Errors
///
/// As [`experiment::run`].
pub fn recorded(
    config: &ValidConfig,
    kind: Law,
    engine: EngineKind,
    limits: Option<CycleLimits>,
) -> Result<(RunResult, Series), RunError> {
    let mut s = Series::with_capacity(config.arm.segments.len(), config.timing().samples());
    let options = RunOptions::new().limits(limits).observe(&mut s);
    let result = experiment::run(&config.for_run(kind, engine), options)?;
    Ok((result, s))
}
