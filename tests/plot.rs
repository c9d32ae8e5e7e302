//! `reach plot --compare`: two runs in each figure, named in fig. 6's
//! legend, beside the one-run figures they differ from; a second run the
//! figures cannot draw with the first is refused with status 2.

mod common;

use std::path::Path;

use common::{reach_in, stderr};

fn run(d: &Path, controller: &str, seconds: &str, out: &str) {
    let o = reach_in(
        &[
            "run",
            "--controller",
            controller,
            "--set",
            &format!("sim.duration={seconds}"),
            "--out",
            out,
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The text of an SVG's `<text>` elements, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

const FIGURES: [&str; 4] = [
    "fig3_path",
    "fig4_phase",
    "fig5_torque_phase",
    "fig6_shoulder_torque",
];

#[test]
fn two_runs_in_each_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run(d, "pd", "4", "pd.csv");
    run(d, "tacit", "4", "tacit.csv");
    let o = reach_in(&["plot", "pd.csv", "--out", "one"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = reach_in(
        &[
            "plot",
            "pd.csv",
            "--compare",
            "tacit.csv",
            "--colormap",
            "cool",
            "--out",
            "two",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for f in FIGURES {
        for ext in ["png", "svg"] {
            let one = std::fs::read(d.join(format!("one/pd_{f}.{ext}"))).unwrap();
            let two = std::fs::read(d.join(format!("two/pd_vs_tacit_{f}.{ext}"))).unwrap();
            assert_ne!(one, two, "{f}.{ext}: the second run changed nothing");
        }
        let svg = std::fs::read_to_string(d.join(format!("two/pd_vs_tacit_{f}.svg"))).unwrap();
        // Each run named: in its panels' captions, or fig. 6's legend.
        let texts = texts(&svg);
        for name in ["pd", "tacit"] {
            assert!(
                texts.iter().any(|t| t.starts_with(name)),
                "{f}.svg does not name {name}: {texts:?}"
            );
        }
    }
    let fig6 = std::fs::read_to_string(d.join("two/pd_vs_tacit_fig6_shoulder_torque.svg")).unwrap();
    for label in ["pd", "tacit"] {
        assert!(
            texts(&fig6).iter().any(|t| t == label),
            "fig. 6's legend lacks {label}"
        );
    }
    // Only the compared figures were written there.
    assert_eq!(std::fs::read_dir(d.join("two")).unwrap().count(), 8);
}

#[test]
fn a_second_run_the_figures_cannot_draw_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run(d, "pd", "3", "pd.csv");
    // Another arm: two joints.
    let header = tacit_reach::io::series::csv_header(2);
    let row = |t: f64| format!("{t:?}{}\n", ",0".repeat(4 + 3 * 2));
    std::fs::write(
        d.join("two_joints.csv"),
        format!("{header}\n{}{}", row(0.0), row(0.001)),
    )
    .unwrap();
    // Another time step: every other row.
    let text = std::fs::read_to_string(d.join("pd.csv")).unwrap();
    let mut lines = text.lines();
    let mut coarse = format!("{}\n", lines.next().unwrap());
    for l in lines.step_by(2) {
        coarse += l;
        coarse.push('\n');
    }
    std::fs::write(d.join("coarse.csv"), coarse).unwrap();
    let cases = [
        ("two_joints.csv", "3 joints"),
        ("coarse.csv", "one time step"),
    ];
    for (other, want) in cases {
        let o = reach_in(&["plot", "pd.csv", "--compare", other, "--out", "bad"], d);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{other}: {err}");
        assert!(err.contains(want), "{other}: {err}");
        assert!(
            !d.join("bad").exists() || std::fs::read_dir(d.join("bad")).unwrap().count() == 0,
            "{other}: figures left behind"
        );
    }
}
