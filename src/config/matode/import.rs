//! The steps of reading a model file ([`import`](fn@super::import)), in the
//! order the file is checked: the world block (what it may not contain, the
//! time grid, gravity, ERP and CFM), the object's bodies and joints, the
//! serial chain they form from the world to the tip, the initial angles, and
//! the arm's segments in this project's angle convention.

use roxmltree::Node;

use super::{child, children, model_err, number, required, single, text_of, MatodeError};
use crate::sim::model::{Segment, MAX_SEGMENTS};
use crate::sim::param::{float, quote, quoted};

/// The elements a file may not contain: what this project cannot simulate.
const REFUSED: [(&str, &str); 4] = [
    ("geom", "contacts and collision geometry are not simulated"),
    ("contact", "contacts are not simulated"),
    ("collision", "contacts are not simulated"),
    ("space", "collision spaces are not simulated"),
];

/// Refuses a root other than `<ode>` (odesim's world block) and, anywhere
/// under it, an element of [`REFUSED`], before any value is read.
pub(super) fn check_simulable(ode: Node<'_, '_>) -> Result<(), MatodeError> {
    if ode.tag_name().name() != "ode" {
        return Err(model_err(
            quote(ode.tag_name().name()),
            "the root element must be <ode> (odesim's world block)",
        ));
    }
    for n in ode.descendants().filter(|n| n.is_element()) {
        if let Some((_, why)) = REFUSED.iter().find(|(t, _)| *t == n.tag_name().name()) {
            return Err(model_err(format!("<{}>", n.tag_name().name()), *why));
        }
    }
    Ok(())
}

/// The time grid: the control period (`steptime`, s) and the ODE steps per
/// control period (`subsamplingfactor`, a whole number in 1 ..= 10000).
pub(super) fn time_grid(ode: Node<'_, '_>) -> Result<(f64, u32), MatodeError> {
    let control_period = required(ode, "steptime", "ode")?;
    let sub = required(ode, "subsamplingfactor", "ode")?;
    if !((1.0..=10_000.0).contains(&sub) && sub.fract() == 0.0) {
        return Err(model_err(
            "ode/subsamplingfactor",
            format!("{} must be a whole number in 1 ..= 10000", float(sub)),
        ));
    }
    Ok((control_period, sub as u32))
}

/// Gravity in the x-y plane (`gravityX`, `gravityY`, default 0); a non-zero
/// `gravityZ` is refused, since the arm moves in that plane.
pub(super) fn gravity(ode: Node<'_, '_>) -> Result<[f64; 2], MatodeError> {
    let g = |axis| number(ode, &format!("gravity{axis}"), "ode").map(|v| v.unwrap_or(0.0));
    let gravity = [g("X")?, g("Y")?];
    if g("Z")? != 0.0 {
        return Err(model_err(
            "ode/gravityZ",
            "must be 0: the arm moves in the x-y plane about z-axis hinges, with gravity in that plane",
        ));
    }
    Ok(gravity)
}

/// The world's ERP and CFM: given as `globalERP`/`globalCFM` (odesim's
/// defaults 0.2 and 0), or as a spring-damper `globalK`/`globalD` converted
/// at the ODE step `h`; one way or the other, and in range.
pub(super) fn erp_cfm(ode: Node<'_, '_>, h: f64) -> Result<(f64, f64), MatodeError> {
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
            format!(
                "ERP = {} must be in 0 ..= 1 and CFM = {} in 0 ..= 1e6",
                float(erp),
                float(cfm)
            ),
        ));
    }
    Ok((erp, cfm))
}

/// The world block's one `<object>`, the arm.
pub(super) fn arm_object<'a, 'i>(ode: Node<'a, 'i>) -> Result<Node<'a, 'i>, MatodeError> {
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
    Ok(object)
}

/// Refuses an object of more bodies or joints than an arm may have
/// ([`MAX_SEGMENTS`]), counted before any is read: reading them is
/// quadratic in their number (each name checked against the earlier ones,
/// the chain found joint by joint), and 100,000 bodies took minutes before
/// the arm was refused for its segment count.
pub(super) fn check_counts(object: Node<'_, '_>) -> Result<(), MatodeError> {
    for what in ["body", "joint"] {
        if children(object, what).nth(MAX_SEGMENTS).is_some() {
            return Err(model_err(
                format!("ode/object/{what}"),
                format!(
                    "{} <{what}> elements; an arm has at most {MAX_SEGMENTS} segments, one \
                     body and one joint each",
                    children(object, what).count()
                ),
            ));
        }
    }
    Ok(())
}

