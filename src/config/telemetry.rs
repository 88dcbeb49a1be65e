//! Telemetry of a flight under way (`zpb track`): a CSV file with named columns, or the JSON export
//! of SondeHub-Amateur (its amateur telemetry format: `datetime`, `lat`, `lon`, `alt`, …). Each row
//! is checked on its own; a bad row is reported with its line and the reason (a [`Warning`] and a
//! [`RejectedRow`]) and never used. A file with no usable row is an error.
//!
//! docs/telemetry.md describes both formats.

use crate::environment::time::{TimeParseError, UtcInstant};
use crate::warning::{Warning, WarningCode};
use serde::Serialize;
use std::path::Path;

/// At most this many bytes are read from a telemetry file (a day of 1 Hz CSV is about 6 MB).
pub const MAX_TELEMETRY_BYTES: u64 = 64 * 1024 * 1024;

/// Rows rejected beyond this many are counted in one summary warning instead of one each.
const MAX_ROW_WARNINGS: usize = 20;

/// Altitudes outside this range are not a balloon's (m): below the Dead Sea shore, above the
/// model's 86 km atmosphere ceiling.
const ALTITUDE_RANGE_M: (f64, f64) = (-500.0, 86_000.0);

/// Between two accepted points the balloon cannot have moved faster than this horizontally (m/s;
/// jet-stream winds stay below ~120 m/s) or vertically (m/s; a free fall from float reaches ~60 m/s):
/// a row that implies more is a GPS glitch.
const MAX_HORIZONTAL_SPEED_M_S: f64 = 150.0;
const MAX_VERTICAL_SPEED_M_S: f64 = 100.0;

/// The columns a CSV file must have, and those it may have (units in the names).
pub const CSV_REQUIRED: [&str; 4] = ["time_utc", "latitude_deg", "longitude_deg", "altitude_m"];
pub const CSV_OPTIONAL: [&str; 4] = ["pressure_hpa", "air_temperature_c", "gas_temperature_c", "vertical_speed_m_s"];

/// One accepted telemetry point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TelemetryPoint {
    /// The line of the file (CSV) or the index in the list, from 1 (SondeHub JSON).
    pub line: usize,
    pub time: UtcInstant,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// GPS altitude above mean sea level, m.
    pub altitude_m: f64,
    pub pressure_pa: Option<f64>,
    pub air_temperature_k: Option<f64>,
    pub gas_temperature_k: Option<f64>,
    pub vertical_speed_m_s: Option<f64>,
}

/// A row that was not used, and why (written as `{line, reason}` in JSON, the reason in words).
#[derive(Debug, Clone, PartialEq)]
pub struct RejectedRow {
    pub line: usize,
    pub problem: RowProblem,
}

impl Serialize for RejectedRow {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("RejectedRow", 2)?;
        st.serialize_field("line", &self.line)?;
        st.serialize_field("reason", &self.problem.to_string())?;
        st.end()
    }
}

