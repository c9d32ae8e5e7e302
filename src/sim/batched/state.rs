//! The lanes' state for [`super::run_stream`]: each lane's run (its step,
//! open window and recorder), the arm's state and constants as four lanes
//! and the controller's ([`Eq1Lanes`]), each set from its run when the run
//! takes the lane, and the tabulated targets.

use super::super::driver::Timing;
use super::super::engine::planar3::Planar3;
use super::super::lanes::{lane, set, F64x4, LANES};
use super::super::metrics::{Extent, MetricsRecorder, Window};
use super::super::model::Arm;
use super::super::target::{Target, VerticalSine};
use super::eq1::Eq1Lanes;
use super::{LaneOutcome, LaneRun, LaneStream};

/// The open window's sums, in lanes (see [`Window`]).
#[derive(Clone, Copy)]
pub(super) struct LaneWindow {
    pub(super) work_abs: F64x4,
    pub(super) work_pos: F64x4,
    pub(super) err2: F64x4,
    pub(super) y_lo: F64x4,
    pub(super) y_hi: F64x4,
    pub(super) tau1_lo: F64x4,
    pub(super) tau1_hi: F64x4,
    pub(super) angle: F64x4,
}

impl LaneWindow {
    pub(super) fn new() -> LaneWindow {
        let (lo, hi) = (F64x4::splat(f64::INFINITY), F64x4::splat(f64::NEG_INFINITY));
        LaneWindow {
            work_abs: F64x4::splat(0.0),
            work_pos: F64x4::splat(0.0),
            err2: F64x4::splat(0.0),
            y_lo: lo,
            y_hi: hi,
            tau1_lo: lo,
            tau1_hi: hi,
            angle: F64x4::splat(0.0),
        }
    }

    pub(super) fn lane(&self, i: usize, count: usize) -> Window {
        Window {
            count,
            work_abs: lane(self.work_abs, i),
            work_pos: lane(self.work_pos, i),
            err2: lane(self.err2, i),
            y: Extent {
                lo: lane(self.y_lo, i),
                hi: lane(self.y_hi, i),
            },
            tau1: Extent {
                lo: lane(self.tau1_lo, i),
                hi: lane(self.tau1_hi, i),
            },
            angle: lane(self.angle, i),
        }
    }
}

/// While a lane is free and the stream had nothing for it, the stream is
/// asked again every this many control steps (asking takes a lock in a
/// caller that pools runs from many threads).
pub(super) const POLL_STEPS: usize = 32;

/// The longest run whose target positions are tabulated once per target
/// (16 MB); a longer one computes its target at every step.
pub(super) const TABLE_MAX_STEPS: usize = 1 << 20;

/// A run in a lane: the stream's id, where the run is, its metrics.
pub(super) struct Slot {
    pub(super) id: usize,
    pub(super) run: LaneRun,
    /// The run's control step.
    pub(super) k: usize,
    /// Steps in its open window.
    pub(super) count: usize,
    pub(super) recorder: MetricsRecorder,
    /// Its target's table in [`Lanes::tables`], if tabulated.
    pub(super) table: Option<usize>,
}

/// The lanes' per-run constants and state: each lane set from its run when
/// the run is loaded ([`Lanes::load`]).
pub(super) struct Lanes {
    pub(super) slots: [Option<Slot>; LANES],
    pub(super) chains: [Planar3; LANES],
    pub(super) model: Planar3<F64x4>,
    pub(super) q: [F64x4; 3],
    pub(super) qd: [F64x4; 3],
    pub(super) initial: [F64x4; 3],
    /// The segment lengths l and -l (m).
    pub(super) len: [F64x4; 3],
    pub(super) neg_len: [F64x4; 3],
    /// The controller's constants and state.
    pub(super) law: Eq1Lanes,
    pub(super) window: LaneWindow,
    /// Each tabulated target and its position at every control step.
    pub(super) tables: Vec<(VerticalSine, Vec<[f64; 2]>)>,
}

pub(super) fn chain(arm: &Arm, g: [f64; 2]) -> Planar3 {
    Planar3::new(arm, g)
        .ok()
        .flatten()
        .expect("checked batchable")
}

