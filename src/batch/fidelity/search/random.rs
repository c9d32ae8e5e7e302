//! The random phase: in each regime the base's point, each seed's, and
//! draws uniform in the parameters' logarithmic bounds, every point run
//! and scored under every reading.

use rayon::prelude::*;

use super::super::objective::Objective;
use super::super::study::{Phase, Point};
use super::context::{evaluate_points, Context};
use crate::batch::calibrate::CHUNK_POINTS;
use crate::batch::rng::{fnv1a64, SplitMix64};
use crate::batch::search::space::{base_point, Param};
use crate::batch::search::SEARCH_LIMITS;
use crate::config::laws::Law;
use crate::config::{Config, ValidConfig};
use crate::sim::control::IntegralMode;
use crate::study::evaluation::{record_all, Detail};

/// The random phase's points, in order: in each regime, the base's own
/// point, each seed configuration's, then `opts.points` draws uniform in
/// the parameters' (logarithmic) bounds. Each regime has a generator of
/// its own, seeded by the study's seed and the regime's name, so that a
/// regime's draws do not depend on the other regimes.
fn random_draws(ctx: &Context) -> Vec<(usize, Phase, Vec<f64>)> {
    let opts = ctx.opts;
    opts.regimes
        .iter()
        .enumerate()
        .flat_map(|(ri, r)| {
            let ps = &ctx.spaces[ri];
            let mut rng = SplitMix64::new(opts.seed ^ fnv1a64(r.name().as_bytes()));
            let mut xs = vec![(ri, Phase::Random, base_point(&ctx.bases[ri], ps))];
            for (_, seed) in &opts.seeds {
                let mut c = ctx.bases[ri].clone();
                c.controller = seed.controller.clone();
                xs.push((ri, Phase::Seed, base_point(&c, ps)));
            }
            for _ in 0..opts.points {
                xs.push((
                    ri,
                    Phase::Random,
                    ps.iter()
                        .map(|p| p.lo + rng.next_f64() * (p.hi - p.lo))
                        .collect(),
                ));
            }
            xs
        })
        .collect()
}

/// The random phase: every point of [`random_draws`] run (PD and tacit in
/// both integral modes, on the search engine within the search's limits)
/// and scored under every reading, one [`Point`] per reading, in the
/// draws' order whatever the thread count.
pub(super) fn random_phase(ctx: &Context) -> Vec<Point> {
    let both = [IntegralMode::Feedback, IntegralMode::Output];
    let draws = random_draws(ctx);
    // Sixteen points at a time: 48 runs streamed through the rigid
    // engine's lanes, a lane whose run ends early taking the next.
    draws
        .par_chunks(CHUNK_POINTS)
        .with_max_len(1)
        .flat_map_iter(|chunk| {
            let points: Vec<(&Config, &[Param], &[f64])> = chunk
                .iter()
                .map(|(ri, _, x)| (&ctx.bases[*ri], &ctx.spaces[*ri][..], &x[..]))
                .collect();
            let record = |runs: &[(&ValidConfig, Law)]| {
                record_all(runs, ctx.opts.engine, Some(SEARCH_LIMITS), Detail::Score)
            };
            let scored = evaluate_points(&points, &both, &record);
            ctx.progress.add(3 * chunk.len(), "random phase");
            chunk
                .iter()
                .zip(scored)
                .flat_map(|((ri, phase, x), scored)| {
                    scored.into_iter().map(move |(reading, s)| Point {
                        regime: *ri,
                        reading,
                        phase: *phase,
                        x: x.clone(),
                        value: s.value(&Objective::full()),
                        scored: s,
                    })
                })
        })
        .collect()
}
