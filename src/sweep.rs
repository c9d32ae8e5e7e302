//! Batch runs: a sweep specification (a base configuration and axes over any
//! configuration keys) expands into a list of runs in a defined order; the
//! runs go in parallel on a local pool of worker threads, each with its own
//! physics world; every finished run leaves a record, written atomically, so
//! that a killed sweep resumes where it stopped; a sweep may be split into
//! shards run on different machines and merged afterwards. `summary.csv` is
//! always assembled from the records in run order, so its bytes depend only on
//! the specification, never on the number of workers, the shards or the
//! interruptions.
//!
//! # Specification (TOML)
//!
//! ```toml
//! description = "k against C"      # optional, free text
//! controllers = "both"             # "pd", "tacit", "both" or a list; default "both"
//!
//! [base]                           # all optional
//! preset = "paper"                 # a built-in preset (config::PRESETS)
//! file = "my-config.toml"          # a configuration file, relative to this file
//! set = ["sim.duration=20"]        # `--set` overrides, applied last
//! [base.config]                    # an inline configuration, merged after `file`
//! sim = { control_period = 0.001 }
//!
//! [[axis]]                         # a list of values
//! key = "controller.k"
//! values = [50.0, 100.0, 200.0]
//!
//! [[axis]]                         # a range: start, stop (inclusive), step
//! key = "controller.c"             # a number on a per-joint array sets every joint
//! start = 0.5
//! stop = 2.0
//! step = 0.5                       # with log = true, step is a ratio
//!
//! [[axis]]                         # count values from start to stop (log: geometric)
//! key = "controller.b"
//! start = 0.1
//! stop = 10.0
//! count = 5
//! log = true
//! ```
//!
//! Without `[sample]`, the runs are the cartesian product of the axes: the
//! first axis varies slowest, then the controllers (innermost, so the PD and
//! tacit runs of one point are adjacent). With `[sample]` (`seed`, `count`),
//! the runs are `count` points drawn with a SplitMix64 generator seeded by
//! `seed` (the same on every platform), each point run with every controller:
//! a list or range axis draws one of its values uniformly, and an axis given
//! by `min` and `max` (only allowed here) draws uniformly in [min, max], or
//! log-uniformly with `log = true`, rounded to 6 significant digits. Range
//! values are rounded to 12 significant digits, so 0.1 steps print as 0.3,
//! not 0.30000000000000004.
//!
//! A run's identity is [`run_id`]: the FNV-1a 64-bit hash of the canonical
//! TOML text of its effective configuration (the controller and the engine
//! included), as 16 hex digits.
//!
//! # Output folder
//!
//! - `sweep.json`: the plan (every run's index, id, controller, engine and
//!   parameters) and the shard this folder ran.
//! - `runs/<id>.json`: one [`RunRecord`] per completed run (ok or failed).
//! - `summary.csv`: one row per run of this folder's shard, in run order.
//! - `series/<id>.csv`: the time series, only with `series`.

use std::collections::{HashMap, HashSet};
use std::io::IsTerminal;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::{self, Config, ControllerKind};
use crate::engine::EngineKind;
use crate::experiment;
use crate::metrics::{window_ending_at, CycleMetrics};
use crate::output::{write_atomic, AtomicFile};

/// The most runs one sweep may expand to.
pub const MAX_RUNS: usize = 10_000_000;

/// FNV-1a, 64 bits: a stable hash (the same on every platform and release,
/// unlike std's `DefaultHasher`).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A run's identity: [`fnv1a64`] of the configuration's canonical TOML text
/// ([`Config::to_toml`]), as 16 lowercase hex digits.
pub fn run_id(config: &Config) -> String {
    format!("{:016x}", fnv1a64(config.to_toml().as_bytes()))
}

/// SplitMix64 (Steele, Lea and Flood 2014): a small deterministic generator,
/// the same sequence on every platform for a given seed.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform index in 0 ..< n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_f64() * n as f64) as usize).min(n - 1)
    }
}

/// `x` rounded to `digits` significant decimal digits.
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x)
}

// ---------------------------------------------------------------------------
// The specification.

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
    /// `"pd"`, `"tacit"`, `"both"` or a list (default both).
    pub controllers: Option<toml::Value>,
    /// The base configuration.
    #[serde(default)]
    pub base: BaseSpec,
    /// The axes, outermost first.
    #[serde(default, rename = "axis")]
    pub axes: Vec<AxisSpec>,
    /// A random sample of the axes instead of their product.
    pub sample: Option<SampleSpec>,
}

/// The values of an axis.
#[derive(Debug, Clone)]
enum Domain {
    Discrete(Vec<toml::Value>),
    Uniform { min: f64, max: f64, log: bool },
}

