//! PD control: the paper's eq. (1) without its integral term,
//! tau = -J^T(theta) k dx - A (theta - theta_n) - B thetadot: the baseline
//! tacit learning is compared against.

use crate::config::Config;
use crate::sim::batched::Eq1Lane;
use crate::sim::control::{Controller, TacitController};
use crate::sim::ParameterError;

use super::eq1::{self, A, B, K};
use super::law::{ControlLaw, GainAxis};

/// PD control (eq. 1 without the integral term).
pub struct Pd;

impl ControlLaw for Pd {
    fn name(&self) -> &'static str {
        "pd"
    }

    fn label(&self) -> &'static str {
        "PD"
    }

    fn summary(&self) -> &'static str {
        "PD control: eq. (1) without the integral term"
    }

    fn keys(&self) -> &'static [&'static str] {
        &[
            "controller.k",
            "controller.a",
            "controller.b",
            "controller.neutral_deg",
        ]
    }

    fn validate(&self, config: &Config) -> Result<(), ParameterError> {
        eq1::check_feedback_gains(config)
    }

    fn controller(&self, config: &Config) -> Box<dyn Controller> {
        Box::new(TacitController::pd(config.gains()))
    }

    fn lanes(&self, config: &Config) -> Option<Eq1Lane> {
        Some(Eq1Lane {
            gains: config.gains(),
            integral: None,
        })
    }

    fn axes(&self) -> &'static [GainAxis] {
        &[K, A, B]
    }
}
