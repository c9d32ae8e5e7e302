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

use std::fmt::Write as _;

use crate::config::Config;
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

/// Writes `config`'s arm, gravity and physics step as MJCF.
///
/// # Errors
///
/// The arm's [`ParameterError`](crate::sim::ParameterError) as text, for an
/// invalid arm; a message for a load (which MJCF cannot take part-way
/// through a run) and for a segment named `target` (the target's body).
pub fn export(config: &Config) -> Result<String, String> {
    if config.load.is_active() {
        return Err(
            "[load]: a load taken part-way through has no MJCF counterpart; export without it"
                .into(),
        );
    }
    let arm = config.arm().map_err(|e| e.to_string())?;
    if let Some(i) = arm
        .config()
        .segments
        .iter()
        .position(|s| s.name == "target")
    {
        return Err(format!(
            "arm.segments[{i}].name = \"target\": the MJCF's mocap body of the target has that name"
        ));
    }
    let n = arm.len();
    let names: Vec<String> = if n == 3 {
        ["shoulder", "elbow", "wrist"].map(String::from).to_vec()
    } else {
        (1..=n).map(|i| format!("joint{i}")).collect()
    };
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('"', "&quot;")
    };
    let h = config.timing().physics_step();
    let g = config.world.gravity;
    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(
        w,
        "<!-- The arm of tacit-reach as a MuJoCo model (docs/model-files.md). -->"
    );
    let _ = writeln!(w, "<mujoco model=\"tacit-reach-arm\">");
    let _ = writeln!(
        w,
        "  <!-- The bodies' masses and inertias are their inertial elements, never the geoms'. -->"
    );
    let _ = writeln!(
        w,
        "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>"
    );
    let _ = writeln!(
        w,
        "  <option timestep=\"{h:?}\" gravity=\"{:?} {:?} 0\" integrator=\"Euler\">",
        g[0], g[1]
    );
    let _ = writeln!(w, "    <flag contact=\"disable\"/>");
    let _ = writeln!(w, "  </option>");
    let _ = writeln!(w, "  <worldbody>");
    for i in 0..n {
        let indent = "  ".repeat(i + 2);
        let y = if i == 0 { 0.0 } else { -arm.lengths()[i - 1] };
        let inertia = arm.inertias()[i];
        let _ = writeln!(
            w,
            "{indent}<body name=\"{}\" pos=\"0 {y:?} 0\">",
            esc(&arm.config().segments[i].name)
        );
        let _ = writeln!(
            w,
            "{indent}  <joint name=\"{}\" type=\"hinge\" axis=\"0 0 1\" pos=\"0 0 0\" damping=\"0\" armature=\"0\" frictionloss=\"0\"/>",
            names[i]
        );
        let _ = writeln!(
            w,
            "{indent}  <inertial pos=\"0 {:?} 0\" mass=\"{:?}\" diaginertia=\"{inertia:?} {inertia:?} {inertia:?}\"/>",
            -(arm.com_fractions()[i] * arm.lengths()[i]),
            arm.masses()[i]
        );
        let _ = writeln!(
            w,
            "{indent}  <geom name=\"{}\" type=\"capsule\" fromto=\"0 0 0 0 {:?} 0\" size=\"{SEGMENT_RADIUS:?}\" mass=\"0\" contype=\"0\" conaffinity=\"0\" rgba=\"0.75 0.75 0.75 1\"/>",
            esc(&arm.config().segments[i].name),
            -arm.lengths()[i]
        );
    }
    let _ = writeln!(
        w,
        "{}<site name=\"fingertip\" pos=\"0 {:?} 0\" size=\"{SITE_SIZE:?}\" rgba=\"0.1 0.3 0.9 1\"/>",
        "  ".repeat(n + 2),
        -arm.lengths()[n - 1]
    );
    for i in (0..n).rev() {
        let _ = writeln!(w, "{}</body>", "  ".repeat(i + 2));
    }
    let r = config.target.position(0.0);
    let _ = writeln!(
        w,
        "    <!-- The target where it is at t = 0; a mocap body, which MuJoCo does not move: nothing in this file drives it (set data.mocap_pos to show the task's motion). -->"
    );
    let _ = writeln!(
        w,
        "    <body name=\"target\" mocap=\"true\" pos=\"{:?} {:?} 0\">",
        r[0], r[1]
    );
    let _ = writeln!(
        w,
        "      <geom name=\"target\" type=\"sphere\" size=\"{TARGET_RADIUS:?}\" mass=\"0\" contype=\"0\" conaffinity=\"0\" rgba=\"0.9 0.2 0.2 0.6\"/>"
    );
    let _ = writeln!(w, "    </body>");
    let _ = writeln!(
        w,
        "    <light name=\"above\" directional=\"true\" pos=\"0 0 1\" dir=\"0 0 -1\"/>"
    );
    // From above, image right +x and up +y (gravity down the picture), far
    // enough for the fovy of 45 degrees to take in the arm's whole reach.
    let reach: f64 = arm.lengths().iter().sum();
    let _ = writeln!(
        w,
        "    <camera name=\"plane\" pos=\"0 0 {:.2}\" xyaxes=\"1 0 0 0 1 0\" fovy=\"45\"/>",
        2.6 * reach
    );
    let _ = writeln!(w, "  </worldbody>");
    let _ = writeln!(w, "  <actuator>");
    for name in &names {
        let _ = writeln!(
            w,
            "    <motor name=\"{name}\" joint=\"{name}\" gear=\"1\" ctrllimited=\"false\"/>"
        );
    }
    let _ = writeln!(w, "  </actuator>");
    let qpos: Vec<String> = arm
        .initial_angles()
        .iter()
        .map(|a| format!("{a:?}"))
        .collect();
    let _ = writeln!(w, "  <keyframe>");
    let _ = writeln!(w, "    <key name=\"initial\" qpos=\"{}\"/>", qpos.join(" "));
    let _ = writeln!(w, "  </keyframe>");
    let _ = writeln!(w, "</mujoco>");
    Ok(x)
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
