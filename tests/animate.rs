//! `reach animate`: a GIF of one run or two side by side, its frames taken
//! at the frame rate, the same bytes every time, and bad spans refused.

mod common;

use std::path::Path;

use common::{reach_in, stderr};

/// The frames of a GIF file: (width, height, frame count, first and last
/// frames' pixels).
fn decode(path: &Path) -> (u16, u16, usize, Vec<u8>, Vec<u8>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (d.width(), d.height());
    let (mut n, mut first, mut last) = (0, Vec::new(), Vec::new());
    while let Some(f) = d.read_next_frame().unwrap() {
        if n == 0 {
            first = f.buffer.to_vec();
        }
        last = f.buffer.to_vec();
        n += 1;
    }
    (w, h, n, first, last)
}

#[test]
fn one_run_or_two_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = reach_in(
        &[
            "replicate",
            "--no-assess",
            "--set",
            "sim.duration=4",
            "--out",
            "r",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = reach_in(&["animate", "r/tacit.csv", "--fps", "10"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    // The default span: the last 4 s (here the whole run, 0 .. 3.999 s).
    let (w, h, n, first, last) = decode(&d.join("r/tacit.gif"));
    assert_eq!((w, h, n), (480, 480, 40));
    assert_ne!(first, last, "the arm did not move");
    let args = [
        "animate",
        "r/pd.csv",
        "--compare",
        "r/tacit.csv",
        "--from",
        "2",
        "--to",
        "3",
        "--fps",
        "5",
        "--out",
        "both.gif",
    ];
    let o = reach_in(&args, d);
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h, n, ..) = decode(&d.join("both.gif"));
    assert_eq!((w, h, n), (960, 480, 6));
    let bytes = std::fs::read(d.join("both.gif")).unwrap();
    let o = reach_in(&args, d);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read(d.join("both.gif")).unwrap(),
        bytes,
        "not deterministic"
    );

    // `--to` the run's end (4 s; its last row is at 3.999 s) is its last
    // row; past that is refused.
    let o = reach_in(
        &[
            "animate", "r/pd.csv", "--from", "3.5", "--to", "4", "--fps", "10", "--out", "end.gif",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(decode(&d.join("end.gif")).2, 5);

    // Bad spans and grids are input errors, and leave no file.
    std::fs::write(d.join("short.csv"), {
        let text = std::fs::read_to_string(d.join("r/pd.csv")).unwrap();
        text.lines().take(100).collect::<Vec<_>>().join("\n") + "\n"
    })
    .unwrap();
    for (args, needle) in [
        (
            &["animate", "r/pd.csv", "--from", "9", "--out", "bad.gif"][..],
            "--from",
        ),
        (
            &[
                "animate", "r/pd.csv", "--from", "3", "--to", "2", "--out", "bad.gif",
            ],
            "after",
        ),
        (
            &[
                "animate",
                "r/pd.csv",
                "--compare",
                "short.csv",
                "--out",
                "bad.gif",
            ],
            "time grid",
        ),
        (
            &["animate", "r/pd.csv", "--fps", "0", "--out", "bad.gif"],
            "fps",
        ),
        (
            &["animate", "r/pd.csv", "--to", "4.01", "--out", "bad.gif"],
            "--to must be within the run's 0 .. 4",
        ),
    ] {
        let o = reach_in(args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(!d.join("bad.gif").exists());
    }
}
