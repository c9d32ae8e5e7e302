//! Runs shorter than the paper's 60 s (issue 37, class E): a measure that
//! needs a window the run does not have is "not measured", never judged.
//! Table I's cells past the run's end say so (table1.csv, report.md), the
//! verdicts' Table I row is not measured, and no claim compares a window
//! with itself (C6 from 10 s to a last window ending at 10 s, C2 a first
//! cycle that is the last).

mod common;

use std::path::Path;

use common::{ok, reach_in};
use serde_json::Value;

/// `reach replicate --no-assess` with `sets` on `engine` into a scratch
/// folder; the folder's path is passed to `check`.
fn replicated(engine: &str, sets: &[&str], check: impl FnOnce(&Path)) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "replicate",
        "--no-assess",
        "--no-optimal",
        "--engine",
        engine,
        "--out",
        "out",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    ok(&reach_in(&args, dir.path()));
    check(&dir.path().join("out"));
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

/// table1 CSV's rows: (time, the energies of PD and tacit as written).
fn table_rows(csv: &str) -> Vec<(String, String, String)> {
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,pd_j,tacit_j,paper_pd_j,paper_tacit_j"
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 5, "{l}");
            (f[0].into(), f[1].into(), f[2].into())
        })
        .collect()
}

/// Every row of Table I at a time in `missing` says "not measured" for
/// both controllers; every other row is two numbers.
fn table_says(dir: &Path, csv: &str, missing: &[&str]) {
    for (t, pd, tacit) in table_rows(&read(dir, csv)) {
        if missing.contains(&t.as_str()) {
            assert_eq!(
                (pd.as_str(), tacit.as_str()),
                ("not measured", "not measured"),
                "{t}"
            );
        } else {
            assert!(
                pd.parse::<f64>().is_ok() && tacit.parse::<f64>().is_ok(),
                "{t}: {pd} {tacit}"
            );
        }
    }
    let report = read(dir, "report.md");
    for t in missing {
        let row = format!("| {t} | not measured |");
        assert!(report.contains(&row), "report.md lacks {row:?}");
    }
    let verdict = read(dir, "verdict.md");
    let row = verdict
        .lines()
        .find(|l| l.starts_with("| Table I |"))
        .unwrap();
    if missing.is_empty() {
        assert!(!row.contains("not measured"), "{row}");
    } else {
        let times = format!("no window ending at {} s", missing.join(", "));
        assert!(
            row.contains("**not measured**") && row.contains(&times),
            "{row}"
        );
    }
}

/// The claim `id` of claims.json: (verdict, reason).
fn claim(dir: &Path, id: &str) -> (String, String) {
    let json: Value = serde_json::from_str(&read(dir, "claims.json")).unwrap();
    let c = json["claims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == id)
        .unwrap();
    let s = |k: &str| c[k].as_str().unwrap().to_string();
    (s("verdict"), s("reason"))
}

/// The verdicts' row of `id` in verdict.md.
fn verdict_row(dir: &Path, id: &str) -> String {
    let verdict = read(dir, "verdict.md");
    let head = format!("| {id} |");
    verdict
        .lines()
        .find(|l| l.starts_with(&head))
        .unwrap()
        .to_string()
}

/// The case: a 10-s run. Table I's 20-60 s cells are not measured
/// (they were blank), and C6 is not measured (it was "partly", the window
/// ending at 10 s compared with itself).
#[test]
fn a_ten_second_run_measures_no_window_it_lacks() {
    replicated("ode", &["sim.duration=10"], |out| {
        table_says(out, "table1.csv", &["20", "30", "40", "50", "60"]);
        let (verdict, reason) = claim(out, "C6");
        assert_eq!(verdict, "not measured", "{reason}");
        assert!(reason.contains("after the one ending at 10 s"), "{reason}");
        let row = verdict_row(out, "C6");
        assert!(row.contains("**not measured**"), "{row}");
        let md = read(out, "claims.md");
        assert!(!md.contains("E, window ending at 10 s: 10.97 J<br>E, window ending at 10 s"));
    });
}

/// Held out: 11 s on the rigid engine, the last complete window still the
/// one ending at 10 s (the last second is no window).
#[test]
fn an_eleven_second_run_on_the_rigid_engine_is_not_judged_on_c6() {
    replicated("rigid", &["sim.duration=11"], |out| {
        table_says(out, "table1_rigid.csv", &["20", "30", "40", "50", "60"]);
        assert_eq!(claim(out, "C6").0, "not measured");
    });
}

/// Held out: 35 s, windows 40-60 s missing; C6 has a window after 10 s (34
/// s) and is judged on it. A 59-s run lacks the 60-s window: it lies
/// partly past the run's end, and is not measured either.
#[test]
fn runs_of_35_and_59_seconds_lack_their_late_windows() {
    replicated("rigid", &["sim.duration=35"], |out| {
        table_says(out, "table1_rigid.csv", &["40", "50", "60"]);
        let (verdict, reason) = claim(out, "C6");
        assert_ne!(verdict, "not measured", "{reason}");
        assert!(read(out, "claims.md").contains("E, window ending at 34 s"));
    });
    replicated("rigid", &["sim.duration=59"], |out| {
        table_says(out, "table1_rigid.csv", &["60"]);
    });
}

/// Held out: one complete cycle (3 s). C2's first cycle is its last, so C2
/// is not measured (it compared the cycle with itself); C6 and C8 lack
/// their windows; C1 needs only the one cycle and is judged.
#[test]
fn a_run_of_one_cycle_judges_no_change_over_time() {
    replicated("ode", &["sim.duration=3"], |out| {
        table_says(out, "table1.csv", &["10", "20", "30", "40", "50", "60"]);
        let (verdict, reason) = claim(out, "C2");
        assert_eq!(verdict, "not measured", "{reason}");
        assert!(reason.contains("second complete cycle"), "{reason}");
        assert_eq!(claim(out, "C6").0, "not measured");
        assert_ne!(claim(out, "C1").0, "not measured");
        assert!(verdict_row(out, "C8").contains("**not measured**"));
        let row = verdict_row(out, "C2");
        assert!(
            row.contains("**not measured**: no second complete cycle"),
            "{row}"
        );
    });
}
