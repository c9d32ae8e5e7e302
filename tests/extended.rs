//! The extended experiments (issue 13): the decomposition on loaded runs,
//! C8 measured for both presets, one command for all of it, deterministic
//! output, and the sweep files of each experiment.

mod common;

use std::path::Path;

use common::{reach, stderr};
use tacit_reach::analysis::torques::decompose;
use tacit_reach::analysis::Verdict;
use tacit_reach::batch::sweep::Plan;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::control::Lesion;
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::sim::series::Series;
use tacit_reach::study::extended::{self, ExtendedOptions};

fn short() -> ExtendedOptions {
    ExtendedOptions {
        engine: EngineKind::Rigid,
        learn_s: 4.0,
        after_s: 4.0,
        frequencies: vec![0.5, 1.0],
        ..ExtendedOptions::default()
    }
}

/// The identity NET = MUS + GRAV + INT holds to round-off on the rigid
/// engine through a load taken mid-run: the decomposition follows the arm's
/// new dynamics from the step the load is taken.
#[test]
fn the_decomposition_holds_through_a_load_on_the_rigid_engine() {
    let mut config = Config::preset("table1-level").unwrap().into_inner();
    config.sim.duration = 6.0;
    config.load.mass = 0.5;
    config.load.at = 3.0;
    let mut s = Series::with_capacity(3, config.timing().samples());
    common::run_observed(&config, Law::TACIT, EngineKind::Rigid, &mut s).unwrap();
    let d = decompose(&s, &config).unwrap();
    let scale = d.mus.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(
        d.residual_max_nm < 1e-9 * scale.max(1.0),
        "{}",
        d.residual_max_nm
    );
    // Decomposed as if unloaded, the identity fails after the load.
    let mut unloaded = config.clone();
    unloaded.load = Default::default();
    let wrong = decompose(&s, &unloaded).unwrap();
    assert!(wrong.residual_max_nm > 1e-3, "{}", wrong.residual_max_nm);
}

#[test]
fn c8_load_lesion_and_speed_are_measured_for_both_presets() {
    let study = extended::run(&short()).unwrap();
    assert_eq!(study.presets.len(), 2);
    for p in &study.presets {
        let m = &p.mechanism;
        assert_ne!(m.c8.verdict, Verdict::NotMeasured, "{}", p.preset);
        assert!(m.c8.cancellation.iter().flatten().all(|c| c.is_finite()));
        // The rigid engine: the identity to round-off.
        assert!(m.tacit.residual_max_nm < 1e-9 * m.tacit.torque_max_nm.max(1.0));
        // PD's feedback share is 1 by construction; the load and lesion
        // runs cover learn + after.
        assert!(m
            .pd
            .cycles
            .iter()
            .all(|c| (c.feedback_share - 1.0).abs() < 1e-12));
        assert_eq!(p.load.runs[1].cycles.len(), 4);
        assert_eq!(p.lesion.runs.len(), 4);
        // Reset erases what was learned: the next cycle's feedback share
        // rises toward PD's 1; hold keeps the learned share.
        let after = |r: usize| p.lesion.runs[r].cycles[2].feedback_share;
        assert!(
            after(3) > after(2),
            "{}: reset {} hold {}",
            p.preset,
            after(3),
            after(2)
        );
        assert_eq!(p.speed.len(), 2);
        assert_eq!(p.speed[0].verdicts.len(), 8);
    }
}

#[test]
fn one_command_writes_every_table_and_figure_the_same_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let run = |jobs: &str, out: &Path| {
        let o = reach(&[
            "extended",
            "--engine",
            "rigid",
            "--learn",
            "4",
            "--after",
            "4",
            "--frequencies",
            "0.5,1",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run("1", &a);
    run("2", &b);
    for name in tacit_reach::report::extended::output_names(&short().presets) {
        let (x, y) = (
            std::fs::read(a.join(&name)).unwrap(),
            std::fs::read(b.join(&name)).unwrap(),
        );
        assert!(x == y, "{name} differs between 1 and 2 threads");
    }
    let md = std::fs::read_to_string(a.join("extended.md")).unwrap();
    for needle in [
        "on libode 0.16",
        "C8 (",
        "Load: 0.5 kg",
        "Lesion",
        "Speed",
        "12.0 %",
        "16.0 %",
    ] {
        assert!(md.contains(needle), "{needle} missing");
    }
    // Bad flags are input errors, before anything runs.
    for args in [
        &["extended", "--learn", "-1"][..],
        &["extended", "--load-kg", "0"],
        &["extended", "--presets", "nope"],
        &["extended", "--frequencies", "0.3"],
        &["extended", "--learn", "1"],
        &["extended", "--set", "sim.nope=1"],
    ] {
        let mut v = args.to_vec();
        let out = dir.path().join("bad");
        v.extend(["--engine", "rigid", "--out", out.to_str().unwrap()]);
        let o = reach(&v);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} left a folder");
    }
}

/// The sweep files of each experiment plan, with the keys they vary.
#[test]
fn the_experiment_sweeps_plan() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let speed = Plan::from_file(&root.join("speed.toml")).unwrap();
    let freqs: Vec<f64> = speed
        .runs
        .iter()
        .map(|r| speed.config(r).unwrap().target.frequency)
        .collect();
    assert_eq!(freqs, [0.25, 0.25, 0.5, 0.5, 1.0, 1.0]);
    let load = Plan::from_file(&root.join("load.toml")).unwrap();
    let c = load.config(&load.runs[5]).unwrap();
    assert_eq!((c.load.mass, c.load.at, c.sim.duration), (0.5, 60.0, 120.0));
    let lesion = Plan::from_file(&root.join("lesion.toml")).unwrap();
    let kinds: Vec<Lesion> = lesion
        .runs
        .iter()
        .map(|r| lesion.config(r).unwrap().lesion.kind)
        .collect();
    assert_eq!(kinds, [Lesion::None, Lesion::Hold, Lesion::Reset]);
}
