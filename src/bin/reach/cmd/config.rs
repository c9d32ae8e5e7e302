//! `reach config`: the effective configuration as TOML, with `--annotate`
//! a comment above each table and key giving its meaning and unit.

use tacit_reach::config::annotate::annotate;

use crate::cli::ConfigArgs;
use crate::error::CliError;

pub fn main(cfg: ConfigArgs, annotated: bool) -> Result<(), CliError> {
    let config = super::load(&cfg, |_| {})?;
    let text = config.to_toml();
    if annotated {
        out!("{}", annotate(&text));
    } else {
        out!("{text}");
    }
    Ok(())
}