/// Why one telemetry row is not used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RowProblem {
    #[error("{found} fields where the header has {expected}")]
    FieldCount { found: usize, expected: usize },
    #[error("{field}: {source}")]
    Time {
        field: &'static str,
        #[source]
        source: TimeParseError,
    },
    #[error("datetime = {value}: not a time text")]
    TimeNotText { value: String },
    #[error("no `datetime`")]
    NoTime,
    #[error("{field} is missing")]
    Missing { field: &'static str },
    #[error("{field} is not a number")]
    NotANumber { field: &'static str },
    #[error("{field} = {value}: must be within {min} … {max}")]
    OutOfRange { field: &'static str, value: f64, min: f64, max: f64 },
    #[error("time_utc {time} repeats that of line {line}")]
    TimeRepeats { time: String, line: usize },
    #[error("a jump of {distance_m:.0} m in {dt_s:.0} s from line {line} ({:.0} m/s, more than {MAX_HORIZONTAL_SPEED_M_S} m/s: a GPS glitch)", distance_m / dt_s)]
    HorizontalJump { distance_m: f64, dt_s: f64, line: usize },
    #[error("an altitude change of {change_m:.0} m in {dt_s:.0} s from line {line} ({:.0} m/s, more than {MAX_VERTICAL_SPEED_M_S} m/s: a GPS glitch)", change_m / dt_s)]
    VerticalJump { change_m: f64, dt_s: f64, line: usize },
}

/// Telemetry read and checked: the accepted points in time order, the rejected rows, and the
/// warnings about them.
#[derive(Debug, Clone, PartialEq)]
pub struct Telemetry {
    name: String,
    format: TelemetryFormat,
    points: Vec<TelemetryPoint>,
    rejected: Vec<RejectedRow>,
}

/// The format a telemetry file was read as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TelemetryFormat {
    Csv,
    SondehubJson,
}

/// Why a telemetry file cannot be used at all.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TelemetryError {
    #[error("the file is empty")]
    Empty,
    #[error("the CSV header lacks the column `{column}` (required: {})", CSV_REQUIRED.join(", "))]
    MissingColumn { column: &'static str },
    #[error("the CSV header has the unknown column `{column}` (allowed: {}, {})", CSV_REQUIRED.join(", "), CSV_OPTIONAL.join(", "))]
    UnknownColumn { column: String },
    #[error("the CSV header names the column `{column}` twice")]
    DuplicateColumn { column: String },
    #[error("not SondeHub JSON: {0}")]
    Json(#[source] serde_json::Error),
    #[error("not a SondeHub telemetry export: {0}")]
    NotSondehub(&'static str),
    #[error("no usable point: {rejected} rows rejected (first: line {first_line}: {first})")]
    NothingUsable { rejected: usize, first_line: usize, first: RowProblem },
    #[error("no telemetry row at all (only a header)")]
    NoRows,
}

/// One row's raw values before its checks.
struct Raw {
    line: usize,
    time: Result<UtcInstant, RowProblem>,
    lat: Option<f64>,
    lon: Option<f64>,
    alt: Option<f64>,
    pressure_pa: Option<f64>,
    air_temperature_k: Option<f64>,
    gas_temperature_k: Option<f64>,
    vertical_speed_m_s: Option<f64>,
}

impl Telemetry {
    /// Reads a telemetry file: SondeHub JSON when its first non-blank character is `[` or `{`, else CSV.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, crate::ZpbError> {
        let path = path.as_ref();
        let bytes = crate::config::validate::read_bytes(path, "telemetry", MAX_TELEMETRY_BYTES)?;
        let text = String::from_utf8(bytes).map_err(|e| crate::ZpbError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
        })?;
        Self::from_text(&text, &path.display().to_string())
    }

    /// Reads telemetry from text; `name` names it in messages.
    pub fn from_text(text: &str, name: &str) -> Result<Self, crate::ZpbError> {
        let wrap = |source| crate::ZpbError::Telemetry { path: name.to_string(), source };
        let trimmed = text.trim_start_matches('\u{feff}').trim_start();
        if trimmed.is_empty() {
            return Err(wrap(TelemetryError::Empty));
        }
        let (format, raws) = if trimmed.starts_with(['[', '{']) {
            (TelemetryFormat::SondehubJson, sondehub_rows(trimmed).map_err(wrap)?)
        } else {
            (TelemetryFormat::Csv, csv_rows(text).map_err(wrap)?)
        };
        if raws.is_empty() {
            return Err(wrap(TelemetryError::NoRows));
        }
        let (points, rejected) = check(raws);
        if points.is_empty() {
            let first = &rejected[0];
            return Err(wrap(TelemetryError::NothingUsable {
                rejected: rejected.len(),
                first_line: first.line,
                first: first.problem.clone(),
            }));
        }
        Ok(Self { name: name.to_string(), format, points, rejected })
    }

    /// The file's name as given.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn format(&self) -> TelemetryFormat {
        self.format
    }

    /// The accepted points, in time order (strictly increasing times).
    pub fn points(&self) -> &[TelemetryPoint] {
        &self.points
    }

    /// The rows not used, with the reason.
    pub fn rejected(&self) -> &[RejectedRow] {
        &self.rejected
    }

    /// The points up to and including `time` (the telemetry "so far" at that instant).
    pub fn until(&self, time: UtcInstant) -> Self {
        let points = self.points.iter().filter(|p| p.time.unix_seconds() <= time.unix_seconds()).copied().collect();
        Self { points, ..self.clone() }
    }

    /// Telemetry built from points already checked (a synthetic truth's samples).
    pub fn from_points(name: &str, points: Vec<TelemetryPoint>) -> Self {
        Self { name: name.to_string(), format: TelemetryFormat::Csv, points, rejected: Vec::new() }
    }

    /// One warning per rejected row (the first [`MAX_ROW_WARNINGS`]), then one for the rest.
    pub fn warnings(&self) -> Vec<Warning> {
        let mut out: Vec<Warning> = self
            .rejected
            .iter()
            .take(MAX_ROW_WARNINGS)
            .map(|r| {
                Warning::new(
                    WarningCode::TelemetryRowRejected,
                    format!("telemetry `{}` line {}: {}; the row is not used", self.name, r.line, r.problem),
                )
            })
            .collect();
        let more = self.rejected.len().saturating_sub(MAX_ROW_WARNINGS);
        if more > 0 {
            out.push(Warning {
                code: WarningCode::TelemetryRowRejected,
                message: format!(
                    "telemetry `{}`: {more} more rows rejected (every one is in `fit.telemetry.rejected`)",
                    self.name
                ),
                count: u32::try_from(more).unwrap_or(u32::MAX),
            });
        }
        out
    }
}

