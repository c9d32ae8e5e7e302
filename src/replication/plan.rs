//! What a replication will do, checked once before anything runs
//! ([`Plan`]): the configuration, the lineup, the engines, the assessment,
//! the files it writes and the memory it holds.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::analysis::torques::DecompositionError;
use crate::batch::optimal;
use crate::config::laws::{Law, Lineup};
use crate::config::{Config, ValidConfig};
use crate::experiment::RunError;
use crate::io::{check_destination, OutputError, SeriesError};
use crate::report::claims_stem;
use crate::report::figures::{replication_figures, FigureError};
use crate::report::ReportError;
use crate::sim::engine::EngineKind;
use crate::study;

/// Why a replication did not complete.
#[derive(Debug, Error)]
pub enum ReplicateError {
    /// One of the simulations failed (nothing was renamed into place).
    #[error("the {} run on {engine}: {source}", controller.name())]
    Run {
        /// The controller of the failed run.
        controller: Law,
        /// The engine, as printed ("ode", "rigid (sie)").
        engine: String,
        /// Why it failed.
        source: RunError,
    },
    /// ODE's configuration string, recorded in the summary, is unavailable.
    #[error(transparent)]
    Ode(#[from] ode::OdeError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A time series written could not be read back.
    #[error(transparent)]
    Series(#[from] SeriesError),
    /// The figures or the report could not be made.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A run's joint torques could not be decomposed (claim C8).
    #[error(transparent)]
    Decomposition(#[from] DecompositionError),
    /// A value out of range: of the least-energy bound's options, or a
    /// key of the configuration it reads.
    #[error(transparent)]
    Invalid(#[from] crate::sim::ParameterError),
    /// No engine was asked for.
    #[error("a replication needs an engine")]
    NoEngine,
    /// A plan without an output folder was asked to write
    /// ([`Plan::writing_to`] names one).
    #[error("a replication's plan names no output folder")]
    NoOutput,
    /// The caller asked the replication to stop
    /// ([`compute_until`](super::compute_until)'s flag) before it ended.
    #[error("the replication was stopped before it ended")]
    Stopped,
}

/// The file-name suffix of an engine's outputs: "" for ODE (pd.csv), `_rigid`
/// for the rigid engine (pd_rigid.csv).
pub fn suffix(engine: EngineKind) -> &'static str {
    match engine {
        EngineKind::Ode => "",
        EngineKind::Rigid => "_rigid",
    }
}

/// The names of the files a replication of `lineup` on `engines` writes in
/// its folder: per engine each law's series, Table I and the summary; the
/// claims of each learner, report.md, verdict.md, the assessment's files
/// (when `assess`) and the figures.
pub fn output_names(lineup: &Lineup, engines: &[EngineKind], assess: bool) -> Vec<String> {
    let mut v = Vec::new();
    for &e in engines {
        let sfx = suffix(e);
        for law in lineup.laws() {
            v.push(format!("{}{sfx}.csv", law.name()));
        }
        v.push(format!("table1{sfx}.csv"));
        v.push(format!("summary{sfx}.json"));
    }
    for (i, &learner) in lineup.learners().iter().enumerate() {
        let stem = claims_stem(i, learner);
        v.extend([format!("{stem}.json"), format!("{stem}.md")]);
    }
    v.extend(["report.md", "verdict.md"].map(String::from));
    if assess {
        v.extend(["assessment.md", "assessment.json"].map(String::from));
    }
    for f in replication_figures() {
        v.push(format!("{}.png", f.name));
        v.push(format!("{}.svg", f.name));
    }
    v
}

/// A replication's plan: what it runs and writes, made once, after every
/// check that can fail before a run (the figures' joint count, an engine
/// asked for; with [`Plan::writing_to`], every output name in the folder).
#[derive(Debug, Clone)]
pub struct Plan {
    config: ValidConfig,
    lineup: Lineup,
    engines: Vec<EngineKind>,
    assess: bool,
    optimality: Option<optimal::Options>,
    label: String,
    out: Option<PathBuf>,
}

impl Plan {
    /// The replication of `config`'s `lineup` on `engines`, assessed on the
    /// first engine when `assess`; its verdict column labelled `label`
    /// (the preset's name).
    ///
    /// # Errors
    ///
    /// [`ReplicateError::NoEngine`] without an engine,
    /// [`ReplicateError::Report`] for an arm of another joint count than
    /// the figures' 3.
    pub fn new(
        config: ValidConfig,
        lineup: Lineup,
        engines: Vec<EngineKind>,
        assess: bool,
        label: &str,
    ) -> Result<Plan, ReplicateError> {
        if engines.is_empty() {
            return Err(ReplicateError::NoEngine);
        }
        let joints = config.arm.segments.len();
        if joints != 3 {
            return Err(ReplicateError::Report(ReportError::Figure(
                FigureError::Runs(format!(
                    "the figures need the paper's 3 joints; arm.segments has {joints} (use \
                     `reach run` for other arms)"
                )),
            )));
        }
        Ok(Plan {
            config,
            lineup,
            engines,
            assess,
            optimality: None,
            label: label.to_string(),
            out: None,
        })
    }

    /// This plan judging each learner's energy against the least-energy
    /// bound of its task (C9; `reach optimal`'s search under `options`,
    /// whose lineup and replay are not used), computed once before the
    /// judging; without it the verdicts have no C9.
    ///
    /// # Errors
    ///
    /// [`ReplicateError::Invalid`] naming an option out of range, or an
    /// arm the bound's cycle model cannot take; under a criterion other
    /// than the energy, whose front bounds no energy.
    pub fn with_optimality(mut self, options: optimal::Options) -> Result<Plan, ReplicateError> {
        options.validate()?;
        if options.criterion != optimal::Criterion::Energy {
            return Err(crate::sim::ParameterError::new(
                "criterion",
                options.criterion.name(),
                "energy (C9 judges the learner's energy E)",
            )
            .into());
        }
        optimal::cycle_model(&self.config, options.samples)?;
        self.optimality = Some(options);
        Ok(self)
    }

    /// This plan writing into the folder `out`, once every output name
    /// there is checked free or a regular file.
    ///
    /// # Errors
    ///
    /// [`ReplicateError::Output`] naming an output path that is not a
    /// regular file.
    pub fn writing_to(mut self, out: &Path) -> Result<Plan, ReplicateError> {
        for name in self.output_names() {
            check_destination(&out.join(name))?;
        }
        self.out = Some(out.to_path_buf());
        Ok(self)
    }

    /// The output folder, when the plan writes one.
    pub fn out(&self) -> Option<&Path> {
        self.out.as_deref()
    }

    /// The configuration.
    pub fn config(&self) -> &ValidConfig {
        &self.config
    }

    /// The controllers compared.
    pub fn lineup(&self) -> &Lineup {
        &self.lineup
    }

    /// The engines, in order; the first's runs are judged and drawn.
    pub fn engines(&self) -> &[EngineKind] {
        &self.engines
    }

    /// Whether the configuration is assessed.
    pub fn assess(&self) -> bool {
        self.assess
    }

    /// The least-energy bound's options, when C9 is judged.
    pub fn optimality(&self) -> Option<&optimal::Options> {
        self.optimality.as_ref()
    }

    /// The verdict column's label.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The files the replication writes ([`output_names`]).
    pub fn output_names(&self) -> Vec<String> {
        output_names(&self.lineup, &self.engines, self.assess)
    }

    /// Every file a replication of any registered lineup on any engine may
    /// write: what a new replication replaces in its folder, keeping the
    /// rest.
    pub fn owned_names() -> Vec<String> {
        let every = Lineup::new(Law::all().to_vec()).unwrap_or_else(|_| Lineup::paper());
        let mut names = output_names(&every, &EngineKind::ALL, true);
        // A further learner of another lineup (its claims_NAME files), such
        // as tacit learning after another baseline.
        for law in Law::all() {
            let stem = claims_stem(1, *law);
            names.extend([format!("{stem}.json"), format!("{stem}.md")]);
        }
        names.sort();
        names.dedup();
        names
    }

    /// How many simulations the assessment runs (0 without one).
    pub fn assessment_runs(&self) -> usize {
        if self.assess {
            study::assess::run_count(&self.config)
        } else {
            0
        }
    }

    /// The most the replication holds at once on `jobs` workers (bytes, the
    /// process itself not counted): [`peak_bytes`] of its configuration.
    pub fn peak_bytes(&self, jobs: usize) -> u64 {
        peak_bytes(
            &self.config,
            self.lineup.laws().len(),
            self.engines.len(),
            self.assess,
            jobs,
        )
    }
}

/// The most a replication of `config` with `laws` laws on `engines`
/// engines holds at once (bytes, the process itself not counted), its
/// assessment (when `assess`) on `jobs` workers: every run's series and
/// metrics, held until they are written; beside them either the
/// assessment's peak, or the figures' working copies (a time column and a
/// pair of columns of one series, 24 bytes a sample) and one run's torque
/// decomposition (claim C8).
pub fn peak_bytes(config: &Config, laws: usize, engines: usize, assess: bool, jobs: usize) -> u64 {
    use study::memory::{decomposition_bytes, recorded_bytes, samples};
    let held = recorded_bytes(config).saturating_mul((laws * engines) as u64);
    let report = samples(config)
        .saturating_mul(24)
        .saturating_add(decomposition_bytes(config));
    let assessment = if assess {
        study::assess::peak_bytes(config, jobs)
    } else {
        0
    };
    held.saturating_add(report.max(assessment))
}
