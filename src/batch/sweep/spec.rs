//! The sweep specification file (TOML): a base configuration, axes over
//! configuration keys (values, ranges, or bounds to sample), the
//! controllers, and an optional random sample. See [`super`] for the format.

use std::path::PathBuf;

use serde::Deserialize;

use super::error::SweepError;

/// The most runs one sweep may expand to. Planning builds each run's
/// configuration once, to hash it, and keeps only its description (about
/// 200 bytes a run); the configuration is built again when the run starts.
/// This bounds a plan at about 200 MB and half a minute; a larger study is
/// several sweeps.
pub const MAX_RUNS: usize = 1_000_000;
use crate::batch::rng::round_sig;
use crate::config::laws::Law;
use crate::sim::metrics::CycleLimits;
use crate::sim::param::{clip_message, float, quote, quoted};

/// The base configuration of a sweep.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// A built-in preset (default `paper`).
    pub preset: Option<String>,
    /// A configuration file, relative to the specification's folder.
    pub file: Option<PathBuf>,
    /// An inline configuration, merged after `file`.
    pub config: Option<toml::Table>,
    /// `key=value` overrides, applied last.
    #[serde(default)]
    pub set: Vec<String>,
}

/// One axis: a configuration key and its values.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// A configuration key, as for `--set` (`controller.k`, `controller.c[2]`).
    pub key: String,
    /// Explicit values.
    pub values: Option<Vec<toml::Value>>,
    /// Range start.
    pub start: Option<f64>,
    /// Range stop (inclusive).
    pub stop: Option<f64>,
    /// Range step (a ratio with `log`).
    pub step: Option<f64>,
    /// Number of values from start to stop.
    pub count: Option<usize>,
    /// Geometric range, or log-uniform sampling.
    #[serde(default)]
    pub log: bool,
    /// Lower bound of a sampled axis.
    pub min: Option<f64>,
    /// Upper bound of a sampled axis.
    pub max: Option<f64>,
}

/// A seeded random sample instead of the cartesian product.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleSpec {
    /// The generator's seed.
    pub seed: u64,
    /// Number of points (each run with every controller).
    pub count: usize,
}

/// A sweep specification file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Free text.
    pub description: Option<String>,
    /// A registered law's name (`"pd"`, `"tacit"`), `"both"` or a list of
    /// names (default both).
    pub controllers: Option<toml::Value>,
    /// The base configuration.
    #[serde(default)]
    pub base: BaseSpec,
    /// The axes, outermost first.
    #[serde(default, rename = "axis")]
    pub axes: Vec<AxisSpec>,
    /// A random sample of the axes instead of their product.
    pub sample: Option<SampleSpec>,
    /// Bounds at which a run is abandoned at the end of the first cycle
    /// that crosses them (`max_energy_j`, `max_angle_rad`); none by default.
    pub limits: Option<CycleLimits>,
}

/// The values of an axis.
#[derive(Debug, Clone)]
pub(super) enum Domain {
    Discrete(Vec<toml::Value>),
    Uniform { min: f64, max: f64, log: bool },
}

pub(super) fn axis_domain(a: &AxisSpec) -> Result<Domain, SweepError> {
    // The key and the numbers as errors show them: short, escaped.
    let k = quote(&a.key);
    let range = a.start.is_some() || a.stop.is_some() || a.step.is_some() || a.count.is_some();
    let bounds = a.min.is_some() || a.max.is_some();
    let forms = usize::from(a.values.is_some()) + usize::from(range) + usize::from(bounds);
    if forms != 1 {
        spec_bail!(
            "axis {k}: give exactly one of `values`, a range (`start`, `stop` and `step` or \
             `count`), or `min` and `max` (sampling only)"
        );
    }
    if let Some(v) = &a.values {
        if a.log {
            spec_bail!("axis {k}: `log` applies to ranges and sampled axes, not to `values`");
        }
        return Ok(Domain::Discrete(v.clone()));
    }
    let finite = |name: &str, v: f64| -> Result<f64, SweepError> {
        if !v.is_finite() || (a.log && v <= 0.0) {
            spec_bail!(
                "axis {k}: {name} = {} must be finite{}",
                float(v),
                if a.log { " and positive (log)" } else { "" }
            );
        }
        Ok(v)
    };
    if bounds {
        let (Some(min), Some(max)) = (a.min, a.max) else {
            spec_bail!("axis {k}: a sampled axis needs both `min` and `max`");
        };
        let (min, max) = (finite("min", min)?, finite("max", max)?);
        if min > max {
            spec_bail!(
                "axis {k}: min = {} is above max = {}",
                float(min),
                float(max)
            );
        }
        return Ok(Domain::Uniform {
            min,
            max,
            log: a.log,
        });
    }
    let (Some(start), Some(stop)) = (a.start, a.stop) else {
        spec_bail!("axis {k}: a range needs `start` and `stop`");
    };
    let (start, stop) = (finite("start", start)?, finite("stop", stop)?);
    let values = match (a.step, a.count) {
        (Some(_), Some(_)) | (None, None) => {
            spec_bail!("axis {k}: a range needs exactly one of `step` and `count`")
        }
        (None, Some(n)) if n > MAX_RUNS => {
            // Refused before anything is allocated.
            spec_bail!("axis {k}: count = {n}, more than {MAX_RUNS}")
        }
        (None, Some(n)) => (0..n)
            .map(|i| {
                let f = if n == 1 {
                    0.0
                } else {
                    i as f64 / (n - 1) as f64
                };
                if a.log {
                    (start.ln() + f * (stop.ln() - start.ln())).exp()
                } else {
                    start + f * (stop - start)
                }
            })
            .collect(),
        (Some(step), None) => stepped(a, &k, (start, stop), finite("step", step)?)?,
    };
    Ok(Domain::Discrete(
        values
            .into_iter()
            .map(|v| toml::Value::Float(round_sig(v, 12)))
            .collect(),
    ))
}

