//! `reach plot`: figs. 3-6 of one time series.

use std::path::PathBuf;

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
    let dir = args.out.unwrap_or_else(|| match args.csv.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    });
    let stem = report::run_stem(&args.csv);
    for f in report::figures::RUN_FIGURES {
        for ext in ["png", "svg"] {
            session.check_output(&dir.join(format!("{stem}_{f}.{ext}")))?;
        }
    }
    let series = Series::read(&args.csv)?;
    session.prepare_dir(&dir)?;
    // Every figure is drawn before any replaces its namesake: a figure that
    // fails leaves the old set whole.
    let set = FileSet::create(&dir)?;
    report::plot_series(&series, &stem, set.path(), period, args.colormap.into())?;
    for f in set.commit()? {
        outln!("wrote {}", f.display());
    }
    Ok(())
}
