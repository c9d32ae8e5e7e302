//! Records the identity of the build for `reach --version` and for sweep
//! records: the libode that `ode-sys` found (its `links = "ode"` metadata,
//! `DEP_ODE_VERSION`; the only pkg-config probe of the workspace is
//! ode-sys's own), the build profile, the git commit it was built from
//! (`unknown` outside a git checkout, `-dirty` when tracked files differ
//! from it), and a hash of the source that computes
//! results (`src/`, `ode/src/`, `ode/csrc/`, `presets/`), so that `reach
//! sweep --resume` can tell records made by other code. The C code of the
//! project is compiled by the `ode` crate's build script.

use std::path::{Path, PathBuf};

/// Every file under `dir`, sorted, so that the hash does not depend on the
/// order the file system lists them in.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// FNV-1a, 64 bits.
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x100_0000_01b3);
    }
}

/// The commit the build is made from, as 12 hex digits, with `-dirty` when
/// tracked files differed from it when this script last ran; `unknown`
/// without git, or when this crate is not the top of a git checkout (a
/// copy inside another repository must not take that one's commit).
fn git_commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            // Reading only: `status` may otherwise rewrite the index, which
            // would run this script again on the next build.
            .arg("--no-optional-locks")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let here = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let top = git(&["rev-parse", "--show-toplevel"]);
    let same = |a: &str, b: &str| {
        std::fs::canonicalize(a)
            .ok()
            .is_some_and(|a| std::fs::canonicalize(b).ok() == Some(a))
    };
    if !top.as_deref().is_some_and(|t| same(t, &here)) {
        return "unknown".into();
    }
    // Run again when the checkout moves to another commit or its index
    // changes (a worktree's paths too: `--git-path` resolves them); a path
    // that does not exist is not named, or cargo would run this script on
    // every build.
    for p in ["HEAD", "index", "packed-refs", "refs/heads"] {
        if let Some(path) = git(&["rev-parse", "--git-path", p]) {
            if Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(commit) if !commit.is_empty() => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            format!("{commit}{}", if dirty { "-dirty" } else { "" })
        }
        _ => "unknown".into(),
    }
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let libode = std::env::var("DEP_ODE_VERSION")
        .expect("ode-sys publishes DEP_ODE_VERSION (links = \"ode\" metadata)");
    let profile = std::env::var("PROFILE").unwrap_or_else(|_| "unknown".into());
    println!("cargo:rustc-env=REACH_LIBODE_VERSION={libode}");
    println!("cargo:rustc-env=REACH_BUILD_PROFILE={profile}");
    println!("cargo:rustc-env=REACH_GIT_COMMIT={}", git_commit());
    let mut all = Vec::new();
    for dir in ["src", "ode/src", "ode/csrc", "presets"] {
        println!("cargo:rerun-if-changed={dir}");
        files(Path::new(dir), &mut all);
    }
    all.sort();
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for p in &all {
        fnv(&mut hash, p.to_string_lossy().as_bytes());
        fnv(&mut hash, &std::fs::read(p).unwrap_or_default());
    }
    println!("cargo:rustc-env=REACH_SOURCE_HASH={hash:016x}");
}
