//! The batched engine's loop, stage by stage, each the scalar code's step
//! in its order ([`crate::sim::driver::run_with`] over a
//! [`crate::sim::engine::RigidArm`], with the metrics as observer): free
//! lanes take the stream's next runs ([`Batch::refill`]); then, per control
//! step ([`Batch::step`]), each run's load and lesion at its step, the
//! state's check, the runs at their last step ended, the posture and the
//! target, the controller ([`super::eq1`]), the torque's check, the metrics,
//! the observer, and the engine's sub-steps (with every physics step
//! sampled, each sub-step after the first preceded by the state's check,
//! the metrics and the observer at its time, [`Batch::sample_inside`]).

use super::super::driver::{
    first_out_of_range, DriverError, Sample, Sampling, Timing, MAX_JOINT_RATE, MAX_TORQUE,
};
use super::super::engine::planar3::{Planar3, Trig3};
use super::super::engine::EngineError;
use super::super::lanes::{lane, lanes, set, F64x4, Real, LANES};
use super::super::metrics::{CycleLimits, MetricsRecorder};
use super::super::target::Target;
use super::eq1::Seen;
use super::state::{chain, Lanes, POLL_STEPS};
use super::{LaneRun, LaneStream};

/// The lanes and what every step of the batch shares.
pub(super) struct Batch<'t> {
    st: Lanes,
    trig: Trig3<F64x4>,
    timing: &'t Timing,
    window_steps: usize,
    limits: Option<CycleLimits>,
    /// Steps since the batch began (when free lanes ask for runs).
    tick: usize,
    /// The control period, the physics step and the time between two
    /// samples (s), in every lane.
    vdt: F64x4,
    vh: F64x4,
    vs: F64x4,
}

/// The steps' bounds in every lane: the largest double (a finite angle),
/// the largest joint rate and torque of a run that has not diverged, and a
/// mask of all ones.
struct Bounds {
    fmax: F64x4,
    rate: F64x4,
    torque: F64x4,
    all_ones: F64x4,
}

const BOUNDS: fn() -> Bounds = || Bounds {
    fmax: F64x4::splat(f64::MAX),
    rate: F64x4::splat(MAX_JOINT_RATE),
    torque: F64x4::splat(MAX_TORQUE),
    all_ones: F64x4::splat(f64::from_bits(u64::MAX)),
};

