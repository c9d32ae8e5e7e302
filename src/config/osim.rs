//! The arm as an OpenSim model (`.osim`, the XML of OpenSim 4.x), for the
//! tool most of the field's musculoskeletal work is done in: one `Body` per
//! segment, a `PinJoint` (a hinge about the z axis of its frames, the
//! normal to the plane of motion) from the ground to the upper arm and from
//! each segment to the next, gravity in the x-y plane, and nothing else
//! that acts (no muscles, actuators, contacts, damping or limits). The
//! bodies are laid out as the MJCF's are (src/config/mjcf.rs): each body's
//! frame has its origin at its proximal joint and its segment along its -y
//! axis, so that every coordinate at zero is the arm straight down, our
//! zero (docs/model.md section 2). A `PinJoint`'s coordinate is the
//! rotation of the child's frame relative to the parent's about +z, which
//! is our relative angle and sign, so a series' angles and torques carry
//! over as they are. The coordinates are named after the series' columns
//! (`theta1` ... `thetaN`), so that a motion file of `reach model export
//! --format mot` drives this model by name; their default values are the
//! configuration's initial posture.
//!
//! So that the model can be seen in OpenSim's GUI, each segment carries a
//! cylinder from its joint to the next (in an offset frame at the segment's
//! middle, a cylinder being centred on its frame and along its y axis), and
//! a `Marker` `fingertip` sits at the end of the last segment. Geometry and
//! markers have no mass in OpenSim: the bodies' `mass`, `mass_center` and
//! `inertia` are all the dynamics sees.

use super::xml::{joint_names, Xml};
use crate::config::Config;
use crate::sim::model::Arm;

/// The radius (m) of the segments' cylinders: drawn only, about a limb's
/// thickness at the scale of the paper arm (as the MJCF's capsules).
const SEGMENT_RADIUS: f64 = 0.02;

/// The characters OpenSim 4 refuses in a component's name (its
/// `ComponentPath` separators and wildcards, and white space).
const INVALID_NAME_CHARS: &[char] = &['\\', '/', '*', '+', ' ', '\t', '\n', '\r'];

/// The name of the coordinate of joint `i` (0-based): the series' column of
/// its angle.
pub fn coordinate_name(i: usize) -> String {
    format!("theta{}", i + 1)
}

