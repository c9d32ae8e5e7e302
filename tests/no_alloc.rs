//! No heap allocation in the per-step loop: a counting global allocator sees
//! zero allocations between an early step and the last one, with the metrics
//! and the CSV writer attached. (ODE's own memory, in C, is its step arena,
//! allocated once per world and reused; this counts Rust's allocations.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use tacit_reach::config::{Config, ControllerKind};
use tacit_reach::driver::{self, Observer, Sample};
use tacit_reach::engine::OdeArm;
use tacit_reach::experiment::CsvSeries;
use tacit_reach::kinematics::Kinematics;
use tacit_reach::metrics::MetricsRecorder;
use tacit_reach::ode::World;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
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
                self.seen[i] = ALLOCATIONS.load(Ordering::Relaxed);
            }
        }
        Ok(())
    }
}

#[test]
fn the_ode_step_loop_does_not_allocate() {
    let config = Config::load(None, &["sim.duration=10".into()]).unwrap();
    let arm = config.arm().unwrap();
    let kin = Kinematics::new(arm.lengths());
    let timing = config.timing();
    let dir = tempfile::tempdir().unwrap();
    let world = World::new();
    let mut ode = OdeArm::new(&world, &arm, &config.ode_settings()).unwrap();
    let mut ctrl = config.controller(ControllerKind::Tacit);
    let mut metrics = MetricsRecorder::with_capacity(config.window_steps(), 1e-3, 6);
    let mut csv = CsvSeries::create(&dir.path().join("a.csv"), 3).unwrap();
    let last = timing.steps() - 1;
    let mut probe = Probe {
        at: [100, last],
        seen: [0, 0],
    };
    driver::run(
        &mut ode,
        &mut ctrl,
        &config.target,
        &kin,
        &timing,
        &mut (&mut probe, (&mut metrics, &mut csv)),
    )
    .unwrap();
    assert!(probe.seen[0] > 0, "the probe ran");
    assert_eq!(
        probe.seen[1] - probe.seen[0],
        0,
        "allocations between step 100 and step {last}"
    );
    assert_eq!(metrics.cycles().len(), 5);
    csv.finish().unwrap();
}
