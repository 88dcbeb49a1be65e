//! Mission files: a scenario, the operators' requirements, and which control decisions are free.

use crate::config::dispersions::Dispersions;
use crate::config::planner_settings::{PlannerFile, PlannerSettings};
use crate::config::scenario::Scenario;
use crate::config::scenario_file::ScenarioFile;
use crate::config::validate::{read_file, read_json, read_json_value, Interval, Validator, JSON_TEXT};
use crate::control::strategy::{ClosedLoop, Strategy};
use crate::environment::airspace::{Airspace, AirspaceFile};
use crate::error::{JsonError, ZpbError};
use crate::paper::PaperMission;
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
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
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
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Decisions {
    /// Valve opening, seconds after float is reached.
    pub valve_open_after_float_s: Decision,
    pub valve_close: ValveClose,
    /// Start of the ballast drop when descending through this altitude (m).
    pub ballast_drop_altitude_m: Decision,
    pub ballast_rate: BallastRate,
}

/// A mission's requirements as its file gives them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct RequirementsFile {
    pub min_float_s: f64,
    pub airspace: AirspaceFile,
    pub max_landing_speed_m_s: f64,
    pub ballast_kg: f64,
    pub max_flight_time_s: f64,
    /// Where a flight may touch down (issue 20): `land` makes a water landing (sea or lake, by
    /// Natural Earth 1:50m) a missed requirement of every flight. Absent: `any`, no constraint.
    #[serde(default, skip_serializing_if = "LandingSurfaceRule::is_any")]
    pub landing_surface: LandingSurfaceRule,
    /// Largest fraction of a Monte Carlo's (or a robust plan's validation) runs allowed to land in
    /// water (optional: absent, none is judged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_water_probability: Option<f64>,
}

/// A mission's requirements, validated.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Requirements {
    /// Minimum time at float altitude (from float reached until 500 m below it), s.
    pub min_float_s: f64,
    /// The whole trajectory must stay inside.
    pub airspace: Airspace,
    pub max_landing_speed_m_s: f64,
    /// Ballast carried (part of the suspended mass), kg; replaces the scenario's value.
    pub ballast_kg: f64,
    pub max_flight_time_s: f64,
    /// Where a flight may touch down: `land` makes a water landing a missed requirement.
    pub landing_surface: LandingSurfaceRule,
    /// Largest fraction of a Monte Carlo's (or a robust validation's) runs allowed to land in water.
    pub max_water_probability: Option<f64>,
}

/// Where a flight may touch down.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandingSurfaceRule {
    /// Land or water.
    #[default]
    Any,
    /// Land only (not the sea, not a lake).
    Land,
}

impl LandingSurfaceRule {
    fn is_any(&self) -> bool {
        *self == LandingSurfaceRule::Any
    }
}

/// Where drift is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriftFrom {
    Launch,
    Point { lat_deg: f64, lon_deg: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Objective {
    /// Weight on the landing distance from `drift_from`, per km.
    pub drift_weight_per_km: f64,
    /// Weight on the squared landing speed, per (m/s)².
    pub landing_speed_weight: f64,
    pub drift_from: DriftFrom,
}

/// The scenario: a path relative to the mission file, or the scenario itself (an object, read as a
/// scenario file once the mission has been read, so that its own errors are kept).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ScenarioRef {
    Path(String),
    Inline(serde_json::Value),
}