fn axis_domain(a: &AxisSpec) -> anyhow::Result<Domain> {
    let k = &a.key;
    let range = a.start.is_some() || a.stop.is_some() || a.step.is_some() || a.count.is_some();
    let bounds = a.min.is_some() || a.max.is_some();
    let forms = usize::from(a.values.is_some()) + usize::from(range) + usize::from(bounds);
    if forms != 1 {
        bail!(
            "axis {k}: give exactly one of `values`, a range (`start`, `stop` and `step` or \
             `count`), or `min` and `max` (sampling only)"
        );
    }
    if let Some(v) = &a.values {
        if a.log {
            bail!("axis {k}: `log` applies to ranges and sampled axes, not to `values`");
        }
        return Ok(Domain::Discrete(v.clone()));
    }
    let finite = |name: &str, v: f64| -> anyhow::Result<f64> {
        if !v.is_finite() || (a.log && v <= 0.0) {
            bail!(
                "axis {k}: {name} = {v} must be finite{}",
                if a.log { " and positive (log)" } else { "" }
            );
        }
        Ok(v)
    };
    if bounds {
        let (Some(min), Some(max)) = (a.min, a.max) else {
            bail!("axis {k}: a sampled axis needs both `min` and `max`");
        };
        let (min, max) = (finite("min", min)?, finite("max", max)?);
        if min > max {
            bail!("axis {k}: min = {min} is above max = {max}");
        }
        return Ok(Domain::Uniform {
            min,
            max,
            log: a.log,
        });
    }
    let (Some(start), Some(stop)) = (a.start, a.stop) else {
        bail!("axis {k}: a range needs `start` and `stop`");
    };
    let (start, stop) = (finite("start", start)?, finite("stop", stop)?);
    let values: Vec<f64> = match (a.step, a.count) {
        (Some(_), Some(_)) | (None, None) => {
            bail!("axis {k}: a range needs exactly one of `step` and `count`")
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
        (Some(step), None) => {
            let step = finite("step", step)?;
            let (span, unit) = if a.log {
                if step == 1.0 {
                    bail!("axis {k}: step (a ratio, with log) must not be 1");
                }
                (stop.ln() - start.ln(), step.ln())
            } else {
                if step == 0.0 {
                    bail!("axis {k}: step must not be 0");
                }
                (stop - start, step)
            };
            let steps = span / unit;
            if steps < -1e-9 {
                bail!("axis {k}: stop = {stop} cannot be reached from start = {start} by step = {step}");
            }
            let n = (steps + 1e-9).floor() as usize + 1;
            if n > MAX_RUNS {
                bail!("axis {k}: {n} values, more than {MAX_RUNS}");
            }
            (0..n)
                .map(|i| {
                    if a.log {
                        start * step.powi(i as i32)
                    } else {
                        start + i as f64 * step
                    }
                })
                .collect()
        }
    };
    Ok(Domain::Discrete(
        values
            .into_iter()
            .map(|v| toml::Value::Float(round_sig(v, 12)))
            .collect(),
    ))
}

/// The text of a parameter value in the summary: strings bare, other values
/// as TOML.
fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => format!("{x}"),
        other => other.to_string(),
    }
}

/// Adapts an axis value to the slot it replaces: a number on an array sets
/// every element, an integral float on an integer becomes the integer.
fn adapt(value: &toml::Value, slot: &toml::Value) -> toml::Value {
    let number = match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match (slot, number) {
        (toml::Value::Array(arr), Some(_)) => {
            toml::Value::Array(arr.iter().map(|e| adapt(value, e)).collect::<Vec<_>>())
        }
        (toml::Value::Integer(_), Some(x)) if x.fract() == 0.0 && x.abs() < 9e15 => {
            toml::Value::Integer(x as i64)
        }
        _ => value.clone(),
    }
}

fn parse_controllers(v: Option<&toml::Value>) -> anyhow::Result<Vec<ControllerKind>> {
    let word = |s: &str| -> anyhow::Result<Vec<ControllerKind>> {
        Ok(match s {
            "pd" => vec![ControllerKind::Pd],
            "tacit" => vec![ControllerKind::Tacit],
            "both" => vec![ControllerKind::Pd, ControllerKind::Tacit],
            other => bail!("controllers: unknown controller {other:?}: expected pd, tacit or both"),
        })
    };
    match v {
        None => word("both"),
        Some(toml::Value::String(s)) => word(s),
        Some(toml::Value::Array(a)) => {
            let mut out = Vec::new();
            for e in a {
                match e.as_str() {
                    Some(s @ ("pd" | "tacit")) => out.extend(word(s)?),
                    _ => bail!("controllers: {e} is not \"pd\" or \"tacit\""),
                }
            }
            Ok(out)
        }
        Some(other) => bail!("controllers: {other} is not a controller name or a list of them"),
    }
}

