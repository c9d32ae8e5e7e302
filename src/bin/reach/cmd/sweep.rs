//! `reach sweep` and `reach merge`: batch runs over a specification, and the
//! merge of a sweep's shards.

use std::path::Path;

use tacit_reach::batch::sweep::{self, Plan, Progress, Shard};

use super::Session;
use crate::cli::{MergeArgs, SweepArgs};
use crate::error::CliError;

pub fn main(args: SweepArgs, session: &mut Session) -> Result<(), CliError> {
    let plan = Plan::from_file(&args.spec)?;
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
    println!(
        "{} runs ({} distinct; {} kept, {} run now), {} failed: {}",
        r.runs,
        r.distinct,
        r.kept,
        r.ran,
        r.failed,
        out.join("summary.csv").display()
    );
    Ok(())
}

pub fn merge(args: MergeArgs) -> Result<(), CliError> {
    let r = sweep::merge(&args.dirs, &args.out)?;
    println!(
        "{} runs, {} failed: {}",
        r.runs,
        r.failed,
        args.out.join("summary.csv").display()
    );
    Ok(())
}
