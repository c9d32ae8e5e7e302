//! `reach`: the command-line tool of the replication.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use tacit_reach::config::{Config, ControllerKind};
use tacit_reach::engine::{EngineKind, Integrator};
use tacit_reach::experiment::{self, RunResult};
use tacit_reach::output::write_atomic;
use tacit_reach::xval::{self, Tolerances};
use tacit_reach::{calibrate, sweep};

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
    /// The built-in configuration to start from: `paper` (SPEC.md's readings and
    /// preliminary gains) or `paper-calibrated` (the gains `reach calibrate` found).
    #[arg(long, value_name = "NAME", default_value = "paper",
          value_parser = clap::builder::PossibleValuesParser::new(tacit_reach::config::PRESETS))]
    preset: String,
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
        /// The rigid engine's integrator, overriding sim.integrator.
        #[arg(long, value_enum)]
        integrator: Option<Integrator>,
        /// Simulated time (s), overriding sim.duration.
        #[arg(long, value_name = "S", allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Control period (s), overriding sim.control_period.
        #[arg(long, value_name = "S", allow_negative_numbers = true)]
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
        /// Output folder for pd.csv, tacit.csv, table1.csv and summary.json (ODE),
        /// pd_rigid.csv, tacit_rigid.csv, table1_rigid.csv and summary_rigid.json
        /// (the rigid engine), and claims.json, claims.md, the figures (PNG and
        /// SVG) and report.md (from the ODE runs when ODE ran).
        #[arg(long, value_name = "DIR", default_value = "results")]
        out: PathBuf,
        /// The physics engine, or both (default: the configuration's sim.engine).
        #[arg(long, value_enum)]
        engine: Option<EngineChoice>,
        /// The rigid engine's integrator, overriding sim.integrator.
        #[arg(long, value_enum)]
        integrator: Option<Integrator>,
    },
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
    Xval {
        #[command(flatten)]
        cfg: ConfigArgs,
        /// The controller(s) to compare.
        #[arg(long, value_enum, default_value = "both")]
        controller: ControllerChoice,
        /// Simulated time (s), overriding sim.duration.
        #[arg(long, value_name = "S", allow_negative_numbers = true)]
        duration: Option<f64>,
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
    /// Run a sweep: every run of a specification (a base configuration and axes
    /// over configuration keys), in parallel, into DIR/summary.csv (see docs/sweeps.md).
    Sweep {
        /// The sweep specification (TOML).
        spec: PathBuf,
        /// Output folder (default: results/sweeps/NAME, NAME the file name of SPEC without .toml).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads (default: the number of CPUs).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Run only shard I of N (0-based: the runs whose index % N == I), such as
        /// `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
        #[arg(long, value_name = "I/N")]
        shard: Option<sweep::Shard>,
        /// Keep the completed runs already in DIR and do only the rest.
        #[arg(long)]
        resume: bool,
        /// Also write each run's time series to DIR/series/ID.csv (ID the run id).
        #[arg(long)]
        series: bool,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
        /// Stop after starting N runs, leaving DIR as a kill would (for tests).
        #[arg(long, value_name = "N", hide = true)]
        stop_after: Option<usize>,
    },
    /// Join the output folders of a sweep's shards into one, with the summary a
    /// single-machine sweep would write.
    Merge {
        /// The shards' output folders.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// The merged output folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Search k, A, B, C for the best match to the paper's Table I and its
    /// tacit/PD vertical displacement ratio, under each reading of SPEC.md section 2.
    Calibrate {
        #[command(flatten)]
        cfg: ConfigArgs,
        /// The physics engine (default: the configuration's sim.engine).
        #[arg(long, value_enum)]
        engine: Option<EngineKind>,
        /// Simulated runs to spend (each sim.duration long; half on a random
        /// search, half on a Nelder-Mead search per reading).
        #[arg(long, value_name = "N", default_value_t = 600)]
        budget: usize,
        /// Seed of the random search.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: the number of CPUs).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Search A, B and C per joint.
        #[arg(long)]
        per_joint: bool,
        /// Also search the inertia scale factor (arm.inertia_scale).
        #[arg(long)]
        search_inertia: bool,
        /// Also search the control period (sim.control_period).
        #[arg(long)]
        search_step: bool,
        /// Output folder.
        #[arg(long, value_name = "DIR", default_value = "results/calibrate")]
        out: PathBuf,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
}

/// `--engine` of `reach replicate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum EngineChoice {
    /// ODE only.
    Ode,
    /// The rigid engine only.
    Rigid,
    /// ODE, then the rigid engine.
    Both,
}

/// `--controller` of `reach xval`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ControllerChoice {
    /// PD control.
    Pd,
    /// Tacit learning.
    Tacit,
    /// PD, then tacit learning.
    Both,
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
    input(Config::load_preset(
        &cfg.preset,
        cfg.config.as_deref(),
        &set,
    ))
}

