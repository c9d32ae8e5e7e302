//! Runs from many searches pooled into the batched engine's lanes. Each
//! search evaluation has two runs (PD and tacit), half a batch: the
//! searches run side by side on their own threads, hand their runs to a
//! shared queue and wait, and `jobs` workers stream the queued runs through
//! the lanes (those of one lane group, so that they share a time grid): a
//! lane whose run ends takes the next queued run at once, and each record
//! goes back to its search as its run ends. A run's record is the same
//! whatever it shared the lanes with, so the searches, and the study, do
//! not depend on the pooling or on the threads' timing.

use std::collections::{HashMap, VecDeque};
use std::sync::{Condvar, Mutex};

use crate::config::laws::Law;
use crate::config::ValidConfig;
use crate::experiment::batched::{lane_job, run_lane_jobs, LaneJob};
use crate::experiment::RunError;
use crate::sim::engine::EngineKind;
use crate::sim::lanes::LANES;
use crate::sim::metrics::CycleLimits;
use crate::study::evaluation::{record_all, record_of_kept, Detail, RunRecord};

/// One queued run: its configuration and controller, its lane job when it
/// can have a lane, and its ticket.
struct Request {
    config: ValidConfig,
    kind: Law,
    job: Option<LaneJob>,
    ticket: usize,
}

#[derive(Default)]
struct Queue {
    pending: VecDeque<Request>,
    done: HashMap<usize, Result<RunRecord, RunError>>,
    next_ticket: usize,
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

    /// The records of `runs`, run by the workers: what
    /// [`record_all`] gives.
    ///
    /// # Panics
    ///
    /// If a worker's runs panicked.
    pub(super) fn record(&self, runs: &[(&ValidConfig, Law)]) -> Vec<Result<RunRecord, RunError>> {
        // The lane jobs made here, outside the lock; their ids (tickets)
        // given under it.
        let mut requests: Vec<Request> = runs
            .iter()
            .map(|(config, kind)| Request {
                config: (*config).clone(),
                kind: *kind,
                job: lane_job(0, &config.for_run(*kind, self.engine), Detail::Score.keep()),
                ticket: 0,
            })
            .collect();
        let mut q = self.lock();
        let tickets: Vec<usize> = requests
            .iter_mut()
            .map(|r| {
                r.ticket = q.next_ticket;
                q.next_ticket += 1;
                if let Some(job) = r.job.as_mut() {
                    job.set_id(r.ticket);
                }
                r.ticket
            })
            .collect();
        q.pending.extend(requests);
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

    /// A worker: once the queue holds a full batch or every running
    /// search waits, takes the first queued run and streams it and the
    /// queued runs of its lane group through the lanes (a run that cannot
    /// have a lane runs alone); returns when every search has finished.
    pub(super) fn work(&self) {
        loop {
            let first: Request = {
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
                q.pending.pop_front().expect("a queued run")
            };
            let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                self.run_from(first);
            }));
            if ran.is_err() {
                self.lock().failed = true;
                self.changed.notify_all();
            }
        }
    }

    /// Runs `first`, and with it in the lanes the queued runs of its lane
    /// group as lanes free up, each record handed back as its run ends.
    fn run_from(&self, mut first: Request) {
        let Some(job) = first.job.take() else {
            let record = record_all(
                &[(&first.config, first.kind)],
                self.engine,
                self.limits,
                Detail::Score,
            );
            let mut q = self.lock();
            q.done.extend([first.ticket].into_iter().zip(record));
            self.changed.notify_all();
            return;
        };
        // The configurations of the runs in the lanes, by ticket, for
        // their records.
        let open = std::cell::RefCell::new(HashMap::from([(first.ticket, first.config)]));
        let next = |group| {
            let mut q = self.lock();
            let at = q
                .pending
                .iter()
                .position(|r| r.job.as_ref().is_some_and(|j| j.group() == group))?;
            let mut r = q.pending.remove(at).expect("a queued run");
            open.borrow_mut().insert(r.ticket, r.config);
            r.job.take()
        };
        let done = |id: usize, outcome: crate::experiment::batched::Outcome| {
            let ticket = id;
            let config = open.borrow_mut().remove(&ticket).expect("a run in a lane");
            let record =
                outcome.map(|(result, kept)| record_of_kept(&config, result, &kept.expect("kept")));
            let mut q = self.lock();
            q.done.insert(ticket, record);
            self.changed.notify_all();
        };
        run_lane_jobs(job, self.limits, next, done);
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
