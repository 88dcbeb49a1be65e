//! The library's errors: each message says what is wrong and what would be accepted.

use crate::integrator::IntegrationError;

#[derive(Debug, thiserror::Error)]
pub enum ZpbError {
    #[error("cannot read `{path}`: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("`{path}` is not a valid {what} file: {source}")]
    Json { path: String, what: &'static str, source: serde_json::Error },
    #[error("`{path}`: field `{field}` = {value}: {rule}")]
    Invalid { path: String, field: String, value: String, rule: String },
    #[error("the flight could not be integrated: {0}")]
    Integration(#[from] IntegrationError),
    #[error("internal error: `{field}` came out non-finite ({value}); please report this scenario")]
    NonFinite { field: &'static str, value: f64 },
    #[error("cannot write `{path}`: {source}")]
    Write { path: String, source: std::io::Error },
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

    /// `value` must be finite and lie in `[lo, hi]` (`lo_open`/`hi_open` make either end exclusive).
    pub fn range(
        &self,
        field: &str,
        value: f64,
        lo: f64,
        hi: f64,
        lo_open: bool,
        hi_open: bool,
        unit: &str,
    ) -> Result<f64, ZpbError> {
        let ok_lo = if lo_open { value > lo } else { value >= lo };
        let ok_hi = if hi_open { value < hi } else { value <= hi };
        if value.is_finite() && ok_lo && ok_hi {
            Ok(value)
        } else {
            let (l, r) = (if lo_open { "(" } else { "[" }, if hi_open { ")" } else { "]" });
            let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
            Err(self.fail(field, value, format!("must be in {l}{lo}, {hi}{r}{unit}")))
        }
    }

    /// `value` must be finite and in (0, hi].
    pub fn positive(&self, field: &str, value: f64, hi: f64, unit: &str) -> Result<f64, ZpbError> {
        self.range(field, value, 0.0, hi, true, false, unit)
    }
}

pub(crate) fn read_json<T: serde::de::DeserializeOwned>(
    path: &str,
    text: &str,
    what: &'static str,
) -> Result<T, ZpbError> {
    serde_json::from_str(text).map_err(|source| ZpbError::Json { path: path.to_string(), what, source })
}

pub(crate) fn read_file(path: &str) -> Result<String, ZpbError> {
    std::fs::read_to_string(path).map_err(|source| ZpbError::Io { path: path.to_string(), source })
}
