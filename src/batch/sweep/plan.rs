//! A specification expanded into its runs, in a defined order, each with its
//! configuration and its identity ([`run_id`]).

use std::collections::{HashMap, HashSet};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::{in_context, SweepError};
use super::points::{check_every_axis_has_values, grid_points, sampled_points};
use super::spec::{
    axis_domain, parse_controllers, value_text, AxisSpec, BaseSpec, Domain, SweepSpec,
};
use crate::batch::rng::fnv1a64;
use crate::config::laws::Law;
use crate::config::{self, Config, ValidConfig};
use crate::sim::engine::EngineKind;
use crate::sim::metrics::CycleLimits;
use crate::sim::param::{clip_message, float, quote};

/// A run's identity: [`fnv1a64`] of the configuration's canonical TOML text
/// ([`Config::to_toml`]), as 16 lowercase hex digits.
pub fn run_id(config: &Config) -> String {
    id_of(&config.to_toml())
}

/// The run id of a configuration's canonical TOML text.
pub fn id_of(toml: &str) -> String {
    format!("{:016x}", fnv1a64(toml.as_bytes()))
}

/// A hash of `text` independent of [`fnv1a64`] (FNV-1a over the bytes in
/// reverse order, from another offset), to tell apart two configurations
/// that share a run id.
fn second_hash(text: &str) -> u64 {
    let mut h = 0x84222325cbf29ce4u64;
    for b in text.bytes().rev() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    /// Position in run order, from 0.
    pub index: usize,
    /// [`run_id`] of the configuration.
    pub id: String,
    /// The controller (the configuration's controller.kind).
    pub controller: Law,
    /// The engine (the configuration's sim.engine).
    pub engine: EngineKind,
    /// The axis values, as text, in axis order.
    pub params: Vec<String>,
    /// The point of [`Recipe::points`] the run was made from (absent in a
    /// plan read back from a folder).
    #[serde(skip)]
    point: Option<usize>,
}

/// What a plan's configurations are made from: the base configuration's
/// tree and each point's axis values. A run's configuration is rebuilt from
/// them when it is needed ([`Plan::config`]), so a plan of a million runs
/// holds a million short descriptions, not a million configurations.
#[derive(Debug, Clone, PartialEq)]
struct Recipe {
    /// The base configuration, as a tree.
    tree: toml::Value,
    /// The axis keys.
    keys: Vec<String>,
    /// Each point's axis values, in axis order.
    points: Vec<Vec<toml::Value>>,
}

impl Recipe {
    /// The configuration of `point` with `controller`, on `engine`.
    fn config(
        &self,
        point: usize,
        controller: Option<Law>,
        engine: Option<EngineKind>,
    ) -> Result<ValidConfig, config::ConfigError> {
        let mut t = self.tree.clone();
        for (key, v) in self.keys.iter().zip(&self.points[point]) {
            let slot = config::key_slot(&mut t, key)?.clone();
            config::set_key(&mut t, key, config::adapt(v, &slot))?;
        }
        if let Some(c) = controller {
            config::set_key(
                &mut t,
                "controller.kind",
                toml::Value::String(c.name().into()),
            )?;
        }
        let config = Config::from_tree(t)?;
        Ok(match engine {
            Some(e) => config.with_engine(e),
            None => config,
        })
    }

