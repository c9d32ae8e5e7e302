//! The driven lanes (four rigid arms stepped by torques from outside, what
//! the Python vector environment steps) against the driver's own per-step
//! loop over the scalar rigid engine: every observation and every error the
//! bits of the same arm alone under the same torques, with arms of other
//! masses, postures, gravity and targets in the other lanes, lanes paused
//! while the others move, one reloaded mid-way, and runs that end by a
//! torque out of range, a joint spun past its rate bound, or the final
//! state.

use tacit_reach::sim::batched::{BatchError, DrivenLanes, DrivenObservation, DrivenRun};
use tacit_reach::sim::driver::{DriverError, Sampling, Stepping, Timing};
use tacit_reach::sim::engine::{Integrator, RigidArm};
use tacit_reach::sim::kinematics::Kinematics;
use tacit_reach::sim::model::{Arm, ArmConfig};
use tacit_reach::sim::target::{Shifted, VerticalSine};

/// One arm alone on the scalar engine, stepped as the lone Python
/// simulation steps it.
struct Alone {
    engine: RigidArm,
    stepping: Stepping,
    kin: Kinematics,
    target: Shifted<VerticalSine>,
}

impl Alone {
    fn new(run: &DrivenRun, timing: &Timing) -> Alone {
        let engine = RigidArm::new(&run.arm, run.gravity, Integrator::Sie).unwrap();
        let kin = Kinematics::new(run.arm.lengths());
        let stepping = Stepping::new(&engine, &kin, timing).unwrap();
        Alone {
            engine,
            stepping,
            kin,
            target: run.target.clone(),
        }
    }

    fn observe(&mut self) -> Result<DrivenObservation, DriverError> {
        let Alone {
            engine,
            stepping,
            kin,
            target,
        } = self;
        let o = stepping.observe(engine, kin, target, &mut (), &mut ())?;
        let three = |v: &[f64]| [v[0], v[1], v[2]];
        Ok(DrivenObservation {
            step: 0,
            t: o.t,
            theta: three(o.theta),
            omega: three(o.omega),
            fingertip: o.pose.fingertip(),
            target: o.target,
            cos: three(o.pose.cos()),
            sin: three(o.pose.sin()),
        })
    }

    fn step(&mut self, tau: &[f64; 3]) -> Result<DrivenObservation, DriverError> {
        let Alone {
            engine,
            stepping,
            kin,
            target,
        } = self;
        stepping.apply(engine, kin, target, tau, &mut ())?;
        let k = stepping.step();
        self.observe().map(|o| DrivenObservation { step: k, ..o })
    }
}

fn run(mass_scale: f64, angles: [f64; 3], gravity: [f64; 2], amplitude: f64) -> DrivenRun {
    at_phase(mass_scale, angles, gravity, amplitude, 0.0)
}

fn at_phase(
    mass_scale: f64,
    angles: [f64; 3],
    gravity: [f64; 2],
    amplitude: f64,
    phase_deg: f64,
) -> DrivenRun {
    let mut c = ArmConfig::paper();
    c.mass_scale = mass_scale;
    c.initial_angles_deg = angles.to_vec();
    DrivenRun {
        arm: Arm::new(c).unwrap(),
        gravity,
        target: Shifted::at_phase(
            VerticalSine {
                amplitude,
                ..VerticalSine::paper()
            },
            phase_deg,
        )
        .unwrap(),
    }
}

/// A deterministic torque of lane `i` at step `k` (N m): smooth, of a few
/// N m, different in every lane and joint.
fn torque(i: usize, k: usize) -> [f64; 3] {
    let t = k as f64 * 0.013 + i as f64;
    [
        3.0 * (t * 1.7).sin(),
        2.0 * (t * 0.9 + 0.4).cos(),
        0.5 * (t * 2.3).sin(),
    ]
}

fn timing(duration: f64, substeps: u32) -> Timing {
    Timing {
        duration,
        control_period: 0.001,
        substeps,
        sampling: Sampling::Control,
    }
}

fn same(lanes: &DrivenLanes, i: usize, alone: &DrivenObservation) {
    let o = lanes.observation(i).expect("a loaded lane");
    assert_eq!(o.step, alone.step, "lane {i}");
    for (a, b) in [
        (&o.theta[..], &alone.theta[..]),
        (&o.omega, &alone.omega),
        (&o.fingertip, &alone.fingertip),
        (&o.target, &alone.target),
        (&o.cos, &alone.cos),
        (&o.sin, &alone.sin),
    ] {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a), bits(b), "lane {i} at step {}", o.step);
    }
    assert_eq!(o.t.to_bits(), alone.t.to_bits());
}

