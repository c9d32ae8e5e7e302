//! The experiment's configuration: every parameter, as TOML. The paper preset
//! is the default; a file replaces any part of it, `--set key=value` overrides
//! single keys ([`overrides`]), and unknown keys are rejected. Built-in
//! starting points are the [`preset`]s. [`Config::validate`] checks every
//! value before anything runs, naming the key and its allowed range; every
//! loader returns a [`ValidConfig`], the type that says so, and what runs a
//! configuration takes that type, so that the check runs once.

pub mod annotate;
mod error;
mod input;
pub mod intervention;
pub mod laws;
pub mod matode;
pub mod mjcf;
pub mod osim;
pub mod overrides;
pub mod plausibility;
pub mod preset;
mod scale;
mod valid;
mod xml;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use error::ConfigError;
pub use input::{open_input, read_capped, FIFO_WAIT_S, MAX_CONFIG_BYTES};
pub use intervention::{LesionConfig, LoadConfig};
pub use overrides::{adapt, apply_override, key_slot, merge, set_key};
pub use plausibility::PlausibilityConfig;
pub use preset::{preset_tree, PRESETS};
pub use scale::HUMAN_SEGMENT_MAX_M;
pub use valid::ValidConfig;

use laws::Law;

use crate::paper;
use crate::sim::control::{Controller, Gains, IntegralMode};
use crate::sim::driver::{Sampling, Timing};
use crate::sim::engine::ode_arm::{self, OdeSettings, Stepper};
use crate::sim::engine::{EngineKind, Integrator};
use crate::sim::metrics::EnergyReading;
use crate::sim::model::{Arm, ArmConfig};
use crate::sim::param::{check_range, clip_message, float, quote, ParameterError};
use crate::sim::target::VerticalSine;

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

/// Gains of eq. (1). The paper gives none; the paper preset has
/// docs/model.md section 4's preliminary set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// The controller of `reach run`: a registered law's name
    /// ([`laws::Law::all`]).
    pub kind: Law,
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
    /// Runge-Kutta), wherever a rigid engine runs (ODE has its own method).
    #[serde(default)]
    pub integrator: Integrator,
    /// Where the metrics and the time series sample the run: "control"
    /// (once per control period, the default) or "physics" (after every
    /// sub-step; the energy integral is then as fine as the physics).
    #[serde(default, skip_serializing_if = "Sampling::is_default")]
    pub sampling: Sampling,
}

/// The measurement windows and Table I's times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsConfig {
    /// Times (s) at which Table I reports the energy of the window ending there.
    pub table_times: Vec<f64>,
    /// How Table I reads a window's energy: "2pi-integral" (E = 2 pi
    /// integral, the default) or "2pi-mean-power" (pi integral). Only Table
    /// I (table1.csv, report.md) follows it; per-cycle records and sweep
    /// summaries always hold E = 2 pi integral.
    #[serde(default, skip_serializing_if = "EnergyReading::is_default")]
    pub energy: EnergyReading,
}

/// Every parameter of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The arm (`[arm]`, `[[arm.segments]]`).
    pub arm: ArmConfig,
    /// Gravity and ODE's solver settings (`[world]`).
    pub world: WorldConfig,
    /// The task (`[target]`).
    pub target: VerticalSine,
    /// The controller and its gains (`[controller]`).
    pub controller: ControllerConfig,
    /// The time grid and the engine (`[sim]`).
    pub sim: SimConfig,
    /// The measurement windows and Table I's times (`[metrics]`).
    pub metrics: MetricsConfig,
    /// What `reach assess` accepts as plausible (`[plausibility]`, optional).
    #[serde(default, skip_serializing_if = "PlausibilityConfig::is_default")]
    pub plausibility: PlausibilityConfig,
    /// A load taken in the hand part-way through (`[load]`, optional).
    #[serde(default, skip_serializing_if = "LoadConfig::is_default")]
    pub load: LoadConfig,
    /// A lesion of the learned integral part-way through (`[lesion]`, optional).
    #[serde(default, skip_serializing_if = "LesionConfig::is_default")]
    pub lesion: LesionConfig,
}

impl Default for Config {
    fn default() -> Self {
        Config::paper()
    }
}

