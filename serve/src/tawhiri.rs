//! The tawhiri API v1 (`GET /api/v1/`), as tawhiri's `docs/api.rst` and `tawhiri/api.py` define it
//! (github.com/cuspaceflight/tawhiri; `format` as SondeHub's tawhiri adds it, projecthorus/tawhiri):
//!
//! - parameters `profile` (`standard_profile` default, `float_profile`), `dataset`,
//!   `launch_latitude`, `launch_longitude` (0–360 as tawhiri takes it; −180–0 too),
//!   `launch_datetime`, `launch_altitude`, `format` (`json` default, `csv`, `kml`); the standard
//!   profile's `ascent_rate`, `burst_altitude`, `descent_rate`; the float profile's `ascent_rate`,
//!   `float_altitude`, `stop_datetime`;
//! - the answer `{"request", "prediction", "metadata", "warnings"}`: the request echoed with the
//!   optional values filled in (`launch_altitude`, `dataset`, `version: 1`), the stages `ascent` and
//!   `descent` (or `float`) each with its `trajectory` of `{altitude, datetime, latitude,
//!   longitude}` (longitudes in [0, 360) as tawhiri's solver keeps them), `metadata` with
//!   `start_datetime` and `complete_datetime`, `warnings` as `{name: {count, description}}`;
//! - errors `{"error": {"type", "description"}, "metadata"}` with tawhiri's types and statuses:
//!   `RequestException` 400, `InvalidDatasetException` 404, `NotYetImplementedException` 501.
//!
//! Where zpb departs from tawhiri (docs/serve.md lists them): the dataset is the configured weather
//! (one; a `dataset` naming another time is a 404), parameters outside physical ranges are refused
//! with the range (tawhiri takes any positive rate; SondeHub clips rates below 0.2 m/s), an unknown
//! parameter or `format` is a 400 (tawhiri ignores the one and fails the other with a 500), and
//! parameters of the other profile are ignored with a warning. The profiles themselves:
//! [`zpb::predict_profile`].

use crate::http::Response;
use crate::State;
use serde_json::{json, Map, Value};
use zpb::{KinematicProfile as Profile, Launch, Prediction, ProfileRequest, UtcInstant};

/// tawhiri's API version.
pub const API_VERSION: u32 = 1;

/// Every parameter the API knows.
const PARAMETERS: [&str; 12] = [
    "profile",
    "dataset",
    "launch_latitude",
    "launch_longitude",
    "launch_datetime",
    "launch_altitude",
    "format",
    "ascent_rate",
    "burst_altitude",
    "descent_rate",
    "float_altitude",
    "stop_datetime",
];
/// The parameters of each profile beyond the common ones.
const STANDARD: [&str; 3] = ["ascent_rate", "burst_altitude", "descent_rate"];
const FLOAT: [&str; 3] = ["ascent_rate", "float_altitude", "stop_datetime"];

/// RFC 3339 text as tawhiri writes it (`strict_rfc3339.timestamp_to_rfc3339_utcoffset`): whole
/// seconds plain, fractions only when there are some (here to the microsecond).
pub fn rfc3339(t: UtcInstant) -> String {
    let s = t.format(6);
    let trimmed = s.trim_end_matches('Z').trim_end_matches('0').trim_end_matches('.');
    format!("{trimmed}Z")
}

/// A longitude in [0, 360), as tawhiri's solver keeps them.
fn lon360(lon_deg: f64) -> f64 {
    let l = lon_deg.rem_euclid(360.0);
    if l >= 360.0 {
        0.0
    } else {
        l
    }
}

/// A tawhiri error: its type, status and description.
struct ApiError {
    status: u16,
    kind: &'static str,
    description: String,
}

fn request_error(description: String) -> ApiError {
    ApiError { status: 400, kind: "RequestException", description }
}

/// The query's parameters by name, each given once and known.
struct Params<'a> {
    pairs: &'a [(String, String)],
}

impl Params<'_> {
    fn raw(&self, name: &str) -> Option<&str> {
        self.pairs.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }

    fn required(&self, name: &str) -> Result<&str, ApiError> {
        self.raw(name).ok_or_else(|| request_error(format!("Parameter '{name}' not provided in request.")))
    }

    fn number(&self, name: &str, text: &str) -> Result<f64, ApiError> {
        match text.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(request_error(format!("Unable to parse parameter '{name}': {text} (a number is expected)."))),
        }
    }

    fn required_number(&self, name: &str) -> Result<f64, ApiError> {
        let text = self.required(name)?;
        self.number(name, text)
    }

    fn time(&self, name: &str, text: &str) -> Result<UtcInstant, ApiError> {
        UtcInstant::parse(text.trim())
            .map_err(|e| request_error(format!("Unable to parse parameter '{name}': {text} ({}).", e.reason)))
    }
}

