//! Four rigid arms stepped by torques from outside the lanes: the batched
//! engine's arm without its controller or metrics, for a caller that
//! computes every arm's torques itself (the Python package's vector
//! environment). Each lane is the bits of
//! [`Stepping`](crate::sim::driver::Stepping) over a
//! [`RigidArm`](crate::sim::engine::RigidArm) with semi-implicit Euler, at
//! one control step of the torques held: the torque's check, the engine's
//! sub-steps, then the state's check and the observation at the next
//! control time, each error the one that run alone would give.
//!
//! The lanes need not move together: [`DrivenLanes::step`] steps the lanes
//! a mask names and leaves the others as they are (an arm at its final
//! state, one waiting to be reloaded), so that each arm's episode is its
//! own.

use super::super::driver::{
    first_out_of_range, DriverError, Sampling, Timing, MAX_JOINT_RATE, MAX_TORQUE,
};
use super::super::engine::planar3::{Planar3, Trig3};
use super::super::engine::EngineError;
use super::super::lanes::{lane, mask, set, F64x4, Real, LANES};
use super::super::model::Arm;
use super::super::target::{Shifted, Target, VerticalSine};
use super::BatchError;

/// One arm's run in a lane: a 3-segment arm whose closed-form dynamics can
/// be built, starting at rest in its initial posture, under `gravity`
/// (m/s^2, world x-y), tracking `target` (the paper's task, possibly
/// started part-way through its cycle).
#[derive(Debug, Clone)]
pub struct DrivenRun {
    /// The arm.
    pub arm: Arm,
    /// Gravity (m/s^2).
    pub gravity: [f64; 2],
    /// The task.
    pub target: Shifted<VerticalSine>,
}

impl DrivenRun {
    /// Whether the run can go in a lane (a 3-segment arm whose closed form
    /// exists: finite gravity).
    pub fn batchable(&self) -> bool {
        matches!(Planar3::new(&self.arm, self.gravity), Ok(Some(_)))
    }

    fn chain(&self) -> Result<Planar3, BatchError> {
        match Planar3::new(&self.arm, self.gravity) {
            Ok(Some(c)) => Ok(c),
            _ => Err(BatchError::NotBatchable(0)),
        }
    }
}

/// What a lane's arm shows at its control step: the driver's observation
/// (joint state, posture and target) as
/// [`Stepping::observe`](crate::sim::driver::Stepping::observe) gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivenObservation {
    /// The control step k and its time t_k (s).
    pub step: usize,
    /// See [`DrivenObservation::step`].
    pub t: f64,
    /// Joint angles (rad) and rates (rad/s).
    pub theta: [f64; 3],
    /// See [`DrivenObservation::theta`].
    pub omega: [f64; 3],
    /// The fingertip and the target (m, world x-y).
    pub fingertip: [f64; 2],
    /// See [`DrivenObservation::fingertip`].
    pub target: [f64; 2],
    /// cos and sin of each segment's absolute angle, shoulder outwards.
    pub cos: [f64; 3],
    /// See [`DrivenObservation::cos`].
    pub sin: [f64; 3],
}

/// A lane's run and where it is.
#[derive(Debug, Clone)]
struct Driven {
    target: Shifted<VerticalSine>,
    /// The segment lengths (m).
    lengths: [f64; 3],
    /// The control step of the state the lane holds.
    k: usize,
    /// The target (m) at step k.
    at: [f64; 2],
}

/// Up to four arms ([`DrivenRun`]) in the lanes, each at its own control
/// step of one time grid.
#[derive(Debug, Clone)]
pub struct DrivenLanes {
    timing: Timing,
    steps: usize,
    h: F64x4,
    chains: [Planar3; LANES],
    model: Planar3<F64x4>,
    q: [F64x4; 3],
    qd: [F64x4; 3],
    trig: Trig3<F64x4>,
    runs: [Option<Driven>; LANES],
}

