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
//!
//! A file is read only within bounds that no model comes near, so that a
//! hostile or broken one is refused at once rather than crashing or taking
//! minutes: at most [`MAX_MODEL_BYTES`] (the command line's reader checks
//! it), elements nested at most [`MAX_DEPTH`] deep (the XML parser
//! recurses once per level, and 13,000 levels overflowed the stack), at
//! most [`MAX_SEGMENTS`](crate::sim::model::MAX_SEGMENTS) bodies and joints (counted before any is read).

mod export;
mod import;

use roxmltree::{Document, Node};

pub use export::export;

use crate::config::Config;
use crate::sim::model::ArmConfig;
use crate::sim::param::{clip_message, quoted};

/// The most bytes a model file may hold: 16 MiB, ten thousand times the
/// paper arm's file, so that a device or a runaway file is refused before
/// it fills the memory.
pub const MAX_MODEL_BYTES: u64 = 16 << 20;

/// The deepest nesting of elements a model file may have: a model needs 5
/// (`ode/object/joint/anchor1/x`); the XML parser recurses once per level,
/// so the depth is checked on the text before it parses.
pub const MAX_DEPTH: usize = 64;

/// Why a model file could not be read or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatodeError {
    /// The text is not XML.
    #[error("not an XML file: {0}")]
    Xml(String),
    /// The elements nest deeper than [`MAX_DEPTH`] (checked before the
    /// XML is parsed).
    #[error("elements nested more than {MAX_DEPTH} deep; a model needs 5")]
    TooDeep,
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
///
/// The element must hold text only: a comment, a processing instruction or
/// an element inside it is refused, since the text around it would be read
/// as only its first part (`0.5<!--x-->79` as 0.5).
fn text_of(node: Node<'_, '_>, name: &str, path: &str) -> Result<Option<String>, MatodeError> {
    let mut found = children(node, name);
    let first = found.next();
    let attribute = node.attribute(name);
    if found.next().is_some() || (first.is_some() && attribute.is_some()) {
        return Err(model_err(format!("{path}/{name}"), "given twice"));
    }
    if let Some(n) = first {
        if n.children().any(|c| !c.is_text()) || n.children().count() > 1 {
            return Err(model_err(
                format!("{path}/{name}"),
                "holds a comment, a processing instruction or an element: a value is text only",
            ));
        }
    }
    Ok(first
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .or_else(|| attribute.map(|a| a.trim().to_string())))
}

/// The one child element `name` of `node`, if any; two are an error at
/// `path/name`, since which one counts would be a guess.
fn single<'a, 'i>(
    node: Node<'a, 'i>,
    name: &'a str,
    path: &str,
) -> Result<Option<Node<'a, 'i>>, MatodeError> {
    let mut found = children(node, name);
    let first = found.next();
    if found.next().is_some() {
        return Err(model_err(format!("{path}/{name}"), "given twice"));
    }
    Ok(first)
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
                        format!("cannot read {} as a finite number", quoted(&t)),
                    )
                })
        })
        .transpose()
}

fn required(node: Node<'_, '_>, name: &str, path: &str) -> Result<f64, MatodeError> {
    number(node, name, path)?.ok_or_else(|| model_err(format!("{path}/{name}"), "missing"))
}

/// Refuses text whose elements nest deeper than [`MAX_DEPTH`], before the
/// recursive parser sees it. The count is an upper bound on the parser's
/// depth: every `<` that opens a tag counts (comments, CDATA, processing
/// instructions and declarations skipped, quoted attribute values too), an
/// end tag `</` uncounts and an empty-element tag `<x/>` leaves it.
fn check_depth(text: &str) -> Result<(), MatodeError> {
    let b = text.as_bytes();
    let skip_to = |from: usize, end: &[u8]| -> usize {
        b[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(b.len(), |k| from + k + end.len())
    };
    let (mut i, mut depth) = (0, 0usize);
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_to(i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            // A declaration (a DTD, which the parser refuses anyway).
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            // A start tag: to its `>`, past quoted attribute values.
            let mut j = i + 1;
            let mut quote_char = None;
            while j < b.len() {
                match (quote_char, b[j]) {
                    (None, q @ (b'"' | b'\'')) => quote_char = Some(q),
                    (Some(q), c) if c == q => quote_char = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if b.get(j.wrapping_sub(1)) != Some(&b'/') || j == i + 1 {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Err(MatodeError::TooDeep);
                }
            }
            i = j + 1;
        }
    }
    Ok(())
}

/// Reads a model file's text.
///
/// # Errors
///
/// [`MatodeError`] naming the element that is missing, malformed or not
/// simulable.
pub fn import(text: &str) -> Result<MatodeModel, MatodeError> {
    check_depth(text)?;
    // The parser's message can quote a tag or a name from the text.
    let doc = Document::parse(text).map_err(|e| MatodeError::Xml(clip_message(&e.to_string())))?;
    let ode = doc.root_element();
    import::check_simulable(ode)?;
    let (control_period, substeps) = import::time_grid(ode)?;
    let gravity = import::gravity(ode)?;
    let (erp, cfm) = import::erp_cfm(ode, control_period / f64::from(substeps))?;
    let object = import::arm_object(ode)?;
    import::check_counts(object)?;
    let bodies = import::bodies(object)?;
    let joints = import::joints(object, &bodies)?;
    let chain = import::chain(&bodies, &joints)?;
    let tip = import::tip(object, &bodies, &chain)?;
    let initial = import::initial_angles(ode, &chain)?;
    let (segments, initial_angles_deg) = import::segments(&bodies, &chain, tip, &initial)?;
    Ok(MatodeModel {
        arm: ArmConfig {
            segments,
            mass_scale: 1.0,
            inertia_scale: 1.0,
            initial_angles_deg,
        },
        gravity,
        erp,
        cfm,
        control_period,
        substeps,
    })
}
