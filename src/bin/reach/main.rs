//! `reach`: the command-line tool of the replication. This file only
//! dispatches: the arguments are defined in `cli`, each subcommand lives in
//! its module of `cmd`, and `error` maps every failure to its exit status.

#[macro_use]
mod console;
mod cli;
mod cmd;
mod error;

use clap::Parser;

use cli::{Cli, Command};
use cmd::Session;

fn main() {
    let cli = parse_arguments();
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
    cmd::finish(result, &session)
}

/// The command line, or its error printed and the process ended (status
/// 2). The argument parser quotes what it refuses whole; its message is
/// printed with every argument it echoes bounded and escaped
/// ([`error::bounded_echoes`]), so that a 100 kB value is not printed back
/// and a newline in a value cannot forge a line.
fn parse_arguments() -> Cli {
    use clap::error::ErrorKind;
    match Cli::try_parse() {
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
            let text = error::bounded_echoes(&e.render().ansi().to_string(), &args);
            errln!("{}", text.trim_end());
            std::process::exit(e.exit_code());
        }
    }
}
