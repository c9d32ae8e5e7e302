//! The arm as a MuJoCo model (MJCF XML), for the simulator most of this
//! field would pick: one body per segment nested from the shoulder, a hinge
//! about z at each joint, the inertia about the centre of mass, gravity in
//! the x-y plane, MuJoCo's semi-implicit Euler at the physics step
//! (`sim.control_period / sim.substeps`) and contacts off, with no damping,
//! armature or friction; a torque motor (gear 1, unlimited) per joint. The
//! bodies are laid out straight down (qpos = 0 is every angle zero, our
//! convention: docs/model.md section 2), and the keyframe `initial` holds
//! the configuration's initial posture. MuJoCo's hinge angle of a child
//! relative to its parent about +z is ours, so a series' angles and
//! torques replay as they are (tests/model_files.rs, `make test` where
//! MuJoCo installs).
//!
//! So that the model can be seen (`python -m mujoco.viewer --mjcf FILE`),
//! each segment has a capsule from its joint to the next joint (the last
//! to the fingertip), the fingertip a site `fingertip`, the target a mocap
//! body `target` (a sphere at the target's position at t = 0; nothing in
//! the file moves it), a light and a camera `plane` look down on the x-y
//! plane.
//! None of them takes part in the dynamics: the geoms collide with nothing
//! and have no mass, and `inertiafromgeom="false"` keeps every body's
//! explicit `inertial`; a mocap body adds no degree of freedom, so qpos,
//! qvel and ctrl are the joints, shoulder outwards.

use super::xml::{joint_names, Xml};
use crate::config::Config;
use crate::sim::model::Arm;
use crate::sim::target::Target;

/// The radius (m) of the segments' capsules: drawn only, about a limb's
/// thickness at the scale of the paper arm.
const SEGMENT_RADIUS: f64 = 0.02;
/// The radius (m) of the fingertip site's sphere: just wider than the
/// capsules, so that it shows.
const SITE_SIZE: f64 = 0.025;
/// The radius (m) of the target's sphere, drawn translucent: wider again,
/// so that it shows where it overlaps a segment (as it does at t = 0 in
/// the paper's posture, on the forearm).
const TARGET_RADIUS: f64 = 0.03;

/// The names a segment (a body and its geom) may not take: MuJoCo's world
/// body, and the bodies and geoms this export adds (the target's mocap
/// body and geom, the floor). MuJoCo refuses a name given twice within one
/// kind of element ("repeated name"); the fingertip's site and the light
/// are of other kinds, and do not clash.
const MJCF_RESERVED: &[&str] = &["world", "target", "plane"];

/// Writes `config`'s arm, gravity and physics step as MJCF.
///
/// # Errors
///
/// The arm's [`ParameterError`](crate::sim::ParameterError) as text, for an
/// invalid arm; a message for a load (which MJCF cannot take part-way
/// through a run) and for segment names MuJoCo would refuse (given twice,
/// or one of the reserved names: `world`, `target`, ...), naming the key.
pub fn export(config: &Config) -> Result<String, String> {
    if config.load.is_active() {
        return Err(
            "[load]: a load taken part-way through has no MJCF counterpart; export without it"
                .into(),
        );
    }
    let arm = config.arm().map_err(|e| e.to_string())?;
    let segment_names: Vec<&str> = arm
        .config()
        .segments
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    super::xml::check_segment_names(&segment_names, MJCF_RESERVED, "MJCF")?;
    let names = joint_names(arm.len());
    let h = config.timing().physics_step();
    let g = config.world.gravity;
    let mut x = Xml::new();
    x.comment("The arm of tacit-reach as a MuJoCo model (docs/model-files.md).");
    x.open("mujoco", &[("model", "tacit-reach-arm")]);
    x.comment("The bodies' masses and inertias are their inertial elements, never the geoms'.");
    x.empty(
        "compiler",
        &[("angle", "radian"), ("inertiafromgeom", "false")],
    );
    x.open(
        "option",
        &[
            ("timestep", &format!("{h:?}")),
            ("gravity", &format!("{:?} {:?} 0", g[0], g[1])),
            ("integrator", "Euler"),
        ],
    );
    x.empty("flag", &[("contact", "disable")]);
    x.close("option");
    x.open("worldbody", &[]);
    segments(&mut x, &arm, &names);
    target_light_and_camera(&mut x, config, &arm);
    x.close("worldbody");
    x.open("actuator", &[]);
    for name in &names {
        x.empty(
            "motor",
            &[
                ("name", name),
                ("joint", name),
                ("gear", "1"),
                ("ctrllimited", "false"),
            ],
        );
    }
    x.close("actuator");
    let qpos: Vec<String> = arm
        .initial_angles()
        .iter()
        .map(|a| format!("{a:?}"))
        .collect();
    x.open("keyframe", &[]);
    x.empty("key", &[("name", "initial"), ("qpos", &qpos.join(" "))]);
    x.close("keyframe");
    x.close("mujoco");
    Ok(x.finish())
}

