//! The command line: every subcommand, its arguments and its help text. The
//! values parsed here are typed; each subcommand's module (`crate::cmd`)
//! applies them to the configuration as typed values.

mod beyond;
mod values;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

pub use beyond::{AnimateArgs, ExtendedArgs, ModelCommand, ModelFormat, OptimalArgs};
pub use values::{ColormapArg, EngineArg, EngineChoice, IntegratorArg, Laws, ReadingArg};

use tacit_reach::batch::sweep::Shard;
use tacit_reach::config::laws::{Law, Lineup};

#[derive(Parser)]
#[command(
    name = "reach",
    version,
    long_version = concat!(
        env!("CARGO_PKG_VERSION"),
        " (commit ",
        env!("REACH_GIT_COMMIT"),
        ", libode ",
        env!("REACH_LIBODE_VERSION"),
        ", ",
        env!("REACH_BUILD_PROFILE"),
        " build)"
    ),
    about = "Vertical reaching by tacit learning on ODE: a replication of Hayashibe & Shimoda",
    long_about = "Simulates the paper's 3-joint arm in the Open Dynamics Engine under PD control \
                  and tacit learning (eq. 1), and reproduces Table I. The built-in paper preset \
                  is the default configuration; `reach config` prints it."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Where a configuration comes from: a preset, a file over it, overrides.
