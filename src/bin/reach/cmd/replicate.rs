//! `reach replicate`: the paper end to end (see
//! `tacit_reach::replication`), and what it prints.

use tacit_reach::experiment::text;
use tacit_reach::replication::{self, Progress};
use tacit_reach::sim::engine::EngineKind;

use super::Session;
use crate::cli::ReplicateArgs;
use crate::error::CliError;

pub fn main(args: ReplicateArgs, session: &mut Session) -> Result<(), CliError> {
    let config = super::load(&args.cfg, |c| {
        if let Some(i) = args.integrator {
            c.sim.integrator = i.into();
        }
    })?;
    let engines = match args.engine {
        None => vec![config.sim.engine],
        Some(choice) => choice.kinds().to_vec(),
    };
    // The rigid engine runs for a rigid replication, and for the
    // assessment's engine agreement and cross-validation.
    if args.integrator.is_some() && !engines.contains(&EngineKind::Rigid) && args.no_assess {
        return Err(super::integrator_without_rigid());
    }
    // Refused before any folder is made or anything runs.
    let plan = replication::Plan::new(
        config,
        args.controllers.clone(),
        engines,
        !args.no_assess,
        &super::label(&args.cfg),
    )?;
    let plan = if args.no_optimal {
        plan
    } else {
        plan.with_optimality(tacit_reach::batch::optimal::Options::standard())?
    }
    .writing_to(&args.out)?;
    let config = plan.config();
    let jobs = rayon::current_num_threads();
    let (laws, engines) = (plan.lineup().laws().len(), plan.engines().len());
    super::check_memory(
        "sim.duration",
        config.sim.duration,
        "s",
        format!(
            "{} series held until they are written{}, {}",
            laws * engines,
            if args.no_assess {
                String::new()
            } else {
                format!(", and the assessment's on {jobs} workers")
            },
            tacit_reach::study::memory::per_series(config)
        ),
        |d| {
            let c = tacit_reach::study::memory::with_duration(config, d);
            replication::peak_bytes(&c, laws, engines, !args.no_assess, jobs)
        },
    )?;
    session.prepare_dir(&args.out)?;
    if !args.no_assess {
        errln!("the assessment runs after the simulations (--no-assess skips it)");
    }
    let rep = replication::replicate(&plan, &mut |progress| match progress {
        Progress::Run { controller, engine } => errln!(
            "running {} on {} ({} s)...",
            controller.name(),
            text::engine_label(engine, config),
            config.sim.duration
        ),
        Progress::Bounding { evaluations } => errln!(
            "the least-energy bound for C9: up to {evaluations} evaluations of CMA-ES \
             (reach optimal's defaults; --no-optimal skips it)..."
        ),
        Progress::Assessing { engine, runs } => errln!(
            "assessing on {}: {runs} runs (physics step halved, time grid halved and \
             doubled, the other engine, every gain +-10 %, two {}-s runs for the credibility \
             levels)...",
            text::engine_label(engine, config),
            tacit_reach::study::credibility::long_config(config)
                .sim
                .duration
        ),
    })?;
    print_results(&rep, config);
    outln!("wrote {}", tacit_reach::sim::param::shown(&args.out));
    Ok(())
}

/// What a replication prints: each engine's Table I and last cycles, each
/// learner's claims, C9 and the assessment's line.
fn print_results(rep: &replication::Replication, config: &tacit_reach::config::ValidConfig) {
    for e in &rep.engines {
        match e.engine {
            EngineKind::Ode => {
                outln!("Table I: energy per cycle (J), the 2-s window ending at each time")
            }
            EngineKind::Rigid => outln!(
                "Table I on {}: energy per cycle (J), the 2-s window ending at each time",
                text::engine_label(e.engine, config)
            ),
        }
        out!("{}", text::format_table1(&e.table));
        for r in e.results() {
            out!("{}: ", r.controller.name());
            if let Some(line) = text::last_cycle_line(r) {
                outln!("{line}");
            }
        }
    }
    for j in &rep.judged {
        if rep.judged.len() > 1 {
            outln!("{} against {}:", j.laws[1].name(), j.laws[0].name());
        }
        for c in &j.claims {
            outln!("{}: {} ({})", c.id, c.verdict, c.reason);
        }
    }
    for v in &rep.verdict {
        if let Some(r) = &v.optimality {
            if rep.verdict.len() > 1 {
                out!("{}: ", v.label);
            }
            outln!("{}: {} ({})", r.id, r.verdict, r.measure);
        }
    }
    if let Some(a) = &rep.assessment {
        let yes = |b: bool| if b { "yes" } else { "no" };
        outln!(
            "assessment on {}: plausible {}, converged {}, engines agree {}, robust {}, \
             learning settles {}, damped {}, phenomenon P1-P3 {}; Table I RMS residual {:.1} %; \
             tacit feedback share in the last cycle {}",
            a.engine,
            yes(a.plausible),
            yes(a.converged),
            yes(a.agrees),
            yes(a.robust),
            yes(a.level_settles),
            yes(a.level_damped),
            yes(a.phenomenon),
            100.0 * a.table_rms,
            a.base
                .settled_share()
                .map_or("-".into(), |s| format!("{:.1} %", 100.0 * s))
        );
    }
}
