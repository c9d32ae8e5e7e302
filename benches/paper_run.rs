//! The 60-s paper run (tacit, 1 ms) through the safe wrapper and the Rust
//! driver, against the same loop written in C over ODE's C API
//! (`ode/csrc/hinge_chain.c`, `hc_run_controlled`), which computes the same bits.
//! The same run on the pure-Rust engine (semi-implicit Euler) shows the cost
//! of dynamics plus controller per step, against its plain-C floor
//! (`ode/csrc/rigid_floor.c`, the same algorithm in C with glibc's
//! trigonometry); and four candidates at once on the batched rigid engine
//! (`sim::batched`, their metrics included), per candidate-step. `make
//! bench` prints the ratios from criterion's estimates.

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/mod.rs"]
mod common;
use common::{floor_run, reference_params};

use ode::reference::{run_controlled, ControllerParams};
use ode::World;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::batched::{self, LaneRun};
use tacit_reach::sim::control::IntegralMode;
use tacit_reach::sim::driver;
use tacit_reach::sim::engine::{Integrator, OdeArm, RigidArm};
use tacit_reach::sim::kinematics::Kinematics;

fn paper_run(c: &mut Criterion) {
    let config = Config::paper();
    let arm = config.arm().unwrap();
    let kin = Kinematics::new(arm.lengths());
    let timing = config.timing();
    let settings = config.ode_settings();
    let gains = config.gains();

    let mut group = c.benchmark_group("paper_run_60s");
    group.sample_size(20);

    group.bench_function("ode_wrapper", |b| {
        b.iter(|| {
            let world = World::new().unwrap();
            let mut ode = OdeArm::new(&world, &arm, &settings).unwrap();
            let mut ctrl = config.controller(Law::TACIT);
            driver::run(&mut ode, &mut ctrl, &config.target, &kin, &timing, &mut ()).unwrap();
        })
    });

    let chain = reference_params(&arm, &settings);
    let ctl = ControllerParams {
        k: gains.k,
        a: &gains.a,
        b: &gains.b,
        c: &gains.c,
        neutral: &gains.neutral,
        integral_output: Some(config.controller.integral == IntegralMode::Output),
        target_center: config.target.center,
        target_amplitude: config.target.amplitude,
        target_frequency: config.target.frequency,
    };
    group.bench_function("c_reference", |b| {
        b.iter(|| run_controlled(&chain, &ctl, timing.control_period, timing.steps()).unwrap())
    });
    group.bench_function("rigid_sie", |b| {
        b.iter(|| {
            let mut rigid = RigidArm::new(&arm, config.world.gravity, Integrator::Sie).unwrap();
            let mut ctrl = config.controller(Law::TACIT);
            driver::run(
                &mut rigid,
                &mut ctrl,
                &config.target,
                &kin,
                &timing,
                &mut (),
            )
            .unwrap();
        })
    });
    let floor = floor_run(&config);
    group.bench_function("rigid_c_floor", |b| {
        b.iter(|| ode::rigid_floor::run(&floor, timing.control_period, timing.steps()).unwrap())
    });
    // Four candidates: the paper's tacit run with four stiffnesses.
    let lanes: Vec<LaneRun> = [100.0, 110.0, 120.0, 130.0]
        .iter()
        .map(|&k| LaneRun {
            arm: arm.clone(),
            gravity: config.world.gravity,
            law: tacit_reach::sim::batched::Eq1Lane {
                gains: tacit_reach::sim::control::Gains { k, ..gains.clone() },
                integral: Some(config.controller.integral),
            },
            target: config.target.clone(),
            load: None,
            lesion: None,
        })
        .collect();
    let window = config.window_steps();
    group.bench_function("rigid_batched_x4", |b| {
        b.iter(|| batched::run(&lanes, &timing, window, None).unwrap())
    });
    group.finish();
}

criterion_group!(benches, paper_run);
criterion_main!(benches);