/// The values of a range from `start` to `stop` (inclusive) by `step` (a
/// ratio with `log`), as many as fit, at most [`MAX_RUNS`].
fn stepped(
    a: &AxisSpec,
    k: &str,
    (start, stop): (f64, f64),
    step: f64,
) -> Result<Vec<f64>, SweepError> {
    let (span, unit) = if a.log {
        if step == 1.0 {
            spec_bail!("axis {k}: step (a ratio, with log) must not be 1");
        }
        (stop.ln() - start.ln(), step.ln())
    } else {
        if step == 0.0 {
            spec_bail!("axis {k}: step must not be 0");
        }
        (stop - start, step)
    };
    let steps = span / unit;
    if !steps.is_finite() || steps + 1.0 > MAX_RUNS as f64 {
        spec_bail!(
            "axis {k}: more than {MAX_RUNS} values from start = {} to stop = {} by step = {}",
            float(start),
            float(stop),
            float(step)
        );
    }
    if steps < -1e-9 {
        spec_bail!(
            "axis {k}: stop = {} cannot be reached from start = {} by step = {}",
            float(stop),
            float(start),
            float(step)
        );
    }
    let n = (steps + 1e-9).floor() as usize + 1;
    if n > MAX_RUNS {
        spec_bail!("axis {k}: {n} values, more than {MAX_RUNS}");
    }
    Ok((0..n)
        .map(|i| {
            if a.log {
                start * step.powi(i as i32)
            } else {
                start + i as f64 * step
            }
        })
        .collect())
}

/// The text of a parameter value in the summary: strings bare, other values
/// as TOML.
pub(super) fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => format!("{x}"),
        other => other.to_string(),
    }
}

/// The controllers of a specification: a registered law's name, `"both"`
/// (the paper's PD and tacit learning) or a list of names; both by default.
pub(super) fn parse_controllers(v: Option<&toml::Value>) -> Result<Vec<Law>, SweepError> {
    let word = |s: &str| -> Result<Vec<Law>, SweepError> {
        if s == "both" {
            return Ok(Law::PAPER.to_vec());
        }
        match Law::named(s) {
            Some(l) => Ok(vec![l]),
            None => spec_bail!(
                "controllers: unknown controller {}: expected {} or both",
                quoted(s),
                Law::names_listed()
            ),
        }
    };
    match v {
        None => word("both"),
        Some(toml::Value::String(s)) => word(s),
        Some(toml::Value::Array(a)) => {
            let mut out = Vec::new();
            for e in a {
                match e.as_str().and_then(Law::named) {
                    Some(l) => out.push(l),
                    None => spec_bail!(
                        "controllers: {} is not a registered controller ({})",
                        clip_message(&e.to_string()),
                        Law::names_listed()
                    ),
                }
            }
            Ok(out)
        }
        Some(other) => {
            spec_bail!(
                "controllers: {} is not a controller name or a list of them",
                clip_message(&other.to_string())
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_expand_to_their_values() {
        let axis = |s: &str| -> AxisSpec { toml::from_str(&format!("key = \"x\"\n{s}")).unwrap() };
        let floats = |d: Domain| match d {
            Domain::Discrete(v) => v.iter().map(|v| v.as_float().unwrap()).collect::<Vec<_>>(),
            _ => panic!("discrete"),
        };
        let d = axis_domain(&axis("start = 0.1\nstop = 0.5\nstep = 0.1")).unwrap();
        assert_eq!(floats(d), vec![0.1, 0.2, 0.3, 0.4, 0.5]);
        let d = axis_domain(&axis("start = 1\nstop = 100\ncount = 3\nlog = true")).unwrap();
        assert_eq!(floats(d), vec![1.0, 10.0, 100.0]);
        let d = axis_domain(&axis("start = 1\nstop = 8\nstep = 2\nlog = true")).unwrap();
        assert_eq!(floats(d), vec![1.0, 2.0, 4.0, 8.0]);
        let e = axis_domain(&axis("start = 1\nstop = 0\nstep = 1")).unwrap_err();
        assert!(e.to_string().contains("cannot be reached"), "{e}");
        let e = axis_domain(&axis("values = [1]\nmin = 0")).unwrap_err();
        assert!(e.to_string().contains("exactly one"), "{e}");
    }
}