/// A body of the object as the file gives it (its centre of mass relative
/// to its virtual origin).
pub(super) struct Body {
    name: String,
    mass: f64,
    inertia: f64,
    com: [f64; 2],
}

/// The object's bodies, in file order, each read by [`body`].
pub(super) fn bodies(object: Node<'_, '_>) -> Result<Vec<Body>, MatodeError> {
    let mut bodies = Vec::new();
    for b in children(object, "body") {
        let body = body(b, &bodies)?;
        bodies.push(body);
    }
    Ok(bodies)
}

/// One `<body>`: a name other than `world` and not among the `earlier`
/// bodies', a planar centre of mass, and a mass and a z inertia in
/// (0, 1e6].
fn body(b: Node<'_, '_>, earlier: &[Body]) -> Result<Body, MatodeError> {
    let name = b.attribute("name").unwrap_or("").trim().to_string();
    let path = format!("ode/object/body[{}]", quote(&name));
    if name.is_empty() || name == "world" {
        return Err(model_err(
            path,
            "every body needs a name other than \"world\"",
        ));
    }
    if earlier.iter().any(|x| x.name == name) {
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
                format!("{} must be in (0, 1e6]", float(v)),
            ))
        }
    };
    Ok(Body {
        mass: positive("mass")?,
        inertia: positive("IZZ")?,
        com,
        name,
    })
}

/// The index of the body `name` among `bodies`, `None` for the world; an
/// unknown name is an error at `path`.
fn index_of(bodies: &[Body], name: &str, path: &str) -> Result<Option<usize>, MatodeError> {
    if name == "world" {
        return Ok(None);
    }
    bodies
        .iter()
        .position(|b| b.name == name)
        .map(Some)
        .ok_or_else(|| model_err(path, format!("no body named {}", quoted(name))))
}

/// A point on a body (an anchor or the tip, at `path`): the body's name and
/// the planar point `x y` in its coordinates; a non-zero `z` is refused.
fn point(a: Node<'_, '_>, path: &str) -> Result<(String, [f64; 2]), MatodeError> {
    let body =
        text_of(a, "body", path)?.ok_or_else(|| model_err(format!("{path}/body"), "missing"))?;
    let p = [
        number(a, "x", path)?.unwrap_or(0.0),
        number(a, "y", path)?.unwrap_or(0.0),
    ];
    if number(a, "z", path)?.unwrap_or(0.0) != 0.0 {
        return Err(model_err(format!("{path}/z"), "must be 0 (a planar arm)"));
    }
    Ok((body, p))
}

/// A joint as the file gives it, before [`chain`] orders it: its name, its
/// element path, each anchor's body (`None` for the world) and point, and
/// its axis' sign along z.
pub(super) struct Joint {
    name: String,
    path: String,
    body1: Option<usize>,
    point1: [f64; 2],
    body2: Option<usize>,
    point2: [f64; 2],
    axis_sign: f64,
}

/// The object's joints, in file order, each read by [`joint`].
pub(super) fn joints(object: Node<'_, '_>, bodies: &[Body]) -> Result<Vec<Joint>, MatodeError> {
    children(object, "joint")
        .map(|j| joint(j, bodies))
        .collect()
}

/// One `<joint>`: a hinge about z ([`axis_sign`]) with no limits or
/// friction, driven by a torque motor ([`check_torque_motor`]), whose two
/// anchors name `bodies` (or the world).
fn joint(j: Node<'_, '_>, bodies: &[Body]) -> Result<Joint, MatodeError> {
    let name = j.attribute("name").unwrap_or("").trim().to_string();
    let path = format!("ode/object/joint[{}]", quote(&name));
    let kind = text_of(j, "type", &path)?.unwrap_or_else(|| "hinge".into());
    if kind != "hinge" {
        return Err(model_err(
            path,
            format!("type {}: only hinge joints are simulated", quoted(&kind)),
        ));
    }
    let axis_sign = axis_sign(j, &path)?;
    for refused in ["lowerlimit", "upperlimit", "dryfriction"] {
        if child(j, refused).is_some() {
            return Err(model_err(
                format!("{path}/{refused}"),
                "joint limits and friction are not simulated",
            ));
        }
    }
    check_torque_motor(j, &path)?;
    let a1 = single(j, "anchor1", &path)?
        .ok_or_else(|| model_err(format!("{path}/anchor1"), "missing"))?;
    let a2 = single(j, "anchor2", &path)?
        .ok_or_else(|| model_err(format!("{path}/anchor2"), "missing"))?;
    let (b1, point1) = point(a1, &format!("{path}/anchor1"))?;
    let (b2, point2) = point(a2, &format!("{path}/anchor2"))?;
    let (body1, body2) = (index_of(bodies, &b1, &path)?, index_of(bodies, &b2, &path)?);
    Ok(Joint {
        name,
        path,
        body1,
        point1,
        body2,
        point2,
        axis_sign,
    })
}

