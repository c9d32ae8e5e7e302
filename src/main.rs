//! `reach`: the command-line tool of the replication.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use tacit_reach::config::{Config, ControllerKind};
use tacit_reach::engine::EngineKind;
use tacit_reach::experiment::{self, RunResult};
use tacit_reach::output::write_atomic;

#[derive(Parser)]
#[command(
    name = "reach",
    version,
    about = "Vertical reaching by tacit learning on ODE: a replication of Hayashibe & Shimoda",
    long_about = "Simulates the paper's 3-joint arm in the Open Dynamics Engine under PD control \
                  and tacit learning (eq. 1), and reproduces Table I. The built-in paper preset \
                  is the default configuration; `reach config` prints it."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Clone)]
struct ConfigArgs {
    /// A TOML configuration file; its keys replace the paper preset's.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Override one key, such as `--set controller.k=150` or `--set controller.c=[1,1,1]`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run one controller and print the per-cycle energy table and summary metrics.
    Run {
        #[command(flatten)]
        cfg: ConfigArgs,
        /// The controller (default: the configuration's controller.kind).
        #[arg(long, value_enum)]
        controller: Option<ControllerKind>,
        /// The physics engine (default: the configuration's sim.engine).
        #[arg(long, value_enum)]
        engine: Option<EngineKind>,
        /// Simulated time (s), overriding sim.duration.
        #[arg(long, value_name = "S")]
        duration: Option<f64>,
        /// Control period (s), overriding sim.control_period.
        #[arg(long, value_name = "S")]
        dt: Option<f64>,
        /// Write the time series (one row per control step) to this CSV file.
        #[arg(long, value_name = "FILE.csv")]
        out: Option<PathBuf>,
    },
    /// Reproduce the paper: PD and tacit on the preset, Table I beside the paper's,
    /// the claims C1-C7 judged, the figures and report.md.
    Replicate {
        #[command(flatten)]
        cfg: ConfigArgs,
        /// Output folder for pd.csv, tacit.csv, table1.csv, summary.json, claims.json,
        /// claims.md, the figures (PNG and SVG) and report.md.
        #[arg(long, value_name = "DIR", default_value = "results")]
        out: PathBuf,
    },
    /// Draw figs. 3-6 (path, phase portraits, torque portraits, shoulder torque)
    /// of one time series, as DIR/STEM_fig*.png and .svg.
    Plot {
        /// A time series written by `reach run --out` or `reach replicate`.
        #[arg(value_name = "RUN.csv")]
        csv: PathBuf,
        /// Output folder (default: the CSV's folder).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// The task cycle (s): axes fit the data after the first cycle, and
        /// the torque figure prints the last cycle's alignment ratio.
        #[arg(long, value_name = "S", default_value_t = 2.0)]
        period: f64,
        /// The time colour map (the paper: cool for PD, jet for tacit).
        #[arg(long, value_enum, default_value = "jet")]
        colormap: tacit_reach::figures::Colormap,
    },
    /// Print the effective configuration as TOML.
    Config {
        #[command(flatten)]
        cfg: ConfigArgs,
    },
}

/// An error in what the user asked for (exit status 2), as opposed to a
/// failure while running (exit status 1).
#[derive(Debug)]
struct InputError(anyhow::Error);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:#}", self.0)
    }
}
impl std::error::Error for InputError {}

fn input<T>(r: anyhow::Result<T>) -> anyhow::Result<T> {
    r.map_err(|e| InputError(e).into())
}

fn load(cfg: &ConfigArgs, extra: &[String]) -> anyhow::Result<Config> {
    let mut set = cfg.set.clone();
    set.extend_from_slice(extra);
    input(Config::load(cfg.config.as_deref(), &set))
}

/// Checks that `dir` exists (creating it) and is writable, before any run.
fn prepare_dir(dir: &Path) -> anyhow::Result<()> {
    input((|| {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        let probe = dir.join(format!(".reach-probe-{}", std::process::id()));
        std::fs::write(&probe, b"")
            .with_context(|| format!("output folder {} is not writable", dir.display()))?;
        let _ = std::fs::remove_file(probe);
        Ok(())
    })())
}

