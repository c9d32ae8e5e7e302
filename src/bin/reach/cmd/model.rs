//! `reach model import|export`: MatODE/odesim XML, MuJoCo MJCF, OpenSim's
//! model and a run as OpenSim's motion file.

use std::path::Path;

use tacit_reach::config::matode::{self, MatodeModel};
use tacit_reach::config::{mjcf, osim, Config};
use tacit_reach::io::{motion, write_atomic};
use tacit_reach::sim::series::Series;

use super::Session;
use crate::cli::{ModelCommand, ModelFormat};
use crate::error::CliError;

/// Reads and imports a MatODE model file, at most
/// [`matode::MAX_MODEL_BYTES`] long; `flag` (`--model`, or `FILE` for
/// `reach model import`) names where the path was given in errors.
pub fn read_matode(path: &Path, flag: &str) -> Result<MatodeModel, CliError> {
    let text = tacit_reach::config::read_capped(path, matode::MAX_MODEL_BYTES, "a model file")
        .map_err(|e| {
            CliError::input(format!(
                "{flag}: cannot read model file {}: {e}",
                tacit_reach::sim::param::shown(&path)
            ))
        })?;
    matode::import(&text).map_err(|e| {
        CliError::input(format!(
            "model file {}: {e}",
            tacit_reach::sim::param::shown(&path)
        ))
    })
}

fn emit(text: &str, out: Option<&Path>, session: &mut Session) -> Result<(), CliError> {
    match out {
        None => out!("{text}"),
        Some(path) => {
            session.check_output(path)?;
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                session.prepare_dir(dir)?;
            }
            session.hold_for_file(path)?;
            write_atomic(path, text.as_bytes())?;
            errln!("wrote {}", tacit_reach::sim::param::shown(&path));
        }
    }
    Ok(())
}

pub fn main(command: ModelCommand, session: &mut Session) -> Result<(), CliError> {
    match command {
        ModelCommand::Import {
            file,
            preset,
            set,
            out,
        } => {
            if let Some(out) = &out {
                session.check_not_input(out, &[&file])?;
            }
            let model = read_matode(&file, "FILE")?;
            let config = Config::load_adjusted(&preset, &[model.to_tree()], None, &set, |_| {})?;
            emit(&config.to_toml(), out.as_deref(), session)
        }
        ModelCommand::Export {
            cfg,
            format,
            series,
            out,
        } => {
            if let Some(out) = &out {
                let mut read = cfg.inputs();
                read.extend(series.as_deref());
                session.check_not_input(out, &read)?;
            }
            let config = super::load(&cfg, |_| {})?;
            let text = match (format, series) {
                (ModelFormat::Mot, Some(csv)) => motion_file(&config, &csv)?,
                (ModelFormat::Mot, None) => {
                    return Err(CliError::input(
                        "--format mot: give the run to write with --series RUN.csv".into(),
                    ))
                }
                (_, Some(_)) => {
                    return Err(CliError::input(
                        "--series: only --format mot writes a run; the model formats take none"
                            .into(),
                    ))
                }
                (ModelFormat::Matode, None) => {
                    matode::export(&config).map_err(|e| CliError::input(e.to_string()))?
                }
                (ModelFormat::Mjcf, None) => mjcf::export(&config).map_err(CliError::input)?,
                (ModelFormat::Osim, None) => osim::export(&config).map_err(CliError::input)?,
            };
            emit(&text, out.as_deref(), session)
        }
    }
}

/// The OpenSim motion file of the series at `csv`, a run of `config`'s arm
/// (checked by its joint count, so that its columns name the coordinates
/// of `--format osim`'s model of that arm), named after the file's stem.
fn motion_file(config: &Config, csv: &Path) -> Result<String, CliError> {
    let series = Series::read(csv)?;
    let joints = config.arm()?.len();
    if series.joints() != joints {
        return Err(CliError::input(format!(
            "--series: {} has {} joints; the configuration's arm has {joints} (give its \
             --preset, --config or --set)",
            tacit_reach::sim::param::shown(&csv),
            series.joints()
        )));
    }
    let name = csv
        .file_stem()
        .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
    Ok(motion::to_mot(&series, &name))
}
