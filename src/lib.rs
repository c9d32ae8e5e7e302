//! Reference replication of Hayashibe & Shimoda, "Emergence of Motor Synergy in
//! Vertical Reaching Task via Tacit Learning": a 3-joint planar arm simulated in
//! the Open Dynamics Engine learns to track a vertical target by tacit learning.
//!
//! The pieces are kept apart so that each can be swapped: the [`model`] of the
//! arm, the [`kinematics`] a controller may know, the [`control`]lers, the
//! [`target`] task, the physics [`engine`]s, the fixed-step [`driver`], the
//! [`metrics`] taken while running, the [`config`]uration, the
//! [`experiment`] that ties them together for the command line, and the
//! cross-validation ([`xval`]) of the pure-Rust rigid engine against ODE.
//! Batch work: parameter [`sweep`]s and the [`calibrate`]d gains. The results:
//! the time [`series`] read back, the [`claims`] measured and judged, the
//! [`figures`] and the [`report`].

// Numeric code indexes parallel per-joint arrays; index loops say so plainly.
#![allow(clippy::needless_range_loop)]

pub mod calibrate;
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
pub mod sweep;
pub mod target;
pub mod xval;
