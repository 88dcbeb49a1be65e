//! zpb's own endpoints, for zero-pressure flights (`POST`, a JSON object body):
//!
//! - `/api/zpb/v1/simulate` — `{"scenario" | "mission", "strategy"?, "launch_time_utc"?,
//!   "helium_mass_kg"?}`: `{"summary"` (the `zpb simulate --json` object)`, "trajectory"` (a point a
//!   minute and the last)`, "warnings"` (the scenario's and the flight's, `{code, message, count}`)`}`, and for a mission also `"requirements"` (each
//!   with its margin) and `"feasible"`;
//! - `/api/zpb/v1/plan` — `{"mission", "launch_time_utc"?, "helium_mass_kg"?}`: the `zpb plan
//!   --json` object;
//! - `/api/zpb/v1/montecarlo` — `{"mission", "strategy"?, "runs"?, "seed"?, "launch_time_utc"?,
//!   "helium_mass_kg"?}`: the `zpb montecarlo --json` report (`runs` 1000 and `seed` 1 by default,
//!   as the CLI; without a strategy the mission is planned first).
//!
//! A scenario, mission or strategy is a name (a file `NAME.json` in the server's `--scenarios` or
//! `--missions` folder; strategies live beside the missions) or the object itself. An object in a
//! body may not name files (`path`, `paths`, `hgt_dir`, a mission's `scenario` path): a request reads
//! only the files of the server's folders. `launch_time_utc` and `helium_mass_kg` replace the
//! scenario's `launch.time_utc` and `initial.helium_mass_kg` (validated as in a file). Unknown fields
//! are refused. Also `GET /api/zpb/v1/status` and `GET /api/zpb/v1/missions[/NAME]` (for the page).

use crate::http::{Request, Response};
use crate::{error, State};
use serde::Deserialize;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use zpb::{Mission, Quiet, Scenario, Strategy, ZpbError};

/// Most Monte Carlo runs one request may ask for (the CLI takes a million; the time limit applies
/// as well).
pub const MAX_RUNS: usize = 10_000;
/// Spacing of the trajectory points of `simulate`, s.
pub const TRAJECTORY_STEP_S: f64 = 60.0;

/// A failed request: 400 with its reason, unless the library failed writing (500).
struct ApiError(u16, String);

impl From<ZpbError> for ApiError {
    fn from(e: ZpbError) -> Self {
        let status = if matches!(e, ZpbError::Write { .. } | ZpbError::Plot { .. }) { 500 } else { 400 };
        ApiError(status, e.chain())
    }
}

/// A result that cannot be written as JSON (never in practice): the server's fault.
impl From<serde_json::Error> for ApiError {
    fn from(e: serde_json::Error) -> Self {
        ApiError(500, format!("the answer could not be written as JSON: {}", zpb::error::chain(&e)))
    }
}

fn bad(why: impl Into<String>) -> ApiError {
    ApiError(400, why.into())
}

/// The body of a `POST`: a JSON object, sent as `application/json` (a browser then asks before it
/// sends one from another site, so that no page can make this server compute).
pub(crate) fn json_body(r: &Request) -> Result<Value, Response> {
    let ct = r.header("content-type").unwrap_or("");
    if !ct.split(';').next().unwrap_or("").trim().eq_ignore_ascii_case("application/json") {
        return Err(error(
            415,
            "RequestException",
            &format!("the body must be JSON sent as Content-Type: application/json (got `{ct}`)"),
        ));
    }
    match serde_json::from_slice::<Value>(&r.body) {
        Ok(v @ Value::Object(_)) => Ok(v),
        Ok(other) => {
            Err(error(400, "RequestException", &format!("the body must be a JSON object, not {}", kind_of(&other))))
        }
        Err(e) => Err(error(400, "RequestException", &format!("the body is not valid JSON: {e}"))),
    }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

pub(crate) fn answer(state: &State, which: &str, body: Value) -> Response {
    let result = match which {
        "simulate" => simulate(state, body),
        "plan" => plan(state, body),
        _ => monte_carlo(state, body),
    };
    match result {
        Ok(v) => Response::json(200, &v),
        Err(ApiError(status, why)) => {
            error(status, if status == 400 { "RequestException" } else { "InternalException" }, &why)
        }
    }
}

fn parse<T: for<'de> Deserialize<'de>>(body: Value, what: &str) -> Result<T, ApiError> {
    serde_json::from_value(body).map_err(|e| bad(format!("the {what} body: {e}")))
}

/// A file `NAME.json` of `dir`: a plain name (letters, digits, `-`, `_`, `.`; not starting with a
/// dot), which must exist.
fn named(dir: &Path, name: &str, what: &str, option: &str) -> Result<PathBuf, ApiError> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !plain {
        return Err(bad(format!(
            "{what} `{name}`: a name is letters, digits, `-`, `_` and `.` (the file NAME.json in {option})"
        )));
    }
    let path = dir.join(format!("{name}.json"));
    if !path.is_file() {
        return Err(bad(format!(
            "{what} `{name}`: there is no {} (names: {})",
            path.display(),
            names_in(dir).join(", ")
        )));
    }
    Ok(path)
}

