//! `reach completions` and `reach man`: the shell completions and the man
//! pages, generated from the command-line definition in `cli.rs`, so that
//! they always match it.

use clap::CommandFactory;

use tacit_reach::io::write_atomic;

use super::Session;
use crate::cli::{Cli, CompletionsArgs, ManArgs};
use crate::error::CliError;

pub fn completions(args: CompletionsArgs) -> Result<(), CliError> {
    let mut cmd = Cli::command();
    clap_complete::generate(args.shell, &mut cmd, "reach", &mut std::io::stdout());
    Ok(())
}

/// One page for `reach` and one per subcommand (`reach-run.1`, ...).
pub fn man(args: ManArgs, session: &mut Session) -> Result<(), CliError> {
    session.prepare_dir(&args.out)?;
    let root = Cli::command();
    let mut pages = vec![("reach".to_string(), root.clone())];
    for sub in root.get_subcommands() {
        let name = format!("reach-{}", sub.get_name());
        // A page titled by the full name, as man(1) looks it up.
        pages.push((name.clone(), sub.clone().name(name)));
    }
    for (name, cmd) in pages {
        let mut roff = Vec::new();
        clap_mangen::Man::new(cmd)
            .render(&mut roff)
            .map_err(|e| CliError::failure(format!("rendering the man page {name}: {e}")))?;
        let path = args.out.join(format!("{name}.1"));
        write_atomic(&path, &roff)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
