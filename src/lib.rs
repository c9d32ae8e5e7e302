//! Reference replication of Hayashibe & Shimoda, "Emergence of Motor Synergy in
//! Vertical Reaching Task via Tacit Learning": a 3-joint planar arm simulated in
//! the Open Dynamics Engine learns to track a vertical target by tacit learning.
//!
//! The pieces are kept apart so that each can be swapped: the [`model`] of the
//! arm, the [`kinematics`] a controller may know, the [`control`]lers, the
//! [`target`] task, the physics [`engine`]s, the fixed-step [`driver`], the
//! [`metrics`] taken while running, the [`config`]uration, and the
//! [`experiment`] that ties them together for the command line. The results:
//! the time [`series`] read back, the [`claims`] measured and judged, the
//! [`figures`] and the [`report`].

// Numeric code indexes parallel per-joint arrays; index loops say so plainly.
#![allow(clippy::needless_range_loop)]

pub mod claims;
pub mod config;
pub mod control;
pub mod driver;
pub mod engine;
pub mod experiment;
pub mod figures;
pub mod kinematics;
pub mod metrics;
pub mod model;
pub mod ode;
pub mod output;
pub mod report;
pub mod series;
pub mod target;
