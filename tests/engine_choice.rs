//! Choosing the engine from the command line: `--engine rigid`,
//! `--integrator`, `reach replicate --engine both` and `reach xval`.

mod common;

use common::{reach, text};

#[test]
fn run_takes_the_rigid_engine_and_its_integrator() {
    for integrator in ["sie", "rk4"] {
        let o = reach(&[
            "run",
            "--engine",
            "rigid",
            "--integrator",
            integrator,
            "--duration",
            "4",
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let out = text(&o);
        assert!(out.contains(&format!("on rigid ({integrator})")), "{out}");
    }
}

/// An option that cannot apply is refused, not ignored: ODE steps with
/// its own step function. A control period given in milliseconds by
/// mistake is named in seconds.
#[test]
fn the_integrator_is_refused_where_no_rigid_engine_runs() {
    for args in [
        &["run", "--integrator", "rk4", "--duration", "1"][..],
        &[
            "run",
            "--engine",
            "ode",
            "--integrator",
            "sie",
            "--duration",
            "1",
        ],
        &[
            "replicate",
            "--no-optimal",
            "--integrator",
            "rk4",
            "--no-assess",
            "--out",
            "never-made",
        ],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let o = common::reach_in(args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains("add --engine rigid"), "{}", text(&o));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
    // With its assessment, replicate runs the rigid engine (its engine
    // agreement and cross-validation): the flag applies there.
    let dir = tempfile::tempdir().unwrap();
    let o = common::reach_in(
        &[
            "replicate",
            "--no-optimal",
            "--integrator",
            "rk4",
            "--set",
            "sim.duration=2",
            "--set",
            "metrics.table_times=[2.0]",
            "--out",
            "r",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = reach(&["run", "--dt", "0.5", "--duration", "2"]);
    assert!(
        text(&o).contains("--dt is in seconds: 0.5 s is a control period of 500 ms"),
        "{}",
        text(&o)
    );
}

#[test]
fn the_integrator_is_a_configuration_key() {
    let o = reach(&["config", "--set", "sim.integrator=rk4"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("integrator = \"rk4\""), "{}", text(&o));
    let o = reach(&["config"]);
    assert!(text(&o).contains("integrator = \"sie\""), "{}", text(&o));
    let o = reach(&["config", "--set", "sim.integrator=euler"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = reach(&["config", "--set", "sim.engine=rigid"]);
    assert!(text(&o).contains("engine = \"rigid\""), "{}", text(&o));
}

#[test]
fn replicate_both_writes_both_tables() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = reach(&[
        "replicate",
        "--no-optimal",
        "--engine",
        "both",
        "--out",
        out,
        "--set",
        "sim.duration=4",
        "--set",
        "metrics.table_times=[2,4]",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "pd.csv",
        "tacit.csv",
        "table1.csv",
        "summary.json",
        "pd_rigid.csv",
        "tacit_rigid.csv",
        "table1_rigid.csv",
        "summary_rigid.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing: {}", text(&o));
    }
    let ode = std::fs::read_to_string(dir.path().join("table1.csv")).unwrap();
    let rigid = std::fs::read_to_string(dir.path().join("table1_rigid.csv")).unwrap();
    assert_eq!(ode.lines().count(), 3);
    assert_eq!(rigid.lines().count(), 3);
    assert!(ode.starts_with("time_s,pd_j,tacit_j,paper_pd_j,paper_tacit_j"));
    let summary = std::fs::read_to_string(dir.path().join("summary_rigid.json")).unwrap();
    assert!(summary.contains("\"engine\": \"rigid\""), "{summary}");
}

#[test]
fn replicate_rigid_alone_leaves_the_ode_names_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = reach(&[
        "replicate",
        "--no-optimal",
        "--engine",
        "rigid",
        "--integrator",
        "rk4",
        "--out",
        out,
        "--set",
        "sim.duration=2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.path().join("table1_rigid.csv").is_file());
    assert!(!dir.path().join("table1.csv").exists());
    assert!(!dir.path().join("pd.csv").exists());
}

#[test]
fn xval_passes_with_sie_and_names_what_fails_with_rk4() {
    let o = reach(&["xval", "--duration", "4"]);
    assert!(o.status.success(), "{}", text(&o));
    let out = text(&o);
    assert!(out.contains("pd: ODE vs rigid (sie)"), "{out}");
    assert!(out.contains("tacit: ODE vs rigid (sie)"), "{out}");
    assert!(out.contains("cross-validation passed"), "{out}");

    // RK4 differs from ODE's first-order stepper by about 4e-4 m.
    let o = reach(&[
        "xval",
        "--controller",
        "pd",
        "--duration",
        "2",
        "--set",
        "sim.integrator=rk4",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = text(&o);
    assert!(out.contains("pd endpoint difference"), "{out}");
    assert!(!out.contains("tacit:"), "{out}");
}
