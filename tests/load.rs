//! A load taken in the hand: the same combined body on both engines, and on
//! each engine the same as an arm built with the combined segment.

mod common;

use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::sim::control::Lesion;
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::sim::series::Series;

/// The tacit run of `config` on `engine`, sampled every control step.
fn series(config: &Config, engine: EngineKind) -> Series {
    let mut s = Series::with_capacity(3, config.timing().samples());
    common::run_observed(config, Law::TACIT, engine, &mut s).unwrap();
    s
}

fn short() -> Config {
    let mut c = Config::preset("table1-level").unwrap().into_inner();
    c.sim.duration = 4.0;
    c
}

/// `config` with the load in the hand from the start, as an arm of its own.
fn combined(config: &Config) -> Config {
    let mut c = config.clone();
    c.arm = c
        .arm()
        .unwrap()
        .with_tip_load(0.5)
        .unwrap()
        .config()
        .clone();
    c
}

/// The largest fingertip distance (m) between two runs.
fn max_tip_distance(a: &Series, b: &Series) -> f64 {
    assert_eq!(a.len(), b.len());
    (0..a.len())
        .map(|k| (a.x[k] - b.x[k]).hypot(a.y[k] - b.y[k]))
        .fold(0.0, f64::max)
}

#[test]
fn a_load_from_the_start_is_the_combined_arm_on_either_engine() {
    let mut loaded = short();
    loaded.load.mass = 0.5;
    loaded.load.at = 0.0;
    let combined = combined(&short());
    // On each engine the change at rest gives the very run of the arm
    // built with the combined segment, bit for bit.
    let rigid = series(&loaded, EngineKind::Rigid);
    assert_eq!(rigid, series(&combined, EngineKind::Rigid));
    let ode = series(&loaded, EngineKind::Ode);
    assert_eq!(ode, series(&combined, EngineKind::Ode));
    // The load moves the arm: it is not the unloaded run.
    let unloaded = series(&short(), EngineKind::Rigid);
    assert!(max_tip_distance(&rigid, &unloaded) > 1e-3);
    // Across the engines (the load on one, the combined arm on the other)
    // the runs differ by the integrators' first-order difference: it falls
    // in proportion to the physics step, to within xval's 1e-4 m at a
    // quarter of it.
    let across = |substeps: u32| {
        let (mut l, mut c) = (loaded.clone(), combined.clone());
        l.sim.substeps = substeps;
        c.sim.substeps = substeps;
        let a = max_tip_distance(&series(&l, EngineKind::Ode), &series(&c, EngineKind::Rigid));
        let b = max_tip_distance(&series(&l, EngineKind::Rigid), &series(&c, EngineKind::Ode));
        a.max(b)
    };
    let (d1, d4) = (across(1), across(4));
    assert!(d4 < 1e-4, "{d4} m at a quarter step");
    assert!(d4 < d1 / 3.0, "{d1} m, then {d4} m at a quarter step");
}

#[test]
fn a_load_taken_while_moving_keeps_the_state_and_the_engines_agree() {
    let mut config = short();
    config.load.mass = 0.5;
    config.load.at = 1.5;
    let ode = series(&config, EngineKind::Ode);
    let rigid = series(&config, EngineKind::Rigid);
    // The engines agree as closely as on the combined arm from the start
    // (the test above): to their first-order difference.
    let mut fine = config.clone();
    fine.sim.substeps = 4;
    let d = max_tip_distance(
        &series(&fine, EngineKind::Ode),
        &series(&fine, EngineKind::Rigid),
    );
    assert!(d < 1e-4, "{d} m");
    // The angles are continuous through the change: no step larger than
    // the rates allow.
    let k = 1500;
    for i in 0..3 {
        for s in [&ode, &rigid] {
            let jump = s.theta[i][k + 1] - s.theta[i][k];
            let bound = 2.0 * s.omega[i][k].abs().max(s.omega[i][k + 1].abs()) * 1e-3 + 1e-9;
            assert!(jump.abs() <= bound, "joint {i}: {jump} rad in one step");
        }
    }
    // Before the load the run is the unloaded one, bit for bit.
    let unloaded = series(&short(), EngineKind::Ode);
    for k in 0..=1500 {
        assert_eq!(ode.x[k], unloaded.x[k]);
    }
    assert_ne!(ode.x[2000], unloaded.x[2000]);
}

#[test]
fn a_lesion_acts_at_its_time_on_tacit_only() {
    let mut config = short();
    let intact = series(&config, EngineKind::Rigid);
    config.lesion.kind = Lesion::Hold;
    config.lesion.at = 2.0;
    let held = series(&config, EngineKind::Rigid);
    assert_eq!(held.x[..=2000], intact.x[..=2000]);
    assert_ne!(held.x[3000], intact.x[3000]);
    let mut pd = Series::with_capacity(3, config.timing().samples());
    common::run_observed(&config, Law::PD, EngineKind::Rigid, &mut pd).unwrap();
    let mut pd_intact = Series::with_capacity(3, config.timing().samples());
    config.lesion = Default::default();
    common::run_observed(&config, Law::PD, EngineKind::Rigid, &mut pd_intact).unwrap();
    assert_eq!(pd, pd_intact);
}

#[test]
fn load_and_lesion_keys_are_checked_and_hidden_at_their_defaults() {
    let c = Config::paper();
    assert!(!c.to_toml().contains("[load]"));
    assert!(!c.to_toml().contains("[lesion]"));
    let e = Config::load(None, &["load.mass=-1".into()]).unwrap_err();
    assert!(format!("{e}").contains("load.mass"), "{e}");
    let e = Config::load(None, &["load.mass=0.5".into(), "load.at=100".into()]).unwrap_err();
    assert!(format!("{e}").contains("load.at"), "{e}");
    // At the very end nothing would happen: refused.
    let e = Config::load(None, &["load.mass=0.5".into(), "load.at=60".into()]).unwrap_err();
    assert!(format!("{e}").contains("before the end"), "{e}");
    let e = Config::load(None, &["lesion.kind=cut".into()]).unwrap_err();
    assert!(format!("{e}").contains("hold"), "{e}");
    let c = Config::load(None, &["load.mass=0.5".into(), "load.at=30".into()]).unwrap();
    assert!(c.to_toml().contains("[load]"));
}
