//! `reach merge`: the folders of a sweep's shards joined into the folder one
//! machine would have written.

use std::path::Path;

use tacit_reach::batch::sweep;

use super::Session;
use crate::cli::MergeArgs;
use crate::error::CliError;

pub fn main(args: MergeArgs, session: &mut Session) -> Result<(), CliError> {
    // The merged folder is swapped in whole: its parent must exist.
    let parent = match args.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    session.prepare_dir(parent)?;
    let r = sweep::merge(&args.dirs, &args.out)?;
    outln!(
        "{} runs, {} failed: {}",
        r.runs,
        r.failed,
        args.out.join("summary.csv").display()
    );
    Ok(())
}
