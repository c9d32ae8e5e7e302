//! Memory bounded before anything runs: what a command will hold at its
//! peak, estimated from its configuration, against a limit.
//!
//! Why: a valid configuration can ask for more memory than the machine has
//! (`reach xval --duration 1e6` holds two series of 1e9 samples, 224 GB), and
//! finding out by an abort an hour in, or by the kernel killing the process,
//! is worse than a refusal at once. Each study estimates its own peak next to
//! the code that allocates it (`evaluation::peak_bytes`, `assess::peak_bytes`,
//! `xval::peak_bytes`, `extended::peak_bytes`, and above this layer
//! `batch::calibrate::peak_bytes` and `replication::peak_bytes`) from the
//! primitives here; the command refuses, naming its flag, the memory needed
//! and the limit, when the estimate exceeds [`MemoryLimit`].
//!
//! The estimates count what is held (the time series, torque decompositions,
//! per-cycle metrics, a search's points) plus [`BASE_BYTES`] for the process
//! itself; they are upper bounds of the resident memory, not of the address
//! space (a vector grown by doubling reserves more than it touches).

use std::fmt;

use crate::config::Config;
use crate::sim::metrics::CycleMetrics;

/// The environment variable that sets the limit: a size such as `8G`,
/// `512MiB` or `2000000000` (bytes), or `unlimited`.
pub const LIMIT_VAR: &str = "REACH_MEMORY_LIMIT";

/// The process before any series: the binary, libode, the font, thread
/// stacks and the allocator's arenas (bytes). Measured: `reach xval
/// --duration 2` peaks at 10 MB resident (release build); 64 MiB leaves
/// room for the worker threads' arenas and the figures' font and canvases.
pub const BASE_BYTES: u64 = 64 << 20;

/// The limit used where the machine's memory cannot be read (bytes): 4 GiB.
pub const FALLBACK_LIMIT: u64 = 4 << 30;

/// Bytes of one row of a recorded series of `joints` joints: t, x, y, the
/// target's x and y, and per joint its angle, rate and torque, 8 bytes each.
pub fn series_row_bytes(joints: usize) -> u64 {
    (5 + 3 * joints as u64) * 8
}

/// Bytes of one row of a torque decomposition (`analysis::torques`): t and
/// per joint NET, GRAV, INT and MUS, 8 bytes each.
pub fn decomposition_row_bytes(joints: usize) -> u64 {
    (1 + 4 * joints as u64) * 8
}

/// Samples a run of `config` records: control steps, or physics steps with
/// `sim.sampling = "physics"`.
pub fn samples(config: &Config) -> u64 {
    config.timing().samples() as u64
}

/// Complete task cycles of a run of `config` (at least 1, for the estimate).
pub fn cycles(config: &Config) -> u64 {
    let window = config.window_steps().max(1) as u64;
    samples(config) / window + 1
}

/// A run's own memory without its series: its per-cycle metrics as the
/// run returns them, and once more as the studies measure them (replayed
/// metrics, claim measures, feedback share), 4 copies counted (bytes).
pub fn run_bytes(config: &Config) -> u64 {
    cycles(config).saturating_mul(4 * std::mem::size_of::<CycleMetrics>() as u64)
}

/// A run of `config` recorded in memory ([`crate::study::recorded`]): its
/// series and its metrics (bytes).
pub fn recorded_bytes(config: &Config) -> u64 {
    series_bytes(config).saturating_add(run_bytes(config))
}

/// The series of a run of `config` held in memory (bytes).
pub fn series_bytes(config: &Config) -> u64 {
    samples(config).saturating_mul(series_row_bytes(config.arm.segments.len()))
}

/// The torque decomposition of a run of `config` (bytes).
pub fn decomposition_bytes(config: &Config) -> u64 {
    samples(config).saturating_mul(decomposition_row_bytes(config.arm.segments.len()))
}

/// What one series of a run of `config` is, for a message: `60000 samples
/// of 112 bytes a time series`.
pub fn per_series(config: &Config) -> String {
    format!(
        "{} samples of {} bytes a time series",
        samples(config),
        series_row_bytes(config.arm.segments.len())
    )
}

