//! `Config`: a validated configuration from a preset, a TOML file or text,
//! and overrides given as a dict (`{"controller.k": 150}`) or as `--set`
//! strings (`"controller.k=150"`), through the same code as `reach --set`,
//! so that a bad key or value gets `reach`'s own message.

use std::path::PathBuf;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use tacit_reach::config::overrides::parse_toml;
use tacit_reach::config::{
    apply_override, key_slot, merge, preset_tree, read_capped, MAX_CONFIG_BYTES,
};
use tacit_reach::{Config, ValidConfig};

use crate::convert::{json_to_python, toml_to_python};
use crate::ConfigError;

/// A configuration error as a Python `ConfigError`, its `key` the dotted key
/// it is about where one is known (`hint` is the override's key).
pub fn config_error(e: tacit_reach::ConfigError, hint: Option<&str>) -> PyErr {
    use tacit_reach::ConfigError as E;
    let key = match &e {
        E::Key { key, .. } => Some(key.clone()),
        E::Invalid(p) => Some(p.field.clone()),
        E::UnknownPreset { .. } => Some("preset".to_string()),
        // The schema's message starts with the dotted path of the value.
        E::Schema(m) => m
            .split_once(": ")
            .map(|(k, _)| k)
            .filter(|k| {
                k.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "._[]-".contains(c))
            })
            .map(str::to_string)
            .or_else(|| hint.map(str::to_string)),
        _ => hint.map(str::to_string),
    };
    let err = ConfigError::new_err(e.to_string());
    Python::attach(|py| {
        // Setting an attribute on a fresh exception cannot fail.
        let _ = err.value(py).setattr("key", key);
    });
    err
}

/// An override as `--set` takes it, `key=value`, from a dict's item: the
/// value written as TOML (numbers, booleans, strings, lists of them).
fn override_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(format!("{key}={}", toml_text(key, value)?))
}

/// A Python value as TOML text.
fn toml_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    // bool before int: True is an int in Python.
    if let Ok(b) = value.cast::<pyo3::types::PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if let Ok(i) = value.extract::<i64>() {
        if value.is_instance_of::<pyo3::types::PyInt>() {
            return Ok(i.to_string());
        }
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract::<String>()?).to_string());
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<String> = value
            .try_iter()?
            .map(|v| toml_text(key, &v?))
            .collect::<PyResult<_>>()?;
        return Ok(format!("[{}]", items.join(", ")));
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(toml::Value::Float(x).to_string());
    }
    Err(PyTypeError::new_err(format!(
        "{key}: a value of type {} cannot be a configuration value (give a number, a bool, a string or a list)",
        value.get_type().name()?
    )))
}

/// The overrides of a call: None, a dict of dotted keys, or a list of
/// `key=value` strings; each with the key it is about.
fn overrides_of(overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, String)>> {
    let Some(o) = overrides else {
        return Ok(Vec::new());
    };
    if let Ok(d) = o.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| {
                let key: String = k.extract().map_err(|_| {
                    PyTypeError::new_err(
                        "an override's key must be a str, such as \"controller.k\"",
                    )
                })?;
                Ok((override_text(&key, &v)?, key))
            })
            .collect();
    }
    if let Ok(s) = o.cast::<PyString>() {
        let text: String = s.extract()?;
        let key = text.split('=').next().unwrap_or("").trim().to_string();
        return Ok(vec![(text, key)]);
    }
    o.try_iter()?
        .map(|item| {
            let text: String = item?.extract().map_err(|_| {
                PyTypeError::new_err("overrides must be a dict or a list of \"key=value\" strings")
            })?;
            let key = text.split('=').next().unwrap_or("").trim().to_string();
            Ok((text, key))
        })
        .collect()
}

/// A TOML tree holding every key with `overrides` applied, validated.
fn load(mut tree: toml::Value, overrides: &[(String, String)]) -> PyResult<ValidConfig> {
    for (text, key) in overrides {
        apply_override(&mut tree, text).map_err(|e| config_error(e, Some(key)))?;
    }
    Config::from_tree(tree).map_err(|e| config_error(e, None))
}

/// A validated configuration of the replication: every parameter, as
/// `reach` reads it (docs/model.md). Make one with `Config.preset`,
/// `Config.from_file` or `Config.from_toml`; change it with `with_overrides`,
/// which gives a new one. Keys are the dotted keys of `reach --set`
/// (`controller.k`, `sim.duration`, `arm.segments[0].mass`, ...).
#[pyclass(name = "Config", module = "tacit_reach._native", frozen)]
#[derive(Clone)]
pub struct PyConfig {
    pub inner: ValidConfig,
}

impl PyConfig {
    /// Every key of this configuration as a TOML tree: its own values over
    /// the paper preset's tree, which also holds the keys a printed
    /// configuration leaves out at their defaults.
    fn tree(&self) -> toml::Value {
        let mut tree = preset_tree("paper").expect("the paper preset exists");
        let own = toml::Value::try_from(&*self.inner).expect("a Config always serialises");
        merge(&mut tree, own);
        tree
    }

    /// The number of joints.
    pub fn joints_count(&self) -> usize {
        self.inner.arm.segments.len()
    }

    /// This configuration with `overrides` applied (as `with_overrides` in Python).
    pub fn overridden(&self, overrides: &[(String, String)]) -> PyResult<PyConfig> {
        Ok(PyConfig {
            inner: load(self.tree(), overrides)?,
        })
    }
}

