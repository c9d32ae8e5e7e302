//! `reach animate`: a GIF of one run or two side by side, its frames taken
//! at the frame rate, the same bytes every time, its colours exact, runs
//! of other lengths drawn over the span they share, and bad spans refused.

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
            "--no-optimal",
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
    // A run whose rows all lie after pd.csv's end (times + 10 s).
    std::fs::write(d.join("late.csv"), {
        let text = std::fs::read_to_string(d.join("r/pd.csv")).unwrap();
        let mut lines = text.lines();
        let mut out = format!("{}\n", lines.next().unwrap());
        for l in lines.take(100) {
            let (t, rest) = l.split_once(',').unwrap();
            out += &format!("{},{rest}\n", t.parse::<f64>().unwrap() + 10.0);
        }
        out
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
                "late.csv",
                "--out",
                "bad.gif",
            ],
            "share no time",
        ),
        (
            &[
                "animate",
                "r/pd.csv",
                "--compare",
                "short.csv",
                "--to",
                "0.2",
                "--out",
                "bad.gif",
            ],
            "--to must be within the span the runs share, 0 .. 0.099 s",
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

/// The colours of a GIF's global palette, and the RGB pixels of its frames.
fn palette_and_frames(path: &Path) -> (Vec<[u8; 3]>, Vec<Vec<u8>>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let palette = d
        .global_palette()
        .expect("one global palette")
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert!(f.palette.is_none(), "a frame with its own palette");
        frames.push(f.buffer.to_vec());
    }
    (palette, frames)
}

/// One fixed palette for every frame, holding the drawing's colours
/// exactly: the white page, the arm's blue, the target's green and black
/// (a quantiser once turned them into near neighbours). Runs of other
/// lengths are drawn over the span they share, with a note naming it; no
/// progress bar reaches a stderr that is not a terminal.
#[test]
fn fixed_palette_and_a_common_span() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = reach_in(&["run", "--set", "sim.duration=3", "--out", "long.csv"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = reach_in(
        &[
            "run",
            "--controller",
            "pd",
            "--set",
            "sim.duration=2",
            "--out",
            "short.csv",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = reach_in(
        &[
            "animate",
            "long.csv",
            "--compare",
            "short.csv",
            "--fps",
            "4",
            "--out",
            "both.gif",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("drawing the span they share, 0 .. 1.999 s"),
        "{err}"
    );
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    // 0 .. 1.999 s at 4 frames a second.
    let (palette, frames) = palette_and_frames(&d.join("both.gif"));
    assert_eq!(frames.len(), 8);
    assert!(palette.len() <= 256);
    for c in [[255, 255, 255], [0, 0, 0], [31, 119, 180], [44, 160, 44]] {
        assert!(palette.contains(&c), "{c:?} not in the palette");
        assert!(
            frames[0].chunks_exact(4).any(|p| p[..3] == c),
            "{c:?} not drawn in the first frame"
        );
    }
    // The page's corner is white.
    assert_eq!(frames[0][..4], [255, 255, 255, 255]);
}

/// The help names the default span (the last 4 s), not "the last task
/// cycle".
#[test]
fn help_names_the_default_span() {
    let dir = tempfile::tempdir().unwrap();
    let o = reach_in(&["animate", "--help"], dir.path());
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("by default its last 4 s"), "{help}");
    assert!(!help.contains("last task cycle"), "{help}");
}
