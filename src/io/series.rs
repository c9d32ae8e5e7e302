//! A run's time series as a CSV file, one row per sample: streamed to the
//! file while a run goes ([`SeriesWriter`], an [`Observer`] of the driver),
//! and read back into a [`Series`] (the in-memory type of
//! [`crate::sim::series`]). The header is [`CSV_HEADER`] for the paper's 3
//! joints, [`csv_header`] for `n`; numbers are printed in the shortest form
//! that reads back to the same double. Every malformed input is an error
//! naming the line and column.
//!
//! ```
//! use tacit_reach::io::series::csv_header;
//! use tacit_reach::Series;
//!
//! let text = format!("{}\n0,0.37,-0.31,0.3,-0.3,0,1.5708,0,0,0,0,0.1,0.2,0.3\n", csv_header(3));
//! let s = Series::parse(text.as_bytes(), "run.csv")?;
//! assert_eq!((s.len(), s.joints()), (1, 3));
//! assert_eq!(s.tau[2], vec![0.3]);
//! # Ok::<(), tacit_reach::io::series::SeriesError>(())
//! ```

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

use super::atomic::{AtomicFile, OutputError, PendingFile};
use crate::sim::driver::{Observer, ObserverError, Sample};
use crate::sim::model::MAX_SEGMENTS;
use crate::sim::param::quote;
use crate::sim::series::Series;

/// The time-series CSV header for the paper's 3 joints (a contract: see docs/cli.md).
pub const CSV_HEADER: &str =
    "t,x,y,target_x,target_y,theta1,theta2,theta3,omega1,omega2,omega3,tau1,tau2,tau3";

/// The column names of the time series for an arm of `n` joints (for the
/// paper's 3 joints this is exactly [`CSV_HEADER`]).
pub fn csv_header(n: usize) -> String {
    let mut cols = vec!["t", "x", "y", "target_x", "target_y"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for name in ["theta", "omega", "tau"] {
        cols.extend((1..=n).map(|i| format!("{name}{i}")));
    }
    cols.join(",")
}

/// A problem with a time-series file.
#[derive(Debug, thiserror::Error)]
pub enum SeriesError {
    /// The file could not be read.
    #[error("cannot read {source_name}: {error}")]
    Io {
        /// The file (or stream) name.
        source_name: String,
        /// The underlying error.
        error: std::io::Error,
    },
    /// No header line at all.
    #[error("{source_name}: empty file, expected the header `{expected}`")]
    Empty {
        /// The file name.
        source_name: String,
        /// The header expected for the paper's arm.
        expected: String,
    },
    /// The header is not one of the time-series headers.
    #[error("{source_name}: line 1: bad header `{found}`, expected `{expected}`")]
    BadHeader {
        /// The file name.
        source_name: String,
        /// The header found.
        found: String,
        /// The closest valid header.
        expected: String,
    },
    /// A row has the wrong number of fields.
    #[error("{source_name}: line {line}: {found} fields, expected {expected}")]
    FieldCount {
        /// The file name.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// Fields found.
        found: usize,
        /// Fields expected (the header's).
        expected: usize,
    },
    /// A field is not a finite number.
    #[error(
        "{source_name}: line {line}, column {column} (`{name}`): `{value}` is not a finite number"
    )]
    BadNumber {
        /// The file name.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
        /// The column's name.
        name: String,
        /// The text found.
        value: String,
    },
    /// Time does not increase from one row to the next.
    #[error("{source_name}: line {line}, column 1 (`t`): time {t:?} s does not increase (previous row {prev:?} s)")]
    TimeNotIncreasing {
        /// The file name.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// This row's time (s).
        t: f64,
        /// The previous row's time (s).
        prev: f64,
    },
    /// A header but no data row.
    #[error("{source_name}: no data rows after the header")]
    NoRows {
        /// The file name.
        source_name: String,
    },
    /// A line longer than [`MAX_LINE_BYTES`].
    #[error("{source_name}: line {line} is longer than {max} bytes: not a time series")]
    LineTooLong {
        /// The file name.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// The limit (bytes).
        max: usize,
    },
    /// A line that is not UTF-8 text.
    #[error("{source_name}: line {line} is not text: not a time series")]
    NotText {
        /// The file name.
        source_name: String,
        /// 1-based line number.
        line: usize,
    },
}

