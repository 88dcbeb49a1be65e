//! Strategy files: what the operators will do during the flight (valve and ballast commands).

use crate::error::{read_file, read_json, Interval, Validator, ZpbError};
use serde::{Deserialize, Serialize};

/// When a command is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Trigger {
    /// At this many seconds after launch.
    #[serde(rename = "time_s")]
    Time(f64),
    /// This many seconds after float is reached (the first apogee after lift-off).
    #[serde(rename = "after_float_s")]
    AfterFloat(f64),
    /// When the balloon descends through this altitude (m above mean sea level).
    #[serde(rename = "descending_through_m")]
    DescendingThrough(f64),
}

/// One apex-valve opening.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveAction {
    pub open: Trigger,
    /// Close at this trigger (armed once the valve has opened) ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub close: Option<Trigger>,
    /// ... or after this many seconds open. Exactly one of `close` and `duration_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// One ballast release at a constant rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallastAction {
    pub start: Trigger,
    pub rate_kg_s: f64,
    /// Stop after this many seconds; left out, the gate stays open until touchdown or the ballast is gone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// A strategy file.
/// (Field-less variants are written `Variant {}`: serde ignores unknown keys on unit variants of
/// internally tagged enums, and `{}` makes `deny_unknown_fields` apply to them too.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Strategy {
    /// Uncontrolled flight.
    None {},
    /// The paper's §4.3 strategy: float `float_duration_s` after float is reached, then open the apex
    /// valve; close it when descending through `ballast_drop_altitude_m` and drop ballast from there
    /// at `ballast_rate_kg_s` until touchdown or until the ballast is gone.
    Paper { float_duration_s: f64, ballast_drop_altitude_m: f64, ballast_rate_kg_s: f64 },
    /// Plain commands.
    Timed {
        #[serde(default)]
        valve: Vec<ValveAction>,
        #[serde(default)]
        ballast: Vec<BallastAction>,
    },
}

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
                    v.range(&format!("{field}.time_s"), s, Interval::closed(0.0, 30.0 * 86_400.0), "s").map(|_| ())
                }
                Trigger::AfterFloat(s) => v
                    .range(&format!("{field}.after_float_s"), s, Interval::closed(0.0, 30.0 * 86_400.0), "s")
                    .map(|_| ()),
                Trigger::DescendingThrough(z) => v
                    .range(&format!("{field}.descending_through_m"), z, Interval::closed(-500.0, 86_000.0), "m")
                    .map(|_| ()),
            }
        };
        match self {
            Strategy::None {} => Ok(()),
            Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => {
                v.range("float_duration_s", *float_duration_s, Interval::closed(0.0, 30.0 * 86_400.0), "s")?;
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
                            v.positive(&format!("{f}.duration_s"), d, 30.0 * 86_400.0, "s")?;
                        }
                        _ => return Err(v.fail(&f, "{…}", "give exactly one of `close` and `duration_s`")),
                    }
                }
                for (k, a) in ballast.iter().enumerate() {
                    let f = format!("ballast[{k}]");
                    trigger(&format!("{f}.start"), &a.start)?;
                    v.range(&format!("{f}.rate_kg_s"), a.rate_kg_s, Interval::closed(0.0, 1000.0), "kg/s")?;
                    if let Some(d) = a.duration_s {
                        v.positive(&format!("{f}.duration_s"), d, 30.0 * 86_400.0, "s")?;
                    }
                }
                Ok(())
            }
        }
    }
}