/// Answers `GET /api/v1/?…`.
pub(crate) fn answer(state: &State, query: &[(String, String)]) -> Response {
    let started = UtcInstant::from_unix_seconds(now_unix_s());
    let result = predict(state, query);
    let metadata = json!({
        "start_datetime": rfc3339(started),
        "complete_datetime": rfc3339(UtcInstant::from_unix_seconds(now_unix_s())),
    });
    with_cors(match result {
        Ok(Answer::Json(mut body)) => {
            body["metadata"] = metadata;
            Response::json(200, &body)
        }
        Ok(Answer::File { content_type, filename, text }) => Response::new(200, content_type, text)
            .with_header("Content-Disposition", format!("attachment; filename=\"{filename}\"")),
        Err(e) => Response::json(
            e.status,
            &json!({"error": {"type": e.kind, "description": e.description}, "metadata": metadata}),
        ),
    })
}

/// The API is read-only and public: any page may read it (as SondeHub's deployment allows).
pub(crate) fn with_cors(r: Response) -> Response {
    r.with_header("Access-Control-Allow-Origin", "*")
}

fn now_unix_s() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

enum Answer {
    Json(Value),
    File { content_type: &'static str, filename: String, text: String },
}

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Json,
    Csv,
    Kml,
}

fn predict(state: &State, query: &[(String, String)]) -> Result<Answer, ApiError> {
    for (k, (name, _)) in query.iter().enumerate() {
        if !PARAMETERS.contains(&name.as_str()) {
            return Err(request_error(format!(
                "Unknown parameter '{name}'. The parameters of API v1 are: {}.",
                PARAMETERS.join(", ")
            )));
        }
        if query[..k].iter().any(|(other, _)| other == name) {
            return Err(request_error(format!("Parameter '{name}' given more than once.")));
        }
    }
    let p = Params { pairs: query };
    let mut request = Map::new();
    request.insert("version".into(), json!(API_VERSION));
    let lat = p.required_number("launch_latitude")?;
    let lon = p.required_number("launch_longitude")?;
    let launch_time = p.time("launch_datetime", p.required("launch_datetime")?)?;
    let altitude = p.raw("launch_altitude").map(|t| p.number("launch_altitude", t)).transpose()?;
    let format = match p.raw("format").unwrap_or("json") {
        "json" => Format::Json,
        "csv" => Format::Csv,
        "kml" => Format::Kml,
        other => {
            return Err(request_error(format!("Invalid value for parameter 'format': {other} (json, csv or kml).")))
        }
    };
    let profile_name = p.raw("profile").unwrap_or("standard_profile");
    let (profile, own): (Profile, &[&str]) = match profile_name {
        "standard_profile" => (
            Profile::Standard {
                ascent_rate_m_s: p.required_number("ascent_rate")?,
                burst_altitude_m: p.required_number("burst_altitude")?,
                descent_rate_m_s: p.required_number("descent_rate")?,
            },
            &STANDARD,
        ),
        "float_profile" => (
            Profile::Float {
                ascent_rate_m_s: p.required_number("ascent_rate")?,
                float_altitude_m: p.required_number("float_altitude")?,
                stop: p.time("stop_datetime", p.required("stop_datetime")?)?,
            },
            &FLOAT,
        ),
        "reverse_profile" => {
            return Err(ApiError {
                status: 501,
                kind: "NotYetImplementedException",
                description:
                    "The reverse profile (SondeHub's back-tracking of a launch site) is not implemented by zpb.".into(),
            })
        }
        other => return Err(request_error(format!("Unknown profile '{other}'."))),
    };
    if let Some(text) = p.raw("dataset") {
        let asked = p.time("dataset", text)?;
        if (asked.unix_seconds() - state.dataset.unix_seconds()).abs() >= 0.5 {
            return Err(ApiError {
                status: 404,
                kind: "InvalidDatasetException",
                description: format!(
                    "No matching dataset found: this server has one, {} ({}).",
                    rfc3339(state.dataset),
                    state.weather_source
                ),
            });
        }
    }
    let req = ProfileRequest {
        launch: Launch { time: launch_time, latitude_deg: lat, longitude_deg: lon, altitude_m: altitude },
        profile,
    };
    let prediction =
        zpb::predict_profile(&state.weather, &req).map_err(|e| request_error(format!("{}.", zpb::error::chain(&e))))?;
    // The request echo: tawhiri's fields as parsed, the optional ones filled in.
    request.insert("profile".into(), json!(profile_name));
    request.insert("launch_latitude".into(), json!(lat));
    request.insert("launch_longitude".into(), json!(lon));
    request.insert("launch_datetime".into(), json!(rfc3339(launch_time)));
    request.insert("launch_altitude".into(), json!(prediction.launch_altitude_m));
    request.insert("dataset".into(), json!(rfc3339(state.dataset)));
    request.insert(
        "format".into(),
        json!(match format {
            Format::Json => "json",
            Format::Csv => "csv",
            Format::Kml => "kml",
        }),
    );
    match profile {
        Profile::Standard { ascent_rate_m_s, burst_altitude_m, descent_rate_m_s } => {
            request.insert("ascent_rate".into(), json!(ascent_rate_m_s));
            request.insert("burst_altitude".into(), json!(burst_altitude_m));
            request.insert("descent_rate".into(), json!(descent_rate_m_s));
        }
        Profile::Float { ascent_rate_m_s, float_altitude_m, stop } => {
            request.insert("ascent_rate".into(), json!(ascent_rate_m_s));
            request.insert("float_altitude".into(), json!(float_altitude_m));
            request.insert("stop_datetime".into(), json!(rfc3339(stop)));
        }
    }
    let mut warnings = Map::new();
    for w in &prediction.warnings {
        warnings.insert(w.name.into(), json!({"count": w.count, "description": w.description}));
    }
    let ignored: Vec<&str> = STANDARD
        .iter()
        .chain(&FLOAT)
        .filter(|n| !own.contains(n) && p.raw(n).is_some())
        .copied()
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    if !ignored.is_empty() {
        warnings.insert(
            "ignored_parameters".into(),
            json!({"count": ignored.len(), "description": format!("{} do not apply to {profile_name} and were ignored", ignored.join(", "))}),
        );
    }
    let body = json!({
        "request": Value::Object(request),
        "prediction": stages(&prediction),
        "warnings": Value::Object(warnings),
    });
    Ok(match format {
        Format::Json => Answer::Json(body),
        Format::Csv => {
            Answer::File { content_type: "text/csv", filename: filename(&body, "csv"), text: csv(&prediction) }
        }
        Format::Kml => Answer::File {
            content_type: "application/vnd.google-earth.kml+xml",
            filename: filename(&body, "kml"),
            text: kml(&body, &prediction),
        },
    })
}