/// Reading a [`Series`] back from its CSV (the type itself is
/// [`crate::sim::series`]'s: in memory, it needs no file).
impl Series {
    /// Reads a time-series CSV file.
    ///
    /// # Errors
    ///
    /// A [`SeriesError`] naming the file, and the line and column of what
    /// is malformed.
    pub fn read(path: &Path) -> Result<Series, SeriesError> {
        // As every message shows a path: escaped, bounded.
        let name = crate::sim::param::shown(path);
        let file = crate::config::open_input(path).map_err(|error| SeriesError::Io {
            source_name: name.clone(),
            error,
        })?;
        Series::parse_shown(file, &name)
    }

    /// Parses a time series from `reader`; `source_name` names it in errors.
    ///
    /// # Errors
    ///
    /// As [`Series::read`].
    pub fn parse(reader: impl Read, source_name: &str) -> Result<Series, SeriesError> {
        Series::parse_shown(reader, &excerpt(source_name))
    }

    /// [`Series::parse`], `shown` naming the source in errors as it is
    /// (already escaped and bounded).
    fn parse_shown(reader: impl Read, shown: &str) -> Result<Series, SeriesError> {
        // Parsed by hand, not with the csv crate (a dependency, for writing
        // the tables): csv 1.4's Reader (no quoting, `\n` as terminator,
        // flexible, behind a Read adapter for the line bound), giving the
        // same results and errors on 300,000 mutated files, read the paper's
        // 60-s run (15 MB, benches/series_parse.rs) in 49.6 ms against this
        // parser's 41.9 ms (criterion, release, 2 cores shared with other
        // work; 5-29 % slower over four runs) and in 551 million
        // instructions against 481 million (cachegrind): its tokenizer alone
        // took 191 million where the splits here take 97. Nor does it keep
        // this reader's guarantees by itself: it strips a leading UTF-8 byte
        // order mark (which the header check refuses), skips blank lines so
        // that a record's position names the first of them rather than its
        // own line, and grows a record without bound; each needed a
        // workaround.
        let src = || shown.to_string();
        let mut reader = BufReader::with_capacity(1 << 16, reader);
        let mut line_no = 0;
        let mut next_line = || -> Result<Option<String>, SeriesError> {
            line_no += 1;
            read_line_bounded(&mut reader, MAX_LINE_BYTES).map_err(|e| match e {
                LineError::Io(error) => SeriesError::Io {
                    source_name: src(),
                    error,
                },
                LineError::TooLong => SeriesError::LineTooLong {
                    source_name: src(),
                    line: line_no,
                    max: MAX_LINE_BYTES,
                },
                LineError::NotUtf8 => SeriesError::NotText {
                    source_name: src(),
                    line: line_no,
                },
            })
        };
        let header = match next_line()? {
            None => {
                return Err(SeriesError::Empty {
                    source_name: src(),
                    expected: csv_header(3),
                })
            }
            Some(h) => h,
        };
        let header = header.trim_end_matches('\r');
        let names: Vec<&str> = header.split(',').collect();
        let n = names.len().saturating_sub(5) / 3;
        // The paper's 3-joint header unless the column count fits another
        // arm (at most MAX_SEGMENTS joints: the header of a million commas
        // is not answered with one of a million columns).
        let expected = csv_header(if n == 0 { 3 } else { n.min(MAX_SEGMENTS) });
        if n == 0 || header != expected {
            return Err(SeriesError::BadHeader {
                source_name: src(),
                found: excerpt(header),
                expected,
            });
        }
        let cols = names.len();
        let mut data: Vec<Vec<f64>> = vec![Vec::new(); cols];
        let mut k = 0;
        while let Some(line) = next_line()? {
            k += 1;
            let line_no = k + 1;
            let line = line.trim_end_matches('\r');
            if line.is_empty() {
                continue;
            }
            let mut found = 0;
            for (c, field) in line.split(',').enumerate() {
                found += 1;
                if c >= cols {
                    continue;
                }
                let v = field
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| SeriesError::BadNumber {
                        source_name: src(),
                        line: line_no,
                        column: c + 1,
                        name: names[c].to_string(),
                        value: excerpt(field),
                    })?;
                data[c].push(v);
            }
            if found != cols {
                return Err(SeriesError::FieldCount {
                    source_name: src(),
                    line: line_no,
                    found,
                    expected: cols,
                });
            }
            let t = &data[0];
            if t.len() >= 2 && t[t.len() - 1] <= t[t.len() - 2] {
                return Err(SeriesError::TimeNotIncreasing {
                    source_name: src(),
                    line: line_no,
                    t: t[t.len() - 1],
                    prev: t[t.len() - 2],
                });
            }
        }
        if data[0].is_empty() {
            return Err(SeriesError::NoRows { source_name: src() });
        }
        Ok(Series::from_columns(data, n))
    }
}

