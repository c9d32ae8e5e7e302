//! Every echo of what a user typed is bounded and escaped: a flag's value
//! the argument parser refuses, an environment variable, a path in a
//! message. A 100 kB value gives a short error, a newline in a value
//! cannot forge a line of standard error, and a file name cannot send a
//! terminal escape sequence.

mod common;

use common::{reach_in, stderr};

/// The commands and flags the issue found echoing whole, then held-out
/// ones (other commands, other parsers: a choice, a list, an integer).
const FLAGS: &[&[&str]] = &[
    &["run", "--duration"],
    &["animate", "x.csv", "--fps"],
    &["fidelity", "--global-evals"],
    &["run", "--engine"],
    &["replicate", "--jobs"],
    &["sweep", "s.toml", "--shard"],
    // Held out.
    &["run", "--preset"],
    &["replicate", "--controllers"],
    &["plot", "x.csv", "--colormap"],
    &["run", "--integrator"],
    &["assess", "--jobs"],
];

fn refused(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let o = reach_in(args, dir.path());
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

#[test]
fn refused_flag_values_are_echoed_bounded_and_escaped() {
    let huge = "9x".repeat(50_000);
    for flag in FLAGS {
        for value in [huge.clone(), format!("--x={huge}")] {
            let mut args = flag.to_vec();
            args.push(&value);
            let e = refused(&args);
            assert!(e.len() < 2_000, "{flag:?}: {} bytes", e.len());
        }
        for value in ["1\nerror: forged", "x\u{1b}[2J\u{1b}]0;pwned\u{7}", "a\rb"] {
            let mut args = flag.to_vec();
            args.push(value);
            let e = refused(&args);
            assert!(
                !e.lines().any(|l| l.starts_with("error: forged")),
                "{flag:?}: {e}"
            );
            assert!(
                !e.chars().any(|c| c.is_control() && c != '\n'),
                "{flag:?}: {e:?}"
            );
        }
    }
    // `--flag=value` and a short flag's attached value too; a flag given
    // three times (the issue's --shard).
    let long = format!("--duration={huge}");
    assert!(refused(&["run", &long]).len() < 2_000);
    let short = format!("-j{huge}");
    assert!(refused(&["replicate", &short]).len() < 2_000);
    let e = refused(&[
        "sweep", "s.toml", "--shard", &huge, "--shard", &huge, "--shard", &huge,
    ]);
    assert!(e.len() < 2_000, "{} bytes", e.len());
}

#[test]
fn a_bad_memory_limit_is_quoted_short() {
    let dir = tempfile::tempdir().unwrap();
    for value in ["x".repeat(100_000), "8G\nerror: forged".into()] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_reach"))
            .args(["replicate", "--no-assess", "--no-optimal", "--out", "o"])
            .env("REACH_MEMORY_LIMIT", &value)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("REACH_MEMORY_LIMIT"), "{}", stderr(&o));
        assert!(stderr(&o).len() < 1_000, "{} bytes", stderr(&o).len());
        assert!(!stderr(&o).lines().any(|l| l.starts_with("error: forged")));
    }
}

/// A path is shown escaped wherever it is printed: the "wrote"
/// line of an export, then held out: a missing input's error, and a run's
/// output in its error.
#[test]
fn paths_are_shown_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let hostile = "e\u{1b}[2J\u{1b}]0;pwned\u{7}\nerror: forged";
    let out = format!("{hostile}.osim");
    let o = reach_in(
        &["model", "export", "--format", "osim", "--out", &out],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join(&out).is_file());
    let input = format!("{hostile}.csv");
    let missing = reach_in(&["plot", &input], dir.path());
    assert_eq!(missing.status.code(), Some(2));
    let not_a_file = format!("{hostile}/");
    let run = reach_in(
        &[
            "run",
            "--engine",
            "rigid",
            "--duration",
            "1",
            "--out",
            &not_a_file,
        ],
        dir.path(),
    );
    assert_eq!(run.status.code(), Some(2));
    for o in [&o, &missing, &run] {
        let text = format!("{}{}", stderr(o), String::from_utf8_lossy(&o.stdout));
        assert!(
            !text.chars().any(|c| c.is_control() && c != '\n'),
            "{text:?}"
        );
        assert!(
            !text.lines().any(|l| l.starts_with("error: forged")),
            "{text}"
        );
        assert!(text.contains("\\u{1b}"), "the path is shown: {text}");
    }
}

/// Only what could harm is escaped: a path's backslash, quote and accent
/// are shown as they are, once (a review found them escaped, twice in a
/// series' error); an argument that is one control character leaves the
/// parser's own lines alone.
#[test]
fn harmless_characters_are_shown_as_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let name = "we\\ird \"Résumé\".csv";
    common::ok(&reach_in(
        &["run", "--engine", "rigid", "--duration", "1", "--out", name],
        d,
    ));
    let o = reach_in(&["plot", name], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let shown = format!("{}{}", stderr(&o), String::from_utf8_lossy(&o.stdout));
    assert!(
        shown.contains("we\\ird \"Résumé\"_fig3_path.png"),
        "{shown}"
    );
    std::fs::write(d.join("bad.csv"), "bogus\n").unwrap();
    let bad = format!("{}.csv", "x\\y");
    std::fs::copy(d.join("bad.csv"), d.join(&bad)).unwrap();
    let e = refused(&["plot", &d.join(&bad).to_string_lossy()]);
    assert!(e.contains("x\\y.csv: line 1"), "{e}");
    let e = refused(&["run", "\n"]);
    assert!(
        e.contains("'\\n'") && e.lines().any(|l| l.starts_with("Usage:")),
        "{e}"
    );
    for arg in [">\n", ".\n", "\nU", "\n\n"] {
        let e = refused(&["run", arg]);
        assert!(
            e.lines().any(|l| l == "Usage: reach run [OPTIONS]"),
            "{arg:?}: {e}"
        );
    }
}
