//! Studies: what runs simulations to answer a question about a
//! configuration, built from [`crate::experiment::run`] and judged with
//! [`crate::analysis`]'s pure functions. One configuration's PD and tacit
//! runs recorded and judged ([`evaluation`]); whether its result can be
//! trusted ([`assess`]: convergence, engine agreement, robustness); the
//! engines compared sample by sample ([`xval`]); and the experiments beyond
//! the paper ([`extended`]: the mechanism, a load, lesions, speed); and a
//! set of runs whose series appear together or not at all ([`pending`],
//! `reach replicate`'s). Writing their reports is [`crate::report`]'s.

pub mod assess;
pub mod evaluation;
pub mod extended;
pub mod pending;
pub mod xval;
