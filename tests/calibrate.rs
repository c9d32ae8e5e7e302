//! `reach calibrate` in miniature: deterministic whatever the number of
//! workers, and its configurations reproduce the fit they report.

use tacit_reach::batch::calibrate::{self, Measure, Options, Space};
use tacit_reach::config::Config;
use tacit_reach::experiment;
use tacit_reach::paper::TABLE1 as PAPER_TABLE1;
use tacit_reach::sim::control::ControllerKind;
use tacit_reach::sim::engine::EngineKind;

fn options(jobs: usize) -> Options {
    Options {
        base: Config::paper(),
        engine: EngineKind::Ode,
        budget: 18,
        seed: 5,
        jobs,
        space: Space::default(),
        progress: false,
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
    let pd = experiment::run(&config, ControllerKind::Pd, EngineKind::Ode, None).unwrap();
    let dt = config.sim.control_period;
    let e2 = tacit_reach::sim::metrics::window_ending_at(&pd.cycles, PAPER_TABLE1[0].0, dt)
        .unwrap()
        .energy_j;
    assert_eq!(Some(e2), best.best.cells[0].model_j);
    let csv = std::fs::read_to_string(dir.path().join("calibration.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 15);
}

#[test]
fn the_calibrated_preset_is_selectable() {
    let reach = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_reach"))
            .args(args)
            .output()
            .unwrap()
    };
    let out = reach(&["config", "--preset", "paper-calibrated"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let shown: Config = toml::from_str(&text).unwrap();
    assert_eq!(shown, Config::preset("paper-calibrated").unwrap());
    let out = reach(&["config", "--preset", "paper"]);
    let shown: Config = toml::from_str(&String::from_utf8(out.stdout).unwrap()).unwrap();
    assert_eq!(shown, Config::paper());
    let out = reach(&["run", "--preset", "bogus"]);
    assert_eq!(out.status.code(), Some(2));
}