/// The longest line a time-series reader accepts (bytes): a row of the
/// paper's arm is about 300; this bounds the memory a file without line
/// breaks (`/dev/zero`) can take.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Why a line could not be read.
enum LineError {
    Io(std::io::Error),
    TooLong,
    NotUtf8,
}

/// The next line of `r` without its `\n` (`None` at the end), at most `max`
/// bytes long.
fn read_line_bounded(
    r: &mut impl std::io::BufRead,
    max: usize,
) -> Result<Option<String>, LineError> {
    let mut bytes = Vec::new();
    let n = r
        .by_ref()
        .take(max as u64 + 1)
        .read_until(b'\n', &mut bytes)
        .map_err(LineError::Io)?;
    if n == 0 {
        return Ok(None);
    }
    if bytes.last() == Some(&b'\n') {
        bytes.pop();
    } else if bytes.len() > max {
        return Err(LineError::TooLong);
    }
    String::from_utf8(bytes)
        .map(Some)
        .map_err(|_| LineError::NotUtf8)
}

/// At most 60 characters of `s`, escaped (control characters and quotes
/// shown as escapes), with the length when cut: how an error quotes input
/// (the crate's one quoting, [`crate::sim::param::quote`]).
pub fn excerpt(s: &str) -> String {
    quote(s)
}

/// Streams samples to a CSV file, one row per control step; the file appears
/// under its name only when [`SeriesWriter::finish`] completes it.
pub struct SeriesWriter {
    file: AtomicFile,
    line: String,
}

impl SeriesWriter {
    /// Starts a time series of `joints` joints at `path` (written atomically
    /// on [`SeriesWriter::finish`]).
    ///
    /// # Errors
    ///
    /// As [`AtomicFile::create`], or writing the header.
    pub fn create(path: &Path, joints: usize) -> Result<SeriesWriter, OutputError> {
        let mut file = AtomicFile::create(path)?;
        file.write_all(format!("{}\n", csv_header(joints)).as_bytes())?;
        Ok(SeriesWriter {
            file,
            line: String::with_capacity(256),
        })
    }

    /// Completes the file.
    ///
    /// # Errors
    ///
    /// As [`AtomicFile::commit`].
    pub fn finish(self) -> Result<(), OutputError> {
        self.file.commit()
    }

    /// Completes the file under its temporary name, to be renamed into place
    /// later ([`PendingFile::commit`]).
    ///
    /// # Errors
    ///
    /// As [`AtomicFile::finish_pending`].
    pub fn finish_pending(self) -> Result<PendingFile, OutputError> {
        self.file.finish_pending()
    }
}

