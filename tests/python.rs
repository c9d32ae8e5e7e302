//! The Python package (python/, `tacit_reach`), tested from Python: a venv
//! under `target/tmp/python-venv` with maturin, numpy, pytest, Gymnasium and
//! the notebook's tools (tests/common/python.rs; a missing package fails on
//! CI), the extension built into it by `maturin develop` (the debug
//! profile, in this workspace's target folder, so that cargo's artifacts are
//! reused; with the toy control law of the tests, feature `toy-law`, so
//! that test_laws.py sees a law added as one Rust file reach Python), then
//! pytest over python/tests/: the API against `reach`'s CSV
//! and messages, Gymnasium's environment checker, the bit-for-bit
//! equivalence of the Python controllers with `reach run` on both engines,
//! and examples/quickstart.ipynb executed headless (nbclient).

mod common;

use std::path::Path;
use std::process::Command;

/// The packages the tests and the notebook import, from the package index.
const PACKAGES: [&str; 9] = [
    "maturin>=1.5,<2",
    "numpy",
    "pytest",
    "gymnasium>=1.1",
    "nbclient",
    "nbformat",
    "ipykernel",
    "matplotlib",
    // Gymnasium's RecordVideo writes its mp4 through moviepy.
    "moviepy",
];

/// What they import, one module per package.
const MODULES: [&str; 9] = [
    "maturin",
    "numpy",
    "pytest",
    "gymnasium",
    "nbclient",
    "nbformat",
    "ipykernel",
    "matplotlib",
    "moviepy",
];

#[test]
fn the_python_package_passes_its_tests_and_runs_the_notebook() {
    let Some(python) = common::python::with_packages("python", &PACKAGES, &MODULES) else {
        return;
    };
    let venv = python.parent().unwrap().parent().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = format!(
        "{}:{}",
        venv.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let built = Command::new(venv.join("bin/maturin"))
        .args([
            "develop",
            "--quiet",
            "--features",
            "toy-law",
            "--manifest-path",
        ])
        .arg(root.join("python/Cargo.toml"))
        .env("VIRTUAL_ENV", venv)
        .env("PATH", &path)
        .output()
        .unwrap();
    assert!(
        built.status.success(),
        "maturin develop failed:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let tested = Command::new(&python)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(root.join("python/tests"))
        .env("REACH_BIN", env!("CARGO_BIN_EXE_reach"))
        .env("PATH", &path)
        .current_dir(root)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&tested.stdout);
    println!("{out}");
    assert!(
        tested.status.success(),
        "pytest failed:\n{out}\n{}",
        String::from_utf8_lossy(&tested.stderr)
    );
    // Not vacuous: the tests ran, none skipped.
    let summary = out
        .lines()
        .rev()
        .find(|l| l.contains("passed"))
        .unwrap_or("");
    assert!(!summary.contains("skipped"), "{summary}");
}