fn number(field: &str) -> Option<f64> {
    let f = field.trim().trim_matches('"').trim();
    if f.is_empty() {
        None
    } else {
        Some(f.parse::<f64>().unwrap_or(f64::NAN))
    }
}

/// The rows of a CSV file with a header naming its columns.
fn csv_rows(text: &str) -> Result<Vec<Raw>, TelemetryError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((_, header)) = lines.next() else { return Err(TelemetryError::Empty) };
    let names: Vec<String> =
        header.trim_start_matches('\u{feff}').split(',').map(|s| s.trim().trim_matches('"').to_string()).collect();
    for (i, n) in names.iter().enumerate() {
        if !CSV_REQUIRED.contains(&n.as_str()) && !CSV_OPTIONAL.contains(&n.as_str()) {
            return Err(TelemetryError::UnknownColumn { column: n.clone() });
        }
        if names[..i].contains(n) {
            return Err(TelemetryError::DuplicateColumn { column: n.clone() });
        }
    }
    let col = |name: &str| names.iter().position(|n| n == name);
    let mut required = [0; 4];
    for (k, c) in CSV_REQUIRED.iter().enumerate() {
        required[k] = col(c).ok_or(TelemetryError::MissingColumn { column: c })?;
    }
    let [time_c, lat_c, lon_c, alt_c] = required;
    let (p_c, ta_c, tg_c, vz_c) =
        (col("pressure_hpa"), col("air_temperature_c"), col("gas_temperature_c"), col("vertical_speed_m_s"));
    let mut rows = Vec::new();
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let line_no = i + 1;
        if fields.len() != names.len() {
            rows.push(Raw {
                line: line_no,
                time: Err(RowProblem::FieldCount { found: fields.len(), expected: names.len() }),
                lat: None,
                lon: None,
                alt: None,
                pressure_pa: None,
                air_temperature_k: None,
                gas_temperature_k: None,
                vertical_speed_m_s: None,
            });
            continue;
        }
        let opt = |c: Option<usize>| c.and_then(|c| number(fields[c]));
        let time_text = fields[time_c].trim().trim_matches('"');
        rows.push(Raw {
            line: line_no,
            time: UtcInstant::parse(time_text).map_err(|source| RowProblem::Time { field: "time_utc", source }),
            lat: number(fields[lat_c]),
            lon: number(fields[lon_c]),
            alt: number(fields[alt_c]),
            pressure_pa: opt(p_c).map(|p| p * 100.0),
            air_temperature_k: opt(ta_c).map(|t| t + 273.15),
            gas_temperature_k: opt(tg_c).map(|t| t + 273.15),
            vertical_speed_m_s: opt(vz_c),
        });
    }
    Ok(rows)
}

