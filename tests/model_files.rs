//! Model files: the MatODE/odesim XML read and written (the paper arm
//! round-trips to the same arm and the same run, byte for byte; ODE's sign
//! convention is mapped to ours; what cannot be simulated is refused naming
//! the element), and MJCF written for MuJoCo.

mod common;

use tacit_reach::config::laws::Law;
use tacit_reach::config::matode::{export, import, MatodeError};
use tacit_reach::config::Config;
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::sim::series::Series;

fn series(config: &Config) -> Series {
    let mut s = Series::with_capacity(3, config.timing().samples());
    common::run_observed(config, Law::TACIT, EngineKind::Ode, &mut s).unwrap();
    s
}

#[test]
fn the_paper_arm_round_trips_to_the_same_arm_and_run() {
    for preset in ["paper", "table1-level"] {
        let mut config = Config::preset(preset).unwrap().into_inner();
        config.sim.duration = 2.0;
        let xml = export(&config).unwrap();
        let model = import(&xml).unwrap();
        let mut back = config.clone();
        model.apply(&mut back);
        back.validate().unwrap();
        // The same effective arm (the file holds scaled masses, so the
        // scales read back as 1).
        let (a, b) = (config.arm().unwrap(), back.arm().unwrap());
        assert_eq!(a.masses(), b.masses());
        assert_eq!(a.inertias(), b.inertias());
        assert_eq!(a.lengths(), b.lengths());
        assert_eq!(a.com_fractions(), b.com_fractions());
        assert_eq!(a.initial_angles(), b.initial_angles());
        assert_eq!(
            (back.world.gravity, back.world.erp, back.world.cfm),
            (config.world.gravity, config.world.erp, config.world.cfm)
        );
        // And the same run, bit for bit.
        assert_eq!(series(&config), series(&back), "{preset}");
        // Exporting the imported arm gives the same file.
        assert_eq!(export(&back).unwrap(), xml);
    }
}

/// A two-segment arm written by hand the other way round: anchor 1 on the
/// child, the axis along -z, the bodies defined along +x, the initial
/// condition in ODE's sign, K and D instead of ERP and CFM.
#[test]
fn signs_orientation_and_spring_damper_are_mapped_to_ours() {
    // The world's values as attributes, as some files write them.
    let xml = r#"<ode steptime="0.002" subsamplingfactor="2">
      <gravityY>-9.81</gravityY>
      <globalK>1e6</globalK><globalD>100</globalD>
      <object name="arm">
        <body name="upper"><mass>1</mass><IZZ>0.01</IZZ><CMX>0.15</CMX></body>
        <body name="lower"><mass>0.5</mass><IZZ>0.005</IZZ><CMX>0.1</CMX></body>
        <joint type="hinge" name="shoulder">
          <anchor1><body>world</body></anchor1>
          <anchor2><body>upper</body></anchor2>
          <axisX>0</axisX><axisZ>1</axisZ><motor><type>torque</type></motor>
        </joint>
        <joint type="hinge" name="elbow">
          <anchor1><body>lower</body></anchor1>
          <anchor2><body>upper</body><x>0.3</x></anchor2>
          <axisX>0</axisX><axisZ>-1</axisZ><motor><type>torque</type></motor>
        </joint>
        <tip><body>lower</body><x>0.25</x></tip>
      </object>
      <initialcondition>
        <joint><name>shoulder</name><angle>-0.5</angle></joint>
        <joint><name>elbow</name><angle>-0.25</angle></joint>
      </initialcondition>
    </ode>"#;
    let m = import(xml).unwrap();
    let s = &m.arm.segments;
    assert_eq!((s[0].length, s[1].length), (0.3, 0.25));
    approx::assert_relative_eq!(s[0].com_fraction, 0.5, epsilon = 1e-12);
    approx::assert_relative_eq!(s[1].com_fraction, 0.4, epsilon = 1e-12);
    // Along +x is 90 deg from our downward vertical; the shoulder's ODE
    // angle -0.5 rad (world relative to the upper arm about +z) is +0.5
    // rad of ours. The elbow's anchor 1 is the child (ODE's angle is then
    // the child relative to the parent) but its axis is -z: its -0.25 rad
    // is +0.25 rad of ours.
    let expect = [90.0 + 0.5f64.to_degrees(), 0.25f64.to_degrees()];
    for (a, e) in m.arm.initial_angles_deg.iter().zip(expect) {
        approx::assert_abs_diff_eq!(*a, e, epsilon = 1e-8);
    }
    let h = 0.001;
    approx::assert_relative_eq!(m.erp, h * 1e6 / (h * 1e6 + 100.0));
    approx::assert_relative_eq!(m.cfm, 1.0 / (h * 1e6 + 100.0));
    assert_eq!((m.control_period, m.substeps), (0.002, 2));
    assert_eq!(m.gravity, [0.0, -9.81]);
}

