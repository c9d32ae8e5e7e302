//! No heap allocation in the per-step loop of either engine. The
//! `allocation-counter` crate counts this thread's allocations while a closure
//! runs; a run of 2 s and a run of 10 s (five times the steps), each with the
//! controller, the metrics and (for ODE) the CSV writer attached, must make
//! exactly the same number: the few buffers the driver sets up, and nothing
//! per step. (ODE's own memory, in C, is its step arena, allocated once per
//! world and reused; the counter sees Rust's allocations.)

use ode::World;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::io::SeriesWriter;
use tacit_reach::sim::driver;
use tacit_reach::sim::engine::{Engine, Integrator, OdeArm, RigidArm};
use tacit_reach::sim::kinematics::Kinematics;
use tacit_reach::sim::metrics::MetricsRecorder;

/// Allocations made by the driver over `seconds` of the paper run on `engine`.
fn allocations_of_run(
    engine: &mut dyn Engine,
    seconds: f64,
    csv: Option<&mut SeriesWriter>,
) -> u64 {
    let config = Config::load(None, &[format!("sim.duration={seconds:?}")]).unwrap();
    let arm = config.arm().unwrap();
    let kin = Kinematics::new(arm.lengths());
    let timing = config.timing();
    let mut ctrl = config.controller(Law::TACIT);
    let mut metrics = MetricsRecorder::with_capacity(config.window_steps(), 1e-3, 6);
    let info = allocation_counter::measure(|| match csv {
        Some(csv) => driver::run(
            engine,
            &mut ctrl,
            &config.target,
            &kin,
            &timing,
            &mut (&mut metrics, csv),
        )
        .unwrap(),
        None => driver::run(
            engine,
            &mut ctrl,
            &config.target,
            &kin,
            &timing,
            &mut metrics,
        )
        .unwrap(),
    });
    assert_eq!(metrics.cycles().len(), (seconds / 2.0) as usize);
    info.count_total
}

#[test]
fn the_ode_step_loop_does_not_allocate() {
    let config = Config::paper();
    let arm = config.arm().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut counts = Vec::new();
    for seconds in [2.0, 10.0] {
        let world = World::new().unwrap();
        let mut ode = OdeArm::new(&world, &arm, &config.ode_settings()).unwrap();
        let mut csv = SeriesWriter::create(&dir.path().join("a.csv"), 3).unwrap();
        counts.push(allocations_of_run(&mut ode, seconds, Some(&mut csv)));
        csv.finish().unwrap();
    }
    assert_eq!(
        counts[0], counts[1],
        "allocations grow with run length: {counts:?}"
    );
}

#[test]
fn the_rigid_step_loop_does_not_allocate() {
    let config = Config::paper();
    let arm = config.arm().unwrap();
    for integrator in [Integrator::Sie, Integrator::Rk4] {
        let mut e = RigidArm::new(&arm, config.world.gravity, integrator).unwrap();
        let (mut q, mut w) = ([0.0; 3], [0.0; 3]);
        let info = allocation_counter::measure(|| {
            for _ in 0..1000 {
                e.step(&[0.1, 0.2, -0.3], 1e-3).unwrap();
                e.angles(&mut q);
                e.rates(&mut w);
            }
        });
        assert_eq!(
            info.count_total, 0,
            "{integrator}: allocations in 1000 steps"
        );
        let counts: Vec<u64> = [2.0, 10.0]
            .iter()
            .map(|&s| {
                let mut e = RigidArm::new(&arm, config.world.gravity, integrator).unwrap();
                allocations_of_run(&mut e, s, None)
            })
            .collect();
        assert_eq!(counts[0], counts[1], "{integrator}: {counts:?}");
    }
}