// ---------------------------------------------------------------------------
// The plan.

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    /// Position in run order, from 0.
    pub index: usize,
    /// [`run_id`] of the configuration.
    pub id: String,
    /// The controller (the configuration's controller.kind).
    pub controller: ControllerKind,
    /// The engine (the configuration's sim.engine).
    pub engine: EngineKind,
    /// The axis values, as text, in axis order.
    pub params: Vec<String>,
    /// The effective configuration.
    #[serde(skip)]
    pub config: Option<Config>,
}

/// The runs of a sweep, in run order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The axis keys (the parameter columns of the summary).
    pub params: Vec<String>,
    /// The times (s) of the Table I columns (the base configuration's).
    pub table_times: Vec<f64>,
    /// The runs.
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// Reads and expands a specification file.
    pub fn from_file(path: &Path) -> anyhow::Result<Plan> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read sweep specification {}", path.display()))?;
        let spec: SweepSpec = toml::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "invalid sweep specification {}: {}",
                path.display(),
                e.message()
            )
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Plan::from_spec(&spec, dir)
            .with_context(|| format!("in sweep specification {}", path.display()))
    }

    /// Expands a specification; relative paths are taken from `dir`.
    pub fn from_spec(spec: &SweepSpec, dir: &Path) -> anyhow::Result<Plan> {
        let b = &spec.base;
        let mut tree = config::preset_tree(b.preset.as_deref().unwrap_or("paper"))?;
        if let Some(file) = &b.file {
            let path = dir.join(file);
            let text = std::fs::read_to_string(&path).with_context(|| {
                format!(
                    "base.file: cannot read configuration file {}",
                    path.display()
                )
            })?;
            let user: toml::Value = toml::from_str(&text)
                .with_context(|| format!("base.file: malformed TOML in {}", path.display()))?;
            config::merge(&mut tree, user);
        }
        if let Some(inline) = &b.config {
            config::merge(&mut tree, toml::Value::Table(inline.clone()));
        }
        for o in &b.set {
            config::apply_override(&mut tree, o).context("base.set")?;
        }
        let base = Config::from_tree(tree.clone()).context("the base configuration")?;

        let mut domains = Vec::with_capacity(spec.axes.len());
        let mut seen = HashSet::new();
        for a in &spec.axes {
            if !seen.insert(a.key.as_str()) {
                bail!("axis {}: the key appears twice", a.key);
            }
            // Check the key and the values' types now, with a clear message.
            let domain = axis_domain(a)?;
            let slot = config::key_slot(&mut tree.clone(), &a.key)
                .map(|s| s.clone())
                .with_context(|| format!("axis {}", a.key))?;
            if let Domain::Discrete(values) = &domain {
                for v in values {
                    let mut t = tree.clone();
                    config::set_key(&mut t, &a.key, adapt(v, &slot))
                        .with_context(|| format!("axis {}", a.key))?;
                }
            }
            domains.push(domain);
        }
        let kind_axis = spec.axes.iter().any(|a| a.key == "controller.kind");
        let controllers = if kind_axis {
            if spec.controllers.is_some() {
                bail!("give either `controllers` or an axis over controller.kind, not both");
            }
            vec![None]
        } else {
            parse_controllers(spec.controllers.as_ref())?
                .into_iter()
                .map(Some)
                .collect()
        };

        // The points: one value index (or sampled value) per axis.
        let points: Vec<Vec<toml::Value>> = match &spec.sample {
            None => {
                for (a, d) in spec.axes.iter().zip(&domains) {
                    if let Domain::Uniform { .. } = d {
                        bail!("axis {}: `min` and `max` need a [sample] section", a.key);
                    }
                }
                let lists: Vec<&Vec<toml::Value>> = domains
                    .iter()
                    .map(|d| match d {
                        Domain::Discrete(v) => v,
                        Domain::Uniform { .. } => unreachable!("checked above"),
                    })
                    .collect();
                let mut total: usize = 1;
                for l in &lists {
                    total = total
                        .checked_mul(l.len())
                        .filter(|&t| t.saturating_mul(controllers.len()) <= MAX_RUNS)
                        .with_context(|| format!("the sweep has more than {MAX_RUNS} runs"))?;
                }
                (0..total)
                    .map(|mut p| {
                        let mut idx = vec![0; lists.len()];
                        for (i, l) in lists.iter().enumerate().rev() {
                            idx[i] = p % l.len();
                            p /= l.len();
                        }
                        idx.iter().zip(&lists).map(|(&i, l)| l[i].clone()).collect()
                    })
                    .collect()
            }
            Some(s) => {
                if s.count.saturating_mul(controllers.len()) > MAX_RUNS {
                    bail!("sample.count: the sweep has more than {MAX_RUNS} runs");
                }
                let mut rng = SplitMix64::new(s.seed);
                (0..s.count)
                    .map(|_| {
                        domains
                            .iter()
                            .map(|d| match d {
                                Domain::Discrete(v) if v.is_empty() => toml::Value::Float(f64::NAN),
                                Domain::Discrete(v) => v[rng.below(v.len())].clone(),
                                Domain::Uniform { min, max, log } => {
                                    let u = rng.next_f64();
                                    let x = if *log {
                                        (min.ln() + u * (max.ln() - min.ln())).exp()
                                    } else {
                                        min + u * (max - min)
                                    };
                                    toml::Value::Float(round_sig(x, 6).clamp(*min, *max))
                                }
                            })
                            .collect()
                    })
                    .collect()
            }
        };
        if let Some(a) = spec
            .axes
            .iter()
            .zip(&domains)
            .find(|(_, d)| matches!(d, Domain::Discrete(v) if v.is_empty()))
        {
            bail!("the sweep has no runs: axis {} has no values", a.0.key);
        }

        let mut runs = Vec::with_capacity(points.len() * controllers.len());
        let mut ids: HashMap<String, String> = HashMap::new();
        for point in &points {
            for c in &controllers {
                let index = runs.len();
                let mut t = tree.clone();
                for (a, v) in spec.axes.iter().zip(point) {
                    let slot = config::key_slot(&mut t, &a.key)?.clone();
                    config::set_key(&mut t, &a.key, adapt(v, &slot))?;
                }
                if let Some(c) = c {
                    config::set_key(
                        &mut t,
                        "controller.kind",
                        toml::Value::String(c.name().into()),
                    )?;
                }
                let params: Vec<String> = point.iter().map(value_text).collect();
                let describe = || {
                    spec.axes
                        .iter()
                        .zip(&params)
                        .map(|(a, v)| format!("{}={v}", a.key))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let config = Config::from_tree(t)
                    .with_context(|| format!("run {index} ({})", describe()))?;
                let text = config.to_toml();
                let id = format!("{:016x}", fnv1a64(text.as_bytes()));
                if let Some(other) = ids.get(&id) {
                    if *other != text {
                        bail!("run {index}: two different configurations hash to id {id}");
                    }
                } else {
                    ids.insert(id.clone(), text);
                }
                runs.push(PlannedRun {
                    index,
                    id,
                    controller: config.controller.kind,
                    engine: config.sim.engine,
                    params,
                    config: Some(config),
                });
            }
        }
        if runs.is_empty() {
            bail!(
                "the sweep has no runs{}",
                if controllers.is_empty() {
                    ": `controllers` is empty"
                } else {
                    ": sample.count is 0"
                }
            );
        }
        Ok(Plan {
            params: spec.axes.iter().map(|a| a.key.clone()).collect(),
            table_times: base.metrics.table_times.clone(),
            runs,
        })
    }
}

