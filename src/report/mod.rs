//! Every report, rendered and written; none judged here (judging is
//! [`crate::analysis`]'s): a replication's claims, figures, report.md and
//! verdict.md ([`mod@replication`], drawn by [`claims_md`], [`figures`],
//! [`markdown`] and [`verdict_md`]); the assessment ([`assessment_md`]);
//! the fidelity study's files ([`mod@fidelity`]); the extended experiments'
//! files ([`mod@extended`]); and `reach plot`'s figures ([`plots`]).
//! Numbers are printed by [`mod@format`].

pub mod assessment_md;
pub mod claims_md;
pub mod credibility_md;
pub mod extended;
pub mod fidelity;
mod fidelity_choice;
mod fidelity_map;
pub mod figures;
pub mod format;
pub mod markdown;
pub mod optimal;
pub mod plots;
pub mod provenance;
pub mod replicated;
pub mod replication;
#[cfg(test)]
mod tests;
pub mod verdict_md;

pub use plots::{compared_prefix, plot_compared, plot_series, run_stem};
pub use replicated::{claims_stem, ReplicationReport};
pub use replication::{write_replication, ReportError, WriteError};