#[derive(Args, Clone)]
pub struct ConfigArgs {
    /// The built-in configuration to start from: `paper` (docs/model.md's
    /// readings and preliminary gains), `paper-calibrated` (the point first
    /// in the fidelity study's declared order), `table1-level` (its first pass's choice, the
    /// credible point of those rules closest to Table I), `table1-level-m07`
    /// (the same rule's point with the masses x 0.7: Table I within 2.5 %,
    /// without P2 and P3), `paper-calibrated-m07` (the point first in the
    /// study's declared order with the masses x 0.7: it fails P2 only) or
    /// `table1-fit` (the Table I fit of `reach
    /// calibrate`, an implausible arm kept for comparison).
    #[arg(long, value_name = "NAME", default_value = "paper",
          value_parser = clap::builder::PossibleValuesParser::new(tacit_reach::config::PRESETS))]
    pub preset: String,
    /// A MatODE/odesim XML model file: its arm, gravity, ERP/CFM, control
    /// period and sub-steps replace the preset's (before --config and --set).
    #[arg(long, value_name = "FILE.xml")]
    pub model: Option<PathBuf>,
    /// A TOML configuration file; its keys replace the preset's.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one key, such as `--set controller.k=150` or `--set controller.c=[1,1,1]`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl ConfigArgs {
    /// The files these options read (`--model`, `--config`).
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        self.model
            .iter()
            .chain(&self.config)
            .map(PathBuf::as_path)
            .collect()
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Run one controller and print the per-cycle energy table and summary metrics.
    Run(RunArgs),
    /// Reproduce the paper: PD and tacit on the preset, Table I beside the paper's,
    /// the claims C1-C7 judged, the figures and report.md.
    Replicate(ReplicateArgs),
    /// Cross-validate: run the same configuration on ODE and on the rigid
    /// engine, print the differences, and exit with status 1 if any exceeds its
    /// tolerance.
    #[command(
        long_about = "Runs the same configuration on ODE and on the rigid engine \
                  (with sim.integrator, semi-implicit Euler by default) and prints the maximum \
                  and RMS differences, per control step, of the endpoint (m), the joint angles \
                  (rad) and the torques (N m), and per cycle of the energy (relative). \
                  Tolerances: endpoint 1e-4 m, angles 1e-3 rad, torques 1e-2 N m, energy 0.1 %. \
                  Exits with status 1 naming every difference over its tolerance."
    )]
    Xval(XvalArgs),
    /// Draw figs. 3-6 (path, phase portraits, torque portraits, shoulder torque)
    /// of one time series, as DIR/STEM_fig*.png and .svg.
    Plot(PlotArgs),
    /// Print the effective configuration as TOML.
    Config {
        #[command(flatten)]
        cfg: ConfigArgs,
        /// Write a comment above each table and key: its meaning and unit.
        #[arg(long)]
        annotate: bool,
    },
    /// Run a sweep: every run of a specification (a base configuration and axes
    /// over configuration keys), in parallel, into DIR/summary.csv (see docs/sweeps.md).
    Sweep(SweepArgs),
    /// Join the output folders of a sweep's shards into one, with the summary a
    /// single-machine sweep would write.
    Merge(MergeArgs),
    /// Search k, A, B, C for the best match to the paper's Table I and its
    /// tacit/PD vertical displacement ratio, under each reading of docs/model.md section 2.
    Calibrate(CalibrateArgs),
    /// Assess a configuration: range of motion and tracking, the feedback
    /// share per cycle, Table I and the claims with the step halved and
    /// doubled, on the other engine, and with every gain moved +-10 %.
    #[command(
        long_about = "Runs PD and tacit learning of the configuration and judges whether its \
                  result can be trusted (docs/fidelity.md): range of motion against the human \
                  ranges of [plausibility], each controller's RMS tracking error per cycle, \
                  tacit learning's feedback share per cycle, Table I and the claims with the \
                  physics step halved and the time grid halved and doubled (convergence), on \
                  the other engine and under `reach xval` (agreement), and with each gain moved \
                  by -10 % and +10 % one at a time (robustness). Prints the assessment as \
                  markdown; --out writes assessment.md and assessment.json."
    )]
    Assess(AssessArgs),
    /// The fidelity study: search gains, control periods and readings with
    /// every claim in view, confirm on ODE, test out of sample, and map which
    /// claims hold together (docs/fidelity.md).
    Fidelity(FidelityArgs),
    /// Beyond the paper: the interaction-torque decomposition and claim C8,
    /// a load taken in the hand, lesions of the learned integral, and the
    /// claims at other speeds, for each preset (docs/extended.md).
    Extended(ExtendedArgs),
    /// Beyond the paper: the least energy (or torque change, or squared
    /// torque) of the task's cycle at exact tracking and along a front of
    /// tracking tolerances, with PD, tacit learning and feedback-error
    /// learning placed against it (docs/extended.md).
    Optimal(OptimalArgs),
    /// Model files: read a MatODE/odesim XML model into a configuration, or
    /// write the configuration's arm as MatODE XML, MuJoCo MJCF or an
    /// OpenSim model, or a run as an OpenSim motion (docs/model-files.md).
    #[command(subcommand)]
    Model(ModelCommand),
    /// Animate a time series as a GIF, by default its last 4 s (--from ..
    /// --to): the arm's segments, the target and the fingertip's trail over
    /// the task cycle before each frame.
    Animate(AnimateArgs),
    /// Print a shell completion script for `reach` (bash, zsh, fish, elvish,
    /// powershell), such as `reach completions bash > /etc/bash_completion.d/reach`.
    Completions(CompletionsArgs),
    /// Write the man pages of `reach` and of each subcommand (roff) into a
    /// folder, such as `reach man --out target/man` (`make man`).
    Man(ManArgs),
}

