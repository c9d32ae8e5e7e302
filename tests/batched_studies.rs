//! A sweep on the rigid engine, a calibration, a fidelity study (its global
//! phase too) and its power test give the
//! same bytes with their runs batched in lanes as with every run alone on
//! the scalar engine (`experiment::set_lanes_enabled(false)`, what
//! `REACH_LANES=0` does), whatever the number of runs (1, 3 and 8) and of
//! workers (1 and 2). One test, so that the process-wide switch is flipped
//! only here.

use std::path::Path;

use tacit_reach::batch::calibrate::{self, Options as CalibrateOptions};
use tacit_reach::batch::fidelity::{self, Options as FidelityOptions, Regime};
use tacit_reach::batch::search::{Space, SEARCH_LIMITS};
use tacit_reach::batch::sweep::{self, Options, Plan, Progress, Shard};
use tacit_reach::config::Config;
use tacit_reach::experiment::batched::set_lanes_enabled;
use tacit_reach::sim::engine::EngineKind;

/// A sweep of `runs` rigid runs of 3 s (1, 3 or 8), one of them diverging.
fn spec(runs: usize) -> String {
    let (k, c, controllers) = match runs {
        1 => ("[120.0]", "[1.0]", "tacit"),
        3 => ("[80.0, 120.0, 160.0]", "[1.0]", "tacit"),
        _ => ("[80.0, 120.0]", "[0.5, 60.0]", "both"),
    };
    format!(
        "description = \"lanes\"\ncontrollers = \"{controllers}\"\n[base]\n\
         set = [\"sim.duration=3\", \"sim.engine='rigid'\", \"controller.integral='output'\"]\n\
         [[axis]]\nkey = \"controller.k\"\nvalues = {k}\n\
         [[axis]]\nkey = \"controller.c\"\nvalues = {c}\n"
    )
}

/// The bytes of a sweep's summary and records (their wall times left out).
fn sweep_bytes(dir: &Path, runs: usize, jobs: usize) -> String {
    let spec_path = dir.join(format!("spec{runs}.toml"));
    std::fs::write(&spec_path, spec(runs)).unwrap();
    let plan = Plan::from_file(&spec_path).unwrap();
    assert_eq!(plan.runs.len(), runs);
    let out = dir.join(format!("s{runs}-{jobs}"));
    let _ = std::fs::remove_dir_all(&out);
    let opts = Options {
        out: out.clone(),
        jobs,
        shard: Shard::ALL,
        resume: false,
        any_version: false,
        series: false,
        progress: Progress::Quiet,
        stop_after: None,
    };
    sweep::run(&plan, &opts).unwrap();
    let mut text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut records: Vec<_> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    records.sort();
    for r in records {
        let json: serde_json::Value = serde_json::from_slice(&std::fs::read(r).unwrap()).unwrap();
        let mut json = json;
        json["wall_s"] = serde_json::Value::Null;
        json["checksum"] = serde_json::Value::Null;
        text += &json.to_string();
    }
    text
}

fn calibration(points: usize, jobs: usize) -> String {
    // A 10-ms control period: 6000 steps a 60-s run.
    let base = Config::load_preset("paper", None, &["sim.control_period=0.01".into()]).unwrap();
    let opts = CalibrateOptions {
        base,
        engine: EngineKind::Rigid,
        // Three runs per random point, half the budget.
        budget: 6 * points,
        seed: 3,
        jobs,
        space: Space::default(),
        progress: false,
        limits: Some(SEARCH_LIMITS),
        confirm: None,
    };
    serde_json::to_string(&calibrate::calibrate(&opts).unwrap()).unwrap()
}

fn study(jobs: usize) -> String {
    let mut o = FidelityOptions::standard(Config::preset("paper").unwrap());
    o.regimes = vec![Regime {
        control_period_s: 0.01,
        per_joint: true,
    }];
    o.points = 3;
    o.local_evals = 0;
    o.local_evals_per_joint = 2;
    // The global phase's searches, pooled into lanes, on a small budget.
    o.global_evals_per_joint = 12;
    o.fold_evals = 0;
    o.shortlist = 1;
    o.confirm = EngineKind::Rigid;
    o.jobs = jobs;
    serde_json::to_string(&fidelity::study(&o).unwrap()).unwrap()
}

/// The power test's trials (random phase, Nelder-Mead, CMA-ES), pooled.
fn power(jobs: usize) -> String {
    let mut o = FidelityOptions::standard(Config::preset("paper").unwrap());
    o.regimes = vec![Regime {
        control_period_s: 0.01,
        per_joint: false,
    }];
    o.points = 4;
    o.local_evals = 3;
    o.global_evals = 10;
    o.power_plants = 2;
    o.jobs = jobs;
    serde_json::to_string(&fidelity::power_test(&o).unwrap()).unwrap()
}

#[test]
fn batched_studies_give_the_bytes_of_runs_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let mut batched = Vec::new();
    let mut reference = Vec::new();
    for (lanes, out) in [(true, &mut batched), (false, &mut reference)] {
        set_lanes_enabled(lanes);
        for runs in [1, 3, 8] {
            for jobs in [1, 2] {
                out.push((
                    format!("sweep of {runs}, --jobs {jobs}"),
                    sweep_bytes(tmp.path(), runs, jobs),
                ));
            }
        }
        for points in [1, 3, 8] {
            out.push((
                format!("calibration of {points} points"),
                calibration(points, 2),
            ));
        }
        out.push(("calibration, --jobs 1".into(), calibration(3, 1)));
        out.push(("fidelity study, --jobs 2".into(), study(2)));
        out.push(("fidelity study, --jobs 1".into(), study(1)));
        out.push(("power test, --jobs 2".into(), power(2)));
        out.push(("power test, --jobs 1".into(), power(1)));
    }
    for ((name, b), (_, r)) in batched.iter().zip(&reference) {
        assert!(b == r, "{name}: batched and alone differ");
    }
    // What is compared holds the pooled phases' work: the global phase's
    // points and the power test's trials.
    let named = |n: &str| &batched.iter().find(|(name, _)| name == n).unwrap().1;
    assert!(named("fidelity study, --jobs 2").contains("\"phase\":\"global\""));
    assert!(named("power test, --jobs 2").contains("\"trials\":[{"));
    // The sweep of 8 has a diverging run beside those that finish.
    let eight = &batched[4].1;
    assert!(
        eight.contains("diverged") && eight.contains(",ok,"),
        "{eight}"
    );
}