// ---------------------------------------------------------------------------
// Shards.

/// A share of a sweep: the runs whose index % `count` == `index` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, 0 ..< count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether run `index` belongs to this shard.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

impl std::str::FromStr for Shard {
    type Err = anyhow::Error;

    /// `I/N` with 0 <= I < N (0-based, as Slurm's `--array=0-(N-1)` gives
    /// `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`).
    fn from_str(s: &str) -> anyhow::Result<Shard> {
        let (i, n) = s
            .split_once('/')
            .with_context(|| format!("--shard {s:?}: expected I/N, such as 0/4"))?;
        let index: usize = i
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: I = {i:?} is not a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: N = {n:?} is not a whole number"))?;
        if count == 0 {
            bail!("--shard {s:?}: N must be at least 1");
        }
        if index >= count {
            bail!(
                "--shard {s:?}: I is 0-based and must be below N = {count} \
                 (with a 1-based task id, pass $((ID - 1))/{count})"
            );
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

// ---------------------------------------------------------------------------
// Records.

/// What a completed run leaves in `runs/<id>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run id ([`run_id`] of `config`).
    pub id: String,
    /// The crate version that ran it.
    pub crate_version: String,
    /// The controller.
    pub controller: ControllerKind,
    /// The engine.
    pub engine: EngineKind,
    /// `ok`, or the error that stopped the run.
    pub status: String,
    /// Wall-clock time of the run (s); not in the summary.
    pub wall_s: f64,
    /// Every complete cycle's metrics (none for a failed run).
    pub cycles: Vec<CycleMetrics>,
    /// The effective configuration, TOML (loadable by `--config`).
    pub config: String,
}

impl RunRecord {
    /// Whether the run finished without error.
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }
}

/// The contents of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// Format version of this file.
    pub format: u32,
    /// The shard this folder holds.
    pub shard: Shard,
    /// The whole plan.
    pub plan: Plan,
}

