//! What the tests of output folders share (tests/folders.rs,
//! tests/folder_refusals.rs): the `reach` binary spawned and signalled,
//! waiting for a condition, short runs, replications, sweeps and extended
//! studies into a folder, and a folder's contents.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::{files_in, reach_in};

pub const REACH: &str = env!("CARGO_BIN_EXE_reach");

pub fn spawn_in(args: &[&str], dir: &Path) -> Child {
    Command::new(REACH)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

pub fn signal(child: &Child, sig: rustix::process::Signal) {
    let pid = rustix::process::Pid::from_raw(child.id() as i32).unwrap();
    let _ = rustix::process::kill_process(pid, sig);
}

/// Waits (at most 60 s) until `ready` holds.
pub fn wait_until(what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(start.elapsed() < Duration::from_secs(60), "{what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Whether a command holds the folder lock at `path`: its holder line is
/// written, which a command does only once it has taken the lock (the file
/// itself exists from just before, while the lock may still go to another
/// command: waiting for the file alone raced with the lock).
pub fn lock_held(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.len() > 0)
}

/// The names under `dir` that belong to the output machinery (temporaries,
/// staging folders, file sets, locks, markers).
pub fn machinery(dir: &Path) -> Vec<String> {
    files_in(dir)
        .into_iter()
        .filter(|f| f.contains(".reach-"))
        .collect()
}

/// A run of `duration` s on the rigid engine, its series to `out` (both
/// relative to `dir`).
pub fn rigid_run(dir: &Path, out: &str, duration: &str) -> std::process::Output {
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
pub fn replicate(dir: &Path, out: &str) -> std::process::Output {
    reach_in(
        &[
            "replicate",
            "--no-assess",
            "--no-optimal",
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
pub fn spec(dir: &Path, n: usize, duration: f64) -> PathBuf {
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
pub fn short_extended(out: &str) -> [&str; 13] {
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
pub fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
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