    /// Every point with every controller, in run order: each run's
    /// configuration built once, to hash it into the run's id, and dropped.
    /// A configuration that cannot be built is named by its run and axis
    /// values; two different configurations with one id are refused.
    fn runs(&self, controllers: &[Option<Law>]) -> Result<Vec<PlannedRun>, SweepError> {
        let mut runs = Vec::with_capacity(self.points.len() * controllers.len());
        // Each id with a second, independent hash of its configuration's
        // text: two different configurations with one id are caught without
        // keeping every text (a kilobyte and more a run).
        let mut ids: HashMap<u64, u64> = HashMap::new();
        for (p, point) in self.points.iter().enumerate() {
            for &c in controllers {
                let index = runs.len();
                let params: Vec<String> = point.iter().map(value_text).collect();
                let config = self.config(p, c, None).map_err(|e| {
                    let at = self
                        .keys
                        .iter()
                        .zip(&params)
                        .map(|(k, v)| format!("{}={}", quote(k), quote(v)))
                        .collect::<Vec<_>>()
                        .join(", ");
                    in_context(&format!("run {index} ({at})"), e)
                })?;
                let text = config.to_toml();
                let hash = fnv1a64(text.as_bytes());
                let check = second_hash(&text);
                if *ids.entry(hash).or_insert(check) != check {
                    spec_bail!("run {index}: two different configurations hash to id {hash:016x}");
                }
                runs.push(PlannedRun {
                    index,
                    id: format!("{hash:016x}"),
                    controller: config.controller.kind,
                    engine: config.sim.engine,
                    params,
                    point: Some(p),
                });
            }
        }
        Ok(runs)
    }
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
    /// The bounds at which a run is abandoned, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<CycleLimits>,
    /// What the runs' configurations are made from (absent in a plan read
    /// back from a folder).
    #[serde(skip)]
    recipe: Option<std::sync::Arc<Recipe>>,
}

