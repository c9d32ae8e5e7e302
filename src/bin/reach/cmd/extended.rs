//! `reach extended`: the interaction-torque mechanism (C8), a load, lesions
//! and other speeds, for each preset.

use std::time::Instant;

use tacit_reach::report::extended as write;
use tacit_reach::sim::param::float;
use tacit_reach::study::extended::{self, ExtendedOptions};

use super::Session;
use crate::cli::ExtendedArgs;
use crate::error::CliError;

pub fn main(args: ExtendedArgs, session: &mut Session) -> Result<(), CliError> {
    for (flag, v) in [("--learn", args.learn), ("--after", args.after)] {
        if !(v.is_finite() && v > 0.0 && v <= 1e5) {
            return Err(CliError::input(format!(
                "{flag} must be in (0, 1e5] s, got {}",
                float(v)
            )));
        }
    }
    if !(args.load_kg.is_finite() && args.load_kg > 0.0 && args.load_kg <= 100.0) {
        return Err(CliError::input(format!(
            "--load-kg must be in (0, 100] kg, got {}",
            float(args.load_kg)
        )));
    }
    if args.presets.is_empty() || args.frequencies.is_empty() {
        return Err(CliError::input(
            "--presets and --frequencies need at least one value each".to_string(),
        ));
    }
    // Checked here, where the flag is known: passed on as
    // `target.frequency=NaN`, a non-finite value would be refused as "a
    // string".
    if let Some(f) = args.frequencies.iter().find(|f| !f.is_finite()) {
        return Err(CliError::input(format!(
            "--frequencies: {} is not a finite number (give frequencies in Hz, such as 0.25,0.5,1)",
            float(*f)
        )));
    }
    for p in &args.presets {
        // Every name and override checked before anything runs.
        tacit_reach::config::Config::load_preset(p, None, &args.set)?;
    }
    let opts = ExtendedOptions {
        presets: args.presets,
        engine: args.engine.into(),
        load_kg: args.load_kg,
        learn_s: args.learn,
        after_s: args.after,
        frequencies: args.frequencies,
        set: args.set,
    };
    let jobs = super::jobs(args.jobs);
    let total = opts.learn_s + opts.after_s;
    super::check_memory(
        "--learn + --after",
        total,
        "s",
        format!(
            "series and torque decompositions of runs of --learn + --after on {} workers",
            jobs.min(opts.presets.len())
        ),
        |t| {
            let scaled = ExtendedOptions {
                learn_s: opts.learn_s * t / total,
                after_s: opts.after_s * t / total,
                ..opts.clone()
            };
            extended::peak_bytes(&scaled, jobs).unwrap_or(u64::MAX)
        },
    )?;
    session.prepare_dir(&args.out)?;
    // Taken (checked, locked) before the runs; its files are swapped in as
    // one set at the end (wholly old or new), figures of presets not run
    // this time included.
    let staged = tacit_reach::io::StagedFolder::create(&args.out, write::owned())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::failure(format!("cannot start the worker threads: {e}")))?;
    let start = Instant::now();
    errln!(
        "extended experiments on {} for {} ...",
        opts.engine,
        opts.presets.join(", ")
    );
    let study = pool.install(|| extended::run(&opts))?;
    write::write(staged.path(), &study)?;
    staged.commit()?;
    for p in &study.presets {
        outln!("{}: C8 {}", p.preset, p.mechanism.c8.verdict);
    }
    outln!(
        "wrote {} in {:.1} s",
        tacit_reach::sim::param::shown(&args.out.join("extended.md")),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
