//! The library's errors: each message says what is wrong and what would be accepted.

use crate::integrator::IntegrationError;

#[derive(Debug, thiserror::Error)]
pub enum ZpbError {
    #[error("cannot read `{path}`: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("`{path}` is not a valid {what} file: {cause}")]
    Json { path: String, what: &'static str, cause: serde_json::Error },
    #[error("`{path}`: field `{field}` = {value}: {rule}")]
    Invalid { path: String, field: String, value: String, rule: String },
    #[error("the flight could not be integrated: {0}")]
    Integration(#[from] IntegrationError),
    #[error("internal error: `{field}` came out non-finite ({value}); please report this scenario")]
    NonFinite { field: &'static str, value: f64 },
    #[error("cannot write `{path}`: {cause}")]
    Write { path: String, cause: std::io::Error },
}

/// Collects the source path so that every validation message names file and field.
pub(crate) struct Validator<'a> {
    pub path: &'a str,
}

impl Validator<'_> {
    pub fn fail(&self, field: &str, value: impl std::fmt::Display, rule: impl Into<String>) -> ZpbError {
        ZpbError::Invalid {
            path: self.path.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    /// `value` must be finite and lie in `interval`.
    pub fn range(&self, field: &str, value: f64, interval: Interval, unit: &str) -> Result<f64, ZpbError> {
        if value.is_finite() && interval.contains(value) {
            Ok(value)
        } else {
            let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
            Err(self.fail(field, value, format!("must be in {interval}{unit}")))
        }
    }

    /// `value` must be finite and in (0, hi].
    pub fn positive(&self, field: &str, value: f64, hi: f64, unit: &str) -> Result<f64, ZpbError> {
        self.range(field, value, Interval::left_open(0.0, hi), unit)
    }
}

/// An interval of allowed values, each end closed or open.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Interval {
    lo: f64,
    hi: f64,
    lo_open: bool,
    hi_open: bool,
}

impl Interval {
    /// [lo, hi]
    pub fn closed(lo: f64, hi: f64) -> Self {
        Self { lo, hi, lo_open: false, hi_open: false }
    }
    /// (lo, hi]
    pub fn left_open(lo: f64, hi: f64) -> Self {
        Self { lo, hi, lo_open: true, hi_open: false }
    }
    /// [lo, hi)
    pub fn right_open(lo: f64, hi: f64) -> Self {
        Self { lo, hi, lo_open: false, hi_open: true }
    }
    fn contains(&self, v: f64) -> bool {
        (if self.lo_open { v > self.lo } else { v >= self.lo })
            && (if self.hi_open { v < self.hi } else { v <= self.hi })
    }
}

impl std::fmt::Display for Interval {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (l, r) = (if self.lo_open { "(" } else { "[" }, if self.hi_open { ")" } else { "]" });
        write!(f, "{l}{}, {}{r}", self.lo, self.hi)
    }
}

pub(crate) fn read_json<T: serde::de::DeserializeOwned>(
    path: &str,
    text: &str,
    what: &'static str,
) -> Result<T, ZpbError> {
    serde_json::from_str(text).map_err(|cause| ZpbError::Json { path: path.to_string(), what, cause })
}

pub(crate) fn read_file(path: &str) -> Result<String, ZpbError> {
    std::fs::read_to_string(path).map_err(|cause| ZpbError::Io { path: path.to_string(), cause })
}
