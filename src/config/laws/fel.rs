//! Feedback-error learning (Kawato & Gomi 1992): eq. (1)'s feedback u plus
//! an inverse model of the target's state learned online with u as its
//! error signal ([`crate::sim::control::FelController`]). It reads tacit
//! learning's gains, C as the learning rates, so that the two learners are
//! given the same numbers; `controller.integral` does not apply (u is the
//! teaching signal by the method's definition).

use crate::config::Config;
use crate::sim::control::{Controller, FelController};
use crate::sim::ParameterError;

use super::eq1::{self, A, B, C, K};
use super::law::{ControlLaw, GainAxis};

/// Feedback-error learning.
pub struct Fel;

impl ControlLaw for Fel {
    fn name(&self) -> &'static str {
        "fel"
    }

    fn label(&self) -> &'static str {
        "FEL"
    }

    fn title(&self) -> &'static str {
        "feedback-error learning"
    }

    fn summary(&self) -> &'static str {
        "feedback-error learning: PD plus an inverse model learned from the feedback (C the rates)"
    }

    fn keys(&self) -> &'static [&'static str] {
        &[
            "controller.k",
            "controller.a",
            "controller.b",
            "controller.c",
            "controller.neutral_deg",
        ]
    }

    /// C, its learning rates; PD checks the rest.
    fn validate(&self, config: &Config) -> Result<(), ParameterError> {
        eq1::check_per_joint(config, "c", &config.controller.c)
    }

    fn controller(&self, config: &Config) -> Box<dyn Controller> {
        Box::new(FelController::new(config.gains()))
    }

    fn axes(&self) -> &'static [GainAxis] {
        &[K, A, B, C]
    }
}
