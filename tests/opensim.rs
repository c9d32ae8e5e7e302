//! OpenSim interoperability, checked with OpenSim itself (the `opensim`
//! Python package, 4.x, installed into `target/tmp/opensim-venv` when
//! missing; tests/common/python.rs): the model of `reach model export
//! --format osim` holds the arm with the rigid engine's gravity torques
//! and replays a rigid-engine run open loop in Simbody, a fourth engine
//! independent of ours, ODE and MuJoCo.

mod common;

use std::path::{Path, PathBuf};

use tacit_reach::config::{osim, Config};
use tacit_reach::sim::control::ControllerKind;
use tacit_reach::sim::engine::{EngineKind, Integrator, PlanarChain};

/// A Python with the `opensim` package.
fn opensim_python() -> Option<PathBuf> {
    common::python::with_package("opensim", "opensim")
}

/// The numbers a Python script printed, separated by white space.
fn numbers(python: &Path, script: &str, args: &[&Path]) -> Vec<f64> {
    let mut argv: Vec<&std::ffi::OsStr> = vec!["-c".as_ref(), script.as_ref()];
    argv.extend(args.iter().map(|p| p.as_os_str()));
    common::python::stdout(python, &argv)
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect()
}

/// The static case. At rest, OpenSim's inverse dynamics (the generalized
/// forces that hold the arm still, `InverseDynamicsSolver` at zero
/// acceleration) is the rigid engine's gravity torque g(q), its
/// accelerations under no torque are the rigid engine's forward dynamics,
/// its fingertip marker is where our kinematics puts the fingertip and its
/// total mass is the arm's: the masses, centres of mass, frames, signs and
/// gravity are the same. At the initial postures of both presets and two
/// others, to 1e-12 (N m, rad/s^2, m, kg): both evaluate the same
/// mechanics in double precision, so only rounding parts them (measured:
/// 1.8e-14 at worst, on accelerations of tens of rad/s^2).
#[test]
fn opensim_holds_the_arm_with_the_rigid_engine_s_gravity_torques() {
    let Some(python) = opensim_python() else {
        return;
    };
    let script = "import sys, opensim as osim\n\
        osim.Logger.setLevelString('Warn')\n\
        m = osim.Model(sys.argv[1])\n\
        s = m.initSystem()\n\
        n = m.getNumCoordinates()\n\
        q = [m.getCoordinateSet().get(i).getValue(s) for i in range(n)]\n\
        m.realizeAcceleration(s)\n\
        udot = s.getUDot()\n\
        hold = osim.InverseDynamicsSolver(m).solve(s, osim.Vector(n, 0.0))\n\
        tip = m.getMarkerSet().get('fingertip').getLocationInGround(s)\n\
        print(*(repr(x) for x in [*q, *(udot.get(i) for i in range(n)), \
            *(hold.get(i) for i in range(n)), *(tip.get(i) for i in range(3)), m.getTotalMass(s)]))\n";
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("arm.osim");
    let postures: [Option<[f64; 3]>; 3] =
        [None, Some([30.0, 45.0, -20.0]), Some([-60.0, 120.0, 170.0])];
    for preset in ["paper", "paper-calibrated"] {
        for posture in postures {
            let mut c = Config::preset(preset).unwrap().into_inner();
            if let Some(p) = posture {
                c.arm.initial_angles_deg = p.to_vec();
            }
            let arm = c.arm().unwrap();
            std::fs::write(&file, osim::export(&c).unwrap()).unwrap();
            let v = numbers(&python, script, &[&file]);
            let n = arm.len();
            assert_eq!(v.len(), 3 * n + 4, "{preset}: {v:?}");
            let q = arm.initial_angles();
            let mut chain = PlanarChain::new(&arm, c.world.gravity).unwrap();
            let mut g = vec![0.0; n];
            chain.gravity_torque(q, &mut g);
            let mut qdd = vec![0.0; n];
            chain
                .forward_dynamics(q, &vec![0.0; n], &vec![0.0; n], &mut qdd)
                .unwrap();
            let tip = tacit_reach::sim::kinematics::Kinematics::new(arm.lengths()).fingertip(q);
            let mass: f64 = arm.masses().iter().sum();
            let expect: Vec<f64> = [q, &qdd, &g, &[tip[0], tip[1], 0.0, mass]].concat();
            for (k, (got, e)) in v.iter().zip(&expect).enumerate() {
                assert!(
                    (got - e).abs() <= 1e-12,
                    "{preset} {posture:?}: value {k}: OpenSim {got}, ours {e}\n{v:?}\n{expect:?}"
                );
            }
        }
    }
}

/// The exported model, loaded in OpenSim, replays a rigid-engine run open
/// loop: the series of tacit learning on the rigid engine with RK4 at a
/// 0.25-ms control period (one physics step per period) for 2 s; its
/// torques applied in OpenSim by ideal coordinate actuators, held over
/// each period as the run held them, from the series' first state, and
/// integrated by Simbody's Runge-Kutta-Merson at accuracy 1e-9, restarted
/// at each period so that no step straddles a change of torque
/// (scripts/opensim_replay.py). The angles agree within a tolerance set
/// by what the two integrators leave (both fourth order at about this
/// step; OpenSim's error control and a finer cap on its steps change the
/// agreement by less than its own size) and by how fast the open loop
/// amplifies any difference (the torques are a closed loop's): measured
/// over the 2 s, 1.1e-12 rad for the paper preset and 1.4e-9 rad for
/// paper-calibrated, whose difference grows about fourfold every 0.25 s.
/// The tolerances are about ten times those: 1e-11 and 1e-8 rad.
#[test]
fn the_osim_replays_a_rigid_engine_rk4_run_in_opensim() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/opensim_replay.py");
    for (preset, tolerance) in [("paper", 1e-11), ("paper-calibrated", 1e-8)] {
        let mut c = Config::preset(preset).unwrap().into_inner();
        c.sim.duration = 2.0;
        c.sim.control_period = 0.25e-3;
        c.sim.substeps = 1;
        c.sim.integrator = Integrator::Rk4;
        let model = dir.path().join("arm.osim");
        let csv = dir.path().join("run.csv");
        std::fs::write(&model, osim::export(&c).unwrap()).unwrap();
        common::run_to(&c, ControllerKind::Tacit, EngineKind::Rigid, Some(&csv)).unwrap();
        let out = common::python::stdout(
            &python,
            &[
                script.as_os_str(),
                model.as_os_str(),
                csv.as_os_str(),
                "1e-9".as_ref(),
            ],
        );
        let worst: f64 = out.split_whitespace().next().unwrap().parse().unwrap();
        eprintln!("{preset}: OpenSim and the rigid engine differ by up to {out}");
        assert!(
            worst < tolerance,
            "{preset}: OpenSim differs by {worst} rad (at t, s: {out})"
        );
    }
}