impl Config {
    /// The paper's experiment with our readings of what it leaves open
    /// (docs/model.md sections 1, 2 and 4).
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
                kind: Law::TACIT,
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
                sampling: Sampling::Control,
            },
            metrics: MetricsConfig {
                table_times: paper::table1_times(),
                energy: EnergyReading::TwoPiIntegral,
            },
            plausibility: PlausibilityConfig::default(),
            load: LoadConfig::default(),
            lesion: LesionConfig::default(),
        }
    }

    /// A built-in preset by name (one of [`PRESETS`]): `paper`, the readings
    /// of docs/model.md with section 4's preliminary gains;
    /// `paper-calibrated`, the point first in the fidelity study's declared
    /// order (presets/paper-calibrated.toml, docs/fidelity.md); `table1-level`,
    /// its first pass's choice (presets/table1-level.toml);
    /// `table1-level-m07`, the same rule's point with the masses x 0.7
    /// (presets/table1-level-m07.toml); `paper-calibrated-m07`, the point
    /// first in the study's declared order with the masses x 0.7
    /// (presets/paper-calibrated-m07.toml); or `table1-fit`,
    /// the gains `reach calibrate` fitted to Table I alone
    /// (presets/table1-fit.toml).
    ///
    /// # Errors
    ///
    /// [`ConfigError::UnknownPreset`] for another name.
    pub fn preset(name: &str) -> Result<ValidConfig, ConfigError> {
        Config::from_tree(preset_tree(name)?)
    }

    /// Loads a configuration: the paper preset, then `file` (if any) replacing
    /// the keys it gives, then each `key=value` override. Unknown keys and
    /// values of the wrong type are errors; the result is validated.
    ///
    /// # Errors
    ///
    /// As [`Config::load_preset`].
    pub fn load(file: Option<&Path>, overrides: &[String]) -> Result<ValidConfig, ConfigError> {
        Config::load_preset("paper", file, overrides)
    }

    /// [`Config::load`] starting from the named preset instead of `paper`.
    ///
    /// # Errors
    ///
    /// A [`ConfigError`] for an unknown preset, an unreadable or malformed
    /// file, an override that names no key or has a value of the wrong type,
    /// and any value out of range.
    pub fn load_preset(
        preset: &str,
        file: Option<&Path>,
        overrides: &[String],
    ) -> Result<ValidConfig, ConfigError> {
        Config::load_adjusted(preset, &[], file, overrides, |_| {})
    }

    /// [`Config::load_preset`], with `adjust` applied to the loaded values
    /// before they are validated: how a command line's typed flags (such as
    /// `--duration`) take effect as typed values, over the file and the
    /// overrides, and are checked with everything else.
    ///
    /// `layers` (such as an imported model file's keys,
    /// [`matode::MatodeModel::to_tree`]) are merged over the preset, before
    /// the file.
    ///
    /// # Errors
    ///
    /// As [`Config::load_preset`].
    pub fn load_adjusted(
        preset: &str,
        layers: &[toml::Value],
        file: Option<&Path>,
        overrides: &[String],
        adjust: impl FnOnce(&mut Config),
    ) -> Result<ValidConfig, ConfigError> {
        let mut tree = preset_tree(preset)?;
        for layer in layers {
            merge(&mut tree, layer.clone());
        }
        if let Some(path) = file {
            let text = input::read_config(path)?;
            merge(&mut tree, overrides::parse_toml(&text, Some(path))?);
        }
        for o in overrides {
            apply_override(&mut tree, o)?;
        }
        let mut config = Config::from_tree_unvalidated(tree)?;
        adjust(&mut config);
        Ok(config.validated()?)
    }

    /// The configuration a complete TOML tree describes, not yet validated.
    fn from_tree_unvalidated(tree: toml::Value) -> Result<Config, ConfigError> {
        serde_path_to_error::deserialize(tree).map_err(|e| {
            let key = e.path().to_string();
            ConfigError::Schema(schema_message(&key, e.inner().message()))
        })
    }

    /// A configuration from a TOML tree holding every key (such as a preset's
    /// tree after [`merge`] and [`set_key`]), validated.
    ///
    /// # Errors
    ///
    /// [`ConfigError::Schema`] for a key or a type the configuration does not
    /// have, [`ConfigError::Invalid`] for a value out of range.
    pub fn from_tree(tree: toml::Value) -> Result<ValidConfig, ConfigError> {
        Ok(Config::from_tree_unvalidated(tree)?.validated()?)
    }

    /// Like [`Config::load`] with a file whose text is `text` (TOML): the
    /// paper preset, then the keys `text` gives, then each `key=value`
    /// override, validated. For the fuzz target and for tests that have the
    /// configuration as a string.
    ///
    /// # Errors
    ///
    /// As [`Config::load_preset`].
    pub fn from_toml_str(text: &str, overrides: &[String]) -> Result<ValidConfig, ConfigError> {
        let mut tree = preset_tree("paper")?;
        merge(&mut tree, overrides::parse_toml(text, None)?);
        for o in overrides {
            apply_override(&mut tree, o)?;
        }
        Config::from_tree(tree)
    }

    /// The configuration as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a Config always serialises")
    }

    /// Checks every value, naming the field and the allowed range. The arm
    /// must also be one ODE can simulate ([`ode_arm::check_arm`]), whichever
    /// engine is chosen, so that a configuration is valid or not on both.
    ///
    /// # Errors
    ///
    /// A [`ParameterError`] naming the first key out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let arm = Arm::new(self.arm.clone())?;
        ode_arm::check_arm(&arm)?;
        let n = arm.len();
        for (i, g) in self.world.gravity.iter().enumerate() {
            check_range(&format!("world.gravity[{i}]"), *g, -1e3, 1e3, false)?;
        }
        check_range("world.erp", self.world.erp, 0.0, 1.0, false)?;
        check_range("world.cfm", self.world.cfm, 0.0, 1e6, false)?;
        if self.world.quick_iterations == 0 {
            return Err(ParameterError::new(
                "world.quick_iterations",
                0,
                "must be in 1 ..= 65535",
            ));
        }
        self.target.validate()?;
        for law in Law::all() {
            law.validate(self)?;
        }
        self.timing().validate()?;
        let period = 1.0 / self.target.frequency;
        let window_steps = period / self.sim.control_period;
        // Written so that a NaN or infinite ratio fails too.
        let whole = (window_steps - window_steps.round()).abs() <= 1e-6;
        if !(whole && window_steps.round() >= 1.0 && window_steps <= 1e9) {
            return Err(ParameterError::new(
                "sim.control_period",
                float(self.sim.control_period),
                format!(
                    "must divide the task period 1/target.frequency = {} s into whole steps",
                    float(period)
                ),
            ));
        }
        for (i, t) in self.metrics.table_times.iter().enumerate() {
            check_range(&format!("metrics.table_times[{i}]"), *t, 0.0, 1e7, true)?;
        }
        self.load
            .validate(self.sim.duration, self.sim.control_period)?;
        if self.load.is_active() {
            // The loaded arm must be one ODE can simulate too.
            ode_arm::check_arm(&arm.with_tip_load(self.load.mass)?)?;
        }
        self.lesion
            .validate(self.sim.duration, self.sim.control_period)?;
        self.plausibility.validate(n)
    }

    /// The checked arm.
    ///
    /// # Errors
    ///
    /// As [`Arm::new`].
    pub fn arm(&self) -> Result<Arm, ParameterError> {
        Arm::new(self.arm.clone())
    }

    /// The time grid.
    pub fn timing(&self) -> Timing {
        Timing {
            duration: self.sim.duration,
            control_period: self.sim.control_period,
            substeps: self.sim.substeps,
            sampling: self.sim.sampling,
        }
    }

    /// Samples per task cycle (the metrics window): control steps, or
    /// physics steps with `sim.sampling = "physics"`.
    pub fn window_steps(&self) -> usize {
        (1.0 / self.target.frequency / self.sample_period()).round() as usize
    }

    /// The time between two samples of the metrics and the series (s).
    pub fn sample_period(&self) -> f64 {
        self.timing().sample_period()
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

    /// A fresh controller of `law` for this configuration
    /// ([`Law::controller`]).
    pub fn controller(&self, law: Law) -> Box<dyn Controller> {
        law.controller(self)
    }
}