#[pymethods]
impl PyConfig {
    /// The built-in preset `name` (one of PRESETS: "paper",
    /// "paper-calibrated", "table1-level", "table1-level-m07",
    /// "paper-calibrated-m07", "table1-fit") with `overrides`: a dict of
    /// dotted keys ({"sim.duration": 6, "controller.a": [0.5, 0.5, 0.5]}) or a list
    /// of "key=value" strings as `reach --set` takes them. Raises ConfigError
    /// naming the key for an unknown key, a value of the wrong type or out of
    /// range, with `reach`'s message.
    #[staticmethod]
    #[pyo3(signature = (name = "paper", overrides = None))]
    fn preset(name: &str, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<PyConfig> {
        let tree = preset_tree(name).map_err(|e| config_error(e, None))?;
        Ok(PyConfig {
            inner: load(tree, &overrides_of(overrides)?)?,
        })
    }

    /// The configuration file `path` (TOML, as `reach --config`) over the
    /// preset `preset`, then `overrides` (as in `Config.preset`).
    #[staticmethod]
    #[pyo3(signature = (path, preset = "paper", overrides = None))]
    fn from_file(
        path: PathBuf,
        preset: &str,
        overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyConfig> {
        let mut tree = preset_tree(preset).map_err(|e| config_error(e, None))?;
        let text =
            read_capped(&path, MAX_CONFIG_BYTES, "a configuration file").map_err(|source| {
                config_error(
                    tacit_reach::ConfigError::Read {
                        path: path.clone(),
                        source,
                    },
                    None,
                )
            })?;
        let user = parse_toml(&text, Some(&path)).map_err(|e| config_error(e, None))?;
        merge(&mut tree, user);
        Ok(PyConfig {
            inner: load(tree, &overrides_of(overrides)?)?,
        })
    }

    /// A configuration from TOML `text` (the keys it gives, over the paper
    /// preset), then `overrides`: `Config.from_toml(c.to_toml()) == c`.
    #[staticmethod]
    #[pyo3(signature = (text, overrides = None))]
    fn from_toml(text: &str, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<PyConfig> {
        let mut tree = preset_tree("paper").map_err(|e| config_error(e, None))?;
        let user = parse_toml(text, None).map_err(|e| config_error(e, None))?;
        merge(&mut tree, user);
        Ok(PyConfig {
            inner: load(tree, &overrides_of(overrides)?)?,
        })
    }

    /// A new configuration: this one with `overrides` (a dict of dotted keys
    /// or a list of "key=value" strings) applied and validated.
    fn with_overrides(&self, overrides: &Bound<'_, PyAny>) -> PyResult<PyConfig> {
        self.overridden(&overrides_of(Some(overrides))?)
    }

    /// The value of the dotted `key` (such as "controller.a[0]" or "sim"):
    /// a number, a string, a list or a dict.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let mut tree = self.tree();
        let slot = key_slot(&mut tree, key).map_err(|e| config_error(e, Some(key)))?;
        toml_to_python(py, slot)
    }

    /// The configuration as TOML text (what `reach config show` prints).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Pickling: the configuration as its TOML text, read back by
    /// `Config.from_toml` (every number printed so that it reads back to
    /// the same bits), so that it crosses to another process (spawn,
    /// `SubprocVecEnv`, Ray) equal to itself.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = py.get_type::<PyConfig>().getattr("from_toml")?;
        Ok((from_toml, (self.inner.to_toml(),)))
    }

    /// A configuration cannot change (`with_overrides` makes a new one), so
    /// a copy is itself.
    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// As `__copy__`.
    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// The configuration as nested dicts and lists, every key included.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        toml_to_python(py, &self.tree())
    }

    /// Simulated time (s), `sim.duration`.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.sim.duration
    }

    /// Control period (s), `sim.control_period`.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.sim.control_period
    }

    /// The number of joints.
    #[getter]
    fn joints(&self) -> usize {
        self.inner.arm.segments.len()
    }

    /// The controller of a run, `controller.kind`: "pd" or "tacit".
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.controller.kind.name()
    }

    /// The engine of a run, `sim.engine`: "ode" or "rigid".
    #[getter]
    fn engine(&self) -> String {
        self.inner.sim.engine.to_string()
    }

    /// The segment lengths (m), shoulder outwards.
    #[getter]
    fn lengths(&self) -> PyResult<Vec<f64>> {
        Ok(self
            .inner
            .arm()
            .map_err(|e| config_error(e.into(), None))?
            .lengths()
            .to_vec())
    }

    /// The gains of eq. (1) as the controllers use them: k (N/m), a (N m/rad),
    /// b (N m s/rad), c (1/s) per joint, the neutral posture (rad, converted
    /// from degrees in Rust, so that a controller written in Python uses the
    /// same doubles), the integral mode ("feedback" or "output") and the
    /// control period dt (s).
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.inner.gains();
        let d = PyDict::new(py);
        d.set_item("k", g.k)?;
        d.set_item("a", g.a)?;
        d.set_item("b", g.b)?;
        d.set_item("c", g.c)?;
        d.set_item("neutral", g.neutral)?;
        let mode = serde_json::to_value(self.inner.controller.integral).expect("a mode serialises");
        d.set_item("integral", json_to_python(py, &mode)?)?;
        d.set_item("dt", self.inner.sim.control_period)?;
        Ok(d)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyConfig>()
            .is_ok_and(|o| *o.inner == *self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Config(controller={:?}, engine={:?}, duration={} s, control_period={} s, joints={})",
            self.controller(),
            self.engine(),
            self.inner.sim.duration,
            self.inner.sim.control_period,
            self.joints()
        )
    }
}
