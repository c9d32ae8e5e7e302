//! The pure-Rust rigid engine: analytic checks, energy behaviour of
//! its integrators, and cross-validation against ODE on the paper's run.

mod common;

use approx::assert_abs_diff_eq;
use nalgebra::DMatrix;
use proptest::prelude::*;

use ode::World;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::engine::{Engine, Integrator, OdeArm, PlanarChain, RigidArm};
use tacit_reach::sim::model::{Arm, ArmConfig, Segment};
use tacit_reach::study::xval::{self, Tolerances};

const G: f64 = 9.81;
const GRAVITY: [f64; 2] = [0.0, -G];

fn paper_arm() -> Arm {
    Arm::new(ArmConfig::paper()).unwrap()
}

/// An arm of the given (length, mass, inertia, com fraction) segments,
/// unscaled, initially at `angles_deg`.
fn arm_of(segments: &[(f64, f64, f64, f64)], angles_deg: &[f64]) -> Arm {
    Arm::new(ArmConfig {
        segments: segments
            .iter()
            .enumerate()
            .map(|(i, &(length, mass, inertia, com_fraction))| Segment {
                name: format!("s{i}"),
                length,
                mass,
                inertia,
                com_fraction,
            })
            .collect(),
        mass_scale: 1.0,
        inertia_scale: 1.0,
        initial_angles_deg: angles_deg.to_vec(),
    })
    .unwrap()
}

/// Times (s) of the upward zero crossings of a sampled signal, linearly
/// interpolated.
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    (1..x.len())
        .filter(|&k| x[k - 1] < 0.0 && x[k] >= 0.0)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]))
        .collect()
}

#[test]
fn single_pendulum_small_angle_period() {
    // The paper's upper arm alone: l = 0.31 m, m = 0.579 kg, I = 0.0141 kg m^2,
    // centre of mass at d = 0.155 m.
    let (l, m, i_com, f) = (0.31, 1.93 * 0.3, 0.0141, 0.5);
    let arm = arm_of(&[(l, m, i_com, f)], &[0.0]);
    let d = f * l;
    let i_pivot = i_com + m * d * d;
    let amplitude: f64 = 0.01; // rad
    let t0 = std::f64::consts::TAU * (i_pivot / (m * G * d)).sqrt();
    // The finite-amplitude correction, 1 + amplitude^2 / 16 (6.25e-6 here).
    let expect = t0 * (1.0 + amplitude * amplitude / 16.0);
    for integrator in [Integrator::Sie, Integrator::Rk4] {
        let mut e = RigidArm::new(&arm, GRAVITY, integrator).unwrap();
        // Released at rest at -amplitude: the first upward crossing comes a
        // quarter period later.
        e.set_state(&[-amplitude], &[0.0]);
        let h = 1e-3;
        let steps = (10.5 * t0 / h) as usize;
        let (mut ts, mut xs) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
        let mut q = [0.0];
        for k in 0..steps {
            e.angles(&mut q);
            ts.push(k as f64 * h);
            xs.push(q[0]);
            e.step(&[0.0], h).unwrap();
        }
        let c = upward_crossings(&ts, &xs);
        assert!(c.len() >= 10, "{} crossings", c.len());
        let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
        let rel = (period - expect).abs() / expect;
        eprintln!("{integrator}: period {period} s, expected {expect} s, rel {rel:e}");
        // SIE's own period error is about (omega h)^2 / 24 = 1.3e-6 here.
        assert!(
            rel < 1e-5,
            "{integrator}: period {period} s against {expect} s (rel {rel:e})"
        );
    }
}

#[test]
fn two_link_mass_matrix_is_the_closed_form() {
    let (l1, m1, i1, f1) = (0.31, 0.579, 0.0141, 0.5);
    let (l2, m2, i2, f2) = (0.27, 0.396, 0.0120, 0.3);
    let arm = arm_of(&[(l1, m1, i1, f1), (l2, m2, i2, f2)], &[0.0, 0.0]);
    let (d1, d2) = (f1 * l1, f2 * l2);
    let mut chain = PlanarChain::new(&arm, GRAVITY).unwrap();
    let mut m = DMatrix::zeros(2, 2);
    for q in [[0.0, 0.0], [0.3, 1.2], [-2.0, -0.7], [1.0, 3.0]] {
        chain.mass_matrix(&q, &mut m);
        let c2 = q[1].cos();
        let m11 = i1 + i2 + m1 * d1 * d1 + m2 * (l1 * l1 + d2 * d2 + 2.0 * l1 * d2 * c2);
        let m12 = i2 + m2 * (d2 * d2 + l1 * d2 * c2);
        let m22 = i2 + m2 * d2 * d2;
        assert_abs_diff_eq!(m[(0, 0)], m11, epsilon = 1e-14);
        assert_abs_diff_eq!(m[(0, 1)], m12, epsilon = 1e-14);
        assert_abs_diff_eq!(m[(1, 0)], m12, epsilon = 1e-14);
        assert_abs_diff_eq!(m[(1, 1)], m22, epsilon = 1e-14);
    }
}