/// Writes `series` to `path` as CSV, atomically (the file appears only when
/// complete): the same bytes as a [`SeriesWriter`] given the run's samples
/// as it went.
///
/// # Errors
///
/// An [`OutputError`] naming the file (which then does not appear).
pub fn write_series(path: &Path, series: &Series) -> Result<(), OutputError> {
    let mut w = SeriesWriter::create(path, series.joints())?;
    series
        .replay(0..series.len(), &mut w)
        .map_err(|e| OutputError::Write {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })?;
    w.finish()
}

impl Observer for SeriesWriter {
    fn observe(&mut self, s: &Sample<'_>) -> Result<(), ObserverError> {
        use std::fmt::Write as _;
        self.line.clear();
        // `{}` prints the shortest representation that round-trips exactly,
        // so the CSV holds the simulated values bit for bit.
        let _ = write!(
            self.line,
            "{},{},{},{},{}",
            s.t, s.fingertip[0], s.fingertip[1], s.target[0], s.target[1]
        );
        for v in s.theta.iter().chain(s.omega).chain(s.tau) {
            let _ = write!(self.line, ",{v}");
        }
        self.line.push('\n');
        self.file.writer().write_all(self.line.as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Series, SeriesError> {
        Series::parse(s.as_bytes(), "test.csv")
    }

    #[test]
    fn reads_columns() {
        let text = format!(
            "{CSV_HEADER}\n0,1,2,3,4,5,6,7,8,9,10,11,12,13\n0.001,1.5,2,3,4,5,6,7,8,9,10,11,12,-1e-3\n"
        );
        let s = parse(&text).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s.joints(), 3);
        assert_eq!(s.x, vec![1.0, 1.5]);
        assert_eq!(s.theta[2], vec![7.0, 7.0]);
        assert_eq!(s.omega[0], vec![8.0, 8.0]);
        assert_eq!(s.tau[2], vec![13.0, -0.001]);
        approx::assert_abs_diff_eq!(s.dt(), 0.001, epsilon = 1e-15);
    }

    #[test]
    fn other_joint_counts_and_crlf() {
        let text = format!("{}\r\n0,1,2,3,4,5,6,7\r\n", csv_header(1));
        let s = parse(&text).unwrap();
        assert_eq!(s.joints(), 1);
        assert_eq!(s.tau[0], vec![7.0]);
    }

    #[test]
    fn errors_name_line_and_column() {
        let e = parse("t,x\n").unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("bad header"), "{e}");
        let e = parse("").unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = parse(&format!("{CSV_HEADER}\n")).unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
        let bad = format!(
            "{CSV_HEADER}\n0,1,2,3,4,5,6,7,8,9,10,11,12,13\n1,1,2,3,4,5,x,7,8,9,10,11,12,13\n"
        );
        let e = parse(&bad).unwrap_err().to_string();
        assert!(
            e.contains("line 3") && e.contains("column 7") && e.contains("theta2"),
            "{e}"
        );
        let nan = format!("{CSV_HEADER}\n0,NaN,2,3,4,5,6,7,8,9,10,11,12,13\n");
        let e = parse(&nan).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("column 2"), "{e}");
        let short = format!("{CSV_HEADER}\n0,1,2\n");
        let e = parse(&short).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("3 fields"), "{e}");
        let back = format!(
            "{CSV_HEADER}\n1,1,2,3,4,5,6,7,8,9,10,11,12,13\n1,1,2,3,4,5,6,7,8,9,10,11,12,13\n"
        );
        let e = parse(&back).unwrap_err().to_string();
        assert!(
            e.contains("line 3") && e.contains("does not increase"),
            "{e}"
        );
        let missing = Series::read(Path::new("/nonexistent/run.csv"))
            .unwrap_err()
            .to_string();
        assert!(missing.contains("/nonexistent/run.csv"), "{missing}");
    }
}
