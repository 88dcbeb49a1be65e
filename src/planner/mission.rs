//! Mission files: a scenario, the operators' requirements, and which control decisions are free.

use crate::error::{read_file, read_json, ZpbError};
use crate::planner::airspace::{Airspace, AirspaceFile};
use crate::scenario::{Scenario, ScenarioFile};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A decision variable: fixed, or free within bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Decision {
    Fixed(f64),
    /// [lower, upper]
    Free([f64; 2]),
}

impl Decision {
    pub fn bounds(&self) -> [f64; 2] {
        match *self {
            Decision::Fixed(v) => [v, v],
            Decision::Free(b) => b,
        }
    }
    pub fn is_free(&self) -> bool {
        matches!(self, Decision::Free(_))
    }
}

/// How the valve is closed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ValveClose {
    /// When descending through this altitude (m).
    AltitudeM(Decision),
    /// After this many seconds open.
    DurationS(Decision),
}

/// The ballast flow once the drop starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum BallastRate {
    /// One rate (kg/s) from the drop altitude to the ground.
    Constant(Decision),
    /// Up to 8 bands: the first from the drop altitude down to `lower_edges_m[0]`, the next down to
    /// `lower_edges_m[1]`, …, the last to the ground; one rate per band.
    Bands { lower_edges_m: Vec<f64>, rates_kg_s: Vec<Decision> },
}

impl BallastRate {
    pub fn rates(&self) -> Vec<Decision> {
        match self {
            BallastRate::Constant(d) => vec![*d],
            BallastRate::Bands { rates_kg_s, .. } => rates_kg_s.clone(),
        }
    }
    pub fn lower_edges_m(&self) -> &[f64] {
        match self {
            BallastRate::Constant(_) => &[],
            BallastRate::Bands { lower_edges_m, .. } => lower_edges_m,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Decisions {
    /// Valve opening, seconds after float is reached.
    pub valve_open_after_float_s: Decision,
    pub valve_close: ValveClose,
    /// Start of the ballast drop when descending through this altitude (m).
    pub ballast_drop_altitude_m: Decision,
    pub ballast_rate: BallastRate,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Requirements {
    /// Minimum time at float altitude (from float reached until 500 m below it), s.
    pub min_float_s: f64,
    /// The whole trajectory must stay inside.
    pub airspace: AirspaceFile,
    pub max_landing_speed_m_s: f64,
    /// Ballast carried (part of the suspended mass), kg; replaces the scenario's value.
    pub ballast_kg: f64,
    pub max_flight_time_s: f64,
}

/// Where drift is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DriftFrom {
    Launch,
    Point { lat_deg: f64, lon_deg: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    /// Weight on the landing distance from `drift_from`, per km.
    pub drift_weight_per_km: f64,
    /// Weight on the squared landing speed, per (m/s)².
    pub landing_speed_weight: f64,
    pub drift_from: DriftFrom,
}

/// The scenario: a path relative to the mission file, or the scenario itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ScenarioRef {
    Path(String),
    Inline(Box<ScenarioFile>),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    pub scenario: ScenarioRef,
    pub requirements: Requirements,
    pub decisions: Decisions,
    pub objective: Objective,
    /// Dispersions for `zpb montecarlo` (optional; defaults in `montecarlo::Dispersions`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersions: Option<crate::montecarlo::Dispersions>,
    /// Paper values for comparison tables (optional, not used by the planner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperReference>,
}

/// The paper's published result for a mission, for the reproduction tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperReference {
    pub rate_kg_s: f64,
    pub range_km: f64,
    pub max_flight_time_h: f64,
}

/// A validated mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    pub file: MissionFile,
    /// The scenario with the mission's ballast.
    pub scenario: Scenario,
    pub airspace: Airspace,
}

impl Mission {
    pub fn from_path(path: &str) -> Result<Self, ZpbError> {
        let text = read_file(path)?;
        let file: MissionFile = read_json(path, &text, "mission")?;
        let base = Path::new(path).parent().unwrap_or(Path::new("."));
        Self::from_file(path, file, base)
    }

