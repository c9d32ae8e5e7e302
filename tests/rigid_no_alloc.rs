//! No heap allocation per step in the rigid engine: a counting global
//! allocator (counting on this thread only, so that the test harness does not
//! interfere) sees zero allocations over 1000 steps of either integrator, and
//! none in the driver loop with the metrics attached.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use tacit_reach::config::{Config, ControllerKind};
use tacit_reach::driver::{self, Observer, Sample};
use tacit_reach::engine::{Engine, Integrator, RigidArm};
use tacit_reach::kinematics::Kinematics;
use tacit_reach::metrics::MetricsRecorder;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: the slot may be gone while the thread exits.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(|n| n.get())
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Records the allocation counter at two steps.
struct Probe {
    at: [usize; 2],
    seen: [usize; 2],
}

impl Observer for Probe {
    fn observe(&mut self, s: &Sample<'_>) -> anyhow::Result<()> {
        for i in 0..2 {
            if s.step == self.at[i] {
                self.seen[i] = allocations();
            }
        }
        Ok(())
    }
}

#[test]
fn the_rigid_engine_does_not_allocate_per_step() {
    let config = Config::load(None, &["sim.duration=10".into()]).unwrap();
    let arm = config.arm().unwrap();
    for integrator in [Integrator::Sie, Integrator::Rk4] {
        let mut e = RigidArm::new(&arm, config.world.gravity, integrator).unwrap();
        let (mut q, mut w) = ([0.0; 3], [0.0; 3]);
        let before = allocations();
        for _ in 0..1000 {
            e.step(&[0.1, 0.2, -0.3], 1e-3).unwrap();
            e.angles(&mut q);
            e.rates(&mut w);
        }
        assert_eq!(
            allocations() - before,
            0,
            "{integrator}: allocations in 1000 steps"
        );

        let kin = Kinematics::new(arm.lengths());
        let timing = config.timing();
        let mut ctrl = config.controller(ControllerKind::Tacit);
        let mut metrics = MetricsRecorder::with_capacity(config.window_steps(), 1e-3, 6);
        let last = timing.steps() - 1;
        let mut probe = Probe {
            at: [100, last],
            seen: [0, 0],
        };
        driver::run(
            &mut e,
            &mut ctrl,
            &config.target,
            &kin,
            &timing,
            &mut (&mut probe, &mut metrics),
        )
        .unwrap();
        assert!(probe.seen[0] > 0, "the probe ran");
        assert_eq!(
            probe.seen[1] - probe.seen[0],
            0,
            "{integrator}: allocations between step 100 and step {last}"
        );
    }
}
