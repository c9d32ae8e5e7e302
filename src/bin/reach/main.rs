//! `reach`: the command-line tool of the replication. This file only
//! dispatches: the arguments are defined in `cli`, each subcommand lives in
//! its module of `cmd`, and `error` maps every failure to its exit status.

#[macro_use]
mod console;
mod cli;
mod cmd;
mod error;

use cli::Command;
use cmd::Session;

fn main() {
    let cli = error::parse_arguments();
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
        Command::Optimal(args) => cmd::optimal::main(args, &mut session),
        Command::Animate(args) => cmd::animate::main(args, &mut session),
        Command::Model(command) => cmd::model::main(command, &mut session),
        Command::Completions(args) => cmd::manual::completions(args),
        Command::Man(args) => cmd::manual::man(args, &mut session),
    };
    cmd::finish(result, &mut session)
}