/// The sign along z of the joint's axis (`axisX axisY axisZ`, default
/// 1 0 0), refusing one not along z: only a planar arm is simulated.
fn axis_sign(j: Node<'_, '_>, path: &str) -> Result<f64, MatodeError> {
    let axis = [
        number(j, "axisX", path)?.unwrap_or(1.0),
        number(j, "axisY", path)?.unwrap_or(0.0),
        number(j, "axisZ", path)?.unwrap_or(0.0),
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
    Ok(axis[2].signum())
}

/// Refuses a joint without a torque `<motor>`, or whose motor damps:
/// damping belongs to the controller.
fn check_torque_motor(j: Node<'_, '_>, path: &str) -> Result<(), MatodeError> {
    let motor = single(j, "motor", path)?.ok_or_else(|| {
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
            format!("{}: only torque motors are simulated", quoted(&mtype)),
        ));
    }
    if number(motor, "lineardamping", &mpath)?.unwrap_or(0.0) != 0.0 {
        return Err(model_err(
            format!("{mpath}/lineardamping"),
            "must be 0: damping belongs to the controller (controller.b), not the motor",
        ));
    }
    Ok(())
}

/// One hinge of the chain: its name, its child body, the anchor point on
/// the parent (or the world) and on the child, its axis' sign along z, and
/// whether anchor 1 is the parent.
pub(super) struct Hinge {
    name: String,
    child: usize,
    parent_point: [f64; 2],
    child_point: [f64; 2],
    axis_sign: f64,
    anchor1_is_parent: bool,
}

/// The joints ordered into the serial chain: from the world, each joint to
/// the next body, one hinge per body. Refuses a count of joints other than
/// the bodies', a branch or a detached body (no joint continues the chain)
/// and a loop.
pub(super) fn chain(bodies: &[Body], joints: &[Joint]) -> Result<Vec<Hinge>, MatodeError> {
    let n = bodies.len();
    if n == 0 || joints.len() != n {
        return Err(model_err(
            "ode/object",
            format!(
                "{n} bodies and {} joints: a serial arm has one hinge per body, the first to the world",
                joints.len()
            ),
        ));
    }
    let mut chain: Vec<Hinge> = Vec::with_capacity(n);
    let mut used = vec![false; joints.len()];
    let mut parent: Option<usize> = None;
    for _ in 0..n {
        let next = joints.iter().enumerate().find(|(k, h)| {
            !used[*k]
                && ((h.body1 == parent && h.body2.is_some())
                    || (h.body2 == parent && h.body1.is_some()))
        });
        let Some((k, h)) = next else {
            return Err(model_err(
                "ode/object",
                format!(
                    "no joint continues the chain from {}: the joints must form one serial chain from the world",
                    parent.map_or("the world".to_string(), |p| format!("body {}", quoted(&bodies[p].name)))
                ),
            ));
        };
        used[k] = true;
        let anchor1_is_parent = h.body1 == parent;
        let (child, parent_point, child_point) = if anchor1_is_parent {
            (h.body2.expect("checked"), h.point1, h.point2)
        } else {
            (h.body1.expect("checked"), h.point2, h.point1)
        };
        if chain.iter().any(|c| c.child == child) || Some(child) == parent {
            return Err(model_err(
                h.path.clone(),
                "closes a loop: the joints must form one serial chain",
            ));
        }
        chain.push(Hinge {
            name: h.name.clone(),
            child,
            parent_point,
            child_point,
            axis_sign: h.axis_sign,
            anchor1_is_parent,
        });
        parent = Some(child);
    }
    Ok(chain)
}

/// The fingertip (`<tip>`, this project's addition): a point on the last
/// body of the chain, in that body's coordinates.
pub(super) fn tip(
    object: Node<'_, '_>,
    bodies: &[Body],
    chain: &[Hinge],
) -> Result<[f64; 2], MatodeError> {
    let tip_node = single(object, "tip", "ode/object")?.ok_or_else(|| {
        model_err(
            "ode/object/tip",
            "missing: the fingertip, a point on the last body",
        )
    })?;
    let (tip_body, tip) = point(tip_node, "ode/object/tip")?;
    let last = chain[chain.len() - 1].child;
    if index_of(bodies, &tip_body, "ode/object/tip")? != Some(last) {
        return Err(model_err(
            "ode/object/tip/body",
            format!(
                "{} is not the last body of the chain ({})",
                quoted(&tip_body),
                quoted(&bodies[last].name)
            ),
        ));
    }
    Ok(tip)
}

