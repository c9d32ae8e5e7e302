//! Physics and conventions of the safe ODE wrapper, checked against analytic
//! results, and the wrapper checked against the C reference bit for bit.

use std::f64::consts::PI;

use tacit_reach::config::Config;
use tacit_reach::engine::ode_arm::{reference_params, OdeSettings, Stepper};
use tacit_reach::engine::{Engine, OdeArm};
use tacit_reach::model::Arm;
use tacit_reach::ode::reference::{run_chain, VALUES_PER_JOINT};
use tacit_reach::ode::{has_configuration, set_random_seed, Mass, OdeError, World};

const G: f64 = 9.81;

#[test]
fn ode_is_double_precision() {
    assert!(has_configuration("ODE_double_precision"));
    assert!(tacit_reach::ode::configuration().contains("ODE_double_precision"));
}

/// A pendulum: one body of mass m, inertia i about its centre of mass,
/// hanging a distance d below a hinge to the static environment at the origin.
fn pendulum(world: &World, m: f64, i: f64, d: f64) -> tacit_reach::ode::Hinge<'_> {
    world.set_gravity([0.0, -G, 0.0]).unwrap();
    let body = world.create_body();
    body.set_mass(&Mass::diagonal(m, [i; 3]).unwrap());
    body.set_position([0.0, -d, 0.0]).unwrap();
    let hinge = world.create_hinge(body, None).unwrap();
    hinge.set_anchor([0.0, 0.0, 0.0]).unwrap();
    hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
    hinge
}

#[test]
fn pendulum_small_angle_period() {
    let (m, i, d) = (0.5, 0.004, 0.2);
    let world = World::new();
    world.set_erp(0.2).unwrap();
    world.set_cfm(0.0).unwrap();
    let hinge = pendulum(&world, m, i, d);
    // Start at the bottom with a small angular velocity: amplitude w0 / Omega,
    // about 0.01 rad, where the finite-amplitude correction is ~1e-5.
    let omega = (m * G * d / (i + m * d * d)).sqrt();
    let w0 = 0.01 * omega;
    let expected = 2.0 * PI * ((i + m * d * d) / (m * G * d)).sqrt();
    let dt = 1e-4;
    // Kick with a short torque impulse instead of setting velocities, which
    // keeps this test on the hinge API alone: tau * dt = I_pivot * w0.
    hinge.add_torque((i + m * d * d) * w0 / dt).unwrap();
    world.step(dt).unwrap();
    assert!(hinge.angle_rate() > 0.0);
    let mut last = hinge.angle();
    let mut t = dt;
    let mut crossings = Vec::new();
    while crossings.len() < 7 && t < 20.0 {
        world.step(dt).unwrap();
        t += dt;
        let a = hinge.angle();
        if last < 0.0 && a >= 0.0 {
            // Upward zero crossing, linearly interpolated.
            crossings.push(t - dt * a / (a - last));
        }
        last = a;
    }
    assert!(crossings.len() >= 2);
    let periods = (crossings.len() - 1) as f64;
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / periods;
    let rel = (measured - expected).abs() / expected;
    assert!(
        rel < 0.005,
        "period {measured} s vs analytic {expected} s (relative error {rel:e})"
    );
}

