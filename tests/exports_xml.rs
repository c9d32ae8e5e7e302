//! The model exports write XML their readers load, or refuse the name
//! (status 2, naming the key) before writing anything: every name of a
//! drawn set is exported in the three formats and read back by MatODE's
//! reader (ours, `reach model import`), MuJoCo and OpenSim, each of which
//! must find the very names; the characters XML 1.0 cannot carry, and the
//! names a reader refuses or takes for another element, are refused.

mod common;

use common::{reach_in, stderr};
use tacit_reach::config::{matode, mjcf, osim, Config};

/// The paper's arm with these segment names.
fn named(names: &[&str]) -> Config {
    let mut c = Config::paper();
    for (s, n) in c.arm.segments.iter_mut().zip(names) {
        s.name = (*n).to_string();
    }
    c
}

/// `reach model export --format FORMAT` of the paper's arm with segment
/// `i` named `name` (given as a TOML basic string, escapes and all).
fn export_cli(dir: &std::path::Path, format: &str, i: usize, name: &str) -> std::process::Output {
    let set = format!("arm.segments[{i}].name=\"{name}\"");
    reach_in(
        &[
            "model", "export", "--format", format, "--set", &set, "--out", "m.xml",
        ],
        dir,
    )
}

/// Characters XML 1.0 cannot carry, or carries only as a space: refused in
/// a segment's name by every export, naming the key, with status 2 and no
/// file written. The issue's cases, then held-out ones (other controls, a
/// C1 control, a noncharacter of another plane).
#[test]
fn names_with_characters_xml_cannot_carry_are_refused_by_every_export() {
    let dir = tempfile::tempdir().unwrap();
    let issue = [
        r"a\u0001b",
        r"a\u000Bb",
        r"a\u000Cb",
        r"a\u0000b",
        r"a\uFFFEb",
        r"a\uFFFFb",
    ];
    let normalised = [r"a\tb", r"a\nb", r"a\rb"];
    let held_out = [r"\u001F", r"x\u007F", r"\u0085y", r"a\uFDD0", r"\U0010FFFF"];
    for format in ["matode", "mjcf", "osim"] {
        for name in issue.iter().chain(&normalised).chain(&held_out) {
            let o = export_cli(dir.path(), format, 1, name);
            assert_eq!(o.status.code(), Some(2), "{format} {name}: {}", stderr(&o));
            assert!(
                stderr(&o).contains("arm.segments[1].name"),
                "{format} {name}: {}",
                stderr(&o)
            );
            assert!(!dir.path().join("m.xml").exists(), "{format} {name}");
        }
    }
    // A name too long for a label is refused too, and quoted short.
    let long = "n".repeat(100_000);
    let o = export_cli(dir.path(), "matode", 0, &long);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).len() < 1000, "{} bytes", stderr(&o).len());
}