const PLAN_FORMAT: u32 = 1;

fn record_path(out: &Path, id: &str) -> PathBuf {
    out.join("runs").join(format!("{id}.json"))
}

/// Reads a record; `None` when it is absent, unreadable, malformed, or not
/// the record of `id` (a run cut off leaves no record: records are renamed
/// into place only once complete).
pub fn read_record(out: &Path, id: &str) -> Option<RunRecord> {
    let bytes = std::fs::read(record_path(out, id)).ok()?;
    let r: RunRecord = serde_json::from_slice(&bytes).ok()?;
    (r.id == id && format!("{:016x}", fnv1a64(r.config.as_bytes())) == id).then_some(r)
}

fn run_one(run: &PlannedRun, config: &Config, out: &Path, series: bool) -> RunRecord {
    let start = Instant::now();
    let csv = series.then(|| out.join("series").join(format!("{}.csv", run.id)));
    let result = std::panic::catch_unwind(AssertUnwindSafe(|| {
        experiment::run(config, run.controller, run.engine, csv.as_deref())
    }));
    let (status, cycles) = match result {
        Ok(Ok(r)) => ("ok".to_string(), r.cycles),
        Ok(Err(e)) => (format!("{e:#}"), Vec::new()),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            (format!("panicked: {msg}"), Vec::new())
        }
    };
    RunRecord {
        id: run.id.clone(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        controller: run.controller,
        engine: run.engine,
        status,
        wall_s: start.elapsed().as_secs_f64(),
        cycles,
        config: config.to_toml(),
    }
}

// ---------------------------------------------------------------------------
// Progress.

/// How a sweep reports its progress on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A bar with an estimate of the time left where stderr is a terminal,
    /// plain lines otherwise.
    Auto,
    /// Plain lines (at most one a second, and every failure).
    Lines,
    /// Nothing.
    Quiet,
}

struct Reporter {
    mode: Progress,
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: usize,
    failed: usize,
    start: Instant,
    last_line: Option<Instant>,
}

impl Reporter {
    fn new(mode: Progress, total: usize) -> Reporter {
        let terminal = std::io::stderr().is_terminal();
        let bar = (mode == Progress::Auto && terminal && total > 0).then(|| {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs  {elapsed_precise} elapsed, ETA {eta_precise}  {msg}",
                )
                .expect("a valid template"),
            );
            bar
        });
        Reporter {
            mode: if mode == Progress::Auto {
                Progress::Lines
            } else {
                mode
            },
            bar,
            total,
            done: 0,
            failed: 0,
            start: Instant::now(),
            last_line: None,
        }
    }

    fn finished(&mut self, run: &PlannedRun, record: &RunRecord) {
        self.done += 1;
        if !record.ok() {
            self.failed += 1;
        }
        if let Some(bar) = &self.bar {
            if !record.ok() {
                bar.println(format!(
                    "run {} ({}) failed: {}",
                    run.index, run.id, record.status
                ));
            }
            bar.set_message(if self.failed > 0 {
                format!("{} failed", self.failed)
            } else {
                String::new()
            });
            bar.inc(1);
            return;
        }
        if self.mode != Progress::Lines {
            return;
        }
        let now = Instant::now();
        let due = self
            .last_line
            .map_or(true, |t| now.duration_since(t) >= Duration::from_secs(1));
        if !(due || !record.ok() || self.done == self.total) {
            return;
        }
        self.last_line = Some(now);
        let elapsed = self.start.elapsed().as_secs_f64();
        let eta = elapsed / self.done as f64 * (self.total - self.done) as f64;
        eprintln!(
            "sweep: {}/{} done, {} failed, {:.0} s elapsed, about {:.0} s left; run {} ({} {}): {}",
            self.done,
            self.total,
            self.failed,
            elapsed,
            eta,
            run.index,
            run.id,
            run.controller.name(),
            record.status
        );
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}

// ---------------------------------------------------------------------------
// Running.

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct Options {
    /// The output folder.
    pub out: PathBuf,
    /// Worker threads (at least 1).
    pub jobs: usize,
    /// The share of the runs to do.
    pub shard: Shard,
    /// Keep the completed runs found in `out` and do only the rest.
    pub resume: bool,
    /// Write each run's time series to `series/<id>.csv`.
    pub series: bool,
    /// Progress on stderr.
    pub progress: Progress,
    /// Stop after starting this many runs, without writing the summary (to
    /// test resumption: it leaves the folder as a kill would).
    pub stop_after: Option<usize>,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    /// Runs in this shard (rows of the summary).
    pub runs: usize,
    /// Distinct configurations among them.
    pub distinct: usize,
    /// Completed runs found and kept (`resume`).
    pub kept: usize,
    /// Runs done now.
    pub ran: usize,
    /// Runs of the summary whose status is not ok.
    pub failed: usize,
    /// Whether `stop_after` stopped the sweep before the end (no summary).
    pub stopped: bool,
}

