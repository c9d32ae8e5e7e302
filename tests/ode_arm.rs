//! The arm built in ODE: its mechanical energy without torque, and the arm
//! through the safe wrapper checked bit for bit against the same chain and
//! the same experiment loop written in C over ODE's API (`ode::reference`).

mod common;

use common::reference_params;
use ode::reference::{run_chain, VALUES_PER_JOINT};
use ode::{set_random_seed, OdeError, World};
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::engine::{Engine, OdeArm, OdeSettings, Stepper};
use tacit_reach::sim::model::Arm;

const G: f64 = 9.81;

fn mechanical_energy(world_bodies: &[ode::Body<'_>]) -> f64 {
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
    let world = World::new().unwrap();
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
    let _turn = (stepper == Stepper::Quick).then(ode::quick_step_run);
    set_random_seed(0).unwrap();
    let reference = run_chain(&reference_params(&arm, &settings), dt, substeps, &tau).unwrap();

    set_random_seed(0).unwrap();
    let world = World::new().unwrap();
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
    let p = ode::reference::ChainParams {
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

/// The whole experiment loop in C (arm, eq. 1, target) and the Rust driver
/// over the safe wrapper end on the same bits: the benchmark baseline computes
/// exactly what the Rust path computes.
#[test]
fn c_controller_loop_matches_rust_driver() {
    use ode::reference::{run_controlled, ControllerParams};
    use tacit_reach::sim::control::IntegralMode;
    use tacit_reach::sim::driver;
    use tacit_reach::sim::kinematics::Kinematics;

    let config = Config::load(None, &["sim.duration=5".into()]).unwrap();
    let arm = config.arm().unwrap();
    let gains = config.gains();
    for kind in [Law::PD, Law::TACIT] {
        let settings = config.ode_settings();
        let c_final = run_controlled(
            &reference_params(&arm, &settings),
            &ControllerParams {
                k: gains.k,
                a: &gains.a,
                b: &gains.b,
                c: &gains.c,
                neutral: &gains.neutral,
                integral_output: (kind == Law::TACIT)
                    .then_some(config.controller.integral == IntegralMode::Output),
                target_center: config.target.center,
                target_amplitude: config.target.amplitude,
                target_frequency: config.target.frequency,
            },
            config.sim.control_period,
            config.timing().steps(),
        )
        .unwrap();

        let world = World::new().unwrap();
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
