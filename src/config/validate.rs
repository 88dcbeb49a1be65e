//! Validation helpers shared by the input readers: every message names the file, the field, the
//! value and the allowed range; reads are bounded in size.

use crate::error::ZpbError;

/// Collects the source path so that every validation message names file and field.
pub struct Validator<'a> {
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

pub fn read_json<T: serde::de::DeserializeOwned>(path: &str, text: &str, what: &'static str) -> Result<T, ZpbError> {
    let fail = |cause: String| ZpbError::Json { path: path.to_string(), what, cause };
    match text.trim_start().chars().next() {
        Some('{') => {}
        Some(c) => return Err(fail(format!("it must hold one JSON object `{{…}}`, but it starts with `{c}`"))),
        None => return Err(fail("the file is empty".into())),
    }
    serde_json::from_str(text).map_err(|e| fail(plain_words(&e.to_string())))
}

/// Largest JSON input file (scenario, strategy, mission), bytes.
pub const MAX_JSON_BYTES: u64 = 16 << 20;

/// Reads a text input file of at most `limit` bytes; `what` names the kind of file in messages.
pub fn read_text(path: &str, what: &'static str, limit: u64) -> Result<String, ZpbError> {
    let bytes = read_bytes(path, what, limit)?;
    String::from_utf8(bytes).map_err(|e| ZpbError::Io {
        path: path.to_string(),
        cause: std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text: {e}")),
    })
}

/// Reads an input file of at most `limit` bytes (never more is read, so a device or a huge file
/// cannot exhaust memory).
pub fn read_bytes(path: &str, what: &'static str, limit: u64) -> Result<Vec<u8>, ZpbError> {
    use std::io::Read as _;
    let io = |cause| ZpbError::Io { path: path.to_string(), cause };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(limit + 1).max(limit + 1);
        return Err(ZpbError::TooLarge { path: path.to_string(), what, size, limit });
    }
    Ok(bytes)
}

/// Reads a JSON input file (scenario, strategy, mission).
pub fn read_file(path: &str) -> Result<String, ZpbError> {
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