impl<'de> Deserialize<'de> for ScenarioRef {
    /// A string is a path, an object an inline scenario; anything else is named as such.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        match serde_json::Value::deserialize(d)? {
            serde_json::Value::String(p) => Ok(ScenarioRef::Path(p)),
            v @ serde_json::Value::Object(_) => Ok(ScenarioRef::Inline(v)),
            other => Err(D::Error::custom(format_args!(
                "`scenario` must be a path (a string) or a scenario object, not `{other}`"
            ))),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct MissionFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    pub scenario: ScenarioRef,
    pub requirements: RequirementsFile,
    pub decisions: Decisions,
    pub objective: Objective,
    /// Dispersions for `zpb montecarlo` (optional; defaults in [`Dispersions`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersions: Option<Dispersions>,
    /// The paper's Table 2 mission this file reproduces (for comparison tables; not used by the
    /// planner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_mission: Option<PaperMission>,
    /// A robust (closed-loop, chance-constrained) plan instead of the open-loop one (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<Robust>,
    /// The planners' numerical settings (optional; the defaults of [`PlannerSettings`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerFile>,
}

/// A robust mission: a closed-loop controller whose parameters the planner chooses so that the
/// requirements hold with the stated probabilities over the dispersions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Robust {
    /// The controller: its sensing and actuators are the hardware's; `free` names what is chosen.
    pub controller: ClosedLoop,
    pub free: RobustFree,
    pub chance: ChanceRequirements,
    /// Dispersed samples the planner optimises over (the same samples for every candidate).
    pub samples: usize,
    /// Monte Carlo seed of the planner's samples.
    pub sample_seed: u64,
    /// The out-of-sample check of the plan: a fresh Monte Carlo on another seed.
    pub validation: ValidationSpec,
}

/// The controller parameters the robust planner may choose (each fixed or free).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct RobustFree {
    pub kp_kg_s_per_m_s: Decision,
    pub ki_kg_s_per_m: Decision,
    pub dead_band_m_s: Decision,
    /// Target descent speed at the lowest reference row (touchdown), m/s.
    pub touchdown_speed_m_s: Decision,
    /// Multiplies the reference's speeds above the lowest row's (the shape of the profile kept).
    pub reference_scale: Decision,
    /// Opening of the controller's first valve action, seconds after float (optional: left out, the
    /// controller's own trigger is kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub valve_open_after_float_s: Option<Decision>,
    /// Altitude of the controller's `ballast_start` trigger, where the ballast law starts (the drop
    /// altitude), m: above sea level for `descending_through_m`, above the ground for
    /// `descending_through_above_ground_m` (optional: left out, the controller's own is kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law_start_altitude_m: Option<Decision>,
}

/// A requirement with the probability it must hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Chance {
    /// The limit or margin (unit in the field name of its use).
    pub value: f64,
    /// Smallest fraction of runs in which it must hold.
    pub probability: f64,
}

/// Probabilistic requirements. A run succeeds when it meets every deterministic requirement of
/// `requirements` and every margin below; the mission needs P(success) ≥ `success_probability`,
/// and each entry its own probability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ChanceRequirements {
    pub success_probability: f64,
    /// Touchdown speed limit, m/s.
    pub touchdown_speed_m_s: Chance,
    /// Largest probability of climbing back after the ballast drop (or not landing).
    pub max_reascent_probability: f64,
    /// Clearance from the airspace boundary over the whole trajectory, km.
    pub airspace_margin_km: Chance,
    /// Ballast left at touchdown, kg.
    pub ballast_reserve_kg: Chance,
    /// Time to spare before `max_flight_time_s`, s.
    pub flight_time_margin_s: Chance,
}

/// The validation Monte Carlo.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ValidationSpec {
    pub runs: usize,
    pub seed: u64,
}

/// A validated mission: a scenario (carrying the mission's ballast), the operators' requirements,
/// which control decisions are free, the objective, the dispersions for Monte Carlo, optionally a
/// robust (closed-loop) problem, and the planners' settings. Built from a file
/// ([`Mission::from_path`]), JSON text or a JSON value.
///
/// ```
/// let mission = zpb::Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json"))?;
/// assert_eq!(mission.name(), "mission-a");
/// assert_eq!(mission.scenario().ballast_kg(), 1500.0);
/// assert!(!mission.is_robust());
/// # Ok::<(), zpb::ZpbError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    name: String,
    description: Option<String>,
    /// Where the file came from (for messages).
    pub(crate) path: String,
    /// The scenario with the mission's ballast (and its time limit raised to judge a plan that
    /// overruns the mission's).
    pub(crate) scenario: Scenario,
    /// The scenario's own file, when the mission names one (else the scenario is the mission's).
    scenario_file: Option<String>,
    pub(crate) requirements: Requirements,
    pub(crate) decisions: Decisions,
    pub(crate) objective: Objective,
    dispersions: Dispersions,
    /// The paper's Table 2 mission this file reproduces (for comparison tables; not used by the
    /// planner).
    pub(crate) paper_mission: Option<PaperMission>,
    pub(crate) robust: Option<Robust>,
    planner: PlannerSettings,
}

