//! The control laws on the command line: `--controllers pd,tacit` is the
//! default replication byte for byte; the help texts list the registered
//! laws with their summaries; a lineup or a law that is not registered is
//! refused with status 2, naming it and the registered ones, before
//! anything is written.

mod common;

use common::{files_in, ok, reach_in, stderr};

#[test]
fn the_paper_s_lineup_is_the_default_replication_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "replicate",
        "--no-optimal",
        "--set",
        "sim.duration=6",
        "--engine",
        "rigid",
        "--no-assess",
    ];
    let run = |out: &str, extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        args.extend(["--out", out]);
        ok(&reach_in(&args, dir.path()));
    };
    run("default", &[]);
    run("lineup", &["--controllers", "pd,tacit"]);
    let (a, b) = (dir.path().join("default"), dir.path().join("lineup"));
    let files = files_in(&a);
    assert_eq!(files, files_in(&b));
    assert!(files.contains(&"verdict.md".to_string()), "{files:?}");
    for f in &files {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs");
    }
}

#[test]
fn the_help_lists_the_registered_laws() {
    let dir = tempfile::tempdir().unwrap();
    for cmd in ["run", "replicate"] {
        let o = reach_in(&[cmd, "--help"], dir.path());
        ok(&o);
        let text = String::from_utf8_lossy(&o.stdout);
        for needle in [
            "pd",
            "tacit",
            "eq. (1) without the integral term",
            "eq. (1) with the integral term",
        ] {
            assert!(
                text.contains(needle),
                "reach {cmd} --help lacks {needle}:\n{text}"
            );
        }
    }
}

#[test]
fn unknown_laws_and_lineups_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &[&str]); 5] = [
        (
            &["replicate", "--controllers", "pd"],
            &["at least one learner"],
        ),
        (
            &["replicate", "--controllers", "pd,pid"],
            &["\"pid\"", "pd, tacit"],
        ),
        (&["replicate", "--controllers", "tacit,tacit"], &["twice"]),
        (&["run", "--controller", "pid"], &["pid", "pd", "tacit"]),
        (
            &["config", "--set", "controller.kind=\"pid\""],
            &["pid", "`pd`, `tacit`, `fel`"],
        ),
    ];
    for (args, needles) in cases {
        let mut args = args.to_vec();
        if args[0] != "config" {
            args.extend(["--out", "out"]);
        }
        let o = reach_in(&args, dir.path());
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        for n in needles {
            assert!(msg.contains(n), "{args:?} lacks {n}: {msg}");
        }
        assert!(files_in(dir.path()).is_empty(), "{args:?} wrote something");
    }
    std::fs::write(
        dir.path().join("s.toml"),
        "controllers = [\"pd\", \"pid\"]\n",
    )
    .unwrap();
    let o = reach_in(&["sweep", "s.toml", "--out", "sw"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("pd, tacit"), "{}", stderr(&o));
}
