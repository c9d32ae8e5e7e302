//! A parameter outside its allowed range: the one error type of every
//! validation in the simulation core (the arm, the task, the time grid, the
//! gains), named by the parameter's configuration key.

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

#[cfg(test)]
mod tests {
    use super::*;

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
