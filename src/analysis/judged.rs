//! A replication's two runs judged: the measures of its PD and tacit series
//! and the claims C1-C7 on them, as its report shows them (claims.json).

use serde::Serialize;

use super::claims::{evaluate, Claim};
use super::measures::RunMeasures;
use crate::config::Config;
use crate::sim::series::Series;

/// A PD run and a tacit run of one configuration, measured from their
/// recorded series and judged: what a replication's report shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JudgedRuns {
    /// The task period (s).
    pub period_s: f64,
    /// C1-C7.
    pub claims: Vec<Claim>,
    /// The measures of the PD run.
    pub pd: RunMeasures,
    /// The measures of the tacit run.
    pub tacit: RunMeasures,
}

impl JudgedRuns {
    /// Measures the series `pd` and `tacit` of a run of `config` (each
    /// replayed through the running metrics) and judges C1-C7.
    pub fn of(pd: &Series, tacit: &Series, config: &Config) -> JudgedRuns {
        let (steps, dt) = (config.window_steps(), config.sample_period());
        let pd = RunMeasures::new(pd, steps, dt);
        let tacit = RunMeasures::new(tacit, steps, dt);
        JudgedRuns {
            period_s: 1.0 / config.target.frequency,
            claims: evaluate(&pd, &tacit),
            pd,
            tacit,
        }
    }
}
