//! Runs from many searches pooled into the batched engine's lanes. Each
//! Nelder-Mead evaluation has two runs (PD and tacit), half a batch: the
//! searches of the local phase run side by side on their own threads, hand
//! their runs to a shared queue and wait, and `jobs` workers take the queued
//! runs four at a time (of one regime, so that they share a time grid) and
//! run them together ([`record_all`]). A run's record is the same whatever
//! it was batched with, so the searches, and the study, do not depend on the
//! pooling or on the threads' timing.

use std::collections::{HashMap, VecDeque};
use std::sync::{Condvar, Mutex};

use crate::config::ValidConfig;
use crate::experiment::RunError;
use crate::sim::control::ControllerKind;
use crate::sim::engine::EngineKind;
use crate::sim::lanes::LANES;
use crate::sim::metrics::CycleLimits;
use crate::study::evaluation::{record_all, RunRecord};

/// One queued run: its configuration and controller, the group it may be
/// batched in, and its ticket.
struct Request {
    config: ValidConfig,
    kind: ControllerKind,
    group: usize,
    ticket: u64,
}

#[derive(Default)]
struct Queue {
    pending: VecDeque<Request>,
    done: HashMap<u64, Result<RunRecord, RunError>>,
    next_ticket: u64,
    /// Searches still running, and how many of them wait for records.
    active: usize,
    waiting: usize,
    /// Set when a worker's runs panicked.
    failed: bool,
}

/// The shared queue of runs (see the module documentation).
pub(super) struct Runner {
    queue: Mutex<Queue>,
    changed: Condvar,
    engine: EngineKind,
    limits: Option<CycleLimits>,
}

impl Runner {
    /// A queue for `searches` searches, their runs on `engine` within
    /// `limits`.
    pub(super) fn new(searches: usize, engine: EngineKind, limits: Option<CycleLimits>) -> Runner {
        Runner {
            queue: Mutex::new(Queue {
                active: searches,
                ..Queue::default()
            }),
            changed: Condvar::new(),
            engine,
            limits,
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Queue> {
        self.queue.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The records of `runs` (of group `group`), run by the workers: what
    /// [`record_all`] gives.
    ///
    /// # Panics
    ///
    /// If a worker's runs panicked.
    pub(super) fn record(
        &self,
        runs: &[(&ValidConfig, ControllerKind)],
        group: usize,
    ) -> Vec<Result<RunRecord, RunError>> {
        let mut q = self.lock();
        let tickets: Vec<u64> = runs
            .iter()
            .map(|(config, kind)| {
                let ticket = q.next_ticket;
                q.next_ticket += 1;
                q.pending.push_back(Request {
                    config: (*config).clone(),
                    kind: *kind,
                    group,
                    ticket,
                });
                ticket
            })
            .collect();
        q.waiting += 1;
        self.changed.notify_all();
        while !tickets.iter().all(|t| q.done.contains_key(t)) {
            assert!(!q.failed, "a batch of the local phase's runs panicked");
            q = self.changed.wait(q).unwrap_or_else(|e| e.into_inner());
        }
        q.waiting -= 1;
        tickets
            .iter()
            .map(|t| q.done.remove(t).expect("a record per ticket"))
            .collect()
    }

    /// Marks one search finished (also when it panicked: a guard's drop).
    pub(super) fn finished(&self) {
        let mut q = self.lock();
        q.active -= 1;
        self.changed.notify_all();
    }

    /// A worker: takes queued runs, up to [`LANES`] of one group, once the
    /// queue holds a full batch or every running search waits, and runs
    /// them; returns when every search has finished.
    pub(super) fn work(&self) {
        loop {
            let batch: Vec<Request> = {
                let mut q = self.lock();
                loop {
                    let all_wait = q.waiting == q.active;
                    if q.pending.len() >= LANES || (!q.pending.is_empty() && all_wait) {
                        break;
                    }
                    if q.active == 0 || q.failed {
                        return;
                    }
                    q = self.changed.wait(q).unwrap_or_else(|e| e.into_inner());
                }
                let group = q.pending[0].group;
                let mut batch = Vec::with_capacity(LANES);
                let mut i = 0;
                while i < q.pending.len() && batch.len() < LANES {
                    if q.pending[i].group == group {
                        batch.extend(q.pending.remove(i));
                    } else {
                        i += 1;
                    }
                }
                batch
            };
            let runs: Vec<(&ValidConfig, ControllerKind)> =
                batch.iter().map(|r| (&r.config, r.kind)).collect();
            let records = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                record_all(&runs, self.engine, self.limits)
            }));
            let mut q = self.lock();
            match records {
                Ok(records) => {
                    for (r, record) in batch.iter().zip(records) {
                        q.done.insert(r.ticket, record);
                    }
                }
                Err(_) => q.failed = true,
            }
            self.changed.notify_all();
        }
    }
}

/// Calls [`Runner::finished`] when a search ends, however it ends.
struct Finished<'a>(&'a Runner);

impl Drop for Finished<'_> {
    fn drop(&mut self) {
        self.0.finished();
    }
}

/// Runs `search` for each of `jobs` on a thread of its own, their runs
/// pooled into batches by `workers` workers through one [`Runner`] on
/// `engine` within `limits`; the results in `jobs`' order, whatever the
/// threads' timing (a search's runs are the same whatever they were
/// batched with).
pub(super) fn pooled<J, T, F>(
    jobs: &[J],
    workers: usize,
    (engine, limits): (EngineKind, Option<CycleLimits>),
    search: F,
) -> Vec<T>
where
    J: Sync,
    T: Send,
    F: Fn(&J, &Runner) -> T + Sync,
{
    let runner = Runner::new(jobs.len(), engine, limits);
    std::thread::scope(|scope| {
        let searches: Vec<_> = jobs
            .iter()
            .map(|job| {
                let (runner, search) = (&runner, &search);
                scope.spawn(move || {
                    let _done = Finished(runner);
                    search(job, runner)
                })
            })
            .collect();
        for _ in 0..workers.max(1) {
            scope.spawn(|| runner.work());
        }
        searches
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}
