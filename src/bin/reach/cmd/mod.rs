//! One module per subcommand, and what they share: loading the
//! configuration, preparing output folders, the worker count.

pub mod animate;
pub mod assess;
pub mod calibrate;
pub mod config;
pub mod extended;
pub mod fidelity;
pub mod manual;
pub mod merge;
pub mod model;
pub mod optimal;
pub mod plot;
pub mod replicate;
pub mod run;
pub mod sweep;
pub mod xval;

use std::path::{Path, PathBuf};

use tacit_reach::config::{Config, ValidConfig};
use tacit_reach::io;

use crate::cli::ConfigArgs;
use crate::error::CliError;

/// What a command leaves to undo if it fails: the output folders it created.
/// Starting one installs the signal handlers that remove the command's
/// temporaries on SIGINT, SIGTERM and SIGHUP.
pub struct Session {
    created: Vec<PathBuf>,
    /// The folders this command writes in, by their real path, and their
    /// locks (released when the command ends).
    held: Vec<(PathBuf, io::FolderLock)>,
}

impl Default for Session {
    fn default() -> Self {
        if let Err(e) = io::cleanup::install_signal_handlers() {
            errln!("warning: signals will not clean up temporaries: {e}");
        }
        Session {
            created: Vec::new(),
            held: Vec::new(),
        }
    }
}

impl Session {
    /// Refuses an output path that exists and is not a regular file, before
    /// anything runs.
    pub fn check_output(&self, path: &Path) -> Result<(), CliError> {
        Ok(io::check_destination(path)?)
    }

    /// Refuses an output that is one of the command's inputs (the same file,
    /// by any name), which writing it would replace.
    pub fn check_not_input(&self, out: &Path, inputs: &[&Path]) -> Result<(), CliError> {
        use std::os::unix::fs::MetadataExt;
        let Ok(o) = std::fs::metadata(out) else {
            return Ok(());
        };
        for input in inputs {
            if std::fs::metadata(input).is_ok_and(|i| i.dev() == o.dev() && i.ino() == o.ino()) {
                return Err(CliError::input(format!(
                    "the output {} is the input {}: writing it would replace what is read; \
                     name another output",
                    tacit_reach::sim::param::shown(out),
                    tacit_reach::sim::param::shown(input)
                )));
            }
        }
        Ok(())
    }

    /// Makes sure `dir` exists and can be written in, before anything runs
    /// (a folder that cannot be is bad input), remembering the folders made.
    pub fn prepare_dir(&mut self, dir: &Path) -> Result<(), CliError> {
        let made = io::prepare_dir(dir)?;
        // A signal removes them too, where still empty.
        io::cleanup::register_created(&made);
        self.created.extend(made);
        Ok(())
    }

    /// Takes the lock of the folder the output file `path` lies in, shared
    /// with other writers of single files ([`io::Access::Files`]), before
    /// anything runs: a command replacing that folder whole is refused
    /// while this one runs, and this one while it does. Call it once the
    /// folder exists ([`Session::prepare_dir`]).
    pub fn hold_for_file(&mut self, path: &Path) -> Result<(), CliError> {
        self.hold(io::kinds::parent_of(path), io::Access::Files)
    }

    /// Takes the lock of `dir` for files of this command's own written in
    /// it ([`io::Access::Files`], as [`Session::hold_for_file`]): a set of
    /// files (a plot's, an assessment's, the manual's) is made whole in its
    /// hidden folder and renamed in, so two sets of other names may be
    /// written at once; a command replacing the folder whole may not. Call
    /// it once the folder exists.
    pub fn hold_folder(&mut self, dir: &Path) -> Result<(), CliError> {
        self.hold(dir, io::Access::Files)
    }

    fn hold(&mut self, dir: &Path, access: io::Access) -> Result<(), CliError> {
        let real = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        // A lock file's second lock in one process would be refused as
        // another's: one lock a folder.
        if self.held.iter().any(|(p, _)| *p == real) {
            return Ok(());
        }
        let lock = io::lock::of_folder(dir, access)?;
        self.held.push((real, lock));
        Ok(())
    }

    /// Removes the folders this command created, where they are still empty.
    pub fn clean_up(&self) {
        io::remove_created_dirs(&self.created);
    }
}

