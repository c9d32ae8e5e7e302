//! The value strategies and the runner configuration shared by the no-abort
//! property tests: this crate's `tests/no_abort.rs` (the wrapper) and the root
//! crate's `tests/no_abort.rs` (the arm and the configuration built on it),
//! which includes this file by its path so that both draw the same values.

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// Values at and around every boundary the checks draw, and the IEEE specials.
pub const SPECIAL: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    f64::EPSILON,
    5e-324,
    -5e-324,
    1e-310,
    1e-300,
    1e-200,
    1e-100,
    1e-15,
    1e-12,
    1e-10,
    1e-9,
    1e-6,
    1e-3,
    1e3,
    1e6,
    1e8,
    1e9,
    -1e9,
    1.000_000_1e9,
    1e10,
    1e100,
    1e150,
    1e155,
    1e200,
    1e300,
    -1e300,
    10.0,
    10.000_001,
    100.0,
    180.0,
    -180.0,
    360.0,
];

/// `±10^e` for e uniform in [-330, 310]: every magnitude a double has, plus
/// the underflow to 0 and the overflow to infinity at the ends.
pub fn log_any() -> impl Strategy<Value = f64> {
    (any::<bool>(), -330.0..310.0f64).prop_map(|(neg, e)| {
        let v = 10f64.powf(e);
        if neg {
            -v
        } else {
            v
        }
    })
}

/// Any double, weighted towards the values that break things.
pub fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop::sample::select(SPECIAL),
        3 => log_any(),
        2 => -10.0..10.0f64,
        1 => prop::num::f64::ANY,
    ]
}

/// `±10^e` for e uniform in `[log10 lo, log10 hi]`: a value in range, at any scale.
pub fn log_in(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.log10()..=hi.log10()).prop_map(|e| 10f64.powf(e))
}

/// Mostly a value in `lo ..= hi` (log-uniform, with both ends), sometimes a wild one.
pub fn mostly_in(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => log_in(lo, hi),
        1 => prop::sample::select(vec![lo, hi]),
        2 => wild(),
    ]
}

/// A hinge torque: mostly modest, sometimes huge (either sign), sometimes wild.
pub fn torque() -> impl Strategy<Value = f64> {
    prop_oneof![
        12 => -50.0..50.0f64,
        2 => mostly_in(1e-6, 1e9).prop_map(|t| -t),
        2 => mostly_in(1e-6, 1e9),
        1 => wild(),
    ]
}

/// The runner's configuration: `cases` cases, each property in a forked child.
///
/// With `NO_ABORT_TRACE=1` the cases run in the test process itself and each
/// prints its input first, so that the last input printed before an abort is
/// the one that caused it (proptest cannot shrink across an abort reliably:
/// when the child dies it blames whatever it was trying at the time).
///
/// `NO_ABORT_SCALE=k` multiplies every case count by k, for a longer hunt.
pub fn config(cases: u32) -> ProptestConfig {
    let trace = tracing();
    let scale: u32 = std::env::var("NO_ABORT_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    ProptestConfig {
        cases: cases.saturating_mul(scale),
        fork: !trace,
        max_shrink_iters: if trace { 0 } else { 256 },
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    }
}

pub fn tracing() -> bool {
    std::env::var_os("NO_ABORT_TRACE").is_some()
}

/// Prints a case's input (or what became of it) under `NO_ABORT_TRACE`.
pub fn trace(input: &dyn std::fmt::Debug) {
    if tracing() {
        eprintln!("case: {input:?}");
    }
}
