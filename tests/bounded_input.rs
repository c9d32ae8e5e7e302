//! Input that cannot harm (issue 25): a model file nested 13,000 deep or of
//! 100,000 bodies, an input file without end, and huge or hostile text in a
//! configuration, a sweep specification, a model file or a time series are
//! each refused with status 2 and a short error (under a kilobyte, no raw
//! control character), at once rather than after minutes or a crash.

mod common;

use std::path::Path;
use std::process::Output;

use common::{reach_in, stderr};

/// Asserts that a command was refused as bad input (status 2) with a short
/// error holding every one of `needles` and no raw ESC, and returns it.
fn refused_short(o: &Output, needles: &[&str]) -> String {
    let err = stderr(o);
    let shown = &err[..err.len().min(2000)];
    assert_eq!(o.status.code(), Some(2), "{shown}");
    assert!(err.len() < 1000, "{} bytes of stderr: {shown}", err.len());
    assert!(!err.contains('\u{1b}'), "a raw ESC in {shown:?}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {shown}");
    }
    err
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    std::fs::write(dir.join(name), text).unwrap();
    name.to_string()
}

/// Items 4 and 5: the deep file aborted with a stack overflow (status 134)
/// through `reach model import` and `--model`; the file of 100,000 bodies
/// took minutes.
#[test]
fn a_deep_or_huge_model_file_is_refused_short() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let deep = write(
        d,
        "deep.xml",
        &format!(
            "<ode>{}{}</ode>",
            "<a>".repeat(13_000),
            "</a>".repeat(13_000)
        ),
    );
    let o = reach_in(&["model", "import", &deep], d);
    refused_short(&o, &["deep.xml", "nested more than 64 deep"]);
    let o = reach_in(&["run", "--model", &deep, "--out", "out"], d);
    refused_short(&o, &["deep.xml", "nested more than 64 deep"]);

    let paper = reach_in(&["model", "export", "--format", "matode"], d);
    common::ok(&paper);
    let paper = String::from_utf8(paper.stdout).unwrap();
    let body = "<body name=\"b\"><mass>1</mass><IZZ>1</IZZ></body>\n";
    let many = write(
        d,
        "many.xml",
        &paper.replacen(
            "</object>",
            &format!("{}</object>", body.repeat(100_000)),
            1,
        ),
    );
    let o = reach_in(&["model", "import", &many], d);
    refused_short(&o, &["many.xml", "ode/object/body", "at most 16"]);
}

/// Item 8: `--config /dev/zero` read until the memory ran out. Every input
/// file is read to a cap of 16 MiB, a pipe as a file; a device is refused
/// by its kind before it is opened (tests/hostile_edges.rs).
#[test]
fn input_files_are_read_to_a_cap() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, flag) in [
        (
            &["run", "--config", "/dev/zero", "--out", "o"][..],
            "--config",
        ),
        (
            &["run", "--model", "/dev/zero", "--out", "o"][..],
            "--model",
        ),
        (&["model", "import", "/dev/zero"][..], "model file"),
        (
            &["sweep", "/dev/zero", "--out", "o"][..],
            "sweep specification",
        ),
    ] {
        let o = reach_in(args, d);
        refused_short(&o, &[flag, "/dev/zero", "a device"]);
    }
    // A file one byte over the cap; the same text within it is only
    // malformed.
    let mut text = "#".repeat(16 << 20);
    let at_cap = write(d, "at_cap.toml", &text);
    text.push('#');
    let over = write(d, "over.toml", &text);
    let o = reach_in(&["config", "--config", &over], d);
    refused_short(&o, &["--config", "over.toml", "16777216 bytes"]);
    let o = reach_in(&["config", "--config", &at_cap], d);
    common::ok(&o);

    // A pipe within the cap reads as the file would.
    let fifo = d.join("c.fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::write(fifo, "[controller]\nk = 80.0\n").unwrap())
    };
    let o = reach_in(&["config", "--config", "c.fifo"], d);
    writer.join().unwrap();
    common::ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("k = 80.0"));
}

