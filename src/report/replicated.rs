//! What a replication's reports are made from ([`ReplicationReport`]), and
//! the names of its claims files ([`claims_stem`]).

use super::provenance::Provenance;
use crate::analysis::verdict::VerdictColumn;
use crate::analysis::JudgedRuns;
use crate::config::laws::{Law, Lineup};
use crate::config::Config;
use crate::experiment::TableRow;
use crate::sim::series::Series;
use crate::study::assess::Assessment;

/// What a replication's reports are made from: its configuration and
/// lineup, the first engine's series and Table I, each learner judged
/// against the baseline and its verdict column, the assessment, and the
/// provenance report.md ends with.
pub struct ReplicationReport<'a> {
    /// The configuration replicated.
    pub config: &'a Config,
    /// The controllers compared.
    pub lineup: &'a Lineup,
    /// Each law's series, in the lineup's order.
    pub series: Vec<&'a Series>,
    /// Table I of those runs.
    pub table: &'a [TableRow],
    /// Each learner judged against the baseline, in the lineup's order.
    pub judged: &'a [JudgedRuns],
    /// Each learner's verdict column.
    pub verdict: &'a [VerdictColumn],
    /// The assessment of the configuration, when made.
    pub assessment: Option<&'a Assessment>,
    /// Where the results came from.
    pub provenance: &'a Provenance,
}

/// The claims files of `learner`, the `i`-th of its lineup: `claims` for
/// the first, `claims_NAME` for each further one (without extension).
pub fn claims_stem(i: usize, learner: Law) -> String {
    if i == 0 {
        "claims".to_string()
    } else {
        format!("claims_{}", learner.name())
    }
}