fn stages(p: &Prediction) -> Value {
    Value::Array(
        p.stages
            .iter()
            .map(|s| {
                json!({
                    "stage": s.kind.as_str(),
                    "trajectory": s.points.iter().map(|q| json!({
                        "altitude": q.altitude_m,
                        "datetime": rfc3339(q.time),
                        "latitude": q.latitude_deg,
                        "longitude": lon360(q.longitude_deg),
                    })).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// `{launch YYYYmmdd-HHMMSSZ}_{lat:.4}_{lon:.4}_{profile}_{dataset YYYYmmddHHZ}.EXT`, SondeHub's
/// file name.
fn filename(body: &Value, ext: &str) -> String {
    let r = &body["request"];
    let compact = |key: &str, with_minutes: bool| {
        let t = r[key].as_str().unwrap_or("");
        let digits: String = t.chars().filter(|c| c.is_ascii_digit()).collect();
        if with_minutes {
            format!("{}-{}Z", digits.get(..8).unwrap_or(""), digits.get(8..14).unwrap_or(""))
        } else {
            format!("{}Z", digits.get(..10).unwrap_or(""))
        }
    };
    format!(
        "{}_{:.4}_{:.4}_{}_{}.{ext}",
        compact("launch_datetime", true),
        r["launch_latitude"].as_f64().unwrap_or(0.0),
        r["launch_longitude"].as_f64().unwrap_or(0.0),
        r["profile"].as_str().unwrap_or(""),
        compact("dataset", false)
    )
}

/// Every point of every stage, longitudes in [−180, 180) (SondeHub's `format_csv`).
fn csv(p: &Prediction) -> String {
    let mut out = String::from("datetime,latitude,longitude,altitude\n");
    for s in &p.stages {
        for q in &s.points {
            out.push_str(&format!(
                "{},{:.5},{:.5},{:.1}\n",
                rfc3339(q.time),
                q.latitude_deg,
                q.longitude_deg,
                q.altitude_m
            ));
        }
    }
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The flight path and the launch, burst (or float start) and landing (or prediction end) placemarks
/// (SondeHub's `format_kml`).
fn kml(body: &Value, p: &Prediction) -> String {
    let r = &body["request"];
    let coords: String = p
        .stages
        .iter()
        .flat_map(|s| &s.points)
        .map(|q| format!("{:.5},{:.5},{:.1}\n", q.longitude_deg, q.latitude_deg, q.altitude_m))
        .collect();
    let standard = r["profile"] == "standard_profile";
    let (lat, lon) = (r["launch_latitude"].as_f64().unwrap_or(0.0), r["launch_longitude"].as_f64().unwrap_or(0.0));
    let (description, info) = if standard {
        (
            format!(
                "Ascent rate: {:.1}, descent rate: {:.1}, with burst at {:.1}m.",
                r["ascent_rate"].as_f64().unwrap_or(0.0),
                r["descent_rate"].as_f64().unwrap_or(0.0),
                r["burst_altitude"].as_f64().unwrap_or(0.0)
            ),
            format!(
                "Flight Data for start time {}, at site: {lat:.4},{lon:.4}, standard flight profile.",
                r["launch_datetime"].as_str().unwrap_or("")
            ),
        )
    } else {
        let z = r["float_altitude"].as_f64().unwrap_or(0.0);
        (
            format!("Ascent rate: {:.1}, with float at {z:.1}m.", r["ascent_rate"].as_f64().unwrap_or(0.0)),
            format!(
                "Flight Data for start time {}, at site: {lat:.4},{lon:.4}, float profile, with {z:.1}m float.",
                r["launch_datetime"].as_str().unwrap_or("")
            ),
        )
    };
    let first = p.stages.first().and_then(|s| s.points.first());
    let top = p.stages.first().and_then(|s| s.points.last());
    let end = p.stages.last().and_then(|s| s.points.last());
    let names = if standard {
        [
            ("Balloon Launch", "Balloon launch"),
            ("Balloon Burst", "Balloon burst"),
            ("Balloon Landing", "Balloon landing"),
        ]
    } else {
        [("Balloon Launch", "Balloon launch"), ("Float Start", "Float start"), ("Prediction End", "Prediction end")]
    };
    let mut marks = String::new();
    for ((name, what), q) in names.iter().zip([first, top, end]) {
        if let Some(q) = q {
            marks.push_str(&format!(
                "<Placemark>\n<name>{name}</name>\n<description>{what} at {:.5},{:.5}, at {}.</description>\n<Point><altitudeMode>absolute</altitudeMode><coordinates>{:.5},{:.5},{:.1}</coordinates></Point>\n</Placemark>\n",
                q.latitude_deg, q.longitude_deg, rfc3339(q.time), q.longitude_deg, q.latitude_deg, q.altitude_m
            ));
        }
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<name>Flight Path</name>\n<description>{}</description>\n<Style id=\"yellowPoly\">\n<LineStyle>\n<color>7f00ffff</color>\n<width>4</width>\n</LineStyle>\n<PolyStyle>\n<color>7f00ff00</color>\n</PolyStyle>\n</Style>\n<Placemark>\n<name>Flight path</name>\n<description>{}</description>\n<styleUrl>#yellowPoly</styleUrl>\n<LineString>\n<extrude>1</extrude>\n<tesselate>1</tesselate>\n<altitudeMode>absolute</altitudeMode>\n<coordinates>\n{coords}</coordinates>\n</LineString></Placemark>\n{marks}</Document></kml>\n",
        xml_escape(&info),
        xml_escape(&description)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_written_as_tawhiri_writes_them() {
        // tawhiri's docs/api.rst example: "2014-08-20T00:39:59.53125Z", and whole seconds plain.
        assert_eq!(rfc3339(UtcInstant::parse("2014-08-20T00:39:59.53125Z").unwrap()), "2014-08-20T00:39:59.53125Z");
        assert_eq!(rfc3339(UtcInstant::parse("2014-08-19T23:00:00Z").unwrap()), "2014-08-19T23:00:00Z");
        assert_eq!(lon360(-0.5), 359.5);
        assert_eq!(lon360(-1e-17), 0.0);
    }
}
