//! A [`Config`]'s arm, world and time grid written as a MatODE/odesim
//! model file (the format of the parent module).

use std::fmt::Write as _;

use super::MatodeError;
use crate::config::Config;
use crate::sim::engine::Stepper;

/// The joint names an export gives an arm of `n` segments.
fn joint_names(n: usize) -> Vec<String> {
    if n == 3 {
        ["shoulder", "elbow", "wrist"].map(String::from).to_vec()
    } else {
        (1..=n).map(|i| format!("joint{i}")).collect()
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes `config`'s arm, world and time grid as a model file: every body
/// unrotated in the straight-down posture (hinge angle zero), its virtual
/// origin at its joint, the initial posture as the initial condition.
/// Numbers are printed in the shortest form that reads back to the same
/// double.
///
/// # Errors
///
/// [`MatodeError::Export`] for a configuration odesim cannot express (the
/// quick-step solver; a load; segment names a file cannot tell apart; an
/// invalid arm).
pub fn export(config: &Config) -> Result<String, MatodeError> {
    if config.world.stepper == Stepper::Quick {
        return Err(MatodeError::Export(
            "world.stepper = \"quick\": odesim always steps with dWorldStep".into(),
        ));
    }
    if config.load.is_active() {
        return Err(MatodeError::Export(
            "[load]: a load taken part-way through has no odesim counterpart; export without it"
                .into(),
        ));
    }
    let arm = config
        .arm()
        .map_err(|e| MatodeError::Export(e.to_string()))?;
    let n = arm.len();
    // Names the file's readers can tell apart from the world and each other.
    for (i, s) in arm.config().segments.iter().enumerate() {
        let name = &s.name;
        let clash = arm.config().segments[..i].iter().any(|o| o.name == *name);
        if name.is_empty() || name == "world" || name.trim() != name || clash {
            return Err(MatodeError::Export(format!(
                "arm.segments[{i}].name = {name:?}: a body needs a name of its own, other than \
                 \"world\", without leading or trailing spaces"
            )));
        }
    }
    let names = joint_names(n);
    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        w,
        "<!-- The arm of tacit-reach as an odesim/MatODE model (docs/model-files.md). -->"
    );
    let _ = writeln!(w, "<ode>");
    let _ = writeln!(w, "  <steptime>{:?}</steptime>", config.sim.control_period);
    let _ = writeln!(
        w,
        "  <subsamplingfactor>{}</subsamplingfactor>",
        config.sim.substeps
    );
    let _ = writeln!(w, "  <gravityX>{:?}</gravityX>", config.world.gravity[0]);
    let _ = writeln!(w, "  <gravityY>{:?}</gravityY>", config.world.gravity[1]);
    let _ = writeln!(w, "  <gravityZ>0.0</gravityZ>");
    let _ = writeln!(w, "  <globalERP>{:?}</globalERP>", config.world.erp);
    let _ = writeln!(w, "  <globalCFM>{:?}</globalCFM>", config.world.cfm);
    let _ = writeln!(w, "  <object name=\"arm\">");
    for i in 0..n {
        let name = escape(&arm.config().segments[i].name);
        let inertia = arm.inertias()[i];
        let _ = writeln!(w, "    <body name=\"{name}\">");
        let _ = writeln!(w, "      <mass>{:?}</mass>", arm.masses()[i]);
        let _ = writeln!(
            w,
            "      <IXX>{inertia:?}</IXX><IYY>{inertia:?}</IYY><IZZ>{inertia:?}</IZZ>"
        );
        let _ = writeln!(
            w,
            "      <CMX>0.0</CMX><CMY>{:?}</CMY><CMZ>0.0</CMZ>",
            -(arm.com_fractions()[i] * arm.lengths()[i])
        );
        let _ = writeln!(w, "    </body>");
    }
    for i in 0..n {
        let (parent, py) = if i == 0 {
            ("world".to_string(), 0.0)
        } else {
            (
                escape(&arm.config().segments[i - 1].name),
                -arm.lengths()[i - 1],
            )
        };
        let child = escape(&arm.config().segments[i].name);
        let _ = writeln!(w, "    <joint type=\"hinge\" name=\"{}\">", names[i]);
        let _ = writeln!(
            w,
            "      <anchor1><body>{parent}</body><x>0.0</x><y>{py:?}</y><z>0.0</z></anchor1>"
        );
        let _ = writeln!(
            w,
            "      <anchor2><body>{child}</body><x>0.0</x><y>0.0</y><z>0.0</z></anchor2>"
        );
        let _ = writeln!(
            w,
            "      <axisX>0.0</axisX><axisY>0.0</axisY><axisZ>1.0</axisZ>"
        );
        let _ = writeln!(
            w,
            "      <motor><type>torque</type><lineardamping>0.0</lineardamping></motor>"
        );
        let _ = writeln!(w, "    </joint>");
    }
    let last = escape(&arm.config().segments[n - 1].name);
    let _ = writeln!(
        w,
        "    <tip><body>{last}</body><x>0.0</x><y>{:?}</y><z>0.0</z></tip>",
        -arm.lengths()[n - 1]
    );
    let _ = writeln!(w, "  </object>");
    let _ = writeln!(w, "  <initialcondition>");
    for i in 0..n {
        // ODE's sign: body 1 (the parent) relative to body 2 (the child).
        let _ = writeln!(
            w,
            "    <joint><name>{}</name><angle>{:?}</angle></joint>",
            names[i],
            -arm.initial_angles()[i]
        );
    }
    let _ = writeln!(w, "  </initialcondition>");
    let _ = writeln!(w, "</ode>");
    Ok(x)
}
