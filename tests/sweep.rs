//! `reach sweep` and `reach merge` end to end: the summary's bytes do not
//! depend on the number of workers, on interruptions, or on sharding; failed
//! runs are recorded and do not stop the sweep.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{ok, reach};

use tacit_reach::batch::sweep::{self, Plan, Progress, Shard};

/// 2 values of k x 2 of C x both controllers = 8 runs of 3 s.
const SPEC: &str = r#"
description = "test sweep"
[base]
set = ["sim.duration=3"]
[[axis]]
key = "controller.k"
values = [80.0, 120.0]
[[axis]]
key = "controller.c"
start = 0.5
stop = 1.5
step = 1.0
"#;

fn write_spec(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("spec.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn summary(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("summary.csv")).unwrap()
}

fn sweep_cli(spec: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    reach(&args)
}

#[test]
fn summary_is_the_same_whatever_the_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), SPEC);
    let (a, b) = (tmp.path().join("j1"), tmp.path().join("j2"));
    ok(&sweep_cli(&spec, &a, &["--jobs", "1"]));
    ok(&sweep_cli(&spec, &b, &["--jobs", "2"]));
    let s = summary(&a);
    assert_eq!(s, summary(&b));
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines.len(), 9, "{s}");
    assert!(lines[0].starts_with(
        "index,id,controller.k,controller.c,controller,engine,status,cycles,t_end_s,energy_j,"
    ));
    assert!(lines[1].starts_with("0,"), "{}", lines[1]);
    assert!(lines[1].contains(",80,0.5,pd,ode,ok,1,2,"), "{}", lines[1]);
    assert!(lines[8].contains(",120,1.5,tacit,ode,ok,"), "{}", lines[8]);
    // One record per run, each holding its configuration.
    assert_eq!(std::fs::read_dir(a.join("runs")).unwrap().count(), 8);
}

/// The quick stepper draws from ODE's process-global random generator;
/// quick-step runs take turns, so their results do not depend on the workers.
#[test]
fn quick_step_summary_is_the_same_whatever_the_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        r#"
controllers = "tacit"
[base]
set = ["sim.duration=6", "world.stepper=quick"]
[[axis]]
key = "controller.k"
values = [60.0, 80.0, 100.0, 120.0]
"#,
    );
    let (a, b) = (tmp.path().join("j1"), tmp.path().join("j2"));
    ok(&sweep_cli(&spec, &a, &["--jobs", "1"]));
    ok(&sweep_cli(&spec, &b, &["--jobs", "2"]));
    assert_eq!(summary(&a), summary(&b));
}

#[test]
fn a_killed_sweep_resumes_to_the_same_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), SPEC);
    let straight = tmp.path().join("straight");
    ok(&sweep_cli(&spec, &straight, &["--jobs", "2"]));

    // Stopped after 3 runs, as a kill would: no summary.
    let cut = tmp.path().join("cut");
    let out = sweep_cli(&spec, &cut, &["--jobs", "2", "--stop-after", "3"]);
    assert!(!out.status.success());
    assert!(!cut.join("summary.csv").exists());
    let mut records: Vec<PathBuf> = std::fs::read_dir(cut.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    records.sort();
    assert_eq!(records.len(), 3);
    // A run cut off while writing leaves a temporary file; a damaged record
    // (truncated) must not count as complete either.
    std::fs::write(
        cut.join("runs").join(".0123456789abcdef.json.tmp-99999"),
        "{\"id\": \"0123",
    )
    .unwrap();
    let text = std::fs::read_to_string(&records[0]).unwrap();
    std::fs::write(&records[0], &text[..text.len() / 2]).unwrap();

    let out = sweep_cli(&spec, &cut, &["--jobs", "2", "--resume"]);
    ok(&out);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("2 kept, 6 run now"), "{said}");
    assert_eq!(summary(&cut), summary(&straight));

    // Resuming a complete sweep runs nothing.
    let out = sweep_cli(&spec, &cut, &["--resume"]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("8 kept, 0 run now"));
    assert_eq!(summary(&cut), summary(&straight));
}

