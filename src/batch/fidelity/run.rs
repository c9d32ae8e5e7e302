//! The study's entry points: the whole study ([`study`]) and its power test
//! alone ([`power_test`]), each checked, then run on a pool of `--jobs`
//! workers.

use super::search;
use super::study::{Options, Power, Study};
use crate::batch::search::{check_reaches_table1, search_pool, SearchError};

/// Runs the study.
///
/// # Errors
///
/// [`SearchError::Invalid`] for a base configuration shorter than Table
/// I's 60 s, or no points; [`SearchError::Pool`] when
/// the workers cannot start. Runs that fail score infinity.
pub fn study(opts: &Options) -> Result<Study, SearchError> {
    check_reaches_table1(&opts.base, "the study")?;
    let joints = opts.base.arm.segments.len();
    for (name, seed) in &opts.seeds {
        let c = &seed.controller;
        if [c.a.len(), c.b.len(), c.c.len()]
            .iter()
            .any(|&n| n != joints)
        {
            return Err(SearchError::Invalid(format!(
                "the seed {name} has gains for {} joints, the arm has {joints}",
                c.a.len()
            )));
        }
    }
    let pool = search_pool(opts.jobs)?;
    pool.install(|| search::run_study(opts))
}

/// The search's power test alone ([`Study::power`]), on every regime of
/// `opts` and a base of any length (the planted targets are its own Table I
/// cells, at its own `metrics.table_times`): `opts.power_plants` targets
/// per regime, each searched with the global phase's budget. What `make
/// test` runs on a small case.
///
/// # Errors
///
/// [`SearchError::Invalid`] for a regime whose configuration is not valid;
/// [`SearchError::Pool`] when the workers cannot start.
pub fn power_test(opts: &Options) -> Result<Power, SearchError> {
    let pool = search_pool(opts.jobs)?;
    pool.install(|| search::run_power_test(opts))
}