    /// Validates a mission; a scenario path is resolved against `base`.
    pub fn from_file(path: &str, file: MissionFile, base: &Path) -> Result<Self, ZpbError> {
        let fail = |field: &str, value: String, rule: &str| ZpbError::Invalid {
            path: path.into(),
            field: field.into(),
            value,
            rule: rule.into(),
        };
        let (mut scen, scen_base) = match &file.scenario {
            ScenarioRef::Path(p) => {
                let full = base.join(p);
                let text = read_file(&full.to_string_lossy())?;
                let parsed = read_json::<ScenarioFile>(&full.to_string_lossy(), &text, "scenario")?;
                (parsed, full.parent().unwrap_or(base).to_path_buf())
            }
            ScenarioRef::Inline(f) => ((**f).clone(), base.to_path_buf()),
        };
        let r = &file.requirements;
        let pos = |field: &str, v: f64, hi: f64, unit: &str| {
            if v.is_finite() && v > 0.0 && v <= hi {
                Ok(())
            } else {
                Err(fail(field, v.to_string(), &format!("must be in (0, {hi}] {unit}")))
            }
        };
        if !(r.min_float_s.is_finite() && (0.0..=86_400.0).contains(&r.min_float_s)) {
            return Err(fail("requirements.min_float_s", r.min_float_s.to_string(), "must be in [0, 86400] s"));
        }
        pos("requirements.max_landing_speed_m_s", r.max_landing_speed_m_s, 50.0, "m/s")?;
        pos("requirements.max_flight_time_s", r.max_flight_time_s, 30.0 * 86_400.0, "s")?;
        if !(r.ballast_kg.is_finite() && r.ballast_kg >= 0.0 && r.ballast_kg < scen.payload.suspended_mass_kg) {
            return Err(fail(
                "requirements.ballast_kg",
                r.ballast_kg.to_string(),
                &format!("must be in [0, {}) kg (part of the suspended mass)", scen.payload.suspended_mass_kg),
            ));
        }
        let airspace = Airspace::new(&r.airspace).map_err(|e| fail("requirements.airspace", "…".into(), &e))?;
        scen.payload.ballast_kg = r.ballast_kg;
        scen.time_limit_s = scen.time_limit_s.max(r.max_flight_time_s * 1.5);
        let scenario = Scenario::from_file_in(path, scen, &scen_base)?;

        let d = &file.decisions;
        let check = |field: &str, dec: &Decision, lo: f64, hi: f64, unit: &str| -> Result<(), ZpbError> {
            let [a, b] = dec.bounds();
            if !(a.is_finite() && b.is_finite() && a >= lo && b <= hi && a <= b) {
                return Err(fail(
                    field,
                    format!("[{a}, {b}]"),
                    &format!("bounds must be ordered and within [{lo}, {hi}] {unit}"),
                ));
            }
            if dec.is_free() && a == b {
                return Err(fail(
                    field,
                    format!("[{a}, {b}]"),
                    "a free variable needs lower < upper (use `fixed` for one value)",
                ));
            }
            Ok(())
        };
        check("decisions.valve_open_after_float_s", &d.valve_open_after_float_s, 0.0, 86_400.0, "s")?;
        if d.valve_open_after_float_s.bounds()[0] < r.min_float_s {
            return Err(fail(
                "decisions.valve_open_after_float_s",
                format!("{:?}", d.valve_open_after_float_s.bounds()),
                &format!("must not open before the required float of {} s", r.min_float_s),
            ));
        }
        match &d.valve_close {
            ValveClose::AltitudeM(z) => check("decisions.valve_close.altitude_m", z, 0.0, 40_000.0, "m")?,
            ValveClose::DurationS(s) => check("decisions.valve_close.duration_s", s, 1.0, 86_400.0, "s")?,
        }
        check("decisions.ballast_drop_altitude_m", &d.ballast_drop_altitude_m, 0.0, 40_000.0, "m")?;
        let rates = d.ballast_rate.rates();
        let edges = d.ballast_rate.lower_edges_m();
        if rates.is_empty() || rates.len() > 8 {
            return Err(fail("decisions.ballast_rate.rates_kg_s", rates.len().to_string(), "needs 1 to 8 bands"));
        }
        if rates.len() != edges.len() + 1 {
            return Err(fail(
                "decisions.ballast_rate.lower_edges_m",
                edges.len().to_string(),
                &format!(
                    "{} rates need {} lower edges (the last band reaches the ground)",
                    rates.len(),
                    rates.len() - 1
                ),
            ));
        }
        let top = d.ballast_drop_altitude_m.bounds()[0];
        for (k, w) in edges.windows(2).enumerate() {
            if w[1] >= w[0] {
                return Err(fail(
                    &format!("decisions.ballast_rate.lower_edges_m[{}]", k + 1),
                    w[1].to_string(),
                    "edges must decrease downward",
                ));
            }
        }
        if let Some(&e) = edges.first() {
            if e >= top {
                return Err(fail(
                    "decisions.ballast_rate.lower_edges_m[0]",
                    e.to_string(),
                    &format!("must be below the lowest drop altitude {top} m"),
                ));
            }
        }
        if let Some(&e) = edges.last() {
            if e <= scenario.file.ground.elevation_m {
                return Err(fail(
                    "decisions.ballast_rate.lower_edges_m",
                    e.to_string(),
                    "the lowest edge must be above the ground",
                ));
            }
        }
        for (k, rate) in rates.iter().enumerate() {
            check(&format!("decisions.ballast_rate[{k}]"), rate, 0.0, 50.0, "kg/s")?;
        }
        let o = &file.objective;
        for (f, v) in [
            ("objective.drift_weight_per_km", o.drift_weight_per_km),
            ("objective.landing_speed_weight", o.landing_speed_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(fail(f, v.to_string(), "must be a finite weight >= 0"));
            }
        }
        if let DriftFrom::Point { lat_deg, lon_deg } = o.drift_from {
            if !(lat_deg.abs() <= 89.0 && (-180.0..360.0).contains(&lon_deg)) {
                return Err(fail(
                    "objective.drift_from.point",
                    format!("[{lat_deg}, {lon_deg}]"),
                    "latitude must be in [-89, 89], longitude in [-180, 360)",
                ));
            }
        }
        if let Some(d) = &file.dispersions {
            d.validate().map_err(|e| fail("dispersions", "…".into(), &e))?;
        }
        Ok(Self { file, scenario, airspace })
    }

    /// The point drift is measured from, degrees.
    pub fn drift_origin_deg(&self) -> (f64, f64) {
        match self.file.objective.drift_from {
            DriftFrom::Launch => self.scenario.launch_deg(),
            DriftFrom::Point { lat_deg, lon_deg } => (lat_deg, lon_deg),
        }
    }
}