impl<'t> Batch<'t> {
    /// The batch of `first` in lane 0 (the other lanes free).
    pub(super) fn new(
        first: (usize, LaneRun),
        timing: &'t Timing,
        window_steps: usize,
        limits: Option<CycleLimits>,
    ) -> Batch<'t> {
        let st = Lanes::new(&first.1);
        let mut batch = Batch {
            trig: Trig3::lanes(&st.q),
            st,
            timing,
            window_steps,
            limits,
            tick: 0,
            vdt: F64x4::splat(timing.control_period),
            vh: F64x4::splat(timing.physics_step()),
            vs: F64x4::splat(timing.sample_period()),
        };
        let recorder = batch.recorder();
        batch.st.load(0, first, recorder, timing);
        batch.trig = Trig3::lanes(&batch.st.q);
        batch
    }

    /// A fresh metrics recorder of one run.
    fn recorder(&self) -> MetricsRecorder {
        let t = self.timing;
        let m = MetricsRecorder::with_capacity(
            self.window_steps,
            t.sample_period(),
            t.samples() / self.window_steps + 1,
        );
        match self.limits {
            Some(l) => m.with_limits(l),
            None => m,
        }
    }

    /// Free lanes take the stream's next runs: at once when every lane is
    /// free, otherwise every [`POLL_STEPS`] steps. Whether any lane has a
    /// run (when none has, the stream had nothing and the batch is done).
    pub(super) fn refill<S: LaneStream>(&mut self, stream: &mut S) -> bool {
        let free = self.st.live().iter().filter(|l| !**l).count();
        if free > 0 && (free == LANES || self.tick % POLL_STEPS == 0) {
            let mut loaded = false;
            for i in 0..LANES {
                if self.st.slots[i].is_none() {
                    let Some(next) = stream.next_run() else { break };
                    let recorder = self.recorder();
                    self.st.load(i, next, recorder, self.timing);
                    loaded = true;
                }
            }
            if loaded {
                self.st.model = Planar3::lanes(std::array::from_fn(|i| &self.st.chains[i]));
                self.trig = Trig3::lanes(&self.st.q);
            }
        }
        if self.st.live().iter().all(|l| !*l) {
            return false;
        }
        self.tick = self.tick.wrapping_add(1);
        true
    }

    /// One control step of every lane's run.
    pub(super) fn step<S: LaneStream>(&mut self, stream: &mut S) {
        let b = BOUNDS();
        self.interventions();
        let (k, t) = self.st.steps_and_times(self.timing);
        self.check_state(stream, &b, &k, &t);
        self.end_completed(stream);
        if !self.st.live().iter().any(|a| *a) {
            return;
        }
        let (tip, target) = self.pose_and_target(&t, true);
        let seen = Seen {
            cphi: &self.trig.cphi,
            sphi: &self.trig.sphi,
            len: &self.st.len,
            tip,
            target,
            q: &self.st.q,
            qd: &self.st.qd,
        };
        let (q, qd) = (self.st.q, self.st.qd);
        let mut tau = self.st.law.torque(&seen, self.vdt);
        self.check_torque(stream, &b, &mut tau, &k, &t);
        self.measure(stream, [tip, target], &q, &qd, &tau);
        if S::OBSERVES {
            let per = self.timing.samples_per_period();
            let samples = k.map(|k| k * per);
            self.observe(stream, [tip, target], (&q, &qd, &tau), &samples, &t);
        }
        self.integrate(stream, &tau, &k, &t);
        for slot in self.st.slots.iter_mut().flatten() {
            slot.k += 1;
        }
    }

    /// Each run's load and lesion at its step (the scalar run's
    /// intervention, at the start of the step).
    fn interventions(&mut self) {
        let steps = self.timing.steps();
        let mut reloaded = false;
        for i in 0..LANES {
            let Some(slot) = self.st.slots[i].as_mut() else {
                continue;
            };
            let k = slot.k;
            if k >= steps {
                continue;
            }
            if let Some((at, arm)) = &slot.run.load {
                if *at == k {
                    self.st.chains[i] = chain(arm, slot.run.gravity);
                    reloaded = true;
                }
            }
            if let Some((at, lesion)) = slot.run.lesion {
                if at == k {
                    self.st.law.lesion(i, lesion);
                }
            }
        }
        if reloaded {
            self.st.model = Planar3::lanes(std::array::from_fn(|i| &self.st.chains[i]));
        }
    }

    /// The state's check (the driver's `read_state`), lane by lane where
    /// the lanes' test fails: a lane out of range ends diverged.
    fn check_state<S: LaneStream>(
        &mut self,
        stream: &mut S,
        b: &Bounds,
        k: &[usize; LANES],
        t: &[f64; LANES],
    ) {
        let st = &mut self.st;
        let mut ok = b.all_ones;
        for j in 0..3 {
            ok = F64x4::and(
                ok,
                F64x4::and(st.q[j].abs().le(b.fmax), st.qd[j].abs().le(b.rate)),
            );
        }
        if ok.all() {
            return;
        }
        for i in (0..LANES).filter(|&i| lane(ok, i) == 0.0) {
            let (theta, omega) = (st.q.map(|x| lane(x, i)), st.qd.map(|x| lane(x, i)));
            st.end(i, stream, |_| {
                let what = first_out_of_range("theta", &theta, f64::MAX)
                    .or_else(|| first_out_of_range("omega", &omega, MAX_JOINT_RATE))
                    .expect("a lane out of range");
                Err(DriverError::Diverged {
                    step: k[i],
                    t: t[i],
                    what,
                })
            });
        }
        self.trig = Trig3::lanes(&st.q);
    }

    /// Runs at their last step end here, with their cycles.
    fn end_completed<S: LaneStream>(&mut self, stream: &mut S) {
        let steps = self.timing.steps();
        for i in 0..LANES {
            if self.st.slots[i].as_ref().is_some_and(|s| s.k == steps) {
                self.st
                    .end(i, stream, |s| Ok((s.recorder.into_cycles(), None)));
            }
        }
    }

    /// The fingertip (`Kinematics::set_pose_from_directions`) and the
    /// target of every lane at its run's time `t` (m): the target from the
    /// run's table at its control step when `at_control_step` and it has
    /// one (the same values), else computed at `t`.
    fn pose_and_target(&self, t: &[f64; LANES], at_control_step: bool) -> ([F64x4; 2], [F64x4; 2]) {
        let st = &self.st;
        let (c, s) = (self.trig.cphi, self.trig.sphi);
        let mut tip = [F64x4::splat(0.0); 2];
        for j in 0..3 {
            tip[0] += st.len[j] * s[j];
            tip[1] += st.neg_len[j] * c[j];
        }
        let p: [[f64; 2]; LANES] = std::array::from_fn(|i| match &st.slots[i] {
            Some(slot) => match slot.table.filter(|_| at_control_step) {
                Some(ti) => st.tables[ti].1[slot.k],
                None => slot.run.target.position(t[i]),
            },
            None => [0.0; 2],
        });
        (tip, [lanes(p.map(|p| p[0])), lanes(p.map(|p| p[1]))])
    }

    /// The torque's check (the driver's, before it is applied): a lane out
    /// of range ends diverged, its torque zeroed.
    fn check_torque<S: LaneStream>(
        &mut self,
        stream: &mut S,
        b: &Bounds,
        tau: &mut [F64x4; 3],
        k: &[usize; LANES],
        t: &[f64; LANES],
    ) {
        let tau_ok = tau
            .iter()
            .fold(b.all_ones, |m, x| F64x4::and(m, x.abs().le(b.torque)));
        if tau_ok.all() {
            return;
        }
        for i in (0..LANES).filter(|&i| lane(tau_ok, i) == 0.0) {
            let torque = tau.map(|x| lane(x, i));
            self.st.end(i, stream, |_| {
                let what =
                    first_out_of_range("tau", &torque, MAX_TORQUE).expect("a lane out of range");
                Err(DriverError::Diverged {
                    step: k[i],
                    t: t[i],
                    what,
                })
            });
            for x in tau.iter_mut() {
                set(x, i, 0.0);
            }
        }
    }

    /// The metrics (`MetricsRecorder::observe`): the open window's sums,
    /// and each lane's window closed at its end, a run its limits abandon
    /// ended there.
    fn measure<S: LaneStream>(
        &mut self,
        stream: &mut S,
        [tip, target]: [[F64x4; 2]; 2],
        q: &[F64x4; 3],
        qd: &[F64x4; 3],
        tau: &[F64x4; 3],
    ) {
        // The recorder's dt: the time between two samples.
        let vs = self.vs;
        let w = &mut self.st.window;
        for j in 0..3 {
            let p = tau[j] * qd[j];
            w.work_abs += p.abs() * vs;
            w.work_pos += p.max(F64x4::splat(0.0)) * vs;
        }
        let (ex, ey) = (tip[0] - target[0], tip[1] - target[1]);
        w.err2 += ex * ex + ey * ey;
        w.y_lo = w.y_lo.min(tip[1]);
        w.y_hi = w.y_hi.max(tip[1]);
        w.tau1_lo = w.tau1_lo.min(tau[0]);
        w.tau1_hi = w.tau1_hi.max(tau[0]);
        let with_angle = self.limits.is_some();
        if with_angle {
            for x in q {
                let a = x.abs();
                w.angle = F64x4::select(a.gt(w.angle), a, w.angle);
            }
        }
        let st = &mut self.st;
        for i in 0..LANES {
            let Some(slot) = st.slots[i].as_mut() else {
                continue;
            };
            slot.count += 1;
            if slot.count < self.window_steps {
                continue;
            }
            debug_assert_eq!(slot.recorder.has_limits(), with_angle);
            let closed = st.window.lane(i, slot.count);
            slot.count = 0;
            if slot.recorder.push_window(closed).is_err() {
                st.end(i, stream, |s| {
                    let r = &s.recorder;
                    Ok((r.cycles().to_vec(), r.abandoned().cloned()))
                });
            }
            st.reset_window(i);
        }
    }

    /// Each lane's sample to the stream, as sample `k` (the control step,
    /// or the physics step with [`super::super::driver::Sampling::Physics`])
    /// at time `t`.
    fn observe<S: LaneStream>(
        &self,
        stream: &mut S,
        [tip, target]: [[F64x4; 2]; 2],
        (q, qd, tau): (&[F64x4; 3], &[F64x4; 3], &[F64x4; 3]),
        k: &[usize; LANES],
        t: &[f64; LANES],
    ) {
        for i in 0..LANES {
            let Some(slot) = &self.st.slots[i] else {
                continue;
            };
            let at = |v: &[F64x4; 3]| v.map(|x| lane(x, i));
            let (theta, omega, torque) = (at(q), at(qd), at(tau));
            let sample = Sample {
                step: k[i],
                t: t[i],
                fingertip: [lane(tip[0], i), lane(tip[1], i)],
                target: [lane(target[0], i), lane(target[1], i)],
                theta: &theta,
                omega: &omega,
                tau: &torque,
            };
            stream.observe(slot.id, &sample);
        }
    }

    /// The engine's sub-steps (`RigidArm::step`, semi-implicit Euler): a
    /// lane whose mass matrix is singular ends with the engine's error.
    /// With [`Sampling::Physics`], the state inside the period is sampled
    /// before each sub-step after the first ([`Batch::sample_inside`]).
    fn integrate<S: LaneStream>(
        &mut self,
        stream: &mut S,
        tau: &[F64x4; 3],
        k: &[usize; LANES],
        t: &[f64; LANES],
    ) {
        let inside = self.timing.sampling == Sampling::Physics;
        for j in 0..self.timing.substeps as usize {
            if j > 0 && inside {
                self.sample_inside(stream, tau, k, j);
            }
            let (st, vh) = (&mut self.st, self.vh);
            let (qdd, ok) = st.model.joint_accelerations(&self.trig, &st.qd, tau);
            let failed: Vec<usize> = (0..LANES).filter(|&i| lane(ok, i) == 0.0).collect();
            for &i in &failed {
                let angles = st.q.map(|x| lane(x, i)).to_vec();
                if let Some(slot) = st.slots[i].take() {
                    let source = EngineError::SingularMassMatrix { q: angles };
                    let (step, t) = (k[i], t[i]);
                    stream.finish(slot.id, Err(DriverError::Engine { step, t, source }));
                }
            }
            for j in 0..3 {
                st.qd[j] += vh * qdd[j];
                st.q[j] += vh * st.qd[j];
            }
            for &i in &failed {
                st.rest(i);
            }
            self.trig = Trig3::lanes(&st.q);
        }
    }

    /// The sample at physics step `j` (> 0) of control step `k`'s period,
    /// as the driver's `Stepping::apply` takes it with
    /// [`Sampling::Physics`]: the state checked at its time (a lane out of
    /// range ends diverged, at control step `k`), then the metrics and the
    /// observer under the torque `tau` held since the period began.
    fn sample_inside<S: LaneStream>(
        &mut self,
        stream: &mut S,
        tau: &[F64x4; 3],
        k: &[usize; LANES],
        j: usize,
    ) {
        let per = self.timing.substeps as usize;
        let h = self.timing.physics_step();
        let samples: [usize; LANES] = k.map(|k| k * per + j);
        let ts = samples.map(|i| i as f64 * h);
        self.check_state(stream, &BOUNDS(), k, &ts);
        if !self.st.live().iter().any(|a| *a) {
            return;
        }
        let (tip, target) = self.pose_and_target(&ts, false);
        let (q, qd) = (self.st.q, self.st.qd);
        self.measure(stream, [tip, target], &q, &qd, tau);
        if S::OBSERVES {
            self.observe(stream, [tip, target], (&q, &qd, tau), &samples, &ts);
        }
    }
}
