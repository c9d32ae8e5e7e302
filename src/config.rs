//! The experiment's configuration: every parameter, as TOML. The paper preset
//! is the default; a file replaces any part of it, `--set key=value` overrides
//! single keys, and unknown keys are rejected.

use std::path::Path;

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

use crate::control::{Gains, IntegralMode, TacitController};
use crate::driver::Timing;
use crate::engine::ode_arm::{OdeSettings, Stepper};
use crate::engine::{EngineKind, Integrator};
use crate::model::{check_range, Arm, ArmConfig, ModelError};
use crate::target::VerticalSine;

/// The world the arm lives in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// Gravity in the sagittal x-y plane (m/s^2).
    pub gravity: [f64; 2],
    /// ODE's error reduction parameter (MatODE: 0.2).
    pub erp: f64,
    /// ODE's constraint force mixing (MatODE: 0).
    pub cfm: f64,
    /// ODE's step function: "step" (dWorldStep, MatODE's) or "quick".
    pub stepper: Stepper,
    /// Iterations of the quick stepper.
    pub quick_iterations: u16,
}

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Eq. (1) without the integral term.
    Pd,
    /// Eq. (1) with the integral term (tacit learning).
    Tacit,
}

impl ControllerKind {
    /// The name used in file names and tables.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Pd => "pd",
            ControllerKind::Tacit => "tacit",
        }
    }
}

/// Gains of eq. (1). The paper gives none; these are SPEC.md section 4's
/// preliminary set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// The controller of `reach run`.
    pub kind: ControllerKind,
    /// Attractive-field stiffness k (N/m).
    pub k: f64,
    /// Per-joint stiffness toward the neutral posture (N m/rad).
    pub a: Vec<f64>,
    /// Per-joint damping (N m s/rad).
    pub b: Vec<f64>,
    /// Per-joint integral gains (1/s); unused by PD.
    pub c: Vec<f64>,
    /// Neutral posture for the A term (degrees); empty means the initial posture.
    pub neutral_deg: Vec<f64>,
    /// What the integral accumulates: "feedback" (default) or "output".
    pub integral: IntegralMode,
}

/// The time grid and engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Simulated time (s).
    pub duration: f64,
    /// Control period (s).
    pub control_period: f64,
    /// Physics sub-steps per control period, torque held over them.
    pub substeps: u32,
    /// The engine: "ode" or "rigid".
    pub engine: EngineKind,
    /// The rigid engine's integrator: "sie" (semi-implicit Euler, the
    /// default, which matches ODE's dWorldStep) or "rk4" (classic
    /// Runge-Kutta). ODE ignores it.
    #[serde(default)]
    pub integrator: Integrator,
}

/// The measurement windows and Table I's times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsConfig {
    /// Times (s) at which Table I reports the energy of the window ending there.
    pub table_times: Vec<f64>,
}

/// Every parameter of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub arm: ArmConfig,
    pub world: WorldConfig,
    pub target: VerticalSine,
    pub controller: ControllerConfig,
    pub sim: SimConfig,
    pub metrics: MetricsConfig,
}

impl Default for Config {
    fn default() -> Self {
        Config::paper()
    }
}

/// Table I of the paper: times (s), PD and tacit energy per cycle (J).
pub const PAPER_TABLE1: [(f64, f64, f64); 7] = [
    (2.0, 30.1, 31.3),
    (10.0, 20.3, 20.0),
    (20.0, 20.0, 18.8),
    (30.0, 20.0, 19.5),
    (40.0, 20.0, 18.4),
    (50.0, 20.0, 18.3),
    (60.0, 20.0, 18.2),
];

