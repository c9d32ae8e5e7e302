//! `reach merge`: the folders of a sweep's shards joined into the folder one
//! machine would have written.

use tacit_reach::batch::sweep;

use crate::cli::MergeArgs;
use crate::error::CliError;

pub fn main(args: MergeArgs) -> Result<(), CliError> {
    let r = sweep::merge(&args.dirs, &args.out)?;
    println!(
        "{} runs, {} failed: {}",
        r.runs,
        r.failed,
        args.out.join("summary.csv").display()
    );
    Ok(())
}
