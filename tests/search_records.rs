//! A search's record (`Detail::Score`: the run kept at its ends, the rows of
//! its first and last cycles and the other cycles' extents; the phenomenon
//! measures of the first and last cycle only; the claim measures' per-cycle
//! metrics taken from the run's own cycles instead of a replay of its
//! series) holds the bits of
//! what the recorded series gives when measured in full: `per_cycle`'s first
//! and last cycle and `RunMeasures::new`'s replay. On drawn configurations:
//! both engines (the rigid one in the lanes, as the study's searches run
//! it, and alone), both integral modes, a load, a lesion, every physics
//! step sampled, and runs abandoned at the search's limits.

use tacit_reach::analysis::learning::per_cycle;
use tacit_reach::analysis::measures::RunMeasures;
use tacit_reach::batch::search::SEARCH_LIMITS;
use tacit_reach::config::laws::Law;
use tacit_reach::config::{Config, ValidConfig};
use tacit_reach::sim::control::IntegralMode;
use tacit_reach::sim::driver::Sampling;
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::sim::metrics::CycleLimits;
use tacit_reach::study::evaluation::{record_all, record_of, Detail, RunRecord};
use tacit_reach::study::recorded;

/// A small generator (SplitMix64), so that the draws are the same on every
/// machine.
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The `i`-th drawn configuration: gains and posture drawn, and one of a
/// plain run, a load taken part-way, a lesion (hold or reset), every
/// physics step sampled (2 sub-steps), the output integral mode.
fn drawn(i: usize, d: &mut Draw) -> ValidConfig {
    let mut c = Config::paper();
    c.sim.duration = 8.0;
    c.controller.k = d.between(60.0, 200.0);
    c.controller.c = vec![d.between(0.5, 3.0); 3];
    for a in &mut c.controller.a {
        *a *= d.between(0.5, 2.0);
    }
    for q in &mut c.arm.initial_angles_deg {
        *q += d.between(-10.0, 10.0);
    }
    match i % 5 {
        0 => {}
        1 => {
            c.load.mass = d.between(0.1, 0.8);
            c.load.at = 3.0;
        }
        2 => {
            c.lesion.kind = if d.next() < 0.5 {
                tacit_reach::sim::control::Lesion::Hold
            } else {
                tacit_reach::sim::control::Lesion::Reset
            };
            c.lesion.at = 5.0;
        }
        3 => {
            c.sim.sampling = Sampling::Physics;
            c.sim.substeps = 2;
        }
        _ => c.controller.integral = IntegralMode::Output,
    }
    c.validated().expect("a drawn configuration in range")
}

/// `a` and `b` the same bits (Debug prints every f64 in full, -0 and NaN
/// apart).
fn same<T: std::fmt::Debug>(a: &T, b: &T, what: &str) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}");
}

/// The search record `r` of a run of `config` against the full measures of
/// that run's series, recorded alone.
fn holds_to_series(
    r: &RunRecord,
    config: &ValidConfig,
    kind: Law,
    engine: EngineKind,
    limits: Option<CycleLimits>,
) {
    let (result, s) = recorded(config, kind, engine, limits).unwrap();
    let cfg = config.for_run(kind, engine);
    let full = per_cycle(&s, &cfg, cfg.window_steps());
    assert!(!full.is_empty(), "the run has complete cycles");
    same(
        &r.learning.first(),
        &full.first(),
        "the first cycle's learning",
    );
    same(
        &r.learning.last(),
        &full.last(),
        "the last cycle's learning",
    );
    assert!(
        r.learning.every().is_none(),
        "a search record keeps the ends"
    );
    let replayed = RunMeasures::new(&s, cfg.window_steps(), cfg.sample_period());
    same(&r.measures, &replayed, "the claim measures");
    same(&r.result.cycles, &result.cycles, "the run's cycles");
    // The full record of the same run: every cycle, and the same measures.
    let f = record_of(&cfg, result, &s, Detail::Full);
    same(
        &f.learning.every(),
        &Some(&full[..]),
        "every cycle's learning",
    );
    same(&f.measures, &replayed, "the full record's claim measures");
    same(&f.ranges, &r.ranges, "the ranges");
    same(&f.shoulder, &r.shoulder, "the shoulder torque");
}

#[test]
fn a_search_record_is_the_series_measured_in_full_on_both_engines() {
    let mut d = Draw(33);
    for i in 0..10 {
        let config = drawn(i, &mut d);
        for engine in [EngineKind::Rigid, EngineKind::Ode] {
            for kind in [Law::PD, Law::TACIT] {
                // The rigid engine's run goes through the lanes here, with
                // three others beside it (the study's pooling).
                let others: Vec<ValidConfig> = (0..3).map(|j| drawn(i + j + 1, &mut d)).collect();
                let mut runs = vec![(&config, kind)];
                runs.extend(others.iter().map(|c| (c, Law::TACIT)));
                let records = record_all(&runs, engine, None, Detail::Score);
                let r = records[0].as_ref().unwrap();
                holds_to_series(r, &config, kind, engine, None);
            }
        }
    }
}

#[test]
fn an_abandoned_search_record_is_the_series_measured_in_full() {
    // A heavy load taken at 4 s raises the energy of a later cycle; the
    // limit between it and the cycles before abandons the run there, after
    // complete cycles. (An abandoned run's series lacks the last sample of
    // the cycle that crossed; its record takes the run's own cycles up to
    // there, which the series' replay must give.)
    // Sampled on the control grid, and at every physics step of a 2-ms
    // period of two sub-steps (u held over two rows).
    let mut c = Config::paper();
    c.sim.duration = 12.0;
    c.load.mass = 2.0;
    c.load.at = 4.0;
    let mut physics = c.clone();
    physics.sim.control_period = 0.002;
    physics.sim.substeps = 2;
    physics.sim.sampling = Sampling::Physics;
    let cases = [c.validated().unwrap(), physics.validated().unwrap()];
    for (config, engine) in cases
        .iter()
        .flat_map(|c| [(c, EngineKind::Rigid), (c, EngineKind::Ode)])
    {
        let (free, _) = recorded(config, Law::TACIT, engine, None).unwrap();
        let e: Vec<f64> = free.cycles.iter().map(|c| c.energy_j).collect();
        let j = (1..e.len())
            .find(|&j| e[j] > e[..j].iter().copied().fold(0.0, f64::max))
            .expect("a cycle of more energy than every one before");
        let before = e[..j].iter().copied().fold(0.0, f64::max);
        let limits = Some(CycleLimits {
            max_energy_j: 0.5 * (before + e[j]),
            ..SEARCH_LIMITS
        });
        let records = record_all(&[(config, Law::TACIT)], engine, limits, Detail::Score);
        let r = records[0].as_ref().unwrap();
        assert_eq!(r.result.abandoned.as_ref().map(|a| a.index), Some(j));
        holds_to_series(r, config, Law::TACIT, engine, limits);
    }
}
