//! A replication's runs judged: each learner of a lineup against its
//! baseline, the measures of their series and the claims C1-C7 on them, as
//! the report shows them (claims.json for the first learner,
//! claims_LEARNER.json for each further one).

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use super::claims::{judge, Claim};
use super::measures::RunMeasures;
use crate::config::laws::{Law, Lineup};
use crate::config::Config;
use crate::sim::series::Series;

/// A baseline run and a learner run of one configuration, measured from
/// their recorded series and judged: what a replication's report shows of
/// one learner.
#[derive(Debug, Clone, PartialEq)]
pub struct JudgedRuns {
    /// The task period (s).
    pub period_s: f64,
    /// The baseline's and the learner's laws.
    pub laws: [Law; 2],
    /// C1-C7, the learner against the baseline.
    pub claims: Vec<Claim>,
    /// The measures of the baseline's run.
    pub baseline: RunMeasures,
    /// The measures of the learner's run.
    pub learner: RunMeasures,
}

impl Serialize for JudgedRuns {
    /// `{"period_s", "claims", BASELINE: measures, LEARNER: measures}`, each
    /// run's measures under its law's name (`"pd"`, `"tacit"`).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(4))?;
        m.serialize_entry("period_s", &self.period_s)?;
        m.serialize_entry("claims", &self.claims)?;
        m.serialize_entry(self.laws[0].name(), &self.baseline)?;
        m.serialize_entry(self.laws[1].name(), &self.learner)?;
        m.end()
    }
}

impl JudgedRuns {
    /// Measures the series `pd` and `tacit` of a run of `config` (each
    /// replayed through the running metrics) and judges C1-C7: the paper's
    /// comparison.
    pub fn of(pd: &Series, tacit: &Series, config: &Config) -> JudgedRuns {
        let (steps, dt) = (config.window_steps(), config.sample_period());
        JudgedRuns::of_measures(
            Law::PAPER,
            RunMeasures::new(pd, steps, dt),
            RunMeasures::new(tacit, steps, dt),
            config,
        )
    }

    /// The learner `laws[1]` judged against the baseline `laws[0]` from
    /// their runs' measures.
    pub fn of_measures(
        laws: [Law; 2],
        baseline: RunMeasures,
        learner: RunMeasures,
        config: &Config,
    ) -> JudgedRuns {
        JudgedRuns {
            period_s: 1.0 / config.target.frequency,
            laws,
            claims: judge(laws, &baseline, &learner),
            baseline,
            learner,
        }
    }

    /// The learner.
    pub fn learner_law(&self) -> Law {
        self.laws[1]
    }
}

/// Every learner of `lineup` judged against its baseline, from the series
/// of each law's run of `config` (`series[i]` the run of
/// `lineup.laws()[i]`), each series measured once.
///
/// # Panics
///
/// If `series` does not hold one series per law of the lineup.
pub fn judge_lineup(lineup: &Lineup, series: &[&Series], config: &Config) -> Vec<JudgedRuns> {
    assert_eq!(series.len(), lineup.laws().len(), "one series per law");
    let (steps, dt) = (config.window_steps(), config.sample_period());
    let measures: Vec<RunMeasures> = series
        .iter()
        .map(|s| RunMeasures::new(s, steps, dt))
        .collect();
    lineup
        .learners()
        .iter()
        .zip(&measures[1..])
        .map(|(&learner, m)| {
            JudgedRuns::of_measures(
                [lineup.baseline(), learner],
                measures[0].clone(),
                m.clone(),
                config,
            )
        })
        .collect()
}