/// The `.json` names of a folder, sorted.
pub(crate) fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(".json")).map(str::to_string))
                .filter(|n| !n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Refuses an object of a body that names a file.
fn no_files(v: &Value, what: &str, top: bool) -> Result<(), ApiError> {
    if let Value::Object(m) = v {
        for (k, x) in m {
            let names_file =
                matches!(k.as_str(), "path" | "paths" | "hgt_dir") || (top && k == "scenario" && x.is_string());
            if names_file {
                return Err(bad(format!(
                    "the {what} object names a file (`{k}`): a request reads only the server's files; put the file in its folder and give its name"
                )));
            }
            no_files(x, what, false)?;
        }
    } else if let Value::Array(a) = v {
        for x in a {
            no_files(x, what, false)?;
        }
    }
    Ok(())
}

/// A name or an object, as a request gives a scenario, mission or strategy.
fn name_or_object<'a>(v: &'a Value, what: &str) -> Result<Result<&'a str, &'a Value>, ApiError> {
    match v {
        Value::String(s) => Ok(Ok(s)),
        o @ Value::Object(_) => Ok(Err(o)),
        other => Err(bad(format!("`{what}` must be a name (a string) or a {what} object, not {}", kind_of(other)))),
    }
}

fn load_scenario(state: &State, v: &Value) -> Result<Scenario, ApiError> {
    Ok(match name_or_object(v, "scenario")? {
        Ok(name) => {
            let path = named(&state.config.scenarios, name, "scenario", "--scenarios")?;
            Scenario::from_path(&path)?
        }
        Err(obj) => {
            no_files(obj, "scenario", true)?;
            Scenario::from_value_in(obj.clone(), "<request scenario>", &state.config.scenarios)?
        }
    })
}

fn load_mission(state: &State, v: &Value) -> Result<Mission, ApiError> {
    Ok(match name_or_object(v, "mission")? {
        Ok(name) => {
            let path = named(&state.config.missions, name, "mission", "--missions")?;
            Mission::from_path(&path)?
        }
        Err(obj) => {
            no_files(obj, "mission", true)?;
            Mission::from_value_in(obj.clone(), "<request mission>", &state.config.missions)?
        }
    })
}

