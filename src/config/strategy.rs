//! Strategy files: read and validated once.

use crate::config::validate::{read_file, read_json, read_json_value, Interval, Validator, JSON_TEXT};
use crate::control::strategy::{
    BallastAction, ClosedLoop, Estimator, Strategy, TerminationRule, Trigger, ValveAction, ValveRule,
};
use crate::environment::airspace::Airspace;
use crate::error::ZpbError;
use std::path::Path;

/// Longest time a strategy may name, s (30 days).
const MAX_TIME_S: f64 = 30.0 * 86_400.0;

impl Strategy {
    /// Reads and validates a strategy file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ZpbError> {
        let path = path.as_ref();
        Self::from_json_at(&read_file(path)?, path)
    }

    /// Parses and validates strategy JSON text as if it were the file `path` (messages name it).
    pub fn from_json_at(text: &str, path: &Path) -> Result<Self, ZpbError> {
        let name = path.display().to_string();
        let s: Strategy = read_json(&name, text, "strategy")?;
        s.validate(&name)?;
        Ok(s)
    }

    /// Parses and validates strategy JSON text.
    ///
    /// ```
    /// let s = zpb::Strategy::from_json(r#"{"kind": "paper", "float_duration_s": 1800,
    ///     "ballast_drop_altitude_m": 10000, "ballast_rate_kg_s": 1.023}"#)?;
    /// assert_eq!(s, zpb::Strategy::paper(1800.0, 10_000.0, 1.023)?);
    /// // A negative rate is refused, naming the field.
    /// assert_eq!(zpb::Strategy::paper(1800.0, 10_000.0, -1.0).unwrap_err().field(), Some("ballast_rate_kg_s"));
    /// # Ok::<(), zpb::ZpbError>(())
    /// ```
    pub fn from_json(text: &str) -> Result<Self, ZpbError> {
        let s: Strategy = read_json(JSON_TEXT, text, "strategy")?;
        s.validate(JSON_TEXT)?;
        Ok(s)
    }

    /// Validates a strategy given as a JSON value.
    pub fn from_value(value: serde_json::Value) -> Result<Self, ZpbError> {
        let s: Strategy = read_json_value(JSON_TEXT, value, "strategy")?;
        s.validate(JSON_TEXT)?;
        Ok(s)
    }

    /// Uncontrolled flight.
    pub fn none() -> Self {
        Strategy::None {}
    }

    /// The paper's §4.3 strategy (validated): open the apex valve `float_duration_s` after float is
    /// reached; close it when descending through `ballast_drop_altitude_m` and drop ballast from there
    /// at `ballast_rate_kg_s`.
    pub fn paper(
        float_duration_s: f64,
        ballast_drop_altitude_m: f64,
        ballast_rate_kg_s: f64,
    ) -> Result<Self, ZpbError> {
        let s = Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s };
        s.validate("paper strategy")?;
        Ok(s)
    }

    /// Plain valve and ballast commands (validated).
    pub fn timed(valve: Vec<ValveAction>, ballast: Vec<BallastAction>) -> Result<Self, ZpbError> {
        let s = Strategy::Timed { valve, ballast };
        s.validate("timed strategy")?;
        Ok(s)
    }

    /// A closed-loop controller (validated; start from a file's, e.g.
    /// `strategies/closed-loop-example.json`, and change its fields).
    pub fn closed_loop(controller: ClosedLoop) -> Result<Self, ZpbError> {
        let s = Strategy::ClosedLoop(controller);
        s.validate("closed-loop strategy")?;
        Ok(s)
    }

    /// The strategy as a strategy file (`Strategy::from_value` of it gives it back).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a strategy is plain data")
    }

    /// Validates a strategy embedded in another file: field names in messages start with `prefix`.
    pub(crate) fn validate_as(&self, path: &str, prefix: &str) -> Result<(), ZpbError> {
        self.validate(path).map_err(|e| match e {
            ZpbError::Invalid { path, field, value, rule } => {
                ZpbError::Invalid { path, field: format!("{prefix}{field}"), value, rule }
            }
            e => e,
        })
    }

    /// Checks what a strategy needs from the scenario it flies: a closed-loop latency shorter than
    /// the scenario's time limit, and a parachute when it can cut down. `path` names the strategy.
    pub fn check_for(&self, path: &str, scenario: &crate::config::scenario::Scenario) -> Result<(), ZpbError> {
        let v = Validator { path };
        if let Strategy::ClosedLoop(c) = self {
            let limit = scenario.setup.time_limit_s;
            if c.sensing.latency_s >= limit {
                return Err(v.fail(
                    "sensing.latency_s",
                    c.sensing.latency_s,
                    format!("must be shorter than the flight's time limit of {limit} s"),
                ));
            }
            if !c.termination.is_empty() && scenario.setup.parachute.is_none() {
                return Err(v.fail(
                    "termination",
                    format!("{} rule(s)", c.termination.len()),
                    format!("a cut-down needs a parachute: add `parachute` to the scenario {}", scenario.source()),
                ));
            }
        }
        Ok(())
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
                Trigger::DescendingThroughAboveGround(h) => v
                    .range(
                        &format!("{field}.descending_through_above_ground_m"),
                        h,
                        Interval::closed(0.0, 86_000.0),
                        "m above the ground",
                    )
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
                check_valve(&v, &trigger, valve)?;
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
            Strategy::ClosedLoop(c) => {
                check_valve(&v, &trigger, &c.valve)?;
                trigger("ballast_start", &c.ballast_start)?;
                check_closed_loop(&v, c)
            }
        }
    }
}

