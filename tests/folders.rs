//! One output-folder discipline for every command (issue 25): staging names
//! that match exactly, recovery that never moves a temporary into place,
//! liveness told by locks rather than process ids, one writer per folder,
//! and signals that no worker thread can race. The refusals before any
//! work, links, mount points, merges and standard streams are
//! tests/folder_refusals.rs. Each test reproduces a failure the hostile
//! pass found.

mod common;

use std::time::Duration;

use common::folders::*;
use common::{files_in, ok, reach_in, stderr};

#[test]
fn a_target_never_claims_the_staging_folders_of_a_longer_name() {
    let dir = tempfile::tempdir().unwrap();
    // What a killed `--out out.5000` left: its old folder's `calibrated/`
    // and a user's notes, not yet moved back.
    let other = dir.path().join(".out.5000.4000000000.abcdefgh.reach-new");
    std::fs::create_dir_all(other.join("calibrated")).unwrap();
    std::fs::write(other.join("notes.txt"), "out.5000's").unwrap();
    ok(&replicate(dir.path(), "out"));
    assert!(other.join("notes.txt").exists() && other.join("calibrated").is_dir());
    let out = files_in(&dir.path().join("out"));
    assert!(
        !out.iter().any(|f| f == "notes.txt" || f == "calibrated"),
        "{out:?}"
    );
    // And a live one: a replication of out.5000 running while one of out
    // starts (the first used to lose its staging folder and exit 1).
    std::fs::remove_dir_all(&other).unwrap();
    let long = spawn_in(
        &[
            "replicate",
            "--no-assess",
            "--no-optimal",
            "--engine",
            "rigid",
            "--set",
            "sim.duration=40",
            "--out",
            "out.5000",
        ],
        dir.path(),
    );
    wait_until("out.5000's staging folder appears", || {
        files_in(dir.path())
            .iter()
            .any(|f| f.starts_with(".out.5000.") && f.ends_with(".reach-new"))
    });
    ok(&replicate(dir.path(), "out"));
    let o = long.wait_with_output().unwrap();
    assert!(o.status.success(), "out.5000: {}", stderr(&o));
    assert!(dir.path().join("out.5000/report.md").is_file());
}

#[test]
fn recovery_never_carries_a_temporary_into_the_results() {
    let dir = tempfile::tempdir().unwrap();
    ok(&replicate(dir.path(), "results"));
    // A new set a kill cut off before its swap (marked unswapped), with a
    // partial series under its temporary name.
    let partial = dir.path().join(".results.4000000000.abcdefgh.reach-new");
    std::fs::create_dir(&partial).unwrap();
    std::fs::write(partial.join(".reach-unswapped"), "").unwrap();
    std::fs::write(
        partial.join(".pd.csv.4000000000.abcdefgh.reach-tmp"),
        "time,half",
    )
    .unwrap();
    // An old folder a kill cut off after its swap: a user's file to give
    // back, and a temporary that must stay out.
    let old = dir.path().join(".results.4000000001.abcdefgh.reach-new");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join(".reach-old"), "").unwrap();
    std::fs::write(old.join("notes.txt"), "mine").unwrap();
    std::fs::write(old.join(".tacit.csv.4000000001.abcdefgh.reach-tmp"), "half").unwrap();
    ok(&replicate(dir.path(), "results"));
    let results = dir.path().join("results");
    assert_eq!(machinery(&results), Vec::<String>::new());
    assert!(results.join("notes.txt").exists());
    assert!(!partial.exists() && !old.exists());
    assert_eq!(machinery(dir.path()), Vec::<String>::new());
}

#[test]
fn interrupted_plots_leave_nothing_and_exit_with_the_signal() {
    use rustix::process::Signal;
    let dir = tempfile::tempdir().unwrap();
    let series = dir.path().join("s");
    std::fs::create_dir(&series).unwrap();
    ok(&rigid_run(dir.path(), "s/pd.csv", "60"));
    // The whole set a plot writes, and a clean folder again.
    ok(&reach_in(&["plot", "s/pd.csv"], dir.path()));
    let complete = files_in(&series);
    assert!(complete.len() > 1, "{complete:?}");
    let only_series = vec!["pd.csv".to_string()];
    let clean = || {
        for f in files_in(&series).iter().filter(|f| *f != "pd.csv") {
            std::fs::remove_file(series.join(f)).unwrap();
        }
    };
    clean();
    let signals = [(Signal::INT, 130), (Signal::TERM, 143), (Signal::HUP, 129)];
    let mut cut_short = 0;
    for i in 0..60 {
        let (sig, code) = if i % 10 == 9 {
            signals[1 + (i / 10) % 2]
        } else {
            signals[0]
        };
        let child = spawn_in(&["plot", "s/pd.csv"], dir.path());
        // 0.1 s on average, spread so that the signal lands in every phase
        // (reading, drawing on the worker threads, renaming).
        std::thread::sleep(Duration::from_millis(40 + (i as u64 * 37) % 130));
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        let left = files_in(&series);
        if left == only_series {
            // Cut short: nothing of the set, and the signal's status.
            assert_eq!(
                o.status.code(),
                Some(code),
                "plot {i}, {sig:?}: {}",
                stderr(&o)
            );
            cut_short += 1;
        } else {
            // A plot that had put its set in place when the signal came (an
            // optimised build draws a 60-s run in about 0.1 s): the whole
            // set, never a part of it or a temporary.
            assert_eq!(left, complete, "plot {i} left part of its set");
            assert!(
                [Some(0), Some(code)].contains(&o.status.code()),
                "plot {i}, {sig:?}: {}",
                stderr(&o)
            );
            clean();
        }
    }
    // Not vacuous: most signals land before the set is in place.
    assert!(
        cut_short >= 30,
        "only {cut_short} of 60 plots were cut short"
    );
}