/// A schema error as the user reads it: the key first (`.` when the error
/// is at the top), and the integer types spelled as their ranges; the key
/// and the message (quoting an unknown key or variant) cut short, escaped.
pub(crate) fn schema_message(key: &str, message: &str) -> String {
    let mut m = clip_message(message);
    for (ty, range) in [
        ("u8", "0 ..= 255"),
        ("u16", "0 ..= 65535"),
        ("u32", "0 ..= 4294967295"),
        ("u64", "0 ..= 18446744073709551615"),
        ("usize", "0 ..= 18446744073709551615"),
    ] {
        m = m.replace(
            &format!("expected {ty}"),
            &format!("expected an integer in {range}"),
        );
    }
    if key.is_empty() || key == "." {
        m
    } else {
        format!("{}: {m}", quote(key))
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
        // The third pass's point: a 2-ms control period of two 1-ms steps,
        // every physics step sampled.
        assert_eq!(
            (cal.sim.control_period, cal.sim.substeps, cal.sim.sampling),
            (0.002, 2, crate::sim::driver::Sampling::Physics)
        );
        // The first pass's point's regime is the paper preset's: only gains
        // differ.
        let level = Config::preset("table1-level").unwrap();
        assert_eq!(level.sim, paper.sim);
        assert_eq!(level.arm, paper.arm);
        assert_ne!(level.controller, cal.controller);
        let fit = Config::preset("table1-fit").unwrap();
        assert_ne!(fit.controller, cal.controller);
        assert_ne!(fit.controller, level.controller);
        assert_eq!(fit.sim, paper.sim);
        // Every preset can be overridden by its default-hidden keys too.
        for name in PRESETS {
            let c = Config::load_preset(
                name,
                None,
                &[
                    "metrics.energy=\"2pi-mean-power\"".into(),
                    "plausibility.max_rms_error_fraction=0.5".into(),
                ],
            )
            .unwrap();
            assert_eq!(c.plausibility.max_rms_error_fraction, 0.5);
            assert!(c.to_toml().contains("2pi-mean-power"), "{name}");
        }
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