/// Runs a sweep's share into `opts.out`, then writes `summary.csv`.
pub fn run(plan: &Plan, opts: &Options) -> anyhow::Result<Report> {
    let out = &opts.out;
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    if opts.series {
        std::fs::create_dir_all(out.join("series"))
            .with_context(|| format!("cannot create {}", out.join("series").display()))?;
    }
    write_plan(out, plan, opts.shard)?;

    let mine: Vec<&PlannedRun> = plan
        .runs
        .iter()
        .filter(|r| opts.shard.owns(r.index))
        .collect();
    let mut seen = HashSet::new();
    let distinct: Vec<&PlannedRun> = mine
        .iter()
        .copied()
        .filter(|r| seen.insert(r.id.as_str()))
        .collect();
    let config_of = |r: &PlannedRun| -> anyhow::Result<Config> {
        r.config
            .clone()
            .with_context(|| format!("run {} has no configuration in this plan", r.index))
    };
    let mut todo = Vec::new();
    let mut kept = 0;
    for r in &distinct {
        let config = config_of(r)?;
        let complete = opts.resume
            && read_record(out, &r.id).is_some_and(|rec| rec.config == config.to_toml())
            && (!opts.series || out.join("series").join(format!("{}.csv", r.id)).exists());
        if complete {
            kept += 1;
        } else {
            todo.push((*r, config));
        }
    }

    let reporter = Mutex::new(Reporter::new(opts.progress, todo.len()));
    let started = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .thread_name(|i| format!("sweep-worker-{i}"))
        .build()
        .context("cannot start the worker threads")?;
    let results: Vec<anyhow::Result<bool>> = pool.install(|| {
        todo.par_iter()
            .with_max_len(1)
            .map(|(run, config)| {
                let k = started.fetch_add(1, Ordering::SeqCst);
                if opts.stop_after.is_some_and(|n| k >= n) {
                    return Ok(false);
                }
                let record = run_one(run, config, out, opts.series);
                let mut json = serde_json::to_vec_pretty(&record)?;
                json.push(b'\n');
                write_atomic(&record_path(out, &run.id), &json)?;
                reporter
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .finished(run, &record);
                Ok(true)
            })
            .collect()
    });
    reporter.lock().unwrap_or_else(|e| e.into_inner()).finish();
    let mut ran = 0;
    for r in results {
        ran += usize::from(r?);
    }
    let stopped = ran < todo.len();
    let mut report = Report {
        runs: mine.len(),
        distinct: distinct.len(),
        kept,
        ran,
        failed: 0,
        stopped,
    };
    if !stopped {
        report.failed = write_summary(out, plan, opts.shard, &[out.as_path()])?;
    }
    Ok(report)
}

fn write_plan(out: &Path, plan: &Plan, shard: Shard) -> anyhow::Result<()> {
    let file = PlanFile {
        format: PLAN_FORMAT,
        shard,
        plan: plan.clone(),
    };
    let mut json = serde_json::to_vec_pretty(&file)?;
    json.push(b'\n');
    write_atomic(&out.join("sweep.json"), &json)
}

/// Reads a folder's `sweep.json`.
pub fn read_plan(dir: &Path) -> anyhow::Result<PlanFile> {
    let path = dir.join("sweep.json");
    let bytes = std::fs::read(&path)
        .with_context(|| format!("cannot read {} (is it a sweep folder?)", path.display()))?;
    let file: PlanFile =
        serde_json::from_slice(&bytes).with_context(|| format!("malformed {}", path.display()))?;
    if file.format != PLAN_FORMAT {
        bail!(
            "{}: format {} is not the supported {PLAN_FORMAT}",
            path.display(),
            file.format
        );
    }
    Ok(file)
}

/// The summary's header for a plan.
pub fn summary_header(plan: &Plan) -> Vec<String> {
    let mut h: Vec<String> = ["index", "id"].map(String::from).to_vec();
    h.extend(plan.params.iter().cloned());
    h.extend(
        [
            "controller",
            "engine",
            "status",
            "cycles",
            "t_end_s",
            "energy_j",
            "work_abs_j",
            "work_pos_j",
            "rms_error_m",
            "vertical_displacement_m",
            "shoulder_torque_p2p_nm",
        ]
        .map(String::from),
    );
    for t in &plan.table_times {
        h.push(format!("energy_at_{t}s_j"));
    }
    for t in &plan.table_times {
        h.push(format!("work_abs_at_{t}s_j"));
    }
    h
}

