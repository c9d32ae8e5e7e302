//! The configuration parser: TOML text and `--set` overrides, as
//! `Config::load` takes them, then (for a configuration it accepts) a short
//! run on ODE. Input: UTF-8 text; the part before the first NUL byte is the
//! TOML file, each later NUL-separated part one override.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::engine::EngineKind;

/// At most this many physics steps per input, to keep the fuzzer fast.
const MAX_STEPS: u32 = 200;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut parts = text.split('\0');
    let toml = parts.next().unwrap_or("");
    let overrides: Vec<String> = parts.map(str::to_string).collect();
    let Ok(config) = Config::from_toml_str(toml, &overrides) else {
        return;
    };
    let mut config = config.into_inner();
    // A valid configuration must run to a result or an error, never abort.
    config.sim.substeps = config.sim.substeps.min(MAX_STEPS);
    let control_steps = (MAX_STEPS / config.sim.substeps).max(1);
    config.sim.duration = config.sim.control_period * f64::from(control_steps);
    let Ok(config) = config.validated() else {
        return;
    };
    let run = config.for_run(Law::TACIT, EngineKind::Ode);
    let _ = tacit_reach::run(&run, tacit_reach::RunOptions::new());
});