#[test]
fn what_cannot_be_simulated_is_refused_naming_the_element() {
    let good = export(&Config::paper()).unwrap();
    let cases: [(String, &str); 9] = [
        (
            good.replace("<axisZ>1.0</axisZ>", "<axisZ>0.0</axisZ>"),
            "joint[shoulder]/axis",
        ),
        (
            good.replacen("<axisX>0.0</axisX>", "<axisX>1.0</axisX>", 1),
            "not along z",
        ),
        (
            good.replacen("type=\"hinge\"", "type=\"ball\"", 1),
            "only hinge",
        ),
        (good.replace("</object>", "<geom/></object>"), "<geom>"),
        (
            good.replacen("<body>world</body>", "<body>hand</body>", 1),
            "chain",
        ),
        (
            good.replacen("<type>torque</type>", "<type>velocity</type>", 1),
            "motor/type",
        ),
        (
            good.replacen("<mass>0.579</mass>", "<mass>heavy</mass>", 1),
            "body[upper_arm]/mass",
        ),
        (
            good.replace("<gravityZ>0.0</gravityZ>", "<gravityZ>-9.81</gravityZ>"),
            "gravityZ",
        ),
        (
            good.replacen(
                "<lineardamping>0.0</lineardamping>",
                "<lineardamping>0.1</lineardamping>",
                1,
            ),
            "lineardamping",
        ),
    ];
    for (xml, needle) in cases {
        let e = import(&xml).unwrap_err();
        assert!(matches!(e, MatodeError::Model { .. }), "{e}");
        assert!(e.to_string().contains(needle), "{needle}: {e}");
    }
    assert!(matches!(import("<ode"), Err(MatodeError::Xml(_))));
    // A joint's type given as an element, as every other value can be.
    let slider = good.replacen(
        "<joint type=\"hinge\" name=\"wrist\">",
        "<joint name=\"wrist\"><type>slider</type>",
        1,
    );
    assert!(import(&slider)
        .unwrap_err()
        .to_string()
        .contains("only hinge"));
    for (from, to, needle) in [
        (
            "<mass>0.579</mass>",
            "<mass>-1</mass>",
            "body[upper_arm]/mass",
        ),
        ("<IZZ>0.012</IZZ>", "<IZZ>0</IZZ>", "body[forearm]/IZZ"),
        ("<CMY>-0.05</CMY>", "<CMY>0.05</CMY>", "outside the segment"),
        (
            "<globalERP>0.2</globalERP>",
            "<globalERP>7</globalERP>",
            "ERP = 7",
        ),
    ] {
        let e = import(&good.replacen(from, to, 1)).unwrap_err().to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    }
}

