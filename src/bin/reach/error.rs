//! The exit status of every failure, decided by its type: what the user
//! asked for is wrong (status 2: a bad file, key, value, specification,
//! shard folder or output folder, most reported before anything runs), or a
//! run failed (status 1: a simulation diverged, a write failed, a
//! cross-validation exceeded its tolerance).

use std::fmt;

use tacit_reach::batch::search::SearchError;
use tacit_reach::batch::sweep::SweepError;
use tacit_reach::config::ConfigError;
use tacit_reach::experiment::RunError;
use tacit_reach::io::{OutputError, SeriesError};
use tacit_reach::replication::ReplicateError;
use tacit_reach::report::figures::FigureError;
use tacit_reach::report::{ReportError, WriteError};
use tacit_reach::sim::ParameterError;
use tacit_reach::study::extended::ExtendedError;
use tacit_reach::study::xval::XvalError;

/// `message` (the argument parser's) with every echo of an argument that is
/// long or holds a control character replaced by its quote
/// ([`tacit_reach::sim::param::quote`]: bounded, escaped): the whole
/// argument, and its value after `=` (`--duration=...`) or after a short
/// flag (`-j...`), longest first. What control characters are left (none
/// the parser adds but its line breaks) are escaped too.
pub fn bounded_echoes(message: &str, args: &[String]) -> String {
    use tacit_reach::sim::param::{quote, QUOTE_CHARS};
    let unsafe_echo =
        |s: &str| s.chars().any(char::is_control) || s.chars().nth(QUOTE_CHARS).is_some();
    let mut echoes: Vec<&str> = Vec::new();
    for a in args {
        echoes.push(a);
        if let Some((_, value)) = a.split_once('=').filter(|_| a.starts_with('-')) {
            echoes.push(value);
        }
        if a.starts_with('-') && !a.starts_with("--") && a.len() > 2 && a.is_char_boundary(2) {
            echoes.push(&a[2..]);
        }
    }
    echoes.retain(|s| !s.is_empty() && unsafe_echo(s));
    echoes.sort_by_key(|s| std::cmp::Reverse(s.len()));
    // The parser's styles first (an echo is searched for as the styles'
    // removal left it too); then each echo where the parser quotes it
    // ('...'), and elsewhere too unless it is a single character or holds
    // a line break, which could match the parser's own text (its only
    // control character): the last pass escapes what is left.
    let mut text = without_styles(message);
    for e in echoes {
        let e = without_styles(e);
        let quoted = format!("'{e}'");
        if text.contains(&quoted) {
            text = text.replace(&quoted, &format!("'{}'", quote(&e)));
        }
        if e.chars().nth(1).is_some() && !e.contains('\n') && text.contains(&e) {
            text = text.replace(&e, &quote(&e));
        }
    }
    text.chars()
        .flat_map(|c| {
            let keep = c == '\n' || !c.is_control();
            let raw = keep.then_some(c);
            let escaped = (!keep).then(|| c.escape_debug());
            raw.into_iter().chain(escaped.into_iter().flatten())
        })
        .collect()
}

/// `text` without the parser's styles (`ESC [ digits ; ... m`); every other
/// escape is left for [`bounded_echoes`] to escape.
fn without_styles(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("\x1b[") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        let params = after
            .find(|c: char| !(c.is_ascii_digit() || c == ';'))
            .unwrap_or(after.len());
        if after[params..].starts_with('m') {
            rest = &after[params + 1..];
        } else {
            out.push('\x1b');
            rest = &rest[i + 1..];
        }
    }
    out.push_str(rest);
    out
}

/// A command's failure, with its class.
pub enum CliError {
    /// What the user asked for is wrong (exit status 2).
    Input(Box<dyn std::error::Error>),
    /// A run failed (exit status 1).
    Failure(Box<dyn std::error::Error>),
}

impl CliError {
    /// A bad-input error from a message.
    pub fn input(message: String) -> CliError {
        CliError::Input(message.into())
    }

    /// A failure from a message.
    pub fn failure(message: String) -> CliError {
        CliError::Failure(message.into())
    }

    /// The process's exit status.
    pub fn exit_status(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failure(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(e) | CliError::Failure(e) => write!(f, "{e}"),
        }
    }
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> CliError {
        CliError::Input(e.into())
    }
}

impl From<ParameterError> for CliError {
    fn from(e: ParameterError) -> CliError {
        CliError::Input(e.into())
    }
}

impl From<SeriesError> for CliError {
    /// A time series given as input that cannot be read.
    fn from(e: SeriesError) -> CliError {
        CliError::Input(e.into())
    }
}

impl From<OutputError> for CliError {
    /// An output folder that cannot be created or written in, or an output
    /// path that is not (or names no) regular file, is bad input; a write
    /// that fails after that is a failure.
    fn from(e: OutputError) -> CliError {
        match e {
            OutputError::CreateDir { .. }
            | OutputError::NotWritable { .. }
            | OutputError::NotRegular { .. }
            | OutputError::Busy { .. }
            | OutputError::MountPoint(_)
            | OutputError::MountInside { .. }
            | OutputError::ParentNotWritable { .. }
            | OutputError::NotAFolder { .. }
            | OutputError::NoFolderName(_)
            | OutputError::NotAFilePath(_) => CliError::Input(e.into()),
            _ => CliError::Failure(e.into()),
        }
    }
}

