//! The figures drawn from synthetic runs: sizes, formats, colour maps.

use plotters::style::RGBColor;

use super::energy::EnergyFigure;
use super::figure::Figure;
use super::panel::padded_range;
use super::path::PathFigure;
use super::phase::PhaseFigure;
use super::torque_phase::TorquePhaseFigure;
use super::*;
use crate::sim::series::Series;

/// A 3-joint series of `seconds` at `dt`: sines at 0.5 Hz.
pub(crate) fn synthetic(seconds: f64, dt: f64, phase: f64) -> Series {
    let n = (seconds / dt).round() as usize;
    let w = std::f64::consts::PI;
    let col = |f: &dyn Fn(f64) -> f64| (0..n).map(|k| f(k as f64 * dt)).collect::<Vec<_>>();
    Series {
        t: col(&|t| t),
        x: col(&|t| 0.3 + 0.02 * (w * t + phase).cos()),
        y: col(&|t| -0.3 - 0.18 * (w * t).sin()),
        target_x: col(&|_| 0.3),
        target_y: col(&|t| -0.3 - 0.2 * (w * t).sin()),
        theta: (0..3)
            .map(|i| col(&|t| 0.2 * (i + 1) as f64 * (w * t + phase).sin()))
            .collect(),
        omega: (0..3)
            .map(|i| col(&|t| 0.2 * w * (i + 1) as f64 * (w * t + phase).cos()))
            .collect(),
        tau: (0..3)
            .map(|i| {
                col(&|t| {
                    0.5 / (i + 1) as f64 * (w * t).sin() + 0.1 * (2.0 * w * t).cos() * (-t).exp()
                })
            })
            .collect(),
    }
}

/// (width, height) from a PNG's IHDR chunk, after checking the magic.
pub(crate) fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "PNG too short");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "IHDR first");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// (width, height) attributes of an SVG's root element.
pub(crate) fn svg_size(text: &str) -> (u32, u32) {
    let start = text.find("<svg").expect("an <svg element");
    let tag = &text[start..start + text[start..].find('>').expect("tag end")];
    let attr = |name: &str| -> u32 {
        let pat = format!(" {name}=\"");
        let i = tag.find(&pat).unwrap_or_else(|| panic!("{name} in {tag}")) + pat.len();
        let j = tag[i..].find('"').unwrap() + i;
        tag[i..j].trim_end_matches("px").parse().unwrap()
    };
    assert!(text.trim_end().ends_with("</svg>"), "SVG closed");
    (attr("width"), attr("height"))
}

#[test]
fn colormaps_span_their_ends() {
    assert_eq!(Colormap::Cool.at(0.0), RGBColor(0, 255, 255));
    assert_eq!(Colormap::Cool.at(1.0), RGBColor(255, 0, 255));
    assert_eq!(Colormap::Jet.at(0.0), RGBColor(0, 0, 128));
    assert_eq!(Colormap::Jet.at(0.5), RGBColor(128, 255, 128));
    assert_eq!(Colormap::Jet.at(1.0), RGBColor(128, 0, 0));
    assert_eq!(Colormap::Jet.at(f64::NAN), Colormap::Jet.at(0.0));
}

#[test]
fn padded_ranges() {
    assert_eq!(padded_range([0.0, 10.0].into_iter()), (-0.5, 10.5));
    let (lo, hi) = padded_range([2.0, 2.0].into_iter());
    assert!(lo < 2.0 && hi > 2.0);
    assert_eq!(padded_range(std::iter::empty()), (-1.0, 1.0));
}

#[test]
fn figures_are_valid_png_and_svg_of_the_expected_size() {
    let dir = tempfile::tempdir().unwrap();
    let pd = synthetic(6.0, 0.004, 0.3);
    let tacit = synthetic(6.0, 0.004, 0.0);
    let runs = PlotRun::pd_and_tacit(&pd, &tacit);
    let files = write_run_figures(&runs, 2.0, dir.path(), "").unwrap();
    let curves = [EnergyCurve {
        label: "PD",
        cmap: Colormap::Cool,
        points: vec![(2.0, 11.0), (4.0, 10.0), (6.0, 10.0)],
        paper: vec![(2.0, 30.1), (10.0, 20.3)],
    }];
    let energy = write_energy_figure(&curves, dir.path()).unwrap();
    assert_eq!(files.len(), 8);
    let expected = [
        (
            PathFigure {
                runs: &runs,
                period_s: 2.0,
            }
            .size(),
            "fig3_path",
        ),
        (
            PhaseFigure {
                runs: &runs,
                range_from_s: 2.0,
            }
            .size(),
            "fig4_phase",
        ),
        (
            TorquePhaseFigure {
                runs: &runs,
                range_from_s: 2.0,
                window_steps: 500,
            }
            .size(),
            "fig5_torque_phase",
        ),
        ((1200, 820), "fig6_shoulder_torque"),
        (EnergyFigure { curves: &curves }.size(), "fig_energy"),
    ];
    for (size, name) in expected {
        let png = std::fs::read(dir.path().join(format!("{name}.png"))).unwrap();
        assert_eq!(png_size(&png), size, "{name}.png");
        let svg = std::fs::read_to_string(dir.path().join(format!("{name}.svg"))).unwrap();
        assert_eq!(svg_size(&svg), size, "{name}.svg");
        assert!(svg.len() < 2_000_000, "{name}.svg is {} bytes", svg.len());
        // Text made it into the picture.
        assert!(svg.contains("<text"), "{name}.svg has text");
    }
    assert!(files.iter().chain(&energy).all(|p| p.exists()));
    // Nothing but the figures is left behind (no temporary files).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 10);
}

#[test]
fn single_run_with_prefix_and_wrong_joint_count() {
    let dir = tempfile::tempdir().unwrap();
    let s = synthetic(3.0, 0.01, 0.0);
    let runs = [PlotRun {
        label: "run",
        series: &s,
        cmap: Colormap::Jet,
    }];
    let files = write_run_figures(&runs, 2.0, dir.path(), "run_").unwrap();
    assert!(files.iter().all(|p| p
        .file_name()
        .unwrap()
        .to_string_lossy()
        .starts_with("run_fig")));
    let mut two = s.clone();
    two.theta.pop();
    two.omega.pop();
    two.tau.pop();
    let err = write_run_figures(
        &[PlotRun {
            label: "two",
            series: &two,
            cmap: Colormap::Jet,
        }],
        2.0,
        dir.path(),
        "",
    )
    .unwrap_err();
    assert!(err.to_string().contains("3 joints"), "{err}");
}
