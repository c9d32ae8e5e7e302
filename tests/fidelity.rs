//! The assessment and the fidelity study in miniature: `reach assess` on a
//! short run writes every part and the same bytes for any thread count; bad
//! plausibility settings are refused by name; a one-regime study is
//! deterministic, confirms its shortlist on ODE, fits out of sample and
//! writes its map.

mod common;

use common::{ok, reach_in, stderr};
use tacit_reach::batch::fidelity::{self, Options, Regime};
use tacit_reach::config::Config;
use tacit_reach::sim::engine::EngineKind;

#[test]
fn assess_writes_every_part_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let run = |jobs: &str, out: &str| {
        let o = reach_in(
            &[
                "assess",
                "--engine",
                "rigid",
                "--duration",
                "6",
                "--jobs",
                jobs,
                "--out",
                out,
            ],
            dir.path(),
        );
        ok(&o);
        std::fs::read(dir.path().join(out).join("assessment.json")).unwrap()
    };
    let a = run("1", "a");
    let b = run("2", "b");
    assert!(a == b, "assessment.json depends on the thread count");
    let json: serde_json::Value = serde_json::from_slice(&a).unwrap();
    assert_eq!(json["engine"], "rigid");
    assert_eq!(json["convergence"].as_array().unwrap().len(), 3);
    assert_eq!(json["robustness"].as_array().unwrap().len(), 8);
    assert_eq!(json["other_engine"]["name"], "ode engine");
    assert_eq!(json["xval"].as_array().unwrap().len(), 2);
    assert_eq!(json["base"]["feedback_share"].as_array().unwrap().len(), 3);
    assert_eq!(
        json["base"]["plausibility"]["joints"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    for key in ["plausible", "converged", "agrees", "robust"] {
        assert!(json[key].is_boolean(), "{key}");
    }
    let md = std::fs::read_to_string(dir.path().join("a/assessment.md")).unwrap();
    for part in [
        "## Assessment",
        "### Range of motion",
        "### Tracking and feedback share per cycle",
        "### Convergence",
        "### Engine agreement",
        "### Robustness",
        "controller.k +10%",
        "physics step halved",
    ] {
        assert!(md.contains(part), "{part} missing");
    }
}

#[test]
fn bad_plausibility_settings_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (set, field) in [
        (
            "plausibility.range_of_motion_deg=[[10,0],[0,150],[-80,80]]",
            "plausibility.range_of_motion_deg[0]",
        ),
        (
            "plausibility.range_of_motion_deg=[[0,10]]",
            "plausibility.range_of_motion_deg",
        ),
        (
            "plausibility.max_rms_error_fraction=0",
            "plausibility.max_rms_error_fraction",
        ),
    ] {
        let o = reach_in(&["assess", "--set", set], dir.path());
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{set}: {}", stderr(&o));
    }
    let o = reach_in(&["assess", "--reading", "joules"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    // The study needs Table I's 60 s.
    let o = reach_in(
        &["fidelity", "--set", "sim.duration=10", "--out", "f"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("at least 60 s"), "{}", stderr(&o));
    // A default configuration prints no [plausibility] section.
    let o = reach_in(&["config"], dir.path());
    ok(&o);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("plausibility"));
}

fn tiny(jobs: usize) -> Options {
    let mut o = Options::standard(Config::preset("paper").unwrap());
    o.regimes = vec![Regime {
        control_period_s: 0.01,
        per_joint: false,
    }];
    o.points = 2;
    o.local_evals = 2;
    o.local_evals_per_joint = 0;
    o.fold_evals = 0;
    o.global_evals = 3;
    o.global_evals_per_joint = 0;
    // No 1-ms regime here: the power test plants nothing.
    o.power_plants = 1;
    o.shortlist = 1;
    o.mass_scales = vec![0.3, 0.7];
    o.jobs = jobs;
    o
}

/// The search's power on a small case: 6-s runs of the paper preset (Table
/// I at 2, 4 and 6 s) in a 1-ms regime, three targets planted at random
/// points and searched for as the study does: from the best of a 20-point
/// random phase, Nelder-Mead and CMA-ES with `budgets` (local, global)
/// evaluations. Its targets are its own: nothing here is the paper's.
/// Returns (reached, trials).
fn small_power_case(per_joint: bool, budgets: (usize, usize)) -> (usize, usize) {
    let mut base = Config::paper();
    base.sim.duration = 6.0;
    base.metrics.table_times = vec![2.0, 4.0, 6.0];
    let mut o = Options::standard(base.validated().unwrap());
    o.regimes = vec![Regime {
        control_period_s: 0.001,
        per_joint,
    }];
    o.points = 20;
    if per_joint {
        (o.local_evals_per_joint, o.global_evals_per_joint) = budgets;
    } else {
        (o.local_evals, o.global_evals) = budgets;
    }
    o.power_plants = 3;
    o.jobs = 2;
    let power = fidelity::power_test(&o).unwrap();
    assert_eq!(power.trials.len(), 3);
    for t in &power.trials {
        assert!(t.evals > 0 && t.evals <= budgets.0 + budgets.1, "{t:?}");
        assert_eq!(t.reached, t.best_rms <= fidelity::PLANTED_TOLERANCE);
        assert_eq!(t.planted.len(), if per_joint { 10 } else { 4 });
    }
    let (hit, n) = power.reached(&o.regimes, per_joint);
    assert_eq!(n, 3);
    assert!(
        hit >= 2,
        "only {hit} of 3 planted targets reached (per joint: {per_joint}): {power:?}"
    );
    (hit, n)
}

/// Shared gains (4 parameters): Nelder-Mead's 80 evaluations (the
/// study's) and CMA-ES's 150 (the study gives 200).
#[test]
fn the_global_search_reaches_planted_targets() {
    small_power_case(false, (80, 150));
}

/// Per-joint gains (10 parameters), where the third pass looks for the
/// credible points (issue 33): Nelder-Mead's 160 evaluations (the study's)
/// and CMA-ES's 300 (the study gives 600).
#[test]
fn the_global_search_reaches_planted_targets_with_per_joint_gains() {
    small_power_case(true, (160, 300));
}

#[test]
fn a_tiny_study_is_deterministic_and_writes_its_map() {
    let a = fidelity::study(&tiny(1)).unwrap();
    let b = fidelity::study(&tiny(2)).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    // 3 random points (the base's and 2 draws) and the Table I fit's seed,
    // x 4 readings; 4 local searches of 2 evaluations, and 2 on Table I
    // alone (the default energy reading's two integral modes); a search
    // whose best start failed does not run.
    let count = |phase| a.points.iter().filter(|p| p.phase == phase).count();
    assert_eq!(count(fidelity::Phase::Random), 12);
    assert_eq!(count(fidelity::Phase::Seed), 4);
    let (local, table) = (
        count(fidelity::Phase::Local),
        count(fidelity::Phase::TableFit),
    );
    assert!(
        local <= 8 && table <= 4 && local + table > 0,
        "{local} {table}"
    );
    // 2 global searches (one per integral mode) of at most 3 evaluations.
    let global = count(fidelity::Phase::Global);
    assert!(global > 0 && global <= 6, "{global}");
    assert!(a.power.trials.is_empty());
    assert_eq!(a.candidates.len(), 1);
    let c = &a.candidates[0];
    assert_eq!(c.config.sim.engine, EngineKind::Ode);
    assert_eq!(c.config.sim.substeps, 10);
    // Confirmed on ODE: the candidate's assessment ran there.
    let assessment = c.assessment.as_ref().unwrap();
    assert_eq!(assessment.engine, EngineKind::Ode);
    assert_eq!(a.folds.len(), 16);
    for f in &a.folds[1..] {
        assert_eq!(f.held_out.len(), 1);
        assert_eq!(f.objective.residuals.len(), 14);
    }
    assert_eq!(a.folds[0].held_out, (7..14).collect::<Vec<_>>());

    let dir = tempfile::tempdir().unwrap();
    let files = tacit_reach::report::fidelity::write(dir.path(), &a, &Config::paper()).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for n in [
        "points.csv",
        "compatibility.png",
        "compatibility.svg",
        "study.json",
        "fidelity.md",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} not written: {names:?}");
    }
    // The third pass chooses whatever the best point fails: always a
    // chosen.toml with a shortlist, never best.toml.
    assert_eq!(a.chosen, Some(0));
    assert!(!dir.path().join("best.toml").exists());
    let config = Config::load(Some(&dir.path().join("chosen.toml")), &[]).unwrap();
    assert_eq!(config, c.config);
    assert_eq!(c.standing.tiers.len(), 9);
    assert_eq!(
        c.standing.passes_all(),
        c.credible_and_phenomenon,
        "{:?}",
        c.standing
    );
    // The mass sensitivity: the chosen point at each scale, on ODE, the
    // gains kept; at the point's own scale the same scores as its own runs.
    let scales: Vec<f64> = a.mass_sensitivity.iter().map(|m| m.mass_scale).collect();
    assert_eq!(scales, vec![0.3, 0.7]);
    assert_eq!(
        a.mass_sensitivity[0].scored.residuals,
        c.confirmed.residuals
    );
    assert_ne!(
        a.mass_sensitivity[1].scored.residuals,
        c.confirmed.residuals
    );
    let csv = std::fs::read_to_string(dir.path().join("points.csv")).unwrap();
    assert_eq!(csv.lines().count(), a.points.len() + 1);
    let md = std::fs::read_to_string(dir.path().join("fidelity.md")).unwrap();
    for part in [
        "on libode 0.16",
        "## Table I alone",
        "## Shortlist, assessed on the confirmation engine",
        "## Compatibility map",
        "## Out of sample",
        "Leave one out",
        "| Table I 5 % |",
        "## The chosen point",
        "## Per regime: the best point at each tier",
        "## P2 against tracking: a measured trade-off",
        "## Mass sensitivity at the chosen point",
    ] {
        assert!(md.contains(part), "{part} missing");
    }
    for n in ["p2_tradeoff.png", "p2_tradeoff.svg"] {
        assert!(names.iter().any(|x| x == n), "{n} not written: {names:?}");
    }
}
