//! `reach run`: one controller, its per-cycle table and summary, and
//! optionally its time series.

use std::io::IsTerminal;

use tacit_reach::experiment::{self, text};
use tacit_reach::io::SeriesWriter;
use tacit_reach::sim::driver::{Observer, ObserverError, Sample};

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
    let mut alive = Alive::new(config.timing().samples(), config.sim.duration);
    let r = match &args.out {
        Some(path) => {
            let mut series = SeriesWriter::create(path, config.arm.segments.len())?;
            let r = experiment::run_observed(
                &config,
                controller,
                engine,
                &mut (&mut series, &mut alive),
            )?;
            series.finish()?;
            r
        }
        None => experiment::run_observed(&config, controller, engine, &mut alive)?,
    };
    alive.done();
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

/// A bar on a terminal showing that a long run is alive (simulated time,
/// elapsed and left); nothing when stderr is not a terminal or the run is
/// short (under 5 minutes simulated).
struct Alive {
    bar: Option<indicatif::ProgressBar>,
    every: usize,
}

impl Alive {
    fn new(samples: usize, duration_s: f64) -> Alive {
        let show = duration_s >= 300.0 && std::io::stderr().is_terminal();
        let bar = show.then(|| {
            let bar = indicatif::ProgressBar::new(samples as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% of the run, {elapsed} elapsed, about {eta} left",
            ) {
                bar.set_style(style);
            }
            bar
        });
        Alive {
            bar,
            every: (samples / 1000).max(1),
        }
    }

    fn done(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Observer for Alive {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        if let Some(b) = &self.bar {
            if s.step % self.every == 0 {
                b.set_position(s.step as u64);
            }
        }
        Ok(())
    }
}