impl From<RunError> for CliError {
    fn from(e: RunError) -> CliError {
        match e {
            RunError::Invalid(_) => CliError::Input(e.into()),
            // A series that cannot be created is bad input as any output.
            RunError::Output(o) => CliError::from(o),
            RunError::Engine(_) | RunError::Simulation(_) => CliError::Failure(e.into()),
        }
    }
}

impl From<ReplicateError> for CliError {
    fn from(e: ReplicateError) -> CliError {
        match e {
            ReplicateError::Run {
                source: RunError::Invalid(_),
                ..
            } => CliError::Input(e.into()),
            // Checked before anything runs: an arm the figures cannot draw.
            ReplicateError::Report(ReportError::Figure(FigureError::Runs(_)))
            | ReplicateError::NoEngine
            | ReplicateError::Invalid(_) => CliError::Input(e.into()),
            ReplicateError::Output(e) => e.into(),
            ReplicateError::Run { .. }
            | ReplicateError::Ode(_)
            | ReplicateError::Series(_)
            | ReplicateError::Report(_)
            | ReplicateError::Decomposition(_)
            | ReplicateError::NoOutput
            | ReplicateError::Stopped => CliError::Failure(e.into()),
        }
    }
}

impl From<FigureError> for CliError {
    /// Runs the figures cannot draw (another joint count, fewer than 2
    /// rows: checked before anything is drawn) are bad input, also inside
    /// a named run's error (`reach plot`'s); what fails while drawing, a
    /// failure.
    fn from(e: FigureError) -> CliError {
        match e {
            FigureError::Output(e) => e.into(),
            FigureError::Runs(_) => CliError::Input(e.into()),
            FigureError::Of { ref source, .. } if matches!(**source, FigureError::Runs(_)) => {
                CliError::Input(e.into())
            }
            FigureError::Of { .. }
            | FigureError::Font(_)
            | FigureError::Draw { .. }
            | FigureError::Encode(_) => CliError::Failure(e.into()),
        }
    }
}

impl From<XvalError> for CliError {
    fn from(e: XvalError) -> CliError {
        match e {
            XvalError::Run(e) => e.into(),
            XvalError::Mismatch(_) => CliError::Failure(e.into()),
        }
    }
}

impl From<SweepError> for CliError {
    fn from(e: SweepError) -> CliError {
        match e {
            SweepError::Spec(_) | SweepError::Records(_) => CliError::Input(e.into()),
            SweepError::Output(e) => e.into(),
            SweepError::Pool(_) => CliError::Failure(e.into()),
        }
    }
}

impl From<SearchError> for CliError {
    /// A calibration or a study asked for what cannot be searched is bad
    /// input; workers that cannot start, a failure.
    fn from(e: SearchError) -> CliError {
        match e {
            SearchError::Invalid(_) => CliError::Input(e.into()),
            SearchError::Pool(_) => CliError::Failure(e.into()),
        }
    }
}

impl From<WriteError> for CliError {
    fn from(e: WriteError) -> CliError {
        match e {
            WriteError::Output(e) => e.into(),
            WriteError::Figure(e) => e.into(),
            WriteError::Ode(_) => CliError::Failure(e.into()),
        }
    }
}

impl From<ExtendedError> for CliError {
    /// A bad preset or key is bad input; a run or a decomposition that
    /// fails, a failure.
    fn from(e: ExtendedError) -> CliError {
        match e {
            ExtendedError::Config(e) => e.into(),
            ExtendedError::Invalid(_) => CliError::Input(e.into()),
            ExtendedError::Run { ref source, .. } if matches!(source, RunError::Invalid(_)) => {
                CliError::Input(e.into())
            }
            _ => CliError::Failure(e.into()),
        }
    }
}

/// The command line, or its error printed and the process ended (status
/// 2). The argument parser quotes what it refuses whole; its message is
/// printed with every argument it echoes bounded and escaped
/// ([`bounded_echoes`]), so that a 100 kB value is not printed back
/// and a newline in a value cannot forge a line.
pub fn parse_arguments() -> crate::cli::Cli {
    use clap::error::ErrorKind;
    use clap::Parser;
    match crate::cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let shown = matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            );
            if shown {
                e.exit();
            }
            let args: Vec<String> = std::env::args_os()
                .skip(1)
                .map(|a| a.to_string_lossy().into_owned())
                .collect();
            // Styled, where the echoes are still whole (the plain
            // rendering strips what looks like a terminal sequence from
            // them); the styles go after.
            let text = bounded_echoes(&e.render().ansi().to_string(), &args);
            errln!("{}", text.trim_end());
            std::process::exit(e.exit_code());
        }
    }
}
