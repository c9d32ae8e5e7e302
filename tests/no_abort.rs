//! The arm and the configuration built on the ODE wrapper never abort the
//! process.
//!
//! The arm builder, the ODE arm and the configuration loader are driven with
//! arbitrary values, valid and invalid (NaN, infinities, zeros, negatives,
//! subnormals, huge and tiny magnitudes, wrong lengths). Every case must end in
//! `Ok` or `Err`. The wrapper's own properties (programs of wrapper calls,
//! masses) and the regression tests of the aborts they found are in the `ode`
//! crate, `ode/tests/no_abort.rs` (`cargo test -p ode --test no_abort`); this
//! file draws its values from the same strategies, in
//! `ode/tests/common/mod.rs`, which it includes by path.
//!
//! ODE reports a fatal error by calling `abort()`, which no Rust code can catch.
//! The properties that reach ODE therefore run in a forked child process
//! (proptest's `fork`): an abort fails the case that was running, with its input,
//! instead of killing the whole test binary without a word. `NO_ABORT_TRACE=1`
//! runs the cases in-process printing each input and `NO_ABORT_SCALE=k` runs k
//! times the cases, as in the wrapper's tests.
//!
//! The last section holds the regression test of an arm ODE could not solve
//! (a SIGABRT in ODE 0.16.2 before the ODE arm checked for it).

#[path = "../ode/tests/common/mod.rs"]
mod strategies;

mod common;

use proptest::collection::vec;
use proptest::prelude::*;

use ode::World;
use strategies::{config, log_in, mostly_in, torque, trace, wild};
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::engine::ode_arm::{OdeSettings, Stepper};
use tacit_reach::sim::engine::{Engine, EngineKind, OdeArm};
use tacit_reach::sim::model::{Arm, ArmConfig, Segment};

// ---------------------------------------------------------------------------
// The arm builder and the ODE arm.

/// A segment with every value in its allowed range but at any scale (so that
/// the arm reaches ODE, and ODE sees its extremes), or with wild values.
fn segment(in_range: bool) -> BoxedStrategy<Segment> {
    let values = if in_range {
        (
            log_in(1e-4, 100.0).boxed(),
            log_in(1e-6, 1e6).boxed(),
            log_in(1e-9, 1e6).boxed(),
            (0.0..=1.0f64).boxed(),
        )
    } else {
        (
            mostly_in(1e-4, 100.0).boxed(),
            mostly_in(1e-6, 1e6).boxed(),
            mostly_in(1e-9, 1e6).boxed(),
            prop_oneof![4 => 0.0..=1.0f64, 1 => wild()].boxed(),
        )
    };
    values
        .prop_map(|(length, mass, inertia, com_fraction)| Segment {
            name: "s".into(),
            length,
            mass,
            inertia,
            com_fraction,
        })
        .boxed()
}

fn angles(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        8 => vec(prop_oneof![4 => -180.0..=180.0f64, 1 => wild()], n),
        1 => vec(-180.0..=180.0f64, 0..=20),
    ]
}

/// Segments of one common scale: mass and length anywhere in range, the
/// inertia at 1e-6 to 10 times `m l^2`, every segment within a factor of 10 of
/// that: arms that pass every check, from the tiny to the huge.
fn coherent_segments(n: usize) -> impl Strategy<Value = Vec<Segment>> {
    (log_in(1e-5, 1e5), log_in(1e-3, 10.0), log_in(1e-6, 10.0))
        .prop_flat_map(move |(m, l, k)| {
            let i = (m * l * l * k).clamp(1e-8, 1e5);
            let near = |x: f64, lo: f64, hi: f64| {
                log_in(x / 10.0, x * 10.0).prop_map(move |v| v.clamp(lo, hi))
            };
            vec(
                (
                    near(l, 1e-4, 100.0),
                    near(m, 1e-6, 1e6),
                    near(i, 1e-9, 1e6),
                    0.0..=1.0f64,
                ),
                n,
            )
        })
        .prop_map(|v| {
            v.into_iter()
                .map(|(length, mass, inertia, com_fraction)| Segment {
                    name: "s".into(),
                    length,
                    mass,
                    inertia,
                    com_fraction,
                })
                .collect()
        })
}