#[test]
fn merged_shards_equal_the_whole_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), SPEC);
    let whole = tmp.path().join("whole");
    ok(&sweep_cli(&spec, &whole, &["--jobs", "2"]));
    let (s0, s1) = (tmp.path().join("s0"), tmp.path().join("s1"));
    ok(&sweep_cli(&spec, &s0, &["--shard", "0/2", "--jobs", "1"]));
    ok(&sweep_cli(&spec, &s1, &["--shard", "1/2", "--jobs", "1"]));
    // Each shard's summary holds its own rows: the even and the odd indices.
    let rows0: Vec<String> = summary(&s0).lines().skip(1).map(String::from).collect();
    assert_eq!(rows0.len(), 4);
    assert!(rows0
        .iter()
        .all(|r| r.split(',').next().unwrap().parse::<usize>().unwrap() % 2 == 0));

    let merged = tmp.path().join("merged");
    let out = reach(&[
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    ok(&out);
    assert_eq!(summary(&merged), summary(&whole));
    assert_eq!(
        std::fs::read(merged.join("sweep.json")).unwrap(),
        std::fs::read(whole.join("sweep.json")).unwrap()
    );

    // A missing shard is an input error naming the missing runs.
    let out = reach(&[
        "merge",
        s0.to_str().unwrap(),
        "--out",
        tmp.path().join("half").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("4 run(s) have no complete record"), "{err}");
    // ... and writes nothing: not even the folder.
    assert!(!tmp.path().join("half").exists());
    // A truncated record counts as missing, with the same outcome.
    let rec = std::fs::read_dir(s1.join("runs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let bytes = std::fs::read(&rec).unwrap();
    std::fs::write(&rec, &bytes[..bytes.len() / 2]).unwrap();
    let out = reach(&[
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        tmp.path().join("cut").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 run(s) have no complete record"));
    assert!(!tmp.path().join("cut").exists());
}

#[test]
fn a_diverging_run_is_recorded_and_the_others_finish() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        "controllers = \"tacit\"\n[base]\nset = [\"sim.duration=2\"]\n\
         [[axis]]\nkey = \"controller.k\"\nvalues = [100.0, 1e9, 150.0]\n",
    );
    let out = tmp.path().join("out");
    let o = sweep_cli(&spec, &out, &["--jobs", "2"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("1 failed"));
    let s = summary(&out);
    let rows: Vec<&str> = s.lines().skip(1).collect();
    assert_eq!(rows.len(), 3);
    assert!(rows[0].contains(",tacit,ode,ok,"), "{}", rows[0]);
    assert!(rows[1].contains("diverged at step"), "{}", rows[1]);
    assert!(rows[2].contains(",tacit,ode,ok,"), "{}", rows[2]);
}

#[test]
fn a_sweep_with_no_runs_is_an_input_error() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        "[[axis]]\nkey = \"controller.k\"\nvalues = []\n",
    );
    let o = sweep_cli(&spec, &tmp.path().join("out"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no runs"));
    let spec = write_spec(
        tmp.path(),
        "[[axis]]\nkey = \"controller.kk\"\nvalues = [1.0]\n",
    );
    let o = sweep_cli(&spec, &tmp.path().join("out"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("controller.kk"));
    let o = sweep_cli(&spec, &tmp.path().join("out"), &["--shard", "2/2"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn library_sweep_with_series_and_sample() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        "controllers = [\"pd\"]\n[base.config.sim]\nduration = 2.0\n\
         [sample]\nseed = 11\ncount = 3\n\
         [[axis]]\nkey = \"controller.b\"\nmin = 0.5\nmax = 2.0\nlog = true\n",
    );
    let plan = Plan::from_file(&spec).unwrap();
    assert_eq!(plan.runs.len(), 3);
    let opts = sweep::Options {
        out: tmp.path().join("out"),
        jobs: 2,
        shard: Shard::ALL,
        resume: false,
        any_version: false,
        series: true,
        progress: Progress::Quiet,
        stop_after: None,
    };
    let r = sweep::run(&plan, &opts).unwrap();
    assert_eq!((r.runs, r.ran, r.failed, r.stopped), (3, 3, 0, false));
    for run in &plan.runs {
        let csv = opts.out.join("series").join(format!("{}.csv", run.id));
        let text = std::fs::read_to_string(csv).unwrap();
        assert_eq!(text.lines().count(), 2001);
        let rec = sweep::read_record(&opts.out, &run.id).unwrap();
        assert!(rec.ok());
        // The record's configuration reproduces the run.
        let c: tacit_reach::config::Config = toml::from_str(&rec.config).unwrap();
        assert_eq!(sweep::run_id(&c), run.id);
    }
    // The summary carries each record's last-cycle values bit for bit: the
    // records are read back exactly (serde_json's float_roundtrip; the
    // default parser can be one ulp off, as it was here before).
    let mut rows = csv::Reader::from_path(opts.out.join("summary.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in rows.records() {
        let row = row.unwrap();
        let rec = sweep::read_record(&opts.out, &row[col("id")]).unwrap();
        let last = rec.cycles.last().unwrap();
        for (name, value) in [
            ("energy_j", last.energy_j),
            ("work_abs_j", last.work_abs_j),
            ("work_pos_j", last.work_pos_j),
            ("rms_error_m", last.rms_error_m),
            ("vertical_displacement_m", last.vertical_displacement_m),
            ("shoulder_torque_p2p_nm", last.shoulder_torque_p2p_nm),
        ] {
            let printed: f64 = row[col(name)].parse().unwrap();
            assert_eq!(printed.to_bits(), value.to_bits(), "{name}");
        }
    }
}

#[test]
fn a_search_on_the_rigid_engine_is_confirmed_on_ode_run_by_run() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), SPEC);
    let out = tmp.path().join("out");
    ok(&sweep_cli(
        &spec,
        &out,
        &["--quiet", "--engine", "rigid", "--confirm", "ode"],
    ));
    let mut rows = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 16, "8 runs, each on both engines");
    for pair in rows.chunks(2) {
        let (rigid, ode) = (&pair[0], &pair[1]);
        assert_eq!(
            (&rigid[col("engine")], &ode[col("engine")]),
            ("rigid", "ode")
        );
        for c in ["controller.k", "controller.c", "controller"] {
            assert_eq!(rigid[col(c)], ode[col(c)], "{c}");
        }
        // The engines agree on every run to far better than a claim turns on.
        let e = |r: &csv::StringRecord| r[col("energy_j")].parse::<f64>().unwrap();
        assert!(
            (e(rigid) - e(ode)).abs() <= 1e-3 * e(ode),
            "{} against {}",
            e(rigid),
            e(ode)
        );
    }
}

#[test]
fn runs_past_the_limits_are_abandoned_and_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    // 10 J a cycle: the paper preset's runs (about 11 J) cross it at once.
    let spec = write_spec(
        tmp.path(),
        &format!("{SPEC}\n[limits]\nmax_energy_j = 10.0\nmax_angle_rad = 6.3\n"),
    );
    let out = tmp.path().join("out");
    ok(&sweep_cli(&spec, &out, &["--quiet"]));
    let text = summary(&out);
    let abandoned = text
        .lines()
        .skip(1)
        .filter(|l| l.contains("abandoned after cycle 0 (ending at 2 s): energy"))
        .count();
    assert!(abandoned >= 6, "{text}");
    // A limit that is not positive is refused before anything runs.
    let bad = write_spec(
        tmp.path(),
        &format!("{SPEC}\n[limits]\nmax_energy_j = 0.0\nmax_angle_rad = 6.3\n"),
    );
    let o = sweep_cli(&bad, &tmp.path().join("bad"), &["--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("limits"));
}

/// Records carry the code and the engine that made them; `--resume` runs a
/// record of other code again unless told to keep it; a series that cannot
/// be written stops the sweep and is never recorded as the run's outcome.
#[test]
fn resume_reruns_other_codes_records_and_write_failures_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), SPEC);
    let out = tmp.path().join("out");
    ok(&sweep_cli(&spec, &out, &["--jobs", "2", "--series"]));
    let before = summary(&out);
    let rec_path = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .min()
        .unwrap();
    let mut rec: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&rec_path).unwrap()).unwrap();
    let code = rec["code_version"].as_str().unwrap().to_string();
    assert!(
        code.starts_with(env!("CARGO_PKG_VERSION")) && code.contains('+'),
        "{code}"
    );
    assert!(rec["engine_identity"].as_str().unwrap().starts_with("ode "));
    // A record of other code, with its energies altered to tell it apart
    // (and its checksum that code's, over its own content).
    rec["code_version"] = "0.0.0+other".into();
    rec["cycles"][0]["energy_j"] = 1234.5.into();
    let mut other: sweep::RunRecord = serde_json::from_value(rec.clone()).unwrap();
    other.checksum = sweep::checksum(&other);
    std::fs::write(&rec_path, serde_json::to_vec_pretty(&other).unwrap()).unwrap();
    ok(&sweep_cli(
        &spec,
        &out,
        &["--resume", "--resume-any-version", "--series"],
    ));
    assert!(summary(&out).contains("1234.5"), "the old record was kept");
    ok(&sweep_cli(&spec, &out, &["--resume", "--series"]));
    assert_eq!(summary(&out), before, "the old record was run again");

    // A series that cannot be written (a FIFO where it goes): the sweep
    // stops with an error and records nothing for that run.
    let id = rec["id"].as_str().unwrap().to_string();
    std::fs::remove_file(&rec_path).unwrap();
    let csv = out.join("series").join(format!("{id}.csv"));
    std::fs::remove_file(&csv).unwrap();
    assert!(std::process::Command::new("mkfifo")
        .arg(&csv)
        .status()
        .unwrap()
        .success());
    let o = sweep_cli(&spec, &out, &["--resume", "--series"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a regular file"));
    assert!(!rec_path.exists(), "a write failure became a record");
}

/// `--resume` checks each record's content against its checksum (issue 25):
/// a record whose metric was changed, its id, configuration and code intact,
/// is run again with a note, and the summary is the untampered one; a record
/// whose checksum was removed is run again too.
#[test]
fn resume_reruns_a_record_whose_content_changed() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), SPEC);
    let out = tmp.path().join("out");
    ok(&sweep_cli(&spec, &out, &["--jobs", "2", "--quiet"]));
    let before = summary(&out);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    paths.sort();
    let edit = |path: &Path, f: &dyn Fn(&mut serde_json::Value)| {
        let mut rec: serde_json::Value =
            serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
        assert_eq!(rec["checksum"].as_str().unwrap().len(), 16, "{rec}");
        f(&mut rec);
        std::fs::write(path, serde_json::to_vec_pretty(&rec).unwrap()).unwrap();
    };
    edit(&paths[0], &|r| r["cycles"][0]["energy_j"] = 1234.5.into());
    edit(&paths[1], &|r| {
        r.as_object_mut().unwrap().remove("checksum");
    });
    let o = sweep_cli(&spec, &out, &["--resume", "--quiet"]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    let name = paths[0].file_name().unwrap().to_str().unwrap();
    assert!(
        err.contains("does not match its checksum") && err.contains(name),
        "{err}"
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("6 kept, 2 run now"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(summary(&out), before, "a changed record was kept");
    // The records run again are whole again.
    for p in &paths[..2] {
        let r: sweep::RunRecord = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
        assert!(r.intact(), "{}", p.display());
    }
}
