//! Strategies: what the operators will do during the flight (valve and ballast commands). Read and
//! validated by `config::strategy`.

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
    /// The same strategy with every ballast rate multiplied by `factor` (a ballast-rate error).
    pub fn with_ballast_scaled(&self, factor: f64) -> Strategy {
        match self.clone() {
            Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => Strategy::Paper {
                float_duration_s,
                ballast_drop_altitude_m,
                ballast_rate_kg_s: ballast_rate_kg_s * factor,
            },
            Strategy::Timed { valve, mut ballast } => {
                ballast.iter_mut().for_each(|b| b.rate_kg_s *= factor);
                Strategy::Timed { valve, ballast }
            }
            s => s,
        }
    }
}