/// Writes `summary.csv` in `out` for the shard's runs, reading each record
/// from the first of `sources` that holds it; returns the number of rows whose
/// status is not ok. Every run must have a record.
fn write_summary(
    out: &Path,
    plan: &Plan,
    shard: Shard,
    sources: &[&Path],
) -> anyhow::Result<usize> {
    let mut cache: HashMap<&str, RunRecord> = HashMap::new();
    let mut missing = Vec::new();
    for r in plan.runs.iter().filter(|r| shard.owns(r.index)) {
        if cache.contains_key(r.id.as_str()) {
            continue;
        }
        match sources.iter().find_map(|s| read_record(s, &r.id)) {
            Some(rec) => {
                cache.insert(&r.id, rec);
            }
            None => missing.push(r.index),
        }
    }
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        bail!(
            "{} run(s) have no complete record (runs {}{}): is a shard missing or unfinished?",
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        );
    }
    let mut f = AtomicFile::create(&out.join("summary.csv"))?;
    let mut failed = 0;
    {
        let mut w = csv::Writer::from_writer(f.writer());
        w.write_record(summary_header(plan))?;
        let num = |x: f64| format!("{x}");
        for r in plan.runs.iter().filter(|r| shard.owns(r.index)) {
            let rec = &cache[r.id.as_str()];
            if !rec.ok() {
                failed += 1;
            }
            let dt = toml::from_str::<Config>(&rec.config)
                .map(|c| c.sim.control_period)
                .with_context(|| format!("record {}: malformed configuration", r.id))?;
            let mut row = vec![r.index.to_string(), r.id.clone()];
            row.extend(r.params.iter().cloned());
            row.extend([
                r.controller.name().to_string(),
                r.engine.to_string(),
                rec.status.clone(),
                rec.cycles.len().to_string(),
            ]);
            match rec.cycles.last() {
                Some(c) => row.extend(
                    [
                        c.t_end,
                        c.energy_j,
                        c.work_abs_j,
                        c.work_pos_j,
                        c.rms_error_m,
                        c.vertical_displacement_m,
                        c.shoulder_torque_p2p_nm,
                    ]
                    .map(num),
                ),
                None => row.extend(std::iter::repeat(String::new()).take(7)),
            }
            let cells: Vec<Option<&CycleMetrics>> = plan
                .table_times
                .iter()
                .map(|&t| window_ending_at(&rec.cycles, t, dt))
                .collect();
            row.extend(
                cells
                    .iter()
                    .map(|c| c.map(|c| num(c.energy_j)).unwrap_or_default()),
            );
            row.extend(
                cells
                    .iter()
                    .map(|c| c.map(|c| num(c.work_abs_j)).unwrap_or_default()),
            );
            w.write_record(&row)?;
        }
        w.flush()?;
    }
    f.commit()?;
    Ok(failed)
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// Rows of the merged summary.
    pub runs: usize,
    /// Rows whose status is not ok.
    pub failed: usize,
}