fn print_summary(r: &RunResult) {
    if let Some(c) = r.last_cycle() {
        println!(
            "last cycle [{:.0}, {:.0}) s: energy {:.3} J, RMS tracking error {:.4} m, \
             vertical displacement {:.4} m, shoulder torque p2p {:.4} N m",
            c.t_start,
            c.t_end,
            c.energy_j,
            c.rms_error_m,
            c.vertical_displacement_m,
            c.shoulder_torque_p2p_nm
        );
    }
}

#[derive(Serialize)]
struct Versions {
    crate_version: &'static str,
    ode_configuration: String,
}

#[derive(Serialize)]
struct Summary<'a> {
    versions: Versions,
    config: &'a Config,
    table1: &'a [experiment::TableRow],
    pd: &'a RunResult,
    tacit: &'a RunResult,
}

fn main_inner(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Config { cfg } => {
            let config = load(&cfg, &[])?;
            print!("{}", config.to_toml());
        }
        Command::Run {
            cfg,
            controller,
            engine,
            duration,
            dt,
            out,
        } => {
            let mut extra = Vec::new();
            if let Some(d) = duration {
                extra.push(format!("sim.duration={d:?}"));
            }
            if let Some(d) = dt {
                extra.push(format!("sim.control_period={d:?}"));
            }
            let config = load(&cfg, &extra)?;
            let controller = controller.unwrap_or(config.controller.kind);
            let engine = engine.unwrap_or(config.sim.engine);
            if let Some(p) = &out {
                if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                    prepare_dir(dir)?;
                }
            }
            let r = experiment::run(&config, controller, engine, out.as_deref())?;
            println!(
                "{} on {}: {} s at {} s control period",
                controller.name(),
                engine,
                config.sim.duration,
                config.sim.control_period
            );
            print!("{}", experiment::format_cycles(&r));
            print_summary(&r);
        }
        Command::Replicate { cfg, out } => {
            let config = load(&cfg, &[])?;
            prepare_dir(&out)?;
            let engine = config.sim.engine;
            let mut results = Vec::new();
            for kind in [ControllerKind::Pd, ControllerKind::Tacit] {
                eprintln!(
                    "running {} on {engine} ({} s)...",
                    kind.name(),
                    config.sim.duration
                );
                let csv = out.join(format!("{}.csv", kind.name()));
                results.push(experiment::run(&config, kind, engine, Some(&csv))?);
            }
            let (pd, tacit) = (&results[0], &results[1]);
            let rows = experiment::table1(&config, pd, tacit);
            experiment::write_table1(&out.join("table1.csv"), &rows)?;
            let summary = Summary {
                versions: Versions {
                    crate_version: env!("CARGO_PKG_VERSION"),
                    ode_configuration: tacit_reach::ode::configuration(),
                },
                config: &config,
                table1: &rows,
                pd,
                tacit,
            };
            let mut json = serde_json::to_vec_pretty(&summary)?;
            json.push(b'\n');
            write_atomic(&out.join("summary.json"), &json)?;
            let rep = tacit_reach::report::write_replication(&out, &config, &rows)?;
            println!("Table I: energy per cycle (J), the 2-s window ending at each time");
            print!("{}", experiment::format_table1(&rows));
            for r in [pd, tacit] {
                print!("{}: ", r.controller.name());
                print_summary(r);
            }
            for c in &rep.claims {
                println!("{}: {} ({})", c.id, c.verdict, c.reason);
            }
            println!("wrote {}", out.display());
        }
        Command::Plot {
            csv,
            out,
            period,
            colormap,
        } => {
            if !(period.is_finite() && period > 0.0) {
                return input(Err(anyhow::anyhow!("--period must be > 0 s, got {period}")));
            }
            let dir = out.unwrap_or_else(|| match csv.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            });
            prepare_dir(&dir)?;
            let series =
                input(tacit_reach::series::Series::read(&csv).map_err(anyhow::Error::from))?;
            let stem = tacit_reach::report::run_stem(&csv);
            let files = tacit_reach::report::plot_series(&series, &stem, &dir, period, colormap)?;
            for f in files {
                println!("wrote {}", f.display());
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match main_inner(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