/// The strategy and its file (as the CLI's `--strategy FILE` echoes it), or uncontrolled.
fn load_strategy(state: &State, v: Option<&Value>) -> Result<Option<(Strategy, Option<String>)>, ApiError> {
    let Some(v) = v else { return Ok(None) };
    Ok(Some(match name_or_object(v, "strategy")? {
        Ok(name) => {
            let path = named(&state.config.missions, name, "strategy", "--missions")?.to_string_lossy().to_string();
            (Strategy::from_path(&path)?, Some(path))
        }
        Err(obj) => (Strategy::from_json_at(&obj.to_string(), Path::new("<request strategy>"))?, None),
    }))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulateBody {
    scenario: Option<Value>,
    mission: Option<Value>,
    strategy: Option<Value>,
    launch_time_utc: Option<String>,
    helium_mass_kg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanBody {
    mission: Value,
    launch_time_utc: Option<String>,
    helium_mass_kg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MonteCarloBody {
    mission: Value,
    strategy: Option<Value>,
    runs: Option<usize>,
    seed: Option<u64>,
    launch_time_utc: Option<String>,
    helium_mass_kg: Option<f64>,
}

/// A mission's requirements as the planning page shows them (the airspace is its boundary, given
/// apart).
fn requirements(r: &zpb::Requirements) -> Value {
    json!({
        "min_float_s": r.min_float_s,
        "max_landing_speed_m_s": r.max_landing_speed_m_s,
        "ballast_kg": r.ballast_kg,
        "max_flight_time_s": r.max_flight_time_s,
    })
}

/// The flight as points a minute apart and its end, each an object.
fn trajectory(flight: &zpb::Flight, scenario: &Scenario) -> Value {
    let t0 = scenario.launch_time();
    let point = |t_s: f64, s: &zpb::FlightState| {
        json!({
            "time_s": t_s,
            "time_utc": t0.plus_seconds(t_s).to_string(),
            "latitude_deg": s.latitude_deg(),
            "longitude_deg": s.longitude_deg(),
            "altitude_m": s.altitude_m,
            "vertical_speed_m_s": s.vertical_speed_m_s,
        })
    };
    let mut next = 0.0;
    let mut out = Vec::new();
    for s in flight.samples.iter().filter(|s| s.t_s < flight.final_time_s) {
        if s.t_s + 1e-9 >= next {
            next = s.t_s + TRAJECTORY_STEP_S;
            out.push(point(s.t_s, &s.state));
        }
    }
    out.push(point(flight.final_time_s, &flight.final_state));
    Value::Array(out)
}

fn simulate(state: &State, body: Value) -> Result<Value, ApiError> {
    let b: SimulateBody = parse(body, "simulate")?;
    let (launch, helium) = (b.launch_time_utc.as_deref(), b.helium_mass_kg);
    let loaded = load_strategy(state, b.strategy.as_ref())?;
    let (strategy, strategy_path) = loaded.unwrap_or((Strategy::None {}, None));
    let label = strategy_path.clone().unwrap_or_default();
    match (&b.scenario, &b.mission) {
        (Some(s), None) => {
            let scenario = load_scenario(state, s)?.with_launch_changes(launch, helium)?;
            strategy.check_for(&label, &scenario)?;
            let (flight, mut summary) = zpb::fly(&scenario, &strategy)?;
            summary.inputs = Some(scenario.inputs_echo(&strategy, strategy_path.as_deref()));
            Ok(json!({
                "summary": summary,
                "trajectory": trajectory(&flight, &scenario),
                "warnings": summary.warnings,
            }))
        }
        (None, Some(m)) => {
            let mission = load_mission(state, m)?.with_launch_changes(launch, helium)?;
            strategy.check_for(&label, mission.scenario())?;
            let mut judged = zpb::fly_mission(&mission, &strategy)?;
            judged.summary.inputs = Some(mission.inputs_echo(&strategy, strategy_path.as_deref()));
            Ok(json!({
                "summary": judged.summary,
                "requirements": judged.requirements,
                "feasible": judged.feasible,
                "trajectory": trajectory(&judged.flight, mission.scenario()),
                "warnings": judged.summary.warnings,
            }))
        }
        _ => Err(bad("give exactly one of `scenario` and `mission`")),
    }
}

fn plan(state: &State, body: Value) -> Result<Value, ApiError> {
    let b: PlanBody = parse(body, "plan")?;
    let mission =
        load_mission(state, &b.mission)?.with_launch_changes(b.launch_time_utc.as_deref(), b.helium_mass_kg)?;
    // As `zpb plan MISSION --json`.
    Ok(if mission.is_robust() {
        let mut r = zpb::plan_robust(&mission, &Quiet)?;
        r.plan.summary.inputs = Some(mission.inputs_echo(&r.plan.strategy, None));
        serde_json::to_value(&r)?
    } else {
        let mut r = zpb::plan(&mission, &Quiet)?;
        r.summary.inputs = Some(mission.inputs_echo(&r.strategy, None));
        serde_json::to_value(&r)?
    })
}

fn monte_carlo(state: &State, body: Value) -> Result<Value, ApiError> {
    let b: MonteCarloBody = parse(body, "montecarlo")?;
    let runs = b.runs.unwrap_or(1000);
    if !(1..=MAX_RUNS).contains(&runs) {
        return Err(bad(format!("runs = {runs}: must be in [1, {MAX_RUNS}] on this server")));
    }
    let mission =
        load_mission(state, &b.mission)?.with_launch_changes(b.launch_time_utc.as_deref(), b.helium_mass_kg)?;
    // As `zpb montecarlo MISSION [--strategy FILE] --runs N --seed S --json`.
    let (strategy, path) = match load_strategy(state, b.strategy.as_ref())? {
        Some((s, p)) => (s, p),
        None if mission.is_robust() => (zpb::plan_robust(&mission, &Quiet)?.plan.strategy, None),
        None => (zpb::plan(&mission, &Quiet)?.strategy, None),
    };
    strategy.check_for(&path.unwrap_or_else(|| mission.source().to_string()), mission.scenario())?;
    let r = zpb::monte_carlo(&mission, &strategy, mission.dispersions(), runs, b.seed.unwrap_or(1), &Quiet)?;
    Ok(serde_json::to_value(&r)?)
}

/// The files of `dir` that are missions (they have requirements; the others are strategies), each
/// `{name, description, robust}`.
fn mission_list(dir: &Path) -> Vec<Value> {
    names_in(dir)
        .into_iter()
        .filter_map(|n| {
            let text = std::fs::read_to_string(dir.join(format!("{n}.json"))).ok()?;
            let v: Value = serde_json::from_str(&text).ok()?;
            v.get("requirements")?;
            Some(json!({"name": n, "description": v.get("description"), "robust": v.get("robust").is_some()}))
        })
        .collect()
}

/// `GET /api/zpb/v1/status`.
pub(crate) fn status(state: &State) -> Response {
    Response::json(
        200,
        &json!({
            "zpb_version": env!("CARGO_PKG_VERSION"),
            "weather": state.weather_source,
            "dataset": crate::tawhiri::rfc3339(state.dataset),
            "workers": state.config.workers,
            "time_limit_s": state.config.time_limit_s,
            "missions": mission_list(&state.config.missions).iter().map(|m| m["name"].clone()).collect::<Vec<_>>(),
            "strategies": names_in(&state.config.missions)
                .into_iter()
                .filter(|n| Strategy::from_path(state.config.missions.join(format!("{n}.json"))).is_ok())
                .collect::<Vec<_>>(),
            "scenarios": names_in(&state.config.scenarios),
        }),
    )
}

/// `GET /api/zpb/v1/missions`: the missions (planning ones: not strategies); `…/missions/NAME`: what
/// the planning page needs of one (launch, helium, airspace, the fixed decisions, land for its
/// offline layer).
pub(crate) fn missions(state: &State, name: &str) -> Response {
    if name.is_empty() {
        return Response::json(200, &json!({ "missions": mission_list(&state.config.missions) }));
    }
    let result = (|| -> Result<Value, ApiError> {
        let m = load_mission(state, &Value::String(name.to_string()))?;
        let s = m.scenario();
        let (lat, lon) = s.launch_deg();
        let d = m.decisions();
        let fixed = |dec: &zpb::Decision| {
            let [lo, hi] = dec.bounds();
            if dec.is_free() {
                json!({"free": [lo, hi]})
            } else {
                json!({"fixed": lo})
            }
        };
        let rates = d.ballast_rate.rates();
        let boundary: Vec<Value> = m.airspace().boundary().iter().map(|&(a, b)| json!([a, b])).collect();
        let land: Vec<Value> = zpb::output::land_near(&[(lat, lon)])
            .iter()
            .map(|ring| Value::Array(ring.iter().map(|&(lo, la)| json!([la, lo])).collect()))
            .collect();
        Ok(json!({
            "name": m.name(),
            "description": m.description(),
            "robust": m.is_robust(),
            "launch": {"latitude_deg": lat, "longitude_deg": lon, "time_utc": s.launch_time().to_rfc3339_exact()},
            "helium_mass_kg": s.helium_mass_kg(),
            "requirements": requirements(m.requirements()),
            "airspace": boundary,
            "decisions": {
                "valve_open_after_float_s": fixed(&d.valve_open_after_float_s),
                "ballast_drop_altitude_m": fixed(&d.ballast_drop_altitude_m),
                "ballast_rate_kg_s": rates.first().map(fixed),
            },
            "land": land,
        }))
    })();
    match result {
        Ok(v) => Response::json(200, &v),
        Err(ApiError(status, why)) => error(if status == 400 { 404 } else { status }, "NotFoundException", &why),
    }
}
