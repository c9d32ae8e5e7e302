//! `reach merge`: the folders of a sweep's shards joined into the folder one
//! machine would have written.

use tacit_reach::batch::sweep;

use super::Session;
use crate::cli::MergeArgs;
use crate::error::CliError;

pub fn main(args: MergeArgs, session: &mut Session) -> Result<(), CliError> {
    // The merged folder is swapped in whole: its parent must exist.
    session.prepare_dir(tacit_reach::io::kinds::parent_of(&args.out))?;
    let r = sweep::merge(&args.dirs, &args.out)?;
    outln!(
        "{} runs, {} failed: {}",
        r.runs,
        r.failed,
        tacit_reach::sim::param::shown(&args.out.join("summary.csv"))
    );
    Ok(())
}