#[derive(Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(Args)]
pub struct ManArgs {
    /// Output folder for reach.1 and reach-SUBCOMMAND.1.
    #[arg(long, value_name = "DIR", default_value = "target/man")]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct FidelityArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/fidelity")]
    pub out: PathBuf,
    /// The engine of the search.
    #[arg(long, value_enum, default_value = "rigid")]
    pub engine: EngineArg,
    /// The engine every reported point is confirmed on.
    #[arg(long, value_enum, default_value = "ode")]
    pub confirm: EngineArg,
    /// Random points per regime (10 regimes; each point costs 3 runs).
    #[arg(long, value_name = "N", default_value_t = 300,
          value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub points: u32,
    /// Nelder-Mead evaluations per regime and reading, shared gains (2 runs each).
    #[arg(long, value_name = "N", default_value_t = 80,
          value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub local_evals: u32,
    /// Nelder-Mead evaluations per regime and reading, per-joint gains.
    #[arg(long, value_name = "N", default_value_t = 160,
          value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub local_evals_per_joint: u32,
    /// Nelder-Mead evaluations per out-of-sample fit (16 fits).
    #[arg(long, value_name = "N", default_value_t = 60,
          value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub fold_evals: u32,
    /// CMA-ES evaluations per regime and integral mode on the `credible
    /// first` objective, shared gains (2 runs each).
    #[arg(long, value_name = "N", default_value_t = 200,
          value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub global_evals: u32,
    /// CMA-ES evaluations per regime and integral mode, per-joint gains.
    #[arg(long, value_name = "N", default_value_t = 600,
          value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub global_evals_per_joint: u32,
    /// Targets planted per 1-ms regime for the search's power test (each
    /// searched with the global phase's budget).
    #[arg(long, value_name = "N", default_value_t = 4,
          value_parser = clap::value_parser!(u32).range(0..=100))]
    pub power_plants: u32,
    /// Points assessed in full on the confirmation engine.
    #[arg(long, value_name = "N", default_value_t = 16,
          value_parser = clap::value_parser!(u32).range(1..=40))]
    pub shortlist: u32,
    /// Seed of the random phase.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct AssessArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// The engine of the base runs (default: the configuration's sim.engine);
    /// the agreement check runs the other.
    #[arg(long, value_enum)]
    pub engine: Option<EngineArg>,
    /// How Table I's cells read the energy.
    #[arg(long, value_enum, default_value = "2pi-integral")]
    pub reading: ReadingArg,
    /// Simulated time (s), overriding sim.duration.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Worker threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Also write DIR/assessment.md and DIR/assessment.json.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// The controller, a registered law (default: the configuration's
    /// controller.kind).
    #[arg(long, value_parser = values::law_parser())]
    pub controller: Option<Law>,
    /// The physics engine (default: the configuration's sim.engine).
    #[arg(long, value_enum)]
    pub engine: Option<EngineArg>,
    /// The rigid engine's integrator, overriding sim.integrator.
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
    /// Simulated time (s), overriding sim.duration.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Control period (s), overriding sim.control_period.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Write the time series (one row per control step) to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

#[derive(Args)]
pub struct ReplicateArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Output folder for pd.csv, tacit.csv, table1.csv and summary.json (ODE),
    /// pd_rigid.csv, tacit_rigid.csv, table1_rigid.csv and summary_rigid.json
    /// (the rigid engine), and claims.json, claims.md, the figures (PNG and
    /// SVG), report.md, assessment.md and assessment.json (from the ODE runs
    /// when ODE ran).
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: PathBuf,
    /// The physics engine, or both (default: the configuration's sim.engine).
    #[arg(long, value_enum)]
    pub engine: Option<EngineChoice>,
    /// The rigid engine's integrator, overriding sim.integrator.
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
    #[arg(
        long,
        value_name = "BASELINE,LEARNER,...",
        default_value = "pd,tacit",
        value_parser = values::lineup_parser,
        help = "The controllers compared, comma-separated: the baseline first, then one or more \
                learners, each judged against it (claims.md for the first, claims_NAME.md for \
                each further one), a column of Table I and a panel of each figure per controller",
        long_help = format!(
            "The controllers compared, comma-separated: the baseline first, then one or more \
             learners, each judged against it (claims.md for the first, claims_NAME.md for each \
             further one), a column of Table I and a panel of each figure per controller. The \
             registered laws: {}.",
            values::laws_help()
        )
    )]
    pub controllers: Lineup,
    /// Skip the assessment (`reach assess`: range of motion, convergence,
    /// engine agreement, robustness, feedback share), which otherwise
    /// follows the simulations into report.md and summary.json.
    #[arg(long)]
    pub no_assess: bool,
    /// Skip C9, the learners' energy against the task's least-energy bound
    /// (the search of `reach optimal` with its defaults, about 12 s on 2
    /// cores), which otherwise follows the simulations into verdict.md.
    #[arg(long)]
    pub no_optimal: bool,
}

#[derive(Args)]
pub struct XvalArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// The controller(s) to compare: a registered law, or both of the
    /// paper's.
    #[arg(long, default_value = "both", value_parser = values::laws_parser())]
    pub controller: Laws,
    /// Simulated time (s), overriding sim.duration.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
}

