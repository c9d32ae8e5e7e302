//! `reach animate`: a time series as an animated GIF.

use tacit_reach::report::figures::animation::{write_animation, AnimatedRun, AnimationSpec};
use tacit_reach::sim::param::float;
use tacit_reach::sim::series::Series;

use super::Session;
use crate::cli::AnimateArgs;
use crate::error::CliError;

pub fn main(args: AnimateArgs, session: &mut Session) -> Result<(), CliError> {
    let config = super::load(&args.cfg, |_| {})?;
    let arm = config.arm()?;
    let out = args.out.unwrap_or_else(|| args.csv.with_extension("gif"));
    session.check_output(&out)?;
    let series = Series::read(&args.csv)?;
    let other = args.compare.as_deref().map(Series::read).transpose()?;
    for (path, s) in std::iter::once((&args.csv, &series)).chain(args.compare.iter().zip(&other)) {
        if s.joints() != arm.len() {
            return Err(CliError::input(format!(
                "{} has {} joints; the configuration's arm has {} (give its --preset, --config or --set)",
                path.display(),
                s.joints(),
                arm.len()
            )));
        }
        if s.t != series.t {
            return Err(CliError::input(format!(
                "{} is not on the time grid of {} (the runs must have the same times)",
                path.display(),
                args.csv.display()
            )));
        }
    }
    let (start, end) = match (series.t.first(), series.t.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => {
            return Err(CliError::input(format!(
                "{} has no rows",
                args.csv.display()
            )))
        }
    };
    // The run lasts one sample past its last row (a 60-s run's last row
    // is at 59.999 s): `--to 60` means its end, the last row.
    let run_end = end + series.dt();
    for (flag, v) in [("--from", args.from), ("--to", args.to)] {
        if let Some(v) =
            v.filter(|v| !(v.is_finite() && *v >= start - 1e-9 && *v <= run_end + 1e-9))
        {
            return Err(CliError::input(format!(
                "{flag} must be within the run's {} .. {} s, got {}",
                float(start),
                float(run_end),
                float(v)
            )));
        }
    }
    let spec = AnimationSpec {
        from_s: args.from.map_or((end - 4.0).max(start), |v| v.min(end)),
        to_s: args.to.map_or(end, |v| v.min(end)),
        fps: args.fps,
        trail_s: 1.0 / config.target.frequency,
    };
    if spec.from_s > spec.to_s {
        return Err(CliError::input(format!(
            "--from ({} s) must not be after --to ({} s)",
            spec.from_s, spec.to_s
        )));
    }
    let max = tacit_reach::report::figures::animation::MAX_FRAMES;
    if spec.frame_count().is_none() {
        return Err(CliError::input(format!(
            "--from {} s .. --to {} s at --fps {} makes {:.0} frames; at most {max} are              allowed ((--to - --from) x --fps below {max}): shorten --from .. --to or lower --fps",
            spec.from_s,
            spec.to_s,
            spec.fps,
            ((spec.to_s - spec.from_s) * f64::from(spec.fps)).floor() + 1.0
        )));
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        session.prepare_dir(dir)?;
    }
    let label = |p: &std::path::Path| tacit_reach::report::run_stem(p);
    let (first, second) = (label(&args.csv), args.compare.as_deref().map(label));
    let mut runs = vec![AnimatedRun {
        label: &first,
        series: &series,
    }];
    if let (Some(l), Some(s)) = (&second, &other) {
        runs.push(AnimatedRun {
            label: l,
            series: s,
        });
    }
    let n = write_animation(&runs, &arm, &spec, &out)?;
    outln!("wrote {} ({n} frames)", out.display());
    Ok(())
}
