//! Sweeps on real schedulers: GNU parallel sharding four ways, and a real
//! Slurm job array on this machine (as root, as CI runs), each merged to the
//! one-machine summary byte for byte, also after a shard killed mid-run
//! (scripts/parallel-check.sh, scripts/slurm-check.sh).

use std::path::Path;
use std::process::Command;

/// A small sweep for the checks: 8 runs of 300 s (about a second each),
/// 2 per shard, so that a shard can be killed between its runs.
fn spec(dir: &Path) -> std::path::PathBuf {
    let spec = dir.join("small.toml");
    std::fs::write(
        &spec,
        "controllers = \"both\"\n[base]\nset = [\"sim.duration=300\"]\n\
         [[axis]]\nkey = \"controller.k\"\nvalues = [80.0, 90.0, 100.0, 110.0]\n",
    )
    .unwrap();
    spec
}

/// Runs `script` on the small sweep with this build's `reach`; `None` when
/// it says it could not run here (status 3), with its reason printed.
fn check(script: &str) -> Option<String> {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Bounded: a scheduler that hangs fails the test rather than CI.
    let out = Command::new("timeout")
        .args(["900", "bash"])
        .arg(root.join("scripts").join(script))
        .arg(spec(dir.path()))
        .arg(env!("CARGO_BIN_EXE_reach"))
        .current_dir(root)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    match out.status.code() {
        Some(0) => Some(text),
        Some(3) => {
            eprintln!("skipped: {script}: {text}");
            None
        }
        _ => panic!("{script} failed ({}):\n{text}", out.status),
    }
}

#[test]
fn gnu_parallel_shards_merge_to_the_one_machine_bytes() {
    if let Some(text) = check("parallel-check.sh") {
        assert!(text.contains("byte for byte"), "{text}");
        assert!(text.contains("resumed gives the same bytes"), "{text}");
    }
}

#[test]
fn a_real_slurm_job_array_merges_to_the_one_machine_bytes() {
    if let Some(text) = check("slurm-check.sh") {
        assert!(text.contains("job array of 4 and its merge"), "{text}");
        assert!(text.contains("killed mid-run and resubmitted"), "{text}");
    }
}