/// Gravity torques by moments: joint i carries the weight of every segment
/// k >= i, tau_i = sum_k m_k g (x_ck - x_joint_i) for gravity along -y.
fn gravity_torque_by_moments(arm: &Arm, q: &[f64]) -> Vec<f64> {
    let geo = arm.geometry(q);
    (0..arm.len())
        .map(|i| {
            (i..arm.len())
                .map(|k| arm.masses()[k] * G * (geo.coms[k][0] - geo.joints[i][0]))
                .sum()
        })
        .collect()
}

#[test]
fn static_gravity_torque_of_a_posture() {
    let arm = paper_arm();
    let mut chain = PlanarChain::new(&arm, GRAVITY).unwrap();
    let mut tau = [0.0; 3];
    // The initial posture (0, 90, 0) deg: upper arm hanging, forearm and hand
    // forward. The elbow sits below the shoulder, so both carry the same moment.
    let q0 = arm.initial_angles().to_vec();
    chain.inverse_dynamics(&q0, &[0.0; 3], &[0.0; 3], &mut tau);
    let (m2, m3) = (1.32 * 0.3, 0.35 * 0.3);
    let wrist = m3 * G * 0.05;
    let elbow = G * (m2 * 0.135 + m3 * (0.27 + 0.05));
    assert_abs_diff_eq!(tau[2], wrist, epsilon = 1e-12);
    assert_abs_diff_eq!(tau[1], elbow, epsilon = 1e-12);
    assert_abs_diff_eq!(tau[0], elbow, epsilon = 1e-12);
    // Any posture against the moment sums.
    for q in [[0.4, 0.9, -0.5], [-1.2, 2.0, 1.0], [3.0, -0.3, 0.2]] {
        chain.inverse_dynamics(&q, &[0.0; 3], &[0.0; 3], &mut tau);
        let expect = gravity_torque_by_moments(&arm, &q);
        let mut g = [0.0; 3];
        chain.gravity_torque(&q, &mut g);
        for i in 0..3 {
            assert_abs_diff_eq!(tau[i], expect[i], epsilon = 1e-12);
            assert_abs_diff_eq!(g[i], expect[i], epsilon = 1e-12);
        }
    }
}

#[test]
fn holding_the_gravity_torque_keeps_the_arm_still() {
    // A posture away from any symmetry, on both engines: the rigid engine's
    // gravity torque must hold ODE's arm too.
    let mut cfg = ArmConfig::paper();
    cfg.initial_angles_deg = vec![30.0, 60.0, -45.0];
    let arm = Arm::new(cfg).unwrap();
    let q0 = arm.initial_angles().to_vec();
    let mut hold = [0.0; 3];
    PlanarChain::new(&arm, GRAVITY)
        .unwrap()
        .gravity_torque(&q0, &mut hold);
    let (mut q, mut w) = ([0.0; 3], [0.0; 3]);

    for integrator in [Integrator::Sie, Integrator::Rk4] {
        let mut rigid = RigidArm::new(&arm, GRAVITY, integrator).unwrap();
        for _ in 0..1000 {
            rigid.step(&hold, 1e-3).unwrap();
        }
        rigid.angles(&mut q);
        rigid.rates(&mut w);
        for i in 0..3 {
            assert_abs_diff_eq!(q[i], q0[i], epsilon = 1e-12);
            assert_abs_diff_eq!(w[i], 0.0, epsilon = 1e-12);
        }
    }

    let world = World::new().unwrap();
    let settings = Config::paper().ode_settings();
    let mut ode = OdeArm::new(&world, &arm, &settings).unwrap();
    for _ in 0..1000 {
        ode.step(&hold, 1e-3).unwrap();
    }
    ode.angles(&mut q);
    ode.rates(&mut w);
    for i in 0..3 {
        assert_abs_diff_eq!(q[i], q0[i], epsilon = 1e-9);
        assert_abs_diff_eq!(w[i], 0.0, epsilon = 1e-9);
    }
    // Without it, the arm falls.
    let world = World::new().unwrap();
    let mut ode = OdeArm::new(&world, &arm, &settings).unwrap();
    for _ in 0..100 {
        ode.step(&[0.0; 3], 1e-3).unwrap();
    }
    ode.angles(&mut q);
    assert!((q[0] - q0[0]).abs() > 1e-3, "{q:?}");
}