impl Plan {
    /// Reads and expands a specification file.
    ///
    /// # Errors
    ///
    /// [`SweepError::Spec`] naming the file and what is wrong in it.
    pub fn from_file(path: &Path) -> Result<Plan, SweepError> {
        let text = config::read_capped(path, config::MAX_CONFIG_BYTES, "a sweep specification")
            .map_err(|e| {
                SweepError::Spec(format!(
                    "cannot read sweep specification {}: {e}",
                    crate::sim::param::shown(&path)
                ))
            })?;
        let bad = |m: String| {
            SweepError::Spec(format!(
                "invalid sweep specification {}: {m}",
                crate::sim::param::shown(&path)
            ))
        };
        // Parsed as TOML first (syntax errors keep their line), then read as
        // a specification with the key of any error named.
        let tree: toml::Value =
            toml::from_str(&text).map_err(|e| bad(clip_message(&e.to_string())))?;
        let spec: SweepSpec = serde_path_to_error::deserialize(tree).map_err(|e| {
            bad(crate::config::schema_message(
                &e.path().to_string(),
                e.inner().message(),
            ))
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Plan::from_spec(&spec, dir).map_err(|e| {
            in_context(
                &format!("in sweep specification {}", crate::sim::param::shown(&path)),
                e,
            )
        })
    }

    /// Expands a specification; relative paths are taken from `dir`.
    ///
    /// # Errors
    ///
    /// [`SweepError::Spec`] naming the part of the specification that is
    /// wrong: an unknown key, a value of the wrong type or out of range, an
    /// empty or too large sweep.
    pub fn from_spec(spec: &SweepSpec, dir: &Path) -> Result<Plan, SweepError> {
        let tree = base_tree(&spec.base, dir)?;
        let base =
            Config::from_tree(tree.clone()).map_err(|e| in_context("the base configuration", e))?;
        let domains = axis_domains(&spec.axes, &tree)?;
        let controllers = controllers(spec)?;
        let points = match &spec.sample {
            None => grid_points(&spec.axes, &domains, controllers.len())?,
            Some(s) => sampled_points(s, &domains, controllers.len())?,
        };
        check_every_axis_has_values(&spec.axes, &domains)?;
        let recipe = Recipe {
            tree,
            keys: spec.axes.iter().map(|a| a.key.clone()).collect(),
            points,
        };
        let runs = recipe.runs(&controllers)?;
        if runs.is_empty() {
            spec_bail!(
                "the sweep has no runs{}",
                if controllers.is_empty() {
                    ": `controllers` is empty"
                } else {
                    ": sample.count is 0"
                }
            );
        }
        check_limits(spec.limits.as_ref())?;
        Ok(Plan {
            params: spec.axes.iter().map(|a| a.key.clone()).collect(),
            table_times: base.metrics.table_times.clone(),
            runs,
            limits: spec.limits,
            recipe: Some(std::sync::Arc::new(recipe)),
        })
    }

    /// The configuration of `run`, a run of this plan, built again from the
    /// plan's base configuration and the run's point.
    ///
    /// # Errors
    ///
    /// [`SweepError::Records`] for a plan read back from a folder (which
    /// keeps no configurations), or when the configuration built is not the
    /// one planned (its id differs).
    pub fn config(&self, run: &PlannedRun) -> Result<ValidConfig, SweepError> {
        let missing = || {
            SweepError::Records(format!(
                "run {} has no configuration in this plan",
                run.index
            ))
        };
        let (recipe, point) = self.recipe.as_ref().zip(run.point).ok_or_else(missing)?;
        let config = recipe
            .config(point, Some(run.controller), Some(run.engine))
            .map_err(|e| SweepError::Records(format!("run {}: {e}", run.index)))?;
        if run_id(&config) != run.id {
            return Err(SweepError::Records(format!(
                "run {}: the configuration built again is not the one planned (id {})",
                run.index, run.id
            )));
        }
        Ok(config)
    }

    /// The plan with every run on `engine` (if given) and, when `confirm`
    /// names another engine, each run followed by its twin on that engine:
    /// a search on the fast engine, confirmed point by point. Indices and
    /// ids are recomputed (the engine is part of a run's configuration).
    ///
    /// # Errors
    ///
    /// [`SweepError::Records`] for a plan read back from a folder (see
    /// [`Plan::config`]).
    pub fn on_engines(
        self,
        engine: Option<EngineKind>,
        confirm: Option<EngineKind>,
    ) -> Result<Plan, SweepError> {
        let mut runs = Vec::with_capacity(self.runs.len() * 2);
        for r in &self.runs {
            let mut config = self.config(r)?;
            if let Some(e) = engine {
                config = config.with_engine(e);
            }
            let twin = confirm.filter(|&c| c != config.sim.engine);
            for e in std::iter::once(config.sim.engine).chain(twin) {
                let config = config.with_engine(e);
                runs.push(PlannedRun {
                    index: runs.len(),
                    id: run_id(&config),
                    controller: r.controller,
                    engine: e,
                    params: r.params.clone(),
                    point: r.point,
                });
            }
        }
        Ok(Plan { runs, ..self })
    }
}

/// The base configuration's tree: the preset (`paper` unless named), then
/// `base.file` (relative to `dir`), then the inline `base.config`, then each
/// `base.set` override, each later one over the earlier. Errors name the
/// part of `[base]` they come from.
fn base_tree(b: &BaseSpec, dir: &Path) -> Result<toml::Value, SweepError> {
    let mut tree = config::preset_tree(b.preset.as_deref().unwrap_or("paper"))
        .map_err(|e| SweepError::Spec(e.to_string()))?;
    if let Some(file) = &b.file {
        let path = dir.join(file);
        let text = config::read_capped(&path, config::MAX_CONFIG_BYTES, "a configuration file")
            .map_err(|e| {
                SweepError::Spec(format!(
                    "base.file: cannot read configuration file {}: {e}",
                    crate::sim::param::shown(&path)
                ))
            })?;
        let user = config::overrides::parse_toml(&text, Some(&path))
            .map_err(|e| in_context("base.file", e))?;
        config::merge(&mut tree, user);
    }
    if let Some(inline) = &b.config {
        config::merge(&mut tree, toml::Value::Table(inline.clone()));
    }
    for o in &b.set {
        config::apply_override(&mut tree, o).map_err(|e| in_context("base.set", e))?;
    }
    Ok(tree)
}

/// Each axis' domain, in axis order, checked against the base `tree` before
/// any run is built, so that a mistake is named by its axis: a key given
/// twice, a key the configuration does not have, a listed value of the
/// wrong type for its key, or numbers for an empty array (which a number
/// cannot fill: every run would be the same).
fn axis_domains(axes: &[AxisSpec], tree: &toml::Value) -> Result<Vec<Domain>, SweepError> {
    let mut domains = Vec::with_capacity(axes.len());
    let mut seen = HashSet::new();
    for a in axes {
        if !seen.insert(a.key.as_str()) {
            spec_bail!("axis {}: the key appears twice", quote(&a.key));
        }
        // Check the key and the values' types now, with a clear message.
        let domain = axis_domain(a)?;
        let axis = format!("axis {}", quote(&a.key));
        let slot = config::key_slot(&mut tree.clone(), &a.key)
            .map(|s| s.clone())
            .map_err(|e| in_context(&axis, e))?;
        let numeric =
            !matches!(&domain, Domain::Discrete(v) if v.iter().any(toml::Value::is_array));
        if slot.as_array().is_some_and(|s| s.is_empty()) && numeric {
            spec_bail!(
                "axis {}: the key holds an empty array here, which a number cannot fill \
                 (every run would be the same); list arrays, one value per joint",
                quote(&a.key)
            );
        }
        if let Domain::Discrete(values) = &domain {
            for v in values {
                let mut t = tree.clone();
                config::set_key(&mut t, &a.key, config::adapt(v, &slot))
                    .map_err(|e| in_context(&axis, e))?;
            }
        }
        domains.push(domain);
    }
    Ok(domains)
}

/// The controllers each point is run with: `None` (the point's own
/// controller.kind) when an axis sweeps controller.kind, which cannot be
/// combined with `controllers`; otherwise those `controllers` names.
fn controllers(spec: &SweepSpec) -> Result<Vec<Option<Law>>, SweepError> {
    let kind_axis = spec.axes.iter().any(|a| a.key == "controller.kind");
    Ok(if kind_axis {
        if spec.controllers.is_some() {
            spec_bail!("give either `controllers` or an axis over controller.kind, not both");
        }
        vec![None]
    } else {
        parse_controllers(spec.controllers.as_ref())?
            .into_iter()
            .map(Some)
            .collect()
    })
}

/// Refuses `limits` unless both bounds are positive (NaN included).
fn check_limits(limits: Option<&CycleLimits>) -> Result<(), SweepError> {
    if let Some(l) = limits {
        if !(l.max_energy_j > 0.0 && l.max_angle_rad > 0.0) {
            spec_bail!(
                "limits: max_energy_j = {} and max_angle_rad = {} must both be > 0",
                float(l.max_energy_j),
                float(l.max_angle_rad)
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(text: &str) -> Result<Plan, SweepError> {
        let spec: SweepSpec = toml::from_str(text).map_err(|e| SweepError::Spec(e.to_string()))?;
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
        assert_eq!(r.controller, Law::TACIT);
        let c = &p.config(r).unwrap();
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
    fn numbers_for_an_empty_array_are_refused_arrays_taken() {
        let e =
            plan("[[axis]]\nkey = \"controller.neutral_deg\"\nvalues = [10, 20]\n").unwrap_err();
        assert!(e.to_string().contains("empty array"), "{e}");
        let p = plan(
            "[base]\nset = [\"sim.duration=2\"]\n[[axis]]\nkey = \"controller.neutral_deg\"\n\
             values = [[0, 90, 0], [0, 80, 0]]\n",
        )
        .unwrap();
        let ids: HashSet<_> = p.runs.iter().map(|r| &r.id).collect();
        assert_eq!(ids.len(), p.runs.len());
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
            let k = a.config(r).unwrap().controller.k;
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

    /// A run's configuration is built again from the recipe, to the very
    /// configuration planned (its id), on every engine of `on_engines`; a
    /// plan read back from its file has no recipe and says so.
    #[test]
    fn configurations_are_rebuilt_not_kept() {
        let p = plan(
            "[[axis]]\nkey = \"controller.kind\"\nvalues = [\"pd\", \"tacit\"]\n\
             [[axis]]\nkey = \"controller.c\"\nvalues = [0.5, 1.0]\n",
        )
        .unwrap();
        let both = p
            .clone()
            .on_engines(Some(EngineKind::Rigid), Some(EngineKind::Ode))
            .unwrap();
        assert_eq!(both.runs.len(), 8);
        for plan in [&p, &both] {
            for r in &plan.runs {
                let c = plan.config(r).unwrap();
                assert_eq!(run_id(&c), r.id);
                assert_eq!((c.controller.kind, c.sim.engine), (r.controller, r.engine));
            }
        }
        let back: Plan = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        let e = back.config(&back.runs[0]).unwrap_err();
        assert!(e.to_string().contains("no configuration"), "{e}");
    }
}
