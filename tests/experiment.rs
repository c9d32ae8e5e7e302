//! The experiment end to end on ODE: the arm's masses, centres of mass and
//! signs against a hand computation, and the paper run.

mod common;

use ode::World;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;

use tacit_reach::sim::engine::{Engine, EngineKind, OdeArm};

/// Holding torques of the paper's arm in its initial posture (0, 90, 0) deg,
/// computed by hand. Masses 0.3 x (1.93, 1.32, 0.35) = (0.579, 0.396, 0.105) kg;
/// centres of mass at mid-segment: upper arm (0, -0.155), forearm
/// (0.135, -0.31), hand (0.27 + 0.05, -0.31) m; joints at (0, 0), (0, -0.31),
/// (0.27, -0.31). Joint j must cancel the gravity moment of every segment
/// beyond it: tau_j = g sum_{i >= j} m_i (x_com_i - x_joint_j).
fn hand_computed_holding_torque() -> [f64; 3] {
    let g = 9.81;
    let tau3 = g * 0.105 * 0.05;
    let tau2 = g * (0.396 * 0.135 + 0.105 * 0.32);
    let tau1 = g * (0.579 * 0.0 + 0.396 * 0.135 + 0.105 * 0.32);
    [tau1, tau2, tau3]
}

fn max_angle_change(torque: [f64; 3], seconds: f64) -> f64 {
    let config = Config::paper();
    let arm = config.arm().unwrap();
    let world = World::new().unwrap();
    let mut ode = OdeArm::new(&world, &arm, &config.ode_settings()).unwrap();
    let mut theta = [0.0; 3];
    let mut worst: f64 = 0.0;
    let steps = (seconds / 1e-3) as usize;
    for _ in 0..steps {
        ode.step(&torque, 1e-3).unwrap();
        ode.angles(&mut theta);
        for (t, t0) in theta.iter().zip(arm.initial_angles()) {
            worst = worst.max((t - t0).abs());
        }
    }
    worst
}

#[test]
fn static_gravity_torque_holds_the_arm_still() {
    let held = max_angle_change(hand_computed_holding_torque(), 2.0);
    assert!(held < 1e-6, "arm moved {held} rad under the holding torque");
    // Without the torque (or with a wrong sign) the arm falls: the test can fail.
    let fallen = max_angle_change([0.0; 3], 2.0);
    assert!(fallen > 0.1, "arm moved only {fallen} rad without torque");
    let [a, b, c] = hand_computed_holding_torque();
    let wrong = max_angle_change([-a, -b, -c], 0.5);
    assert!(
        wrong > 0.1,
        "arm moved only {wrong} rad under reversed torque"
    );
}

#[test]
fn the_paper_run_completes_and_tacit_tracks_better() {
    let config = Config::paper();
    let pd = common::run_to(&config, Law::PD, EngineKind::Ode, None).unwrap();
    let tacit = common::run_to(&config, Law::TACIT, EngineKind::Ode, None).unwrap();
    assert_eq!(pd.cycles.len(), 30);
    assert_eq!(tacit.cycles.len(), 30);
    let (p, t) = (pd.last_cycle().unwrap(), tacit.last_cycle().unwrap());
    assert!((p.t_end - 60.0).abs() < 1e-9);
    assert!(
        t.rms_error_m < p.rms_error_m,
        "tacit RMS error {} m is not below PD's {} m",
        t.rms_error_m,
        p.rms_error_m
    );
    for c in pd.cycles.iter().chain(&tacit.cycles) {
        assert!(c.energy_j.is_finite() && c.energy_j > 0.0);
        assert!(c.work_pos_j <= c.work_abs_j);
        approx::assert_relative_eq!(
            c.energy_j,
            std::f64::consts::TAU * c.work_abs_j,
            max_relative = 1e-12
        );
    }
}

#[test]
fn divergence_stops_with_step_and_time() {
    // A stiff field with a coarse step makes the explicit control loop unstable.
    let config = Config::load(
        None,
        &[
            "controller.k=1e7".into(),
            "sim.control_period=0.01".into(),
            "sim.duration=20".into(),
        ],
    )
    .unwrap();
    let err = common::run_to(&config, Law::PD, EngineKind::Ode, None).unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("diverged at step"), "{msg}");
    assert!(msg.contains("t = "), "{msg}");
}

/// Sampling every physics step changes what is measured, never the motion:
/// the control-step rows of a physics-sampled series are the control-sampled
/// series, the rows between hold the period's torque, and with one sub-step
/// the two samplings are the same run.
#[test]
fn sampling_every_physics_step_measures_the_same_motion_finer() {
    use tacit_reach::sim::driver::Sampling;
    use tacit_reach::sim::series::Series;
    // The first pass's calibrated gains (table1-level): stable at a
    // 20-ms control period.
    let record = |sampling: Sampling, period: f64, substeps: u32| {
        let mut c = Config::preset("table1-level").unwrap().into_inner();
        c.sim.duration = 4.0;
        c.sim.control_period = period;
        c.sim.substeps = substeps;
        c.sim.sampling = sampling;
        let mut s = Series::with_capacity(3, c.timing().samples());
        let r = common::run_observed(&c, Law::TACIT, EngineKind::Rigid, &mut s).unwrap();
        (s, r)
    };
    let (coarse, rc) = record(Sampling::Control, 0.02, 20);
    let (fine, rf) = record(Sampling::Physics, 0.02, 20);
    assert_eq!(coarse.len(), 200);
    assert_eq!(fine.len(), 4000);
    for k in 0..coarse.len() {
        let i = 20 * k;
        assert_eq!(fine.theta[1][i], coarse.theta[1][k], "row {k}");
        assert_eq!(fine.tau[0][i], coarse.tau[0][k]);
        assert!((fine.t[i] - coarse.t[k]).abs() < 1e-12);
        for j in 1..20 {
            assert_eq!(
                fine.tau[0][i + j],
                coarse.tau[0][k],
                "torque held at {}",
                i + j
            );
        }
    }
    assert!((fine.t[1] - 0.001).abs() < 1e-15);
    // Two cycles each; the energies differ (the rectangle rule on the 20-ms
    // grid against the 1-ms one), the paths do not.
    assert_eq!((rc.cycles.len(), rf.cycles.len()), (2, 2));
    assert_ne!(rc.cycles[1].energy_j, rf.cycles[1].energy_j);
    assert!(
        (rc.cycles[1].vertical_displacement_m - rf.cycles[1].vertical_displacement_m).abs() < 0.01
    );
    // One sub-step: the same run, bit for bit.
    let (a, ra) = record(Sampling::Control, 0.001, 1);
    let (b, rb) = record(Sampling::Physics, 0.001, 1);
    assert_eq!(a, b);
    assert_eq!(
        serde_json::to_string(&ra.cycles).unwrap(),
        serde_json::to_string(&rb.cycles).unwrap()
    );
}