/// An arm: wild values (mode 0), every value in range but each at its own
/// scale (1), or all of one scale (2, which mostly passes every check).
fn arm_config() -> impl Strategy<Value = ArmConfig> {
    (0..3).prop_flat_map(|mode| {
        let n = if mode == 0 {
            prop_oneof![
                6 => 1usize..=4,
                2 => 5usize..=16,
                1 => Just(0usize),
                1 => 17usize..=20,
            ]
            .boxed()
        } else {
            prop_oneof![3 => 1usize..=4, 1 => 5usize..=16].boxed()
        };
        n.prop_flat_map(move |n| {
            let (segments, scale, angles) = match mode {
                0 => (
                    vec(segment(false), n).boxed(),
                    mostly_in(1e-3, 1e3).boxed(),
                    angles(n).boxed(),
                ),
                1 => (
                    vec(segment(true), n).boxed(),
                    log_in(1e-3, 1e3).boxed(),
                    vec(-180.0..=180.0f64, n).boxed(),
                ),
                _ => (
                    coherent_segments(n).boxed(),
                    log_in(0.1, 10.0).boxed(),
                    vec(-180.0..=180.0f64, n).boxed(),
                ),
            };
            (segments, scale.clone(), scale, angles)
        })
        .prop_map(
            |(segments, mass_scale, inertia_scale, initial_angles_deg)| ArmConfig {
                segments,
                mass_scale,
                inertia_scale,
                initial_angles_deg,
            },
        )
    })
}

fn settings() -> impl Strategy<Value = OdeSettings> {
    (
        prop_oneof![3 => [-20.0..20.0f64, -20.0..20.0f64], 1 => [wild(), wild()]],
        prop_oneof![6 => 0.0..=1.0f64, 1 => wild()],
        prop_oneof![4 => Just(0.0), 4 => log_in(1e-12, 1e6), 1 => wild()],
        prop_oneof![Just(Stepper::Step), Just(Stepper::Quick)],
        prop_oneof![3 => 1u16..=50, 1 => any::<u16>()],
    )
        .prop_map(
            |(gravity, erp, cfm, stepper, quick_iterations)| OdeSettings {
                gravity,
                erp,
                cfm,
                stepper,
                quick_iterations,
            },
        )
}

/// Torque rows (of any length, mostly one per joint) and step sizes, cycled
/// over `steps` physics steps.
#[derive(Debug, Clone)]
struct Drive {
    torques: Vec<Vec<f64>>,
    dts: Vec<f64>,
    steps: usize,
}

fn drive(n: usize) -> impl Strategy<Value = Drive> {
    (
        vec(
            prop_oneof![8 => vec(torque(), n), 1 => vec(torque(), 0..=20)],
            1..6,
        ),
        vec(
            prop_oneof![8 => log_in(1e-5, 0.05), 1 => wild(), 1 => Just(10.0)],
            1..4,
        ),
        prop_oneof![1 => 0usize..=10, 4 => 100usize..=300],
    )
        .prop_map(|(torques, dts, steps)| Drive {
            torques,
            dts,
            steps,
        })
}

