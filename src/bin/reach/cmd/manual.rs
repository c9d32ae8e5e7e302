//! `reach completions` and `reach man`: the shell completions and the man
//! pages, generated from the command-line definition in `cli.rs`, so that
//! they always match it.

use clap::CommandFactory;

use tacit_reach::io::{write_atomic, FileSet};

use super::Session;
use crate::cli::{Cli, CompletionsArgs, ManArgs};
use crate::error::CliError;

pub fn completions(args: CompletionsArgs) -> Result<(), CliError> {
    let mut cmd = Cli::command();
    // Generated whole first: standard output is written once, and never
    // panics when it fails.
    let mut text = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "reach", &mut text);
    tacit_reach::io::console::out_bytes(&text);
    Ok(())
}

/// One page for `reach` and one per subcommand (`reach-run.1`, ...).
pub fn man(args: ManArgs, session: &mut Session) -> Result<(), CliError> {
    session.prepare_dir(&args.out)?;
    session.hold_folder(&args.out)?;
    let root = Cli::command();
    let mut pages = vec![("reach".to_string(), root.clone())];
    for sub in root.get_subcommands() {
        let name = format!("reach-{}", sub.get_name());
        // A page titled by the full name, as man(1) looks it up.
        pages.push((name.clone(), sub.clone().name(name)));
    }
    // Every page's name checked before any is written.
    for (name, _) in &pages {
        session.check_output(&args.out.join(format!("{name}.1")))?;
    }
    // The pages replace their namesakes together, once all are rendered.
    let set = FileSet::create(&args.out)?;
    for (name, cmd) in pages {
        let mut roff = Vec::new();
        clap_mangen::Man::new(cmd)
            .render(&mut roff)
            .map_err(|e| CliError::failure(format!("rendering the man page {name}: {e}")))?;
        write_atomic(&set.path().join(format!("{name}.1")), &roff)?;
    }
    for path in set.commit()? {
        outln!("wrote {}", tacit_reach::sim::param::shown(&path));
    }
    Ok(())
}
