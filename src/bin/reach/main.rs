//! `reach`: the command-line tool of the replication. This file only
//! dispatches: the arguments are defined in `cli`, each subcommand lives in
//! its module of `cmd`, and `error` maps every failure to its exit status.

/// A line on standard output that never panics
/// ([`tacit_reach::io::console`]): a failed write is remembered and ends
/// the command with a clear status once its work is done.
macro_rules! outln {
    () => {
        tacit_reach::io::console::out(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        tacit_reach::io::console::out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Text on standard output, as [`outln!`] without the newline.
macro_rules! out {
    ($($arg:tt)*) => {
        tacit_reach::io::console::out(format_args!($($arg)*))
    };
}

/// A line on standard error that never panics (a failure is dropped).
macro_rules! errln {
    ($($arg:tt)*) => {
        tacit_reach::io::console::note(format_args!("{}\n", format_args!($($arg)*)))
    };
}

mod cli;
mod cmd;
mod error;

use clap::Parser;

use cli::{Cli, Command};
use cmd::Session;

fn main() {
    let cli = Cli::parse();
    let mut session = Session::default();
    let result = match cli.command {
        Command::Run(args) => cmd::run::main(args, &mut session),
        Command::Replicate(args) => cmd::replicate::main(args, &mut session),
        Command::Xval(args) => cmd::xval::main(args),
        Command::Plot(args) => cmd::plot::main(args, &mut session),
        Command::Config { cfg, annotate } => cmd::config::main(cfg, annotate),
        Command::Sweep(args) => cmd::sweep::main(args, &mut session),
        Command::Merge(args) => cmd::merge::main(args, &mut session),
        Command::Calibrate(args) => cmd::calibrate::main(args, &mut session),
        Command::Assess(args) => cmd::assess::main(args, &mut session),
        Command::Fidelity(args) => cmd::fidelity::main(args, &mut session),
        Command::Extended(args) => cmd::extended::main(args, &mut session),
        Command::Animate(args) => cmd::animate::main(args, &mut session),
        Command::Model(command) => cmd::model::main(command, &mut session),
        Command::Completions(args) => cmd::manual::completions(args),
        Command::Man(args) => cmd::manual::man(args, &mut session),
    };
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
