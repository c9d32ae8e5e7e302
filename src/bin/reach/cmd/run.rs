//! `reach run`: one controller, its per-cycle table and summary, and
//! optionally its time series.

use std::io::IsTerminal;

use tacit_reach::experiment::{self, text, RunOptions};
use tacit_reach::sim::driver::{Observer, ObserverError, Sample};
use tacit_reach::sim::engine::EngineKind;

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
        if let Some(k) = args.controller {
            c.controller.kind = k;
        }
        if let Some(e) = args.engine {
            c.sim.engine = e.into();
        }
    })?;
    let (controller, engine) = (config.controller.kind, config.sim.engine);
    if args.integrator.is_some() && engine != EngineKind::Rigid {
        return Err(super::integrator_without_rigid());
    }
    if let Some(dt) = args.dt.filter(|&dt| dt >= 0.05) {
        errln!(
            "note: --dt is in seconds: {dt} s is a control period of {} ms (the paper's is 1 ms, \
             --dt 0.001)",
            dt * 1e3
        );
    }
    if let Some(out) = &args.out {
        session.check_output(out)?;
        session.check_not_input(out, &args.cfg.inputs())?;
    }
    if let Some(dir) = args
        .out
        .as_deref()
        .and_then(|p| p.parent())
        .filter(|d| !d.as_os_str().is_empty())
    {
        session.prepare_dir(dir)?;
    }
    if let Some(out) = &args.out {
        session.hold_for_file(out)?;
    }
    let mut alive = Alive::new(config.timing().samples(), config.sim.duration);
    let options = RunOptions::new()
        .observe(&mut alive)
        .write_series(args.out.as_deref());
    let r = experiment::run(&config, options)?;
    alive.done();
    outln!(
        "{} on {}: {} s at {} s control period",
        controller.name(),
        text::engine_label(engine, &config),
        config.sim.duration,
        config.sim.control_period
    );
    out!("{}", text::format_cycles(&r));
    if r.cycles.is_empty() {
        errln!(
            "note: the run is shorter than one task cycle ({} s), so there are no \
             per-cycle metrics",
            1.0 / config.target.frequency
        );
    }
    if let Some(line) = text::last_cycle_line(&r) {
        outln!("{line}");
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