fn check_valve(
    v: &Validator<'_>,
    trigger: &dyn Fn(&str, &Trigger) -> Result<(), ZpbError>,
    valve: &[ValveAction],
) -> Result<(), ZpbError> {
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
    Ok(())
}

/// Largest descent speed a reference or rule may name, m/s.
const MAX_SPEED_M_S: f64 = 100.0;

fn check_closed_loop(v: &Validator<'_>, c: &ClosedLoop) -> Result<(), ZpbError> {
    if c.reference.is_empty() {
        return Err(v.fail("reference", "[]", "needs at least one row [altitude_m, descent_speed_m_s]"));
    }
    let (lowest, datum) = if c.reference_above_ground { (0.0, "m above the ground") } else { (-500.0, "m") };
    for (k, r) in c.reference.iter().enumerate() {
        v.range(&format!("reference[{k}][0]"), r[0], Interval::closed(lowest, 86_000.0), datum)?;
        v.range(
            &format!("reference[{k}][1]"),
            r[1],
            Interval::closed(0.0, MAX_SPEED_M_S),
            "m/s (descent, positive down)",
        )?;
        if k > 0 && r[0] <= c.reference[k - 1][0] {
            return Err(v.fail(&format!("reference[{k}][0]"), r[0], "altitudes must increase strictly"));
        }
    }
    let law = &c.law;
    v.range("law.kp_kg_s_per_m_s", law.kp_kg_s_per_m_s, Interval::closed(0.0, 1000.0), "(kg/s)/(m/s), a gain >= 0")?;
    v.range("law.ki_kg_s_per_m", law.ki_kg_s_per_m, Interval::closed(0.0, 1000.0), "(kg/s)/m, a gain >= 0")?;
    v.range("law.dead_band_m_s", law.dead_band_m_s, Interval::closed(0.0, MAX_SPEED_M_S), "m/s")?;
    let s = &c.sensing;
    v.range("sensing.sample_period_s", s.sample_period_s, Interval::closed(0.1, 3600.0), "s")?;
    v.range("sensing.altitude_noise_m", s.altitude_noise_m, Interval::closed(0.0, 1000.0), "m (one sigma)")?;
    v.range(
        "sensing.vertical_speed_noise_m_s",
        s.vertical_speed_noise_m_s,
        Interval::closed(0.0, 20.0),
        "m/s (one sigma)",
    )?;
    v.range("sensing.latency_s", s.latency_s, Interval::right_open(0.0, MAX_TIME_S), "s")?;
    match (s.filter_time_constant_s, s.estimator) {
        (Some(tau), None) => {
            v.range("sensing.filter_time_constant_s", tau, Interval::closed(0.0, 3600.0), "s")?;
        }
        (None, Some(Estimator::Kalman(k))) => {
            v.range(
                "sensing.estimator.kalman.jerk_sd_m_s3",
                k.jerk_sd_m_s3,
                Interval::closed(0.0, 10.0),
                "m/s³ (one sigma)",
            )?;
        }
        (Some(_), Some(_)) => {
            return Err(v.fail(
                "sensing.estimator",
                "{…}",
                "give either `filter_time_constant_s` (the low-pass filter) or `estimator`, not both",
            ))
        }
        (None, None) => {
            return Err(v.fail(
                "sensing",
                "{…}",
                "needs `filter_time_constant_s` (a low-pass filter) or `estimator` (e.g. {\"kalman\": {\"jerk_sd_m_s3\": 0.002}})",
            ))
        }
    }
    v.range("sensing.dropout_probability", s.dropout_probability, Interval::right_open(0.0, 1.0), "")?;
    v.range("sensing.altitude_bias_sd_m", s.altitude_bias_sd_m, Interval::closed(0.0, 1000.0), "m (one sigma)")?;
    v.range(
        "sensing.altitude_drift_sd_m_per_h",
        s.altitude_drift_sd_m_per_h,
        Interval::closed(0.0, 1000.0),
        "m/h (one sigma)",
    )?;
    if let Some(p) = c.law.predictive {
        v.range("law.predictive.horizon_s", p.horizon_s, Interval::closed(0.0, 86_400.0), "s")?;
        v.range("law.predictive.lift_bias_sd_kg", p.lift_bias_sd_kg, Interval::closed(0.0, 10_000.0), "kg")?;
        v.range("law.predictive.lift_bias_walk_kg", p.lift_bias_walk_kg, Interval::closed(0.0, 1000.0), "kg")?;
    }
    let a = &c.actuators;
    v.positive("actuators.max_ballast_rate_kg_s", a.max_ballast_rate_kg_s, 50.0, "kg/s")?;
    v.range("actuators.valve_min_dwell_s", a.valve_min_dwell_s, Interval::closed(0.0, MAX_TIME_S), "s")?;
    v.range("actuators.ballast_quantum_kg", a.ballast_quantum_kg, Interval::closed(0.0, 1000.0), "kg (0: continuous)")?;
    v.range("actuators.valve_min_open_s", a.valve_min_open_s, Interval::closed(0.0, MAX_TIME_S), "s")?;
    if let Some(d) = &c.descent_start {
        v.range("descent_start.recovery_lat_deg", d.recovery_lat_deg, Interval::closed(-85.0, 85.0), "degrees")?;
        v.range("descent_start.recovery_lon_deg", d.recovery_lon_deg, Interval::right_open(-180.0, 360.0), "degrees")?;
        v.range("descent_start.radius_km", d.radius_km, Interval::closed(0.0, 20_000.0), "km")?;
        v.range("descent_start.check_every_s", d.check_every_s, Interval::closed(1.0, 86_400.0), "s")?;
        let earliest =
            match c.valve.first().map(|a| a.open) {
                Some(Trigger::AfterFloat(e)) => e,
                _ => return Err(v.fail(
                    "descent_start",
                    "{…}",
                    "needs a first valve action that opens `after_float_s` (its time is the earliest descent start)",
                )),
            };
        v.range(
            "descent_start.latest_after_float_s",
            d.latest_after_float_s,
            Interval::closed(earliest, MAX_TIME_S),
            "s (not before valve[0].open.after_float_s)",
        )?;
    }
    for (k, r) in c.valve_rules.iter().enumerate() {
        match *r {
            ValveRule::CloseAboveDescentSpeedMS(x) => {
                v.positive(&format!("valve_rules[{k}].close_above_descent_speed_m_s"), x, MAX_SPEED_M_S, "m/s")?;
            }
            ValveRule::CloseBelowAltitudeM(z) => {
                v.range(
                    &format!("valve_rules[{k}].close_below_altitude_m"),
                    z,
                    Interval::closed(-500.0, 86_000.0),
                    "m",
                )?;
            }
            ValveRule::CloseBelowAboveGroundM(h) => {
                v.range(
                    &format!("valve_rules[{k}].close_below_above_ground_m"),
                    h,
                    Interval::closed(0.0, 86_000.0),
                    "m above the ground",
                )?;
            }
        }
    }
    for (k, r) in c.termination.iter().enumerate() {
        let f = format!("termination[{k}]");
        match r {
            TerminationRule::TimeS(t) => {
                v.positive(&format!("{f}.time_s"), *t, MAX_TIME_S, "s")?;
            }
            TerminationRule::AboveAltitudeM(z) => {
                v.range(&format!("{f}.above_altitude_m"), *z, Interval::closed(0.0, 86_000.0), "m")?;
            }
            TerminationRule::AboveGroundM(h) => {
                v.range(&format!("{f}.above_ground_m"), *h, Interval::closed(0.0, 86_000.0), "m above the ground")?;
            }
            TerminationRule::DistanceFromLaunchKm(d) => {
                v.positive(&format!("{f}.distance_from_launch_km"), *d, 20_000.0, "km")?;
            }
            TerminationRule::AirspaceClearance { airspace, min_clearance_km } => {
                Airspace::new(airspace).map_err(|e| v.unusable(&format!("{f}.airspace_clearance.airspace"), "…", e))?;
                v.range(
                    &format!("{f}.airspace_clearance.min_clearance_km"),
                    *min_clearance_km,
                    Interval::closed(-1000.0, 1000.0),
                    "km",
                )?;
            }
            TerminationRule::ClimbAfterBallastM(h) => {
                v.positive(&format!("{f}.climb_after_ballast_m"), *h, 86_000.0, "m")?;
            }
        }
    }
    Ok(())
}
