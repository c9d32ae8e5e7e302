//! OpenSim interoperability, checked with OpenSim itself (the `opensim`
//! Python package, 4.x, installed into `target/tmp/opensim-venv` when
//! missing; tests/common/python.rs): the model of `reach model export
//! --format osim` holds the arm with the rigid engine's gravity torques
//! and replays a rigid-engine run open loop in Simbody, a fourth engine
//! independent of ours, ODE and MuJoCo; the motion file of `--format mot`
//! reads back in OpenSim's own readers.

mod common;

use std::path::{Path, PathBuf};

use tacit_reach::config::laws::Law;
use tacit_reach::config::{osim, Config};
use tacit_reach::sim::engine::{EngineKind, Integrator, PlanarChain};
use tacit_reach::sim::series::Series;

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
    for preset in ["paper", "table1-level"] {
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
/// table1-level, whose difference grows about fourfold every 0.25 s.
/// The tolerances are about ten times those: 1e-11 and 1e-8 rad.
#[test]
fn the_osim_replays_a_rigid_engine_rk4_run_in_opensim() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/opensim_replay.py");
    for (preset, tolerance) in [("paper", 1e-11), ("table1-level", 1e-8)] {
        let mut c = Config::preset(preset).unwrap().into_inner();
        c.sim.duration = 2.0;
        c.sim.control_period = 0.25e-3;
        c.sim.substeps = 1;
        c.sim.integrator = Integrator::Rk4;
        let model = dir.path().join("arm.osim");
        let csv = dir.path().join("run.csv");
        std::fs::write(&model, osim::export(&c).unwrap()).unwrap();
        common::run_to(&c, Law::TACIT, EngineKind::Rigid, Some(&csv)).unwrap();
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

/// `reach model export --format mot --series RUN.csv` reads back in
/// OpenSim's readers: `TimeSeriesTable` gives the columns `theta1..3` and
/// `theta1_moment..3`, a row per series row, the series' times and its
/// angles in degrees (`inDegrees` yes); `Storage`, converted to radians by
/// the exported model (as OpenSim's tools do), gives the series' radians
/// and torques. To 1e-12 relative: the degrees are a rounding away from
/// the radians, and each number is printed to read back to its double.
#[test]
fn reach_model_export_mot_reads_back_in_opensim() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for args in [
        &["run", "--duration", "2", "--out", "run.csv"][..],
        &["model", "export", "--format", "osim", "--out", "arm.osim"],
        &[
            "model", "export", "--format", "mot", "--series", "run.csv", "--out", "run.mot",
        ],
    ] {
        common::ok(&common::reach_in(args, d));
    }
    let script = "import sys, json, opensim as osim\n\
        osim.Logger.setLevelString('Warn')\n\
        t = osim.TimeSeriesTable(sys.argv[1])\n\
        cols = list(t.getColumnLabels())\n\
        table = [list(t.getIndependentColumn())] + [list(t.getDependentColumn(c).to_numpy()) for c in cols]\n\
        s = osim.Storage(sys.argv[1])\n\
        m = osim.Model(sys.argv[2]); m.initSystem()\n\
        m.getSimbodyEngine().convertDegreesToRadians(s)\n\
        def column(c):\n    a = osim.ArrayDouble(); s.getDataColumn(c, a); return [a.get(i) for i in range(a.getSize())]\n\
        print(json.dumps({'cols': cols, 'in_degrees': t.getTableMetaDataString('inDegrees'), \
            'name': s.getName(), 'table': table, 'storage': [column(c) for c in cols]}))\n";
    let (mot, model) = (d.join("run.mot"), d.join("arm.osim"));
    let argv: Vec<&std::ffi::OsStr> = vec![
        "-c".as_ref(),
        script.as_ref(),
        mot.as_os_str(),
        model.as_os_str(),
    ];
    let v: serde_json::Value =
        serde_json::from_str(&common::python::stdout(&python, &argv)).unwrap();
    let cols: Vec<&str> = v["cols"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(
        cols,
        [
            "theta1",
            "theta2",
            "theta3",
            "theta1_moment",
            "theta2_moment",
            "theta3_moment"
        ]
    );
    assert_eq!(v["in_degrees"], "yes");
    assert_eq!(v["name"], "run");
    let series = Series::read(&d.join("run.csv")).unwrap();
    assert_eq!(series.len(), 2000);
    let floats = |x: &serde_json::Value| -> Vec<f64> {
        x.as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_f64().unwrap())
            .collect()
    };
    let close = |what: &str, got: &[f64], want: &[f64]| {
        assert_eq!(got.len(), want.len(), "{what}: the row count");
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-12 * w.abs().max(1.0),
                "{what}, row {k}: OpenSim read {g}, the series has {w}"
            );
        }
    };
    let table = v["table"].as_array().unwrap();
    let storage = v["storage"].as_array().unwrap();
    close("time", &floats(&table[0]), &series.t);
    for j in 0..3 {
        let degrees: Vec<f64> = series.theta[j].iter().map(|r| r.to_degrees()).collect();
        close(cols[j], &floats(&table[1 + j]), &degrees);
        close(cols[j], &floats(&storage[j]), &series.theta[j]);
        close(cols[3 + j], &floats(&table[4 + j]), &series.tau[j]);
        close(cols[3 + j], &floats(&storage[3 + j]), &series.tau[j]);
    }
}

/// What --format mot cannot take is refused with status 2, naming the
/// flag: no --series, a --series with a model format, a series of another
/// arm than the configuration's; the model of --format osim is written.
#[test]
fn reach_model_export_refuses_a_motion_without_its_series() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::ok(&common::reach_in(
        &["run", "--duration", "0.1", "--out", "run.csv"],
        d,
    ));
    let one_joint = [
        "--set",
        "arm.segments=[{name=\"a\",length=0.3,mass=1,inertia=0.01,com_fraction=0.5}]",
        "--set",
        "arm.initial_angles_deg=[0]",
        "--set",
        "controller.a=[1]",
        "--set",
        "controller.b=[1]",
        "--set",
        "controller.c=[1]",
    ];
    let mut mismatch = vec!["model", "export", "--format", "mot", "--series", "run.csv"];
    mismatch.extend(one_joint);
    for (args, needle) in [
        (vec!["model", "export", "--format", "mot"], "--series"),
        (
            vec!["model", "export", "--format", "osim", "--series", "run.csv"],
            "--series",
        ),
        (mismatch, "--series: run.csv has 3 joints"),
        (
            vec!["model", "export", "--format", "mot", "--series", "none.csv"],
            "none.csv",
        ),
    ] {
        let o = common::reach_in(&args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", common::text(&o));
        assert!(
            common::stderr(&o).contains(needle),
            "{args:?}: {}",
            common::stderr(&o)
        );
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    let o = common::reach_in(&["model", "export", "--format", "osim"], d);
    common::ok(&o);
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        osim::export(&Config::paper()).unwrap()
    );
}
