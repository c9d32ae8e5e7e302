//! A sweep's progress on stderr: a bar with an estimate of the time left on
//! a terminal, plain lines (at most one a second) otherwise.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use super::plan::PlannedRun;
use super::record::RunRecord;

/// How a sweep reports its progress on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A bar with an estimate of the time left where stderr is a terminal,
    /// plain lines otherwise.
    Auto,
    /// Plain lines (at most one a second, and every failure).
    Lines,
    /// Nothing.
    Quiet,
}

pub(super) struct Reporter {
    mode: Progress,
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: usize,
    failed: usize,
    start: Instant,
    last_line: Option<Instant>,
}

impl Reporter {
    pub(super) fn new(mode: Progress, total: usize) -> Reporter {
        let terminal = std::io::stderr().is_terminal();
        let bar = (mode == Progress::Auto && terminal && total > 0).then(|| {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs  {elapsed_precise} elapsed, ETA {eta_precise}  {msg}",
                )
                .expect("a valid template"),
            );
            bar
        });
        Reporter {
            mode: if mode == Progress::Auto {
                Progress::Lines
            } else {
                mode
            },
            bar,
            total,
            done: 0,
            failed: 0,
            start: Instant::now(),
            last_line: None,
        }
    }

    pub(super) fn finished(&mut self, run: &PlannedRun, record: &RunRecord) {
        self.done += 1;
        if !record.ok() {
            self.failed += 1;
        }
        if let Some(bar) = &self.bar {
            if !record.ok() {
                bar.println(format!(
                    "run {} ({}) failed: {}",
                    run.index, run.id, record.status
                ));
            }
            bar.set_message(if self.failed > 0 {
                format!("{} failed", self.failed)
            } else {
                String::new()
            });
            bar.inc(1);
            return;
        }
        if self.mode != Progress::Lines {
            return;
        }
        let now = Instant::now();
        let due = self
            .last_line
            .map_or(true, |t| now.duration_since(t) >= Duration::from_secs(1));
        if !(due || !record.ok() || self.done == self.total) {
            return;
        }
        self.last_line = Some(now);
        let elapsed = self.start.elapsed().as_secs_f64();
        let eta = elapsed / self.done as f64 * (self.total - self.done) as f64;
        crate::io::console::note_line!(
            "sweep: {}/{} done, {} failed, {:.0} s elapsed, about {:.0} s left; run {} ({} {}): {}",
            self.done,
            self.total,
            self.failed,
            elapsed,
            eta,
            run.index,
            run.id,
            run.controller.name(),
            record.status
        );
    }

    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}
