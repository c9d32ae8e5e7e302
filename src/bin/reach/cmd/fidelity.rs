//! `reach fidelity`: the study of which regime, if any, makes the paper's
//! claims hold together.

use std::time::Instant;

use tacit_reach::batch::fidelity::{self, Options};
use tacit_reach::report;

use super::Session;
use crate::cli::FidelityArgs;
use crate::error::CliError;

pub fn main(args: FidelityArgs, session: &mut Session) -> Result<(), CliError> {
    let base = super::load(&args.cfg, |_| {})?;
    session.prepare_dir(&args.out)?;
    // Taken (checked, locked) before the study runs; its files are swapped
    // in as one set at the end (wholly old or new).
    let owned = fidelity::OUTPUT_NAMES.map(String::from).to_vec();
    let staged = tacit_reach::io::StagedFolder::create(&args.out, owned)?;
    let opts = Options {
        engine: args.engine.into(),
        confirm: args.confirm.into(),
        points: args.points as usize,
        local_evals: args.local_evals as usize,
        local_evals_per_joint: args.local_evals_per_joint as usize,
        fold_evals: args.fold_evals as usize,
        global_evals: args.global_evals as usize,
        global_evals_per_joint: args.global_evals_per_joint as usize,
        power_plants: args.power_plants as usize,
        shortlist: args.shortlist as usize,
        seed: args.seed,
        jobs: super::jobs(args.jobs),
        progress: !args.quiet,
        ..Options::standard(base.clone())
    };
    let start = Instant::now();
    let study = fidelity::study(&opts)?;
    report::fidelity::write(staged.path(), &study, &base)?;
    staged.commit()?;
    let wall = start.elapsed().as_secs_f64();
    match study.chosen {
        Some(i) => {
            let c = &study.candidates[i];
            let fails = c.standing.failed();
            outln!(
                "chosen: shortlist #{} (first in the declared order on {}; {}), written to {}",
                i + 1,
                study.confirm,
                if fails.is_empty() {
                    "passes every test".to_string()
                } else {
                    format!("fails {}", fails.join(", "))
                },
                tacit_reach::sim::param::shown(&args.out.join("chosen.toml"))
            );
        }
        None => outln!(
            "no point was plausible and complete: nothing was shortlisted (see {})",
            tacit_reach::sim::param::shown(&args.out.join("fidelity.md"))
        ),
    }
    outln!(
        "{} points, {} runs in {wall:.0} s; wrote {}",
        study.points.len(),
        study.runs,
        tacit_reach::sim::param::shown(&args.out.join("fidelity.md"))
    );
    Ok(())
}