/// The largest initial angle a file may give (rad, either sign): 159
/// turns, far past any posture, and small enough that wrapping it into a
/// half turn keeps the configuration's 1e-9 degree (1e308 wrapped to 0).
pub const MAX_INITIAL_ANGLE_RAD: f64 = 1000.0;

/// Each hinge's initial angle (rad) in this project's sign, the child
/// relative to the parent about +z, from the `<initialcondition>`'s joint
/// angles in ODE's sign; 0 for a joint it does not name. A joint named
/// twice, and an angle past [`MAX_INITIAL_ANGLE_RAD`], are refused.
pub(super) fn initial_angles(ode: Node<'_, '_>, chain: &[Hinge]) -> Result<Vec<f64>, MatodeError> {
    let mut initial = vec![0.0; chain.len()];
    let mut named = vec![false; chain.len()];
    if let Some(ic) = single(ode, "initialcondition", "ode")? {
        for j in children(ic, "joint") {
            let path = "ode/initialcondition/joint";
            let name = text_of(j, "name", path)?.unwrap_or_default();
            let k = chain.iter().position(|h| h.name == name).ok_or_else(|| {
                model_err(
                    format!("{path}/name"),
                    format!("no joint named {}", quoted(&name)),
                )
            })?;
            let path = format!("{path}[{}]", quote(&name));
            if std::mem::replace(&mut named[k], true) {
                return Err(model_err(path, "given twice"));
            }
            let angle = required(j, "angle", &path)?;
            if angle.abs() > MAX_INITIAL_ANGLE_RAD {
                return Err(model_err(
                    format!("{path}/angle"),
                    format!(
                        "{} must be in -{} ..= {} (rad)",
                        float(angle),
                        float(MAX_INITIAL_ANGLE_RAD),
                        float(MAX_INITIAL_ANGLE_RAD)
                    ),
                ));
            }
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
    Ok(initial)
}

/// The arm's segments and initial angles (degrees), from body-local
/// coordinates (every body unrotated): each segment runs from its joint's
/// anchor on its body to the next joint's anchor on it, or to the `tip`,
/// and its direction there is the zero of its angle, to which the
/// `initial` hinge angle (rad) is added.
pub(super) fn segments(
    bodies: &[Body],
    chain: &[Hinge],
    tip: [f64; 2],
    initial: &[f64],
) -> Result<(Vec<Segment>, Vec<f64>), MatodeError> {
    let n = chain.len();
    let mut segments = Vec::with_capacity(n);
    let mut angles_deg = Vec::with_capacity(n);
    let mut phi_parent = 0.0;
    for (i, h) in chain.iter().enumerate() {
        let proximal = h.child_point;
        let distal = if i + 1 < n {
            chain[i + 1].parent_point
        } else {
            tip
        };
        let d = [distal[0] - proximal[0], distal[1] - proximal[1]];
        segments.push(segment(&bodies[h.child], proximal, d)?);
        // Our angle convention: direction (sin phi, -cos phi).
        let phi = d[0].atan2(-d[1]);
        angles_deg.push(initial_angle_deg(phi - phi_parent + initial[i]));
        phi_parent = phi;
    }
    Ok((segments, angles_deg))
}

/// The segment of body `b` from its joint at `proximal` along `d` (to the
/// next joint or the tip): refuses a zero length and a centre of mass off
/// the segment's line or outside the segment, which the arm model cannot
/// represent.
fn segment(b: &Body, proximal: [f64; 2], d: [f64; 2]) -> Result<Segment, MatodeError> {
    let length = d[0].hypot(d[1]);
    let path = format!("ode/object/body[{}]", quote(&b.name));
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
            format!(
                "its centre of mass lies outside the segment (at {} of its length from its joint)",
                float(fraction)
            ),
        ));
    }
    Ok(Segment {
        name: b.name.clone(),
        length,
        mass: b.mass,
        inertia: b.inertia,
        com_fraction: fraction,
    })
}

/// A relative angle (rad) as the configuration's initial angle: wrapped
/// into (-pi, pi], its range, and read in degrees to 1e-9 degree, its unit.
fn initial_angle_deg(raw: f64) -> f64 {
    let theta =
        raw - std::f64::consts::TAU * ((raw - std::f64::consts::PI) / std::f64::consts::TAU).ceil();
    (theta.to_degrees() * 1e9).round() / 1e9
}
