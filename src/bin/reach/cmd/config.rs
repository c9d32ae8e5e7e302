//! `reach config`: the effective configuration as TOML.

use crate::cli::ConfigArgs;
use crate::error::CliError;

pub fn main(cfg: ConfigArgs) -> Result<(), CliError> {
    let config = super::load(&cfg, |_| {})?;
    print!("{}", config.to_toml());
    Ok(())
}
