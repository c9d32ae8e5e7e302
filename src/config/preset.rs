//! The built-in configurations a run starts from: `paper` (the readings of
//! docs/model.md with section 4's preliminary gains, [`super::Config::paper`])
//! and `paper-calibrated` (the same with the gains `reach calibrate` found,
//! `presets/paper-calibrated.toml`).

use super::overrides::merge;
use super::{Config, ConfigError};

/// The names of the built-in presets, for `--preset`.
pub const PRESETS: [&str; 2] = ["paper", "paper-calibrated"];

/// The calibrated preset's keys, merged over the paper preset.
const PAPER_CALIBRATED_TOML: &str = include_str!("../../presets/paper-calibrated.toml");

/// A preset as a TOML tree holding every key.
///
/// # Errors
///
/// [`ConfigError::UnknownPreset`] for a name not in [`PRESETS`].
///
/// # Panics
///
/// If a built-in preset is not valid TOML (a test checks that none is).
pub fn preset_tree(name: &str) -> Result<toml::Value, ConfigError> {
    let mut tree = toml::Value::try_from(Config::paper()).expect("a Config always serialises");
    match name {
        "paper" => {}
        "paper-calibrated" => {
            let user: toml::Value = toml::from_str(PAPER_CALIBRATED_TOML)
                .expect("the built-in preset presets/paper-calibrated.toml is valid TOML");
            merge(&mut tree, user);
        }
        other => {
            return Err(ConfigError::UnknownPreset {
                name: other.to_string(),
            })
        }
    }
    Ok(tree)
}
