//! `reach animate`: a time series as an animated GIF.

use std::io::IsTerminal;

use tacit_reach::report::figures::animation::{
    write_animation, AnimatedRun, AnimationSpec, MAX_FRAMES,
};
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
    let mut read = args.cfg.inputs();
    read.push(&args.csv);
    read.extend(args.compare.as_deref());
    session.check_not_input(&out, &read)?;
    let series = Series::read(&args.csv)?;
    let other = args.compare.as_deref().map(Series::read).transpose()?;
    let inputs: Vec<(&std::path::Path, &Series)> = std::iter::once((args.csv.as_path(), &series))
        .chain(args.compare.as_deref().zip(other.as_ref()))
        .collect();
    // The span every run covers: from the latest start to the earliest last
    // row (runs of other lengths are drawn over the time they share).
    let (mut start, mut end, mut run_end) = (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY);
    for &(path, s) in &inputs {
        if s.joints() != arm.len() {
            return Err(CliError::input(format!(
                "{} has {} joints; the configuration's arm has {} (give its --preset, --config or --set)",
                tacit_reach::sim::param::shown(&path),
                s.joints(),
                arm.len()
            )));
        }
        let (Some(&a), Some(&b)) = (s.t.first(), s.t.last()) else {
            return Err(CliError::input(format!(
                "{} has no rows",
                tacit_reach::sim::param::shown(&path)
            )));
        };
        start = start.max(a);
        end = end.min(b);
        // The run lasts one sample past its last row (a 60-s run's last
        // row is at 59.999 s): `--to 60` means its end, the last row.
        run_end = run_end.min(b + s.dt());
    }
    if let [(first, a), (second, b)] = inputs[..] {
        if start > end {
            return Err(CliError::input(format!(
                "{} ({} .. {} s) and {} ({} .. {} s) share no time to animate",
                tacit_reach::sim::param::shown(&first),
                float(a.t[0]),
                float(a.t[a.len() - 1]),
                tacit_reach::sim::param::shown(&second),
                float(b.t[0]),
                float(b.t[b.len() - 1])
            )));
        }
        if a.t.first() != b.t.first() || a.t.last() != b.t.last() {
            errln!(
                "note: {} and {} cover other times; drawing the span they share, {} .. {} s",
                tacit_reach::sim::param::shown(&first),
                tacit_reach::sim::param::shown(&second),
                float(start),
                float(end)
            );
        }
    }
    let within = if inputs.len() > 1 {
        "the span the runs share,"
    } else {
        "the run's"
    };
    check_span(args.from, args.to, (start, run_end), within)?;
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
    let Some(frames) = spec.frame_count() else {
        return Err(CliError::input(format!(
            "--from {} s .. --to {} s at --fps {} makes {:.0} frames; at most {MAX_FRAMES} are \
             allowed ((--to - --from) x --fps below {MAX_FRAMES}): shorten --from .. --to or \
             lower --fps",
            spec.from_s,
            spec.to_s,
            spec.fps,
            ((spec.to_s - spec.from_s) * f64::from(spec.fps)).floor() + 1.0
        )));
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        session.prepare_dir(dir)?;
    }
    session.hold_for_file(&out)?;
    let labels: Vec<String> = inputs
        .iter()
        .map(|(p, _)| tacit_reach::report::run_stem(p))
        .collect();
    let runs: Vec<AnimatedRun<'_>> = labels
        .iter()
        .zip(&inputs)
        .map(|(label, &(_, series))| AnimatedRun { label, series })
        .collect();
    let bar = frame_bar(frames);
    let n = write_animation(&runs, &arm, &spec, &out, &mut |done, _| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    outln!(
        "wrote {} ({} frames)",
        tacit_reach::sim::param::shown(&out),
        n?
    );
    Ok(())
}

/// A bar of the frames drawn, on a terminal only (nothing when stderr is a
/// file or a pipe, so that logs and tests see no control characters).
fn frame_bar(frames: usize) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(frames as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames, {elapsed} elapsed, about {eta} left",
        ) {
            bar.set_style(style);
        }
        bar
    })
}

/// Refuses `--from` or `--to` outside `start ..= run_end` (s), the span
/// `within` names, and `--from` after `--to` as given, before either is
/// clamped to the last row (`--from 3.9999 --to 3.999` of a run ending at
/// 3.999 s would clamp to one frame).
fn check_span(
    from: Option<f64>,
    to: Option<f64>,
    (start, run_end): (f64, f64),
    within: &str,
) -> Result<(), CliError> {
    for (flag, v) in [("--from", from), ("--to", to)] {
        if let Some(v) =
            v.filter(|v| !(v.is_finite() && *v >= start - 1e-9 && *v <= run_end + 1e-9))
        {
            return Err(CliError::input(format!(
                "{flag} must be within {within} {} .. {} s, got {}",
                float(start),
                float(run_end),
                float(v)
            )));
        }
    }
    if let (Some(from), Some(to)) = (from, to) {
        if from > to {
            return Err(CliError::input(format!(
                "--from ({} s) must not be after --to ({} s)",
                float(from),
                float(to)
            )));
        }
    }
    Ok(())
}
