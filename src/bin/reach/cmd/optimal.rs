//! `reach optimal`: the least energy of the task's cycle, the front of
//! energy against tracking error, and the controllers placed against it.

use std::time::Instant;

use tacit_reach::batch::optimal::{self, Budget, Options};
use tacit_reach::report::optimal as write;

use super::Session;
use crate::cli::OptimalArgs;
use crate::error::CliError;

pub fn main(args: OptimalArgs, session: &mut Session) -> Result<(), CliError> {
    let config = super::load(&args.cfg, |_| {})?;
    let standard = Options::standard();
    let options = Options {
        criterion: args.criterion.into(),
        harmonics: args.harmonics.unwrap_or(standard.harmonics),
        samples: args.samples.unwrap_or(standard.samples),
        exact: Budget {
            evaluations: args.evaluations.unwrap_or(standard.exact.evaluations),
            starts: args.starts.unwrap_or(standard.exact.starts),
            seed: args.seed,
        },
        front: Budget {
            evaluations: args.front_evaluations.unwrap_or(standard.front.evaluations),
            seed: args.seed.wrapping_add(1),
            ..standard.front
        },
        tolerances: args.tolerances.unwrap_or(standard.tolerances),
        lineup: args.controllers,
        replay: (!args.no_replay).then_some(args.replay.into()),
    };
    options
        .validate()
        .map_err(|e| CliError::input(e.to_string()))?;
    optimal::model_of(&config, options.samples).map_err(|e| CliError::input(e.to_string()))?;
    session.prepare_dir(&args.out)?;
    // Taken (checked, locked) before the search; its files are swapped in
    // as one set at the end.
    let staged = tacit_reach::io::StagedFolder::create(&args.out, write::owned())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(super::jobs(args.jobs))
        .build()
        .map_err(|e| CliError::failure(format!("cannot start the worker threads: {e}")))?;
    let start = Instant::now();
    errln!(
        "least {} of the cycle: exact tracking and {} tolerances ...",
        options.criterion.name(),
        options.tolerances.len()
    );
    let o = pool
        .install(|| optimal::run(&config, &options))
        .map_err(|e| match e {
            optimal::OptimalError::Invalid(e) => CliError::input(e.to_string()),
            e => CliError::failure(e.to_string()),
        })?;
    write::write(staged.path(), &o)?;
    staged.commit()?;
    if o.exact.feasible {
        outln!("exact tracking: E {:.3} J", o.exact.energy_j);
    } else {
        errln!(
            "warning: no feasible exact-tracking cycle found (joints {:.1} deg out of range, \
             {:.3} m out of reach): it is no bound",
            o.exact.range_excess_deg,
            o.exact.unreachable_m
        );
    }
    for c in o.controllers.iter().filter(|c| c.bound_j.is_finite()) {
        outln!(
            "{}: E {:.3} J at {:.4} m RMS, {:.2} x the bound there ({:.3} J)",
            c.controller.label(),
            c.energy_j,
            c.rms_error_m,
            c.ratio,
            c.bound_j
        );
        if c.ratio < 1.0 {
            errln!(
                "warning: {} spends less than the bound: the search fell short (raise \
                 --evaluations, --front-evaluations or --starts)",
                c.controller.label()
            );
        }
    }
    outln!(
        "wrote {} in {:.1} s",
        tacit_reach::sim::param::shown(&args.out.join("optimal.md")),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
