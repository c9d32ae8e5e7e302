//! A parameter outside its allowed range: the one error type of every
//! validation in the simulation core (the arm, the task, the time grid, the
//! gains), named by the parameter's configuration key; and how every error
//! of the crate quotes what the user gave ([`quote`], [`quoted`],
//! [`clip_message`]), here because this is the lowest layer that every
//! reader of input (configuration, model files, sweeps, series) can use.

use thiserror::Error;

/// A value outside its allowed range, named by its configuration key.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value}: {allowed}")]
pub struct ParameterError {
    /// The configuration key, such as `arm.segments[1].mass`.
    pub field: String,
    /// The offending value, as written.
    pub value: String,
    /// The allowed range.
    pub allowed: String,
}

impl ParameterError {
    /// An error for `field`, whose `value` is outside `allowed`.
    pub fn new(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        ParameterError {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Checks `x` finite and in `lo ..= hi` (or `lo < x` when `open_low`).
///
/// # Errors
///
/// A [`ParameterError`] for `field` stating the range.
pub fn check_range(
    field: &str,
    x: f64,
    lo: f64,
    hi: f64,
    open_low: bool,
) -> Result<(), ParameterError> {
    let ok = x.is_finite() && (if open_low { x > lo } else { x >= lo }) && x <= hi;
    if ok {
        Ok(())
    } else {
        let low = if open_low { "<" } else { "<=" };
        // Debug formatting keeps tiny and huge values short (1e-310, not
        // three hundred zeros).
        Err(ParameterError::new(
            field,
            format!("{x:?}"),
            format!("must be finite and {lo:e} {low} value <= {hi:e}"),
        ))
    }
}

/// The most characters a name may have (a segment's): a label, which
/// every export and every message quotes whole.
pub const MAX_NAME_CHARS: usize = 64;

/// Whether `c` is a character no name may hold: a control character
/// (U+0000-U+001F, U+007F-U+009F), which XML 1.0 cannot carry or
/// normalises to a space, and a terminal would obey; or a noncharacter
/// (U+FDD0-U+FDEF and the last two of every plane, U+FFFE and U+FFFF
/// among them), which XML 1.0 refuses.
pub fn is_refused_in_name(c: char) -> bool {
    let u = u32::from(c);
    c.is_control() || (0xFDD0..=0xFDEF).contains(&u) || u & 0xFFFE == 0xFFFE
}

/// Checks a name: 1 to [`MAX_NAME_CHARS`] characters, none of them
/// refused ([`is_refused_in_name`]).
///
/// # Errors
///
/// A [`ParameterError`] naming `field`, the value quoted ([`quoted`]).
pub fn check_name(field: &str, name: &str) -> Result<(), ParameterError> {
    let chars = name.chars().take(MAX_NAME_CHARS + 1).count();
    let refused = name.chars().find(|&c| is_refused_in_name(c));
    if (1..=MAX_NAME_CHARS).contains(&chars) && refused.is_none() {
        return Ok(());
    }
    let why = match refused {
        Some(c) => format!(
            "a name without control characters or noncharacters (it holds U+{:04X})",
            u32::from(c)
        ),
        None => format!("a name of 1 to {MAX_NAME_CHARS} characters"),
    };
    Err(ParameterError::new(field, quoted(name), why))
}

/// The most characters of user text an error quotes: enough to recognise
/// a key, a value or a name, while an error about a 100 MB key stays short.
pub const QUOTE_CHARS: usize = 60;

/// User text as an error quotes it: at most [`QUOTE_CHARS`] characters,
/// control characters, quotes and backslashes escaped (`\u{1b}` for ESC, so
/// that nothing the user gave reaches the terminal raw), then `...` and the
/// total length when it was cut. Errors quote through this one function so
/// that none echoes a huge or hostile input.
pub fn quote(s: &str) -> String {
    let (head, total) = cut(s);
    match total {
        Some(n) => format!("{head}... ({n} characters)"),
        None => head,
    }
}

/// [`quote`] in double quotes, where `{:?}` would have quoted the whole
/// text: `"short"`, or `"first 60 characters"... (N characters)`.
pub fn quoted(s: &str) -> String {
    let (head, total) = cut(s);
    match total {
        Some(n) => format!("\"{head}\"... ({n} characters)"),
        None => format!("\"{head}\""),
    }
}

/// The most characters of a path a message shows: `PATH_MAX` (4096
/// bytes), so that every path the system can open is shown whole, and only
/// a path no command could have used is cut.
pub const PATH_CHARS: usize = 4096;

/// A path as every message shows it, unquoted as `Path::display` was: its
/// control characters and the bidirectional controls and marks
/// (U+202A-U+202E, U+2066-U+2069, U+200E, U+200F, U+061C) escaped as `\u{1b}`, `\n`, so that a file name cannot
/// send a terminal escape sequence, forge a line or reorder what is shown;
/// every other character as it is (a backslash, a quote, a combining
/// accent); bytes that are not UTF-8 as U+FFFD; at most [`PATH_CHARS`]
/// characters.
pub fn shown<P: AsRef<std::path::Path> + ?Sized>(path: &P) -> String {
    let lossy = path.as_ref().to_string_lossy();
    let bidi = |c: char| matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}' | '\u{061C}');
    let mut out = String::with_capacity(lossy.len());
    for (i, c) in lossy.chars().enumerate() {
        if i == PATH_CHARS {
            return format!("{out}... ({} characters)", lossy.chars().count());
        }
        if c.is_control() {
            out.extend(c.escape_debug());
        } else if bidi(c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// [`cut_at`] at [`QUOTE_CHARS`].
fn cut(s: &str) -> (String, Option<usize>) {
    cut_at(s, QUOTE_CHARS)
}

/// The escaped first `limit` characters of `s`, and its length in
/// characters when it is longer (counted only then: a short text costs
/// nothing more).
fn cut_at(s: &str, limit: usize) -> (String, Option<usize>) {
    // As `{:?}` escapes a string: a single quote stays as it is.
    let head = s
        .chars()
        .take(limit)
        .flat_map(|c| {
            let plain = (c == '\'').then_some(c);
            let escaped = (c != '\'').then(|| c.escape_debug());
            plain.into_iter().chain(escaped.into_iter().flatten())
        })
        .collect();
    let total = s.chars().nth(limit).is_some().then(|| s.chars().count());
    (head, total)
}

/// The longest line of another crate's message an error keeps (characters).
const MESSAGE_LINE_CHARS: usize = 200;

/// The most lines of another crate's message an error keeps.
const MESSAGE_LINES: usize = 20;

/// A message from another crate (the TOML or XML parser, serde) that may
/// embed the user's text (the offending line of a file, an unknown key, a
/// variant's name), made safe to print: control characters other than the
/// line breaks escaped, every word longer than [`QUOTE_CHARS`] cut as
/// [`quote`] cuts it, every line cut at 200 characters and the message at
/// 20 lines. A message that is already short and printable is returned as
/// it is, so that ordinary errors read as before.
pub fn clip_message(m: &str) -> String {
    let mut out = String::new();
    for (i, line) in m.split('\n').enumerate() {
        if i == MESSAGE_LINES {
            out += &format!("\n... ({} lines)", m.split('\n').count());
            break;
        }
        if i > 0 {
            out.push('\n');
        }
        out += &clip_line(line);
    }
    out
}

/// One line of [`clip_message`]: long words quoted, control characters
/// escaped, and cut at [`MESSAGE_LINE_CHARS`] (counted as it is built, so
/// that a line of a million spaces costs one pass).
fn clip_line(line: &str) -> String {
    let mut clipped = String::new();
    let mut chars = 0;
    for (j, word) in line.split(' ').enumerate() {
        if chars >= MESSAGE_LINE_CHARS {
            return format!("{clipped}... ({} characters)", line.chars().count());
        }
        if j > 0 {
            clipped.push(' ');
            chars += 1;
        }
        // Only control characters escaped: the message's own quotes stay.
        let escape = |c: char| {
            let escaped = c.is_control().then(|| c.escape_debug());
            let plain = (!c.is_control()).then_some(c);
            escaped.into_iter().flatten().chain(plain)
        };
        let shown: String = if word.chars().nth(QUOTE_CHARS).is_some() {
            let head: String = word.chars().take(QUOTE_CHARS).flat_map(escape).collect();
            format!("{head}... ({} characters)", word.chars().count())
        } else {
            word.chars().flat_map(escape).collect()
        };
        chars += shown.chars().count();
        clipped += &shown;
    }
    clipped
}

/// A float as an error prints it: as Rust prints it (`0.25`, `60`) from
/// 1e-5 to 1e16, where that is short, and with an exponent beyond
/// (`1e-300`, not three hundred zeros; `1.5e20`), so that errors that
/// printed ordinary values read as before.
pub fn float(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn user_text_is_quoted_short_and_escaped() {
        assert_eq!(quote("controller.k"), "controller.k");
        assert_eq!(quoted("pd"), "\"pd\"");
        assert_eq!(quote("a\u{1b}[31mb\n"), "a\\u{1b}[31mb\\n");
        let odd = "it's \"x\" \\ \u{7}";
        assert_eq!(quoted(odd), format!("{odd:?}"));
        let huge = "k".repeat(1_000_000);
        let q = quote(&huge);
        assert!(
            q.len() < 100 && q.ends_with("... (1000000 characters)"),
            "{q}"
        );
        let q = quoted(&huge);
        assert!(
            q.starts_with("\"kkk") && q.ends_with("\"... (1000000 characters)"),
            "{q}"
        );
        // Exactly the limit is not cut.
        assert_eq!(quote(&"x".repeat(QUOTE_CHARS)), "x".repeat(QUOTE_CHARS));
    }

    #[test]
    fn other_crates_messages_are_clipped() {
        let short =
            "TOML parse error at line 1, column 5\n  |\n1 | [a\n  |     ^\ninvalid table header";
        assert_eq!(clip_message(short), short);
        let long = format!(
            "unknown variant `{}`, expected `pd` or `tacit`",
            "v".repeat(10_000_000)
        );
        let c = clip_message(&long);
        assert!(
            c.len() < 300 && c.ends_with("expected `pd` or `tacit`"),
            "{c}"
        );
        // A caret line of spaces, and a long line of short words.
        for line in [" ".repeat(1_000_000) + "^", "ab ".repeat(1_000_000)] {
            let c = clip_message(&line);
            assert!(c.len() < 300 && c.contains("characters)"), "{c}");
        }
        assert_eq!(clip_message("a\u{1b}b"), "a\\u{1b}b");
        assert!(clip_message(&"x\n".repeat(1000)).len() < 200);
    }

    #[test]
    fn floats_print_short() {
        assert_eq!(float(1e-300), "1e-300");
        assert_eq!(float(-1.5e300), "-1.5e300");
        assert_eq!(float(0.25), "0.25");
        assert_eq!(float(60.0), "60");
        assert_eq!(float(f64::NAN), "NaN");
        assert!(float(f64::MIN_POSITIVE).len() < 30);
    }

    #[test]
    fn ranges_are_checked_with_their_bounds() {
        assert!(check_range("a", 1.0, 0.0, 2.0, true).is_ok());
        assert!(check_range("a", 0.0, 0.0, 2.0, false).is_ok());
        let e = check_range("a.b", 0.0, 0.0, 2.0, true).unwrap_err();
        assert_eq!(e.field, "a.b");
        assert_eq!(
            e.to_string(),
            "a.b = 0.0: must be finite and 0e0 < value <= 2e0"
        );
        assert!(check_range("a", f64::NAN, 0.0, 2.0, false).is_err());
        assert!(check_range("a", 2.5, 0.0, 2.0, false).is_err());
    }
}