/// The rows of a SondeHub-Amateur JSON export: a list of telemetry objects (or an object whose values
/// are such lists, or lists of them keyed by time, as the API returns per payload). Only the fields
/// zpb uses are read (`datetime`, `lat`, `lon`, `alt`; `vel_v`, `pressure` in hPa, `temp` and
/// `ext_temperature` in °C when present); the export's other fields are the tracker's and are left.
fn sondehub_rows(text: &str) -> Result<Vec<Raw>, TelemetryError> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(TelemetryError::Json)?;
    let mut packets = Vec::new();
    collect_packets(&value, &mut packets, 0)?;
    if packets.is_empty() {
        return Err(TelemetryError::NotSondehub("no object with `datetime`, `lat`, `lon` and `alt`"));
    }
    let num = |o: &serde_json::Map<String, serde_json::Value>, k: &str| -> Option<f64> {
        o.get(k).and_then(|v| match v {
            serde_json::Value::Number(n) => n.as_f64(),
            serde_json::Value::String(s) => Some(s.trim().parse().unwrap_or(f64::NAN)),
            serde_json::Value::Null => None,
            _ => Some(f64::NAN),
        })
    };
    Ok(packets
        .into_iter()
        .enumerate()
        .map(|(i, o)| {
            let time = match o.get("datetime") {
                Some(serde_json::Value::String(s)) => {
                    UtcInstant::parse(s).map_err(|source| RowProblem::Time { field: "datetime", source })
                }
                Some(v) => Err(RowProblem::TimeNotText { value: v.to_string() }),
                None => Err(RowProblem::NoTime),
            };
            Raw {
                line: i + 1,
                time,
                lat: num(o, "lat"),
                lon: num(o, "lon"),
                alt: num(o, "alt"),
                pressure_pa: num(o, "pressure").map(|p| p * 100.0),
                air_temperature_k: num(o, "ext_temperature").map(|t| t + 273.15),
                gas_temperature_k: None,
                vertical_speed_m_s: num(o, "vel_v"),
            }
        })
        .collect())
}

/// The telemetry objects in a SondeHub document (depth-limited: exports nest at most two levels).
fn collect_packets<'a>(
    v: &'a serde_json::Value,
    out: &mut Vec<&'a serde_json::Map<String, serde_json::Value>>,
    depth: usize,
) -> Result<(), TelemetryError> {
    if depth > 3 {
        return Err(TelemetryError::NotSondehub("nested deeper than a SondeHub export"));
    }
    match v {
        serde_json::Value::Object(o) if o.contains_key("datetime") || o.contains_key("lat") => out.push(o),
        serde_json::Value::Object(o) => {
            for x in o.values() {
                collect_packets(x, out, depth + 1)?;
            }
        }
        serde_json::Value::Array(a) => {
            for x in a {
                collect_packets(x, out, depth + 1)?;
            }
        }
        _ => return Err(TelemetryError::NotSondehub("a value that is neither a telemetry object nor a list of them")),
    }
    Ok(())
}