/// `config` with `sim.duration` set to `duration_s`: the configuration
/// whose estimate a refusal bisects over (not validated; only its time
/// grid is read).
pub fn with_duration(config: &Config, duration_s: f64) -> Config {
    let mut c = config.clone();
    c.sim.duration = duration_s;
    c
}

/// The sum of the `n` largest of `values`: the most that `n` workers hold
/// at once when each holds one of them.
pub fn largest_sum(mut values: Vec<u64>, n: usize) -> u64 {
    values.sort_unstable_by(|a, b| b.cmp(a));
    values
        .into_iter()
        .take(n.max(1))
        .fold(0, u64::saturating_add)
}

/// Where a [`MemoryLimit`] comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// [`LIMIT_VAR`], as given.
    Variable(String),
    /// Half of the machine's memory (MemTotal of /proc/meminfo, or the
    /// control group's memory.max when lower), in bytes.
    Machine(u64),
    /// [`FALLBACK_LIMIT`]: the machine's memory could not be read.
    Fallback,
}

/// The most memory a command may plan to hold (bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemoryLimit {
    /// The limit (bytes); `u64::MAX` for `unlimited`.
    pub bytes: u64,
    /// Where it comes from.
    pub origin: Origin,
}

impl MemoryLimit {
    /// The limit of this process: [`LIMIT_VAR`] when set, else half of the
    /// machine's memory ([`MemoryLimit::of_machine`]).
    ///
    /// # Errors
    ///
    /// A message naming [`LIMIT_VAR`] when its value is not a size.
    pub fn from_env() -> Result<MemoryLimit, String> {
        match std::env::var(LIMIT_VAR) {
            Ok(text) => Ok(MemoryLimit {
                bytes: parse_size(&text)?,
                origin: Origin::Variable(text),
            }),
            Err(_) => Ok(MemoryLimit::of_machine()),
        }
    }

    /// Half of the machine's memory: MemTotal of /proc/meminfo, or the
    /// control group's memory.max when that is lower (a container's);
    /// [`FALLBACK_LIMIT`] where neither can be read. Half, so that the
    /// estimate's errors and the rest of the machine have room; MemTotal
    /// rather than MemAvailable, so that the same command is accepted or
    /// refused the same way from one moment to the next.
    pub fn of_machine() -> MemoryLimit {
        let total = std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|t| meminfo_total(&t));
        let cgroup = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
            .ok()
            .and_then(|t| t.trim().parse::<u64>().ok());
        match total.into_iter().chain(cgroup).min() {
            Some(total) => MemoryLimit {
                bytes: total / 2,
                origin: Origin::Machine(total),
            },
            None => MemoryLimit {
                bytes: FALLBACK_LIMIT,
                origin: Origin::Fallback,
            },
        }
    }

    /// Checks that `need` fits.
    ///
    /// # Errors
    ///
    /// The [`MemoryError`] of `need`, with its `flag`, when it does not.
    pub fn check(&self, need: Need) -> Result<(), MemoryError> {
        if need.bytes <= self.bytes {
            return Ok(());
        }
        Err(MemoryError {
            need,
            limit: self.clone(),
        })
    }
}

impl fmt::Display for MemoryLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.origin {
            Origin::Variable(text) => write!(f, "{} ({LIMIT_VAR}={text})", Bytes(self.bytes)),
            Origin::Machine(total) => write!(
                f,
                "{} (half of this machine's {}; set {LIMIT_VAR}, such as {LIMIT_VAR}=64G, to \
                 change it)",
                Bytes(self.bytes),
                Bytes(*total)
            ),
            Origin::Fallback => write!(
                f,
                "{} (the machine's memory could not be read; set {LIMIT_VAR}, such as \
                 {LIMIT_VAR}=64G, to change it)",
                Bytes(self.bytes)
            ),
        }
    }
}