/// The dispersions against the mission's scenario: the helium dispersion within
/// [`MAX_HELIUM_SD_FRACTION`] of the fill, and every delayed launch's flight (up to
/// [`LAUNCH_DELAY_SIGMAS`] σ late) within the times RFC 3339 can write.
fn check_dispersions_for(v: &Validator<'_>, d: &Dispersions, scenario: &Scenario) -> Result<(), ZpbError> {
    use crate::config::dispersions::{LAUNCH_DELAY_SIGMAS, MAX_HELIUM_SD_FRACTION};
    use crate::environment::time::UtcInstant;
    let helium = scenario.setup.initial.helium_mass_kg;
    if d.helium_mass_sd_kg > MAX_HELIUM_SD_FRACTION * helium {
        return Err(v.fail(
            "dispersions.helium_mass_sd_kg",
            d.helium_mass_sd_kg,
            format!(
                "must be at most {} % of initial.helium_mass_kg ({} kg); beyond it draws leave the envelope's capacity or the lift",
                100.0 * MAX_HELIUM_SD_FRACTION,
                MAX_HELIUM_SD_FRACTION * helium
            ),
        ));
    }
    let env = &scenario.setup.environment;
    if d.wind_for(scenario.ensemble().is_some()) == crate::config::dispersions::WindDispersion::LeadTime {
        let run_known = matches!(&env.wind, crate::environment::Wind::Gfs(f) if f.latest_run_unix_s().is_some());
        if !run_known {
            return Err(v.fail(
                "dispersions.wind",
                "\"lead_time\"",
                "the wind's error grows from its forecast's run: the scenario's wind must be a forecast whose GRIB2 files give the run (`kind` `gfs` or `ensemble`)",
            ));
        }
    }
    let latest_delay_s = LAUNCH_DELAY_SIGMAS * d.launch_delay_sd_s;
    let end = env.launch_time.plus_seconds(latest_delay_s + scenario.setup.time_limit_s);
    if end > UtcInstant::LATEST {
        return Err(v.fail(
            "dispersions.launch_delay_sd_s",
            d.launch_delay_sd_s,
            format!(
                "a launch {latest_delay_s} s late ({LAUNCH_DELAY_SIGMAS} σ) would fly until {end} (time_limit_s {} s), past {}, the last time RFC 3339 can write",
                scenario.setup.time_limit_s,
                UtcInstant::LATEST
            ),
        ));
    }
    Ok(())
}

