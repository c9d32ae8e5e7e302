//! The arm builder: `Arm::new` with arbitrary segments, then `OdeArm::new`
//! with arbitrary world settings and up to 255 steps with arbitrary torques.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use ode::World;
use tacit_reach::sim::engine::{Engine, OdeArm, OdeSettings, Stepper};
use tacit_reach::sim::model::{Arm, ArmConfig, Segment};

/// A number: any double, or one spread over a field's allowed range (so that
/// arms get past the checks and reach ODE, at every scale the checks allow).
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Num {
    InRange(u16),
    Raw(f64),
}

impl Num {
    /// Log-uniform in `lo ..= hi` for `InRange`.
    fn log(self, lo: f64, hi: f64) -> f64 {
        match self {
            Num::InRange(k) => lo * (hi / lo).powf(f64::from(k) / f64::from(u16::MAX)),
            Num::Raw(x) => x,
        }
    }
    /// Uniform in `lo ..= hi` for `InRange`.
    fn lin(self, lo: f64, hi: f64) -> f64 {
        match self {
            Num::InRange(k) => lo + (hi - lo) * f64::from(k) / f64::from(u16::MAX),
            Num::Raw(x) => x,
        }
    }
}

#[derive(Debug, Arbitrary)]
struct Input {
    /// length, mass, inertia, centre-of-mass fraction.
    segments: Vec<(Num, Num, Num, Num)>,
    mass_scale: Num,
    inertia_scale: Num,
    angles: Vec<Num>,
    gravity: [Num; 2],
    erp: Num,
    cfm: Num,
    quick: bool,
    iterations: u16,
    dt: Num,
    torques: Vec<Num>,
    steps: u8,
}

fuzz_target!(|input: Input| {
    let config = ArmConfig {
        segments: input
            .segments
            .iter()
            .map(|&(length, mass, inertia, com_fraction)| Segment {
                name: "s".into(),
                length: length.log(1e-4, 100.0),
                mass: mass.log(1e-6, 1e6),
                inertia: inertia.log(1e-9, 1e6),
                com_fraction: com_fraction.lin(0.0, 1.0),
            })
            .collect(),
        mass_scale: input.mass_scale.log(1e-3, 1e3),
        inertia_scale: input.inertia_scale.log(1e-3, 1e3),
        initial_angles_deg: input.angles.iter().map(|a| a.lin(-180.0, 180.0)).collect(),
    };
    let Ok(arm) = Arm::new(config) else {
        return;
    };
    let settings = OdeSettings {
        gravity: input.gravity.map(|g| g.lin(-20.0, 20.0)),
        erp: input.erp.lin(0.0, 1.0),
        cfm: input.cfm.log(1e-12, 1e6),
        stepper: if input.quick {
            Stepper::Quick
        } else {
            Stepper::Step
        },
        quick_iterations: input.iterations,
    };
    let world = World::new().unwrap();
    let Ok(mut ode) = OdeArm::new(&world, &arm, &settings) else {
        return;
    };
    let n = ode.joints();
    let mut theta = vec![0.0; n];
    let tau: Vec<f64> = if input.torques.is_empty() {
        vec![0.0; n]
    } else {
        (0..n)
            .map(|i| input.torques[i % input.torques.len()].lin(-100.0, 100.0))
            .collect()
    };
    let dt = input.dt.log(1e-5, 0.1);
    for _ in 0..input.steps {
        let _ = ode.step(&tau, dt);
        ode.angles(&mut theta);
        ode.rates(&mut theta);
    }
});
