//! A [`Config`]'s arm, world and time grid written as a MatODE/odesim
//! model file (the format of the parent module).

use super::MatodeError;
use crate::config::xml::{joint_names, Xml};
use crate::config::Config;
use crate::sim::engine::Stepper;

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
                "arm.segments[{i}].name = {}: a body needs a name of its own, other than \
                 \"world\", without leading or trailing spaces",
                crate::sim::param::quoted(name)
            )));
        }
    }
    let names = joint_names(n);
    let f = |v: f64| format!("{v:?}");
    let w = &config.world;
    let mut x = Xml::new();
    x.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    x.comment("The arm of tacit-reach as an odesim/MatODE model (docs/model-files.md).");
    x.open("ode", &[]);
    x.leaf("steptime", &f(config.sim.control_period));
    x.leaf("subsamplingfactor", &config.sim.substeps.to_string());
    x.leaf("gravityX", &f(w.gravity[0]));
    x.leaf("gravityY", &f(w.gravity[1]));
    x.leaf("gravityZ", "0.0");
    x.leaf("globalERP", &f(w.erp));
    x.leaf("globalCFM", &f(w.cfm));
    x.open("object", &[("name", "arm")]);
    let segments = &arm.config().segments;
    for (i, s) in segments.iter().enumerate() {
        let inertia = f(arm.inertias()[i]);
        x.open("body", &[("name", &s.name)]);
        x.leaf("mass", &f(arm.masses()[i]));
        x.leaves(&[("IXX", &inertia), ("IYY", &inertia), ("IZZ", &inertia)]);
        let cmy = f(-(arm.com_fractions()[i] * arm.lengths()[i]));
        x.leaves(&[("CMX", "0.0"), ("CMY", &cmy), ("CMZ", "0.0")]);
        x.close("body");
    }
    for i in 0..n {
        let (parent, py) = if i == 0 {
            ("world", 0.0)
        } else {
            (segments[i - 1].name.as_str(), -arm.lengths()[i - 1])
        };
        x.open("joint", &[("type", "hinge"), ("name", &names[i])]);
        let py = f(py);
        let anchor = |body| [("body", body), ("x", "0.0"), ("y", &py), ("z", "0.0")];
        x.group("anchor1", &anchor(parent));
        let here = [
            ("body", segments[i].name.as_str()),
            ("x", "0.0"),
            ("y", "0.0"),
            ("z", "0.0"),
        ];
        x.group("anchor2", &here);
        x.leaves(&[("axisX", "0.0"), ("axisY", "0.0"), ("axisZ", "1.0")]);
        x.group("motor", &[("type", "torque"), ("lineardamping", "0.0")]);
        x.close("joint");
    }
    let tip_y = f(-arm.lengths()[n - 1]);
    let last = segments[n - 1].name.as_str();
    x.group(
        "tip",
        &[("body", last), ("x", "0.0"), ("y", &tip_y), ("z", "0.0")],
    );
    x.close("object");
    x.open("initialcondition", &[]);
    for i in 0..n {
        // ODE's sign: body 1 (the parent) relative to body 2 (the child).
        let angle = f(-arm.initial_angles()[i]);
        x.group("joint", &[("name", &names[i]), ("angle", &angle)]);
    }
    x.close("initialcondition");
    x.close("ode");
    Ok(x.finish())
}