impl Mission {
    /// Reads and validates a mission file; a scenario it names by path is found relative to its
    /// folder.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ZpbError> {
        let path = path.as_ref();
        Self::from_json_at(&read_file(path)?, path)
    }

    /// Parses and validates mission JSON text as if it were the file `path`: messages name that
    /// file and a scenario path is relative to its folder.
    pub fn from_json_at(text: &str, path: &Path) -> Result<Self, ZpbError> {
        let name = path.display().to_string();
        let file: MissionFile = read_json(&name, text, "mission")?;
        Self::from_file(&name, file, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses and validates mission JSON text; a scenario path is relative to the working folder.
    pub fn from_json(text: &str) -> Result<Self, ZpbError> {
        Self::from_file(JSON_TEXT, read_json(JSON_TEXT, text, "mission")?, Path::new(""))
    }

    /// Validates a mission given as a JSON value; a scenario path is relative to the working folder.
    pub fn from_value(value: serde_json::Value) -> Result<Self, ZpbError> {
        Self::from_file(JSON_TEXT, read_json_value(JSON_TEXT, value, "mission")?, Path::new(""))
    }

    /// Validates a mission given as a JSON value that `name` names in messages (e.g. a request of
    /// a server); a scenario path is relative to `base`.
    pub fn from_value_in(value: serde_json::Value, name: &str, base: &Path) -> Result<Self, ZpbError> {
        Self::from_file(name, read_json_value(name, value, "mission")?, base)
    }

    /// Validates a mission; a scenario path is resolved against `base`.
    pub(crate) fn from_file(path: &str, file: MissionFile, base: &Path) -> Result<Self, ZpbError> {
        let v = Validator { path };
        let (mut scen, scen_base, scenario_file) = match file.scenario {
            ScenarioRef::Path(p) => {
                let full = base.join(&p);
                let name = full.display().to_string();
                let parsed = read_json::<ScenarioFile>(&name, &read_file(&full)?, "scenario")?;
                (parsed, full.parent().unwrap_or(base).to_path_buf(), Some(name))
            }
            ScenarioRef::Inline(value) => {
                let parsed = serde_json::from_value::<ScenarioFile>(value).map_err(|e| ZpbError::Json {
                    path: path.to_string(),
                    what: "mission",
                    source: JsonError::InlineScenario(Box::new(JsonError::Syntax(e))),
                })?;
                (parsed, base.to_path_buf(), None)
            }
        };
        let r = &file.requirements;
        check_requirements(&v, r, scen.payload.suspended_mass_kg)?;
        let airspace = Airspace::new(&r.airspace).map_err(|e| v.unusable("requirements.airspace", "…", e))?;
        let requirements = Requirements {
            min_float_s: r.min_float_s,
            airspace,
            max_landing_speed_m_s: r.max_landing_speed_m_s,
            ballast_kg: r.ballast_kg,
            max_flight_time_s: r.max_flight_time_s,
            landing_surface: r.landing_surface,
            max_water_probability: r.max_water_probability,
        };
        scen.payload.ballast_kg = requirements.ballast_kg;
        let given_limit_s = scen.time_limit_s;
        scen.time_limit_s = scen.time_limit_s.max(requirements.max_flight_time_s * 1.5);
        let mut scenario = Scenario::from_file_in(path, scen, &scen_base)?;
        if scenario.time_limit_s() > given_limit_s {
            scenario.add_warning(crate::warning::Warning::new(
                crate::warning::WarningCode::TimeLimitRaised,
                format!(
                    "the scenario's time_limit_s is raised from {given_limit_s} s to {} s (1.5 × requirements.max_flight_time_s) so that a plan that overruns the limit can still be judged",
                    scenario.time_limit_s()
                ),
            ));
        }
        check_decisions(&v, &file.decisions, &requirements, scenario.setup.environment.ground.elevation_m)?;
        check_objective(&v, &file.objective)?;
        let dispersions = file.dispersions.unwrap_or_default();
        dispersions.validate(path)?;
        check_dispersions_for(&v, &dispersions, &scenario)?;
        let ensemble = scenario.ensemble().is_some();
        if ensemble && dispersions.wind.is_none() && dispersions.fixed_wind_changed() {
            scenario.add_warning(crate::warning::Warning::new(
                crate::warning::WarningCode::GenericWindDispersionOff,
                "the weather is an ensemble, so the generic wind dispersions are off by default (the members carry the forecast's uncertainty): the mission's wind_speed_scale_sd, wind_direction_sd_deg and wind_band_* are not drawn; set `dispersions.wind` to `fixed` to draw them on top of the members",
            ));
        }
        // As the runs draw them: the wind dispersion resolved for the scenario.
        let dispersions = dispersions.for_scenario(ensemble);
        if let Some(rb) = &file.robust {
            check_robust(&v, rb, &requirements, scenario.setup.environment.ground.elevation_m)?;
            Strategy::ClosedLoop(rb.controller.clone()).validate_as(path, "robust.controller.")?;
            Strategy::ClosedLoop(rb.controller.clone()).check_for(path, &scenario)?;
        }
        let planner = file.planner.as_ref().map(PlannerSettings::from_file).unwrap_or_default();
        planner.validate(path)?;
        Ok(Self {
            name: file.name,
            description: file.description,
            path: path.to_string(),
            scenario,
            scenario_file,
            requirements,
            decisions: file.decisions,
            objective: file.objective,
            dispersions,
            paper_mission: file.paper_mission,
            robust: file.robust,
            planner,
        })
    }

    /// The mission's `name`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The mission's `description`, if it has one.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// The mission's decisions: what is fixed and what the planner chooses within which bounds.
    pub fn decisions(&self) -> &Decisions {
        &self.decisions
    }

    /// Where the mission came from: its file or `<JSON text>`.
    pub fn source(&self) -> &str {
        &self.path
    }

    /// The scenario the mission flies (with the mission's ballast).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The airspace the whole trajectory must stay inside.
    pub fn airspace(&self) -> &Airspace {
        &self.requirements.airspace
    }

    /// The requirements a flight of this mission is judged on.
    pub fn requirements(&self) -> &Requirements {
        &self.requirements
    }

    /// The mission's dispersions as its runs draw them: the documented defaults where the file gives
    /// none, and the wind dispersion resolved for the scenario (`none` by default for an ensemble).
    pub fn dispersions(&self) -> &Dispersions {
        &self.dispersions
    }

    /// Checks dispersions `d` against this mission's scenario as the mission file's own are checked
    /// (the helium dispersion against the fill, the latest launch, a lead-time wind error only for a
    /// forecast that gives its run), for dispersions given beside the mission.
    pub(crate) fn check_dispersions(&self, d: &Dispersions) -> Result<(), ZpbError> {
        check_dispersions_for(&Validator { path: &self.path }, d, &self.scenario)
    }

    /// Whether the mission has a `robust` block (a closed-loop, chance-constrained plan; see
    /// [`crate::plan_robust`]).
    pub fn is_robust(&self) -> bool {
        self.robust.is_some()
    }

    /// The planners' settings: the mission file's `planner` block over the defaults.
    pub fn planner_settings(&self) -> &PlannerSettings {
        &self.planner
    }

    /// The same mission planned with other settings (validated).
    pub fn with_planner_settings(&self, settings: PlannerSettings) -> Result<Self, ZpbError> {
        settings.validate(&self.path)?;
        Ok(Self { planner: settings, ..self.clone() })
    }

    /// The same mission with its scenario launched at `time` (validated as the scenario's own
    /// launch time).
    pub(crate) fn launched_at(&self, time: crate::environment::time::UtcInstant) -> Result<Self, ZpbError> {
        Ok(self.with_scenario(self.scenario.with_launch_time(time)?))
    }

    /// The same mission flying `scenario` instead (a variant of its own, for studies).
    pub(crate) fn with_scenario(&self, scenario: Scenario) -> Self {
        Self { scenario, ..self.clone() }
    }

    /// The echo of the inputs for a summary of a flight of this mission's scenario under `strategy`
    /// (from `strategy_path`, if it came from a file).
    pub fn inputs_echo(&self, strategy: &Strategy, strategy_path: Option<&str>) -> crate::sim::summary::Inputs {
        let mut i = self.scenario.inputs_echo(strategy, strategy_path);
        i.mission_path = Some(self.path.clone());
        // A scenario named by path: that file (relative to the mission's folder); inline: the mission.
        if let Some(p) = &self.scenario_file {
            i.scenario_path = p.clone();
        }
        i
    }

    /// The point drift is measured from, degrees.
    pub(crate) fn drift_origin_deg(&self) -> (f64, f64) {
        match self.objective.drift_from {
            DriftFrom::Launch => self.scenario.launch_deg(),
            DriftFrom::Point { lat_deg, lon_deg } => (lat_deg, lon_deg),
        }
    }

    /// The mission with its scenario's launch time and initial helium changed where given (see
    /// [`Scenario::with_launch_changes`]); requirements, decisions and objective are kept.
    pub fn with_launch_changes(
        &self,
        launch_time_utc: Option<&str>,
        helium_mass_kg: Option<f64>,
    ) -> Result<Self, ZpbError> {
        Ok(self.with_scenario(self.scenario.with_launch_changes(launch_time_utc, helium_mass_kg)?))
    }
}

fn check_requirements(v: &Validator<'_>, r: &RequirementsFile, suspended_mass_kg: f64) -> Result<(), ZpbError> {
    v.range("requirements.min_float_s", r.min_float_s, Interval::closed(0.0, 86_400.0), "s")?;
    v.positive("requirements.max_landing_speed_m_s", r.max_landing_speed_m_s, 50.0, "m/s")?;
    v.positive("requirements.max_flight_time_s", r.max_flight_time_s, 30.0 * 86_400.0, "s")?;
    v.range(
        "requirements.ballast_kg",
        r.ballast_kg,
        Interval::right_open(0.0, suspended_mass_kg),
        "kg (part of the suspended mass)",
    )?;
    if let Some(p) = r.max_water_probability {
        v.range("requirements.max_water_probability", p, Interval::closed(0.0, 1.0), "")?;
    }
    Ok(())
}

/// The highest drop altitude (valve close, ballast start, law start) a mission may give, m.
const MAX_DROP_ALTITUDE_M: f64 = 40_000.0;

/// A decision's bounds must be ordered and inside [lo, hi]; a free one needs room.
fn check_decision(
    v: &Validator<'_>,
    field: &str,
    dec: &Decision,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), ZpbError> {
    let [a, b] = dec.bounds();
    if !(a.is_finite() && b.is_finite() && a >= lo && b <= hi && a <= b) {
        return Err(v.fail(
            field,
            format!("[{a}, {b}]"),
            format!("bounds must be ordered and within [{lo}, {hi}] {unit}"),
        ));
    }
    if dec.is_free() && a == b {
        return Err(v.fail(
            field,
            format!("[{a}, {b}]"),
            "a free variable needs lower < upper (use `fixed` for one value)",
        ));
    }
    Ok(())
}

fn check_decisions(v: &Validator<'_>, d: &Decisions, r: &Requirements, ground_m: f64) -> Result<(), ZpbError> {
    check_decision(v, "decisions.valve_open_after_float_s", &d.valve_open_after_float_s, 0.0, 86_400.0, "s")?;
    if d.valve_open_after_float_s.bounds()[0] < r.min_float_s {
        return Err(v.fail(
            "decisions.valve_open_after_float_s",
            format!("{:?}", d.valve_open_after_float_s.bounds()),
            format!("must not open before the required float of {} s", r.min_float_s),
        ));
    }
    match &d.valve_close {
        ValveClose::AltitudeM(z) => {
            check_decision(v, "decisions.valve_close.altitude_m", z, 0.0, MAX_DROP_ALTITUDE_M, "m")?
        }
        ValveClose::DurationS(s) => check_decision(v, "decisions.valve_close.duration_s", s, 1.0, 86_400.0, "s")?,
    }
    check_decision(v, "decisions.ballast_drop_altitude_m", &d.ballast_drop_altitude_m, 0.0, MAX_DROP_ALTITUDE_M, "m")?;
    let rates = d.ballast_rate.rates();
    let edges = d.ballast_rate.lower_edges_m();
    if rates.is_empty() || rates.len() > 8 {
        return Err(v.fail("decisions.ballast_rate.rates_kg_s", rates.len(), "needs 1 to 8 bands"));
    }
    if rates.len() != edges.len() + 1 {
        return Err(v.fail(
            "decisions.ballast_rate.lower_edges_m",
            edges.len(),
            format!("{} rates need {} lower edges (the last band reaches the ground)", rates.len(), rates.len() - 1),
        ));
    }
    let top = d.ballast_drop_altitude_m.bounds()[0];
    for (k, w) in edges.windows(2).enumerate() {
        if w[1] >= w[0] {
            return Err(v.fail(
                &format!("decisions.ballast_rate.lower_edges_m[{}]", k + 1),
                w[1],
                "edges must decrease downward",
            ));
        }
    }
    if let Some(&e) = edges.first() {
        if e >= top {
            return Err(v.fail(
                "decisions.ballast_rate.lower_edges_m[0]",
                e,
                format!("must be below the lowest drop altitude {top} m"),
            ));
        }
    }
    if let Some(&e) = edges.last() {
        if e <= ground_m {
            return Err(v.fail("decisions.ballast_rate.lower_edges_m", e, "the lowest edge must be above the ground"));
        }
    }
    for (k, rate) in rates.iter().enumerate() {
        check_decision(v, &format!("decisions.ballast_rate[{k}]"), rate, 0.0, 50.0, "kg/s")?;
    }
    Ok(())
}

fn check_objective(v: &Validator<'_>, o: &Objective) -> Result<(), ZpbError> {
    for (f, w) in [
        ("objective.drift_weight_per_km", o.drift_weight_per_km),
        ("objective.landing_speed_weight", o.landing_speed_weight),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            return Err(v.fail(f, w, "must be a finite weight >= 0"));
        }
    }
    if let DriftFrom::Point { lat_deg, lon_deg } = o.drift_from {
        if !(lat_deg.abs() <= 89.0 && (-180.0..360.0).contains(&lon_deg)) {
            return Err(v.fail(
                "objective.drift_from.point",
                format!("[{lat_deg}, {lon_deg}]"),
                "latitude must be in [-89, 89], longitude in [-180, 360)",
            ));
        }
    }
    Ok(())
}

