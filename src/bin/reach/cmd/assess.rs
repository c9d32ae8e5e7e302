//! `reach assess`: whether a configuration's result can be trusted.

use tacit_reach::io::{write_atomic, FileSet};
use tacit_reach::report::assessment_md::assessment_markdown;
use tacit_reach::study::{assess, memory};

use super::Session;
use crate::cli::AssessArgs;
use crate::error::CliError;

pub fn main(args: AssessArgs, session: &mut Session) -> Result<(), CliError> {
    let config = super::load(&args.cfg, |c| {
        if let Some(d) = args.duration {
            c.sim.duration = d;
        }
    })?;
    let jobs = super::jobs(args.jobs);
    super::check_memory(
        args.duration.map_or("sim.duration", |_| "--duration"),
        config.sim.duration,
        "s",
        format!(
            "one run's series per worker on {jobs} workers, {}",
            memory::per_series(&config)
        ),
        |d| assess::peak_bytes(&memory::with_duration(&config, d), jobs),
    )?;
    if let Some(dir) = &args.out {
        for f in ["assessment.md", "assessment.json"] {
            session.check_output(&dir.join(f))?;
        }
        session.prepare_dir(dir)?;
        session.hold_folder(dir)?;
    }
    let engine = args.engine.map_or(config.sim.engine, Into::into);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::failure(format!("cannot start the worker threads: {e}")))?;
    errln!(
        "assessing on {engine} ({} s runs, about {} of them, two of them {} s long)...",
        config.sim.duration,
        assess::run_count(&config),
        tacit_reach::study::credibility::long_config(&config)
            .sim
            .duration
    );
    let a = pool.install(|| assess::assess(&config, engine, args.reading.into()))?;
    let md = assessment_markdown(&a, 2);
    if let Some(dir) = &args.out {
        let mut json = serde_json::to_vec_pretty(&a).expect("the assessment serialises");
        json.push(b'\n');
        // Both files complete before either replaces its namesake.
        let set = FileSet::create(dir)?;
        write_atomic(&set.path().join("assessment.json"), &json)?;
        write_atomic(&set.path().join("assessment.md"), md.as_bytes())?;
        set.commit()?;
    }
    out!("{md}");
    Ok(())
}
