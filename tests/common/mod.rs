//! Helpers shared by the integration tests: running the `reach` binary,
//! reading what it wrote, the C reference's parameters for an arm, and a
//! Python with the field's tools ([`python`]).
//! (Each test binary uses some of them.)
#![allow(dead_code)]

pub mod folders;
pub mod python;
pub mod source;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ode::reference::ChainParams;
use tacit_reach::sim::engine::OdeSettings;
use tacit_reach::sim::engine::Stepper;
use tacit_reach::sim::model::Arm;

/// Runs the `reach` binary with `args` in the current folder.
pub fn reach(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_reach"))
        .args(args)
        .output()
        .expect("the reach binary runs")
}

/// Runs the `reach` binary with `args` in the folder `cwd`.
pub fn reach_in(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_reach"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the reach binary runs")
}

/// The standard error of a finished command, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Standard output then standard error, as text.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Asserts that a command succeeded, showing its output if not.
pub fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every file and folder under `dir`, relative to it, sorted.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = walk(dir)
        .into_iter()
        .map(|p| p.strip_prefix(dir).unwrap().display().to_string())
        .collect();
    v.sort();
    v
}

/// Every file and folder under `dir`, recursively.
pub fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        }
        out.push(p);
    }
    out
}

/// The parameters of the C reference (`ode::reference`) that build the same
/// chain as `OdeArm::new` does for `arm` and `settings`.
pub fn reference_params<'a>(arm: &'a Arm, settings: &OdeSettings) -> ChainParams<'a> {
    ChainParams {
        length: arm.lengths(),
        mass: arm.masses(),
        inertia: arm.inertias(),
        com_fraction: arm.com_fractions(),
        theta0: arm.initial_angles(),
        gravity: [settings.gravity[0], settings.gravity[1], 0.0],
        erp: settings.erp,
        cfm: settings.cfm,
        quick_step: settings.stepper == Stepper::Quick,
    }
}

/// `config`, checked here, run with `kind` on `engine` through the one entry
/// point, every sample handed to `observer`: how a test that changes a
/// configuration's fields runs it.
pub fn run_observed(
    config: &tacit_reach::Config,
    kind: tacit_reach::Law,
    engine: tacit_reach::EngineKind,
    observer: &mut dyn tacit_reach::sim::driver::Observer,
) -> Result<tacit_reach::RunResult, tacit_reach::RunError> {
    checked_run(
        config,
        kind,
        engine,
        tacit_reach::RunOptions::new().observe(observer),
    )
}

/// `config`, checked here, run with `kind` on `engine`, its series written
/// to `csv` when given.
pub fn run_to(
    config: &tacit_reach::Config,
    kind: tacit_reach::Law,
    engine: tacit_reach::EngineKind,
    csv: Option<&Path>,
) -> Result<tacit_reach::RunResult, tacit_reach::RunError> {
    checked_run(
        config,
        kind,
        engine,
        tacit_reach::RunOptions::new().write_series(csv),
    )
}

/// `config`, checked here, run with `kind` on `engine` with `options`.
fn checked_run(
    config: &tacit_reach::Config,
    kind: tacit_reach::Law,
    engine: tacit_reach::EngineKind,
    options: tacit_reach::RunOptions<'_>,
) -> Result<tacit_reach::RunResult, tacit_reach::RunError> {
    let valid = config.clone().validated()?.for_run(kind, engine);
    tacit_reach::run(&valid, options)
}

/// The plain-C floor's run (`ode/csrc/rigid_floor.c`) of `config`'s arm,
/// gravity, gains and target, its tacit learning in `config`'s integral
/// mode: what the benchmarks time and the rigid engine's test follows.
pub fn floor_run(config: &tacit_reach::config::Config) -> ode::rigid_floor::FloorRun {
    let arm = config.arm().unwrap();
    let gains = config.gains();
    let three = |v: &[f64]| [v[0], v[1], v[2]];
    ode::rigid_floor::FloorRun {
        segments: std::array::from_fn(|i| ode::rigid_floor::Segment {
            length: arm.lengths()[i],
            mass: arm.masses()[i],
            inertia: arm.inertias()[i],
            com_fraction: arm.com_fractions()[i],
        }),
        theta0: three(arm.initial_angles()),
        gravity: config.world.gravity,
        k: gains.k,
        a: three(&gains.a),
        b: three(&gains.b),
        c: three(&gains.c),
        neutral: three(&gains.neutral),
        integral_output: Some(
            config.controller.integral == tacit_reach::sim::control::IntegralMode::Output,
        ),
        center: config.target.center,
        amplitude: config.target.amplitude,
        frequency: config.target.frequency,
    }
}