/// The segments' bodies, nested from the shoulder: each a hinge, its
/// inertial and its capsule; the fingertip site in the last.
fn segments(x: &mut Xml, arm: &Arm, names: &[String]) {
    let n = arm.len();
    for (i, s) in arm.config().segments.iter().enumerate() {
        let y = if i == 0 { 0.0 } else { -arm.lengths()[i - 1] };
        let inertia = arm.inertias()[i];
        x.open("body", &[("name", &s.name), ("pos", &format!("0 {y:?} 0"))]);
        x.empty(
            "joint",
            &[
                ("name", &names[i]),
                ("type", "hinge"),
                ("axis", "0 0 1"),
                ("pos", "0 0 0"),
                ("damping", "0"),
                ("armature", "0"),
                ("frictionloss", "0"),
            ],
        );
        let com = -(arm.com_fractions()[i] * arm.lengths()[i]);
        x.empty(
            "inertial",
            &[
                ("pos", &format!("0 {com:?} 0")),
                ("mass", &format!("{:?}", arm.masses()[i])),
                (
                    "diaginertia",
                    &format!("{inertia:?} {inertia:?} {inertia:?}"),
                ),
            ],
        );
        x.empty(
            "geom",
            &[
                ("name", &s.name),
                ("type", "capsule"),
                ("fromto", &format!("0 0 0 0 {:?} 0", -arm.lengths()[i])),
                ("size", &format!("{SEGMENT_RADIUS:?}")),
                ("mass", "0"),
                ("contype", "0"),
                ("conaffinity", "0"),
                ("rgba", "0.75 0.75 0.75 1"),
            ],
        );
    }
    x.empty(
        "site",
        &[
            ("name", "fingertip"),
            ("pos", &format!("0 {:?} 0", -arm.lengths()[n - 1])),
            ("size", &format!("{SITE_SIZE:?}")),
            ("rgba", "0.1 0.3 0.9 1"),
        ],
    );
    for _ in 0..n {
        x.close("body");
    }
}

/// The target's mocap body where it is at t = 0, a light, and the camera
/// `plane` looking down on the plane of motion.
fn target_light_and_camera(x: &mut Xml, config: &Config, arm: &Arm) {
    let r = config.target.position(0.0);
    x.comment(
        "The target where it is at t = 0; a mocap body, which MuJoCo does not move: nothing in \
         this file drives it (set data.mocap_pos to show the task's motion).",
    );
    x.open(
        "body",
        &[
            ("name", "target"),
            ("mocap", "true"),
            ("pos", &format!("{:?} {:?} 0", r[0], r[1])),
        ],
    );
    x.empty(
        "geom",
        &[
            ("name", "target"),
            ("type", "sphere"),
            ("size", &format!("{TARGET_RADIUS:?}")),
            ("mass", "0"),
            ("contype", "0"),
            ("conaffinity", "0"),
            ("rgba", "0.9 0.2 0.2 0.6"),
        ],
    );
    x.close("body");
    x.empty(
        "light",
        &[
            ("name", "above"),
            ("directional", "true"),
            ("pos", "0 0 1"),
            ("dir", "0 0 -1"),
        ],
    );
    // From above, image right +x and up +y (gravity down the picture), far
    // enough for the fovy of 45 degrees to take in the arm's whole reach.
    let reach: f64 = arm.lengths().iter().sum();
    x.empty(
        "camera",
        &[
            ("name", "plane"),
            ("pos", &format!("0 0 {:.2}", 2.6 * reach)),
            ("xyaxes", "1 0 0 0 1 0"),
            ("fovy", "45"),
        ],
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drawn parts: a capsule per segment from its joint to the next
    /// (the last to the fingertip), the fingertip site at the end of the
    /// last segment, the target a mocap sphere at r(0) = the centre; none
    /// with contacts or mass, and the inertia never taken from them.
    #[test]
    fn the_text_has_the_capsules_the_site_and_the_mocap_target() {
        let x = export(&Config::paper()).unwrap();
        assert!(x.contains("<compiler angle=\"radian\" inertiafromgeom=\"false\"/>"));
        for (name, l) in [("upper_arm", 0.31), ("forearm", 0.27), ("hand", 0.1)] {
            let end = -l;
            let capsule = format!(
                "<geom name=\"{name}\" type=\"capsule\" fromto=\"0 0 0 0 {end:?} 0\" size=\"0.02\" mass=\"0\" contype=\"0\" conaffinity=\"0\""
            );
            assert!(x.contains(&capsule), "{capsule}\n{x}");
        }
        assert_eq!(x.matches("type=\"capsule\"").count(), 3);
        // The site inside the hand's body, after its capsule.
        let hand = x.find("<body name=\"hand\"").unwrap();
        let site = x.find("<site name=\"fingertip\" pos=\"0 -0.1 0\"").unwrap();
        assert!(site > hand && site < x.find("</body>").unwrap());
        let target = x
            .find("<body name=\"target\" mocap=\"true\" pos=\"0.3 -0.3 0\">")
            .unwrap();
        assert!(target > x.rfind("</body>\n    <!--").unwrap());
        assert!(x[target..].starts_with(
            "<body name=\"target\" mocap=\"true\" pos=\"0.3 -0.3 0\">\n      <geom name=\"target\" type=\"sphere\" size=\"0.03\" mass=\"0\" contype=\"0\" conaffinity=\"0\""
        ));
        assert_eq!(x.matches("<geom ").count(), 4);
        assert!(x.contains("nothing in this file drives it"));
        // The target's centre and its phase at t = 0 are the configuration's.
        let mut c = Config::paper();
        c.target.center = [0.25, -0.4];
        assert!(export(&c)
            .unwrap()
            .contains("<body name=\"target\" mocap=\"true\" pos=\"0.25 -0.4 0\">"));
        c.arm.segments[1].name = "target".into();
        assert!(export(&c).unwrap_err().contains("arm.segments[1].name"));
    }
}