/// Item 7: a 100 MB key gave a 210 MB error; a sweep axis key,
/// `controllers`, a TOML syntax error, an enum value and an XML tag or
/// name were echoed whole, and ESC bytes reached the terminal raw.
#[test]
fn huge_or_hostile_text_is_quoted_short() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let k = "k".repeat(1 << 20);
    let configs = [
        (format!("[controller]\n{k} = 1\n"), "unknown field"),
        (format!("{k} = 1\n"), "unknown field"),
        (format!("[controller]\nk = 1 {k}\n"), "malformed TOML"),
        (
            format!("[controller]\nk = {}@\n", " ".repeat(1 << 20)),
            "malformed TOML",
        ),
        (format!("[controller]\nkind = \"{k}\"\n"), "controller.kind"),
        (
            "[controller]\nkind = \"\\u001b[31mred\"\n".to_string(),
            "\\u{1b}[31mred",
        ),
        (
            "[controller]\n\"\\u001b[2J\" = 1\n".to_string(),
            "\\u{1b}[2J",
        ),
    ];
    for (i, (text, needle)) in configs.iter().enumerate() {
        let name = write(d, &format!("c{i}.toml"), text);
        let o = reach_in(&["config", "--config", &name], d);
        refused_short(&o, &[needle]);
    }
    // Past the cap, refused for its size before it is parsed.
    let name = write(
        d,
        "huge.toml",
        &format!("[controller]\n{} = 1\n", "k".repeat(100 << 20)),
    );
    let o = reach_in(&["config", "--config", &name], d);
    refused_short(&o, &["16 MiB"]);

    let specs = [
        format!("[[axis]]\nkey = \"{k}\"\nvalues = [1]\n"),
        format!("[[axis]]\nkey = \"controller.{k}\"\nvalues = [1]\n"),
        "[[axis]]\nkey = \"controller.\\u001b[31m\"\nvalues = [1]\n".to_string(),
        format!("controllers = \"{k}\"\n"),
        format!("controllers = [\"{k}\"]\n"),
        format!("[base]\nset = [\"controller.{k}=1\"]\n"),
    ];
    for (i, text) in specs.iter().enumerate() {
        let name = write(d, &format!("s{i}.toml"), text);
        let o = reach_in(&["sweep", &name, "--out", "o"], d);
        refused_short(&o, &[&name]);
    }

    let xml = [
        format!("<ode><{k}></ode>"),
        format!("<{k}/>"),
        format!("<ode><object><body name=\"{k}\"/></object></ode>"),
    ];
    for (i, text) in xml.iter().enumerate() {
        let name = write(d, &format!("m{i}.xml"), text);
        let o = reach_in(&["model", "import", &name], d);
        refused_short(&o, &[&name]);
    }

    let set = [
        format!("controller.{}=1", "k".repeat(100_000)),
        format!("controller.kind={}", "k".repeat(100_000)),
        "controller.\u{1b}[31m=1".to_string(),
        "controller.kind=\"\u{1b}[31m\"".to_string(),
    ];
    for s in &set {
        let o = reach_in(&["config", "--set", s], d);
        refused_short(&o, &["controller."]);
    }

    // A series header of a million commas was answered with a header of
    // a million columns (11.5 MB).
    let name = write(d, "commas.csv", &format!("{}\n0\n", ",".repeat(1_000_000)));
    let o = reach_in(&["plot", &name, "--out", "plots"], d);
    refused_short(&o, &["bad header", "(1000000 characters)"]);
}

/// Item 16: a second line of a `--set` value was dropped, a nonzero number
/// that underflows was set as 0, `--frequencies nan` was called "a string",
/// and 1e-300 was printed with three hundred zeros.
#[test]
fn numbers_and_lines_are_not_silently_changed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = reach_in(&["config", "--set", "controller.k=150\nsim.duration=4"], d);
    refused_short(&o, &["controller.k", "line break"]);
    let o = reach_in(&["config", "--set", "controller.k=1e-400"], d);
    refused_short(&o, &["controller.k", "1e-400", "underflows to 0"]);
    let o = reach_in(&["config", "--set", "controller.k=0.0"], d);
    common::ok(&o);
    let o = reach_in(&["extended", "--frequencies", "0.5,nan", "--out", "o"], d);
    let err = refused_short(&o, &["--frequencies", "NaN is not a finite number"]);
    assert!(!err.contains("string"), "{err}");
    let o = reach_in(&["config", "--set", "sim.duration=1e-300"], d);
    let err = refused_short(&o, &["sim.duration (1e-300 s)"]);
    assert!(!err.contains("00000000"), "{err}");
    let spec = write(
        d,
        "tiny.toml",
        "[[axis]]\nkey = \"controller.k\"\nstart = 1e-300\nstop = 1\nstep = 1e-300\n",
    );
    let o = reach_in(&["sweep", &spec, "--out", "o"], d);
    let err = refused_short(&o, &["start = 1e-300", "step = 1e-300"]);
    assert!(!err.contains("00000000"), "{err}");
}