/// Joins the folders of a sweep's shards into `out`: one plan (they must all
/// hold the same), every record, and the summary of the whole sweep,
/// identical to that of a sweep run in one go. Every run must have a record
/// in one of the inputs.
pub fn merge(inputs: &[PathBuf], out: &Path) -> anyhow::Result<MergeReport> {
    if inputs.is_empty() {
        bail!("merge: no input folders");
    }
    let mut plan: Option<Plan> = None;
    for dir in inputs {
        let file = read_plan(dir)?;
        match &plan {
            None => plan = Some(file.plan),
            Some(p) if *p != file.plan => bail!(
                "{} holds a different sweep from {}: only shards of one sweep merge",
                dir.display(),
                inputs[0].display()
            ),
            Some(_) => {}
        }
    }
    let plan = plan.expect("at least one input");
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let sources: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    // Check first, so that a missing shard writes nothing.
    let mut copied = HashSet::new();
    let mut records = Vec::new();
    for r in &plan.runs {
        if !copied.insert(r.id.as_str()) {
            continue;
        }
        if let Some((src, _)) = sources
            .iter()
            .find_map(|s| read_record(s, &r.id).map(|rec| (*s, rec)))
        {
            records.push((src, r.id.as_str()));
        }
    }
    if records.len() < copied.len() {
        // write_summary names the missing runs.
        write_summary(out, &plan, Shard::ALL, &sources)?;
    }
    for (src, id) in records {
        let from = record_path(src, id);
        let to = record_path(out, id);
        if from != to {
            let bytes =
                std::fs::read(&from).with_context(|| format!("cannot read {}", from.display()))?;
            write_atomic(&to, &bytes)?;
        }
    }
    write_plan(out, &plan, Shard::ALL)?;
    let failed = write_summary(out, &plan, Shard::ALL, &[out])?;
    Ok(MergeReport {
        runs: plan.runs.len(),
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_and_splitmix_are_the_published_functions() {
        // FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
        // SplitMix64 from seed 1234567 (reference C implementation).
        let mut g = SplitMix64::new(1234567);
        assert_eq!(g.next_u64(), 6457827717110365317);
        assert_eq!(g.next_u64(), 3203168211198807973);
        let u = SplitMix64::new(7).next_f64();
        assert!((0.0..1.0).contains(&u));
    }

    #[test]
    fn rounding_and_ranges() {
        assert_eq!(round_sig(0.1 + 0.2, 12), 0.3);
        assert_eq!(round_sig(123456.789, 3), 123000.0);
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

    #[test]
    fn shards_parse() {
        assert_eq!(
            "1/4".parse::<Shard>().unwrap(),
            Shard { index: 1, count: 4 }
        );
        assert!("4/4"
            .parse::<Shard>()
            .unwrap_err()
            .to_string()
            .contains("0-based"));
        assert!("1".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
    }

    fn plan(text: &str) -> anyhow::Result<Plan> {
        let spec: SweepSpec = toml::from_str(text)?;
        Plan::from_spec(&spec, Path::new("."))
    }

    #[test]
    fn product_order_and_ids() {
        let p = plan(
            "[base]\nset = [\"sim.duration=2\"]\n\
             [[axis]]\nkey = \"controller.k\"\nvalues = [50, 100]\n\
             [[axis]]\nkey = \"controller.c\"\nvalues = [0.5, 1.0, 2.0]\n",
        )
        .unwrap();
        assert_eq!(p.runs.len(), 12);
        let r = &p.runs[3];
        assert_eq!(r.params, vec!["50", "1"]);
        assert_eq!(r.controller, ControllerKind::Tacit);
        let c = r.config.as_ref().unwrap();
        assert_eq!(c.controller.c, vec![1.0; 3]);
        assert_eq!(c.controller.k, 50.0);
        assert_eq!(r.id, run_id(c));
        let ids: HashSet<_> = p.runs.iter().map(|r| &r.id).collect();
        assert_eq!(ids.len(), 12);
        // Same spec, same plan.
        assert_eq!(
            p,
            plan(
                "[base]\nset = [\"sim.duration=2\"]\n\
                 [[axis]]\nkey = \"controller.k\"\nvalues = [50, 100]\n\
                 [[axis]]\nkey = \"controller.c\"\nvalues = [0.5, 1.0, 2.0]\n",
            )
            .unwrap()
        );
    }

    #[test]
    fn samples_are_seeded() {
        let text = "controllers = \"tacit\"\n[sample]\nseed = 3\ncount = 5\n\
                    [[axis]]\nkey = \"controller.k\"\nmin = 10\nmax = 1000\nlog = true\n\
                    [[axis]]\nkey = \"sim.substeps\"\nvalues = [1, 2]\n";
        let a = plan(text).unwrap();
        assert_eq!(a.runs.len(), 5);
        assert_eq!(a, plan(text).unwrap());
        for r in &a.runs {
            let k = r.config.as_ref().unwrap().controller.k;
            assert!((10.0..=1000.0).contains(&k));
        }
        let b = plan(&text.replace("seed = 3", "seed = 4")).unwrap();
        assert_ne!(a.runs[0].params, b.runs[0].params);
    }

    #[test]
    fn bad_specs_name_the_problem() {
        let e = plan("[[axis]]\nkey = \"controller.kk\"\nvalues = [1]\n").unwrap_err();
        assert!(format!("{e:#}").contains("controller.kk"), "{e:#}");
        let e = plan("[[axis]]\nkey = \"controller.k\"\nvalues = []\n").unwrap_err();
        assert!(format!("{e:#}").contains("no runs"), "{e:#}");
        let e = plan("controllers = []\n").unwrap_err();
        assert!(format!("{e:#}").contains("no runs"), "{e:#}");
        let e = plan("[[axis]]\nkey = \"controller.k\"\nvalues = [\"x\"]\n").unwrap_err();
        assert!(format!("{e:#}").contains("takes a float"), "{e:#}");
        let e = plan("[[axis]]\nkey = \"controller.k\"\nvalues = [-1.0]\n").unwrap_err();
        assert!(format!("{e:#}").contains("run 0"), "{e:#}");
        let e = plan("[[axis]]\nkey = \"controller.k\"\nmin = 1\nmax = 2\n").unwrap_err();
        assert!(format!("{e:#}").contains("[sample]"), "{e:#}");
        let e = plan("controllers = \"pid\"\n").unwrap_err();
        assert!(format!("{e:#}").contains("pid"), "{e:#}");
        let e = plan("axes = 1\n").unwrap_err();
        assert!(format!("{e:#}").contains("axes"), "{e:#}");
    }
}