/// Issue 25, item 6: a value split by a comment or a processing
/// instruction was read as its first part (`0.5<!--x-->79` as 0.5), a
/// second `<tip>`, anchor, motor or initial-condition joint was ignored, and
/// an initial angle of 1e308 was read as 0; each is refused naming the
/// element.
#[test]
fn values_split_given_twice_or_out_of_range_are_refused() {
    let good = export(&Config::paper()).unwrap();
    let tip = "<tip><body>hand</body><x>0.0</x><y>-0.1</y><z>0.0</z></tip>";
    assert!(good.contains(tip));
    let wrist_ic = "<joint><name>wrist</name><angle>-0.0</angle></joint>";
    assert!(good.contains(wrist_ic));
    let cases: [(String, &str, &str); 8] = [
        (
            good.replacen("<mass>0.579</mass>", "<mass>0.5<!--x-->79</mass>", 1),
            "body[upper_arm]/mass",
            "comment",
        ),
        (
            good.replacen("<mass>0.579</mass>", "<mass>0.5<?pi x?>79</mass>", 1),
            "body[upper_arm]/mass",
            "processing instruction",
        ),
        (
            good.replacen("<mass>0.579</mass>", "<mass>0.579<b/></mass>", 1),
            "body[upper_arm]/mass",
            "element",
        ),
        (
            good.replace(tip, &format!("{tip}{}", tip.replace("-0.1", "-0.2"))),
            "ode/object/tip",
            "given twice",
        ),
        (
            good.replace(
                wrist_ic,
                &format!("{wrist_ic}{}", wrist_ic.replace("-0.0", "1.0")),
            ),
            "ode/initialcondition/joint[wrist]",
            "given twice",
        ),
        (
            good.replacen(
                "</anchor2>",
                "</anchor2><anchor2><body>hand</body></anchor2>",
                1,
            ),
            "joint[shoulder]/anchor2",
            "given twice",
        ),
        (
            good.replacen(
                "<angle>-1.5707963267948966</angle>",
                "<angle>1e308</angle>",
                1,
            ),
            "ode/initialcondition/joint[elbow]/angle",
            "1e308 must be in -1000 ..= 1000 (rad)",
        ),
        (
            good.replacen(
                "<angle>-1.5707963267948966</angle>",
                "<angle>-1000.5</angle>",
                1,
            ),
            "joint[elbow]/angle",
            "-1000.5 must be in",
        ),
    ];
    for (xml, element, problem) in cases {
        assert_ne!(xml, good, "{element}: the case changes the file");
        let e = import(&xml).unwrap_err();
        assert!(matches!(e, MatodeError::Model { .. }), "{e}");
        let m = e.to_string();
        assert!(m.contains(element) && m.contains(problem), "{element}: {m}");
    }
    // Comments between elements, and a value's text in CDATA, still read.
    let commented = good
        .replacen(
            "<mass>0.579</mass>",
            "<!-- kg --><mass><![CDATA[0.579]]></mass>",
            1,
        )
        .replacen("<angle>-0.0</angle>", "<angle>-0.0</angle><!-- rad -->", 1);
    assert_eq!(import(&commented).unwrap(), import(&good).unwrap());
}

/// Issue 25, items 4 and 5: elements nested 13,000 deep overflowed the
/// stack of the recursive XML parser (an abort), and 100,000 bodies were
/// read in minutes, quadratically, before the arm was refused for its
/// segment count. The depth is checked on the text before parsing and the
/// bodies and joints are counted before any is read.
#[test]
fn deep_nesting_and_many_bodies_are_refused_before_they_are_read() {
    let deep = format!(
        "<ode>{}{}</ode>",
        "<a>".repeat(13_000),
        "</a>".repeat(13_000)
    );
    assert!(matches!(import(&deep), Err(MatodeError::TooDeep)));
    // Unclosed, or hidden among comments, CDATA and quoted attributes.
    assert!(matches!(
        import(&format!(
            "<ode>{}",
            "<a x='>' y=\"/>\"><!-- <b/> -->".repeat(13_000)
        )),
        Err(MatodeError::TooDeep)
    ));
    // What does not nest is not counted.
    let flat = format!(
        "<ode>{}</ode>",
        "<a/><!-- <b> --><![CDATA[<c>]]><?p <d>?>".repeat(100)
    );
    assert!(matches!(import(&flat), Err(MatodeError::Model { .. })));
    let nested_64 = format!("{}{}", "<a>".repeat(63), "</a>".repeat(63));
    let good = export(&Config::paper()).unwrap();
    let within = good.replacen("</object>", &format!("</object>{nested_64}"), 1);
    assert!(import(&within).is_ok());
    let beyond = good.replacen("</object>", &format!("</object><a>{nested_64}</a>"), 1);
    assert!(matches!(import(&beyond), Err(MatodeError::TooDeep)));

    let body = "<body name=\"b\"><mass>1</mass><IZZ>1</IZZ></body>";
    let many = good.replacen(
        "<object name=\"arm\">",
        &format!("<object name=\"arm\">{}", body.repeat(100_000)),
        1,
    );
    let e = import(&many).unwrap_err().to_string();
    assert!(
        e.contains("100003 <body> elements") && e.contains("at most 16"),
        "{e}"
    );
    let joint = "<joint name=\"j\"/>";
    let many = good.replacen("</object>", &format!("{}</object>", joint.repeat(14)), 1);
    let e = import(&many).unwrap_err().to_string();
    assert!(e.contains("17 <joint> elements"), "{e}");
}