/// Writes `config`'s arm and gravity as an OpenSim 4.x model.
///
/// # Errors
///
/// The arm's [`ParameterError`](crate::sim::ParameterError) as text, for an
/// invalid arm; a message for a load (which a model file cannot take
/// part-way through a run) and for a segment name OpenSim cannot take
/// (empty, `ground`, `.`, `..`, given twice, or with one of `\ / * +` or
/// white space),
/// naming the key.
pub fn export(config: &Config) -> Result<String, String> {
    if config.load.is_active() {
        return Err(
            "[load]: a load taken part-way through has no OpenSim counterpart; export without it"
                .into(),
        );
    }
    let arm = config.arm().map_err(|e| e.to_string())?;
    let segments = &arm.config().segments;
    for (i, s) in segments.iter().enumerate() {
        let name = &s.name;
        let clash = segments[..i].iter().any(|o| o.name == *name);
        // OpenSim 4 reads `.` and `..` in a component path as this and the
        // parent component, and refuses them as names.
        let dotted = name == "." || name == "..";
        if name.is_empty()
            || name == "ground"
            || dotted
            || name.contains(INVALID_NAME_CHARS)
            || clash
        {
            return Err(format!(
                "arm.segments[{i}].name = {}: an OpenSim body needs a name of its own, other \
                 than \"ground\", \".\" or \"..\", without white space or any of \\ / * +",
                crate::sim::param::quoted(name)
            ));
        }
    }
    let g = config.world.gravity;
    let mut x = Xml::new();
    x.raw("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
    x.comment(
        "The arm of tacit-reach as an OpenSim model (docs/model-files.md): SI units, angles in \
         rad; x forward, y up, z out of the plane of motion; each body's origin at its proximal \
         joint, its segment along its -y axis.",
    );
    x.open("OpenSimDocument", &[("Version", "40000")]);
    x.open("Model", &[("name", "tacit-reach-arm")]);
    x.leaf("gravity", &format!("{:?} {:?} 0", g[0], g[1]));
    bodies(&mut x, &arm);
    joints(&mut x, &arm);
    let n = arm.len();
    x.open("MarkerSet", &[("name", "markerset")]);
    x.open("objects", &[]);
    x.open("Marker", &[("name", "fingertip")]);
    x.leaf(
        "socket_parent_frame",
        &format!("/bodyset/{}", segments[n - 1].name),
    );
    x.leaf("location", &format!("0 {:?} 0", -arm.lengths()[n - 1]));
    x.close("Marker");
    x.close("objects");
    x.close("MarkerSet");
    x.close("Model");
    x.close("OpenSimDocument");
    Ok(x.finish())
}

/// The `BodySet`: each segment's mass, centre of mass and inertia, and its
/// cylinder (in an offset frame at the segment's middle).
fn bodies(x: &mut Xml, arm: &Arm) {
    x.open("BodySet", &[("name", "bodyset")]);
    x.open("objects", &[]);
    for (i, s) in arm.config().segments.iter().enumerate() {
        let (l, inertia, name) = (arm.lengths()[i], arm.inertias()[i], &s.name);
        x.open("Body", &[("name", name)]);
        x.leaf("mass", &format!("{:?}", arm.masses()[i]));
        let com = -(arm.com_fractions()[i] * l);
        x.leaf("mass_center", &format!("0 {com:?} 0"));
        // About the centre of mass, [Ixx Iyy Izz Ixy Ixz Iyz]: the paper's I
        // about every axis, as the ODE bodies have it (docs/model.md
        // section 2); only Izz acts on motion in the plane.
        x.leaf(
            "inertia",
            &format!("{inertia:?} {inertia:?} {inertia:?} 0 0 0"),
        );
        x.open("components", &[]);
        x.open(
            "PhysicalOffsetFrame",
            &[("name", &format!("{name}_geometry"))],
        );
        x.leaf("socket_parent", "..");
        x.leaf("translation", &format!("0 {:?} 0", -l / 2.0));
        x.leaf("orientation", "0 0 0");
        x.open("attached_geometry", &[]);
        x.open("Cylinder", &[("name", &format!("{name}_cylinder"))]);
        x.leaf("radius", &format!("{SEGMENT_RADIUS:?}"));
        x.leaf("half_height", &format!("{:?}", l / 2.0));
        x.close("Cylinder");
        x.close("attached_geometry");
        x.close("PhysicalOffsetFrame");
        x.close("components");
        x.close("Body");
    }
    x.close("objects");
    x.close("BodySet");
}

/// The `JointSet`: a `PinJoint` from the ground to the first segment and
/// from each segment to the next, its coordinate at the initial posture.
fn joints(x: &mut Xml, arm: &Arm) {
    let n = arm.len();
    let names = joint_names(n);
    let segments = &arm.config().segments;
    x.open("JointSet", &[("name", "jointset")]);
    x.open("objects", &[]);
    for i in 0..n {
        let (parent, parent_path, y) = if i == 0 {
            ("ground".to_string(), "/ground".to_string(), 0.0)
        } else {
            let p = &segments[i - 1].name;
            (p.clone(), format!("/bodyset/{p}"), -arm.lengths()[i - 1])
        };
        let child = &segments[i].name;
        x.open("PinJoint", &[("name", &names[i])]);
        x.leaf("socket_parent_frame", &format!("{parent}_offset"));
        x.leaf("socket_child_frame", &format!("{child}_offset"));
        x.open("coordinates", &[]);
        x.open("Coordinate", &[("name", &coordinate_name(i))]);
        x.leaf("motion_type", "rotational");
        x.leaf("default_value", &format!("{:?}", arm.initial_angles()[i]));
        x.leaf("default_speed_value", "0");
        // A turn either way: the range of the GUI's slider only, as the
        // coordinate is not clamped.
        let turn = std::f64::consts::TAU;
        x.leaf("range", &format!("{:?} {turn:?}", -turn));
        x.leaf("clamped", "false");
        x.leaf("locked", "false");
        x.close("Coordinate");
        x.close("coordinates");
        x.open("frames", &[]);
        for (frame, path, y) in [
            (&parent, &parent_path, y),
            (child, &format!("/bodyset/{child}"), 0.0),
        ] {
            x.open(
                "PhysicalOffsetFrame",
                &[("name", &format!("{frame}_offset"))],
            );
            x.leaf("socket_parent", path);
            let y = if y == 0.0 {
                "0".to_string()
            } else {
                format!("{y:?}")
            };
            x.leaf("translation", &format!("0 {y} 0"));
            x.leaf("orientation", "0 0 0");
            x.close("PhysicalOffsetFrame");
        }
        x.close("frames");
        x.close("PinJoint");
    }
    x.close("objects");
    x.close("JointSet");
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper arm's numbers, where OpenSim reads them: the scaled masses,
    /// the centres of mass at mid-segment below each body's origin, the
    /// inertias, each joint at the end of its parent, the initial posture.
    #[test]
    fn the_text_has_the_arm_s_numbers_in_opensim_s_elements() {
        let x = export(&Config::paper()).unwrap();
        assert!(x.contains("<gravity>0.0 -9.81 0</gravity>"));
        assert!(x.contains("<mass>0.579</mass>"));
        assert!(x.contains("<mass_center>0 -0.155 0</mass_center>"));
        assert!(x.contains("<inertia>0.0141 0.0141 0.0141 0 0 0</inertia>"));
        assert_eq!(x.matches("<PinJoint ").count(), 3);
        let elbow = x.find("<PinJoint name=\"elbow\">").unwrap();
        assert!(x[elbow..].contains(
            "<socket_parent>/bodyset/upper_arm</socket_parent>\n              <translation>0 -0.31 0</translation>"
        ));
        assert!(x[elbow..].contains("<Coordinate name=\"theta2\">"));
        assert!(x.contains(&format!(
            "<default_value>{:?}</default_value>",
            std::f64::consts::FRAC_PI_2
        )));
        assert!(x.contains(
            "<socket_parent_frame>/bodyset/hand</socket_parent_frame>\n          <location>0 -0.1 0</location>"
        ));
    }

    #[test]
    fn names_opensim_cannot_take_and_a_load_are_refused_naming_the_key() {
        for (i, bad) in [
            (0, "ground"),
            (1, "fore arm"),
            (2, "a/b"),
            (2, "forearm"),
            (1, ""),
        ] {
            let mut c = Config::paper();
            c.arm.segments[i].name = bad.into();
            let e = export(&c).unwrap_err();
            assert!(e.contains(&format!("arm.segments[{i}].name")), "{bad}: {e}");
        }
        let mut c = Config::paper();
        c.arm.segments[1].name = "a<b".into();
        assert!(export(&c).unwrap().contains("<Body name=\"a&lt;b\">"));
        let mut c = Config::paper();
        c.load.mass = 0.5;
        c.load.at = 30.0;
        assert!(export(&c).unwrap_err().contains("[load]"));
    }
}
