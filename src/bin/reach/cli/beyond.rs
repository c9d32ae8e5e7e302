//! The arguments of the commands beyond the paper's replication: `reach
//! extended`, `reach animate` and `reach model`.

use std::path::PathBuf;

use clap::{Args, Subcommand, ValueEnum};

use super::{ConfigArgs, EngineArg};

#[derive(Subcommand)]
pub enum ModelCommand {
    /// Read a MatODE/odesim XML model and print the configuration it makes
    /// (over --preset), or write it to --out.
    Import {
        /// The model file.
        #[arg(value_name = "FILE.xml")]
        file: PathBuf,
        /// The built-in configuration the model's keys go over.
        #[arg(long, value_name = "NAME", default_value = "paper",
              value_parser = clap::builder::PossibleValuesParser::new(tacit_reach::config::PRESETS))]
        preset: String,
        /// Override one key over the model, such as the per-joint gains of an
        /// arm of other than 3 segments: `--set controller.a=[0.5,0.5]`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Write the configuration (TOML) here instead of printing it.
        #[arg(long, value_name = "FILE.toml")]
        out: Option<PathBuf>,
    },
    /// Write the configuration's arm, world and time grid as a model file,
    /// or (--format mot --series RUN.csv) a run's angles and torques as an
    /// OpenSim motion file for the model of --format osim.
    Export {
        #[command(flatten)]
        cfg: ConfigArgs,
        /// The format.
        #[arg(long, value_enum)]
        format: ModelFormat,
        /// The time series (written by `reach run --out` or `reach
        /// replicate`) that --format mot writes, of the configuration's arm;
        /// given with --format mot only.
        #[arg(long, value_name = "RUN.csv")]
        series: Option<PathBuf>,
        /// Write the model (or the motion) here instead of printing it.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
}

/// `--format` of `reach model export`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ModelFormat {
    /// The MatODE/odesim XML model file.
    Matode,
    /// MuJoCo's MJCF.
    Mjcf,
    /// OpenSim's model (.osim, OpenSim 4.x).
    Osim,
    /// OpenSim's motion file (.mot) of the run given by --series: time (s),
    /// the angles (degrees) and the torques (N m).
    Mot,
}

#[derive(Args)]
pub struct AnimateArgs {
    /// A time series written by `reach run --out` or `reach replicate`.
    #[arg(value_name = "RUN.csv")]
    pub csv: PathBuf,
    /// The configuration whose arm made the series (its segment lengths
    /// draw the arm; its target frequency sets the trail).
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// A second run of the same arm, drawn beside the first (such as pd.csv
    /// beside tacit.csv); runs of other lengths are drawn over the time they
    /// share, with a note saying which.
    #[arg(long, value_name = "OTHER.csv")]
    pub compare: Option<PathBuf>,
    /// Output GIF (default: the CSV's path with .gif).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// First frame's time (s; default: 4 s before the series' end, or its
    /// start; with --compare, of the span the runs share).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Last frame's time (s; default: the series' end, its last row; up to
    /// the run's duration, such as 60 for a 60-s run).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Frames per second.
    #[arg(long, value_name = "N", default_value_t = 25,
          value_parser = clap::value_parser!(u32).range(1..=100))]
    pub fps: u32,
}

#[derive(Args)]
pub struct ExtendedArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/extended")]
    pub out: PathBuf,
    /// The presets to measure (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "paper,paper-calibrated")]
    pub presets: Vec<String>,
    /// The engine of every run.
    #[arg(long, value_enum, default_value = "ode")]
    pub engine: EngineArg,
    /// The load's mass (kg).
    #[arg(
        long,
        value_name = "KG",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    pub load_kg: f64,
    /// Learning before the load or the lesion (s).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 60.0,
        allow_negative_numbers = true
    )]
    pub learn: f64,
    /// Time after the load or the lesion (s).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 60.0,
        allow_negative_numbers = true
    )]
    pub after: f64,
    /// The target frequencies of the speed comparison (Hz, comma-separated).
    #[arg(
        long,
        value_name = "HZ",
        value_delimiter = ',',
        default_value = "0.25,0.5,1.0",
        allow_negative_numbers = true
    )]
    pub frequencies: Vec<f64>,
    /// Override one key of every preset, such as `--set sim.substeps=2` (the
    /// physics step halved) to see how the numbers move.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Worker threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
}

/// `--criterion` of `reach optimal`.
#[derive(Clone, Copy, ValueEnum)]
pub enum CriterionArg {
    /// The paper's energy E = 2 pi sum_i integral |tau_i thetadot_i| dt (J).
    Energy,
    /// Minimum torque change: sum_i integral (dtau_i/dt)^2 dt.
    TorqueChange,
    /// The squared torques: sum_i integral tau_i^2 dt.
    TorqueSquared,
}

impl From<CriterionArg> for tacit_reach::batch::optimal::Criterion {
    fn from(c: CriterionArg) -> Self {
        use tacit_reach::batch::optimal::Criterion;
        match c {
            CriterionArg::Energy => Criterion::Energy,
            CriterionArg::TorqueChange => Criterion::TorqueChange,
            CriterionArg::TorqueSquared => Criterion::TorqueSquared,
        }
    }
}

#[derive(Args)]
pub struct OptimalArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Output folder: optimal.csv, optimal.json, optimal.md and the
    /// figure optimal_front.png/.svg.
    #[arg(long, value_name = "DIR", default_value = "results/optimal")]
    pub out: PathBuf,
    /// What a cycle is judged by.
    #[arg(long, value_enum, default_value = "energy")]
    pub criterion: CriterionArg,
    // The budgets' and the tolerances' defaults are `Options::standard()`'s
    // (src/batch/optimal/mod.rs), stated in the help rather than repeated
    // here.
    /// Harmonics of each Fourier series (the hand angle, the fingertip's
    /// deviation), 1 ..= 12 [default: 4].
    #[arg(long, value_name = "N")]
    pub harmonics: Option<usize>,
    /// Samples per cycle of the search's grid, at least 16 per harmonic and
    /// 32, at most 20000 [default: 400].
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Evaluations per start of the exact-tracking search [default: 3000].
    #[arg(long, value_name = "N")]
    pub evaluations: Option<usize>,
    /// Evaluations per start of each front tolerance's search [default:
    /// 3000].
    #[arg(long, value_name = "N")]
    pub front_evaluations: Option<usize>,
    /// Starts of the exact-tracking search (each tolerance of the front
    /// takes 2: from the exact optimum and from the previous tolerance's
    /// best) [default: 4].
    #[arg(long, value_name = "N")]
    pub starts: Option<usize>,
    /// The seed of the starts and of CMA-ES.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// The front's tracking tolerances (m, ascending, comma-separated)
    /// [default: 0.0025,0.005,0.01,0.02,0.03,0.04,0.05,0.06,0.08,0.1,0.12,0.14].
    #[arg(
        long,
        value_name = "M",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub tolerances: Option<Vec<f64>>,
    /// The controllers placed on the front, comma-separated (the first is
    /// a baseline only by name here: each is placed alone).
    #[arg(long, value_name = "LAW,...", default_value = "pd,tacit,fel",
          value_parser = super::values::lineup_parser)]
    pub controllers: tacit_reach::config::laws::Lineup,
    /// The engine the optimum's torques are replayed on.
    #[arg(long, value_enum, default_value = "ode")]
    pub replay: EngineArg,
    /// Skip the replay.
    #[arg(long)]
    pub no_replay: bool,
    /// Worker threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
}
