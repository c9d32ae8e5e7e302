//! `reach calibrate` in miniature: deterministic whatever the number of
//! workers, its configurations reproduce the fit they report, a search on
//! the rigid engine is confirmed on ODE point by point, candidates past
//! the limits are abandoned, and each reported point's assessment is the
//! verdict `reach assess` gives the file written for it.

mod common;

use common::{ok, reach, reach_in};
use tacit_reach::batch::calibrate::{self, Measure, Options};
use tacit_reach::batch::search::{Space, SEARCH_LIMITS};
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;

use tacit_reach::paper::TABLE1 as PAPER_TABLE1;
use tacit_reach::sim::engine::EngineKind;

fn options(jobs: usize) -> Options {
    Options {
        base: Config::preset("paper").unwrap(),
        engine: EngineKind::Ode,
        budget: 18,
        seed: 5,
        jobs,
        space: Space::default(),
        progress: false,
        limits: Some(SEARCH_LIMITS),
        confirm: None,
    }
}

#[test]
fn calibration_is_deterministic_and_its_configs_reproduce_the_fit() {
    let a = calibrate::calibrate(&options(1)).unwrap();
    let b = calibrate::calibrate(&options(2)).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(a.readings.len(), 4);
    assert!(a.runs <= a.budget, "{} runs > budget {}", a.runs, a.budget);
    for r in &a.readings {
        assert!(r.best.loss <= r.baseline.loss, "{}", r.name);
    }

    let dir = tempfile::tempdir().unwrap();
    calibrate::write(dir.path(), &a).unwrap();
    let best = a
        .readings
        .iter()
        .find(|r| r.reading.measure == Measure::E)
        .unwrap();
    let path = dir.path().join(format!("{}.toml", best.name));
    let config = Config::load(Some(&path), &[]).unwrap();
    assert_eq!(config, best.config);
    let pd = common::run_to(&config, Law::PD, EngineKind::Ode, None).unwrap();
    let dt = config.sim.control_period;
    let e2 = tacit_reach::sim::metrics::window_ending_at(&pd.cycles, PAPER_TABLE1[0].0, dt)
        .unwrap()
        .energy_j;
    assert_eq!(Some(e2), best.best.cells[0].model_j);
    let csv = std::fs::read_to_string(dir.path().join("calibration.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 15);
}

#[test]
fn a_search_on_the_rigid_engine_is_confirmed_on_ode() {
    let opts = Options {
        engine: EngineKind::Rigid,
        confirm: Some(EngineKind::Ode),
        ..options(2)
    };
    let cal = calibrate::calibrate(&opts).unwrap();
    assert_eq!(cal.engine, EngineKind::Rigid);
    for r in &cal.readings {
        let confirmed = r
            .confirmed
            .as_ref()
            .expect("every reported point is confirmed");
        // The reported configuration is the confirmed one, on ODE, and its
        // ODE runs give the confirmed cells.
        assert_eq!(r.config.sim.engine, EngineKind::Ode);
        if r.reading.measure == Measure::E {
            let kind = Law::PD;
            let run = common::run_to(&r.config, kind, EngineKind::Ode, None).unwrap();
            let dt = r.config.sim.control_period;
            let e60 = tacit_reach::sim::metrics::window_ending_at(&run.cycles, 60.0, dt)
                .map(|c| c.energy_j);
            assert_eq!(e60, confirmed.cells[6].model_j, "{}", r.name);
        }
        // Both engines score the same point alike (the search and the
        // confirmation differ by the engines' round-off, not by a regime).
        if r.best.loss.is_finite() && r.best.loss < 1.0 {
            assert!(
                (confirmed.loss - r.best.loss).abs() <= 0.05 * r.best.loss + 1e-9,
                "{}: rigid {} against ODE {}",
                r.name,
                r.best.loss,
                confirmed.loss
            );
        }
    }
    let dir = tempfile::tempdir().unwrap();
    calibrate::write(dir.path(), &cal).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("calibration.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 4 * 15, "both engines' fits");
    let text = calibrate::format_fit(&cal.readings[0], &cal);
    assert!(text.contains("confirmed on ode"), "{text}");
}

#[test]
fn candidates_past_the_limits_are_abandoned() {
    // Limits so tight that the first cycle of every run crosses them.
    let tight = tacit_reach::sim::metrics::CycleLimits {
        max_energy_j: 1.0,
        max_angle_rad: 10.0,
    };
    let cal = calibrate::calibrate(&Options {
        engine: EngineKind::Rigid,
        limits: Some(tight),
        ..options(2)
    })
    .unwrap();
    // Every run that completed a cycle was abandoned there (the others
    // diverged within their first cycle), and nothing scores.
    assert!(
        cal.abandoned > cal.runs / 2,
        "{} of {}",
        cal.abandoned,
        cal.runs
    );
    assert!(cal.readings.iter().all(|r| r.best.loss.is_infinite()));
    // Without limits the same search scores finite losses.
    let open = calibrate::calibrate(&Options {
        engine: EngineKind::Rigid,
        limits: None,
        ..options(2)
    })
    .unwrap();
    assert_eq!(open.abandoned, 0);
    assert!(open.readings.iter().any(|r| r.best.loss.is_finite()));
}

#[test]
fn the_calibrated_preset_is_selectable() {
    let out = reach(&["config", "--preset", "paper-calibrated"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let shown: Config = toml::from_str(&text).unwrap();
    assert_eq!(Config::preset("paper-calibrated").unwrap(), shown);
    let out = reach(&["config", "--preset", "paper"]);
    let shown: Config = toml::from_str(&String::from_utf8(out.stdout).unwrap()).unwrap();
    assert_eq!(shown, Config::paper());
    let out = reach(&["run", "--preset", "bogus"]);
    assert_eq!(out.status.code(), Some(2));
}

/// The four verdicts of an assessment's JSON object.
fn verdicts(v: &serde_json::Value) -> [bool; 7] {
    [
        "plausible",
        "converged",
        "agrees",
        "robust",
        "level_settles",
        "level_damped",
        "phenomenon",
    ]
    .map(|k| {
        v[k].as_bool()
            .unwrap_or_else(|| panic!("{k} is not a boolean in {v}"))
    })
}

/// The same verdicts as calibrate names them in its JSON.
fn calibrate_verdicts(v: &serde_json::Value) -> [bool; 7] {
    [
        "plausible",
        "converged",
        "agrees",
        "robust",
        "settles",
        "damped",
        "phenomenon",
    ]
    .map(|k| {
        v[k].as_bool()
            .unwrap_or_else(|| panic!("{k} is not a boolean in {v}"))
    })
}

#[test]
fn calibrate_states_the_verdict_reach_assess_gives_what_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The smallest budget on the rigid engine, at a 2-ms control period so
    // that the assessment's 120 runs take seconds in a debug build.
    let args = |out: &'static str, assess: bool| {
        let mut a = vec![
            "calibrate",
            "--budget",
            "6",
            "--engine",
            "rigid",
            "--jobs",
            "2",
            "--set",
            "sim.control_period=0.002",
            "--quiet",
            "--out",
            out,
        ];
        if !assess {
            a.push("--no-assess");
        }
        a
    };
    let assessed = reach_in(&args("a", true), d);
    ok(&assessed);
    let stdout = String::from_utf8(assessed.stdout).unwrap();
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("a/calibration.json")).unwrap()).unwrap();
    let txt = std::fs::read_to_string(d.join("a/calibration.txt")).unwrap();
    let readings = json["readings"].as_array().unwrap();
    assert_eq!(readings.len(), 4);
    // One distinct configuration's verdict from `reach assess` each.
    let mut seen: Vec<(Config, [bool; 7])> = Vec::new();
    for r in readings {
        let name = r["name"].as_str().unwrap();
        let a = &r["assessment"];
        assert_eq!(a["engine"], "rigid", "{a}");
        assert_eq!(a["energy"], "2pi-integral", "{a}");
        assert_eq!(a["runs"], 32, "{a}");
        let mine = calibrate_verdicts(&a["verdict"]["Ok"]);
        let yes = |b: bool| if b { "yes" } else { "no" };
        let line = format!(
            "  assessment on rigid: plausible {}, converged {}, engines agree {}, robust {}, \
             learning settles {}, damped {}, phenomenon P1-P3 {} (",
            yes(mine[0]),
            yes(mine[1]),
            yes(mine[2]),
            yes(mine[3]),
            yes(mine[4]),
            yes(mine[5]),
            yes(mine[6])
        );
        let printed = format!("{line}`reach assess --config a/{name}.toml` gives the full report");
        let written = format!("{line}`reach assess --config {name}.toml` gives the full report");
        assert!(stdout.contains(&printed), "{printed:?} not in:\n{stdout}");
        assert!(txt.contains(&written), "{written:?} not in:\n{txt}");
        let path = format!("a/{name}.toml");
        let config = Config::load(Some(&d.join(&path)), &[])
            .unwrap()
            .into_inner();
        let theirs = match seen.iter().find(|(c, _)| *c == config) {
            Some((_, v)) => *v,
            None => {
                let out = format!("assess-{name}");
                let o = reach_in(&["assess", "--config", &path, "--out", &out], d);
                ok(&o);
                let v: serde_json::Value = serde_json::from_slice(
                    &std::fs::read(d.join(&out).join("assessment.json")).unwrap(),
                )
                .unwrap();
                let v = verdicts(&v);
                seen.push((config, v));
                v
            }
        };
        assert_eq!(mine, theirs, "{name}: calibrate against reach assess");
    }
    assert!(stdout.contains("then the assessment in"), "{stdout}");

    // --no-assess: the same files without the assessment, nothing else
    // changed.
    let skipped = reach_in(&args("b", false), d);
    ok(&skipped);
    let stdout = String::from_utf8(skipped.stdout).unwrap();
    assert!(!stdout.contains("assessment"), "{stdout}");
    let read = |p: &str| std::fs::read(d.join(p)).unwrap();
    for f in calibrate::output_names() {
        if !f.starts_with("calibration.txt") && !f.starts_with("calibration.json") {
            assert_eq!(read(&format!("a/{f}")), read(&format!("b/{f}")), "{f}");
        }
    }
    let without: String = txt
        .lines()
        .filter(|l| !l.starts_with("  assessment on "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(
        without,
        std::fs::read_to_string(d.join("b/calibration.txt")).unwrap()
    );
    let mut stripped = json.clone();
    for r in stripped["readings"].as_array_mut().unwrap() {
        r.as_object_mut().unwrap().remove("assessment");
    }
    let plain: serde_json::Value = serde_json::from_slice(&read("b/calibration.json")).unwrap();
    assert_eq!(stripped, plain);
    assert!(!String::from_utf8(read("b/calibration.json"))
        .unwrap()
        .contains("assessment"));
}

#[test]
fn a_reported_point_whose_runs_diverge_is_assessed_as_failing() {
    // At a 4-ms control period the paper's gains diverge in the first
    // steps: the assessment says so, as `reach assess` fails on the file.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = reach_in(
        &[
            "calibrate",
            "--budget",
            "6",
            "--engine",
            "rigid",
            "--set",
            "sim.control_period=0.004",
            "--quiet",
            "--out",
            "a",
        ],
        d,
    );
    ok(&o);
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert_eq!(
        stdout
            .matches("its runs failed: simulation diverged")
            .count(),
        4,
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("a/calibration.json")).unwrap()).unwrap();
    let err = json["readings"][0]["assessment"]["verdict"]["Err"]
        .as_str()
        .unwrap()
        .to_string();
    let o = reach_in(&["assess", "--config", "a/e-feedback.toml"], d);
    assert!(!o.status.success());
    assert!(
        common::stderr(&o).contains(&err),
        "{err:?} not in {}",
        common::stderr(&o)
    );
}
