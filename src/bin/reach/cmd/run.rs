//! `reach run`: one controller, its per-cycle table and summary, and
//! optionally its time series.

use tacit_reach::experiment::{self, text};

use super::Session;
use crate::cli::RunArgs;
use crate::error::CliError;

pub fn main(args: RunArgs, session: &mut Session) -> Result<(), CliError> {
    let config = super::load(&args.cfg, |c| {
        if let Some(d) = args.duration {
            c.sim.duration = d;
        }
        if let Some(d) = args.dt {
            c.sim.control_period = d;
        }
        if let Some(i) = args.integrator {
            c.sim.integrator = i.into();
        }
    })?;
    let controller = args.controller.map_or(config.controller.kind, Into::into);
    let engine = args.engine.map_or(config.sim.engine, Into::into);
    if let Some(out) = &args.out {
        session.check_output(out)?;
    }
    if let Some(dir) = args
        .out
        .as_deref()
        .and_then(|p| p.parent())
        .filter(|d| !d.as_os_str().is_empty())
    {
        session.prepare_dir(dir)?;
    }
    let r = experiment::run(&config, controller, engine, args.out.as_deref())?;
    println!(
        "{} on {}: {} s at {} s control period",
        controller.name(),
        text::engine_label(engine, &config),
        config.sim.duration,
        config.sim.control_period
    );
    print!("{}", text::format_cycles(&r));
    if r.cycles.is_empty() {
        eprintln!(
            "note: the run is shorter than one task cycle ({} s), so there are no \
             per-cycle metrics",
            1.0 / config.target.frequency
        );
    }
    if let Some(line) = text::last_cycle_line(&r) {
        println!("{line}");
    }
    Ok(())
}
