//! The edges a hostile pass found: inputs that would block the command
//! forever, outputs that would replace their own input, an animation span
//! given backwards, and recoveries that took what was not theirs.

mod common;

use std::path::Path;
use std::process::Command;

use common::folders::{machinery, replicate, rigid_run};
use common::{ok, reach_in, stderr};

fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

fn refused(o: &std::process::Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    assert!(stderr(o).contains(needle), "{needle}: {}", stderr(o));
}

/// A FIFO no process writes, given as an input, is refused within a few
/// seconds instead of blocking forever (the issue's --config, --model and
/// --series, then held out: a plot's run, a sweep specification, a model
/// file to import); a device is refused by its kind.
#[test]
fn inputs_that_would_block_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("f"));
    let cases: Vec<Vec<&str>> = vec![
        vec!["config", "--config", "f"],
        vec!["config", "--model", "f"],
        vec!["model", "export", "--format", "mot", "--series", "f"],
        vec!["plot", "f"],
        vec!["sweep", "f", "--out", "o"],
        vec!["model", "import", "f"],
    ];
    let start = std::time::Instant::now();
    let runs: Vec<_> = cases
        .iter()
        .map(|args| {
            let (args, d) = (args.clone(), d.to_path_buf());
            let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
            std::thread::spawn(move || {
                let refs: Vec<&str> = args.iter().map(String::as_str).collect();
                (args.clone(), reach_in(&refs, &d))
            })
        })
        .collect();
    for r in runs {
        let (args, o) = r.join().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("FIFO"), "{args:?}: {}", stderr(&o));
    }
    assert!(start.elapsed().as_secs() < 60);
    refused(
        &reach_in(&["config", "--config", "/dev/null"], d),
        "a device",
    );
}

/// A shell's pipe is read however slow its writer (a review found a 6-s
/// writer refused as a FIFO without one).
#[test]
fn a_slow_pipe_is_read_as_it_comes() {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_reach"))
        .args(["config", "--config", "/dev/stdin"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    std::thread::sleep(std::time::Duration::from_secs(7));
    stdin.write_all(b"[controller]\nk = 81.0\n").unwrap();
    drop(stdin);
    let o = child.wait_with_output().unwrap();
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("k = 81.0"));
}

/// An output that is the input is refused before anything is written:
/// the animation over its own series and motion file over its
/// run, then held out: the same file by another name (a hard link), a
/// configuration written over by its run, a model imported over itself.
#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&rigid_run(d, "r.csv", "2"));
    let before = std::fs::read(d.join("r.csv")).unwrap();
    std::fs::hard_link(d.join("r.csv"), d.join("same.gif")).unwrap();
    let cases: &[&[&str]] = &[
        &["animate", "r.csv", "--out", "r.csv"],
        &[
            "model", "export", "--format", "mot", "--series", "r.csv", "--out", "r.csv",
        ],
        &["animate", "r.csv", "--out", "same.gif"],
        &[
            "animate",
            "r.csv",
            "--compare",
            "same.gif",
            "--out",
            "same.gif",
        ],
    ];
    for args in cases {
        refused(&reach_in(args, d), "is the input");
        assert_eq!(std::fs::read(d.join("r.csv")).unwrap(), before, "{args:?}");
    }
    std::fs::write(d.join("c.toml"), "[controller]\nk = 80.0\n").unwrap();
    let run = reach_in(
        &[
            "run",
            "--engine",
            "rigid",
            "--duration",
            "1",
            "--config",
            "c.toml",
            "--out",
            "c.toml",
        ],
        d,
    );
    refused(&run, "is the input");
    ok(&reach_in(
        &["model", "export", "--format", "matode", "--out", "m.xml"],
        d,
    ));
    refused(
        &reach_in(&["model", "import", "m.xml", "--out", "m.xml"], d),
        "is the input",
    );
    assert!(std::fs::read_to_string(d.join("m.xml"))
        .unwrap()
        .contains("<ode"));
}

/// `--from` after `--to` is refused as given, not after both are clamped
/// to the last row: the 3.9999 .. 3.999 of a 4-s run, then a
/// held-out pair within the run's last sample of a 2-s run.
#[test]
fn an_animation_span_given_backwards_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&rigid_run(d, "four.csv", "4"));
    ok(&rigid_run(d, "two.csv", "2"));
    for (csv, from, to) in [
        ("four.csv", "3.9999", "3.999"),
        ("two.csv", "2.0", "1.9995"),
    ] {
        let o = reach_in(&["animate", csv, "--from", from, "--to", to], d);
        refused(&o, "must not be after --to");
        assert!(!d.join(csv.replace(".csv", ".gif")).exists());
    }
}

/// A folder of a staging folder's name that this machinery did not make
/// (the issue's `.o.1.ABCDEFGH.reach-new`, then held out: a file set's
/// name in a plot's folder) is left alone with what it holds; a FIFO of a
/// temporary's or a hidden folder's name in an old folder a kill left is
/// not carried into the results.
#[test]
fn recovery_takes_only_what_it_made() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let users = d.join(".o.1.ABCDEFGH.reach-new");
    std::fs::create_dir(&users).unwrap();
    std::fs::write(users.join("thesis.tex"), "mine").unwrap();
    ok(&replicate(d, "o"));
    ok(&replicate(d, "o"));
    assert_eq!(
        std::fs::read_to_string(users.join("thesis.tex")).unwrap(),
        "mine"
    );
    std::fs::create_dir(d.join("s")).unwrap();
    ok(&rigid_run(d, "s/r.csv", "2"));
    let set_named = d.join("s/.reach-set.1.ABCDEFGH.reach-new");
    std::fs::create_dir(&set_named).unwrap();
    std::fs::write(set_named.join("notes"), "mine").unwrap();
    ok(&reach_in(&["plot", "s/r.csv"], d));
    assert_eq!(
        std::fs::read_to_string(set_named.join("notes")).unwrap(),
        "mine"
    );

    // An old folder a kill cut off after the exchange (it carries the
    // old folder's mark), holding FIFOs under machinery names.
    let old = d.join(".o.4000000001.abcdefgh.reach-new");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join(".reach-old"), "").unwrap();
    std::fs::write(old.join("notes.txt"), "user's").unwrap();
    mkfifo(&old.join("x.reach-tmp"));
    mkfifo(&old.join(".y.1.ABCDEFGH.reach-new"));
    ok(&replicate(d, "o"));
    assert!(d.join("o/notes.txt").is_file());
    assert_eq!(machinery(&d.join("o")), Vec::<String>::new());
    assert!(!old.exists());
}
