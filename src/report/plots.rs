//! `reach plot`'s figures: figs. 3-6 of one run, or of two side by side.

use std::path::{Path, PathBuf};

use super::figures::{self, Colormap, FigureError, PlotRun};
use crate::sim::series::Series;

/// The name a run's figures take after its CSV: the file stem.
pub fn run_stem(csv: &Path) -> String {
    csv.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".to_string())
}

/// Draws figs. 3-6 of `series`, labelled `stem`, into `dir` as
/// `{stem}_fig3_path.png` and so on. Returns the files written.
///
/// # Errors
///
/// A [`FigureError`] (see [`figures::write_run_figures`]).
pub fn plot_series(
    series: &Series,
    stem: &str,
    dir: &Path,
    period_s: f64,
    cmap: Colormap,
) -> Result<Vec<PathBuf>, FigureError> {
    let runs = [PlotRun {
        label: stem,
        series,
        cmap,
    }];
    figures::write_run_figures(&runs, period_s, dir, &format!("{stem}_")).map_err(|e| {
        FigureError::Of {
            stem: stem.to_string(),
            source: Box::new(e),
        }
    })
}

/// Draws figs. 3-6 of two runs in each figure (side by side on shared
/// axes, as the replication's PD and tacit; fig. 6 both on one axis, its
/// legend naming each) into `dir` as `{stem}_vs_{other}_fig3_path.png` and
/// so on, the first in `cmap`, the second in the other map. Returns the
/// files written.
///
/// # Errors
///
/// A [`FigureError`] (see [`figures::write_run_figures`]): either run
/// of another joint count than the paper's 3, or of fewer than 2 rows.
pub fn plot_compared(
    (series, stem): (&Series, &str),
    (other, other_stem): (&Series, &str),
    dir: &Path,
    period_s: f64,
    cmap: Colormap,
) -> Result<Vec<PathBuf>, FigureError> {
    let other_cmap = match cmap {
        Colormap::Cool => Colormap::Jet,
        Colormap::Jet => Colormap::Cool,
    };
    let runs = [
        PlotRun {
            label: stem,
            series,
            cmap,
        },
        PlotRun {
            label: other_stem,
            series: other,
            cmap: other_cmap,
        },
    ];
    let prefix = compared_prefix(stem, other_stem);
    figures::write_run_figures(&runs, period_s, dir, &prefix).map_err(|e| FigureError::Of {
        stem: format!("{stem} and {other_stem}"),
        source: Box::new(e),
    })
}

/// The prefix of the figures of `stem` compared with `other_stem`.
pub fn compared_prefix(stem: &str, other_stem: &str) -> String {
    format!("{stem}_vs_{other_stem}_")
}