fn check_robust(v: &Validator<'_>, rb: &Robust, r: &Requirements, ground_m: f64) -> Result<(), ZpbError> {
    let f = &rb.free;
    check_decision(v, "robust.free.kp_kg_s_per_m_s", &f.kp_kg_s_per_m_s, 0.0, 1000.0, "(kg/s)/(m/s)")?;
    check_decision(v, "robust.free.ki_kg_s_per_m", &f.ki_kg_s_per_m, 0.0, 1000.0, "(kg/s)/m")?;
    check_decision(v, "robust.free.dead_band_m_s", &f.dead_band_m_s, 0.0, 10.0, "m/s")?;
    check_decision(v, "robust.free.touchdown_speed_m_s", &f.touchdown_speed_m_s, 0.0, 20.0, "m/s")?;
    check_decision(v, "robust.free.reference_scale", &f.reference_scale, 0.01, 10.0, "")?;
    if let Some(d) = &f.valve_open_after_float_s {
        check_decision(
            v,
            "robust.free.valve_open_after_float_s",
            d,
            r.min_float_s,
            86_400.0,
            "s (not before min_float_s)",
        )?;
        if !matches!(
            rb.controller.valve.first().map(|a| a.open),
            Some(crate::control::strategy::Trigger::AfterFloat(_))
        ) {
            return Err(v.fail(
                "robust.free.valve_open_after_float_s",
                "…",
                "needs the controller's first valve action to open on `after_float_s`",
            ));
        }
    }
    if let Some(d) = &f.law_start_altitude_m {
        check_law_start(v, d, &rb.controller, ground_m)?;
    }
    let c = &rb.chance;
    let p = Interval::left_open(0.0, 1.0);
    v.range("robust.chance.success_probability", c.success_probability, p, "")?;
    v.range("robust.chance.max_reascent_probability", c.max_reascent_probability, Interval::closed(0.0, 1.0), "")?;
    v.positive("robust.chance.touchdown_speed_m_s.value", c.touchdown_speed_m_s.value, 50.0, "m/s")?;
    v.range("robust.chance.airspace_margin_km.value", c.airspace_margin_km.value, Interval::closed(0.0, 1000.0), "km")?;
    v.range(
        "robust.chance.ballast_reserve_kg.value",
        c.ballast_reserve_kg.value,
        Interval::right_open(0.0, r.ballast_kg.max(f64::MIN_POSITIVE)),
        "kg (less than the ballast carried)",
    )?;
    v.range(
        "robust.chance.flight_time_margin_s.value",
        c.flight_time_margin_s.value,
        Interval::right_open(0.0, r.max_flight_time_s),
        "s (less than max_flight_time_s)",
    )?;
    for (name, ch) in [
        ("touchdown_speed_m_s", c.touchdown_speed_m_s),
        ("airspace_margin_km", c.airspace_margin_km),
        ("ballast_reserve_kg", c.ballast_reserve_kg),
        ("flight_time_margin_s", c.flight_time_margin_s),
    ] {
        v.range(&format!("robust.chance.{name}.probability"), ch.probability, p, "")?;
    }
    v.range("robust.samples", rb.samples as f64, Interval::closed(4.0, 4096.0), "dispersed samples")?;
    v.range("robust.validation.runs", rb.validation.runs as f64, Interval::closed(100.0, 1.0e6), "runs")?;
    if rb.validation.seed == rb.sample_seed {
        return Err(v.fail(
            "robust.validation.seed",
            rb.validation.seed,
            "must differ from robust.sample_seed (the validation is out of sample)",
        ));
    }
    if rb.controller.sensing.latency_s >= r.max_flight_time_s {
        return Err(v.fail(
            "robust.controller.sensing.latency_s",
            rb.controller.sensing.latency_s,
            format!("must be shorter than max_flight_time_s = {} s", r.max_flight_time_s),
        ));
    }
    Ok(())
}

