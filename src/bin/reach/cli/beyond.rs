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
