//! The time colour maps of the paper's figures: "cool" for PD, "jet" for
//! tacit learning.

use plotters::style::RGBColor;

/// A colour map from [0, 1] (start to end of the run) to a colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colormap {
    /// Matlab's "cool": cyan to magenta (the paper's PD).
    Cool,
    /// Matlab's "jet": dark blue, cyan, yellow, red (the paper's tacit).
    Jet,
}

impl Colormap {
    /// The colour at `u` in [0, 1] (clamped).
    pub fn at(self, u: f64) -> RGBColor {
        let u = if u.is_finite() {
            u.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let byte = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        match self {
            Colormap::Cool => RGBColor(byte(u), byte(1.0 - u), 255),
            Colormap::Jet => {
                let f = |c: f64| 1.5 - (4.0 * u - c).abs();
                RGBColor(byte(f(3.0)), byte(f(2.0)), byte(f(1.0)))
            }
        }
    }

    /// One colour standing for the whole map (legends, solid lines).
    pub fn solid(self) -> RGBColor {
        match self {
            Colormap::Cool => self.at(0.8),
            Colormap::Jet => self.at(0.9),
        }
    }

    /// Its name, as in Matlab.
    pub fn name(self) -> &'static str {
        match self {
            Colormap::Cool => "cool",
            Colormap::Jet => "jet",
        }
    }
}
