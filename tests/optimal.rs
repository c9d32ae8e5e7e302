//! The least-energy bound (issue 34), by checks that can fail: CMA-ES
//! against a brute-force grid on a 1-harmonic case; the optimum's torques
//! replayed on ODE reproduce its trajectory and energy; no realised
//! controller (PD, tacit learning, feedback-error learning, at two
//! presets) spends less than the bound at its own tracking error; and
//! `reach optimal` writes its files.

mod common;

use common::{files_in, ok, reach_in};
use tacit_reach::batch::optimal::{self, Budget, Criterion, Layout, Options};
use tacit_reach::{Config, EngineKind};

fn paper() -> tacit_reach::config::ValidConfig {
    Config::load_preset("paper", None, &[]).unwrap()
}

#[test]
fn cma_es_matches_a_brute_force_grid_on_one_harmonic() {
    let mut model = optimal::model_of(&paper(), 100).unwrap();
    let layout = Layout {
        harmonics: 1,
        deviates: false,
    };
    let found = optimal::search::minimise(
        &model,
        (layout, 0.0),
        Criterion::Energy,
        &[vec![0.0; 3]],
        Budget {
            evaluations: 1500,
            starts: 2,
            seed: 7,
        },
    );
    assert!(found.eval.feasible());
    // A grid of 0.1 rad over +-0.8 rad in each coefficient.
    let steps: Vec<f64> = (-8..=8).map(|k| f64::from(k) * 0.1).collect();
    let mut grid_best = f64::INFINITY;
    for &m in &steps {
        for &a in &steps {
            for &b in &steps {
                let e = model.evaluate(&[m, a, b], layout, 0.0, Criterion::Energy);
                if e.feasible() {
                    grid_best = grid_best.min(e.value);
                }
            }
        }
    }
    let v = found.eval.value;
    assert!(
        v <= grid_best + 1e-9,
        "CMA-ES {v} above the grid's {grid_best}"
    );
    assert!(
        grid_best <= 1.05 * v,
        "the grid's {grid_best} far above CMA-ES {v}"
    );
    // A fine grid about CMA-ES's point finds nothing clearly lower.
    let x = &found.x;
    let mut local = f64::INFINITY;
    for i in -3..=3 {
        for j in -3..=3 {
            for k in -3..=3 {
                let d = |n: i32| f64::from(n) * 0.01;
                let p = [x[0] + d(i), x[1] + d(j), x[2] + d(k)];
                let e = model.evaluate(&p, layout, 0.0, Criterion::Energy);
                if e.feasible() {
                    local = local.min(e.value);
                }
            }
        }
    }
    assert!(
        local >= v - 1e-3 * v,
        "a neighbour {local} below CMA-ES {v}"
    );
}

/// A budget small enough for the tests, large enough to hold the bound
/// below the controllers.
fn test_options() -> Options {
    let mut o = Options::standard();
    o.exact.evaluations = 2000;
    o.exact.starts = 2;
    o.front.evaluations = 1500;
    o.tolerances = vec![0.02, 0.03, 0.04, 0.06, 0.1];
    o
}

#[test]
fn the_optimum_replayed_on_ode_keeps_its_path_and_energy() {
    let mut o = test_options();
    o.tolerances = vec![0.05];
    o.front.evaluations = 10;
    let r = optimal::run(&paper(), &o).unwrap();
    let replay = r.replay.expect("replayed");
    assert_eq!(replay.engine, EngineKind::Ode);
    assert!(replay.rms_error_m < 0.002, "{replay:?}");
    assert!(replay.joint_rms_rad < 0.005, "{replay:?}");
    let rel = (replay.energy_j - r.exact.energy_j).abs() / r.exact.energy_j;
    assert!(
        rel < 0.01,
        "E {} against {}",
        replay.energy_j,
        r.exact.energy_j
    );
    assert!(replay.feedback_share < 0.05, "{replay:?}");
}

/// The parts of a configuration the bound depends on: the arm, the
/// world, the task and the ranges of motion.
fn bound_inputs(c: &Config) -> String {
    format!(
        "{:?} {:?} {:?} {:?}",
        c.arm, c.world, c.target, c.plausibility
    )
}