/// A posture whose angles, taken segment by segment, pass a half turn is
/// read into the configuration's -180 ..= 180 degrees.
#[test]
fn angles_past_a_half_turn_are_wrapped() {
    let mut c = Config::paper();
    c.arm.initial_angles_deg = vec![170.0, -160.0, 0.0];
    let xml = export(&c).unwrap();
    // The shoulder's initial condition given a whole turn more.
    let turned = xml.replacen(
        &format!("<angle>{:?}</angle>", -170f64.to_radians()),
        &format!(
            "<angle>{:?}</angle>",
            -170f64.to_radians() - std::f64::consts::TAU
        ),
        1,
    );
    assert_ne!(turned, xml);
    let m = import(&turned).unwrap();
    for (a, e) in m.arm.initial_angles_deg.iter().zip([170.0, -160.0, 0.0]) {
        approx::assert_abs_diff_eq!(*a, e, epsilon = 1e-8);
    }
}

#[test]
fn export_refuses_what_a_file_cannot_say() {
    let mut c = Config::paper();
    c.load.mass = 0.5;
    c.load.at = 30.0;
    assert!(export(&c).unwrap_err().to_string().contains("[load]"));
    assert!(tacit_reach::config::mjcf::export(&c)
        .unwrap_err()
        .contains("[load]"));
    let mut c = Config::paper();
    c.arm.segments[1].name = "world".into();
    assert!(export(&c)
        .unwrap_err()
        .to_string()
        .contains("arm.segments[1].name"));
    let mut c = Config::paper();
    c.arm.segments[2].name = "forearm".into();
    assert!(export(&c)
        .unwrap_err()
        .to_string()
        .contains("arm.segments[2].name"));
}

/// A Python with the `mujoco` package (tests/common/python.rs).
fn mujoco_python() -> Option<std::path::PathBuf> {
    common::python::with_package("mujoco", "mujoco")
}

/// The exported MJCF, loaded in MuJoCo itself, replays a rigid-engine
/// series open loop (the series' torques applied step by step from its
/// first state) to within 1e-9 rad over 2 s: the same arm, the same
/// semi-implicit Euler.
#[test]
fn the_mjcf_replays_a_rigid_engine_run_in_mujoco() {
    let Some(python) = mujoco_python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for preset in ["paper", "table1-level"] {
        let mut c = Config::preset(preset).unwrap().into_inner();
        c.sim.duration = 2.0;
        let model = dir.path().join("arm.xml");
        let csv = dir.path().join("run.csv");
        std::fs::write(&model, tacit_reach::config::mjcf::export(&c).unwrap()).unwrap();
        common::run_to(&c, Law::TACIT, EngineKind::Rigid, Some(&csv)).unwrap();
        let script =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/mujoco_replay.py");
        let out = common::python::stdout(
            &python,
            &[script.as_os_str(), model.as_os_str(), csv.as_os_str()],
        );
        let worst: f64 = out.trim().parse().unwrap();
        assert!(worst < 1e-9, "{preset}: MuJoCo differs by {worst} rad");
    }
}