impl Config {
    /// The paper's experiment with our readings of what it leaves open
    /// (SPEC.md sections 1, 2 and 4).
    pub fn paper() -> Config {
        Config {
            arm: ArmConfig::paper(),
            world: WorldConfig {
                gravity: [0.0, -9.81],
                erp: 0.2,
                cfm: 0.0,
                stepper: Stepper::Step,
                quick_iterations: 20,
            },
            target: VerticalSine::paper(),
            controller: ControllerConfig {
                kind: ControllerKind::Tacit,
                k: 100.0,
                a: vec![0.5; 3],
                b: vec![1.0; 3],
                c: vec![1.0; 3],
                neutral_deg: Vec::new(),
                integral: IntegralMode::Feedback,
            },
            sim: SimConfig {
                duration: 60.0,
                control_period: 0.001,
                substeps: 1,
                engine: EngineKind::Ode,
                integrator: Integrator::Sie,
            },
            metrics: MetricsConfig {
                table_times: PAPER_TABLE1.iter().map(|r| r.0).collect(),
            },
        }
    }

    /// A built-in preset by name (one of [`PRESETS`]): `paper`, the readings
    /// of SPEC.md with section 4's preliminary gains, or `paper-calibrated`,
    /// the gains found by `reach calibrate` (presets/paper-calibrated.toml).
    pub fn preset(name: &str) -> anyhow::Result<Config> {
        Config::from_tree(preset_tree(name)?)
    }

    /// Loads a configuration: the paper preset, then `file` (if any) replacing
    /// the keys it gives, then each `key=value` override. Unknown keys and
    /// values of the wrong type are errors; the result is validated.
    pub fn load(file: Option<&Path>, overrides: &[String]) -> anyhow::Result<Config> {
        Config::load_preset("paper", file, overrides)
    }

    /// [`Config::load`] starting from the named preset instead of `paper`.
    pub fn load_preset(
        preset: &str,
        file: Option<&Path>,
        overrides: &[String],
    ) -> anyhow::Result<Config> {
        let mut tree = preset_tree(preset)?;
        if let Some(path) = file {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read configuration file {}", path.display()))?;
            let user: toml::Value = toml::from_str(&text)
                .with_context(|| format!("malformed TOML in {}", path.display()))?;
            merge(&mut tree, user);
        }
        for o in overrides {
            apply_override(&mut tree, o)?;
        }
        Config::from_tree(tree)
    }

