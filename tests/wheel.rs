//! `make wheel`: a manylinux wheel with libode bundled, installed into a
//! fresh venv and running README's Python example with no cargo on PATH
//! and no build tree in reach: the wheel alone carries the extension and
//! the C libraries it links.

mod common;

use std::path::Path;
use std::process::Command;

/// README's Python example: the code block after "From Python".
fn readme_example() -> String {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let from = text
        .find("From Python")
        .expect("README has its Python section");
    let block = &text[from..];
    let start = block.find("```python\n").expect("a python block") + "```python\n".len();
    let end = block[start..].find("```").expect("the block ends") + start;
    block[start..end].to_string()
}

#[test]
fn the_wheel_installs_anywhere_and_runs_the_readme_example() {
    // maturin and patchelf, for `make wheel`, in a venv of their own.
    let Some(python) = common::python::with_packages(
        "wheel-builder",
        &["maturin>=1.5,<2", "patchelf"],
        &["maturin"],
    ) else {
        return;
    };
    let builder = python.parent().unwrap().parent().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let wheels = dir.path().join("wheels");
    let made = Command::new("make")
        .arg("--no-print-directory")
        .arg("wheel")
        .arg(format!("WHEEL_VENV={}", builder.display()))
        .arg(format!("WHEEL_DIR={}", wheels.display()))
        .current_dir(root)
        .output()
        .unwrap();
    assert!(
        made.status.success(),
        "make wheel failed:\n{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let wheel: Vec<_> = std::fs::read_dir(&wheels)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(wheel.len(), 1, "{wheel:?}");
    let wheel = &wheel[0];
    let name = wheel.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.contains("manylinux") && name.contains("abi3"),
        "{name}"
    );
    let size = std::fs::metadata(wheel).unwrap().len();
    assert!(size < 10 << 20, "{name}: {size} bytes, not stripped?");
    // libode inside the wheel, beside the extension.
    let listing = Command::new(&python)
        .args([
            "-c",
            "import sys, zipfile; print('\\n'.join(zipfile.ZipFile(sys.argv[1]).namelist()))",
        ])
        .arg(wheel)
        .output()
        .unwrap();
    let listing = String::from_utf8_lossy(&listing.stdout);
    assert!(listing.contains("tacit_reach.libs/libode"), "{listing}");
    // A fresh venv, the wheel installed (numpy from the package index).
    let fresh = dir.path().join("fresh");
    let ok = |c: &mut Command| {
        let o = c.output().unwrap();
        assert!(
            o.status.success(),
            "{c:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        o
    };
    ok(Command::new("python3").args(["-m", "venv"]).arg(&fresh));
    ok(Command::new(fresh.join("bin/python"))
        .args(["-m", "pip", "install", "-q"])
        .arg(wheel));
    // No cargo, no rustc, no build tree: PATH holds the venv and the system
    // only, and the example runs from an empty folder.
    let path = format!("{}:/usr/bin:/bin", fresh.join("bin").display());
    let cargo = Command::new("sh")
        .args(["-c", "command -v cargo rustc"])
        .env("PATH", &path)
        .output()
        .unwrap();
    assert!(!cargo.status.success(), "cargo is on {path}");
    let here = dir.path().join("elsewhere");
    std::fs::create_dir(&here).unwrap();
    let example = format!(
        "{}\nimport tacit_reach._native as n\nprint(rep['table1'].dtype.names)\nprint('loaded from', n.__file__)\nprint('theta1 samples', len(theta1))\n",
        readme_example()
    );
    let run = ok(Command::new(fresh.join("bin/python"))
        .args(["-c", &example])
        .env("PATH", &path)
        .env_remove("LD_LIBRARY_PATH")
        .env_remove("PYTHONPATH")
        .current_dir(&here));
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(
        out.contains("'paper_pd_j'") && out.contains("theta1 samples 60000"),
        "{out}"
    );
    assert!(
        out.contains(&format!("loaded from {}", fresh.display())),
        "{out}"
    );
    // The extension resolves libode to the wheel's copy, not the system's.
    let so = out
        .lines()
        .find_map(|l| l.strip_prefix("loaded from "))
        .unwrap()
        .to_string();
    let ldd = Command::new("ldd").arg(&so).output().unwrap();
    let ldd = String::from_utf8_lossy(&ldd.stdout);
    let ode = ldd.lines().find(|l| l.contains("libode")).unwrap_or("");
    assert!(ode.contains("tacit_reach.libs"), "{ldd}");
}