impl DrivenLanes {
    /// Four free lanes on the time grid of `timing`, their dynamics set to
    /// `first`'s until loaded.
    ///
    /// # Errors
    ///
    /// [`BatchError::Sampling`] for a grid sampled inside the control
    /// period (whose states the driver checks and the lanes do not see),
    /// [`BatchError::NotBatchable`] for a run that cannot go in a lane.
    pub fn new(timing: &Timing, first: &DrivenRun) -> Result<DrivenLanes, BatchError> {
        if timing.sampling == Sampling::Physics && timing.substeps > 1 {
            return Err(BatchError::Sampling);
        }
        let chain = first.chain()?;
        let chains: [Planar3; LANES] = std::array::from_fn(|_| chain.clone());
        let q = first.arm.initial_angles();
        let q = [0, 1, 2].map(|j| F64x4::splat(q[j]));
        Ok(DrivenLanes {
            timing: *timing,
            steps: timing.steps(),
            h: F64x4::splat(timing.physics_step()),
            model: Planar3::lanes(std::array::from_fn(|i| &chains[i])),
            chains,
            trig: Trig3::lanes(&q),
            q,
            qd: [F64x4::splat(0.0); 3],
            runs: std::array::from_fn(|_| None),
        })
    }

    /// Puts `run` into lane `i` (whatever it held), at rest in its initial
    /// posture at step 0, and checks that state as the driver does.
    ///
    /// # Errors
    ///
    /// [`BatchError::NotBatchable`] (naming lane `i`) for a run that
    /// cannot go in a lane; a [`DriverError`] for an initial state out of
    /// range (then the lane is free).
    pub fn load(
        &mut self,
        i: usize,
        run: &DrivenRun,
    ) -> Result<Result<(), DriverError>, BatchError> {
        self.chains[i] = run.chain().map_err(|_| BatchError::NotBatchable(i))?;
        self.model = Planar3::lanes(std::array::from_fn(|l| &self.chains[l]));
        let start = run.arm.initial_angles();
        for j in 0..3 {
            set(&mut self.q[j], i, start[j]);
            set(&mut self.qd[j], i, 0.0);
        }
        self.trig = Trig3::lanes(&self.q);
        let l = run.arm.lengths();
        self.runs[i] = Some(Driven {
            lengths: [l[0], l[1], l[2]],
            at: run.target.position(self.timing.time(0)),
            target: run.target.clone(),
            k: 0,
        });
        Ok(self.check_state(i))
    }

    /// Whether lane `i` holds a run.
    pub fn is_loaded(&self, i: usize) -> bool {
        self.runs[i].is_some()
    }

    /// Whether lane `i`'s run is at its final state (t = duration), where
    /// it takes no torques.
    pub fn is_final(&self, i: usize) -> bool {
        self.runs[i].as_ref().is_some_and(|r| r.k == self.steps)
    }

    /// Lane `i`'s observation at its control step, if it holds a run.
    pub fn observation(&self, i: usize) -> Option<DrivenObservation> {
        let run = self.runs[i].as_ref()?;
        let at = |v: &[F64x4; 3]| v.map(|x| lane(x, i));
        let (cos, sin) = (at(&self.trig.cphi), at(&self.trig.sphi));
        let lengths = run.lengths;
        // Kinematics::set_pose_from_directions, in its order.
        let mut tip = [0.0; 2];
        for j in 0..3 {
            tip[0] += lengths[j] * sin[j];
            tip[1] += -lengths[j] * cos[j];
        }
        Some(DrivenObservation {
            step: run.k,
            t: self.timing.time(run.k),
            theta: at(&self.q),
            omega: at(&self.qd),
            fingertip: tip,
            target: run.at,
            cos,
            sin,
        })
    }