/// `robust.free.law_start_altitude_m`: the controller's law must start on an altitude trigger, and
/// the bounds must lie above the ground (the scenario's ground elevation for an altitude above sea
/// level) and at most [`MAX_DROP_ALTITUDE_M`]. That they lie below the float is checked by the planner,
/// which flies the nominal flight (`analysis::robust`).
fn check_law_start(v: &Validator<'_>, d: &Decision, controller: &ClosedLoop, ground_m: f64) -> Result<(), ZpbError> {
    const FIELD: &str = "robust.free.law_start_altitude_m";
    let [a, b] = d.bounds();
    let Some(trigger) = controller.ballast_start.altitude() else {
        return Err(v.fail(
            FIELD,
            format!("[{a}, {b}]"),
            "needs the controller's `ballast_start` to be an altitude trigger (`descending_through_m` or `descending_through_above_ground_m`)",
        ));
    };
    let (lo, unit) =
        if trigger.above_ground { (0.0, "m above the ground") } else { (ground_m, "m (above the ground elevation)") };
    check_decision(v, FIELD, d, lo, MAX_DROP_ALTITUDE_M, unit)?;
    if a <= lo {
        return Err(v.fail(
            FIELD,
            format!("[{a}, {b}]"),
            format!("the law must start above the ground: bounds within ({lo}, {MAX_DROP_ALTITUDE_M}] {unit}"),
        ));
    }
    Ok(())
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(
    BallastRate => "decisions.ballast_rate",
    Decisions => "decisions",
    RequirementsFile => "requirements",
    DriftFrom => "objective.drift_from",
    Objective => "objective",
    MissionFile => "mission",
    Robust => "robust",
    RobustFree => "robust.free",
    Chance => "robust.chance.*",
    ChanceRequirements => "robust.chance",
    ValidationSpec => "robust.validation",
);
