//! The output-folder discipline's refusals (issue 25), each before any
//! work: bad destinations, links as or inside output folders, mount
//! points, special files at owned names, unwritable parents; merges that
//! are wholly old or new, another PID namespace's live temporary left
//! alone, full standard streams, stale figures replaced. Each test
//! reproduces a failure the hostile pass found.

mod common;

use std::process::Command;

use common::folders::*;
use common::{files_in, ok, reach_in, stderr};

/// Whether the command refused at once: status 2, naming `needle`, and
/// before `started` (the command's own first word of work) was printed.
fn refused(o: &std::process::Output, needle: &str, started: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(needle), "expected {needle:?} in: {e}");
    assert!(!e.contains(started), "refused only after working: {e}");
}

#[test]
fn every_refusal_comes_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("real")).unwrap();
    std::os::unix::fs::symlink("real", d.join("link")).unwrap();
    // A symbolic link as the output folder, with budgets that would run for
    // minutes if the refusal came after the work.
    let o = reach_in(&["calibrate", "--budget", "5000", "--out", "link"], d);
    refused(&o, "a symbolic link", "calibrate:");
    let o = reach_in(&["fidelity", "--out", "link"], d);
    refused(&o, "a symbolic link", "fidelity:");
    let o = reach_in(&["extended", "--out", "link"], d);
    refused(&o, "a symbolic link", "extended experiments");
    let o = reach_in(&["replicate", "--out", "link"], d);
    refused(&o, "a symbolic link", "running");
    assert!(files_in(&d.join("real")).is_empty());
    // `reach run --out newdir/` names a folder, not the series file.
    let o = reach_in(&["run", "--duration", "600", "--out", "newdir/"], d);
    refused(&o, "is not a file path", "on ");
    assert!(!d.join("newdir").exists());
    // A sweep whose summary.csv is a FIFO.
    let spec = spec(d, 2, 2.0);
    std::fs::create_dir(d.join("sw")).unwrap();
    let fifo = d.join("sw/summary.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let o = reach_in(&["sweep", spec.to_str().unwrap(), "--out", "sw"], d);
    refused(&o, "a FIFO", "sweep:");
    assert!(
        !d.join("sw/runs").exists(),
        "no run went before the refusal"
    );
    // `reach man` with one page planted as a link: no page written.
    std::fs::create_dir(d.join("man")).unwrap();
    std::os::unix::fs::symlink("/etc/passwd", d.join("man/reach-run.1")).unwrap();
    let o = reach_in(&["man", "--out", "man"], d);
    refused(&o, "a symbolic link", "wrote");
    assert_eq!(files_in(&d.join("man")), vec!["reach-run.1".to_string()]);
    // `--out DIR/.` too (it used to fail only after the work).
    let o = reach_in(
        &[
            "replicate",
            "--no-assess",
            "--no-optimal",
            "--out",
            "real/.",
        ],
        d,
    );
    refused(&o, "names no folder by its name", "running");
    // `--out .` names no folder that can be swapped.
    std::fs::create_dir(d.join("here")).unwrap();
    let o = reach_in(
        &["replicate", "--no-assess", "--no-optimal", "--out", "."],
        &d.join("here"),
    );
    refused(&o, "names no folder by its name", "running");
    assert!(stderr(&o).contains("/here"), "{}", stderr(&o));
}

