//! The built-in configurations a run starts from: `paper` (the readings of
//! docs/model.md with section 4's preliminary gains, [`super::Config::paper`]),
//! `paper-calibrated` (the point first in the fidelity study's declared
//! order among those assessed on ODE, `presets/paper-calibrated.toml`,
//! docs/fidelity.md), `table1-level`
//! (the first pass's choice, the credible point of its rules closest to
//! Table I's level, `presets/table1-level.toml`), `table1-level-m07` (the
//! same rule's point under the second mass reading, masses x 0.7,
//! `presets/table1-level-m07.toml`), `paper-calibrated-m07` (the point
//! first in the declared order under the second mass reading,
//! `presets/paper-calibrated-m07.toml`) and `table1-fit` (the gains
//! `reach calibrate` fitted to Table I alone, an implausible arm kept for
//! comparison, `presets/table1-fit.toml`).

use super::overrides::merge;
use super::{Config, ConfigError};

/// The names of the built-in presets, for `--preset`.
pub const PRESETS: [&str; 6] = [
    "paper",
    "paper-calibrated",
    "table1-level",
    "table1-level-m07",
    "paper-calibrated-m07",
    "table1-fit",
];

/// The calibrated preset's keys, merged over the paper preset.
const PAPER_CALIBRATED_TOML: &str = include_str!("../../presets/paper-calibrated.toml");

/// The first pass's choice's keys, merged over the paper preset.
const TABLE1_LEVEL_TOML: &str = include_str!("../../presets/table1-level.toml");

/// The second mass reading's Table I point's keys, merged over the paper
/// preset.
const TABLE1_LEVEL_M07_TOML: &str = include_str!("../../presets/table1-level-m07.toml");

/// The second mass reading's point first in the declared order: its keys,
/// merged over the paper preset.
const PAPER_CALIBRATED_M07_TOML: &str = include_str!("../../presets/paper-calibrated-m07.toml");

/// The Table I fit's keys, merged over the paper preset.
const TABLE1_FIT_TOML: &str = include_str!("../../presets/table1-fit.toml");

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
    // The keys a printed configuration leaves out while they hold their
    // defaults must still be in the tree, for `--set` and files to name them.
    let defaults: toml::Value = toml::from_str(&format!(
        "[sim]\nsampling = \"control\"\n[metrics]\nenergy = \"{}\"\n[plausibility]\n{}\n\
         [load]\n{}\n[lesion]\n{}",
        crate::sim::metrics::EnergyReading::default().name(),
        toml::to_string(&super::PlausibilityConfig::default())
            .expect("the plausibility defaults serialise"),
        toml::to_string(&super::LoadConfig::default()).expect("the load defaults serialise"),
        toml::to_string(&super::LesionConfig::default()).expect("the lesion defaults serialise"),
    ))
    .expect("the defaults are valid TOML");
    merge(&mut tree, defaults);
    let text = match name {
        "paper" => return Ok(tree),
        "paper-calibrated" => PAPER_CALIBRATED_TOML,
        "table1-level" => TABLE1_LEVEL_TOML,
        "table1-level-m07" => TABLE1_LEVEL_M07_TOML,
        "paper-calibrated-m07" => PAPER_CALIBRATED_M07_TOML,
        "table1-fit" => TABLE1_FIT_TOML,
        other => {
            return Err(ConfigError::UnknownPreset {
                name: other.to_string(),
            })
        }
    };
    let user: toml::Value = toml::from_str(text)
        .unwrap_or_else(|e| panic!("the built-in preset {name} is not valid TOML: {e}"));
    merge(&mut tree, user);
    Ok(tree)
}