#[test]
fn no_controller_spends_less_than_the_bound_at_its_error() {
    let paper = paper();
    let mut o = test_options();
    o.replay = None;
    let r = optimal::run(&paper, &o).unwrap();
    assert!(r.exact.feasible);
    let mut last = f64::INFINITY;
    for p in &r.front {
        assert!(p.rms_error_m <= p.tolerance_m * (1.0 + 1e-9), "{p:?}");
        assert!(p.energy_j <= last + 1e-9, "the front rises at {p:?}");
        last = p.energy_j;
    }
    assert_eq!(r.controllers.len(), 3);
    let mut placed = vec![("paper", r.controllers.clone())];
    // The presets of other gains share the paper's arm and task, so the
    // same bound holds for them.
    for preset in ["paper-calibrated", "table1-level"] {
        let c = Config::load_preset(preset, None, &[]).unwrap();
        assert_eq!(bound_inputs(&c), bound_inputs(&paper), "{preset}");
        placed.push((
            preset,
            optimal::place(&c, &o.lineup, r.exact.energy_j, &r.front).unwrap(),
        ));
    }
    for (preset, controllers) in placed {
        for c in controllers {
            assert!(
                c.bound_j <= c.energy_j,
                "{preset}: {} spends {} J at {} m, below the bound {} J",
                c.controller,
                c.energy_j,
                c.rms_error_m,
                c.bound_j
            );
        }
    }
}

#[test]
fn reach_optimal_writes_its_files_and_refuses_bad_options() {
    let dir = tempfile::tempdir().unwrap();
    ok(&reach_in(
        &[
            "optimal",
            "--evaluations",
            "200",
            "--front-evaluations",
            "100",
            "--tolerances",
            "0.05,0.1",
            "--set",
            "sim.duration=6",
            "--out",
            "opt",
        ],
        dir.path(),
    ));
    let files = files_in(&dir.path().join("opt"));
    for f in tacit_reach::report::optimal::OUTPUT_NAMES {
        assert!(files.contains(&f.to_string()), "{f}: {files:?}");
    }
    let csv = std::fs::read_to_string(dir.path().join("opt/optimal.csv")).unwrap();
    assert!(csv.starts_with("t,x,y,target_x,target_y,theta1"), "{csv}");
    assert_eq!(csv.lines().count(), 401);
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("opt/optimal.json")).unwrap(),
    )
    .unwrap();
    assert!(json["exact"]["energy_j"].as_f64().unwrap() > 0.0);
    assert_eq!(json["front"].as_array().unwrap().len(), 2);
    // The help states the library's defaults, which the command takes.
    let help = reach_in(&["optimal", "--help"], dir.path());
    let help = String::from_utf8_lossy(&help.stdout).to_string();
    let s = Options::standard();
    let tolerances: Vec<String> = s.tolerances.iter().map(|t| t.to_string()).collect();
    for default in [
        s.harmonics.to_string(),
        s.samples.to_string(),
        s.exact.evaluations.to_string(),
        s.exact.starts.to_string(),
        tolerances.join(","),
    ] {
        assert!(
            help.contains(&format!("[default: {default}]")),
            "{default}: {help}"
        );
    }
    for bad in [
        &["--tolerances", "0.1,0.05"][..],
        &["--harmonics", "0"],
        &["--samples", "5"],
    ] {
        let mut args = vec!["optimal", "--out", "bad"];
        args.extend_from_slice(bad);
        let o = reach_in(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(!dir.path().join("bad").exists(), "{bad:?}");
    }
}

#[test]
fn an_infeasible_optimum_is_no_bound() {
    // An elbow bent backwards (the branch of every cycle) is out of the
    // elbow's 0-150 deg range: no cycle of the family is feasible.
    let c = Config::load_preset(
        "paper",
        None,
        &[
            "arm.initial_angles_deg=[60,-90,0]".into(),
            "sim.duration=4".into(),
            "sim.engine=rigid".into(),
        ],
    )
    .unwrap();
    let mut o = test_options();
    o.exact.evaluations = 50;
    o.front.evaluations = 20;
    o.tolerances = vec![0.05];
    o.replay = None;
    let r = optimal::run(&c, &o).unwrap();
    assert!(!r.exact.feasible && r.exact.range_excess_deg > 0.0);
    assert!(r.front.iter().all(|p| !p.feasible));
    for p in &r.controllers {
        assert!(p.bound_j.is_nan() && p.ratio.is_nan(), "{p:?}");
    }
    let md = tacit_reach::report::optimal::markdown(&r);
    assert!(md.contains("INFEASIBLE"), "{md}");
    // Runs shorter than a cycle are refused before the search.
    let short = Config::load_preset("paper", None, &["sim.duration=1".into()]).unwrap();
    let e = optimal::run(&short, &o).unwrap_err();
    assert!(e.to_string().contains("sim.duration"), "{e}");
}
