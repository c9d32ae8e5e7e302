//! A sweep's points, the axis values of each of its runs: every
//! combination of the axes' listed values, or, with `[sample]`, values drawn
//! from a seeded generator. Each point is run once per controller, so the
//! number of controllers bounds how many points a sweep may have
//! ([`MAX_RUNS`]).

use super::error::SweepError;
use super::spec::{AxisSpec, Domain, SampleSpec, MAX_RUNS};
use crate::batch::rng::{round_sig, SplitMix64};

/// The points of a sweep without `[sample]`: every combination of the axes'
/// values, the last axis varying fastest. Refuses a sampled (`min`/`max`)
/// axis and a product that, with `controllers` runs a point, exceeds
/// [`MAX_RUNS`] (checked as it is multiplied, so it cannot overflow).
pub(super) fn grid_points(
    axes: &[AxisSpec],
    domains: &[Domain],
    controllers: usize,
) -> Result<Vec<Vec<toml::Value>>, SweepError> {
    for (a, d) in axes.iter().zip(domains) {
        if let Domain::Uniform { .. } = d {
            spec_bail!(
                "axis {}: `min` and `max` need a [sample] section",
                crate::sim::param::quote(&a.key)
            );
        }
    }
    let lists: Vec<&Vec<toml::Value>> = domains
        .iter()
        .map(|d| match d {
            Domain::Discrete(v) => v,
            Domain::Uniform { .. } => unreachable!("checked above"),
        })
        .collect();
    let mut total: usize = 1;
    for l in &lists {
        total = total
            .checked_mul(l.len())
            .filter(|&t| t.saturating_mul(controllers) <= MAX_RUNS)
            .ok_or_else(|| SweepError::Spec(format!("the sweep has more than {MAX_RUNS} runs")))?;
    }
    Ok((0..total)
        .map(|mut p| {
            let mut idx = vec![0; lists.len()];
            for (i, l) in lists.iter().enumerate().rev() {
                idx[i] = p % l.len();
                p /= l.len();
            }
            idx.iter().zip(&lists).map(|(&i, l)| l[i].clone()).collect()
        })
        .collect())
}

/// The points of a sweep with `[sample]`: `count` points drawn from the
/// seeded generator, each axis in turn ([`sample_value`]). Refuses a count
/// that, with `controllers` runs a point, exceeds [`MAX_RUNS`].
pub(super) fn sampled_points(
    s: &SampleSpec,
    domains: &[Domain],
    controllers: usize,
) -> Result<Vec<Vec<toml::Value>>, SweepError> {
    if s.count.saturating_mul(controllers) > MAX_RUNS {
        spec_bail!("sample.count: the sweep has more than {MAX_RUNS} runs");
    }
    let mut rng = SplitMix64::new(s.seed);
    Ok((0..s.count)
        .map(|_| domains.iter().map(|d| sample_value(d, &mut rng)).collect())
        .collect())
}

/// One value drawn from `domain`: a listed value picked uniformly, or a
/// number uniform in `min ..= max` (in its logarithm when `log`), rounded
/// to 6 significant digits and kept inside the range. An empty list gives
/// NaN, a placeholder: such a sweep is refused once its points are drawn
/// ([`check_every_axis_has_values`]).
fn sample_value(domain: &Domain, rng: &mut SplitMix64) -> toml::Value {
    match domain {
        Domain::Discrete(v) if v.is_empty() => toml::Value::Float(f64::NAN),
        Domain::Discrete(v) => v[rng.below(v.len())].clone(),
        Domain::Uniform { min, max, log } => {
            let u = rng.next_f64();
            let x = if *log {
                (min.ln() + u * (max.ln() - min.ln())).exp()
            } else {
                min + u * (max - min)
            };
            toml::Value::Float(round_sig(x, 6).clamp(*min, *max))
        }
    }
}

/// Refuses a sweep with an axis that lists no values, naming the first.
pub(super) fn check_every_axis_has_values(
    axes: &[AxisSpec],
    domains: &[Domain],
) -> Result<(), SweepError> {
    if let Some(a) = axes
        .iter()
        .zip(domains)
        .find(|(_, d)| matches!(d, Domain::Discrete(v) if v.is_empty()))
    {
        spec_bail!(
            "the sweep has no runs: axis {} has no values",
            crate::sim::param::quote(&a.0.key)
        );
    }
    Ok(())
}
