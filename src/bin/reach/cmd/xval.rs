//! `reach xval`: ODE against the rigid engine, with tolerances.

use tacit_reach::experiment::text;
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::study::memory;
use tacit_reach::study::xval::{self, Tolerances};

use crate::cli::XvalArgs;
use crate::error::CliError;

pub fn main(args: XvalArgs) -> Result<(), CliError> {
    let config = super::load(&args.cfg, |c| {
        if let Some(d) = args.duration {
            c.sim.duration = d;
        }
    })?;
    super::check_memory(
        args.duration.map_or("sim.duration", |_| "--duration"),
        config.sim.duration,
        "s",
        format!("the ODE run's series, {}", memory::per_series(&config)),
        |d| xval::peak_bytes(&memory::with_duration(&config, d)),
    )?;
    let tol = Tolerances::default();
    let mut exceeded = Vec::new();
    for &kind in &args.controller.0 {
        errln!(
            "cross-validating {} on ode and {} ({} s)...",
            kind.name(),
            text::engine_label(EngineKind::Rigid, &config),
            config.sim.duration
        );
        let c = xval::compare(&config, kind)?;
        out!("{}", c.format(&tol));
        exceeded.extend(c.exceeded(&tol));
    }
    if !exceeded.is_empty() {
        let list: Vec<String> = exceeded.iter().map(|e| e.to_string()).collect();
        return Err(CliError::failure(format!(
            "cross-validation failed: {}",
            list.join("; ")
        )));
    }
    outln!("cross-validation passed");
    Ok(())
}