fn mechanical_energy(world_bodies: &[tacit_reach::ode::Body<'_>]) -> f64 {
    world_bodies
        .iter()
        .map(|b| {
            let m = b.mass();
            let v = b.linear_velocity();
            let w = b.angular_velocity();
            let i = m.inertia();
            let rot = b.rotation();
            // Rotational energy 1/2 w . (R I R^T) w, here I is isotropic so R drops out,
            // but compute it generally.
            let mut iw = [0.0; 3];
            for r in 0..3 {
                for c in 0..3 {
                    // (R I R^T) w
                    let mut s = 0.0;
                    for k in 0..3 {
                        for l in 0..3 {
                            s += rot[r][k] * i[k][l] * rot[c][l];
                        }
                    }
                    iw[r] += s * w[c];
                }
            }
            let rot_e = 0.5 * (w[0] * iw[0] + w[1] * iw[1] + w[2] * iw[2]);
            let lin = 0.5 * m.mass() * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            lin + rot_e + m.mass() * G * b.position()[1]
        })
        .sum()
}

/// A double pendulum released from a bent posture, no torque: ODE's step with
/// hard constraints (CFM 0) conserves mechanical energy to within a small
/// fraction of the energy exchanged (m g L scale) over 10 s at 0.1 ms.
#[test]
fn energy_nearly_conserved_without_torque() {
    let mut cfg = Config::paper().arm;
    cfg.segments.truncate(2);
    cfg.initial_angles_deg = vec![60.0, 30.0];
    let arm = Arm::new(cfg).unwrap();
    let world = World::new();
    let ode = OdeArm::new(&world, &arm, &OdeSettings::default()).unwrap();
    let bodies = ode.bodies().to_vec();
    let e0 = mechanical_energy(&bodies);
    // Energy scale: the potential energy swing available, m g L over the arm.
    let scale: f64 = arm.masses().iter().sum::<f64>() * G * arm.lengths().iter().sum::<f64>();
    let mut ode = ode;
    let dt = 1e-4;
    let mut max_dev: f64 = 0.0;
    for _ in 0..100_000 {
        ode.step(&[0.0, 0.0], dt).unwrap();
        max_dev = max_dev.max((mechanical_energy(&bodies) - e0).abs());
    }
    // Bound: 0.5 % of m g L (measured: see the assertion message).
    assert!(
        max_dev < 0.005 * scale,
        "max energy deviation {max_dev:e} J, scale {scale} J ({:e} of scale)",
        max_dev / scale
    );
}

/// SPEC.md section 3: the hinge angle is zero at attachment, and a +z torque
/// on a joint attached as (child, parent) makes the child's angle grow.
#[test]
fn sign_conventions() {
    let world = World::new();
    world.set_gravity([0.0, 0.0, 0.0]).unwrap();
    let parent = world.create_body();
    parent.set_mass(&Mass::diagonal(1.0, [0.1; 3]).unwrap());
    parent.set_position([0.0, -0.5, 0.0]).unwrap();
    let child = world.create_body();
    child.set_mass(&Mass::diagonal(1.0, [0.1; 3]).unwrap());
    child.set_position([0.5, -1.0, 0.0]).unwrap();
    let shoulder = world.create_hinge(parent, None).unwrap();
    shoulder.set_anchor([0.0, 0.0, 0.0]).unwrap();
    shoulder.set_axis([0.0, 0.0, 1.0]).unwrap();
    let elbow = world.create_hinge(child, Some(parent)).unwrap();
    elbow.set_anchor([0.0, -1.0, 0.0]).unwrap();
    elbow.set_axis([0.0, 0.0, 1.0]).unwrap();
    assert_eq!(shoulder.angle(), 0.0);
    assert_eq!(elbow.angle(), 0.0);
    for _ in 0..100 {
        elbow.add_torque(0.5).unwrap();
        world.step(1e-3).unwrap();
    }
    assert!(elbow.angle() > 0.0, "elbow angle {}", elbow.angle());
    assert!(elbow.angle_rate() > 0.0);
    // The reaction -t acts on the parent: the upper segment turns clockwise.
    assert!(
        shoulder.angle() < 0.0,
        "shoulder angle {}",
        shoulder.angle()
    );
    // The rate is the axis component of the relative angular velocity.
    let rel = child.angular_velocity()[2] - parent.angular_velocity()[2];
    approx::assert_relative_eq!(elbow.angle_rate(), rel, max_relative = 1e-12);
}

#[test]
fn invalid_values_are_rejected_before_ode() {
    let world = World::new();
    assert!(matches!(world.step(0.0), Err(OdeError::OutOfRange { .. })));
    assert!(matches!(
        world.step(-1e-3),
        Err(OdeError::OutOfRange { .. })
    ));
    assert!(matches!(
        world.step(f64::NAN),
        Err(OdeError::NotFinite { .. })
    ));
    assert!(matches!(
        world.quick_step(0.0),
        Err(OdeError::OutOfRange { .. })
    ));
    assert!(world.set_erp(1.5).is_err());
    assert!(world.set_cfm(-1.0).is_err());
    assert!(world.set_gravity([0.0, f64::INFINITY, 0.0]).is_err());
    let b = world.create_body();
    assert!(b.set_position([f64::NAN, 0.0, 0.0]).is_err());
    assert!(b.set_quaternion([0.0; 4]).is_err());
    assert!(b.set_rotation([[0.0; 3]; 3]).is_err());
    assert!(b
        .set_rotation([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
        .is_err());
    // A quarter turn about z is accepted and reads back.
    let quarter = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    b.set_rotation(quarter).unwrap();
    for (got, want) in b.rotation().iter().flatten().zip(quarter.iter().flatten()) {
        approx::assert_abs_diff_eq!(got, want, epsilon = 1e-12);
    }
    let q = b.quaternion();
    approx::assert_abs_diff_eq!(q[0], std::f64::consts::FRAC_1_SQRT_2, epsilon = 1e-12);
    b.set_quaternion([1.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(matches!(
        world.create_hinge(b, Some(b)),
        Err(OdeError::SelfAttachment)
    ));
    let other = World::new();
    let foreign = other.create_body();
    assert!(matches!(
        world.create_hinge(foreign, None),
        Err(OdeError::ForeignWorld { .. })
    ));
    assert!(matches!(
        world.create_hinge(b, Some(foreign)),
        Err(OdeError::ForeignWorld { .. })
    ));
    let h = world.create_hinge(b, None).unwrap();
    assert!(h.set_axis([0.0, 0.0, 0.0]).is_err());
    assert!(h.add_torque(f64::NAN).is_err());
    // The world is still usable after every rejection.
    world.step(1e-3).unwrap();
}

#[test]
fn a_world_moves_between_threads() {
    let world = World::new();
    world.set_gravity([0.0, -G, 0.0]).unwrap();
    let b = world.create_body();
    b.set_mass(&Mass::diagonal(1.0, [0.1; 3]).unwrap());
    let world = std::thread::spawn(move || {
        world.step(0.01).unwrap();
        world
    })
    .join()
    .unwrap();
    world.step(0.01).unwrap();
}

/// A deterministic torque sequence: sums of incommensurate sines per joint.
fn torque_sequence(n: usize, steps: usize, dt: f64) -> Vec<f64> {
    let mut tau = Vec::with_capacity(n * steps);
    for k in 0..steps {
        let t = k as f64 * dt;
        for i in 0..n {
            let fi = 1.0 + i as f64;
            tau.push(0.3 * (2.1 * fi * t).sin() + 0.1 * (7.3 * t + fi).cos() - 0.05 * fi);
        }
    }
    tau
}

fn compare_with_reference(stepper: Stepper, substeps: u32) {
    let cfg = Config::paper();
    let arm = Arm::new(cfg.arm.clone()).unwrap();
    let settings = OdeSettings {
        stepper,
        ..OdeSettings::default()
    };
    let n = arm.len();
    let dt = 1e-3;
    let steps = 5000;
    let tau = torque_sequence(n, steps, dt);

    // The quick stepper reorders constraints from ODE's global generator:
    // both runs take it in turn with any other quick-step run, from seed 0.
    let _turn = (stepper == Stepper::Quick).then(tacit_reach::ode::quick_step_run);
    set_random_seed(0);
    let reference = run_chain(&reference_params(&arm, &settings), dt, substeps, &tau).unwrap();

    set_random_seed(0);
    let world = World::new();
    let mut ode = OdeArm::new(&world, &arm, &settings).unwrap();
    for k in 0..steps {
        for _ in 0..substeps {
            ode.step(&tau[k * n..(k + 1) * n], dt).unwrap();
        }
        let row = &reference[k * n * VALUES_PER_JOINT..(k + 1) * n * VALUES_PER_JOINT];
        for i in 0..n {
            let p = ode.bodies()[i].position();
            let got = [
                ode.hinges()[i].angle(),
                ode.hinges()[i].angle_rate(),
                p[0],
                p[1],
            ];
            for (v, (g, r)) in got.iter().zip(&row[i * 4..i * 4 + 4]).enumerate() {
                assert_eq!(
                    g.to_bits(),
                    r.to_bits(),
                    "step {k}, joint {i}, value {v}: wrapper {g:e} vs C {r:e}"
                );
            }
        }
    }
    // The run must have moved the arm, or the comparison proves little.
    assert!(reference.iter().step_by(4).any(|a| a.abs() > 0.1));
}

#[test]
fn wrapper_matches_c_reference_bit_for_bit() {
    compare_with_reference(Stepper::Step, 1);
}

#[test]
fn wrapper_matches_c_reference_with_quick_step_and_substeps() {
    compare_with_reference(Stepper::Quick, 3);
}

/// The C reference refuses a chain whose hinged bodies' mobilities spread
/// beyond what ODE's double precision resolves, as the wrapper does: this
/// segment (1e6 kg, 1e-9 kg m^2, 100 m) made ODE abort at the first step.
#[test]
fn the_c_reference_refuses_an_ill_conditioned_chain() {
    let p = tacit_reach::ode::reference::ChainParams {
        length: &[100.0],
        mass: &[1e6],
        inertia: &[1e-9],
        com_fraction: &[0.5],
        theta0: &[0.0],
        gravity: [0.0, -9.81, 0.0],
        erp: 0.2,
        cfm: 0.0,
        quick_step: false,
    };
    let r = run_chain(&p, 1e-3, 1, &[0.0; 10]);
    assert!(matches!(r, Err(OdeError::IllConditioned { .. })), "{r:?}");
}

/// Pushing a body ever faster ends in an error before ODE's quaternion update
/// could overflow and abort the process.
#[test]
fn runaway_state_is_an_error_not_an_abort() {
    let world = World::new();
    let body = world.create_body();
    body.set_mass(&Mass::diagonal(1e-9, [1e-12; 3]).unwrap());
    let hinge = world.create_hinge(body, None).unwrap();
    hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
    let mut result = Ok(());
    for _ in 0..10_000 {
        hinge.add_torque(1e9).unwrap();
        result = world.step(1.0);
        if result.is_err() {
            break;
        }
    }
    assert!(
        matches!(result, Err(OdeError::StateOutOfRange { .. })),
        "{result:?}"
    );
    assert!(body.set_angular_velocity([0.0, 0.0, 1e7]).is_err());
    assert!(world.step(11.0).is_err());
}

/// The whole experiment loop in C (arm, eq. 1, target) and the Rust driver
/// over the safe wrapper end on the same bits: the benchmark baseline computes
/// exactly what the Rust path computes.
#[test]
fn c_controller_loop_matches_rust_driver() {
    use tacit_reach::config::ControllerKind;
    use tacit_reach::control::IntegralMode;
    use tacit_reach::driver;
    use tacit_reach::kinematics::Kinematics;
    use tacit_reach::ode::reference::{run_controlled, ControllerParams};

    let config = Config::load(None, &["sim.duration=5".into()]).unwrap();
    let arm = config.arm().unwrap();
    let gains = config.gains();
    for kind in [ControllerKind::Pd, ControllerKind::Tacit] {
        let settings = config.ode_settings();
        let c_final = run_controlled(
            &reference_params(&arm, &settings),
            &ControllerParams {
                k: gains.k,
                a: &gains.a,
                b: &gains.b,
                c: &gains.c,
                neutral: &gains.neutral,
                integral_output: match kind {
                    ControllerKind::Pd => None,
                    ControllerKind::Tacit => {
                        Some(config.controller.integral == IntegralMode::Output)
                    }
                },
                target_center: config.target.center,
                target_amplitude: config.target.amplitude,
                target_frequency: config.target.frequency,
            },
            config.sim.control_period,
            config.timing().steps(),
        )
        .unwrap();

        let world = World::new();
        let mut ode = OdeArm::new(&world, &arm, &settings).unwrap();
        let mut ctrl = config.controller(kind);
        driver::run(
            &mut ode,
            &mut ctrl,
            &config.target,
            &Kinematics::new(arm.lengths()),
            &config.timing(),
            &mut (),
        )
        .unwrap();
        let mut theta = [0.0; 3];
        ode.angles(&mut theta);
        for i in 0..3 {
            assert_eq!(
                theta[i].to_bits(),
                c_final[i].to_bits(),
                "{kind:?} joint {i}: Rust {} vs C {}",
                theta[i],
                c_final[i]
            );
        }
    }
}

/// ODE's message handler reaches the `log` facade.
#[test]
fn ode_messages_reach_the_log() {
    use std::sync::Mutex;
    struct Capture(Mutex<Vec<String>>);
    impl log::Log for Capture {
        fn enabled(&self, _: &log::Metadata<'_>) -> bool {
            true
        }
        fn log(&self, r: &log::Record<'_>) {
            self.0
                .lock()
                .unwrap()
                .push(format!("{} {}", r.level(), r.args()));
        }
        fn flush(&self) {}
    }
    static CAPTURE: Capture = Capture(Mutex::new(Vec::new()));
    log::set_logger(&CAPTURE).unwrap();
    log::set_max_level(log::LevelFilter::Trace);
    tacit_reach::ode::send_message(42, "hello from a test, 100% routed");
    let seen = CAPTURE.0.lock().unwrap().clone();
    assert!(
        seen.iter()
            .any(|m| m == "WARN ODE message 42: hello from a test, 100% routed"),
        "{seen:?}"
    );
}