    /// A configuration from a TOML tree holding every key (such as a preset's
    /// tree after [`merge`] and [`set_key`]), validated.
    pub fn from_tree(tree: toml::Value) -> anyhow::Result<Config> {
        let config: Config = tree.try_into().map_err(|e: toml::de::Error| {
            anyhow::anyhow!("invalid configuration: {}", e.message())
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Like [`Config::load`] with a file whose text is `text` (TOML): the
    /// paper preset, then the keys `text` gives, then each `key=value`
    /// override, validated. For the fuzz target and for tests that have the
    /// configuration as a string.
    pub fn from_toml_str(text: &str, overrides: &[String]) -> anyhow::Result<Config> {
        let mut tree = toml::Value::try_from(Config::paper()).context("serialising the preset")?;
        let user: toml::Value = toml::from_str(text).context("malformed TOML")?;
        merge(&mut tree, user);
        for o in overrides {
            apply_override(&mut tree, o)?;
        }
        let config: Config = tree.try_into().map_err(|e: toml::de::Error| {
            anyhow::anyhow!("invalid configuration: {}", e.message())
        })?;
        config.validate()?;
        Ok(config)
    }

    /// The configuration as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a Config always serialises")
    }

    /// Checks every value, naming the field and the allowed range.
    pub fn validate(&self) -> Result<(), ModelError> {
        let arm = Arm::new(self.arm.clone())?;
        let n = arm.len();
        for (i, g) in self.world.gravity.iter().enumerate() {
            check_range(&format!("world.gravity[{i}]"), *g, -1e3, 1e3, false)?;
        }
        check_range("world.erp", self.world.erp, 0.0, 1.0, false)?;
        check_range("world.cfm", self.world.cfm, 0.0, 1e6, false)?;
        if self.world.quick_iterations == 0 {
            return Err(ModelError::new(
                "world.quick_iterations",
                0,
                "must be in 1 ..= 65535",
            ));
        }
        self.target.validate()?;
        let c = &self.controller;
        check_range("controller.k", c.k, 0.0, 1e9, false)?;
        for (name, v) in [("a", &c.a), ("b", &c.b), ("c", &c.c)] {
            if v.len() != n {
                return Err(ModelError::new(
                    format!("controller.{name}"),
                    format!("{} values", v.len()),
                    format!("exactly one per joint ({n})"),
                ));
            }
            for (i, x) in v.iter().enumerate() {
                check_range(&format!("controller.{name}[{i}]"), *x, 0.0, 1e9, false)?;
            }
        }
        if !c.neutral_deg.is_empty() && c.neutral_deg.len() != n {
            return Err(ModelError::new(
                "controller.neutral_deg",
                format!("{} values", c.neutral_deg.len()),
                format!("empty (the initial posture) or exactly one per joint ({n})"),
            ));
        }
        for (i, x) in c.neutral_deg.iter().enumerate() {
            check_range(
                &format!("controller.neutral_deg[{i}]"),
                *x,
                -360.0,
                360.0,
                false,
            )?;
        }
        self.timing().validate()?;
        let period = 1.0 / self.target.frequency;
        let window_steps = period / self.sim.control_period;
        // Written so that a NaN or infinite ratio fails too.
        let whole = (window_steps - window_steps.round()).abs() <= 1e-6;
        if !(whole && window_steps.round() >= 1.0 && window_steps <= 1e9) {
            return Err(ModelError::new(
                "sim.control_period",
                self.sim.control_period,
                format!(
                    "must divide the task period 1/target.frequency = {period} s into whole steps"
                ),
            ));
        }
        for (i, t) in self.metrics.table_times.iter().enumerate() {
            check_range(&format!("metrics.table_times[{i}]"), *t, 0.0, 1e7, true)?;
        }
        Ok(())
    }

    /// The checked arm.
    pub fn arm(&self) -> Result<Arm, ModelError> {
        Arm::new(self.arm.clone())
    }

    /// The time grid.
    pub fn timing(&self) -> Timing {
        Timing {
            duration: self.sim.duration,
            control_period: self.sim.control_period,
            substeps: self.sim.substeps,
        }
    }

    /// Control steps per task cycle (the metrics window).
    pub fn window_steps(&self) -> usize {
        (1.0 / self.target.frequency / self.sim.control_period).round() as usize
    }

    /// ODE world settings.
    pub fn ode_settings(&self) -> OdeSettings {
        OdeSettings {
            gravity: self.world.gravity,
            erp: self.world.erp,
            cfm: self.world.cfm,
            stepper: self.world.stepper,
            quick_iterations: self.world.quick_iterations,
        }
    }

    /// The gains with the neutral posture resolved (rad).
    pub fn gains(&self) -> Gains {
        let c = &self.controller;
        let neutral = if c.neutral_deg.is_empty() {
            self.arm
                .initial_angles_deg
                .iter()
                .map(|d| d.to_radians())
                .collect()
        } else {
            c.neutral_deg.iter().map(|d| d.to_radians()).collect()
        };
        Gains {
            k: c.k,
            a: c.a.clone(),
            b: c.b.clone(),
            c: c.c.clone(),
            neutral,
        }
    }

    /// A fresh controller of the given kind.
    pub fn controller(&self, kind: ControllerKind) -> TacitController {
        match kind {
            ControllerKind::Pd => TacitController::pd(self.gains()),
            ControllerKind::Tacit => TacitController::tacit(self.gains(), self.controller.integral),
        }
    }
}

/// The names of the built-in presets, for `--preset`.
pub const PRESETS: [&str; 2] = ["paper", "paper-calibrated"];

/// The calibrated preset's keys, merged over the paper preset.
const PAPER_CALIBRATED_TOML: &str = include_str!("../presets/paper-calibrated.toml");

/// A preset as a TOML tree holding every key.
pub fn preset_tree(name: &str) -> anyhow::Result<toml::Value> {
    let mut tree = toml::Value::try_from(Config::paper()).context("serialising the preset")?;
    match name {
        "paper" => {}
        "paper-calibrated" => {
            let user: toml::Value = toml::from_str(PAPER_CALIBRATED_TOML)
                .context("malformed built-in preset presets/paper-calibrated.toml")?;
            merge(&mut tree, user);
        }
        other => bail!(
            "unknown preset {other:?}: expected one of {}",
            PRESETS.join(", ")
        ),
    }
    Ok(tree)
}

/// Replaces, key by key, the parts of `base` that `user` gives (tables merge,
/// everything else, arrays included, is replaced whole).
pub fn merge(base: &mut toml::Value, user: toml::Value) {
    match (base, user) {
        (toml::Value::Table(b), toml::Value::Table(u)) => {
            for (k, v) in u {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Applies one `dotted.key=value` override; the value is TOML (`0.5`,
/// `[1, 2, 3]`, `"quick"`), or a bare word taken as a string.
pub fn apply_override(tree: &mut toml::Value, text: &str) -> anyhow::Result<()> {
    let Some((key, value)) = text.split_once('=') else {
        bail!("--set {text:?}: expected KEY=VALUE, such as controller.k=150");
    };
    let key = key.trim();
    if key.is_empty() {
        bail!("--set {text:?}: the key is empty");
    }
    let value = value.trim();
    let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").expect("the key v was just parsed"),
        Err(_)
            if value
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
        {
            toml::Value::String(value.to_string())
        }
        Err(e) => bail!("--set {key}: cannot parse value {value:?}: {}", e.message()),
    };
    set_key(tree, key, parsed).map_err(|e| anyhow::anyhow!("--set {e}"))
}

/// The slot of a `dotted.key` (with `name[i]` for array elements) in `tree`;
/// an error names the key and what is wrong with it.
pub fn key_slot<'a>(tree: &'a mut toml::Value, key: &str) -> anyhow::Result<&'a mut toml::Value> {
    let mut slot = tree;
    let parts: Vec<&str> = key.split('.').collect();
    for (depth, part) in parts.iter().enumerate() {
        let (name, index) =
            split_index(part).with_context(|| format!("{key}: malformed key part {part:?}"))?;
        let table = slot
            .as_table_mut()
            .with_context(|| format!("{key}: {} is not a table", parts[..depth].join(".")))?;
        slot = table
            .get_mut(name)
            .with_context(|| format!("{key}: unknown key {name:?}"))?;
        if let Some(i) = index {
            let arr = slot
                .as_array_mut()
                .with_context(|| format!("{key}: {name} is not an array"))?;
            let len = arr.len();
            slot = arr
                .get_mut(i)
                .with_context(|| format!("{key}: index {i} out of range (0 ..< {len})"))?;
        }
    }
    Ok(slot)
}

/// Sets the existing `dotted.key` of `tree` to `value`, which must be of the
/// same TOML type (an integer may stand for a float).
pub fn set_key(tree: &mut toml::Value, key: &str, value: toml::Value) -> anyhow::Result<()> {
    let slot = key_slot(tree, key)?;
    if !same_kind(slot, &value) {
        bail!(
            "{key}: value {value} is a {}, but {key} takes a {}",
            value.type_str(),
            slot.type_str()
        );
    }
    *slot = coerce(slot, value);
    Ok(())
}

/// `name` or `name[i]`.
fn split_index(part: &str) -> Option<(&str, Option<usize>)> {
    match part.split_once('[') {
        None => Some((part, None)),
        Some((name, rest)) => {
            let i = rest.strip_suffix(']')?.parse().ok()?;
            Some((name, Some(i)))
        }
    }
}

/// Whether an override's value may replace the existing one (integers may
/// stand for floats).
fn same_kind(old: &toml::Value, new: &toml::Value) -> bool {
    use toml::Value::*;
    matches!(
        (old, new),
        (Float(_), Float(_) | Integer(_))
            | (Integer(_), Integer(_))
            | (String(_), String(_))
            | (Boolean(_), Boolean(_))
            | (Array(_), Array(_))
            | (Table(_), Table(_))
    )
}

fn coerce(old: &toml::Value, new: toml::Value) -> toml::Value {
    match (old, new) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (_, v) => v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_valid_and_round_trips() {
        let c = Config::paper();
        c.validate().unwrap();
        let back: Config = toml::from_str(&c.to_toml()).unwrap();
        assert_eq!(back, c);
        assert_eq!(c.window_steps(), 2000);
        assert_eq!(c.timing().steps(), 60000);
    }

    #[test]
    fn presets_load_and_differ() {
        let paper = Config::preset("paper").unwrap();
        assert_eq!(paper, Config::paper());
        let cal = Config::preset("paper-calibrated").unwrap();
        assert_ne!(cal.controller, paper.controller);
        assert_eq!(cal.arm, paper.arm);
        let c = Config::load_preset("paper-calibrated", None, &["sim.duration=4".into()]).unwrap();
        assert_eq!(c.controller, cal.controller);
        let e = Config::preset("nope").unwrap_err();
        assert!(e.to_string().contains("paper-calibrated"), "{e}");
    }

    #[test]
    fn overrides_apply_and_check_types() {
        let c = Config::load(None, &["controller.k=150".into(), "sim.duration=4".into()]).unwrap();
        assert_eq!(c.controller.k, 150.0);
        assert_eq!(c.sim.duration, 4.0);
        let c = Config::load(
            None,
            &["controller.a[1]=2.5".into(), "world.stepper=quick".into()],
        )
        .unwrap();
        assert_eq!(c.controller.a, vec![0.5, 2.5, 0.5]);
        assert_eq!(c.world.stepper, Stepper::Quick);

        let e = Config::load(None, &["controller.kk=1".into()]).unwrap_err();
        assert!(e.to_string().contains("unknown key"), "{e}");
        let e = Config::load(None, &["controller.k".into()]).unwrap_err();
        assert!(e.to_string().contains("KEY=VALUE"), "{e}");
        let e = Config::load(None, &["controller.k=fast".into()]).unwrap_err();
        assert!(e.to_string().contains("takes a float"), "{e}");
        let e = Config::load(None, &["controller.k=-1".into()]).unwrap_err();
        assert!(e.to_string().contains("controller.k"), "{e}");
    }

    #[test]
    fn file_merges_and_rejects_unknown_keys() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(&p, "[controller]\nk = 80.0\n").unwrap();
        let c = Config::load(Some(&p), &[]).unwrap();
        assert_eq!(c.controller.k, 80.0);
        assert_eq!(c.controller.b, vec![1.0; 3]);

        std::fs::write(&p, "[controller]\nkay = 80.0\n").unwrap();
        let e = Config::load(Some(&p), &[]).unwrap_err();
        assert!(e.to_string().contains("kay"), "{e}");

        std::fs::write(&p, "[controller\nk = 80.0\n").unwrap();
        let e = Config::load(Some(&p), &[]).unwrap_err();
        assert!(format!("{e:#}").contains("malformed TOML"), "{e:#}");
    }

    #[test]
    fn from_toml_str_matches_load() {
        let text = "[controller]\nk = 80.0\n";
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(&p, text).unwrap();
        let set = ["sim.duration=4".to_string()];
        assert_eq!(
            Config::from_toml_str(text, &set).unwrap(),
            Config::load(Some(&p), &set).unwrap()
        );
        assert_eq!(Config::from_toml_str("", &[]).unwrap(), Config::paper());
        let e = Config::from_toml_str("[controller\n", &[]).unwrap_err();
        assert!(format!("{e:#}").contains("malformed TOML"), "{e:#}");
    }

    #[test]
    fn per_joint_lengths_are_checked() {
        let e = Config::load(None, &["controller.b=[1.0, 1.0]".into()]).unwrap_err();
        assert!(e.to_string().contains("controller.b"), "{e}");
        let e = Config::load(None, &["sim.control_period=0".into()]).unwrap_err();
        assert!(e.to_string().contains("sim.control_period"), "{e}");
        let e = Config::load(None, &["sim.control_period=100".into()]).unwrap_err();
        assert!(e.to_string().contains("sim.control_period"), "{e}");
    }
}