#[derive(Args)]
pub struct PlotArgs {
    /// A time series written by `reach run --out` or `reach replicate`.
    #[arg(value_name = "RUN.csv")]
    pub csv: PathBuf,
    /// Output folder (default: the CSV's folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The task cycle (s): axes fit the data after the first cycle, and
    /// the torque figure prints the last cycle's alignment ratio.
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    pub period: f64,
    /// The time colour map (the paper: cool for PD, jet for tacit); with
    /// --compare, the first run's (the second takes the other).
    #[arg(long, value_enum, default_value = "jet")]
    pub colormap: ColormapArg,
    /// A second run of the paper's arm, drawn with the first in each figure
    /// (side by side on shared axes; fig. 6 on one axis, its legend naming
    /// each), as RUN_vs_OTHER_fig3_path.png and so on, such as `reach plot
    /// pd.csv --compare tacit.csv --colormap cool`.
    #[arg(long, value_name = "OTHER.csv")]
    pub compare: Option<PathBuf>,
}

#[derive(Args)]
pub struct SweepArgs {
    /// The sweep specification (TOML).
    pub spec: PathBuf,
    /// Output folder (default: results/sweeps/NAME, NAME the file name of SPEC without .toml).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Run only shard I of N (0-based: the runs whose index % N == I), such as
    /// `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Run every run on this engine (overriding the specification's
    /// sim.engine), such as the fast rigid engine for a search.
    #[arg(long, value_enum)]
    pub engine: Option<EngineArg>,
    /// Follow every run with its twin on this engine (both in the summary,
    /// the engine column telling them apart), such as `--engine rigid
    /// --confirm ode`.
    #[arg(long, value_enum, value_name = "ENGINE")]
    pub confirm: Option<EngineArg>,
    /// Keep the completed runs already in DIR and do only the rest (a record
    /// made by other code, another crate version or source, or whose content
    /// no longer matches its checksum, is run again).
    #[arg(long)]
    pub resume: bool,
    /// With --resume, keep records made by other code too.
    #[arg(long, requires = "resume")]
    pub resume_any_version: bool,
    /// Also write each run's time series to DIR/series/ID.csv (ID the run id).
    #[arg(long)]
    pub series: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
    /// Stop after starting N runs, leaving DIR as a kill would (for tests).
    #[arg(long, value_name = "N", hide = true)]
    pub stop_after: Option<usize>,
}

#[derive(Args)]
pub struct MergeArgs {
    /// The shards' output folders.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The merged output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// The physics engine (default: the configuration's sim.engine).
    #[arg(long, value_enum)]
    pub engine: Option<EngineArg>,
    /// Simulated runs to spend (each sim.duration long; half on a random
    /// search, half on a Nelder-Mead search per reading), 6 to 1000000.
    #[arg(long, value_name = "N", default_value_t = 600,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new()
              .range(6..=tacit_reach::batch::calibrate::MAX_BUDGET as u64))]
    pub budget: usize,
    /// Seed of the random search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Search A, B and C per joint.
    #[arg(long)]
    pub per_joint: bool,
    /// Also search the inertia scale factor (arm.inertia_scale).
    #[arg(long)]
    pub search_inertia: bool,
    /// Also search the control period (sim.control_period).
    #[arg(long)]
    pub search_step: bool,
    /// Run every reported point again on this engine and report both fits,
    /// such as `--engine rigid --confirm ode`.
    #[arg(long, value_enum, value_name = "ENGINE")]
    pub confirm: Option<EngineArg>,
    /// Run every candidate to the end, instead of abandoning it at the end
    /// of the first cycle above 1000 J or with a joint past a full turn.
    #[arg(long)]
    pub no_abandon: bool,
    /// Skip the assessment (`reach assess` of each reading's written
    /// configuration: plausible, converged, engines agree, robust), which
    /// otherwise follows the search into calibration.txt, calibration.json
    /// and the output, at some 30 runs per reading, none abandoned.
    #[arg(long)]
    pub no_assess: bool,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/calibrate")]
    pub out: PathBuf,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}
