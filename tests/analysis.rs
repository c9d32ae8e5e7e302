//! The analysis layer's pure functions (claim margins, feedback share,
//! torque decomposition) checked on runs the experiment layer records: the
//! analysis modules themselves run no simulation (tests/layout.rs), so
//! their tests on real runs live here.

use tacit_reach::analysis::claims::{evaluate, Verdict};
use tacit_reach::analysis::margins::margins;
use tacit_reach::analysis::motion::feedback_share;
use tacit_reach::analysis::torques::{decompose, DecompositionError};
use tacit_reach::config::Config;
use tacit_reach::experiment::{self, RunOptions};
use tacit_reach::{EngineKind, Law, RunMeasures, Series};

/// `config`'s run with `kind` on `engine`, recorded.
fn recorded_on(config: &Config, kind: Law, engine: EngineKind) -> Series {
    let run = config.clone().validated().unwrap().for_run(kind, engine);
    let mut s = Series::with_capacity(3, run.timing().samples());
    experiment::run(&run, RunOptions::new().observe(&mut s)).unwrap();
    s
}

fn measures(config: &Config, kind: Law) -> RunMeasures {
    let s = recorded_on(config, kind, EngineKind::Rigid);
    RunMeasures::new(&s, config.window_steps(), config.sample_period())
}

fn recorded(kind: Law, config: &Config) -> Series {
    recorded_on(config, kind, EngineKind::Rigid)
}

#[test]
fn a_margin_is_non_negative_exactly_when_the_claim_is_replicated() {
    // Gains from across the space, so that verdicts of every kind occur.
    let mut seen = [[false; 2]; 7];
    for (k, a, b, c) in [
        (100.0, 0.5, 1.0, 1.0),
        (13.0, 0.059, 0.0153, 0.0424),
        (19.7, 0.012, 0.0102, 0.076),
        (300.0, 2.0, 0.5, 3.0),
        (40.0, 0.2, 0.05, 0.3),
    ] {
        let mut config = Config::paper();
        config.sim.duration = 12.0;
        config.controller.k = k;
        config.controller.a = vec![a; 3];
        config.controller.b = vec![b; 3];
        config.controller.c = vec![c; 3];
        let pd = measures(&config, Law::PD);
        let tacit = measures(&config, Law::TACIT);
        let m = margins(&pd, &tacit);
        for (i, claim) in evaluate(&pd, &tacit).iter().enumerate() {
            let replicated = claim.verdict == Verdict::Replicated;
            let margin = m.0[i].expect("12-s runs measure every claim");
            assert_eq!(
                margin >= 0.0,
                replicated,
                "{} at k = {k}: margin {margin}, verdict {} ({})",
                claim.id,
                claim.verdict,
                claim.reason
            );
            seen[i][usize::from(replicated)] = true;
        }
        assert_eq!(
            m.replicated(),
            m.0.iter().filter(|x| x.unwrap() >= 0.0).count()
        );
    }
    // Not vacuous: some claims were seen both ways.
    assert!(
        seen.iter().filter(|s| s[0] && s[1]).count() >= 2,
        "{seen:?}"
    );
}

#[test]
fn pd_is_all_feedback_and_tacit_learns_a_share() {
    let mut config = Config::paper();
    config.sim.duration = 8.0;
    let steps = config.window_steps();
    let pd = feedback_share(&recorded(Law::PD, &config), &config, steps);
    assert_eq!(pd.len(), 4);
    // The rebuilt u is PD's torque to round-off: a share of 1.
    for s in &pd {
        assert!((s - 1.0).abs() < 1e-9, "{pd:?}");
    }
    let tacit = feedback_share(&recorded(Law::TACIT, &config), &config, steps);
    assert_eq!(tacit.len(), 4);
    assert!(tacit.iter().all(|s| *s > 0.0 && *s < 1.0), "{tacit:?}");
    // The learned part grows: the share falls from the first cycle.
    assert!(tacit[3] < tacit[0], "{tacit:?}");
}

#[test]
fn the_learned_part_is_the_integral_term() {
    // With C = 0 tacit learning is PD: the share is 1 again.
    let mut config = Config::paper();
    config.sim.duration = 4.0;
    config.controller.c = vec![0.0; 3];
    let steps = config.window_steps();
    let s = feedback_share(&recorded(Law::TACIT, &config), &config, steps);
    assert!(s.iter().all(|v| (v - 1.0).abs() < 1e-9), "{s:?}");
}

fn recorded_tacit(engine: EngineKind) -> (Series, Config) {
    let mut config = Config::paper();
    config.sim.duration = 4.0;
    (recorded_on(&config, Law::TACIT, engine), config)
}
#[test]
fn the_identity_holds_to_round_off_on_the_rigid_engine() {
    let (s, config) = recorded_tacit(EngineKind::Rigid);
    let d = decompose(&s, &config).unwrap();
    assert_eq!(d.t.len(), s.len() - 1);
    let scale = d.mus[0].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(scale > 0.1, "{scale}");
    assert!(
        d.residual_max_nm < 1e-9 * scale.max(1.0),
        "{}",
        d.residual_max_nm
    );
    // The interaction torque is not negligible at the shoulder and elbow.
    for i in 0..2 {
        let peak = d.int[i].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(peak > 1e-3, "joint {i}: {peak}");
    }
}

#[test]
fn on_ode_the_residual_is_the_integrators_difference() {
    let (s, config) = recorded_tacit(EngineKind::Ode);
    let d = decompose(&s, &config).unwrap();
    // ODE's dWorldStep and the rigid engine's semi-implicit Euler agree
    // to 1e-5 m; the identity holds to a small fraction of the torques
    // (measured: 8.6e-4 N m of 2.1 N m over 4 s of the paper preset).
    let scale = d.mus[0].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(
        d.residual_max_nm < 2e-3 * scale,
        "{} of {scale}",
        d.residual_max_nm
    );
    assert!(d.residual_max_nm > 1e-9, "ODE is not the rigid engine");
    let mut other = Config::paper();
    other.arm.segments.pop();
    other.arm.initial_angles_deg.pop();
    assert!(matches!(
        decompose(&s, &other),
        Err(DecompositionError::Joints { series: 3, arm: 2 })
    ));
}
