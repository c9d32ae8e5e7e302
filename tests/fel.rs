//! Feedback-error learning, the third registered law (issue 34): with no
//! learning (C = 0) it is PD bit for bit; it learns (its feedback share
//! falls and its torques leave PD's); `reach run --controller fel` runs,
//! and `reach replicate --controllers pd,tacit,fel` judges it against PD.

mod common;

use common::{files_in, ok, reach_in};
use tacit_reach::config::laws::Law;
use tacit_reach::{Config, RunOptions, Series};

fn config(law: &str, extra: &[&str]) -> tacit_reach::config::ValidConfig {
    let mut set = vec![
        format!("controller.kind={law}"),
        "sim.duration=20".to_string(),
        "sim.engine=rigid".to_string(),
    ];
    set.extend(extra.iter().map(|s| s.to_string()));
    Config::load_preset("paper", None, &set).unwrap()
}

fn run(law: &str, extra: &[&str]) -> (tacit_reach::RunResult, Series) {
    let c = config(law, extra);
    let mut s = Series::with_capacity(3, c.timing().samples());
    let r = tacit_reach::run(&c, RunOptions::new().observe(&mut s)).unwrap();
    (r, s)
}

#[test]
fn fel_is_registered_between_the_paper_s_laws_and_any_toy() {
    assert_eq!(&Law::names()[..3], ["pd", "tacit", "fel"]);
    let fel = Law::named("fel").unwrap();
    assert_eq!(fel.label(), "FEL");
    assert!(fel.keys().contains(&"controller.c"));
}

#[test]
fn without_learning_fel_is_pd_bit_for_bit() {
    let (pd, spd) = run("pd", &["controller.c=[0,0,0]"]);
    let (fel, sfel) = run("fel", &["controller.c=[0,0,0]"]);
    assert_eq!(pd.cycles, fel.cycles);
    assert_eq!(spd.tau, sfel.tau);
}

#[test]
fn fel_learns_away_from_pd() {
    let (pd, _) = run("pd", &[]);
    let (fel, _) = run("fel", &[]);
    let (p, f) = (pd.last_cycle().unwrap(), fel.last_cycle().unwrap());
    assert!(
        f.rms_error_m < p.rms_error_m,
        "FEL tracks no better than PD: {} against {} m",
        f.rms_error_m,
        p.rms_error_m
    );
}

#[test]
fn reach_runs_and_replicates_fel() {
    let dir = tempfile::tempdir().unwrap();
    ok(&reach_in(
        &[
            "run",
            "--controller",
            "fel",
            "--engine",
            "rigid",
            "--duration",
            "4",
            "--out",
            "fel.csv",
        ],
        dir.path(),
    ));
    assert!(dir.path().join("fel.csv").is_file());
    ok(&reach_in(
        &[
            "replicate",
            "--no-optimal",
            "--controllers",
            "pd,tacit,fel",
            "--engine",
            "rigid",
            "--no-assess",
            "--set",
            "sim.duration=6",
            "--out",
            "rep",
        ],
        dir.path(),
    ));
    let files = files_in(&dir.path().join("rep"));
    for f in [
        "fel_rigid.csv",
        "claims_fel.md",
        "claims_fel.json",
        "claims.md",
    ] {
        assert!(files.contains(&f.to_string()), "{f} missing: {files:?}");
    }
    let table = std::fs::read_to_string(dir.path().join("rep/table1_rigid.csv")).unwrap();
    assert!(table.lines().next().unwrap().contains("fel_j"), "{table}");
    let claims = std::fs::read_to_string(dir.path().join("rep/claims_fel.md")).unwrap();
    assert!(claims.contains("PD"), "{claims}");
}
