//! Validation helpers shared by the input readers: every message names the file, the field, the
//! value and the allowed range; reads are bounded in size.

use crate::error::{InputError, JsonError, ZpbError};
use std::path::Path;

/// Collects the source path so that every validation message names file and field.
pub struct Validator<'a> {
    pub path: &'a str,
}

impl Validator<'_> {
    /// `field` = `value` breaks `rule`.
    pub fn fail(&self, field: &str, value: impl std::fmt::Display, rule: impl Into<String>) -> ZpbError {
        ZpbError::Invalid {
            path: self.path.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    /// `field` = `value` names something that cannot be used, for the reason `source` gives.
    pub fn unusable(&self, field: &str, value: impl std::fmt::Display, source: impl Into<InputError>) -> ZpbError {
        ZpbError::Input {
            path: self.path.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            source: Box::new(source.into()),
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
pub struct Interval {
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

/// Parses JSON text that must hold one object of type `T`; `path` names the source and `what` the
/// kind of file in messages.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &str, text: &str, what: &'static str) -> Result<T, ZpbError> {
    let fail = |source: JsonError| ZpbError::Json { path: path.to_string(), what, source };
    match text.trim_start().chars().next() {
        Some('{') => {}
        Some(c) => return Err(fail(JsonError::NotAnObject(c))),
        None => return Err(fail(JsonError::Empty)),
    }
    serde_json::from_str(text).map_err(|e| fail(JsonError::Syntax(e)))
}

/// Reads a JSON value that must be one object of type `T` (see [`read_json`]).
pub fn read_json_value<T: serde::de::DeserializeOwned>(
    path: &str,
    value: serde_json::Value,
    what: &'static str,
) -> Result<T, ZpbError> {
    let fail = |source: JsonError| ZpbError::Json { path: path.to_string(), what, source };
    if !value.is_object() {
        let first = serde_json::to_string(&value).ok().and_then(|t| t.chars().next()).unwrap_or(' ');
        return Err(fail(JsonError::NotAnObject(first)));
    }
    serde_json::from_value(value).map_err(|e| fail(JsonError::Syntax(e)))
}

/// How a JSON input given as text or as a value is named in messages.
pub const JSON_TEXT: &str = "<JSON text>";

/// Largest JSON input file (scenario, strategy, mission), bytes.
pub const MAX_JSON_BYTES: u64 = 16 << 20;

/// Reads a text input file of at most `limit` bytes; `what` names the kind of file in messages.
pub fn read_text(path: &Path, what: &'static str, limit: u64) -> Result<String, ZpbError> {
    let bytes = read_bytes(path, what, limit)?;
    String::from_utf8(bytes).map_err(|e| ZpbError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, NotUtf8(e.utf8_error())),
    })
}

/// A file that is not UTF-8 text (the I/O error's inner error).
#[derive(Debug, thiserror::Error)]
#[error("not UTF-8 text: {0}")]
struct NotUtf8(std::str::Utf8Error);

/// Reads an input file of at most `limit` bytes (never more is read, so a device or a huge file
/// cannot exhaust memory).
pub fn read_bytes(path: &Path, what: &'static str, limit: u64) -> Result<Vec<u8>, ZpbError> {
    use std::io::Read as _;
    let io = |source| ZpbError::Io { path: path.to_path_buf(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(limit + 1).max(limit + 1);
        return Err(ZpbError::TooLarge { path: path.to_path_buf(), what, size, limit });
    }
    Ok(bytes)
}

/// Reads a JSON input file (scenario, strategy, mission).
pub fn read_file(path: &Path) -> Result<String, ZpbError> {
    read_text(path, "JSON", MAX_JSON_BYTES)
}

/// A serde message in the words of the file: Rust type names (`struct ScenarioFile`, `internally
/// tagged enum WindFile`) become the JSON they stand for (`a scenario object`, `a wind object with
/// a valid kind`).
pub fn plain_words(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    loop {
        let hit = ["internally tagged enum ", "untagged enum ", "struct ", "enum "]
            .iter()
            .filter_map(|k| rest.find(k).map(|i| (i, *k)))
            .min_by_key(|(i, k)| (*i, std::cmp::Reverse(k.len())));
        let Some((i, key)) = hit else {
            out.push_str(rest);
            return out;
        };
        let after = &rest[i + key.len()..];
        let name: String = after.chars().take_while(|c| c.is_ascii_alphanumeric()).collect();
        if name.is_empty() || !name.starts_with(|c: char| c.is_ascii_uppercase()) {
            out.push_str(&rest[..i + key.len()]);
            rest = after;
            continue;
        }
        out.push_str(&rest[..i]);
        out.push_str(&describe(&name, key.contains("enum")));
        rest = &after[name.len()..];
    }
}

/// `ScenarioFile` → "a `scenario` object"; an enum adds "with a valid `kind`".
fn describe(type_name: &str, is_enum: bool) -> String {
    let base = type_name.strip_suffix("File").unwrap_or(type_name);
    let mut words = String::new();
    for (k, c) in base.chars().enumerate() {
        if c.is_ascii_uppercase() && k > 0 {
            words.push('_');
        }
        words.push(c.to_ascii_lowercase());
    }
    if is_enum {
        format!("a `{words}` object with a valid `kind`")
    } else {
        format!("a `{words}` object")
    }
}
