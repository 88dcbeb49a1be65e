//! Strategy files: read and validated once.

use crate::config::validate::{read_file, read_json, Interval, Validator};
use crate::control::strategy::{Strategy, Trigger};
use crate::error::ZpbError;

/// Longest time a strategy may name, s (30 days).
const MAX_TIME_S: f64 = 30.0 * 86_400.0;

impl Strategy {
    /// Reads and validates a strategy file.
    pub fn from_path(path: &str) -> Result<Self, ZpbError> {
        Self::from_json(path, &read_file(path)?)
    }

    /// Parses and validates strategy JSON; `path` names the source in messages.
    pub fn from_json(path: &str, text: &str) -> Result<Self, ZpbError> {
        let s: Strategy = read_json(path, text, "strategy")?;
        s.validate(path)?;
        Ok(s)
    }

    fn validate(&self, path: &str) -> Result<(), ZpbError> {
        let v = Validator { path };
        let trigger = |field: &str, t: &Trigger| -> Result<(), ZpbError> {
            match *t {
                Trigger::Time(s) => {
                    v.range(&format!("{field}.time_s"), s, Interval::closed(0.0, MAX_TIME_S), "s").map(|_| ())
                }
                Trigger::AfterFloat(s) => {
                    v.range(&format!("{field}.after_float_s"), s, Interval::closed(0.0, MAX_TIME_S), "s").map(|_| ())
                }
                Trigger::DescendingThrough(z) => v
                    .range(&format!("{field}.descending_through_m"), z, Interval::closed(-500.0, 86_000.0), "m")
                    .map(|_| ()),
            }
        };
        match self {
            Strategy::None {} => Ok(()),
            Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => {
                v.range("float_duration_s", *float_duration_s, Interval::closed(0.0, MAX_TIME_S), "s")?;
                v.range("ballast_drop_altitude_m", *ballast_drop_altitude_m, Interval::closed(0.0, 86_000.0), "m")?;
                v.range("ballast_rate_kg_s", *ballast_rate_kg_s, Interval::closed(0.0, 1000.0), "kg/s")?;
                Ok(())
            }
            Strategy::Timed { valve, ballast } => {
                for (k, a) in valve.iter().enumerate() {
                    let f = format!("valve[{k}]");
                    trigger(&format!("{f}.open"), &a.open)?;
                    match (&a.close, a.duration_s) {
                        (Some(c), None) => trigger(&format!("{f}.close"), c)?,
                        (None, Some(d)) => {
                            v.positive(&format!("{f}.duration_s"), d, MAX_TIME_S, "s")?;
                        }
                        _ => return Err(v.fail(&f, "{…}", "give exactly one of `close` and `duration_s`")),
                    }
                }
                for (k, a) in ballast.iter().enumerate() {
                    let f = format!("ballast[{k}]");
                    trigger(&format!("{f}.start"), &a.start)?;
                    v.range(&format!("{f}.rate_kg_s"), a.rate_kg_s, Interval::closed(0.0, 1000.0), "kg/s")?;
                    if let Some(d) = a.duration_s {
                        v.positive(&format!("{f}.duration_s"), d, MAX_TIME_S, "s")?;
                    }
                }
                Ok(())
            }
        }
    }
}