fn run_arm(config: ArmConfig, settings: OdeSettings, drive: &Drive) {
    let arm = match Arm::new(config) {
        Ok(arm) => arm,
        Err(e) => return trace(&format_args!("arm refused: {e}")),
    };
    let world = World::new().unwrap();
    let mut ode = match OdeArm::new(&world, &arm, &settings) {
        Ok(ode) => ode,
        Err(e) => return trace(&format_args!("ODE arm refused: {e}")),
    };
    let n = ode.joints();
    let (mut theta, mut omega) = (vec![0.0; n], vec![0.0; n]);
    let (mut ok, mut first_error) = (0, None);
    for k in 0..drive.steps {
        let tau = &drive.torques[k % drive.torques.len()];
        let dt = drive.dts[k % drive.dts.len()];
        // Ok or Err: either way the process must still be alive, and stepping
        // again after an error must be just as safe.
        match ode.step(tau, dt) {
            Ok(()) => ok += 1,
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
        ode.angles(&mut theta);
        ode.rates(&mut omega);
    }
    trace(&format_args!(
        "{n} joints, {ok} of {} steps ok; first error: {first_error:?}",
        drive.steps
    ));
}

proptest! {
    #![proptest_config(config(96))]

    /// `Arm::new` with arbitrary segments, then (when it accepts them)
    /// `OdeArm::new` and a few hundred steps with arbitrary torques and steps.
    #[test]
    fn arm_builder_and_ode_arm_never_abort(
        (config, settings, drive) in arm_config().prop_flat_map(|c| {
            let n = c.segments.len();
            (Just(c), settings(), drive(n))
        })
    ) {
        trace(&(&config, &settings, &drive));
        run_arm(config, settings, &drive);
    }
}

// ---------------------------------------------------------------------------
// The configuration: arbitrary `--set` overrides, then a short run of what
// they produce when it is valid.

const KEYS: &[&str] = &[
    "arm.segments[0].length",
    "arm.segments[1].mass",
    "arm.segments[2].inertia",
    "arm.segments[0].com_fraction",
    "arm.segments[3].length",
    "arm.segments",
    "arm.mass_scale",
    "arm.inertia_scale",
    "arm.initial_angles_deg",
    "arm.initial_angles_deg[1]",
    "world.gravity",
    "world.gravity[1]",
    "world.erp",
    "world.cfm",
    "world.stepper",
    "world.quick_iterations",
    "target.center",
    "target.amplitude",
    "target.frequency",
    "controller.kind",
    "controller.k",
    "controller.a",
    "controller.b[2]",
    "controller.c",
    "controller.neutral_deg",
    "controller.integral",
    "sim.duration",
    "sim.control_period",
    "sim.substeps",
    "sim.engine",
    "metrics.table_times",
    "metrics.table_times[0]",
    "metrics",
    "nope",
    "sim.nope",
    "arm.segments[99].mass",
    "arm.segments[x].mass",
    "arm..mass_scale",
    "",
];

fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        wild().prop_map(|x| format!("{x:?}")),
        wild().prop_map(|x| format!("{x:e}")),
        any::<i64>().prop_map(|i| i.to_string()),
        prop::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "+inf",
            "1e400",
            "-0",
            "0x10",
            "1_000",
            "9e-400",
            "18446744073709551616",
            "65536",
            "-1",
            "0",
        ])
        .prop_map(String::from),
    ]
}

fn value_text() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => number_text(),
        2 => vec(number_text(), 0..5).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => prop::sample::select(vec![
            "quick", "step", "pd", "tacit", "ode", "feedback", "output", "true", "\"x\"",
            "[", "]", "{}", "{ a = 1 }", "[[1]]", "'", "\"", "=", "==1", "1 # c", "\u{0}",
        ])
        .prop_map(String::from),
        1 => "[ -~]{0,16}",
    ]
}

fn override_text() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (prop::sample::select(KEYS), value_text()).prop_map(|(k, v)| format!("{k}={v}")),
        1 => "[ -~]{0,30}",
        1 => any::<String>(),
    ]
}

proptest! {
    #![proptest_config(config(128))]

    /// `Config::load` with arbitrary `--set` strings never panics; a
    /// configuration it accepts runs (for at most 50 control steps) on ODE
    /// to a result or an error.
    #[test]
    fn config_overrides_never_abort(overrides in vec(override_text(), 0..6)) {
        trace(&overrides);
        let Ok(mut config) = Config::load(None, &overrides).map(|c| c.into_inner()) else { return Ok(()); };
        let steps = config.timing().steps().min(50) as f64;
        config.sim.duration = config.sim.control_period * steps.max(1.0);
        for kind in [Law::PD, Law::TACIT] {
            let _ = common::run_to(&config, kind, EngineKind::Ode, None);
        }
    }
}

// ---------------------------------------------------------------------------
// Regressions: an arm on which ODE 0.16.2 aborted the process before the ODE
// arm rejected it.

#[test]
fn arms_ode_cannot_solve_are_refused_as_bad_input() {
    // One segment of 1e6 kg, 1e-9 kg m^2 and 100 m: every value in its range,
    // and ODE aborted at the first step.
    let mut config = ArmConfig::paper();
    config.mass_scale = 1.0;
    config.segments[0].mass = 1e6;
    config.segments[0].inertia = 1e-9;
    config.segments[0].length = 100.0;
    let arm = Arm::new(config).unwrap();
    let e = tacit_reach::sim::engine::ode_arm::check_arm(&arm).unwrap_err();
    assert_eq!(e.field, "arm.segments");
    let world = World::new().unwrap();
    assert!(OdeArm::new(&world, &arm, &OdeSettings::default()).is_err());
    // The paper's arm is far inside the limits.
    let arm = Arm::new(ArmConfig::paper()).unwrap();
    let world = World::new().unwrap();
    let mut ode = OdeArm::new(&world, &arm, &OdeSettings::default()).unwrap();
    for _ in 0..100 {
        ode.step(&[0.1, 0.1, 0.0], 1e-3).unwrap();
    }
}
