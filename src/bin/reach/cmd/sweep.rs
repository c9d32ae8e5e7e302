//! `reach sweep`: batch runs over a specification, on one machine or as one
//! shard of many.

use std::path::Path;

use tacit_reach::batch::sweep::{self, Plan, Progress, Shard};

use super::Session;
use crate::cli::SweepArgs;
use crate::error::CliError;

pub fn main(args: SweepArgs, session: &mut Session) -> Result<(), CliError> {
    let mut plan = Plan::from_file(&args.spec)?;
    if args.engine.is_some() || args.confirm.is_some() {
        plan = plan.on_engines(args.engine.map(Into::into), args.confirm.map(Into::into))?;
    }
    let out = args.out.unwrap_or_else(|| {
        let name = args.spec.file_stem().unwrap_or_default();
        Path::new("results").join("sweeps").join(name)
    });
    session.prepare_dir(&out)?;
    let opts = sweep::Options {
        out: out.clone(),
        jobs: super::jobs(args.jobs),
        shard: args.shard.unwrap_or(Shard::ALL),
        resume: args.resume,
        any_version: args.resume_any_version,
        series: args.series,
        progress: if args.quiet {
            Progress::Quiet
        } else {
            Progress::Auto
        },
        stop_after: args.stop_after,
    };
    let r = sweep::run(&plan, &opts)?;
    if r.stopped {
        return Err(CliError::failure(format!(
            "stopped after {} runs (--stop-after); `--resume` goes on",
            r.ran
        )));
    }
    outln!(
        "{} runs ({} distinct; {} kept, {} run now), {} failed: {}",
        r.runs,
        r.distinct,
        r.kept,
        r.ran,
        r.failed,
        tacit_reach::sim::param::shown(&out.join("summary.csv"))
    );
    Ok(())
}
