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

use std::fmt::Write as _;

use crate::config::Config;

/// Writes `config`'s arm, gravity and physics step as MJCF.
///
/// # Errors
///
/// The arm's [`ParameterError`](crate::sim::ParameterError) as text, for an
/// invalid arm; a message for a load (which MJCF cannot take part-way
/// through a run).
pub fn export(config: &Config) -> Result<String, String> {
    if config.load.is_active() {
        return Err(
            "[load]: a load taken part-way through has no MJCF counterpart; export without it"
                .into(),
        );
    }
    let arm = config.arm().map_err(|e| e.to_string())?;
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
    let _ = writeln!(w, "  <compiler angle=\"radian\"/>");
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
    }
    for i in (0..n).rev() {
        let _ = writeln!(w, "{}</body>", "  ".repeat(i + 2));
    }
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