/// Checks that `dir` exists (creating it) and is writable, before any run.
fn prepare_dir(dir: &Path) -> anyhow::Result<()> {
    input((|| {
        // Remember the folders this run creates, so that a failure removes
        // them again when they are still empty (see `main`).
        let mut missing = Vec::new();
        let mut d = Some(dir);
        while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
            missing.push(p.to_path_buf());
            d = p.parent();
        }
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        CREATED_DIRS.with(|c| c.borrow_mut().extend(missing));
        let probe = dir.join(format!(".reach-probe-{}", std::process::id()));
        std::fs::write(&probe, b"")
            .with_context(|| format!("output folder {} is not writable", dir.display()))?;
        let _ = std::fs::remove_file(probe);
        Ok(())
    })())
}

thread_local! {
    /// Output folders created by this process, innermost first.
    static CREATED_DIRS: std::cell::RefCell<Vec<PathBuf>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Removes the folders this process created, where they are still empty.
fn remove_created_dirs() {
    CREATED_DIRS.with(|c| {
        for d in c.borrow().iter() {
            let _ = std::fs::remove_dir(d);
        }
    });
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

/// The engine as printed: "ode" or "rigid (sie)".
fn engine_label(engine: EngineKind, config: &Config) -> String {
    match engine {
        EngineKind::Ode => engine.to_string(),
        EngineKind::Rigid => format!("{engine} ({})", config.sim.integrator),
    }
}

/// Runs PD and tacit on `engine` and writes the time series, Table I and the
/// summary into `out`, the file names ending in `suffix` ("" for ODE: pd.csv,
/// tacit.csv, table1.csv, summary.json).
/// Runs PD and tacit on `engine`, streaming each time series to a hidden
/// pending name in `out` (recorded in `pending` with its final name, the file
/// name ending in `suffix`: "" for ODE, "_rigid" for the rigid engine).
/// Nothing is renamed into place here: the caller does that once every run
/// of every engine has succeeded, so a failure never leaves new files beside
/// old ones.
fn simulate(
    config: &Config,
    engine: EngineKind,
    out: &Path,
    suffix: &str,
    pending: &mut Vec<(PathBuf, PathBuf)>,
) -> anyhow::Result<Vec<RunResult>> {
    let mut results = Vec::new();
    for kind in [ControllerKind::Pd, ControllerKind::Tacit] {
        eprintln!(
            "running {} on {} ({} s)...",
            kind.name(),
            engine_label(engine, config),
            config.sim.duration
        );
        let tmp = out.join(format!(
            ".{}{suffix}.csv.pending-{}",
            kind.name(),
            std::process::id()
        ));
        let done = out.join(format!("{}{suffix}.csv", kind.name()));
        let r = experiment::run(config, kind, engine, Some(&tmp)).map_err(|e| {
            e.context(format!(
                "the {} run on {}",
                kind.name(),
                engine_label(engine, config)
            ))
        })?;
        results.push(r);
        pending.push((tmp, done));
    }
    Ok(results)
}

/// Writes Table I and the summary of one engine's PD and tacit runs into
/// `out` (names ending in `suffix`), and prints them.
fn write_tables(
    config: &Config,
    engine: EngineKind,
    out: &Path,
    suffix: &str,
    results: &[RunResult],
) -> anyhow::Result<Vec<experiment::TableRow>> {
    let (pd, tacit) = (&results[0], &results[1]);
    let rows = experiment::table1(config, pd, tacit);
    experiment::write_table1(&out.join(format!("table1{suffix}.csv")), &rows)?;
    let summary = Summary {
        versions: Versions {
            crate_version: env!("CARGO_PKG_VERSION"),
            ode_configuration: tacit_reach::ode::configuration(),
        },
        config,
        table1: &rows,
        pd,
        tacit,
    };
    let mut json = serde_json::to_vec_pretty(&summary)?;
    json.push(b'\n');
    write_atomic(&out.join(format!("summary{suffix}.json")), &json)?;
    match engine {
        EngineKind::Ode => {
            println!("Table I: energy per cycle (J), the 2-s window ending at each time")
        }
        EngineKind::Rigid => println!(
            "Table I on {}: energy per cycle (J), the 2-s window ending at each time",
            engine_label(engine, config)
        ),
    }
    print!("{}", experiment::format_table1(&rows));
    for r in [pd, tacit] {
        print!("{}: ", r.controller.name());
        print_summary(r);
    }
    Ok(rows)
}

fn jobs(n: Option<u16>) -> usize {
    n.map(usize::from).unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    })
}

