//! `reach calibrate`: the search for the gains the paper leaves open.

use std::time::Instant;

use tacit_reach::batch::calibrate::{self, Options};
use tacit_reach::batch::search::{Space, SEARCH_LIMITS};

use super::Session;
use crate::cli::CalibrateArgs;
use crate::error::CliError;

pub fn main(args: CalibrateArgs, session: &mut Session) -> Result<(), CliError> {
    let base = super::load(&args.cfg, |_| {})?;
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
        limits: (!args.no_abandon).then_some(SEARCH_LIMITS),
        confirm: args.confirm.map(Into::into),
    };
    super::check_memory(
        "--budget",
        opts.budget as f64,
        "runs",
        "the random phase's points and their runs' measures".to_string(),
        |b| {
            calibrate::peak_bytes(&Options {
                budget: b as usize,
                ..opts.clone()
            })
        },
    )?;
    // The assessment runs once the search has freed its points: checked
    // on its own, as `reach assess` checks it.
    if !args.no_assess {
        super::check_memory(
            "sim.duration",
            opts.base.sim.duration,
            "s",
            format!(
                "the assessment's series on {} workers after the search (--no-assess skips \
                 it), {}",
                opts.jobs,
                tacit_reach::study::memory::per_series(&opts.base)
            ),
            |d| {
                let c = tacit_reach::study::memory::with_duration(&opts.base, d);
                calibrate::verdict::peak_bytes(&c, opts.space, opts.jobs)
            },
        )?;
    }
    session.prepare_dir(&args.out)?;
    // Taken (checked, locked) before the search runs; its files are
    // swapped in as one set at the end (wholly old or new).
    let staged = tacit_reach::io::StagedFolder::create(&args.out, calibrate::output_names())?;
    let start = Instant::now();
    let mut cal = calibrate::calibrate(&opts)?;
    let wall = start.elapsed().as_secs_f64();
    let assessed = if args.no_assess {
        None
    } else {
        if opts.progress {
            errln!(
                "calibrate: assessing the {} reported points as `reach assess` does (at most {} \
                 runs; --no-assess skips it)",
                cal.readings.len(),
                calibrate::verdict::run_count(&cal)
            );
        }
        let start = Instant::now();
        calibrate::assess_reported(&mut cal, opts.jobs, opts.progress)?;
        Some(start.elapsed().as_secs_f64())
    };
    calibrate::write(staged.path(), &cal)?;
    staged.commit()?;
    for r in &cal.readings {
        let path = args.out.join(format!("{}.toml", r.name));
        out!("{}", calibrate::format_fit(r, &cal));
        out!(
            "{}",
            calibrate::format_assessment(r, &tacit_reach::sim::param::shown(&path))
                .unwrap_or_default()
        );
        outln!();
    }
    outln!(
        "{} runs on {} ({} abandoned at the limits){} in {wall:.1} s{}; wrote {}",
        cal.runs,
        cal.engine,
        cal.abandoned,
        cal.confirm.map_or(String::new(), |e| format!(
            ", reported points confirmed on {e}"
        )),
        assessed.map_or(String::new(), |s| format!(
            ", then the assessment in {s:.1} s"
        )),
        tacit_reach::sim::param::shown(&args.out)
    );
    Ok(())
}
