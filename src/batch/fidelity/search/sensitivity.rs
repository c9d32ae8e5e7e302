//! The mass sensitivity at the chosen point (issue 33): the chosen
//! configuration run again on the confirmation engine with `arm.mass_scale`
//! set to each of the study's [`Options::mass_scales`], the gains and
//! everything else kept. A sensitivity, not a fit: nothing is searched or
//! selected on it.

use rayon::prelude::*;

use super::super::objective::Scored;
use super::super::study::{MassPoint, Options, Study};
use super::context::Context;
use crate::study::evaluation::evaluate;

/// The chosen point at every scale of `opts.mass_scales`, in parallel, in
/// that order; none without a chosen point.
pub(super) fn mass_sensitivity(ctx: &Context, opts: &Options, study: &Study) -> Vec<MassPoint> {
    let Some(c) = study.chosen.map(|i| &study.candidates[i]) else {
        return Vec::new();
    };
    opts.mass_scales
        .par_iter()
        .with_max_len(1)
        .map(|&mass_scale| {
            let mut config = c.config.clone();
            config.arm.mass_scale = mass_scale;
            config.sim.engine = opts.confirm;
            let energy = config.metrics.energy;
            let outcome = config
                .validated()
                .map_err(|e| e.to_string())
                .and_then(|v| evaluate(&v, opts.confirm).map_err(|e| e.to_string()));
            ctx.progress.add(2, "mass sensitivity");
            match outcome {
                Ok(e) => {
                    let scored = Scored::of(&e, energy);
                    let cells = e.cells(energy);
                    let last = |i: usize| cells.get(i).copied().flatten();
                    MassPoint {
                        mass_scale,
                        last_cells_j: [last(6), last(13)],
                        scored,
                        error: None,
                    }
                }
                Err(e) => MassPoint {
                    mass_scale,
                    scored: Scored::failed(),
                    last_cells_j: [None, None],
                    error: Some(e),
                },
            }
        })
        .collect()
}