    /// Holds `tau[i]` (N m) over one control period in every lane `i` that
    /// `active` names, holds a run and is not at its final state, and
    /// leaves every other lane as it is. A stepped lane's outcome is the
    /// driver's: a torque or a state out of range, or a singular mass
    /// matrix, ends its run (the lane is then free) with the error the run
    /// alone would give.
    pub fn step(
        &mut self,
        tau: &[[f64; 3]; LANES],
        active: [bool; LANES],
    ) -> [Result<(), DriverError>; LANES] {
        let mut out: [Result<(), DriverError>; LANES] = std::array::from_fn(|_| Ok(()));
        let mut moving: [bool; LANES] =
            std::array::from_fn(|i| active[i] && self.is_loaded(i) && !self.is_final(i));
        let mut held = [F64x4::splat(0.0); 3];
        for i in 0..LANES {
            if !moving[i] {
                continue;
            }
            let (k, t) = self.step_and_time(i);
            if let Some(what) = first_out_of_range("tau", &tau[i], MAX_TORQUE) {
                out[i] = Err(DriverError::Diverged { step: k, t, what });
                self.free(i, &mut moving);
                continue;
            }
            for j in 0..3 {
                set(&mut held[j], i, tau[i][j]);
            }
        }
        if !moving.iter().any(|m| *m) {
            return out;
        }
        self.integrate(&held, &mut moving, &mut out);
        for i in (0..LANES).filter(|&i| moving[i]) {
            if let Some(run) = self.runs[i].as_mut() {
                run.k += 1;
                run.at = run.target.position(self.timing.time(run.k));
            }
            if let Err(e) = self.check_state(i) {
                out[i] = Err(e);
            }
        }
        out
    }

    /// The engine's sub-steps (`RigidArm::step`, semi-implicit Euler) of
    /// the moving lanes under `tau`; the other lanes keep their state. A
    /// moving lane whose mass matrix is singular ends with the engine's
    /// error.
    fn integrate(
        &mut self,
        tau: &[F64x4; 3],
        moving: &mut [bool; LANES],
        out: &mut [Result<(), DriverError>; LANES],
    ) {
        for _ in 0..self.timing.substeps {
            let (q0, qd0) = (self.q, self.qd);
            let (qdd, ok) = self.model.joint_accelerations(&self.trig, &self.qd, tau);
            let failed: [bool; LANES] = std::array::from_fn(|i| moving[i] && lane(ok, i) == 0.0);
            for i in (0..LANES).filter(|&i| failed[i]) {
                let (step, t) = self.step_and_time(i);
                let source = EngineError::SingularMassMatrix {
                    q: self.q.map(|x| lane(x, i)).to_vec(),
                };
                out[i] = Err(DriverError::Engine { step, t, source });
            }
            let m = mask(*moving);
            for j in 0..3 {
                let qd = self.qd[j] + self.h * qdd[j];
                let q = self.q[j] + self.h * qd;
                self.qd[j] = Real::select(m, qd, qd0[j]);
                self.q[j] = Real::select(m, q, q0[j]);
            }
            self.trig = Trig3::lanes(&self.q);
            for i in (0..LANES).filter(|&i| failed[i]) {
                self.free(i, moving);
            }
        }
    }

    /// The driver's check of lane `i`'s state (`read_state`): the angles
    /// finite, the rates within [`MAX_JOINT_RATE`]; out of range, the run
    /// ends there, the lane free.
    fn check_state(&mut self, i: usize) -> Result<(), DriverError> {
        let theta = self.q.map(|x| lane(x, i));
        let omega = self.qd.map(|x| lane(x, i));
        let what = first_out_of_range("theta", &theta, f64::MAX)
            .or_else(|| first_out_of_range("omega", &omega, MAX_JOINT_RATE));
        match what {
            None => Ok(()),
            Some(what) => {
                let (step, t) = self.step_and_time(i);
                self.free(i, &mut [false; LANES]);
                Err(DriverError::Diverged { step, t, what })
            }
        }
    }

    fn step_and_time(&self, i: usize) -> (usize, f64) {
        let k = self.runs[i].as_ref().map_or(0, |r| r.k);
        (k, self.timing.time(k))
    }

    /// Frees lane `i` (no longer moving), its state set to harmless values
    /// (at rest, straight down) so that the lanes' arithmetic stays on its
    /// fast path.
    fn free(&mut self, i: usize, moving: &mut [bool; LANES]) {
        self.runs[i] = None;
        moving[i] = false;
        for j in 0..3 {
            set(&mut self.q[j], i, 0.0);
            set(&mut self.qd[j], i, 0.0);
        }
        self.trig = Trig3::lanes(&self.q);
    }
}
