//! `make install`'s script (scripts/install.sh) on the built binary: the
//! binary, every man page and the three shells' completions land under the
//! prefix, and a bad prefix installs nothing.

use std::path::Path;
use std::process::Command;

fn install(destdir: &Path, prefix: &str) -> std::process::Output {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/install.sh");
    Command::new("bash")
        .arg(script)
        .args([
            env!("CARGO_BIN_EXE_reach"),
            destdir.to_str().unwrap(),
            prefix,
        ])
        .output()
        .expect("bash runs")
}

#[test]
fn install_puts_the_binary_man_pages_and_completions_under_the_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let out = install(dir.path(), "/usr/local");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let root = dir.path().join("usr/local");
    let version = Command::new(root.join("bin/reach"))
        .arg("--version")
        .output()
        .unwrap();
    assert!(version.status.success());
    assert!(String::from_utf8_lossy(&version.stdout).starts_with("reach "));
    let man = root.join("share/man/man1");
    for page in [
        "reach.1",
        "reach-run.1",
        "reach-replicate.1",
        "reach-sweep.1",
    ] {
        let text = std::fs::read_to_string(man.join(page)).unwrap();
        assert!(text.contains(".TH"), "{page} is not a man page");
    }
    for (file, marker) in [
        ("share/bash-completion/completions/reach", "complete"),
        ("share/zsh/site-functions/_reach", "#compdef reach"),
        (
            "share/fish/vendor_completions.d/reach.fish",
            "complete -c reach",
        ),
    ] {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        assert!(text.contains(marker), "{file}");
    }
}

#[test]
fn a_relative_prefix_is_refused_and_installs_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = install(dir.path(), "usr/local");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("PREFIX must be an absolute path"));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
