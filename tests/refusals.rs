//! Bad input to the drawing commands is status 2 with a message (issue 25,
//! item 16): an animation whose frame count overflows, and a series the
//! figures cannot draw (one row, another joint count).

mod common;

use std::path::Path;

use common::{reach_in, stderr};
use tacit_reach::io::series::csv_header;

/// Writes `DIR/NAME.csv`: a series of `joints` joints at the times `t`,
/// every other value 0.
fn write_series(dir: &Path, name: &str, joints: usize, t: &[f64]) {
    let mut text = csv_header(joints);
    text.push('\n');
    for &t in t {
        text += &format!("{t:?}");
        for _ in 0..4 + 3 * joints {
            text += ",0";
        }
        text.push('\n');
    }
    std::fs::write(dir.join(format!("{name}.csv")), text).unwrap();
}

#[test]
fn an_animation_whose_frame_count_overflows_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // Two rows 1e308 s apart: (to - from) x fps is infinite, whose count
    // once wrapped to 0 frames (an empty GIF, status 0; a panic in a debug
    // build).
    write_series(dir.path(), "far", 3, &[0.0, 1e308]);
    let o = reach_in(
        &["animate", "far.csv", "--from", "0", "--to", "1e308"],
        dir.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for part in ["--from", "--to", "--fps", "at most 3000"] {
        assert!(err.contains(part), "{part} in {err}");
    }
    assert!(!dir.path().join("far.gif").exists());
    // A span that fits is drawn: 3 frames.
    write_series(dir.path(), "near", 3, &[0.0, 1.0, 2.0]);
    let o = reach_in(&["animate", "near.csv", "--fps", "1"], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        common::text(&o).contains("(3 frames)"),
        "{}",
        common::text(&o)
    );
}

#[test]
fn plot_refuses_what_its_figures_cannot_draw_with_status_2() {
    let dir = tempfile::tempdir().unwrap();
    write_series(dir.path(), "one_row", 3, &[0.0]);
    write_series(dir.path(), "two_joints", 2, &[0.0, 0.001, 0.002]);
    for (name, want) in [("one_row", "at least 2 rows"), ("two_joints", "3 joints")] {
        let o = reach_in(
            &["plot", &format!("{name}.csv"), "--out", "plots"],
            dir.path(),
        );
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(want), "{name}: {err}");
    }
}
