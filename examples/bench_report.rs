//! Prints the ratios of `make bench` from criterion's estimates
//! (`target/criterion/<group>/<bench>/new/estimates.json`), each beside its
//! target, measured in the same `cargo bench` run.
//!
//! Run after `cargo bench --bench paper_run --bench sweep`:
//! `cargo run --release --example bench_report`.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// Mean time (ns) criterion estimated for `group/bench`.
fn mean_ns(root: &Path, group: &str, bench: &str) -> anyhow::Result<f64> {
    let path = root.join(group).join(bench).join("new/estimates.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{} missing: run `make bench`", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)?;
    v["mean"]["point_estimate"]
        .as_f64()
        .with_context(|| format!("no mean in {}", path.display()))
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "NOT met"
    }
}

fn main() -> anyhow::Result<()> {
    let root = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"))
        .join("criterion");
    let steps = 60_000.0;
    let ode = mean_ns(&root, "paper_run_60s", "ode_wrapper")?;
    let c = mean_ns(&root, "paper_run_60s", "c_reference")?;
    let rigid = mean_ns(&root, "paper_run_60s", "rigid_sie")?;
    let floor = mean_ns(&root, "paper_run_60s", "rigid_c_floor")?;
    let batched = mean_ns(&root, "paper_run_60s", "rigid_batched_x4")?;
    let jobs1 = mean_ns(&root, "sweep_200", "jobs1")?;
    let jobs2 = mean_ns(&root, "sweep_200", "jobs2")?;

    println!("60-s paper run (tacit, 1 ms, 60000 steps):");
    println!(
        "  ODE through the safe wrapper   {:>9.2} ms  ({:.0} ns/step)",
        ode / 1e6,
        ode / steps
    );
    println!(
        "  the same loop in C             {:>9.2} ms  ({:.0} ns/step)",
        c / 1e6,
        c / steps
    );
    let r = ode / c;
    println!(
        "  wrapper / C                    {r:>9.3}     target <= 1.05: {}",
        verdict(r <= 1.05)
    );
    println!(
        "  rigid engine (SIE)             {:>9.2} ms  ({:.1} ns/step; target <= 80 ns: {})",
        rigid / 1e6,
        rigid / steps,
        verdict(rigid / steps <= 80.0)
    );
    let s = ode / rigid;
    println!(
        "  ODE / rigid                    {s:>9.1}x    target >= 20: {}",
        verdict(s >= 20.0)
    );
    println!(
        "  rigid step in plain C (floor)  {:>9.2} ms  ({:.1} ns/step)",
        floor / 1e6,
        floor / steps
    );
    let sf = rigid / floor;
    println!(
        "  rigid / C floor                {sf:>9.3}     target <= 1.0: {}",
        verdict(sf <= 1.0)
    );
    let per_candidate = batched / (4.0 * steps);
    println!(
        "  batched, 4 candidates          {:>9.2} ms  ({per_candidate:.1} ns per candidate-step, metrics included)",
        batched / 1e6
    );
    let fb = floor / steps / per_candidate;
    println!(
        "  C floor / batched              {fb:>9.2}x    target >= 3: {}",
        verdict(fb >= 3.0)
    );
    println!("sweep of 200 runs (10 s each, ODE):");
    println!("  --jobs 1                       {:>9.2} s", jobs1 / 1e9);
    println!("  --jobs 2                       {:>9.2} s", jobs2 / 1e9);
    let p = jobs1 / jobs2;
    println!(
        "  speed-up                       {p:>9.2}x    target >= 1.8: {}",
        verdict(p >= 1.8)
    );
    Ok(())
}