/// MemTotal of /proc/meminfo's text (bytes).
fn meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// Parses a size: bytes, or a number with a unit k, M, G, T (powers of
/// 1000) or Ki, Mi, Gi, Ti (powers of 1024), a `B` after it optional, such
/// as `8G`, `1.5GB`, `512MiB`; `unlimited` is no limit.
///
/// # Errors
///
/// A message naming [`LIMIT_VAR`] and the forms it takes.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    if t.eq_ignore_ascii_case("unlimited") {
        return Ok(u64::MAX);
    }
    let bad = || {
        format!(
            "{LIMIT_VAR}={} is not a size: give bytes or a number with k, M, G or T \
             (powers of 1000) or Ki, Mi, Gi or Ti (of 1024), such as 8G or 512MiB, from 1 MB, \
             or `unlimited`",
            crate::sim::param::quoted(text)
        )
    };
    let t = t.strip_suffix(['B', 'b']).unwrap_or(t);
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale: f64 = match unit.to_ascii_lowercase().as_str() {
        "" => 1.0,
        "k" => 1e3,
        "m" => 1e6,
        "g" => 1e9,
        "t" => 1e12,
        "ki" => 1024.0,
        "mi" => 1024.0 * 1024.0,
        "gi" => 1024.0 * 1024.0 * 1024.0,
        "ti" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        _ => return Err(bad()),
    };
    let v: f64 = number.trim().parse().map_err(|_| bad())?;
    let bytes = v * scale;
    if !(bytes.is_finite() && bytes >= 1e6) {
        return Err(bad());
    }
    Ok(if bytes >= u64::MAX as f64 {
        u64::MAX
    } else {
        bytes as u64
    })
}

/// A size for people: `224.0 GB`, `698.4 MB` (powers of 1000).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = self.0 as f64;
        if self.0 == u64::MAX {
            write!(f, "unlimited")
        } else if b >= 1e12 {
            write!(f, "{:.1} TB", b / 1e12)
        } else if b >= 1e9 {
            write!(f, "{:.1} GB", b / 1e9)
        } else {
            write!(f, "{:.1} MB", b / 1e6)
        }
    }
}

/// What a command would hold at its peak, and the flag that sets it.
#[derive(Debug, Clone, PartialEq)]
pub struct Need {
    /// The flag or key that makes it large, as the user gave it, such as
    /// `--duration 1000000` or `sim.duration = 3000`.
    pub flag: String,
    /// What is held, such as `2 time series of 1000000000 samples`.
    pub what: String,
    /// The estimate (bytes), [`BASE_BYTES`] included.
    pub bytes: u64,
    /// The largest value of the flag that fits the limit, where the flag is
    /// a number (such as `about 53000 s`).
    pub largest: Option<String>,
}

/// A command refused before it runs: its estimate exceeds the limit.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryError {
    /// What it would hold.
    pub need: Need,
    /// The limit.
    pub limit: MemoryLimit,
}

impl fmt::Display for MemoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = &self.need;
        write!(
            f,
            "{}: the run would hold about {} in memory ({}), more than the limit of {}",
            n.flag,
            Bytes(n.bytes),
            n.what,
            self.limit
        )?;
        if let Some(l) = &n.largest {
            write!(f, "; under this limit the value can be at most {l}")?;
        }
        Ok(())
    }
}

impl std::error::Error for MemoryError {}

/// The largest `x` in `[0, hi]` whose `estimate(x)` fits `limit` (bytes),
/// `estimate` growing with `x`; `None` when not even a tiny `x` fits.
pub fn largest_fitting(hi: f64, limit: u64, estimate: impl Fn(f64) -> u64) -> Option<f64> {
    let (mut lo, mut up) = (0.0, hi);
    if estimate(hi * 1e-9) > limit {
        return None;
    }
    for _ in 0..64 {
        let mid = 0.5 * (lo + up);
        if estimate(mid) <= limit {
            lo = mid;
        } else {
            up = mid;
        }
    }
    Some(lo)
}

/// Why [`check_need`] refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// [`LIMIT_VAR`] is not a size.
    #[error("{0}")]
    Limit(String),
    /// The estimate exceeds the limit.
    #[error(transparent)]
    Exceeded(#[from] MemoryError),
}

