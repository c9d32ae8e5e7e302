//! Memory bounded before anything runs (issue 25, item 8): a valid
//! configuration whose estimated peak exceeds the limit (`REACH_MEMORY_LIMIT`,
//! by default half the machine's memory) is refused at once with status 2,
//! naming its flag, the memory it would need and the limit; calibrate's
//! `--budget` has an upper bound; and the estimate is honest: a run it
//! accepts holds no more than it said.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::stderr;
use tacit_reach::study::{memory, xval};
use tacit_reach::{Config, Law};

/// Runs `reach` in `cwd` with the memory limit `limit`.
fn reach_limited(args: &[&str], limit: &str, cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_reach"))
        .args(args)
        .env(memory::LIMIT_VAR, limit)
        .current_dir(cwd)
        .output()
        .expect("the reach binary runs")
}

/// A refusal: status 2, and stderr naming each of `parts`.
fn refused(o: &Output, parts: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for p in parts {
        assert!(err.contains(p), "{p:?} missing from: {err}");
    }
}

#[test]
fn calibrate_budget_has_a_range() {
    let dir = tempfile::tempdir().unwrap();
    for budget in ["18446744073709551615", "100000000", "1000001", "5"] {
        let o = reach_limited(
            &["calibrate", "--budget", budget, "--out", "cal"],
            "4G",
            dir.path(),
        );
        refused(&o, &["--budget", "6..=1000000"]);
        assert!(
            !dir.path().join("cal").exists(),
            "{budget}: a folder was made"
        );
    }
}

#[test]
fn calibrate_budget_is_checked_against_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    // A million runs hold some 260 MB of points: not under 100 MB.
    let o = reach_limited(
        &["calibrate", "--budget", "1000000", "--out", "cal"],
        "100M",
        dir.path(),
    );
    refused(
        &o,
        &[
            "--budget 1000000",
            "MB",
            "REACH_MEMORY_LIMIT=100M",
            "at most",
        ],
    );
    assert!(!dir.path().join("cal").exists());
}

#[test]
fn long_xval_and_assess_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    // 1e6 s at 1 ms: 1e9 samples, 112 GB a series.
    for cmd in ["xval", "assess"] {
        let o = reach_limited(&[cmd, "--duration", "1e6"], "4G", dir.path());
        refused(
            &o,
            &[
                "--duration 1000000",
                "GB",
                "4.0 GB (REACH_MEMORY_LIMIT=4G)",
                "1000000000 samples of 112 bytes",
                "at most about",
            ],
        );
    }
    // The same through the configuration names the key.
    let o = reach_limited(&["xval", "--set", "sim.duration=1e6"], "4G", dir.path());
    refused(&o, &["sim.duration = 1000000"]);
}

#[test]
fn long_replications_and_extended_runs_are_refused_before_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    // 3000 s held about 700 MB: refused under 500 MB, nothing made.
    let o = reach_limited(
        &[
            "replicate",
            "--set",
            "sim.duration=3000",
            "--no-assess",
            "--out",
            "rep",
        ],
        "500M",
        dir.path(),
    );
    refused(
        &o,
        &["sim.duration = 3000", "MB", "REACH_MEMORY_LIMIT=500M"],
    );
    assert!(!dir.path().join("rep").exists());
    let o = reach_limited(
        &[
            "extended", "--learn", "1e5", "--after", "1e5", "--out", "ext",
        ],
        "4G",
        dir.path(),
    );
    refused(&o, &["--learn + --after 200000", "GB", "at most about"]);
    assert!(!dir.path().join("ext").exists());
}

#[test]
fn a_bad_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let o = reach_limited(&["xval", "--duration", "2"], "lots", dir.path());
    refused(&o, &["REACH_MEMORY_LIMIT=\"lots\"", "512MiB"]);
}

/// The peak resident memory of this process (bytes), from /proc.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

fn rss_now() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

/// A cross-validation of 240 s holds what its estimate says: one series of
/// 27 MB (the rigid run is compared as it goes). Holding both series, as it
/// did, took twice that, over the estimate. The other tests of this file
/// run `reach` as child processes, which this process's peak does not count.
#[test]
fn an_accepted_xval_holds_no_more_than_its_estimate() {
    let (Some(before), Some(_)) = (rss_now(), peak_rss()) else {
        eprintln!("no /proc/self/status: not measured");
        return;
    };
    let config = Config::load(None, &["sim.duration=240".into()]).unwrap();
    let estimate = xval::peak_bytes(&config);
    assert!(estimate > 26_000_000, "{estimate}");
    let c = xval::compare(&config, Law::PD).unwrap();
    assert_eq!(c.endpoint.count, 240_000);
    let grown = peak_rss().unwrap().saturating_sub(before);
    // 8 MB for the engines, the allocator and the test harness.
    let slack = 8 << 20;
    assert!(
        grown <= estimate + slack,
        "grew {} MB, estimated {} MB",
        grown >> 20,
        estimate >> 20
    );
}
