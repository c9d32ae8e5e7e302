//! The MatODE / DBL odesim XML model file (docs/model-files.md): read into
//! the arm, world and time grid of a [`Config`], and written from one.
//!
//! The file is a tree of elements whose values are their text, as odesim's
//! configuration reader takes them (a value given as an attribute of the
//! same name is read too): an `<ode>` world block (`steptime`,
//! `subsamplingfactor`, `gravityX/Y/Z`, `globalERP`/`globalCFM` or
//! `globalK`/`globalD`) holding an `<object>` of `<body>` elements (`mass`,
//! `IXX IYY IZZ`, `CMX CMY CMZ`) and hinge `<joint>` elements (`anchor1`
//! and `anchor2`, each a `body` and a point `x y z` relative to that body's
//! virtual origin; `axisX axisY axisZ`; a torque `motor`), and an
//! `<initialcondition>` of joint angles. Bodies are created unrotated and
//! placed so that each joint's anchors coincide, so a hinge angle of zero is
//! the as-defined configuration. Two elements are this project's additions,
//! since the arm model needs them and odesim has none: `<tip>` (the
//! fingertip, a point on the last body) and the initial condition's
//! `<joint><name>`/`<angle>` pairs (in ODE's sign: body 1 relative to body
//! 2 about the axis).
//!
//! Only what this project simulates is accepted: a serial chain of hinges
//! from the world, every axis along +z or -z, a torque motor on every joint
//! without damping, no joint limits, no friction, no contacts; anything
//! else is refused naming the element.

mod export;

use roxmltree::{Document, Node};

pub use export::export;

use crate::config::Config;
use crate::sim::model::{ArmConfig, Segment};

/// Why a model file could not be read or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatodeError {
    /// The text is not XML.
    #[error("not an XML file: {0}")]
    Xml(String),
    /// An element is missing, malformed, or describes what this project
    /// cannot simulate.
    #[error("{element}: {problem}")]
    Model {
        /// The element, as a path (`ode/object/joint[elbow]/axisX`).
        element: String,
        /// What is wrong.
        problem: String,
    },
    /// The configuration cannot be written as a MatODE file.
    #[error("cannot export: {0}")]
    Export(String),
}

fn model_err(element: impl Into<String>, problem: impl Into<String>) -> MatodeError {
    MatodeError::Model {
        element: element.into(),
        problem: problem.into(),
    }
}

/// What a model file sets in a [`Config`].
#[derive(Debug, Clone, PartialEq)]
pub struct MatodeModel {
    /// The arm (effective masses and inertias; both scales 1).
    pub arm: ArmConfig,
    /// Gravity in the x-y plane (m/s^2).
    pub gravity: [f64; 2],
    /// ODE's global ERP.
    pub erp: f64,
    /// ODE's global CFM.
    pub cfm: f64,
    /// The control period, odesim's `steptime` (s).
    pub control_period: f64,
    /// ODE steps per control period, odesim's `subsamplingfactor`.
    pub substeps: u32,
}

impl MatodeModel {
    /// Sets the model's keys in `config`, leaving every other key.
    pub fn apply(&self, config: &mut Config) {
        config.arm = self.arm.clone();
        config.world.gravity = self.gravity;
        config.world.erp = self.erp;
        config.world.cfm = self.cfm;
        config.sim.control_period = self.control_period;
        config.sim.substeps = self.substeps;
    }

    /// The model's keys as a configuration tree, to merge over a preset.
    pub fn to_tree(&self) -> toml::Value {
        let mut c = Config::paper();
        self.apply(&mut c);
        let full = toml::Value::try_from(&c).expect("a Config always serialises");
        let pick = |section: &str, keys: &[&str]| {
            let table = full[section].as_table().expect("a section is a table");
            toml::Value::Table(
                keys.iter()
                    .map(|k| (k.to_string(), table[*k].clone()))
                    .collect(),
            )
        };
        let mut tree = toml::Table::new();
        tree.insert("arm".into(), full["arm"].clone());
        tree.insert("world".into(), pick("world", &["gravity", "erp", "cfm"]));
        tree.insert("sim".into(), pick("sim", &["control_period", "substeps"]));
        toml::Value::Table(tree)
    }
}

