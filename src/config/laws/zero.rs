//! A toy law for the tests of the registry (feature `toy-law`): no torque
//! at all, so that the arm hangs under gravity. It reads no key, has no
//! form in the lanes and nothing to search: the least a law can be.

use crate::config::Config;
use crate::sim::control::{Controller, Observation};
use crate::sim::kinematics::Kinematics;

use super::law::ControlLaw;

/// Zero torque on every joint.
pub struct Zero;

/// The controller of [`Zero`].
struct ZeroTorque;

impl Controller for ZeroTorque {
    fn torque(&mut self, _: &Observation<'_>, _: &Kinematics, _: f64, tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

impl ControlLaw for Zero {
    fn name(&self) -> &'static str {
        "zero"
    }

    fn label(&self) -> &'static str {
        "zero"
    }

    fn summary(&self) -> &'static str {
        "zero torque (a toy law of the tests)"
    }

    fn keys(&self) -> &'static [&'static str] {
        &[]
    }

    fn controller(&self, _: &Config) -> Box<dyn Controller> {
        Box::new(ZeroTorque)
    }
}