fn state_strategy(n: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        proptest::collection::vec(-std::f64::consts::PI..std::f64::consts::PI, n),
        proptest::collection::vec(-10.0..10.0f64, n),
        proptest::collection::vec(-5.0..5.0f64, n),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn inverse_dynamics_of_forward_dynamics_is_the_torque(
        (q, qd, tau) in state_strategy(3)
    ) {
        let mut chain = PlanarChain::new(&paper_arm(), GRAVITY).unwrap();
        let mut qdd = [0.0; 3];
        chain.forward_dynamics(&q, &qd, &tau, &mut qdd).unwrap();
        let mut back = [0.0; 3];
        chain.inverse_dynamics(&q, &qd, &qdd, &mut back);
        for i in 0..3 {
            prop_assert!((back[i] - tau[i]).abs() < 1e-9, "{back:?} vs {tau:?}");
        }
    }

    #[test]
    fn inverse_of_forward_on_a_long_chain((q, qd, tau) in state_strategy(7)) {
        let segs: Vec<_> = (0..7)
            .map(|i| (0.1 + 0.03 * i as f64, 0.2 + 0.1 * i as f64, 0.002 + 0.001 * i as f64, 0.2 + 0.1 * i as f64))
            .collect();
        let arm = arm_of(&segs, &[0.0; 7]);
        let mut chain = PlanarChain::new(&arm, [0.7, -9.81]).unwrap();
        let mut qdd = [0.0; 7];
        chain.forward_dynamics(&q, &qd, &tau, &mut qdd).unwrap();
        let mut back = [0.0; 7];
        chain.inverse_dynamics(&q, &qd, &qdd, &mut back);
        for i in 0..7 {
            prop_assert!((back[i] - tau[i]).abs() < 1e-8, "{back:?} vs {tau:?}");
        }
    }
}

/// Runs the paper's arm without torque for `duration` s at steps of `h` s
/// from `angles_deg` at rest, and returns the largest |E(t) - E(0)| over the
/// first and over the second half of the run, relative to the energy of the
/// motion E(0) - E_min (E_min the potential energy hanging straight down).
fn free_swing_error(integrator: Integrator, angles_deg: &[f64], duration: f64, h: f64) -> [f64; 2] {
    let mut cfg = ArmConfig::paper();
    cfg.initial_angles_deg = angles_deg.to_vec();
    let arm = Arm::new(cfg).unwrap();
    let mut e = RigidArm::new(&arm, GRAVITY, integrator).unwrap();
    let e_min = e.chain().energy(&[0.0; 3], &[0.0; 3]).total();
    let e0 = e.energy().total();
    let scale = e0 - e_min;
    assert!(scale > 0.1, "{scale}");
    let mut err = [0.0_f64; 2];
    let mut kinetic_max: f64 = 0.0;
    let steps = (duration / h).round() as usize;
    for k in 0..steps {
        e.step(&[0.0; 3], h).unwrap();
        let en = e.energy();
        kinetic_max = kinetic_max.max(en.kinetic);
        let half = usize::from(2 * k >= steps);
        err[half] = err[half].max((en.total() - e0).abs());
    }
    // The swing is real: most of the available energy became motion.
    assert!(kinetic_max > 0.5 * scale, "{kinetic_max} of {scale}");
    err.map(|x| x / scale)
}

/// The paper's initial posture released: the arm falls and swings as a
/// (chaotic) triple pendulum.
const RELEASED: [f64; 3] = [0.0, 90.0, 0.0];

#[test]
fn rk4_conserves_energy_without_torque() {
    // Measured: 4.6e-10 (7e-10 over 200 s). Bound: 1e-8.
    let [a, b] = free_swing_error(Integrator::Rk4, &RELEASED, 10.0, 1e-3);
    let drift = a.max(b);
    eprintln!("RK4 relative energy drift over 10 s at 1 ms: {drift:e}");
    assert!(drift < 1e-8, "RK4 relative energy drift {drift:e}");
}