/// Children of `node` that are elements named `name`.
fn children<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> Option<Node<'a, 'i>> {
    children(node, name).next()
}

/// The value `name` of `node`: a child element's text or, as some files
/// write it, an attribute; given both ways or twice is an error.
fn text_of(node: Node<'_, '_>, name: &str, path: &str) -> Result<Option<String>, MatodeError> {
    let mut found = children(node, name);
    let first = found.next();
    let attribute = node.attribute(name);
    if found.next().is_some() || (first.is_some() && attribute.is_some()) {
        return Err(model_err(format!("{path}/{name}"), "given twice"));
    }
    Ok(first
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .or_else(|| attribute.map(|a| a.trim().to_string())))
}

fn number(node: Node<'_, '_>, name: &str, path: &str) -> Result<Option<f64>, MatodeError> {
    text_of(node, name, path)?
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    model_err(
                        format!("{path}/{name}"),
                        format!("cannot read {:?} as a finite number", excerpt(&t)),
                    )
                })
        })
        .transpose()
}

fn required(node: Node<'_, '_>, name: &str, path: &str) -> Result<f64, MatodeError> {
    number(node, name, path)?.ok_or_else(|| model_err(format!("{path}/{name}"), "missing"))
}

/// At most 40 characters of `s`, for a message.
fn excerpt(s: &str) -> String {
    let mut e: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        e.push_str("...");
    }
    e
}

/// The elements a file may not contain: what this project cannot simulate.
const REFUSED: [(&str, &str); 4] = [
    ("geom", "contacts and collision geometry are not simulated"),
    ("contact", "contacts are not simulated"),
    ("collision", "contacts are not simulated"),
    ("space", "collision spaces are not simulated"),
];

/// One hinge of the chain: its name, its child body, the anchor point on
/// the parent (or the world) and on the child, its axis' sign along z, and
/// whether anchor 1 is the parent.
struct Hinge {
    name: String,
    child: usize,
    parent_point: [f64; 2],
    child_point: [f64; 2],
    axis_sign: f64,
    anchor1_is_parent: bool,
}