/// Each row checked on its own, then against the last accepted point (time order, speed): the
/// accepted points and the rejected rows.
fn check(mut raws: Vec<Raw>) -> (Vec<TelemetryPoint>, Vec<RejectedRow>) {
    // SondeHub exports are not always in time order: sort by time (stable; a row without a valid time
    // keeps its place after the row before it).
    let mut key = f64::NEG_INFINITY;
    let mut keyed: Vec<(f64, Raw)> = raws
        .drain(..)
        .map(|r| {
            if let Ok(t) = &r.time {
                key = t.unix_seconds();
            }
            (key, r)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut points: Vec<TelemetryPoint> = Vec::new();
    let mut rejected = Vec::new();
    for (_, r) in keyed {
        match point(&r, points.last()) {
            Ok(p) => points.push(p),
            Err(problem) => rejected.push(RejectedRow { line: r.line, problem }),
        }
    }
    rejected.sort_by_key(|r| r.line);
    (points, rejected)
}

fn point(r: &Raw, last: Option<&TelemetryPoint>) -> Result<TelemetryPoint, RowProblem> {
    let time = r.time.clone()?;
    let field = |field: &'static str, v: Option<f64>, min: f64, max: f64| -> Result<f64, RowProblem> {
        match v {
            None => Err(RowProblem::Missing { field }),
            Some(x) if !x.is_finite() => Err(RowProblem::NotANumber { field }),
            Some(value) if !(min..=max).contains(&value) => Err(RowProblem::OutOfRange { field, value, min, max }),
            Some(x) => Ok(x),
        }
    };
    let latitude_deg = field("latitude_deg", r.lat, -90.0, 90.0)?;
    let longitude_deg = crate::environment::earth::normalize_lon_deg(field("longitude_deg", r.lon, -180.0, 360.0)?);
    let altitude_m = field("altitude_m", r.alt, ALTITUDE_RANGE_M.0, ALTITUDE_RANGE_M.1)?;
    let optional =
        |name: &'static str, v: Option<f64>, lo: f64, hi: f64| v.map(|x| field(name, Some(x), lo, hi)).transpose();
    let pressure_pa = optional("pressure_hpa (×100)", r.pressure_pa, 0.0, 110_000.0)?;
    let air_temperature_k = optional("air_temperature (K)", r.air_temperature_k, 150.0, 350.0)?;
    let gas_temperature_k = optional("gas_temperature (K)", r.gas_temperature_k, 100.0, 400.0)?;
    let vertical_speed_m_s = optional("vertical_speed_m_s", r.vertical_speed_m_s, -150.0, 150.0)?;
    if let Some(l) = last {
        let dt = time.unix_seconds() - l.time.unix_seconds();
        if dt <= 0.0 {
            return Err(RowProblem::TimeRepeats { time: time.format(1), line: l.line });
        }
        let d = crate::environment::earth::haversine_m(
            l.latitude_deg.to_radians(),
            l.longitude_deg.to_radians(),
            latitude_deg.to_radians(),
            longitude_deg.to_radians(),
        );
        if d / dt > MAX_HORIZONTAL_SPEED_M_S {
            return Err(RowProblem::HorizontalJump { distance_m: d, dt_s: dt, line: l.line });
        }
        let vz = (altitude_m - l.altitude_m) / dt;
        if vz.abs() > MAX_VERTICAL_SPEED_M_S {
            return Err(RowProblem::VerticalJump { change_m: altitude_m - l.altitude_m, dt_s: dt, line: l.line });
        }
    }
    Ok(TelemetryPoint {
        line: r.line,
        time,
        latitude_deg,
        longitude_deg,
        altitude_m,
        pressure_pa,
        air_temperature_k,
        gas_temperature_k,
        vertical_speed_m_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rows_are_read_and_bad_ones_reported_with_their_line() {
        let text = "time_utc,latitude_deg,longitude_deg,altitude_m,vertical_speed_m_s\n\
                    2021-09-10T08:00:00Z,67.89,21.10,330,5.0\n\
                    2021-09-10T08:00:10Z,67.89,21.10,380,\n\
                    2021-09-10T08:00:20Z,95.0,21.10,430,5\n\
                    2021-09-10T08:00:30Z,67.89,21.10,abc,5\n\
                    2021-09-10T08:00:30Z,67.89,21.10,480\n\
                    2021-09-10T08:00:40Z,67.89,21.10,480,5\n\
                    2021-09-10T08:00:40Z,67.89,21.10,530,5\n\
                    2021-09-10T08:00:50Z,67.99,21.10,580,5\n\
                    2021-09-10T08:01:00Z,67.89,21.10,630,5\n";
        let t = Telemetry::from_text(text, "t.csv").unwrap();
        let lines: Vec<usize> = t.points().iter().map(|p| p.line).collect();
        // Line 4: latitude 95; line 5: not a number; line 6: 4 fields of 5; line 8: repeats line 7's
        // time; line 9: 11 km in 10 s.
        assert_eq!(lines, [2, 3, 7, 10]);
        let bad: Vec<usize> = t.rejected().iter().map(|r| r.line).collect();
        assert_eq!(bad, [4, 5, 6, 8, 9]);
        let problems: Vec<&RowProblem> = t.rejected().iter().map(|r| &r.problem).collect();
        assert!(matches!(problems[0], RowProblem::OutOfRange { field: "latitude_deg", value, .. } if *value == 95.0));
        assert_eq!(*problems[1], RowProblem::NotANumber { field: "altitude_m" });
        assert_eq!(*problems[2], RowProblem::FieldCount { found: 4, expected: 5 });
        assert!(matches!(problems[3], RowProblem::TimeRepeats { line: 7, .. }));
        // Line 9: 0.10° of latitude (≈ 11.1 km) in 10 s from line 7.
        assert!(
            matches!(problems[4], RowProblem::HorizontalJump { distance_m, dt_s, line: 7 } if (distance_m / 1000.0 - 11.1).abs() < 0.1 && *dt_s == 10.0),
            "{:?}",
            problems[4]
        );
        assert_eq!(t.points()[0].vertical_speed_m_s, Some(5.0));
        assert_eq!(t.points()[1].vertical_speed_m_s, None);
        let w = t.warnings();
        assert_eq!(w.len(), 5);
        assert_eq!(w[0].code, WarningCode::TelemetryRowRejected);
        assert!(w[0].message.contains("line 4"));
    }

    #[test]
    fn csv_header_problems_are_errors_that_name_the_column() {
        let problem = |text: &str| match Telemetry::from_text(text, "t.csv").unwrap_err() {
            crate::ZpbError::Telemetry { source, .. } => source,
            e => panic!("not a telemetry error: {e}"),
        };
        let e = problem("time_utc,latitude_deg,altitude_m\n");
        assert!(matches!(e, TelemetryError::MissingColumn { column: "longitude_deg" }), "{e}");
        let e = problem("time_utc,latitude_deg,longitude_deg,altitude_m,speed\n");
        assert!(matches!(&e, TelemetryError::UnknownColumn { column } if column == "speed"), "{e}");
        let e = problem("time_utc,latitude_deg,longitude_deg,altitude_m\nx,1,2,3\n");
        assert!(
            matches!(
                e,
                TelemetryError::NothingUsable {
                    rejected: 1,
                    first_line: 2,
                    first: RowProblem::Time { field: "time_utc", .. }
                }
            ),
            "{e}"
        );
        assert!(matches!(problem("  \n"), TelemetryError::Empty));
    }

    #[test]
    fn sondehub_export_is_read_in_time_order() {
        // The amateur telemetry format's fields (pysondehub's uploader: payload_callsign, datetime,
        // lat, lon, alt, vel_v, temp, pressure in hPa); out of order as exports come.
        let text = r#"[
          {"payload_callsign":"ZPB-1","datetime":"2021-09-10T08:00:10.000000Z","lat":67.9,"lon":21.1,"alt":380.5,"vel_v":5.1,"pressure":972.3,"sats":9},
          {"payload_callsign":"ZPB-1","datetime":"2021-09-10T08:00:00Z","lat":67.9,"lon":21.1,"alt":330},
          {"payload_callsign":"ZPB-1","datetime":"2021-09-10T08:00:20Z","lat":null,"lon":21.1,"alt":430}
        ]"#;
        let t = Telemetry::from_text(text, "s.json").unwrap();
        assert_eq!(t.format(), TelemetryFormat::SondehubJson);
        assert_eq!(t.points().len(), 2);
        assert_eq!(t.points()[0].altitude_m, 330.0);
        assert!((t.points()[1].pressure_pa.unwrap() - 97_230.0).abs() < 1e-6);
        assert_eq!(t.rejected()[0], RejectedRow { line: 3, problem: RowProblem::Missing { field: "latitude_deg" } });
        assert!(matches!(
            Telemetry::from_text(r#"[1, 2]"#, "s.json"),
            Err(crate::ZpbError::Telemetry { source: TelemetryError::NotSondehub(_), .. })
        ));
    }
}