/// What each reader refuses although XML carries it: MuJoCo a name given
/// twice within a kind of element, and its world body's name; OpenSim `.`
/// and `..` (a path's own and parent), `ground`. Held out: the names the
/// MJCF gives its own bodies and geoms, a name given twice further down.
#[test]
fn names_a_reader_refuses_are_refused_by_its_export() {
    let dir = tempfile::tempdir().unwrap();
    for (format, name) in [
        ("mjcf", "forearm"),
        ("mjcf", "world"),
        ("mjcf", "target"),
        ("mjcf", "plane"),
        ("mjcf", "hand"),
        ("osim", "."),
        ("osim", ".."),
        ("osim", "ground"),
        ("osim", "forearm"),
        ("matode", "forearm"),
        ("matode", "world"),
    ] {
        let o = export_cli(dir.path(), format, 0, name);
        assert_eq!(o.status.code(), Some(2), "{format} {name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("arm.segments["),
            "{format} {name}: {}",
            stderr(&o)
        );
        assert!(!dir.path().join("m.xml").exists());
    }
}

/// A drawn set of names (fixed seed): letters, digits, XML's own
/// characters, quotes, non-ASCII letters, symbols and spaces inside.
fn drawn_names() -> Vec<[String; 3]> {
    let alphabet: Vec<char> = "abcXYZ019_-.:;,=#<>&\"'é中ßΩ🙂~!?()[]{}@%^| \u{a0}\u{2028}"
        .chars()
        .collect();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    (0..40)
        .map(|k| {
            [0, 1, 2].map(|i| {
                let len = 1 + next(12);
                let body: String = (0..len).map(|_| alphabet[next(alphabet.len())]).collect();
                // Distinct within an arm (a clash is the other test's).
                format!("{body}{k}_{i}")
            })
        })
        .collect()
}

/// Every drawn name set either exports and reads back with its very names
/// (ours for MatODE, MuJoCo for MJCF, OpenSim for OpenSim), or is refused
/// naming the key.
#[test]
fn drawn_names_read_back_in_each_format_s_own_reader() {
    let dir = tempfile::tempdir().unwrap();
    let mut mjcf_files = Vec::new();
    let mut osim_files = Vec::new();
    let mut matode_read = 0;
    for (k, names) in drawn_names().iter().enumerate() {
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let c = named(&refs);
        match matode::export(&c) {
            Ok(text) => {
                let back = matode::import(&text).unwrap_or_else(|e| panic!("{names:?}: {e}"));
                let got: Vec<&str> = back.arm.segments.iter().map(|s| s.name.as_str()).collect();
                assert_eq!(got, refs, "the MatODE round trip");
                matode_read += 1;
            }
            Err(e) => assert!(e.to_string().contains("arm.segments["), "{e}"),
        }
        match mjcf::export(&c) {
            Ok(x) => {
                let p = dir.path().join(format!("m{k}.xml"));
                std::fs::write(&p, x).unwrap();
                mjcf_files.push((p, names.clone()));
            }
            Err(e) => assert!(e.contains("arm.segments["), "{e}"),
        }
        match osim::export(&c) {
            Ok(x) => {
                let p = dir.path().join(format!("o{k}.osim"));
                std::fs::write(&p, x).unwrap();
                osim_files.push((p, names.clone()));
            }
            Err(e) => assert!(e.contains("arm.segments["), "{e}"),
        }
    }
    // Names with a space or one of \ / * + are OpenSim's to refuse, with
    // white space at either end MatODE's (its reader trims); the others
    // must load. MuJoCo takes every one.
    assert!(matode_read >= 30, "{matode_read} MatODE models");
    assert_eq!(mjcf_files.len(), 40);
    assert!(osim_files.len() >= 5, "{} OpenSim models", osim_files.len());
    read_back(
        common::python::with_package("mujoco", "mujoco"),
        "import sys, json, mujoco\n\
         for p in sys.argv[1:]:\n\
         \x20   m = mujoco.MjModel.from_xml_path(p)\n\
         \x20   print(\"NAMES\", json.dumps([m.body(i).name for i in range(1, 4)]))\n",
        &mjcf_files,
    );
    read_back(
        common::python::with_package("opensim", "opensim"),
        "import sys, json, opensim\n\
         for p in sys.argv[1:]:\n\
         \x20   m = opensim.Model(p)\n\
         \x20   m.initSystem()\n\
         \x20   b = m.getBodySet()\n\
         \x20   print(\"NAMES\", json.dumps([b.get(i).getName() for i in range(b.getSize())]))\n",
        &osim_files,
    );
}

/// Runs `script` on the files, one line `NAMES` and a JSON list of the
/// names per file, and
/// compares them with the names given.
fn read_back(
    python: Option<std::path::PathBuf>,
    script: &str,
    files: &[(std::path::PathBuf, [String; 3])],
) {
    let Some(python) = python else {
        return;
    };
    let mut args: Vec<&std::ffi::OsStr> = vec!["-c".as_ref(), script.as_ref()];
    args.extend(files.iter().map(|(p, _)| p.as_os_str()));
    let out = common::python::stdout(&python, &args);
    // OpenSim prints its own lines (`[info] ...`) on standard output too.
    let lines: Vec<&str> = out
        .lines()
        .filter_map(|l| l.strip_prefix("NAMES "))
        .collect();
    assert_eq!(lines.len(), files.len(), "{out}");
    for (line, (path, names)) in lines.iter().zip(files) {
        let got: Vec<String> = serde_json::from_str(line).unwrap();
        assert_eq!(got, names.to_vec(), "{}", path.display());
    }
}
