//! The paper's figures redrawn from our time series, each as PNG and SVG:
//! fig. 3 (endpoint path, `path.rs`), fig. 4 (joint phase portraits,
//! `phase.rs`), fig. 5 (torque phase portraits, `torque_phase.rs`), fig. 6
//! (shoulder torque, `shoulder_torque.rs`) and the energy per cycle with
//! Table I's points (`energy.rs`), listed once in `registry.rs` and written
//! by `write.rs`, all drawn with the shared helpers of `panel.rs` on the
//! common ground of `figure.rs` (a figure on any backend, saved as PNG and
//! SVG). As in the paper, time is shown by colour: the "cool" map for
//! PD, "jet" for tacit learning ([`colormap`]), with a colour bar for time.
//!
//! Text is drawn with a TrueType font read at run time ([`font`]). Every
//! file is written atomically ([`crate::io::write_atomic`]).

pub mod animation;
pub mod colormap;
mod compatibility;
mod energy;
mod error;
mod figure;
pub mod font;
mod front;
mod gif_palette;
mod legend;
mod lines;
mod panel;
mod path;
mod phase;
mod registry;
mod shoulder_torque;
#[cfg(test)]
mod tests;
mod torque_phase;
mod tradeoff;
mod write;

pub use colormap::Colormap;
pub use compatibility::CompatibilityPoint;
pub use energy::EnergyCurve;
pub use error::FigureError;
pub use figure::PlotRun;
pub use font::{init_font, FONT_PATHS};
pub use front::FrontPath;
pub use lines::{Line, LinePanel, LinesFigure};
pub use registry::{replication_figures, FigureSpec, ENERGY_FIGURE, RUN_FIGURES};
pub use tradeoff::TradeoffFigurePoint;
pub use write::{
    write_compatibility_figure, write_energy_figure, write_front_figure, write_lines_figure,
    write_run_figures, write_tradeoff_figure,
};