#[test]
fn every_lane_is_the_arm_alone_under_the_same_torques() {
    for substeps in [1, 3] {
        let timing = timing(1.5, substeps);
        let runs = [
            run(0.3, [0.0, 90.0, 0.0], [0.0, -9.81], 0.2),
            run(0.5, [10.0, 80.0, -5.0], [0.0, -9.81], 0.15),
            run(1.0, [-20.0, 45.0, 30.0], [0.0, -3.7], 0.0),
            at_phase(0.7, [5.0, 100.0, 10.0], [1.0, -9.81], 0.2, 137.5),
        ];
        let mut lanes = DrivenLanes::new(&timing, &runs[0]).unwrap();
        let mut alone: Vec<Alone> = runs.iter().map(|r| Alone::new(r, &timing)).collect();
        for (i, r) in runs.iter().enumerate() {
            lanes.load(i, r).unwrap().unwrap();
            same(&lanes, i, &alone[i].observe().unwrap());
        }
        // Lane 3's target starts part-way through its cycle.
        assert_ne!(
            lanes.observation(3).unwrap().target,
            lanes.observation(0).unwrap().target
        );
        let mut k = [0usize; 4];
        for tick in 0..1600 {
            // Lane 1 pauses every third tick, lane 3 for a stretch; lane 2
            // is reloaded (its arm alone anew) at tick 700.
            let active = [true, tick % 3 != 0, true, !(200..400).contains(&tick)];
            if tick == 700 {
                lanes.load(2, &runs[2]).unwrap().unwrap();
                alone[2] = Alone::new(&runs[2], &timing);
                k[2] = 0;
                same(&lanes, 2, &alone[2].observe().unwrap());
            }
            let tau: [[f64; 3]; 4] = std::array::from_fn(|i| torque(i, k[i]));
            let out = lanes.step(&tau, active);
            for i in 0..4 {
                let moves = active[i] && !alone[i].stepping.is_final();
                if !moves {
                    assert!(out[i].is_ok());
                    continue;
                }
                let expected = alone[i].step(&tau[i]).unwrap();
                out[i].as_ref().unwrap();
                k[i] += 1;
                same(&lanes, i, &expected);
            }
        }
        // Lane 0 ran 1500 steps to its final state and then stood.
        assert!(lanes.is_final(0) && lanes.observation(0).unwrap().step == 1500);
        assert!(!lanes.is_final(1));
    }
}

#[test]
fn runs_end_with_the_error_of_the_arm_alone() {
    let timing = timing(2.0, 1);
    let runs = [
        run(0.3, [0.0, 90.0, 0.0], [0.0, -9.81], 0.2),
        run(0.3, [0.0, 90.0, 0.0], [0.0, -9.81], 0.2),
        run(0.3, [0.0, 90.0, 0.0], [0.0, -9.81], 0.2),
        run(0.3, [0.0, 90.0, 0.0], [0.0, -9.81], 0.2),
    ];
    let mut lanes = DrivenLanes::new(&timing, &runs[0]).unwrap();
    let mut alone: Vec<Alone> = runs.iter().map(|r| Alone::new(r, &timing)).collect();
    for (i, r) in runs.iter().enumerate() {
        lanes.load(i, r).unwrap().unwrap();
        alone[i].observe().unwrap();
    }
    let mut ended = [None, None, None, None];
    for k in 0..2000 {
        let tau: [[f64; 3]; 4] = [
            torque(0, k),
            // NaN at step 50.
            if k == 50 {
                [0.0, f64::NAN, 0.0]
            } else {
                torque(1, k)
            },
            // Full torque spins the wrist past 1e4 rad/s.
            [0.0, 0.0, 1e3],
            // Past MAX_TORQUE at step 10.
            if k == 10 {
                [2e8, 0.0, 0.0]
            } else {
                torque(3, k)
            },
        ];
        let out = lanes.step(&tau, [true; 4]);
        for i in 0..4 {
            if ended[i].is_some() {
                assert!(out[i].is_ok() && !lanes.is_loaded(i));
                continue;
            }
            match alone[i].step(&tau[i]) {
                Ok(o) => {
                    out[i].as_ref().unwrap();
                    same(&lanes, i, &o);
                }
                Err(e) => {
                    assert_eq!(
                        out[i].as_ref().unwrap_err().to_string(),
                        e.to_string(),
                        "lane {i}"
                    );
                    assert_eq!(
                        format!("{:?}", out[i].as_ref().unwrap_err()),
                        format!("{e:?}")
                    );
                    assert!(!lanes.is_loaded(i) && lanes.observation(i).is_none());
                    ended[i] = Some(k);
                }
            }
        }
    }
    assert_eq!(ended[0], None);
    assert_eq!(ended[1], Some(50));
    assert_eq!(ended[3], Some(10));
    let wrist = ended[2].expect("the wrist diverges");
    assert!(wrist > 0 && wrist < 2000, "{wrist}");
}

#[test]
fn what_the_lanes_refuse() {
    let physics = Timing {
        sampling: Sampling::Physics,
        ..timing(1.0, 2)
    };
    let paper = run(0.3, [0.0, 90.0, 0.0], [0.0, -9.81], 0.2);
    assert_eq!(
        DrivenLanes::new(&physics, &paper).unwrap_err(),
        BatchError::Sampling
    );
    let mut two = ArmConfig::paper();
    two.segments.truncate(2);
    two.initial_angles_deg.truncate(2);
    let two = DrivenRun {
        arm: Arm::new(two).unwrap(),
        ..paper.clone()
    };
    assert!(!two.batchable() && paper.batchable());
    let mut lanes = DrivenLanes::new(&timing(1.0, 1), &paper).unwrap();
    assert_eq!(
        lanes.load(3, &two).unwrap_err(),
        BatchError::NotBatchable(3)
    );
}
