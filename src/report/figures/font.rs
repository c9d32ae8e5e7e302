//! The TrueType font of the figures' text, read at run time: Debian's
//! fonts-dejavu-core provides the default one, so no system font library is
//! linked.

use std::path::PathBuf;
use std::sync::OnceLock;

use plotters::style::FontStyle;

use super::error::FigureError;

/// Where a sans-serif TrueType font is looked for, in order (after the file
/// named by the `REACH_FONT` environment variable).
pub const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
];

/// The family name the figures ask plotters for.
pub(super) const FONT: &str = "sans-serif";

/// Loads the font for figure text once per process: the file named by
/// `$REACH_FONT` is tried first, then each of [`FONT_PATHS`]; the first that
/// reads and parses is used. An error says what to install.
///
/// # Errors
///
/// [`FigureError::Font`] naming the files tried and what to install.
pub fn init_font() -> Result<(), FigureError> {
    static FONT_STATE: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let state = FONT_STATE.get_or_init(|| {
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(p) = std::env::var_os("REACH_FONT") {
            candidates.push(PathBuf::from(p));
        }
        candidates.extend(FONT_PATHS.iter().map(PathBuf::from));
        for p in &candidates {
            if let Ok(bytes) = std::fs::read(p) {
                // The font table wants 'static bytes: one font per process.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok() {
                    return Ok(p.clone());
                }
            }
        }
        Err(format!(
            "no usable TrueType font for figure text: tried {} (install Debian's fonts-dejavu-core, \
             or set REACH_FONT to a .ttf file)",
            candidates
                .iter()
                .map(|p| crate::sim::param::shown(&p).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    });
    state
        .as_ref()
        .map(|_| ())
        .map_err(|e| FigureError::Font(e.clone()))
}
