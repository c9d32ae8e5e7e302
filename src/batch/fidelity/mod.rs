//! The fidelity study (`reach fidelity`, docs/fidelity.md): a search for a
//! credible regime of the paper's experiment with every claim in view,
//! confirmed on ODE, tested out of sample, and mapped.
//!
//! 1. **Regimes**: each control period of [`CONTROL_PERIODS`] (the physics
//!    step kept at [`PHYSICS_STEP`] by sub-steps, as MatODE's XML sets a
//!    control period and ODE steps per period), with k, A, B, C shared by
//!    the joints or A, B, C per joint.
//! 2. **Random phase**: in each regime, the base configuration's own gains
//!    and `points` draws uniform in the logarithms of the bounds; each point
//!    runs PD, tacit in feedback mode and tacit in output mode, and is scored
//!    under all four [`Reading`]s by the [`objective`].
//! 3. **Local phase**: for each regime and reading, Nelder-Mead from its
//!    best random point.
//! 4. **Shortlist and confirmation**: the best plausible point of each
//!    regime and reading, the `shortlist` best of them assessed in full
//!    ([`crate::study::assess`]) on the confirmation engine. The chosen
//!    point is the best confirmed one that is plausible, converged, agrees
//!    between the engines and is robust; there may be none.
//! 5. **Out of sample**, in the chosen (or else the best shortlisted)
//!    regime and reading: a fit to PD's column and the ratio predicts
//!    tacit's column, and 15 leave-one-out fits each predict the residual
//!    they left out; each fit's point confirmed on the confirmation engine.
//! 6. **The compatibility map** ([`map`]): which of {Table I within 5 % per
//!    cell, C1, ..., C7, plausible} the evaluated points satisfy together.
//!
//! Everything depends only on the options (the seed among them), never on
//! the thread count.
//!
//! The files: the options, regimes and results (`study.rs`), the entry
//! points (`run.rs`), the objective ([`objective`]), the search's steps
//! (`search.rs` and `search/`) and the map ([`map`]).

pub mod map;
pub mod objective;
mod run;
mod search;
pub mod standing;
mod study;
pub mod tradeoff;

pub use objective::{Objective, Reading, Scored};
pub use run::{power_test, study};
pub use standing::Standing;
pub use study::{
    point_config, regime_bests, regime_config, table_only_bests, Candidate, FidelityError, Fold,
    MassPoint, Options, Phase, PlantedTrial, Point, Power, Regime, Study, CONTROL_PERIODS,
    INTERIOR_MARGIN_DEG, OUTPUT_NAMES, PHYSICS_STEP, PLANTED_TOLERANCE, STANDARD_MASS_SCALES,
};
