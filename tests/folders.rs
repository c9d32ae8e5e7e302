//! One output-folder discipline for every command (issue 25): staging names
//! that match exactly, recovery that never moves a temporary into place,
//! liveness told by locks rather than process ids, one writer per folder,
//! every check before any computation, signals that no worker thread can
//! race, links refused as output folders and inside them, merges that are
//! wholly old or new, and standard streams that fail without a panic.
//! Each test reproduces a failure the hostile pass found.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{files_in, ok, reach_in, stderr};

const REACH: &str = env!("CARGO_BIN_EXE_reach");

fn spawn_in(args: &[&str], dir: &Path) -> Child {
    Command::new(REACH)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: rustix::process::Signal) {
    let pid = rustix::process::Pid::from_raw(child.id() as i32).unwrap();
    let _ = rustix::process::kill_process(pid, sig);
}

/// Waits (at most 60 s) until `ready` holds.
fn wait_until(what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(start.elapsed() < Duration::from_secs(60), "{what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The names under `dir` that belong to the output machinery (temporaries,
/// staging folders, file sets, locks, markers).
fn machinery(dir: &Path) -> Vec<String> {
    files_in(dir)
        .into_iter()
        .filter(|f| f.contains(".reach-"))
        .collect()
}

/// A run of `duration` s on the rigid engine, its series to `out` (both
/// relative to `dir`).
fn rigid_run(dir: &Path, out: &str, duration: &str) -> std::process::Output {
    reach_in(
        &[
            "run",
            "--engine",
            "rigid",
            "--duration",
            duration,
            "--out",
            out,
        ],
        dir,
    )
}

/// A quick replication into `out` (relative to `dir`).
fn replicate(dir: &Path, out: &str) -> std::process::Output {
    reach_in(
        &[
            "replicate",
            "--no-assess",
            "--engine",
            "rigid",
            "--set",
            "sim.duration=2",
            "--out",
            out,
        ],
        dir,
    )
}

/// A sweep specification of `n` values of k (2 n runs) of `duration` s on
/// the rigid engine, written into `dir`.
fn spec(dir: &Path, n: usize, duration: f64) -> PathBuf {
    let values: Vec<String> = (0..n).map(|i| format!("{}.0", 100 + i)).collect();
    let text = format!(
        "[base]\npreset = \"paper\"\nset = [\"sim.duration={duration}\", \"sim.engine=rigid\"]\n\n\
         [[axis]]\nkey = \"controller.k\"\nvalues = [{}]\n",
        values.join(", ")
    );
    let path = dir.join(format!("spec{n}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// A short `reach extended` of the paper preset on the rigid engine into
/// `out`.
fn short_extended(out: &str) -> [&str; 13] {
    [
        "extended",
        "--engine",
        "rigid",
        "--learn",
        "4",
        "--after",
        "4",
        "--frequencies",
        "1",
        "--presets",
        "paper",
        "--out",
        out,
    ]
}

/// Every file under `dir` with its bytes, for before/after comparisons.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    files_in(dir)
        .into_iter()
        .map(|f| {
            let p = dir.join(&f);
            let bytes = if p.is_file() {
                std::fs::read(&p).unwrap()
            } else {
                Vec::new()
            };
            (f, bytes)
        })
        .collect()
}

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
    ok(&rigid_run(dir.path(), "s/pd.csv", "20"));
    let signals = [(Signal::INT, 130), (Signal::TERM, 143), (Signal::HUP, 129)];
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
        assert_eq!(
            o.status.code(),
            Some(code),
            "plot {i}, {sig:?}: {}",
            stderr(&o)
        );
        assert_eq!(
            files_in(&series),
            vec!["pd.csv".to_string()],
            "plot {i} left something"
        );
    }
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
    let long = spec(dir.path(), 6, 20.0);
    let short = spec(dir.path(), 1, 2.0);
    let first = spawn_in(
        &["sweep", long.to_str().unwrap(), "--quiet", "--out", "out"],
        dir.path(),
    );
    wait_until("the first sweep takes its folder", || {
        dir.path().join(".out.reach-lock").exists()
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
    let o = reach_in(&["replicate", "--no-assess", "--out", "real/."], d);
    refused(&o, "names no folder by its name", "running");
    // `--out .` names no folder that can be swapped.
    std::fs::create_dir(d.join("here")).unwrap();
    let o = reach_in(&["replicate", "--no-assess", "--out", "."], &d.join("here"));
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
            .args(["replicate", "--no-assess", "--out", "results"])
            .current_dir(&d)
            .output()
            .unwrap()
    } else {
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o555)).unwrap();
        let o = reach_in(&["replicate", "--no-assess", "--out", "results"], &d);
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755)).unwrap();
        o
    };
    refused(&o, "must be writable to replace", "running");
}