#[test]
fn an_interrupted_parallel_sweep_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let spec = spec(dir.path(), 8, 4.0);
    for (i, delay_ms) in [150u64, 400, 700, 1000].into_iter().enumerate() {
        let out = format!("out{i}");
        let child = spawn_in(
            &[
                "sweep",
                spec.to_str().unwrap(),
                "--jobs",
                "2",
                "--quiet",
                "--out",
                &out,
            ],
            dir.path(),
        );
        std::thread::sleep(Duration::from_millis(delay_ms));
        signal(&child, rustix::process::Signal::INT);
        let o = child.wait_with_output().unwrap();
        assert!(
            matches!(o.status.code(), Some(130) | Some(0)),
            "{}",
            stderr(&o)
        );
        let out = dir.path().join(&out);
        if out.exists() {
            assert_eq!(machinery(&out), Vec::<String>::new(), "after {delay_ms} ms");
        }
    }
}

#[test]
fn two_writers_of_one_folder_give_one_success_and_one_clear_refusal() {
    let dir = tempfile::tempdir().unwrap();
    // Long enough that the first sweep still holds its folder when the
    // second starts: runs of 20 s took well under a second, and the second
    // writer, started after it, once found the folder free (status 0).
    let long = spec(dir.path(), 6, 200.0);
    let short = spec(dir.path(), 1, 2.0);
    let first = spawn_in(
        &["sweep", long.to_str().unwrap(), "--quiet", "--out", "out"],
        dir.path(),
    );
    wait_until("the first sweep takes its folder", || {
        lock_held(&dir.path().join(".out.reach-lock"))
    });
    let second = reach_in(
        &["sweep", short.to_str().unwrap(), "--quiet", "--out", "out"],
        dir.path(),
    );
    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    assert!(
        stderr(&second).contains("is being written by another command")
            && stderr(&second).contains(&format!("reach process {}", first.id())),
        "{}",
        stderr(&second)
    );
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // The plan and the summary agree: 12 runs, 12 rows.
    let summary = std::fs::read_to_string(dir.path().join("out/summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 12);
    let plan = tacit_reach::batch::sweep::read_plan(&dir.path().join("out")).unwrap();
    assert_eq!(plan.plan.runs.len(), 12);
    assert_eq!(machinery(&dir.path().join("out")), Vec::<String>::new());

    // A folder swapped in whole: its lock is beside it.
    let results = dir.path().join("results");
    let lock = tacit_reach::io::lock::beside(&results).unwrap();
    let held = tacit_reach::io::FolderLock::acquire(&lock, &results).unwrap();
    let o = replicate(dir.path(), "results");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is being written by another command"));
    assert!(!results.exists());
    drop(held);
    ok(&replicate(dir.path(), "results"));
    // A sweep and a command replacing the folder whole share one lock: a
    // merge or a replication cannot replace a folder a sweep is writing.
    let lock = tacit_reach::io::lock::beside(&dir.path().join("out")).unwrap();
    let held = tacit_reach::io::FolderLock::acquire(&lock, &dir.path().join("out")).unwrap();
    let o = reach_in(
        &["sweep", short.to_str().unwrap(), "--quiet", "--out", "out"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = reach_in(&["merge", "out", "--out", "out"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is being written by another command"));
    drop(held);
}

#[test]
fn a_sweep_cut_off_over_an_older_folder_leaves_no_summary_of_another_plan() {
    let dir = tempfile::tempdir().unwrap();
    let a = spec(dir.path(), 2, 2.0);
    let b = spec(dir.path(), 1, 2.0);
    ok(&reach_in(
        &["sweep", a.to_str().unwrap(), "--quiet", "--out", "out"],
        dir.path(),
    ));
    let o = reach_in(
        &[
            "sweep",
            b.to_str().unwrap(),
            "--quiet",
            "--stop-after",
            "1",
            "--out",
            "out",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = dir.path().join("out");
    let plan = tacit_reach::batch::sweep::read_plan(&out).unwrap();
    assert_eq!(plan.plan.runs.len(), 2, "the new plan stands");
    assert!(
        !out.join("summary.csv").exists(),
        "the old plan's summary must not stand beside the new plan"
    );
    // Resumed, the sweep completes its own summary.
    ok(&reach_in(
        &[
            "sweep",
            b.to_str().unwrap(),
            "--quiet",
            "--resume",
            "--out",
            "out",
        ],
        dir.path(),
    ));
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 2);
}
