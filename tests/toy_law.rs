//! A control law added as one file and one registration line runs through
//! every part with no other change: the toy law `zero`
//! (src/config/laws/zero.rs, zero torque), registered in a test-only build
//! (`cargo test --features toy-law --test toy_law`, which `make test`
//! runs), through the replication's computation and its files, a sweep,
//! the command line's help, the batched engine's scalar fallback and the
//! search space. The Python module's part is python/tests/test_laws.py.
#![cfg(feature = "toy-law")]

mod common;

use common::{ok, reach};

use tacit_reach::config::laws::{Law, Lineup};
use tacit_reach::experiment::batched::shares_lanes;
use tacit_reach::replication::{self, Plan};
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::Config;

fn zero() -> Law {
    Law::named("zero").expect("the toy law is registered")
}

fn short() -> tacit_reach::ValidConfig {
    Config::load_preset("paper", None, &["sim.duration=6".into()]).unwrap()
}

#[test]
fn the_toy_law_is_registered_after_the_paper_s() {
    assert_eq!(Law::names(), ["pd", "tacit", "fel", "zero"]);
    let z = zero();
    assert!(z.keys().is_empty() && z.axes().is_empty());
    // No form in the lanes: its runs take the scalar path.
    let c = short().for_run(z, EngineKind::Rigid);
    assert!(!shares_lanes(&c));
    assert!(shares_lanes(
        &short().for_run(Law::TACIT, EngineKind::Rigid)
    ));
    // The search space of a lineup with it is the paper's: it moves nothing.
    let l = Lineup::parse("pd,tacit,zero").unwrap();
    assert_eq!(l.axes().len(), Lineup::paper().axes().len());
}

#[test]
fn the_replication_computes_and_judges_the_toy_law() {
    let lineup = Lineup::parse("pd,tacit,zero").unwrap();
    let plan = Plan::new(short(), lineup, vec![EngineKind::Rigid], false, "paper").unwrap();
    let rep = replication::compute(&plan, &mut |_| {}).unwrap();
    let runs = &rep.engines[0].runs;
    assert_eq!(
        runs.iter().map(|r| r.law).collect::<Vec<_>>(),
        [Law::PD, Law::TACIT, zero()]
    );
    // Zero torque throughout, so no energy: the arm hangs under gravity.
    let z = &runs[2];
    assert!(z.series.tau.iter().all(|c| c.iter().all(|&t| t == 0.0)));
    assert!(z.result.cycles.iter().all(|c| c.energy_j == 0.0));
    // Table I has its column; each learner is judged against PD.
    let row = &rep.engines[0].table[0];
    assert_eq!(row.energy(zero()), Some(0.0));
    assert_eq!(rep.judged.len(), 2);
    assert_eq!(rep.judged[1].laws, [Law::PD, zero()]);
    assert_eq!(rep.verdict.len(), 2);
    // The claims name it by its label.
    let c5 = &rep.judged[1].claims[4];
    assert!(
        c5.reason.starts_with("zero's shoulder torque"),
        "{}",
        c5.reason
    );
    // The paper's two laws are judged as the paper's pair would be.
    let pair = Plan::new(
        short(),
        Lineup::paper(),
        vec![EngineKind::Rigid],
        false,
        "paper",
    )
    .unwrap();
    let paper = replication::compute(&pair, &mut |_| {}).unwrap();
    assert_eq!(paper.judged[0], rep.judged[0]);
}

#[test]
fn replicate_writes_a_column_and_claims_per_learner() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let o = reach(&[
        "replicate",
        "--no-optimal",
        "--set",
        "sim.duration=6",
        "--engine",
        "rigid",
        "--no-assess",
        "--controllers",
        "pd,tacit,zero",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o);
    for f in [
        "zero_rigid.csv",
        "claims.json",
        "claims_zero.json",
        "claims_zero.md",
        "verdict.md",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let table = std::fs::read_to_string(out.join("table1_rigid.csv")).unwrap();
    assert!(
        table.starts_with("time_s,pd_j,tacit_j,zero_j,paper_pd_j,paper_tacit_j\n"),
        "{table}"
    );
    let claims: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("claims_zero.json")).unwrap()).unwrap();
    assert!(claims["pd"].is_object() && claims["zero"].is_object());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Claims: zero against PD"), "{report}");
    assert!(report.contains("| zero, ours |"), "{report}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("zero against pd:"), "{stdout}");
}

#[test]
fn a_sweep_runs_the_toy_law_on_the_scalar_path() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        "controllers = [\"pd\", \"zero\"]\n[base]\nset = [\"sim.duration=4\", \"sim.engine=\\\"rigid\\\"\"]\n\
         [[axis]]\nkey = \"controller.k\"\nvalues = [80.0, 120.0]\n",
    )
    .unwrap();
    let out = dir.path().join("sweep");
    ok(&reach(&[
        "sweep",
        spec.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]));
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "{summary}");
    assert_eq!(
        rows.iter().filter(|r| r.contains(",zero,")).count(),
        2,
        "{summary}"
    );
}

#[test]
fn the_help_lists_the_toy_law() {
    for args in [["run", "--help"], ["replicate", "--help"]] {
        let o = reach(&args);
        ok(&o);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("zero"), "{text}");
    }
    ok(&reach(&[
        "run",
        "--controller",
        "zero",
        "--duration",
        "2",
        "--set",
        "sim.engine=\"rigid\"",
    ]));
}
