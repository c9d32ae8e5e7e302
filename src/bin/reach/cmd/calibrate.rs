//! `reach calibrate`: the search for the gains the paper leaves open.

use tacit_reach::batch::calibrate::{self, Options, Space};

use super::Session;
use crate::cli::CalibrateArgs;
use crate::error::CliError;

pub fn main(args: CalibrateArgs, session: &mut Session) -> Result<(), CliError> {
    let base = super::load(&args.cfg, |_| {})?;
    session.prepare_dir(&args.out)?;
    let opts = Options {
        engine: args.engine.map_or(base.sim.engine, Into::into),
        base,
        budget: args.budget,
        seed: args.seed,
        jobs: super::jobs(args.jobs),
        space: Space {
            per_joint: args.per_joint,
            inertia: args.search_inertia,
            step: args.search_step,
        },
        progress: !args.quiet,
    };
    let cal = calibrate::calibrate(&opts)?;
    calibrate::write(&args.out, &cal)?;
    for r in &cal.readings {
        println!("{}", calibrate::format_fit(r));
    }
    println!("{} runs; wrote {}", cal.runs, args.out.display());
    Ok(())
}
