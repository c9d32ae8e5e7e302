//! Outputs that cannot harm (issue 16): only regular files are written, a
//! destination that is a device, a FIFO or a link is refused up front with
//! status 2 and left as it was, checks that can fail run before any
//! simulation, and a command interrupted by SIGINT, SIGTERM or SIGHUP leaves
//! no temporary behind (a SIGKILLed one's are removed by the next command
//! writing in the folder).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{files_in, reach_in, stderr};

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

fn temporaries(dir: &Path) -> Vec<String> {
    files_in(dir)
        .into_iter()
        .filter(|f| f.ends_with(".reach-tmp"))
        .collect()
}

#[test]
fn a_fifo_or_a_device_as_output_is_refused_and_left_alone() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let o = reach_in(&["run", "--duration", "2", "--out", "fifo.csv"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("a FIFO, not a regular file"),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // A throwaway device node like /dev/null (char 1:3), where we may make one.
    if is_root() {
        let dev = dir.path().join("null");
        let made = Command::new("mknod")
            .args([dev.to_str().unwrap(), "c", "1", "3"])
            .status()
            .unwrap();
        if made.success() {
            for args in [
                vec!["run", "--duration", "2", "--out", "null"],
                vec![
                    "replicate",
                    "--no-assess",
                    "--no-optimal",
                    "--set",
                    "sim.duration=4",
                    "--out",
                    ".",
                ],
            ] {
                let mut args = args.clone();
                if args[0] == "replicate" {
                    // The device sits where report.md would go.
                    std::fs::rename(&dev, dir.path().join("report.md")).unwrap();
                    args.truncate(7);
                }
                let o = reach_in(&args, dir.path());
                assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
                assert!(stderr(&o).contains("a device"), "{}", stderr(&o));
            }
            let report = dir.path().join("report.md");
            assert!(std::fs::symlink_metadata(&report)
                .unwrap()
                .file_type()
                .is_char_device());
            // Nothing ran: no series appeared beside it.
            assert!(!dir.path().join("pd.csv").exists());
        }
    }
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn a_link_at_an_output_name_is_refused_and_its_target_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let outside = tempfile::tempdir().unwrap();
    let victim = outside.path().join("precious.txt");
    std::fs::write(&victim, "keep me").unwrap();
    std::os::unix::fs::symlink(&victim, dir.path().join("pd.csv")).unwrap();
    let o = reach_in(&["run", "--duration", "2", "--out", "pd.csv"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("a symbolic link"), "{}", stderr(&o));
    let o = reach_in(
        &[
            "replicate",
            "--no-assess",
            "--no-optimal",
            "--set",
            "sim.duration=4",
            "--out",
            ".",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    assert!(std::fs::symlink_metadata(dir.path().join("pd.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn an_arm_the_figures_cannot_draw_is_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let two = "[[arm.segments]]\nname = \"a\"\nlength = 0.3\nmass = 1.0\ninertia = 0.01\n\
               com_fraction = 0.5\n[[arm.segments]]\nname = \"b\"\nlength = 0.3\nmass = 1.0\n\
               inertia = 0.01\ncom_fraction = 0.5\n[arm]\ninitial_angles_deg = [0, 90]\n\
               [controller]\na = [0.5, 0.5]\nb = [1, 1]\nc = [1, 1]\n";
    std::fs::write(dir.path().join("two.toml"), two).unwrap();
    let start = Instant::now();
    let o = reach_in(
        &["replicate", "--config", "two.toml", "--out", "r"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("3 joints"), "{}", stderr(&o));
    // Refused at once (a 60-s simulation takes seconds), leaving nothing.
    assert!(start.elapsed() < Duration::from_secs(5));
    assert!(!dir.path().join("r").exists());
}

fn spawn_long_run(dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_reach"))
        .args(["run", "--duration", "3600", "--out", "long.csv"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Waits until the child's temporary series appears.
fn wait_for_temporary(dir: &Path) {
    let start = Instant::now();
    while temporaries(dir).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no temporary appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn signals_remove_the_temporaries_and_exit_128_plus_the_signal() {
    use rustix::process::Signal;
    for (sig, signal, code) in [
        ("INT", Signal::INT, 130),
        ("TERM", Signal::TERM, 143),
        ("HUP", Signal::HUP, 129),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = spawn_long_run(dir.path());
        wait_for_temporary(dir.path());
        // Sent through rustix: a minimal Debian has no /usr/bin/kill.
        let pid = rustix::process::Pid::from_raw(child.id() as i32).unwrap();
        rustix::process::kill_process(pid, signal).unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{sig}");
        assert!(
            files_in(dir.path()).is_empty(),
            "SIG{sig}: {:?}",
            files_in(dir.path())
        );
    }
}

#[test]
fn a_killed_runs_temporary_is_removed_by_the_next_command() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = spawn_long_run(dir.path());
    wait_for_temporary(dir.path());
    child.kill().unwrap();
    child.wait().unwrap();
    let left = temporaries(dir.path());
    assert_eq!(left.len(), 1, "{left:?}");
    let o = reach_in(
        &["run", "--duration", "2", "--out", "short.csv"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files_in(dir.path()), vec!["short.csv".to_string()]);
}

#[test]
fn configuration_errors_name_the_field_and_what_it_allows() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("seg.toml"),
        "[[arm.segments]]\nname = \"a\"\nlength = 0.3\n",
    )
    .unwrap();
    for (args, want) in [
        (
            vec!["config", "--set", "world.quick_iterations=70000"],
            "world.quick_iterations: invalid value: integer `70000`, expected an integer in 0 ..= 65535",
        ),
        (
            vec!["config", "--set", "controller.kind=\"pid\""],
            "controller.kind: unknown variant `pid`, expected one of `pd`, `tacit`, `fel`",
        ),
        (
            vec!["config", "--set", "world.gravity=[0]"],
            "world.gravity: invalid length 1, expected an array of length 2",
        ),
        (
            vec!["config", "--config", "seg.toml"],
            "arm.segments[0]: missing field `mass`",
        ),
    ] {
        let o = reach_in(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_huge_sweep_count_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for count in ["1000000000", "9223372036854775808"] {
        let spec = format!(
            "[base]\nset = [\"sim.duration=2\"]\n[[axis]]\nkey = \"controller.k\"\n\
             start = 1.0\nstop = 2.0\ncount = {count}\n"
        );
        std::fs::write(dir.path().join("big.toml"), spec).unwrap();
        let start = Instant::now();
        let o = reach_in(&["sweep", "big.toml", "--out", "out"], dir.path());
        assert_eq!(o.status.code(), Some(2), "{count}: {}", stderr(&o));
        // 1e9 is over the limit; 2^63 is not even a TOML integer.
        let err = stderr(&o);
        assert!(
            err.contains("more than") || err.contains("parse error"),
            "{err}"
        );
        assert!(start.elapsed() < Duration::from_secs(5), "{count}");
    }
    // A step that makes too many values, likewise.
    std::fs::write(
        dir.path().join("step.toml"),
        "[[axis]]\nkey = \"controller.k\"\nstart = 1.0\nstop = 1e300\nstep = 1e-300\n",
    )
    .unwrap();
    let o = reach_in(&["sweep", "step.toml", "--out", "out"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// Runs `reach plot` on a series whose every column holds `value(k, j)`,
/// failing if it does not finish within a minute.
/// Writes `DIR/NAME.csv`: 4 s of a series whose columns after the time are
/// `value(sample, column)`.
fn write_series(dir: &Path, name: &str, value: impl Fn(usize, usize) -> f64) -> PathBuf {
    let mut text = String::from(
        "t,x,y,target_x,target_y,theta1,theta2,theta3,omega1,omega2,omega3,tau1,tau2,tau3\n",
    );
    for k in 0..4000 {
        text += &format!("{}", k as f64 * 0.001);
        for j in 0..13 {
            text += &format!(",{:?}", value(k, j));
        }
        text.push('\n');
    }
    let csv = dir.join(format!("{name}.csv"));
    std::fs::write(&csv, text).unwrap();
    csv
}

fn plot_finishes(dir: &Path, name: &str, value: impl Fn(usize, usize) -> f64) {
    let csv = write_series(dir, name, value);
    let mut child = Command::new(env!("CARGO_BIN_EXE_reach"))
        .args([
            "plot",
            csv.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "{name}: {status}");
            break;
        }
        if start.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("reach plot did not finish on {name}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(dir.join(format!("{name}_fig3_path.png")).is_file());
}

#[test]
fn plot_survives_any_finite_value() {
    let dir = tempfile::tempdir().unwrap();
    plot_finishes(dir.path(), "huge", |k, j| {
        if (k + j) % 2 == 0 {
            1e308
        } else {
            -1e308
        }
    });
    plot_finishes(dir.path(), "subnormal", |k, _| 5e-324 * (k % 3) as f64);
    plot_finishes(dir.path(), "constant", |_, _| 0.25);
}

#[test]
fn bad_series_are_quoted_in_short_and_read_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    // A 10 MB header line: the error quotes 60 characters of it.
    let mut big = "x".repeat(10 << 20);
    big.push('\n');
    std::fs::write(dir.path().join("big.csv"), &big).unwrap();
    // A sparse file of NUL bytes, no line break at all.
    let nul = std::fs::File::create(dir.path().join("nul.csv")).unwrap();
    nul.set_len(1 << 30).unwrap();
    for (file, want) in [("big.csv", "is longer than"), ("nul.csv", "is longer than")] {
        let o = reach_in(&["plot", file, "--out", "plots"], dir.path());
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.len() < 1000, "{file}: {} bytes of stderr", err.len());
        assert!(err.contains(want), "{file}: {err}");
    }
    // A bad number is quoted short and escaped.
    let mut text = String::from(
        "t,x,y,target_x,target_y,theta1,theta2,theta3,omega1,omega2,omega3,tau1,tau2,tau3\n",
    );
    text += &format!("0,{}\u{7},0,0,0,0,0,0,0,0,0,0,0,0\n", "9".repeat(5000));
    std::fs::write(dir.path().join("num.csv"), text).unwrap();
    let o = reach_in(&["plot", "num.csv", "--out", "plots"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.len() < 1000 && err.contains("(5001 characters)"),
        "{err}"
    );
    // /dev/zero ends in an error, not in an exhausted memory.
    let o = reach_in(&["plot", "/dev/zero", "--out", "plots"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.path().join("plots").exists());
}

/// Every file of `dir` with its bytes, sorted by name.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = files_in(dir)
        .into_iter()
        .filter(|f| dir.join(f).is_file())
        .map(|f| {
            let bytes = std::fs::read(dir.join(&f)).unwrap();
            (f, bytes)
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_replication_killed_at_any_moment_leaves_the_old_set_or_the_new() {
    let dir = tempfile::tempdir().unwrap();
    let run = |k: &str| {
        vec![
            "replicate".to_string(),
            "--no-assess".into(),
            "--no-optimal".into(),
            "--set".into(),
            "sim.duration=4".into(),
            "--set".into(),
            format!("controller.k={k}"),
            "--out".into(),
            "r".into(),
        ]
    };
    let args: Vec<String> = run("100");
    let o = reach_in(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Something that is not a replication's output, kept through the swaps.
    std::fs::create_dir(dir.path().join("r/calibrated")).unwrap();
    std::fs::write(dir.path().join("r/calibrated/notes.txt"), "mine").unwrap();
    let old = snapshot(&dir.path().join("r"));
    let new_dir = tempfile::tempdir().unwrap();
    let o = reach_in(
        &run("150").iter().map(String::as_str).collect::<Vec<_>>(),
        new_dir.path(),
    );
    assert!(o.status.success());
    let mut new = snapshot(&new_dir.path().join("r"));
    new.push(("calibrated/notes.txt".into(), b"mine".to_vec()));
    new.sort();
    let mut saw_old = false;
    for delay_ms in [50, 150, 300, 500, 800, 1200, 2000] {
        // Start from the old set each time.
        let o = reach_in(
            &args.iter().map(String::as_str).collect::<Vec<_>>(),
            dir.path(),
        );
        assert!(o.status.success());
        let mut child = Command::new(env!("CARGO_BIN_EXE_reach"))
            .args(run("150"))
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        child.wait().unwrap();
        let now = snapshot(&dir.path().join("r"));
        assert!(
            now == old || now == new,
            "after a kill at {delay_ms} ms the folder is mixed"
        );
        saw_old |= now == old;
    }
    assert!(
        saw_old,
        "no kill landed before the swap: the test proves nothing"
    );
    // The next replication removes what the kills left beside the folder.
    let o = reach_in(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
        dir.path(),
    );
    assert!(o.status.success());
    assert_eq!(
        files_in(dir.path())
            .iter()
            .filter(|f| !f.starts_with("r"))
            .count(),
        0,
        "{:?}",
        files_in(dir.path())
    );
    assert_eq!(snapshot(&dir.path().join("r")), old);
}

/// A small tmpfs, unmounted when dropped; `None` where this user cannot
/// mount one (not root, or a container without the capability).
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    fn new(size: &str) -> Option<SmallDisk> {
        if !is_root() {
            return None;
        }
        let dir = tempfile::tempdir().ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status()
            .ok()?
            .success();
        ok.then_some(SmallDisk { dir })
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

#[test]
fn a_full_disk_is_an_error_and_leaves_the_old_set() {
    let Some(disk) = SmallDisk::new("3m") else {
        eprintln!("skipped: cannot mount a tmpfs here");
        return;
    };
    let d = disk.path();
    let rep = |secs: &str| {
        reach_in(
            &[
                "replicate",
                "--no-assess",
                "--no-optimal",
                "--set",
                &format!("sim.duration={secs}"),
                "--out",
                "r",
            ],
            d,
        )
    };
    let o = rep("2");
    assert!(o.status.success(), "{}", stderr(&o));
    let old = snapshot(&d.join("r"));
    // Twelve seconds of series do not fit in what is left.
    let o = rep("12");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("No space left"), "{}", stderr(&o));
    assert_eq!(snapshot(&d.join("r")), old);
    assert_eq!(
        files_in(d).iter().filter(|f| !f.starts_with('r')).count(),
        0
    );
    assert!(temporaries(&d.join("r")).is_empty());

    // A sweep writing its series stops with status 1 and records no run as
    // failed by the full disk.
    std::fs::write(
        d.join("spec.toml"),
        "[base]\nset = [\"sim.duration=20\"]\n[[axis]]\nkey = \"controller.k\"\nvalues = [80.0, 90.0, 100.0, 110.0]\n",
    )
    .unwrap();
    let o = reach_in(
        &[
            "sweep",
            "spec.toml",
            "--out",
            "s",
            "--series",
            "--jobs",
            "1",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    if let Ok(runs) = std::fs::read_dir(d.join("s/runs")) {
        for r in runs.flatten() {
            let text = std::fs::read_to_string(r.path()).unwrap_or_default();
            assert!(
                !text.contains("No space left"),
                "a full disk became a result"
            );
        }
    }
}

#[test]
fn a_plot_on_a_full_disk_leaves_the_old_figures() {
    let Some(disk) = SmallDisk::new("8m") else {
        eprintln!("skipped: cannot mount a tmpfs here");
        return;
    };
    let d = disk.path();
    // `reach plot` draws every figure before any replaces its namesake: on
    // a disk with room for only part of the new set, the old set stands.
    let figures = d.join("f");
    std::fs::create_dir(&figures).unwrap();
    write_series(&figures, "pd", |k, j| ((k * (j + 1)) as f64 * 0.003).sin());
    let plot = |cmap: &str| reach_in(&["plot", "f/pd.csv", "--colormap", cmap], d);
    let o = plot("cool");
    assert!(o.status.success(), "{}", stderr(&o));
    let old = snapshot(&figures);
    let biggest = old
        .iter()
        .filter(|(name, _)| !name.ends_with(".csv"))
        .map(|(_, b)| b.len())
        .max()
        .unwrap();
    // Fill the disk, then free a little more than the largest figure.
    {
        use std::io::Write;
        let mut filler = std::fs::File::create(d.join("filler")).unwrap();
        let chunk = vec![0u8; 1 << 16];
        while filler.write_all(&chunk).is_ok() {}
        let _ = filler.sync_all();
        let len = filler.metadata().unwrap().len();
        filler
            .set_len(len.saturating_sub(biggest as u64 * 3 / 2))
            .unwrap();
    }
    let o = plot("jet");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(snapshot(&figures), old, "the old figures changed");
}