#[test]
fn semi_implicit_euler_energy_stays_bounded() {
    // Measured: 6.6e-3 over 10 s at 1 ms. Semi-implicit Euler on (q, qd) is
    // not symplectic when M depends on q: its energy error is first order in
    // h and creeps (1.5e-2 at 20 s, 0.26 at 200 s on this chaotic swing), so
    // the bound holds over the stated 10 s.
    let [a, b] = free_swing_error(Integrator::Sie, &RELEASED, 10.0, 1e-3);
    let err = a.max(b);
    eprintln!("SIE relative energy error over 10 s at 1 ms: {err:e}");
    assert!(err < 2e-2, "SIE relative energy error {err:e}");

    // On a regular (small, non-chaotic) swing the error is a first-order
    // discretisation effect: halving h halves it, and it hardly grows from
    // the first 5 s to the next (measured 3.1e-3, then 4.0e-3 at 1 ms).
    let swing = [20.0, 20.0, 20.0];
    let coarse = free_swing_error(Integrator::Sie, &swing, 10.0, 1e-3);
    let fine = free_swing_error(Integrator::Sie, &swing, 10.0, 5e-4);
    eprintln!("SIE regular swing: 1 ms {coarse:?}, 0.5 ms {fine:?}");
    assert!(coarse[0] < 5e-3 && coarse[1] < 5e-3, "{coarse:?}");
    assert!(coarse[1] < 1.5 * coarse[0], "{coarse:?}");
    for half in 0..2 {
        let ratio = coarse[half] / fine[half];
        assert!(
            (1.8..2.2).contains(&ratio),
            "ratio {ratio} ({coarse:?} vs {fine:?})"
        );
    }
}

fn xval_paper(controller: Law) {
    let config = Config::preset("paper").unwrap();
    assert_eq!(config.sim.integrator, Integrator::Sie);
    let c = xval::compare(&config, controller).unwrap();
    eprint!("{}", c.format(&Tolerances::default()));
    assert_eq!(c.endpoint.count, 60_000);
    assert_eq!(c.energy.count, 30);
    assert!(
        c.endpoint.max <= 1e-4,
        "endpoint max difference {:e} m",
        c.endpoint.max
    );
    assert!(
        c.energy.max <= 1e-3,
        "energy max relative difference {:e}",
        c.energy.max
    );
    assert!(
        c.exceeded(&Tolerances::default()).is_empty(),
        "{:?}",
        c.exceeded(&Tolerances::default())
    );
}

#[test]
fn xval_sie_matches_ode_over_the_paper_run_pd() {
    xval_paper(Law::PD);
}

#[test]
fn xval_sie_matches_ode_over_the_paper_run_tacit() {
    xval_paper(Law::TACIT);
}

/// The plain-C floor of the benchmarks (`ode/csrc/rigid_floor.c`) is the
/// same algorithm: over 10 s of the paper's tacit run it ends where the rigid
/// engine does, to the round-off of their different sines and cosines.
#[test]
fn the_c_floor_follows_the_rigid_engine() {
    let config = Config::load_preset("paper", None, &["sim.duration=10".into()]).unwrap();
    let arm = config.arm().unwrap();
    // The paper preset's integral is the feedback's.
    let run = common::floor_run(&config);
    let timing = config.timing();
    let c = ode::rigid_floor::run(&run, timing.control_period, timing.steps()).unwrap();
    let mut engine = RigidArm::new(&arm, config.world.gravity, Integrator::Sie).unwrap();
    let mut ctrl = config.controller(Law::TACIT);
    let kin = tacit_reach::sim::kinematics::Kinematics::new(arm.lengths());
    tacit_reach::sim::driver::run(
        &mut engine,
        &mut ctrl,
        &config.target,
        &kin,
        &timing,
        &mut (),
    )
    .unwrap();
    let (mut q, mut w) = ([0.0; 3], [0.0; 3]);
    engine.angles(&mut q);
    engine.rates(&mut w);
    for j in 0..3 {
        assert_abs_diff_eq!(c[j], q[j], epsilon = 1e-10);
        assert_abs_diff_eq!(c[3 + j], w[j], epsilon = 1e-9);
    }
}