/// Checks, before anything is allocated, that what `value` (of `flag`, in
/// `unit`) makes a command hold, `estimate(value)` bytes plus
/// [`BASE_BYTES`], fits this process's [`MemoryLimit`]; the refusal names
/// the flag, what is held (`what`) and the largest value that fits. The
/// one check of `reach`'s commands and the Python module.
///
/// # Errors
///
/// A [`Refusal`].
pub fn check_need(
    flag: &str,
    value: f64,
    unit: &str,
    what: String,
    estimate: impl Fn(f64) -> u64,
) -> Result<(), Refusal> {
    let limit = MemoryLimit::from_env().map_err(Refusal::Limit)?;
    let total = |v: f64| estimate(v).saturating_add(BASE_BYTES);
    let bytes = total(value);
    if bytes <= limit.bytes {
        return Ok(());
    }
    let largest = largest_fitting(value, limit.bytes, total)
        .map(|v| format!("about {} {unit}", round_down(v)));
    let shown = if flag.starts_with("--") {
        format!("{flag} {value}")
    } else {
        format!("{flag} = {value}")
    };
    Ok(limit.check(Need {
        flag: shown,
        what,
        bytes,
        largest,
    })?)
}

/// Rounds `x` down to 2 significant digits, for a message.
pub fn round_down(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 0.0;
    }
    let p = 10f64.powi(x.log10().floor() as i32 - 1);
    (x / p).floor() * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_both_units() {
        assert_eq!(parse_size("8G").unwrap(), 8_000_000_000);
        assert_eq!(parse_size("8GB").unwrap(), 8_000_000_000);
        assert_eq!(parse_size("1.5g").unwrap(), 1_500_000_000);
        assert_eq!(parse_size("512MiB").unwrap(), 512 << 20);
        assert_eq!(parse_size("2Gi").unwrap(), 2 << 30);
        assert_eq!(parse_size("2000000").unwrap(), 2_000_000);
        assert_eq!(parse_size("unlimited").unwrap(), u64::MAX);
        for bad in ["", "G", "-1G", "8X", "nanG", "100", "1e400"] {
            let e = parse_size(bad).unwrap_err();
            assert!(e.contains(LIMIT_VAR) && e.contains("512MiB"), "{bad}: {e}");
        }
    }

    #[test]
    fn meminfo_gives_bytes() {
        let t = "MemTotal:       24576000 kB\nMemFree:         1000 kB\n";
        assert_eq!(meminfo_total(t), Some(24_576_000 * 1024));
        assert_eq!(meminfo_total("MemFree: 1 kB\n"), None);
    }

    #[test]
    fn the_paper_run_holds_112_bytes_a_sample() {
        let c = Config::paper();
        assert_eq!(series_row_bytes(3), 112);
        assert_eq!(samples(&c), 60_000);
        assert_eq!(series_bytes(&c), 60_000 * 112);
        assert_eq!(decomposition_bytes(&c), 60_000 * 104);
        assert_eq!(cycles(&c), 31);
    }

    #[test]
    fn a_refusal_names_flag_need_and_limit() {
        let limit = MemoryLimit {
            bytes: 4_000_000_000,
            origin: Origin::Variable("4G".into()),
        };
        let need = |bytes| Need {
            flag: "--duration 1000000".into(),
            what: "2 time series".into(),
            bytes,
            largest: Some("about 17000 s".into()),
        };
        assert!(limit.check(need(4_000_000_000)).is_ok());
        let e = limit.check(need(224_000_000_000)).unwrap_err().to_string();
        for part in [
            "--duration 1000000",
            "224.0 GB",
            "4.0 GB",
            "REACH_MEMORY_LIMIT=4G",
        ] {
            assert!(e.contains(part), "{part} in {e}");
        }
        assert!(e.contains("at most about 17000 s"), "{e}");
    }

    #[test]
    fn the_largest_fitting_value_is_found() {
        let x = largest_fitting(1e6, 1000, |x| (10.0 * x) as u64 + 100).unwrap();
        // 10 x truncated: up to 90.1 fits.
        assert!((90.0..90.1).contains(&x), "{x}");
        assert_eq!(largest_fitting(1e6, 10, |_| 100), None);
        assert_eq!(round_down(17_777.0), 17_000.0);
        assert_eq!(round_down(0.123), 0.12);
        assert_eq!(largest_sum(vec![1, 5, 3], 2), 8);
        assert_eq!(largest_sum(vec![1, 5, 3], 9), 9);
    }
}
