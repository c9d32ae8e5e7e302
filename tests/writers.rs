//! Every command that writes in a folder takes its lock, and every name
//! the output machinery makes fits `NAME_MAX` whenever the final name does.
//!
//! - A command replacing a folder whole (replicate, merge, a sweep) holds
//!   it alone; a command writing files of its own in it, one by one or as
//!   a set renamed in together (run, animate, a model export, plot,
//!   assess, man), shares it with others of its kind, but not with the
//!   first. Every lock is let go, and its file removed, by the exit.
//! - A 250-byte file or folder name is written, not refused after the work
//!   for its temporary's or staging folder's name.

mod common;

use std::path::Path;

use common::{ok, reach_in, stderr};
use tacit_reach::io::{lock, Access, FolderLock};

/// A short rigid run into `dir/out`.
fn run_into(dir: &Path, out: &str) -> std::process::Output {
    reach_in(
        &["run", "--engine", "rigid", "--duration", "2", "--out", out],
        dir,
    )
}

fn busy(o: &std::process::Output, what: &str) {
    assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(o));
    assert!(
        stderr(o).contains("is being written by another command"),
        "{what}: {}",
        stderr(o)
    );
}

/// While M is held whole (as `reach replicate --out M` holds it), every
/// writer in M is refused before it runs: the issue's `assess --out M`,
/// then held out: plot, man, run, animate and a model export into M.
#[test]
fn writers_in_a_folder_held_whole_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("M");
    std::fs::create_dir(&m).unwrap();
    ok(&run_into(dir.path(), "M/pd.csv"));
    let held = FolderLock::acquire(&lock::beside(&m).unwrap(), &m).unwrap();
    let before = common::files_in(&m);
    let quick = ["--duration", "2", "--engine", "rigid"];
    let assess: Vec<&str> = ["assess", "--out", "M"]
        .iter()
        .chain(&quick)
        .copied()
        .collect();
    busy(&reach_in(&assess, dir.path()), "assess");
    busy(&reach_in(&["plot", "M/pd.csv"], dir.path()), "plot");
    busy(&reach_in(&["man", "--out", "M"], dir.path()), "man");
    busy(&run_into(dir.path(), "M/tacit.csv"), "run");
    busy(
        &reach_in(&["animate", "M/pd.csv", "--to", "0.1"], dir.path()),
        "animate",
    );
    busy(
        &reach_in(
            &["model", "export", "--format", "mjcf", "--out", "M/arm.xml"],
            dir.path(),
        ),
        "model export",
    );
    assert_eq!(common::files_in(&m), before, "nothing written in M");
    drop(held);
    ok(&reach_in(&["plot", "M/pd.csv"], dir.path()));
    ok(&reach_in(&["man", "--out", "M"], dir.path()));
    assert_eq!(
        lock_files(dir.path()),
        Vec::<String>::new(),
        "every lock let go"
    );
}

/// The lock files under `dir`.
fn lock_files(dir: &Path) -> Vec<String> {
    common::files_in(dir)
        .into_iter()
        .filter(|n| n.ends_with(".reach-lock"))
        .collect()
}

/// While a writer of its own files holds M (shared), others may write
/// there too (a run named from outside, a run and a plot in `.`, which is
/// the same lock), but nothing that replaces M whole.
#[test]
fn writers_of_single_files_share_a_folder_and_keep_out_whole_writers() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("M");
    std::fs::create_dir(&m).unwrap();
    let held = lock::of_folder(&m, Access::Files).unwrap();
    ok(&run_into(dir.path(), "M/pd.csv"));
    ok(&run_into(&m, "tacit.csv"));
    ok(&reach_in(&["plot", "pd.csv"], &m));
    let o = reach_in(
        &["replicate", "--no-assess", "--no-optimal", "--out", "M"],
        dir.path(),
    );
    busy(&o, "replicate");
    let o = reach_in(&["merge", "M", "--out", "M"], dir.path());
    busy(&o, "merge");
    assert!(m.join("pd.csv").is_file() && m.join("tacit.csv").is_file());
    // The sharers that ended left the file to the one still holding it.
    assert_eq!(lock_files(dir.path()), vec![".M.reach-lock".to_string()]);
    drop(held);
    // The last sharer takes its lock file away.
    assert_eq!(lock_files(dir.path()), Vec::<String>::new());
}

/// A final name of 250 bytes (`NAME_MAX` is 255): a run's series, a
/// plot's figures (stems near the limit) and a replication folder are
/// written; each temporary and staging folder's name fits.
#[test]
fn names_near_name_max_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = format!("{}.csv", "r".repeat(246));
    assert_eq!(file.len(), 250);
    ok(&run_into(dir.path(), &file));
    assert!(dir.path().join(&file).is_file());
    // Held out: non-ASCII (two bytes a character, cut at a character),
    // the plot's stems and a folder swapped in whole.
    let stem = "é".repeat(110);
    let file = format!("{stem}.csv");
    ok(&run_into(dir.path(), &file));
    let o = reach_in(&["plot", &file], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let folder = "f".repeat(250);
    let o = reach_in(
        &[
            "replicate",
            "--no-assess",
            "--no-optimal",
            "--engine",
            "rigid",
            "--out",
            &folder,
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir
        .path()
        .join(&folder)
        .join("summary_rigid.json")
        .is_file());
    let machinery: Vec<String> = common::files_in(dir.path())
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert_eq!(machinery, Vec::<String>::new());
}

/// A command ended by a signal lets go of its share of the folder's lock,
/// and the file goes with it when it was the last holder, so that the
/// folders it made can be removed too (a review found a plot's lock file
/// left by Ctrl-C, and with it the folders).
#[test]
fn a_signalled_sharer_leaves_no_lock_file() {
    use common::folders::{lock_held, signal, spawn_in, wait_until};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (sig, code) in [
        (rustix::process::Signal::INT, 130),
        (rustix::process::Signal::TERM, 143),
    ] {
        let child = spawn_in(
            &[
                "run",
                "--engine",
                "rigid",
                "--duration",
                "3000",
                "--out",
                "a/b/x.csv",
            ],
            d,
        );
        wait_until("the run takes its folder's lock", || {
            lock_held(&d.join("a/.b.reach-lock"))
        });
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{}", stderr(&o));
        assert_eq!(common::files_in(d), Vec::<String>::new(), "{sig:?}");
    }
}