fn main_inner(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Sweep {
            spec,
            out,
            jobs: n,
            shard,
            resume,
            series,
            quiet,
            stop_after,
        } => {
            let plan = input(sweep::Plan::from_file(&spec))?;
            let out = out.unwrap_or_else(|| {
                let name = spec.file_stem().unwrap_or_default();
                Path::new("results").join("sweeps").join(name)
            });
            prepare_dir(&out)?;
            let opts = sweep::Options {
                out: out.clone(),
                jobs: jobs(n),
                shard: shard.unwrap_or(sweep::Shard::ALL),
                resume,
                series,
                progress: if quiet {
                    sweep::Progress::Quiet
                } else {
                    sweep::Progress::Auto
                },
                stop_after,
            };
            let r = sweep::run(&plan, &opts)?;
            if r.stopped {
                anyhow::bail!(
                    "stopped after {} runs (--stop-after); `--resume` goes on",
                    r.ran
                );
            }
            println!(
                "{} runs ({} distinct; {} kept, {} run now), {} failed: {}",
                r.runs,
                r.distinct,
                r.kept,
                r.ran,
                r.failed,
                out.join("summary.csv").display()
            );
        }
        Command::Merge { dirs, out } => {
            let r = input(sweep::merge(&dirs, &out))?;
            println!(
                "{} runs, {} failed: {}",
                r.runs,
                r.failed,
                out.join("summary.csv").display()
            );
        }
        Command::Calibrate {
            cfg,
            engine,
            budget,
            seed,
            jobs: n,
            per_joint,
            search_inertia,
            search_step,
            out,
            quiet,
        } => {
            let base = load(&cfg, &[])?;
            prepare_dir(&out)?;
            let opts = calibrate::Options {
                engine: engine.unwrap_or(base.sim.engine),
                base,
                budget,
                seed,
                jobs: jobs(n),
                space: calibrate::Space {
                    per_joint,
                    inertia: search_inertia,
                    step: search_step,
                },
                progress: !quiet,
            };
            let cal = input(calibrate::calibrate(&opts))?;
            calibrate::write(&out, &cal)?;
            for r in &cal.readings {
                println!("{}", calibrate::format_fit(r));
            }
            println!("{} runs; wrote {}", cal.runs, out.display());
        }
        Command::Config { cfg } => {
            let config = load(&cfg, &[])?;
            print!("{}", config.to_toml());
        }
        Command::Run {
            cfg,
            controller,
            engine,
            integrator,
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
            if let Some(i) = integrator {
                extra.push(format!("sim.integrator={i}"));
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
                engine_label(engine, &config),
                config.sim.duration,
                config.sim.control_period
            );
            print!("{}", experiment::format_cycles(&r));
            if r.cycles.is_empty() {
                eprintln!(
                    "note: the run is shorter than one task cycle ({} s), so there are no \
                     per-cycle metrics",
                    1.0 / config.target.frequency
                );
            }
            print_summary(&r);
        }
        Command::Replicate {
            cfg,
            out,
            engine,
            integrator,
        } => {
            let mut extra = Vec::new();
            if let Some(i) = integrator {
                extra.push(format!("sim.integrator={i}"));
            }
            let config = load(&cfg, &extra)?;
            prepare_dir(&out)?;
            let engines: &[EngineKind] = match engine {
                None => std::slice::from_ref(&config.sim.engine),
                Some(EngineChoice::Ode) => &[EngineKind::Ode],
                Some(EngineChoice::Rigid) => &[EngineKind::Rigid],
                Some(EngineChoice::Both) => &[EngineKind::Ode, EngineKind::Rigid],
            };
            let suffix = |e: EngineKind| match e {
                EngineKind::Ode => "",
                EngineKind::Rigid => "_rigid",
            };
            // Every simulation first, to pending names; then every series is
            // renamed into place, then the tables, summaries and report.
            let mut pending = Vec::new();
            let mut runs = Vec::new();
            for &e in engines {
                match simulate(&config, e, &out, suffix(e), &mut pending) {
                    Ok(r) => runs.push((e, r)),
                    Err(err) => {
                        for (tmp, _) in &pending {
                            let _ = std::fs::remove_file(tmp);
                        }
                        return Err(err);
                    }
                }
            }
            for (tmp, done) in &pending {
                std::fs::rename(tmp, done)
                    .with_context(|| format!("cannot create {}", done.display()))?;
            }
            let mut tables = Vec::new();
            for (e, results) in &runs {
                let rows = write_tables(&config, *e, &out, suffix(*e), results)?;
                tables.push((suffix(*e), rows));
            }
            // The report is drawn from the first engine's runs (ODE when it ran).
            let (suffix, rows) = &tables[0];
            let rep = tacit_reach::report::write_replication(&out, suffix, &config, rows)?;
            for c in &rep.claims {
                println!("{}: {} ({})", c.id, c.verdict, c.reason);
            }
            println!("wrote {}", out.display());
        }
        Command::Xval {
            cfg,
            controller,
            duration,
        } => {
            let mut extra = Vec::new();
            if let Some(d) = duration {
                extra.push(format!("sim.duration={d:?}"));
            }
            let config = load(&cfg, &extra)?;
            let kinds: &[ControllerKind] = match controller {
                ControllerChoice::Pd => &[ControllerKind::Pd],
                ControllerChoice::Tacit => &[ControllerKind::Tacit],
                ControllerChoice::Both => &[ControllerKind::Pd, ControllerKind::Tacit],
            };
            let tol = Tolerances::default();
            let mut exceeded = Vec::new();
            for &kind in kinds {
                eprintln!(
                    "cross-validating {} on ode and {} ({} s)...",
                    kind.name(),
                    engine_label(EngineKind::Rigid, &config),
                    config.sim.duration
                );
                let c = xval::compare(&config, kind)?;
                print!("{}", c.format(&tol));
                exceeded.extend(c.exceeded(&tol));
            }
            if !exceeded.is_empty() {
                let list: Vec<String> = exceeded.iter().map(|e| e.to_string()).collect();
                anyhow::bail!("cross-validation failed: {}", list.join("; "));
            }
            println!("cross-validation passed");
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
            let series =
                input(tacit_reach::series::Series::read(&csv).map_err(anyhow::Error::from))?;
            prepare_dir(&dir)?;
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
            remove_created_dirs();
            eprintln!("error: {e:#}");
            if e.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
