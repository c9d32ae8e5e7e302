//! Changing a configuration's TOML tree: a file merged over a preset, and
//! `--set dotted.key=value` overrides of single keys (`controller.a[0]=0.2`).
//! Keys must exist and values keep their type, so that a typo is an error
//! naming the key rather than a silently ignored setting.

use std::path::Path;

use super::ConfigError;
use crate::sim::param::{clip_message, quote, quoted};

/// Parses configuration text (`origin` names its file in errors).
///
/// # Errors
///
/// [`ConfigError::Malformed`] with the parser's line and column (its
/// message, which quotes the offending line, through [`clip_message`]: a
/// 100 MB line is not echoed).
pub fn parse_toml(text: &str, origin: Option<&Path>) -> Result<toml::Value, ConfigError> {
    toml::from_str(text).map_err(|e: toml::de::Error| ConfigError::Malformed {
        origin: origin.map(Path::to_path_buf),
        message: clip_message(&e.to_string()),
    })
}

/// Replaces, key by key, the parts of `base` that `user` gives (tables merge,
/// everything else, arrays included, is replaced whole).
pub fn merge(base: &mut toml::Value, user: toml::Value) {
    match (base, user) {
        (toml::Value::Table(b), toml::Value::Table(u)) => {
            for (k, v) in u {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Applies one `dotted.key=value` override; the value is TOML (`0.5`,
/// `[1, 2, 3]`, `"quick"`), or a bare word taken as a string.
///
/// # Errors
///
/// [`ConfigError::Override`] for text that is not `KEY=VALUE` with a value
/// of the key's type, naming the key; for a value on more than one line
/// (TOML would read a second line as another key, which would be dropped);
/// and for a nonzero number that underflows to 0 or overflows to infinity
/// as a double (`1e-400`), which would be set silently as 0 or refused as
/// "not finite" without saying why.
pub fn apply_override(tree: &mut toml::Value, text: &str) -> Result<(), ConfigError> {
    let bad = |m: String| ConfigError::Override(m);
    let Some((key, value)) = text.split_once('=') else {
        return Err(bad(format!(
            "{}: expected KEY=VALUE, such as controller.k=150",
            quoted(text)
        )));
    };
    let key = key.trim();
    if key.is_empty() {
        return Err(bad(format!("{}: the key is empty", quoted(text))));
    }
    if text.contains(['\n', '\r']) {
        return Err(bad(format!(
            "{}: the value holds a line break; give it on one line",
            quote(key)
        )));
    }
    let value = value.trim();
    if let Some(literal) = unrepresentable_number(value) {
        return Err(bad(format!(
            "{}: the number {} is not zero but {} as a double (nonzero magnitudes 4.9e-324 \
             ..= 1.8e308)",
            quote(key),
            quote(literal),
            if literal_is_huge(literal) {
                "overflows to infinity"
            } else {
                "underflows to 0"
            }
        )));
    }
    let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").expect("the key v was just parsed"),
        Err(_)
            if value
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
        {
            toml::Value::String(value.to_string())
        }
        Err(e) => {
            return Err(bad(format!(
                "{}: cannot parse value {}: {}",
                quote(key),
                quoted(value),
                clip_message(e.message())
            )))
        }
    };
    // A per-joint key takes one number for every joint, as a sweep axis
    // does; any other array (gravity, Table I's times, the target's centre)
    // must be given whole.
    let parsed = if PER_JOINT_KEYS.contains(&key) && !parsed.is_array() {
        let slot = key_slot(tree, key).map_err(|e| bad(e.to_string()))?;
        if slot.as_array().is_some_and(|a| a.is_empty()) {
            return Err(bad(format!(
                "{key}: holds no elements for a single value to set; give an array, one \
                 value per joint"
            )));
        }
        adapt(&parsed, slot)
    } else {
        parsed
    };
    set_key(tree, key, parsed).map_err(|e| bad(e.to_string()))
}

/// The keys that hold one number per joint, which `--set` also takes as
/// one number for every joint.
pub const PER_JOINT_KEYS: [&str; 5] = [
    "controller.a",
    "controller.b",
    "controller.c",
    "controller.neutral_deg",
    "arm.initial_angles_deg",
];

/// The slot of a `dotted.key` (with `name[i]` for array elements) in `tree`.
///
/// # Errors
///
/// [`ConfigError::Key`] naming the key and what is wrong with it: a
/// malformed part, an unknown name, an index out of range.
pub fn key_slot<'a>(
    tree: &'a mut toml::Value,
    key: &str,
) -> Result<&'a mut toml::Value, ConfigError> {
    let err = |problem: String| ConfigError::Key {
        key: key.to_string(),
        problem,
    };
    let mut slot = tree;
    let parts: Vec<&str> = key.split('.').collect();
    for (depth, part) in parts.iter().enumerate() {
        let (name, index) =
            split_index(part).ok_or_else(|| err(format!("malformed key part {}", quoted(part))))?;
        let table = slot
            .as_table_mut()
            .ok_or_else(|| err(format!("{} is not a table", parts[..depth].join("."))))?;
        if !table.contains_key(name) {
            return Err(err(unknown_key(name, table)));
        }
        slot = table.get_mut(name).expect("the key was just found");
        if let Some(i) = index {
            let arr = slot
                .as_array_mut()
                .ok_or_else(|| err(format!("{name} is not an array")))?;
            let len = arr.len();
            slot = arr
                .get_mut(i)
                .ok_or_else(|| err(format!("index {i} out of range (0 ..< {len})")))?;
        }
    }
    Ok(slot)
}

/// What an unknown key is told: the closest known key at its level when
/// one is near (at most 2 edits, or a third of the name), and every key
/// there. A name more than [`SUGGEST_MAX_CHARS`] long gets no suggestion:
/// no key is near it, and the edit distance to a 100 MB name would take
/// seconds.
fn unknown_key(name: &str, table: &toml::Table) -> String {
    let near = if name.chars().nth(SUGGEST_MAX_CHARS).is_some() {
        None
    } else {
        table
            .keys()
            .map(|k| (strsim::levenshtein(k, name), k))
            .filter(|(d, _)| *d <= 2.max(name.chars().count() / 3))
            .min()
    };
    let keys: Vec<&str> = table.keys().map(String::as_str).collect();
    match near {
        Some((_, k)) => format!(
            "unknown key {} (did you mean {k:?}?); the keys here are {}",
            quoted(name),
            keys.join(", ")
        ),
        None => format!(
            "unknown key {}; the keys here are {}",
            quoted(name),
            keys.join(", ")
        ),
    }
}

/// The longest name [`unknown_key`] looks for a near key to (characters):
/// three times the longest key, past which none is within a third of it.
const SUGGEST_MAX_CHARS: usize = 100;

/// The first number literal of `value` (a TOML value, strings skipped)
/// that is not zero but reads as 0 or as infinity in a double, if any.
fn unrepresentable_number(value: &str) -> Option<&str> {
    let bytes = value.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            q @ (b'"' | b'\'') => {
                // Skip the string (a backslash escapes in basic strings).
                i += 1;
                while i < bytes.len() && bytes[i] != q {
                    i += if q == b'"' && bytes[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            b'0'..=b'9' if i == 0 || !is_word(bytes[i - 1]) => {
                let start = i;
                while i < bytes.len()
                    && (is_word(bytes[i])
                        || bytes[i] == b'.'
                        || (matches!(bytes[i], b'+' | b'-') && matches!(bytes[i - 1], b'e' | b'E')))
                {
                    i += 1;
                }
                let literal = &value[start..i];
                let digits: String = literal.chars().filter(|c| *c != '_').collect();
                let is_float = digits.contains(['.', 'e', 'E']) && !digits.starts_with("0x");
                if let (true, Ok(x)) = (is_float, digits.parse::<f64>()) {
                    let mantissa = digits.split(['e', 'E']).next().unwrap_or("");
                    let nonzero = mantissa.bytes().any(|b| (b'1'..=b'9').contains(&b));
                    if x.is_infinite() || (x == 0.0 && nonzero) {
                        return Some(literal);
                    }
                }
            }
            _ => i += 1,
        }
    }
    None
}

/// Whether a literal [`unrepresentable_number`] found overflows (rather
/// than underflows).
fn literal_is_huge(literal: &str) -> bool {
    let digits: String = literal.chars().filter(|c| *c != '_').collect();
    digits.parse::<f64>().is_ok_and(f64::is_infinite)
}

/// A byte that continues a bare word or a number.
fn is_word(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// "a" or "an", as `word` (a TOML type's name) takes it.
fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Sets the existing `dotted.key` of `tree` to `value`, which must be of the
/// same TOML type (an integer may stand for a float).
///
/// # Errors
///
/// As [`key_slot`], and [`ConfigError::Key`] for a value of another type.
pub fn set_key(tree: &mut toml::Value, key: &str, value: toml::Value) -> Result<(), ConfigError> {
    let slot = key_slot(tree, key)?;
    if !same_kind(slot, &value) {
        return Err(ConfigError::Key {
            key: key.to_string(),
            problem: format!(
                "value {} is {} {}, but {} takes {} {}",
                clip_message(&value.to_string()),
                article(value.type_str()),
                value.type_str(),
                quote(key),
                article(slot.type_str()),
                slot.type_str()
            ),
        });
    }
    *slot = coerce(slot, value);
    Ok(())
}

/// Adapts a value to the slot it replaces, as a sweep's axes and `--set`
/// take it: a number on an array of numbers sets every element (a
/// per-joint gain shared by the joints), an integral float on an integer
/// becomes the integer.
pub fn adapt(value: &toml::Value, slot: &toml::Value) -> toml::Value {
    let number = match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match (slot, number) {
        (toml::Value::Array(arr), Some(_)) => {
            toml::Value::Array(arr.iter().map(|e| adapt(value, e)).collect::<Vec<_>>())
        }
        (toml::Value::Integer(_), Some(x)) if x.fract() == 0.0 && x.abs() < 9e15 => {
            toml::Value::Integer(x as i64)
        }
        _ => value.clone(),
    }
}

/// `name` or `name[i]`.
fn split_index(part: &str) -> Option<(&str, Option<usize>)> {
    match part.split_once('[') {
        None => Some((part, None)),
        Some((name, rest)) => {
            let i = rest.strip_suffix(']')?.parse().ok()?;
            Some((name, Some(i)))
        }
    }
}

/// Whether an override's value may replace the existing one (integers may
/// stand for floats).
fn same_kind(old: &toml::Value, new: &toml::Value) -> bool {
    use toml::Value::*;
    matches!(
        (old, new),
        (Float(_), Float(_) | Integer(_))
            | (Integer(_), Integer(_))
            | (String(_), String(_))
            | (Boolean(_), Boolean(_))
            | (Array(_), Array(_))
            | (Table(_), Table(_))
    )
}

fn coerce(old: &toml::Value, new: toml::Value) -> toml::Value {
    match (old, new) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (_, v) => v,
    }
}

#[cfg(test)]
mod tests {
    use crate::config::Config;

    #[test]
    fn overrides_suggest_keys_and_share_scalars_across_the_joints() {
        let e = Config::load(None, &["controler.k=1".into()]).unwrap_err();
        assert!(
            e.to_string().contains("did you mean \"controller\"?"),
            "{e}"
        );
        let e = Config::load(None, &["controller.kk=1".into()]).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("did you mean \"k\"?") && m.contains("neutral_deg"),
            "{m}"
        );
        // Nothing near: the keys are listed, no guess is made.
        let e = Config::load(None, &["controller.zzzzzz=1".into()]).unwrap_err();
        assert!(!e.to_string().contains("did you mean"), "{e}");
        // A scalar sets every joint's gain, as a sweep axis does.
        let c = Config::load(None, &["controller.c=2".into()]).unwrap();
        assert_eq!(c.controller.c, vec![2.0; 3]);
        let e = Config::load(None, &["controller.neutral_deg=10".into()]).unwrap_err();
        assert!(e.to_string().contains("one value per joint"), "{e}");
        // Other arrays are given whole: a scalar there is a type error.
        for key in ["world.gravity", "metrics.table_times", "target.center"] {
            let e = Config::load(None, &[format!("{key}=2")]).unwrap_err();
            assert!(e.to_string().contains("takes an array"), "{key}: {e}");
        }
        // Articles as English has them.
        let e = Config::load(None, &["sim.substeps=[1]".into()]).unwrap_err();
        assert!(
            e.to_string()
                .contains("is an array, but sim.substeps takes an integer"),
            "{e}"
        );
    }

    /// A value on two lines was read as its first line, the second (TOML's
    /// next key) dropped; a nonzero literal that underflows was set as 0.
    #[test]
    fn overrides_refuse_a_second_line_and_an_underflowing_number() {
        let e = Config::load(None, &["controller.k=150\nsim.duration=4".into()]).unwrap_err();
        assert!(
            e.to_string().contains("controller.k") && e.to_string().contains("line break"),
            "{e}"
        );
        for v in ["1e-400", "[1e-400, 1, 1]", "-1.5e-330", "1e400"] {
            let key = if v.starts_with('[') {
                "controller.a"
            } else {
                "controller.k"
            };
            let e = Config::load(None, &[format!("{key}={v}")]).unwrap_err();
            let m = e.to_string();
            assert!(m.contains(key) && m.contains("as a double"), "{v}: {m}");
        }
        // Zero, written any way, and strings holding such text are values.
        for v in ["0.0", "0e-400", "0.000e5"] {
            let c = Config::load(None, &[format!("controller.k={v}")]).unwrap();
            assert_eq!(c.controller.k, 0.0, "{v}");
        }
        let e = Config::load(None, &["controller.kind=\"1e-400\"".into()]).unwrap_err();
        assert!(!e.to_string().contains("as a double"), "{e}");
    }

    /// A huge or hostile key or value is quoted short and escaped, and a
    /// huge unknown key is not compared with every key letter by letter.
    #[test]
    fn overrides_quote_what_they_echo() {
        let huge = "k".repeat(1_000_000);
        for o in [
            format!("controller.{huge}=1"),
            format!("{huge}=1"),
            format!("controller.k=\"{huge}\""),
            format!("controller.kind={huge}"),
            format!("controller.k=[{huge}"),
            huge.clone(),
            "controller.\u{1b}[31m=1".to_string(),
        ] {
            let m = Config::load(None, &[o]).unwrap_err().to_string();
            assert!(
                m.len() < 1000 && !m.contains('\u{1b}'),
                "{}",
                &m[..m.len().min(2000)]
            );
        }
    }
}