/// Ends the process with the status of `result`: 0, or the error's (after
/// printing it and removing the folders the command made); a failed
/// standard output turns a success into status 1 (141 for a closed pipe).
/// A signal that has arrived takes precedence: its status is the
/// process's, and an error its clean-up caused is not reported. The
/// folders' locks are let go first (the process exits without dropping
/// what it holds), so that their files go with them.
pub fn finish(result: Result<(), CliError>, session: &mut Session) -> ! {
    session.held.clear();
    let code = match result {
        Ok(()) => match tacit_reach::io::console::stdout_failure() {
            None => 0,
            // A reader that stopped reading: the status a shell gives a
            // command SIGPIPE ended, without a message.
            Some(std::io::ErrorKind::BrokenPipe) => 141,
            Some(kind) => {
                errln!(
                    "error: cannot write to standard output: {}",
                    std::io::Error::from(kind)
                );
                1
            }
        },
        Err(e) => {
            // A failure the clean-up of a signal caused is not reported:
            // the signal's status is the process's.
            tacit_reach::io::cleanup::hold_if_signalled();
            session.clean_up();
            errln!("error: {e}");
            i32::from(e.exit_status())
        }
    };
    tacit_reach::io::cleanup::exit(code)
}

/// The configuration of `args`, with `adjust` (the command's typed flags)
/// applied before validation: the command's one validation.
pub fn load(args: &ConfigArgs, adjust: impl FnOnce(&mut Config)) -> Result<ValidConfig, CliError> {
    let layers = match &args.model {
        Some(path) => vec![model::read_matode(path, "--model")?.to_tree()],
        None => Vec::new(),
    };
    let config = Config::load_adjusted(
        &args.preset,
        &layers,
        args.config.as_deref(),
        &args.set,
        adjust,
    )
    .map_err(|e| match e {
        // The one file load_adjusted reads is --config's.
        tacit_reach::config::ConfigError::Read { .. } => CliError::input(format!("--config: {e}")),
        e => e.into(),
    })?;
    for w in config.scale_warnings() {
        errln!("warning: {w}");
    }
    Ok(config)
}

/// What a configuration is called in a verdict column: the preset's name,
/// `(modified)` when a model file, a configuration file or an override
/// changed it.
pub fn label(args: &ConfigArgs) -> String {
    if args.model.is_none() && args.config.is_none() && args.set.is_empty() {
        args.preset.clone()
    } else {
        format!("{} (modified)", args.preset)
    }
}

/// `--integrator` where no rigid engine runs: ODE integrates with its own
/// step function, so the flag could only be ignored.
pub fn integrator_without_rigid() -> CliError {
    CliError::input(
        "--integrator chooses the rigid engine's integrator, and no rigid engine runs here \
         (ODE steps with its own step function): add --engine rigid, or leave --integrator out"
            .to_string(),
    )
}

/// Worker threads: `n`, or the number of CPUs; at most 4 per CPU (more
/// only cost thread start-ups: `--jobs 10000` took 89 s for 4 runs).
pub fn jobs(n: Option<u16>) -> usize {
    let cpus = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let cap = 4 * cpus;
    match n.map(usize::from) {
        None => cpus,
        Some(n) if n > cap => {
            errln!("note: --jobs {n} is more than 4 per CPU; using {cap}");
            cap
        }
        Some(n) => n,
    }
}

/// Refuses, before anything runs, a command whose memory estimate exceeds
/// the limit ([`tacit_reach::study::memory`]): `estimate(v)` is what it
/// would hold (bytes, the process not counted) were its flag `v` (`value`
/// given; `flag` the flag's words, `unit` its unit), `what` what it holds.
/// The refusal names the flag, the memory needed, the limit and the
/// largest value that fits.
pub fn check_memory(
    flag: &str,
    value: f64,
    unit: &str,
    what: String,
    estimate: impl Fn(f64) -> u64,
) -> Result<(), CliError> {
    use tacit_reach::study::memory::{check_need, Refusal};
    check_need(flag, value, unit, what, estimate).map_err(|e| match e {
        Refusal::Limit(m) => CliError::input(m),
        Refusal::Exceeded(e) => CliError::Input(e.into()),
    })
}
