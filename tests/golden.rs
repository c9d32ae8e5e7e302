//! Golden outputs: the bytes of the files `reach replicate` writes from its
//! simulations (the time series and Table I, paper and calibrated presets,
//! both engines), of a sweep's `summary.csv` and of `reach xval`'s tables are
//! pinned by their FNV-1a hashes. The hashes were recorded from the code
//! before the restructure into the pipeline layout, which changed none of
//! them (one has moved since, for the reason given beside it). A change to
//! any of these outputs must be deliberate: update the hash here, in the same
//! commit, saying why the bytes moved.

mod common;

use std::path::Path;

use tacit_reach::batch::rng::fnv1a64;
use tacit_reach::batch::sweep::{self, Options, Plan, Progress, Shard};
use tacit_reach::config::laws::Law;
use tacit_reach::config::laws::Lineup;
use tacit_reach::config::Config;
use tacit_reach::experiment;
use tacit_reach::replication::{self, suffix};
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::study::xval::{self, Tolerances};

fn hash_of(path: &Path) -> String {
    format!("{:016x}", fnv1a64(&std::fs::read(path).unwrap()))
}

/// Runs `preset`'s PD and tacit on `engine` as `reach replicate` does and
/// returns the hashes of pd, tacit and table1.
fn replicate_hashes(preset: &str, engine: EngineKind) -> [String; 3] {
    let dir = tempfile::tempdir().unwrap();
    let config = Config::preset(preset).unwrap();
    let sfx = suffix(engine);
    let mut runs = Vec::new();
    for kind in Law::PAPER {
        let csv = dir.path().join(format!("{}{sfx}.csv", kind.name()));
        runs.push(common::run_to(&config, kind, engine, Some(&csv)).unwrap());
    }
    let table = dir.path().join(format!("table1{sfx}.csv"));
    experiment::write_table1(
        &table,
        &Law::PAPER,
        &experiment::table1(&config, &runs[0], &runs[1]),
    )
    .unwrap();
    [
        hash_of(&dir.path().join(format!("pd{sfx}.csv"))),
        hash_of(&dir.path().join(format!("tacit{sfx}.csv"))),
        hash_of(&table),
    ]
}

/// `reach replicate`'s own path (`replication::replicate`, figures and
/// report included) on the paper preset: the series and Table I bytes, the
/// claims' verdicts and the summary's key numbers.
#[test]
fn reach_replicate_on_the_paper_preset() {
    let dir = tempfile::tempdir().unwrap();
    let config = Config::preset("paper").unwrap();
    let plan = replication::Plan::new(
        config,
        Lineup::paper(),
        vec![EngineKind::Ode],
        false,
        "paper",
    )
    .and_then(|p| p.writing_to(dir.path()))
    .unwrap();
    let rep = replication::replicate(&plan, &mut |_| {}).unwrap();
    let hashes = ["pd.csv", "tacit.csv", "table1.csv"].map(|f| hash_of(&dir.path().join(f)));
    assert_eq!(
        hashes,
        ["0b211ba54b146a52", "f23c9f204af7ccea", "074d91f1810f0e2a"]
    );
    let verdicts: Vec<String> = rep
        .claims()
        .iter()
        .map(|c| format!("{} {}", c.id, c.verdict))
        .collect();
    assert_eq!(
        verdicts,
        [
            "C1 replicated",
            "C2 partly",
            "C3 partly",
            "C4 replicated",
            "C5 partly",
            "C6 partly",
            "C7 partly"
        ]
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    let last = &summary["table1"][6];
    assert_eq!(last["time_s"], 60.0);
    assert_eq!(format!("{:.4}", last["pd_j"].as_f64().unwrap()), "10.9684");
    assert_eq!(
        format!("{:.4}", last["tacit_j"].as_f64().unwrap()),
        "10.7953"
    );
    assert_eq!(summary["pd"]["cycles"].as_array().unwrap().len(), 30);
    for f in [
        "claims.json",
        "claims.md",
        "report.md",
        "fig3_path.png",
        "fig_energy.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
}

/// The calibrated preset became the fidelity study's first-pass point (the
/// paper preset's readings with other shared gains), then, in the third
/// pass, its choice by the declared order; the earlier calibrated presets,
/// now `table1-level` and `table1-fit`, keep their pins.
#[test]
fn the_calibrated_preset_on_ode() {
    assert_eq!(
        replicate_hashes("table1-level", EngineKind::Ode),
        ["fc78a16f1d7eb43b", "c59b413c376bda93", "3f493e7ac653e23b"]
    );
    assert_eq!(
        replicate_hashes("paper-calibrated", EngineKind::Ode),
        ["4f040950d26ea28d", "aabb65248be57828", "0ce9eea8d11ddc99"]
    );
    assert_eq!(
        replicate_hashes("table1-fit", EngineKind::Ode),
        ["b10aabe287337c6f", "a9dea25956f54400", "f0c3c118dc448dc3"]
    );
}

/// The series moved when the rigid engine moved to the closed-form 3-link
/// dynamics (from c85f52ce05952271 and 5191fafb0d69347f): by at most
/// 3e-16 m in the endpoint, 5e-16 rad in the angles and 1.5e-14 N m in the
/// torques, round-off of the new arithmetic; Table I is the same bytes.
/// They moved again when the rigid engine's sine and cosine became its own
/// (`sim::trig`, shared with the batched engine's lanes, within 1 ulp of
/// libm's; from 83090057751d035b and e6c3ef4be24e73c4): by at most 2.5e-16 m
/// in the endpoint, 5.2e-16 rad in the angles, 5.8e-15 rad/s in the rates
/// and 1.3e-14 N m in the torques over the 60-s PD and tacit runs; Table I
/// and the cross-validation tables are the same bytes.
#[test]
fn the_paper_preset_on_the_rigid_engine() {
    assert_eq!(
        replicate_hashes("paper", EngineKind::Rigid),
        ["82c19adcbf17aad9", "e319def7645cdeb2", "b4cbac45637eafeb"]
    );
}

#[test]
fn the_example_sweep_summary() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/example.toml");
    let plan = Plan::from_file(&spec).unwrap();
    let opts = Options {
        out: dir.path().to_path_buf(),
        jobs: 2,
        shard: Shard::ALL,
        resume: false,
        any_version: false,
        series: false,
        progress: Progress::Quiet,
        stop_after: None,
    };
    sweep::run(&plan, &opts).unwrap();
    // Was ebb9c5fd60982528 until the records were read back with serde_json's
    // float_roundtrip: 3 of the 36 last-cycle values and some Table I cells
    // had been one ulp off the values the runs recorded.
    assert_eq!(hash_of(&dir.path().join("summary.csv")), "7c01b2d45fc12e9f");
}

#[test]
fn the_cross_validation_tables() {
    let config = Config::preset("paper").unwrap();
    let tol = Tolerances::default();
    let mut text = String::new();
    for kind in Law::PAPER {
        let c = xval::compare(&config, kind).unwrap();
        assert!(c.exceeded(&tol).is_empty(), "{}", c.format(&tol));
        text += &c.format(&tol);
    }
    assert_eq!(
        format!("{:016x}", fnv1a64(text.as_bytes())),
        "b035824468b9e10f",
        "{text}"
    );
}
