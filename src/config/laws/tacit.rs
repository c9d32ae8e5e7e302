//! Tacit learning: the paper's eq. (1) with its integral term,
//! tau = u + C integral(u dt) with u PD's torque (the `feedback` reading of
//! `controller.integral`, docs/model.md section 2) or the literal
//! tau = u + C integral(tau dt) (`output`).

use crate::config::Config;
use crate::sim::batched::Eq1Lane;
use crate::sim::control::{Controller, TacitController};
use crate::sim::ParameterError;

use super::eq1::{self, A, B, C, K};
use super::law::{ControlLaw, GainAxis};

/// Tacit learning (eq. 1 with the integral term).
pub struct Tacit;

impl ControlLaw for Tacit {
    fn name(&self) -> &'static str {
        "tacit"
    }

    fn label(&self) -> &'static str {
        "tacit"
    }

    fn title(&self) -> &'static str {
        "tacit learning"
    }

    fn summary(&self) -> &'static str {
        "tacit learning: eq. (1) with the integral term"
    }

    fn keys(&self) -> &'static [&'static str] {
        &[
            "controller.k",
            "controller.a",
            "controller.b",
            "controller.c",
            "controller.neutral_deg",
            "controller.integral",
        ]
    }

    /// C, the one gain PD does not read; PD checks the rest.
    fn validate(&self, config: &Config) -> Result<(), ParameterError> {
        eq1::check_per_joint(config, "c", &config.controller.c)
    }

    fn controller(&self, config: &Config) -> Box<dyn Controller> {
        Box::new(TacitController::tacit(
            config.gains(),
            config.controller.integral,
        ))
    }

    fn lanes(&self, config: &Config) -> Option<Eq1Lane> {
        Some(Eq1Lane {
            gains: config.gains(),
            integral: Some(config.controller.integral),
        })
    }

    fn axes(&self) -> &'static [GainAxis] {
        &[K, A, B, C]
    }
}