/// Reads a model file's text.
///
/// # Errors
///
/// [`MatodeError`] naming the element that is missing, malformed or not
/// simulable.
pub fn import(text: &str) -> Result<MatodeModel, MatodeError> {
    let doc = Document::parse(text).map_err(|e| MatodeError::Xml(e.to_string()))?;
    let ode = doc.root_element();
    if ode.tag_name().name() != "ode" {
        return Err(model_err(
            ode.tag_name().name(),
            "the root element must be <ode> (odesim's world block)",
        ));
    }
    for n in ode.descendants().filter(|n| n.is_element()) {
        if let Some((_, why)) = REFUSED.iter().find(|(t, _)| *t == n.tag_name().name()) {
            return Err(model_err(format!("<{}>", n.tag_name().name()), *why));
        }
    }
    let control_period = required(ode, "steptime", "ode")?;
    let sub = required(ode, "subsamplingfactor", "ode")?;
    if !((1.0..=10_000.0).contains(&sub) && sub.fract() == 0.0) {
        return Err(model_err(
            "ode/subsamplingfactor",
            format!("{sub} must be a whole number in 1 ..= 10000"),
        ));
    }
    let substeps = sub as u32;
    let h = control_period / f64::from(substeps);
    let g = |axis| number(ode, &format!("gravity{axis}"), "ode").map(|v| v.unwrap_or(0.0));
    let gravity = [g("X")?, g("Y")?];
    if g("Z")? != 0.0 {
        return Err(model_err(
            "ode/gravityZ",
            "must be 0: the arm moves in the x-y plane about z-axis hinges, with gravity in that plane",
        ));
    }
    let erp_cfm = (
        number(ode, "globalERP", "ode")?,
        number(ode, "globalCFM", "ode")?,
    );
    let k_d = (
        number(ode, "globalK", "ode")?,
        number(ode, "globalD", "ode")?,
    );
    let (erp, cfm) = match (erp_cfm, k_d) {
        ((None, None), (None, None)) => (0.2, 0.0),
        ((e, c), (None, None)) => (e.unwrap_or(0.2), c.unwrap_or(0.0)),
        ((None, None), (Some(k), d)) => {
            let d = d.unwrap_or(0.0);
            (h * k / (h * k + d), 1.0 / (h * k + d))
        }
        _ => {
            return Err(model_err(
                "ode",
                "give globalERP/globalCFM or globalK/globalD, not both (globalK is required with globalD)",
            ))
        }
    };
    if !((0.0..=1.0).contains(&erp) && (0.0..=1e6).contains(&cfm)) {
        return Err(model_err(
            "ode/globalERP, globalCFM (or globalK, globalD)",
            format!("ERP = {erp} must be in 0 ..= 1 and CFM = {cfm} in 0 ..= 1e6"),
        ));
    }

    let objects: Vec<Node> = children(ode, "object").collect();
    let [object] = objects[..] else {
        return Err(model_err(
            "ode/object",
            format!(
                "{} objects; the file must hold exactly one (the arm)",
                objects.len()
            ),
        ));
    };
    // Bodies, in file order.
    struct Body {
        name: String,
        mass: f64,
        inertia: f64,
        com: [f64; 2],
    }
    let mut bodies = Vec::new();
    for b in children(object, "body") {
        let name = b.attribute("name").unwrap_or("").trim().to_string();
        let path = format!("ode/object/body[{name}]");
        if name.is_empty() || name == "world" {
            return Err(model_err(
                path,
                "every body needs a name other than \"world\"",
            ));
        }
        if bodies.iter().any(|x: &Body| x.name == name) {
            return Err(model_err(path, "two bodies have this name"));
        }
        let com = [
            number(b, "CMX", &path)?.unwrap_or(0.0),
            number(b, "CMY", &path)?.unwrap_or(0.0),
        ];
        if number(b, "CMZ", &path)?.unwrap_or(0.0) != 0.0 {
            return Err(model_err(format!("{path}/CMZ"), "must be 0 (a planar arm)"));
        }
        let positive = |key: &str| -> Result<f64, MatodeError> {
            let v = required(b, key, &path)?;
            if v > 0.0 && v <= 1e6 {
                Ok(v)
            } else {
                Err(model_err(
                    format!("{path}/{key}"),
                    format!("{v} must be in (0, 1e6]"),
                ))
            }
        };
        bodies.push(Body {
            mass: positive("mass")?,
            inertia: positive("IZZ")?,
            com,
            name,
        });
    }
    let index_of = |name: &str, path: &str| -> Result<Option<usize>, MatodeError> {
        if name == "world" {
            return Ok(None);
        }
        bodies
            .iter()
            .position(|b| b.name == name)
            .map(Some)
            .ok_or_else(|| model_err(path, format!("no body named {name:?}")))
    };
    let point = |a: Node, path: &str| -> Result<(String, [f64; 2]), MatodeError> {
        let body = text_of(a, "body", path)?
            .ok_or_else(|| model_err(format!("{path}/body"), "missing"))?;
        let p = [
            number(a, "x", path)?.unwrap_or(0.0),
            number(a, "y", path)?.unwrap_or(0.0),
        ];
        if number(a, "z", path)?.unwrap_or(0.0) != 0.0 {
            return Err(model_err(format!("{path}/z"), "must be 0 (a planar arm)"));
        }
        Ok((body, p))
    };
    let mut hinges = Vec::new();
    for j in children(object, "joint") {
        let name = j.attribute("name").unwrap_or("").trim().to_string();
        let path = format!("ode/object/joint[{name}]");
        let kind = text_of(j, "type", &path)?.unwrap_or_else(|| "hinge".into());
        if kind != "hinge" {
            return Err(model_err(
                path,
                format!("type {kind:?}: only hinge joints are simulated"),
            ));
        }
        let axis = [
            number(j, "axisX", &path)?.unwrap_or(1.0),
            number(j, "axisY", &path)?.unwrap_or(0.0),
            number(j, "axisZ", &path)?.unwrap_or(0.0),
        ];
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if !(norm > 0.0 && axis[0] == 0.0 && axis[1] == 0.0) {
            return Err(model_err(
                format!("{path}/axis"),
                format!(
                    "axis {axis:?} is not along z: only a planar arm (hinges about z) is simulated"
                ),
            ));
        }
        for refused in ["lowerlimit", "upperlimit", "dryfriction"] {
            if child(j, refused).is_some() {
                return Err(model_err(
                    format!("{path}/{refused}"),
                    "joint limits and friction are not simulated",
                ));
            }
        }
        let motor = child(j, "motor").ok_or_else(|| {
            model_err(
                format!("{path}/motor"),
                "missing: the controllers drive every joint with a torque motor",
            )
        })?;
        let mpath = format!("{path}/motor");
        let mtype = text_of(motor, "type", &mpath)?.unwrap_or_default();
        if mtype != "torque" {
            return Err(model_err(
                format!("{mpath}/type"),
                format!("{mtype:?}: only torque motors are simulated"),
            ));
        }
        if number(motor, "lineardamping", &mpath)?.unwrap_or(0.0) != 0.0 {
            return Err(model_err(
                format!("{mpath}/lineardamping"),
                "must be 0: damping belongs to the controller (controller.b), not the motor",
            ));
        }
        let a1 =
            child(j, "anchor1").ok_or_else(|| model_err(format!("{path}/anchor1"), "missing"))?;
        let a2 =
            child(j, "anchor2").ok_or_else(|| model_err(format!("{path}/anchor2"), "missing"))?;
        let (b1, p1) = point(a1, &format!("{path}/anchor1"))?;
        let (b2, p2) = point(a2, &format!("{path}/anchor2"))?;
        let (i1, i2) = (index_of(&b1, &path)?, index_of(&b2, &path)?);
        hinges.push((name, path, i1, p1, i2, p2, axis[2].signum()));
    }
    // The chain: from the world, each joint to the next body.
    let n = bodies.len();
    if n == 0 || hinges.len() != n {
        return Err(model_err(
            "ode/object",
            format!(
                "{n} bodies and {} joints: a serial arm has one hinge per body, the first to the world",
                hinges.len()
            ),
        ));
    }
    let mut chain: Vec<Hinge> = Vec::with_capacity(n);
    let mut used = vec![false; hinges.len()];
    let mut parent: Option<usize> = None;
    for _ in 0..n {
        let next = hinges.iter().enumerate().find(|(k, h)| {
            !used[*k] && ((h.2 == parent && h.4.is_some()) || (h.4 == parent && h.2.is_some()))
        });
        let Some((k, h)) = next else {
            return Err(model_err(
                "ode/object",
                format!(
                    "no joint continues the chain from {}: the joints must form one serial chain from the world",
                    parent.map_or("the world".to_string(), |p| format!("body {:?}", bodies[p].name))
                ),
            ));
        };
        used[k] = true;
        let anchor1_is_parent = h.2 == parent;
        let (child, parent_point, child_point) = if anchor1_is_parent {
            (h.4.expect("checked"), h.3, h.5)
        } else {
            (h.2.expect("checked"), h.5, h.3)
        };
        if chain.iter().any(|c| c.child == child) || Some(child) == parent {
            return Err(model_err(
                h.1.clone(),
                "closes a loop: the joints must form one serial chain",
            ));
        }
        chain.push(Hinge {
            name: h.0.clone(),
            child,
            parent_point,
            child_point,
            axis_sign: h.6,
            anchor1_is_parent,
        });
        parent = Some(child);
    }
    let tip_node = child(object, "tip").ok_or_else(|| {
        model_err(
            "ode/object/tip",
            "missing: the fingertip, a point on the last body",
        )
    })?;
    let (tip_body, tip) = point(tip_node, "ode/object/tip")?;
    let last = chain[n - 1].child;
    if index_of(&tip_body, "ode/object/tip")? != Some(last) {
        return Err(model_err(
            "ode/object/tip/body",
            format!(
                "{tip_body:?} is not the last body of the chain ({:?})",
                bodies[last].name
            ),
        ));
    }

    // Initial condition: joint angles in ODE's sign.
    let mut initial = vec![0.0; n];
    if let Some(ic) = child(ode, "initialcondition") {
        for j in children(ic, "joint") {
            let path = "ode/initialcondition/joint";
            let name = text_of(j, "name", path)?.unwrap_or_default();
            let k = chain.iter().position(|h| h.name == name).ok_or_else(|| {
                model_err(format!("{path}/name"), format!("no joint named {name:?}"))
            })?;
            let angle = required(j, "angle", path)?;
            // ODE reports body 1 relative to body 2 about the axis; ours is
            // the child relative to the parent about +z.
            let order = if chain[k].anchor1_is_parent {
                -1.0
            } else {
                1.0
            };
            initial[k] = order * chain[k].axis_sign * angle;
        }
    }

    // Segments from body-local coordinates (every body unrotated).
    let mut segments = Vec::with_capacity(n);
    let mut angles_deg = Vec::with_capacity(n);
    let mut phi_parent = 0.0;
    for (i, h) in chain.iter().enumerate() {
        let b = &bodies[h.child];
        let proximal = h.child_point;
        let distal = if i + 1 < n {
            chain[i + 1].parent_point
        } else {
            tip
        };
        let d = [distal[0] - proximal[0], distal[1] - proximal[1]];
        let length = d[0].hypot(d[1]);
        let path = format!("ode/object/body[{}]", b.name);
        if length.is_nan() || length <= 0.0 {
            return Err(model_err(
                path,
                "has zero length: its joint and the next coincide",
            ));
        }
        let c = [b.com[0] - proximal[0], b.com[1] - proximal[1]];
        let off = (c[0] * d[1] - c[1] * d[0]).abs() / length;
        // The fraction along the segment from its larger component: one
        // division, exact for a segment along an axis (as exported).
        let k = usize::from(d[1].abs() > d[0].abs());
        let fraction = c[k] / d[k];
        if off > 1e-9 * length {
            return Err(model_err(
                path,
                format!("its centre of mass is {off:e} m off the line from its joint to the next: the arm model keeps it on that line"),
            ));
        }
        if !(0.0..=1.0).contains(&fraction) {
            return Err(model_err(
                path,
                format!("its centre of mass lies outside the segment (at {fraction} of its length from its joint)"),
            ));
        }
        segments.push(Segment {
            name: b.name.clone(),
            length,
            mass: b.mass,
            inertia: b.inertia,
            com_fraction: fraction,
        });
        // Our angle convention: direction (sin phi, -cos phi).
        let phi = d[0].atan2(-d[1]);
        let raw = phi - phi_parent + initial[i];
        // Into (-pi, pi]: the configuration's range of an initial angle.
        let theta = raw
            - std::f64::consts::TAU * ((raw - std::f64::consts::PI) / std::f64::consts::TAU).ceil();
        phi_parent = phi;
        // Read to 1e-9 degree, the configuration's unit.
        angles_deg.push((theta.to_degrees() * 1e9).round() / 1e9);
    }
    Ok(MatodeModel {
        arm: ArmConfig {
            segments,
            mass_scale: 1.0,
            inertia_scale: 1.0,
            initial_angles_deg: angles_deg,
        },
        gravity,
        erp,
        cfm,
        control_period,
        substeps,
    })
}