impl Lanes {
    /// Lanes holding copies of `first` (never reported) until loaded.
    pub(super) fn new(first: &LaneRun) -> Lanes {
        let c = chain(&first.arm, first.gravity);
        let chains: [Planar3; LANES] = std::array::from_fn(|_| c.clone());
        let model = Planar3::lanes(std::array::from_fn(|i| &chains[i]));
        let zero = [F64x4::splat(0.0); 3];
        Lanes {
            slots: std::array::from_fn(|_| None),
            chains,
            model,
            q: zero,
            qd: zero,
            initial: zero,
            len: zero,
            neg_len: zero,
            law: Eq1Lanes::new(),
            window: LaneWindow::new(),
            tables: Vec::new(),
        }
    }

    /// Puts run `id` into the free lane `i`, at rest in its initial
    /// posture at step 0 with a fresh recorder; the caller rebuilds
    /// [`Lanes::model`] and the trigonometry.
    pub(super) fn load(
        &mut self,
        i: usize,
        (id, run): (usize, LaneRun),
        recorder: MetricsRecorder,
        timing: &Timing,
    ) {
        assert!(run.batchable(), "a stream's run must be batchable");
        self.chains[i] = chain(&run.arm, run.gravity);
        let arm = &run.arm;
        let start = arm.initial_angles();
        for j in 0..3 {
            set(&mut self.len[j], i, arm.lengths()[j]);
            set(&mut self.neg_len[j], i, -arm.lengths()[j]);
            set(&mut self.initial[j], i, start[j]);
        }
        self.rest(i);
        self.law.load(i, &run.law);
        self.reset_window(i);
        let steps = timing.steps();
        let table = if steps < TABLE_MAX_STEPS {
            let found = self.tables.iter().position(|(t, _)| *t == run.target);
            Some(found.unwrap_or_else(|| {
                let at = (0..=steps).map(|k| run.target.position(timing.time(k)));
                self.tables.push((run.target.clone(), at.collect()));
                self.tables.len() - 1
            }))
        } else {
            None
        };
        self.slots[i] = Some(Slot {
            id,
            run,
            k: 0,
            count: 0,
            recorder,
            table,
        });
    }

    /// Sets lane `i` back to its run's initial state, so that it computes
    /// harmless values (no NaN, no slow path) while it has no run.
    pub(super) fn rest(&mut self, i: usize) {
        for j in 0..3 {
            let start = lane(self.initial[j], i);
            set(&mut self.q[j], i, start);
            set(&mut self.qd[j], i, 0.0);
        }
        self.law.free(i);
    }

    /// Empties lane `i`'s open window.
    pub(super) fn reset_window(&mut self, i: usize) {
        let w = &mut self.window;
        for v in [&mut w.work_abs, &mut w.work_pos, &mut w.err2, &mut w.angle] {
            set(v, i, 0.0);
        }
        for v in [&mut w.y_lo, &mut w.tau1_lo] {
            set(v, i, f64::INFINITY);
        }
        for v in [&mut w.y_hi, &mut w.tau1_hi] {
            set(v, i, f64::NEG_INFINITY);
        }
    }

    /// Ends lane `i`'s run with `outcome` and frees the lane.
    pub(super) fn end<S: LaneStream>(
        &mut self,
        i: usize,
        stream: &mut S,
        outcome: impl FnOnce(Slot) -> LaneOutcome,
    ) {
        if let Some(slot) = self.slots[i].take() {
            let id = slot.id;
            stream.finish(id, outcome(slot));
        }
        self.rest(i);
    }

    pub(super) fn live(&self) -> [bool; LANES] {
        std::array::from_fn(|i| self.slots[i].is_some())
    }

    /// The step and time of each lane's run (0 for a free lane).
    pub(super) fn steps_and_times(&self, timing: &Timing) -> ([usize; LANES], [f64; LANES]) {
        let k = std::array::from_fn(|i| self.slots[i].as_ref().map_or(0, |s| s.k));
        (k, k.map(|k| timing.time(k)))
    }
}
