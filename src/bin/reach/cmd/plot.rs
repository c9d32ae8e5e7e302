//! `reach plot`: figs. 3-6 of one time series, or of two in each figure.

use tacit_reach::io::FileSet;
use tacit_reach::report;
use tacit_reach::sim::series::Series;

use super::Session;
use crate::cli::PlotArgs;
use crate::error::CliError;

pub fn main(args: PlotArgs, session: &mut Session) -> Result<(), CliError> {
    let period = args.period;
    if !(period.is_finite() && period > 0.0) {
        return Err(CliError::input(format!(
            "--period must be > 0 s, got {}",
            tacit_reach::sim::param::float(period)
        )));
    }
    let dir = args
        .out
        .unwrap_or_else(|| tacit_reach::io::kinds::parent_of(&args.csv).to_path_buf());
    let stem = report::run_stem(&args.csv);
    let other_stem = args.compare.as_deref().map(report::run_stem);
    let prefix = match &other_stem {
        Some(o) => report::compared_prefix(&stem, o),
        None => format!("{stem}_"),
    };
    for f in report::figures::RUN_FIGURES {
        for ext in ["png", "svg"] {
            session.check_output(&dir.join(format!("{prefix}{}.{ext}", f.name)))?;
        }
    }
    let series = Series::read(&args.csv)?;
    let other = args.compare.as_deref().map(Series::read).transpose()?;
    if let (Some(path), Some(o)) = (&args.compare, &other) {
        // One time step for both: the torque figure's alignment window
        // is counted in samples.
        let (a, b) = (series.dt(), o.dt());
        if (a - b).abs() > 1e-9 * a.abs().max(b.abs()) {
            return Err(CliError::input(format!(
                "{} is sampled every {} s, {} every {} s: --compare needs runs of one time step",
                tacit_reach::sim::param::shown(&path),
                tacit_reach::sim::param::float(b),
                tacit_reach::sim::param::shown(&args.csv),
                tacit_reach::sim::param::float(a)
            )));
        }
    }
    session.prepare_dir(&dir)?;
    session.hold_folder(&dir)?;
    // Every figure is drawn before any replaces its namesake: a figure that
    // fails leaves the old set whole.
    let set = FileSet::create(&dir)?;
    let cmap = args.colormap.into();
    match (&other, &other_stem) {
        (Some(o), Some(os)) => {
            report::plot_compared((&series, &stem), (o, os), set.path(), period, cmap)?
        }
        _ => report::plot_series(&series, &stem, set.path(), period, cmap)?,
    };
    for f in set.commit()? {
        outln!("wrote {}", tacit_reach::sim::param::shown(&f));
    }
    Ok(())
}