#[test]
fn every_command_refuses_a_link_as_its_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("real")).unwrap();
    std::os::unix::fs::symlink("real", d.join("link")).unwrap();
    ok(&rigid_run(d, "pd.csv", "2"));
    let spec = spec(d, 1, 2.0);
    for args in [
        &["sweep", spec.to_str().unwrap(), "--out", "link"][..],
        &["plot", "pd.csv", "--out", "link"],
        &["assess", "--duration", "2", "--out", "link"],
        &["man", "--out", "link"],
        &["merge", "real", "--out", "link"],
    ] {
        let o = reach_in(args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("symbolic link"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    assert!(files_in(&d.join("real")).is_empty());
}

#[test]
fn a_mount_point_as_output_folder_is_refused_before_any_run() {
    // A tmpfs mounted in a private mount namespace (a container volume has
    // the same shape). Where namespaces cannot be made, there is nothing to
    // test: say so.
    let probe = Command::new("unshare").args(["-rm", "true"]).status();
    if !probe.is_ok_and(|s| s.success()) {
        eprintln!("skipped: unshare -rm is not allowed here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("vol")).unwrap();
    for cmd in [
        "replicate --no-assess --engine rigid --set sim.duration=2 --out vol",
        "calibrate --budget 5000 --out vol",
    ] {
        let script = format!("mount -t tmpfs none vol && exec {REACH} {cmd}");
        let o = Command::new("unshare")
            .args(["-rm", "sh", "-c", &script])
            .current_dir(dir.path())
            .output()
            .unwrap();
        refused(&o, "is a mount point", "running");
        assert!(!stderr(&o).contains("calibrate:"), "{}", stderr(&o));
    }
    // A mount point inside the folder: its entries could not be carried
    // across, and the user's files would stay hidden.
    std::fs::create_dir_all(dir.path().join("results/mnt")).unwrap();
    std::fs::write(dir.path().join("results/user.txt"), "mine").unwrap();
    let script = format!(
        "mount -t tmpfs none results/mnt && exec {REACH} replicate --no-assess --engine rigid \
         --set sim.duration=2 --out results"
    );
    let o = Command::new("unshare")
        .args(["-rm", "sh", "-c", &script])
        .current_dir(dir.path())
        .output()
        .unwrap();
    refused(&o, "is a mount point inside", "running");
    assert!(dir.path().join("results/user.txt").exists());
}

#[test]
fn special_files_at_owned_names_are_refused_by_every_staged_command() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, name) in [
        (
            &["calibrate", "--budget", "6", "--out", "o1"][..],
            "calibration.txt",
        ),
        (&short_extended("o2")[..], "extended.md"),
    ] {
        let out = d.join(args.last().unwrap());
        std::fs::create_dir(&out).unwrap();
        let fifo = out.join(name);
        assert!(Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success());
        let o = reach_in(args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("a FIFO"), "{}", stderr(&o));
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
    }
}

#[test]
fn planted_links_inside_a_sweep_folder_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = spec(d, 1, 2.0);
    std::fs::create_dir(d.join("victim")).unwrap();
    for (sub, extra) in [("runs", None), ("series", Some("--series"))] {
        let out = d.join(format!("out-{sub}"));
        std::fs::create_dir(&out).unwrap();
        std::os::unix::fs::symlink("../victim", out.join(sub)).unwrap();
        let mut args = vec!["sweep", spec.to_str().unwrap(), "--quiet"];
        args.extend(extra);
        let out_s = out.to_str().unwrap().to_string();
        args.extend(["--out", &out_s]);
        let o = reach_in(&args, d);
        assert_eq!(o.status.code(), Some(2), "{sub}: {}", stderr(&o));
        assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    }
    // Merge into a folder whose runs/ is a planted link.
    ok(&reach_in(
        &["sweep", spec.to_str().unwrap(), "--quiet", "--out", "done"],
        d,
    ));
    std::fs::create_dir(d.join("merged")).unwrap();
    std::os::unix::fs::symlink("../victim", d.join("merged/runs")).unwrap();
    let o = reach_in(&["merge", "done", "--out", "merged"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(files_in(&d.join("victim")).is_empty());
}

#[test]
fn a_failed_merge_leaves_the_old_merge_whole() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = spec(d, 2, 2.0);
    let b = spec(d, 3, 2.0);
    for (spec, shard, out) in [(&a, "0/2", "a1"), (&a, "1/2", "a2"), (&b, "0/2", "b1")] {
        ok(&reach_in(
            &[
                "sweep",
                spec.to_str().unwrap(),
                "--quiet",
                "--shard",
                shard,
                "--out",
                out,
            ],
            d,
        ));
    }
    ok(&reach_in(&["merge", "a1", "a2", "--out", "m"], d));
    let before = contents(&d.join("m"));
    // Sweep B's merge with a shard missing fails: A's merge stands whole.
    let o = reach_in(&["merge", "b1", "--out", "m"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(contents(&d.join("m")), before);
    // A summary.csv planted as a link: refused before anything is written.
    std::fs::remove_file(d.join("m/summary.csv")).unwrap();
    std::os::unix::fs::symlink("/etc/passwd", d.join("m/summary.csv")).unwrap();
    let before = contents(&d.join("m"));
    let o = reach_in(&["merge", "a1", "a2", "--out", "m"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(contents(&d.join("m")), before);
    // Shards made by different code do not merge.
    let rec = std::fs::read_dir(d.join("a2/runs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let text = std::fs::read_to_string(&rec).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    // Made by other code, as its own checksum says.
    let mut other: tacit_reach::batch::sweep::RunRecord = serde_json::from_str(&text).unwrap();
    other.code_version = "0000000000000000".into();
    other.checksum = tacit_reach::batch::sweep::checksum(&other);
    std::fs::write(&rec, serde_json::to_vec_pretty(&other).unwrap()).unwrap();
    let o = reach_in(&["merge", "a1", "a2", "--out", "m2"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("versions of the code"),
        "{}",
        stderr(&o)
    );
    // A record changed since it was written does not merge.
    std::fs::write(&rec, &text).unwrap();
    let wall = value["wall_s"].to_string();
    std::fs::write(&rec, text.replacen(&wall, "123456.0", 1)).unwrap();
    let o = reach_in(&["merge", "a1", "a2", "--out", "m2"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("does not match its checksum"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("m2").exists());
}

#[test]
fn a_live_temporary_of_another_pid_namespace_is_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&rigid_run(d, "pd.csv", "2"));
    // A temporary whose maker's id means nothing in this namespace (above
    // Linux's limit) but who still runs: it holds the temporary's lock, as
    // this test does now.
    let live = d.join(".long.csv.4000000000.abcdefgh.reach-tmp");
    std::fs::write(&live, "time,...").unwrap();
    let held = std::fs::File::open(&live).unwrap();
    rustix::fs::flock(&held, rustix::fs::FlockOperation::NonBlockingLockExclusive).unwrap();
    ok(&reach_in(&["plot", "pd.csv"], d));
    assert!(live.exists(), "a live temporary was removed");
    drop(held);
    ok(&reach_in(&["plot", "pd.csv"], d));
    assert!(!live.exists(), "an abandoned temporary was kept");
}

#[test]
fn full_standard_streams_end_with_a_clear_status() {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    for args in [&["config"][..], &["completions", "bash"]] {
        let o = Command::new(REACH)
            .args(args)
            .stdout(full())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("cannot write to standard output"),
            "{}",
            stderr(&o)
        );
    }
    // An error whose message cannot be written still ends with its status.
    let o = Command::new(REACH)
        .args(["run", "--set", "sim.nope=1"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // A sweep whose stderr (its progress) is on a full disk.
    let dir = tempfile::tempdir().unwrap();
    let spec = spec(dir.path(), 1, 2.0);
    let o = Command::new(REACH)
        .args(["sweep", spec.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    // A reader that is gone before the first write: the status of a
    // SIGPIPE, no message.
    let (reader, writer) = rustix::pipe::pipe().unwrap();
    drop(reader);
    let o = Command::new(REACH)
        .args(["completions", "bash"])
        .stdout(std::fs::File::from(writer))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(141), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
}

#[test]
fn extended_replaces_the_stale_figures_of_presets_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("ext");
    std::fs::create_dir(&out).unwrap();
    // What a two-preset run left, and a user's file.
    std::fs::write(out.join("paper-calibrated_load.png"), "stale").unwrap();
    std::fs::write(out.join("paper-calibrated_torques.svg"), "stale").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("my_load.png"), "mine").unwrap();
    ok(&reach_in(&short_extended("ext"), d));
    let names = files_in(&out);
    assert!(
        !names.iter().any(|n| n.starts_with("paper-calibrated_")),
        "{names:?}"
    );
    assert!(names.contains(&"notes.txt".to_string()));
    assert!(
        names.contains(&"my_load.png".to_string()),
        "a user's figure of no preset's name was removed"
    );
    assert!(names.contains(&"paper_load.png".to_string()));
}

#[test]
fn an_unwritable_parent_is_bad_input_named_before_any_work() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("ro");
    std::fs::create_dir(&d).unwrap();
    std::fs::create_dir(d.join("results")).unwrap();
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    let o = if root {
        // Root writes anywhere: run as nobody, owner of the folder but not
        // of its parent.
        for p in [dir.path(), d.as_path()] {
            std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        std::os::unix::fs::chown(d.join("results"), Some(65534), Some(65534)).unwrap();
        Command::new("setpriv")
            .args(["--reuid=65534", "--regid=65534", "--clear-groups", REACH])
            .args([
                "replicate",
                "--no-assess",
                "--no-optimal",
                "--out",
                "results",
            ])
            .current_dir(&d)
            .output()
            .unwrap()
    } else {
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o555)).unwrap();
        let o = reach_in(
            &[
                "replicate",
                "--no-assess",
                "--no-optimal",
                "--out",
                "results",
            ],
            &d,
        );
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755)).unwrap();
        o
    };
    refused(&o, "must be writable to replace", "running");
}
