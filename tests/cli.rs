//! The `reach` binary: bad input is refused with a message naming the field,
//! exit status 2 and nothing written; good input gives the documented files,
//! byte for byte the same on every run.

mod common;

use common::{files_in, reach, reach_in, stderr};

/// Runs `args` (with `--out` into the scratch folder for run and replicate)
/// and checks exit status 2, a message containing every `needle`, and that the
/// scratch folder holds nothing but what the test put there.
fn refused(cmd: &str, extra: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[controller\nk = 1\n").unwrap();
    std::fs::write(dir.path().join("unknown.toml"), "[arm]\nlegnth = 1\n").unwrap();
    std::fs::write(dir.path().join("a-file"), "").unwrap();
    let before = files_in(dir.path());
    let mut args = vec![cmd];
    args.extend_from_slice(extra);
    match cmd {
        "run" if !extra.contains(&"--out") => args.extend(["--out", "out/run.csv"]),
        "replicate" if !extra.contains(&"--out") => args.extend(["--out", "out"]),
        _ => {}
    }
    let o = reach_in(&args, dir.path());
    let msg = stderr(&o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{args:?}: status {:?}, stderr {msg}",
        o.status
    );
    for n in needles {
        assert!(msg.contains(n), "{args:?}: message lacks {n:?}: {msg}");
    }
    assert_eq!(files_in(dir.path()), before, "{args:?} left files behind");
}

#[test]
fn bad_arm_values_are_refused() {
    for (key, value) in [
        ("arm.segments[0].length", "nan"),
        ("arm.segments[0].length", "0"),
        ("arm.segments[1].length", "-0.2"),
        ("arm.segments[1].mass", "inf"),
        ("arm.segments[1].mass", "0"),
        ("arm.segments[2].mass", "-1"),
        ("arm.segments[2].inertia", "0"),
        ("arm.segments[0].inertia", "-1e-3"),
        ("arm.segments[0].inertia", "nan"),
        ("arm.mass_scale", "0"),
        ("arm.mass_scale", "-0.3"),
        ("arm.inertia_scale", "nan"),
        ("arm.segments[0].com_fraction", "1.5"),
    ] {
        let set = format!("{key}={value}");
        refused("run", &["--set", &set], &[key, "must be"]);
    }
}

#[test]
fn bad_time_grid_is_refused() {
    for dt in ["0", "-0.001", "nan", "120"] {
        refused("run", &["--dt", dt], &["sim.control_period"]);
    }
    for d in ["0", "-5"] {
        refused("run", &["--duration", d], &["sim.duration"]);
    }
    refused("run", &["--set", "sim.substeps=0"], &["sim.substeps"]);
    // A step that does not divide the 2-s cycle into whole steps.
    refused(
        "run",
        &["--dt", "0.0007", "--duration", "0.7"],
        &["sim.control_period", "whole steps"],
    );
    // A duration that is not a whole number of control periods.
    refused(
        "run",
        &["--duration", "2.0004"],
        &["sim.duration", "whole number"],
    );
    // Steps too small for ODE (1/h overflows): refused before ODE sees them.
    refused(
        "run",
        &["--dt", "1e-310", "--duration", "1e-310"],
        &["sim.control_period"],
    );
    refused(
        "run",
        &[
            "--set",
            "sim.substeps=10000",
            "--dt",
            "1e-6",
            "--duration",
            "1e-3",
        ],
        &["sim.substeps"],
    );
}

#[test]
fn wrong_per_joint_counts_are_refused() {
    refused(
        "run",
        &["--set", "controller.a=[1.0, 2.0]"],
        &["controller.a", "one per joint"],
    );
    refused(
        "run",
        &["--set", "arm.initial_angles_deg=[0.0]"],
        &["arm.initial_angles_deg"],
    );
    refused(
        "replicate",
        &["--set", "controller.c=[1.0,1.0,1.0,1.0]"],
        &["controller.c"],
    );
}

#[test]
fn malformed_configuration_is_refused() {
    refused(
        "run",
        &["--config", "bad.toml"],
        &["malformed TOML", "bad.toml"],
    );
    refused("replicate", &["--config", "unknown.toml"], &["legnth"]);
    refused("run", &["--config", "missing.toml"], &["missing.toml"]);
    refused(
        "config",
        &["--set", "controller.kk=1"],
        &["unknown key", "kk"],
    );
    refused("run", &["--set", "controller.k"], &["KEY=VALUE"]);
    refused(
        "run",
        &["--set", "controller.k=fast"],
        &["controller.k", "float"],
    );
    refused("run", &["--set", "world.stepper=sideways"], &["sideways"]);
    refused("run", &["--set", "controller.a[7]=1"], &["index 7"]);
}

#[test]
fn unwritable_output_is_refused() {
    refused("replicate", &["--out", "a-file/results"], &["a-file"]);
    refused("run", &["--out", "a-file/run.csv"], &["a-file"]);
}

#[test]
fn clap_usage_errors_exit_2() {
    refused("run", &["--controller", "pid"], &["pid"]);
    refused("run", &["--duration", "soon"], &["soon"]);
}

#[test]
fn config_prints_the_effective_configuration() {
    let dir = tempfile::tempdir().unwrap();
    let o = reach_in(&["config", "--set", "controller.k=150"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let parsed: toml::Table = toml::from_str(&text).unwrap();
    assert_eq!(parsed["controller"]["k"].as_float(), Some(150.0));
    assert_eq!(parsed["arm"]["mass_scale"].as_float(), Some(0.3));
    // The printed configuration loads back as a file.
    std::fs::write(dir.path().join("c.toml"), &text).unwrap();
    let o = reach_in(&["config", "--config", "c.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8(o.stdout).unwrap(), text);
    // --annotate adds a comment above each table and key, and nothing else;
    // the annotated text loads back as the same configuration.
    let o = reach_in(
        &["config", "--set", "controller.k=150", "--annotate"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let annotated = String::from_utf8(o.stdout).unwrap();
    assert!(
        annotated.contains("# Attractive-field stiffness k (N/m)\nk = 150.0\n"),
        "{annotated}"
    );
    let stripped: String = annotated
        .split_inclusive('\n')
        .filter(|l| !l.starts_with("# "))
        .collect();
    assert_eq!(stripped, text);
    std::fs::write(dir.path().join("a.toml"), &annotated).unwrap();
    let o = reach_in(&["config", "--config", "a.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8(o.stdout).unwrap(), text);
}

#[test]
fn replicate_says_when_the_assessment_starts_and_how_many_runs_it_has() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &str, out: &str| {
        let line = format!(
            "replicate --set sim.duration=2 --set metrics.table_times=[2.0] {extra} --out {out}"
        );
        let args: Vec<&str> = line.split_whitespace().collect();
        let o = reach_in(&args, dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    // The paper preset's: two runs each of the configuration, 3 grid
    // variants, 8 gain moves and the other engine, xval's 4, and the two
    // long runs of the credibility levels.
    let msg = run("", "assessed");
    let line = "assessing on ode: 32 runs (physics step halved, time grid halved and doubled, \
                the other engine, every gain +-10 %, two 6-s runs for the credibility levels)...\n";
    assert!(msg.contains(line), "{msg}");
    // After both simulations.
    assert!(msg.find("running tacit on ode").unwrap() < msg.find(line).unwrap());
    let msg = run("--no-assess", "unassessed");
    assert!(!msg.contains("assessing"), "{msg}");
    assert!(msg.contains("running tacit on ode (2 s)..."), "{msg}");
}

#[test]
fn run_writes_the_schema_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "run",
        "--controller",
        "tacit",
        "--duration",
        "4",
        "--out",
        "a.csv",
    ];
    let o = reach_in(&args, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("E (J)"), "{stdout}");
    let a = std::fs::read(dir.path().join("a.csv")).unwrap();
    let text = String::from_utf8(a.clone()).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,target_x,target_y,theta1,theta2,theta3,omega1,omega2,omega3,tau1,tau2,tau3"
    );
    assert_eq!(lines.count(), 4000, "4 s at 1 ms is 4000 rows");
    let o = reach_in(
        &[
            "run",
            "--controller",
            "tacit",
            "--duration",
            "4",
            "--out",
            "b.csv",
        ],
        dir.path(),
    );
    assert!(o.status.success());
    assert_eq!(a, std::fs::read(dir.path().join("b.csv")).unwrap());
    // Without --out, no time series is written.
    let before = files_in(dir.path());
    let o = reach_in(&["run", "--duration", "2"], dir.path());
    assert!(o.status.success());
    assert_eq!(files_in(dir.path()), before);
    // Off a terminal a long run stays quiet: no progress on stderr.
    let o = reach_in(
        &["run", "--duration", "400", "--engine", "rigid"],
        dir.path(),
    );
    assert!(o.status.success() && o.stderr.is_empty(), "{}", stderr(&o));
}

#[test]
fn replicate_writes_four_files_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let o = reach_in(&["replicate", "--out", "r1"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("paper PD"), "{stdout}");
    assert!(stdout.contains("assessment on ode: plausible"), "{stdout}");
    // C9, the learner against the least-energy bound, by default.
    assert!(stdout.contains("\nC9: "), "{stdout}");
    let o = reach_in(
        &["replicate", "--no-assess", "--no-optimal", "--out", "r2"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let verdict = |d: &str| std::fs::read_to_string(dir.path().join(d).join("verdict.md")).unwrap();
    assert!(verdict("r1").contains("\n| C9 | "), "{}", verdict("r1"));
    assert!(!verdict("r2").contains("C9"), "{}", verdict("r2"));
    assert!(dir.path().join("r1/assessment.md").exists());
    assert!(!dir.path().join("r2/assessment.md").exists());
    for f in ["pd.csv", "tacit.csv", "table1.csv"] {
        let a = std::fs::read(dir.path().join("r1").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("r2").join(f)).unwrap();
        assert!(a == b, "{f} differs between two identical runs");
    }
    let table = std::fs::read_to_string(dir.path().join("r1/table1.csv")).unwrap();
    let mut rows = table.lines();
    assert_eq!(
        rows.next().unwrap(),
        "time_s,pd_j,tacit_j,paper_pd_j,paper_tacit_j"
    );
    let times: Vec<&str> = rows.map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(times, ["2", "10", "20", "30", "40", "50", "60"]);
    let pd = std::fs::read_to_string(dir.path().join("r1/pd.csv")).unwrap();
    assert_eq!(pd.lines().count(), 60_001);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("r1/summary.json")).unwrap())
            .unwrap();
    assert!(summary["versions"]["ode_configuration"]
        .as_str()
        .unwrap()
        .contains("ODE_double_precision"));
    // Provenance: the commit built from and libode's version, in the
    // summary and at the end of the report.
    let commit = summary["versions"]["commit"].as_str().unwrap();
    let libode = summary["versions"]["libode_version"].as_str().unwrap();
    assert!(libode.starts_with("0.16"), "{libode}");
    assert!(commit.len() >= 12, "{commit}");
    let report = std::fs::read_to_string(dir.path().join("r1/report.md")).unwrap();
    assert!(
        report.contains(&format!("(commit {commit}) on libode {libode}")),
        "{}",
        report.lines().last().unwrap_or_default()
    );
    assert_eq!(summary["config"]["controller"]["k"].as_f64(), Some(100.0));
    assert_eq!(summary["tacit"]["cycles"].as_array().unwrap().len(), 30);
    // The assessment is in the summary and the report.
    assert_eq!(
        summary["assessment"]["robustness"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    let report = std::fs::read_to_string(dir.path().join("r1/report.md")).unwrap();
    assert!(report.contains("## Assessment") && report.contains("### Robustness"));
    // No temporary file is left behind.
    let leftovers: Vec<String> = files_in(&dir.path().join("r1"))
        .into_iter()
        .filter(|f| f.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_failed_replication_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    // The literal "output" integral with a high gain grows without bound: the
    // tacit run diverges after PD has completed.
    let o = reach_in(
        &[
            "replicate",
            "--set",
            "controller.integral=output",
            "--set",
            "controller.c=[5,5,5]",
            "--set",
            "sim.duration=40",
            "--set",
            "metrics.table_times=[2,10]",
            "--out",
            "new/results",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("the tacit run on ode") && msg.contains("diverged"),
        "{msg}"
    );
    assert!(
        files_in(dir.path()).is_empty(),
        "{:?}",
        files_in(dir.path())
    );
}

#[test]
fn divergence_exits_1_and_leaves_no_time_series() {
    let dir = tempfile::tempdir().unwrap();
    let o = reach_in(
        &[
            "run",
            "--set",
            "controller.k=1e7",
            "--dt",
            "0.01",
            "--duration",
            "10",
            "--out",
            "d.csv",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("diverged at step") && msg.contains("t = "),
        "{msg}"
    );
    assert!(
        files_in(dir.path()).is_empty(),
        "{:?}",
        files_in(dir.path())
    );
}

#[test]
fn completions_and_man_pages_come_from_the_cli_definition() {
    let o = reach(&["completions", "bash"]);
    assert!(o.status.success());
    let script = String::from_utf8_lossy(&o.stdout);
    for sub in ["replicate", "fidelity", "assess", "sweep", "completions"] {
        assert!(
            script.contains(sub),
            "{sub} missing from the bash completions"
        );
    }
    for shell in ["zsh", "fish"] {
        assert!(reach(&["completions", shell]).status.success(), "{shell}");
    }
    assert_eq!(reach(&["completions", "tcsh"]).status.code(), Some(2));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("man");
    let o = reach(&["man", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = std::fs::read_to_string(out.join("reach.1")).unwrap();
    assert!(page.contains(".TH reach 1"), "{page}");
    let sub = std::fs::read_to_string(out.join("reach-fidelity.1")).unwrap();
    assert!(
        sub.contains(".TH reach-fidelity 1") && sub.contains("\\-\\-shortlist"),
        "{sub}"
    );
    assert!(out.join("reach-sweep.1").is_file());
}