/// The exported MJCF can be seen: MuJoCo counts the three capsules and the
/// target's sphere, and the fingertip site; at the keyframe `initial` the
/// site is where the kinematics puts the fingertip, and the mocap target
/// where the task's target is at t = 0, to 1e-12 m.
#[test]
fn the_mjcf_draws_the_arm_its_fingertip_and_the_target() {
    let Some(python) = mujoco_python() else {
        return;
    };
    let script = "import sys, mujoco\n\
        m = mujoco.MjModel.from_xml_path(sys.argv[1])\n\
        d = mujoco.MjData(m)\n\
        mujoco.mj_resetDataKeyframe(m, d, m.key('initial').id)\n\
        mujoco.mj_forward(m, d)\n\
        tip, target = d.site('fingertip').xpos, d.body('target').xpos\n\
        print(m.ngeom, m.nsite, m.nq, m.nu, m.nmocap, *(repr(float(x)) for x in [*tip, *target]))\n";
    let dir = tempfile::tempdir().unwrap();
    for preset in ["paper", "table1-level"] {
        let c = Config::preset(preset).unwrap().into_inner();
        let model = dir.path().join("arm.xml");
        std::fs::write(&model, tacit_reach::config::mjcf::export(&c).unwrap()).unwrap();
        let stdout = common::python::stdout(
            &python,
            &["-c".as_ref(), script.as_ref(), model.as_os_str()],
        );
        let v: Vec<f64> = stdout
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let [ngeom, nsite, nq, nu, nmocap, ref positions @ ..] = v[..] else {
            panic!("{preset}: {stdout}");
        };
        assert!(ngeom >= 4.0 && nsite >= 1.0, "{preset}: {stdout}");
        // The mocap body adds no degree of freedom.
        assert_eq!((nq, nu, nmocap), (3.0, 3.0, 1.0), "{preset}");
        let arm = c.arm().unwrap();
        let want = tacit_reach::sim::kinematics::Kinematics::new(arm.lengths())
            .fingertip(arm.initial_angles());
        let target = tacit_reach::sim::target::Target::position(&c.target, 0.0);
        let expect = [want[0], want[1], 0.0, target[0], target[1], 0.0];
        assert_eq!(positions.len(), expect.len(), "{preset}: {stdout}");
        for (got, e) in positions.iter().zip(expect) {
            assert!((got - e).abs() <= 1e-12, "{preset}: {got} vs {e}: {stdout}");
        }
    }
}

/// The command line: export, import, and a run on the imported model gives
/// the very bytes of the run on the preset; a bad file is an input error
/// naming the element.
#[test]
fn reach_model_export_import_and_run_on_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ok = |o: &std::process::Output| assert!(o.status.success(), "{}", common::stderr(o));
    ok(&common::reach_in(
        &["model", "export", "--format", "matode", "--out", "arm.xml"],
        d,
    ));
    ok(&common::reach_in(
        &[
            "model",
            "export",
            "--format",
            "mjcf",
            "--out",
            "arm.mjcf.xml",
        ],
        d,
    ));
    let o = common::reach_in(&["model", "import", "arm.xml"], d);
    ok(&o);
    assert!(common::text(&o).contains("[[arm.segments]]"));
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["run", "--duration", "2", "--out", out];
        args.extend_from_slice(extra);
        ok(&common::reach_in(&args, d));
        std::fs::read(d.join(out)).unwrap()
    };
    assert_eq!(
        run(&["--model", "arm.xml"], "model.csv"),
        run(&[], "preset.csv")
    );
    let text = std::fs::read_to_string(d.join("arm.xml")).unwrap();
    std::fs::write(
        d.join("bad.xml"),
        text.replacen("type=\"hinge\"", "type=\"slider\"", 1),
    )
    .unwrap();
    let o = common::reach_in(&["run", "--model", "bad.xml", "--duration", "2"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        common::stderr(&o).contains("joint[shoulder]"),
        "{}",
        common::stderr(&o)
    );
}
