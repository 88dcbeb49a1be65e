//! Radiosonde soundings.
//!
//! Two layouts are read: the University of Wyoming CSV export (pressure hPa, geopotential height m,
//! temperature °C, wind direction ° *from*, wind speed m/s) and NOAA IGRA2 data files (fixed-width;
//! pressure Pa, geopotential height m, temperature 0.1 °C, wind direction °, speed 0.1 m/s; −9999
//! missing, −8888 removed by quality control). Missing values are skipped, never read as numbers;
//! the counts are kept in [`Sounding::skipped`].
//!
//! Geopotential height H becomes geometric altitude z = r0 H/(r0 − H) (the inverse of USSA-1976's
//! H = r0 z/(r0 + z)); wind from direction θ at speed s becomes u = −s sin θ, v = −s cos θ.

use crate::environment::atmosphere::{AirState, Ussa1976, R0_M, R_AIR_J_KG_K};
use crate::environment::time::UtcInstant;
use crate::environment::weather::blend_above_top;
use crate::environment::wind::WindTable;

/// One level of a sounding; a missing value is `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    pub pressure_pa: Option<f64>,
    /// Geometric altitude above mean sea level, m.
    pub altitude_m: Option<f64>,
    pub temperature_k: Option<f64>,
    /// (u east, v north), m/s.
    pub wind_m_s: Option<(f64, f64)>,
}

/// How many values were missing, per quantity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Skipped {
    pub pressure: usize,
    pub height: usize,
    pub temperature: usize,
    pub wind: usize,
}

/// A parsed sounding.
#[derive(Debug, Clone, PartialEq)]
pub struct Sounding {
    pub station: String,
    pub time: Option<UtcInstant>,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub levels: Vec<Level>,
    pub skipped: Skipped,
}

/// Which file layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SoundingFormat {
    WyomingCsv,
    Igra2,
}

/// Why a sounding could not be read: the file and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {problem}")]
pub struct SoundingError {
    pub source_name: String,
    pub problem: SoundingProblem,
}

/// Where in a sounding file a value was read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// A Wyoming CSV row (1 = the header) and column.
    Row { row: usize, column: &'static str },
    /// An IGRA2 line (1-based) and its character columns.
    Columns { line: usize, from: usize, to: usize },
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Row { row, column } => write!(f, "row {row}, column `{column}`"),
            Place::Columns { line, from, to } => write!(f, "line {line}, columns {from}-{to}"),
        }
    }
}

/// `"header "` for a field of an IGRA2 header line, `""` for a level line.
fn header_word(header: bool) -> &'static str {
    if header {
        "header "
    } else {
        ""
    }
}

/// What is wrong with a sounding file (or with what it is asked to give).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SoundingProblem {
    #[error("only {usable} usable levels (need 2 with a height and wind or temperature)")]
    TooFewUsable { usable: usize },
    #[error("the file is empty")]
    Empty,
    #[error("not a University of Wyoming CSV sounding: no `{0}` column in the header")]
    NoColumn(&'static str),
    #[error("row {row} has {fields} fields, the header {header} (truncated or not this layout)")]
    RowLength { row: usize, fields: usize, header: usize },
    #[error("{at}: `{text}` is not a number")]
    NotANumber { at: Place, text: String },
    #[error("{at}: {quantity} = {value} {unit} is outside [{lo}, {hi}] {unit}")]
    OutOfRange { at: Place, quantity: &'static str, unit: &'static str, value: f64, lo: f64, hi: f64 },
    #[error("no data rows after the header")]
    NoRows,
    #[error("no IGRA2 header line (starting with `#`) in the file")]
    NoHeader,
    #[error("line {line}: expected an IGRA2 header starting with `#`, found `{found}`")]
    NotAHeader { line: usize, found: String },
    #[error("line {line}: {}line too short for columns {from}-{to}", header_word(*.header))]
    ShortLine { line: usize, header: bool, from: usize, to: usize },
    #[error("line {line}: {}columns {from}-{to} are not a number: `{text}`", header_word(*.header))]
    NotAnInteger { line: usize, header: bool, from: usize, to: usize, text: String },
    #[error("line {line}: header without a level count")]
    NoLevelCount { line: usize },
    #[error("the sounding announces {levels} levels but the file ends after {read} (truncated)")]
    Truncated { levels: usize, read: usize },
    /// The sounding asked for is not in the file (`seen`: the nominal times passed over; `truncated`:
    /// the file ends inside a later sounding, which announced `.0` levels and has `.1`).
    #[error("no sounding at {time} in the file ({}{})", listing(.seen), truncated_note(.truncated))]
    NoSoundingAt { time: UtcInstant, seen: Vec<String>, truncated: Option<(usize, usize)> },
    #[error("line {line}: a new header where level {level} of {levels} was expected (truncated sounding)")]
    HeaderInLevels { line: usize, level: usize, levels: usize },
    #[error("the sounding has {0} levels with height and wind; 2 are needed")]
    TooFewWindLevels(usize),
    #[error("the sounding has {0} levels with pressure, height and temperature; 2 are needed")]
    TooFewAirLevels(usize),
}

/// The soundings of a file passed over, for [`SoundingProblem::NoSoundingAt`].
fn listing(seen: &[String]) -> String {
    if seen.is_empty() {
        "it holds no complete sounding before that".to_string()
    } else {
        format!("it holds {}", seen.join(", "))
    }
}

fn truncated_note(truncated: &Option<(usize, usize)>) -> String {
    match truncated {
        Some((levels, read)) => format!(
            "; it ends inside a later sounding: {}",
            SoundingProblem::Truncated { levels: *levels, read: *read }
        ),
        None => String::new(),
    }
}

/// Geometric altitude of a geopotential height (m), USSA-1976 radius.
pub fn geometric_from_geopotential_m(h_m: f64) -> f64 {
    R0_M * h_m / (R0_M - h_m)
}

/// (u, v) from meteorological direction (degrees the wind blows *from*) and speed.
pub fn wind_components(from_deg: f64, speed_m_s: f64) -> (f64, f64) {
    let t = from_deg.to_radians();
    (-speed_m_s * t.sin(), -speed_m_s * t.cos())
}

/// Speed (m/s) and meteorological direction (degrees the wind blows *from*, 0–360) of (u, v): the
/// inverse of [`wind_components`].
pub fn speed_and_direction_from(u_m_s: f64, v_m_s: f64) -> (f64, f64) {
    (u_m_s.hypot(v_m_s), (-u_m_s).atan2(-v_m_s).to_degrees().rem_euclid(360.0))
}

impl Sounding {
    /// Appends a level, counting its missing values.
    fn push(&mut self, l: Level) {
        self.skipped.pressure += usize::from(l.pressure_pa.is_none());
        self.skipped.height += usize::from(l.altitude_m.is_none());
        self.skipped.temperature += usize::from(l.temperature_k.is_none());
        self.skipped.wind += usize::from(l.wind_m_s.is_none());
        self.levels.push(l);
    }

    /// Reads a sounding of the given layout; `select` picks one sounding of a multi-sounding IGRA2 file
    /// by its nominal time (the first when `None`).
    pub fn parse(
        text: &str,
        format: SoundingFormat,
        source_name: &str,
        select: Option<UtcInstant>,
    ) -> Result<Self, SoundingError> {
        let fail = |problem: SoundingProblem| SoundingError { source_name: source_name.to_string(), problem };
        let s = match format {
            SoundingFormat::WyomingCsv => parse_wyoming(text).map_err(fail)?,
            SoundingFormat::Igra2 => parse_igra2(text, select).map_err(fail)?,
        };
        let usable = s
            .levels
            .iter()
            .filter(|l| l.altitude_m.is_some() && (l.wind_m_s.is_some() || l.temperature_k.is_some()))
            .count();
        if usable < 2 {
            return Err(fail(SoundingProblem::TooFewUsable { usable }));
        }
        Ok(s)
    }

    /// The wind profile: levels with a height and a wind, sorted by altitude (repeated altitudes keep
    /// the first).
    pub fn wind_table(&self) -> Result<WindTable, SoundingProblem> {
        let mut rows: Vec<[f64; 3]> = self
            .levels
            .iter()
            .filter_map(|l| Some((l.altitude_m?, l.wind_m_s?)))
            .map(|(z, (u, v))| [z, u, v])
            .collect();
        rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
        rows.dedup_by(|b, a| b[0] <= a[0]);
        if rows.len() < 2 {
            return Err(SoundingProblem::TooFewWindLevels(rows.len()));
        }
        Ok(WindTable::new(&rows))
    }

    /// The atmosphere: levels with pressure, height and temperature (see [`SoundingAtmosphere`]).
    pub fn atmosphere(&self) -> Result<SoundingAtmosphere, SoundingProblem> {
        let mut pts: Vec<(f64, f64, f64)> =
            self.levels.iter().filter_map(|l| Some((l.altitude_m?, l.temperature_k?, l.pressure_pa?.ln()))).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.dedup_by(|b, a| b.0 <= a.0);
        // A level whose pressure does not fall below the last kept one (a repeated mandatory level,
        // say) is dropped and counted.
        let before = pts.len();
        let mut kept: Vec<(f64, f64, f64)> = Vec::with_capacity(before);
        for p in pts {
            if kept.last().is_none_or(|k| p.2 < k.2) {
                kept.push(p);
            }
        }
        if kept.len() < 2 {
            return Err(SoundingProblem::TooFewAirLevels(kept.len()));
        }
        Ok(SoundingAtmosphere { dropped_levels: before - kept.len(), levels: kept, standard: Ussa1976::default() })
    }
}

/// A measured quantity of a sounding with the range a radiosonde can report, in the file's unit.
struct Quantity {
    name: &'static str,
    unit: &'static str,
    lo: f64,
    hi: f64,
}

/// Pressure: above 0 (a zero pressure has no logarithm), at most 1100 hPa (below any surface
/// pressure on record, 1084 hPa).
const PRESSURE_HPA: Quantity = Quantity { name: "pressure", unit: "hPa", lo: 1e-3, hi: 1100.0 };
/// Geopotential height: from the Dead Sea shore (−430 m) to above any balloon burst (60 km).
const HEIGHT_GPM: Quantity = Quantity { name: "geopotential height", unit: "m", lo: -500.0, hi: 60_000.0 };
/// Temperature: the coldest stratospheric (−110 °C) and hottest surface (+57 °C) records, with room.
const TEMPERATURE_C: Quantity = Quantity { name: "temperature", unit: "°C", lo: -120.0, hi: 60.0 };
/// Wind direction (from), degrees.
const DIRECTION_DEG: Quantity = Quantity { name: "wind direction", unit: "°", lo: 0.0, hi: 360.0 };
/// Wind speed: the strongest jet-stream winds measured are about 110 m/s.
const SPEED_M_S: Quantity = Quantity { name: "wind speed", unit: "m/s", lo: 0.0, hi: 150.0 };

/// Checks a value read from the file against its quantity's range; `at` says where it is.
fn in_range(q: &Quantity, value: f64, at: Place) -> Result<f64, SoundingProblem> {
    if value.is_finite() && value >= q.lo && value <= q.hi {
        Ok(value)
    } else {
        Err(SoundingProblem::OutOfRange { at, quantity: q.name, unit: q.unit, value, lo: q.lo, hi: q.hi })
    }
}

/// Wyoming's missing-value codes (besides a blank field).
const WYOMING_MISSING: [&str; 2] = ["-9999", "-8888"];

/// One field of a Wyoming CSV row: `None` when blank or a missing-value code; an error for text that
/// is not a finite number ("NaN", "inf", words) or a value outside the quantity's range.
fn wyoming_field(raw: &str, q: &Quantity, row: usize) -> Result<Option<f64>, SoundingProblem> {
    let f = raw.trim();
    if f.is_empty() || WYOMING_MISSING.iter().any(|m| f.parse::<f64>().ok() == m.parse::<f64>().ok()) {
        return Ok(None);
    }
    let at = Place::Row { row, column: q.name };
    let v = f
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| SoundingProblem::NotANumber { at, text: f.to_string() })?;
    in_range(q, v, at).map(Some)
}

/// A finite number or nothing (the position and time columns).
fn csv_number(raw: &str) -> Option<f64> {
    raw.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

fn parse_wyoming(text: &str) -> Result<Sounding, SoundingProblem> {
    let mut lines = text.lines();
    let header = lines.next().ok_or(SoundingProblem::Empty)?;
    let cols: Vec<String> = header.split(',').map(|c| c.trim().to_lowercase()).collect();
    let find =
        |name: &'static str| cols.iter().position(|c| c.starts_with(name)).ok_or(SoundingProblem::NoColumn(name));
    let (ip, ih, it, idir, ispd) = (
        find("pressure")?,
        find("geopotential height")?,
        find("temperature")?,
        find("wind direction")?,
        find("wind speed")?,
    );
    let (ilat, ilon, itime) = (find("latitude")?, find("longitude")?, find("time")?);
    let mut s = Sounding {
        station: String::new(),
        time: None,
        latitude_deg: f64::NAN,
        longitude_deg: f64::NAN,
        levels: Vec::new(),
        skipped: Skipped::default(),
    };
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let raw: Vec<&str> = line.split(',').collect();
        if raw.len() != cols.len() {
            return Err(SoundingProblem::RowLength { row: k + 2, fields: raw.len(), header: cols.len() });
        }
        let row = k + 2;
        if s.time.is_none() {
            let t = raw[itime].trim().replacen(' ', "T", 1) + "Z";
            s.time = UtcInstant::parse(&t).ok();
            s.latitude_deg = csv_number(raw[ilat]).unwrap_or(f64::NAN);
            s.longitude_deg = csv_number(raw[ilon]).unwrap_or(f64::NAN);
        }
        let pressure_pa = wyoming_field(raw[ip], &PRESSURE_HPA, row)?.map(|p| p * 100.0);
        let altitude_m = wyoming_field(raw[ih], &HEIGHT_GPM, row)?.map(geometric_from_geopotential_m);
        let temperature_k = wyoming_field(raw[it], &TEMPERATURE_C, row)?.map(|c| c + 273.15);
        let wind_m_s =
            match (wyoming_field(raw[idir], &DIRECTION_DEG, row)?, wyoming_field(raw[ispd], &SPEED_M_S, row)?) {
                (Some(d), Some(v)) => Some(wind_components(d, v)),
                _ => None,
            };
        s.push(Level { pressure_pa, altitude_m, temperature_k, wind_m_s });
    }
    if s.levels.is_empty() {
        return Err(SoundingProblem::NoRows);
    }
    Ok(s)
}

/// An IGRA2 integer field of line `line` (1-based; `header` for a header line); −9999 (missing) and
/// −8888 (removed) are `None`.
fn igra_field(text: &str, line: usize, header: bool, from: usize, to: usize) -> Result<Option<i64>, SoundingProblem> {
    let f = text.get(from - 1..to).ok_or(SoundingProblem::ShortLine { line, header, from, to })?.trim();
    match f.parse::<i64>() {
        Ok(-9999) | Ok(-8888) => Ok(None),
        Ok(v) => Ok(Some(v)),
        Err(_) => Err(SoundingProblem::NotAnInteger { line, header, from, to, text: f.to_string() }),
    }
}

fn parse_igra2(text: &str, select: Option<UtcInstant>) -> Result<Sounding, SoundingProblem> {
    let mut lines = text.lines().enumerate().peekable();
    // The nominal times of the soundings passed over, for the message when the wanted one is missing.
    let mut seen: Vec<String> = Vec::new();
    loop {
        let (hn, header) = lines.next().ok_or_else(|| match select {
            Some(time) => SoundingProblem::NoSoundingAt { time, seen: seen.clone(), truncated: None },
            None => SoundingProblem::NoHeader,
        })?;
        if !header.starts_with('#') {
            return Err(SoundingProblem::NotAHeader { line: hn + 1, found: header.chars().take(20).collect() });
        }
        let num = |a, b| igra_field(header, hn + 1, true, a, b);
        let (y, mo, d, h) = (num(14, 17)?, num(19, 20)?, num(22, 23)?, num(25, 26)?);
        let numlev = num(33, 36)?.ok_or(SoundingProblem::NoLevelCount { line: hn + 1 })? as usize;
        let time = match (y, mo, d, h) {
            (Some(y), Some(mo), Some(d), Some(h)) => {
                UtcInstant::parse(&format!("{y:04}-{mo:02}-{d:02}T{:02}:00Z", h.clamp(0, 23))).ok()
            }
            _ => None,
        };
        let wanted = select.is_none_or(|t| time.is_some_and(|x| (x.unix_seconds() - t.unix_seconds()).abs() < 1.0));
        let mut s = Sounding {
            station: header.get(1..12).unwrap_or("").trim().to_string(),
            time,
            latitude_deg: num(56, 62)?.map_or(f64::NAN, |v| v as f64 / 1e4),
            longitude_deg: num(64, 71)?.map_or(f64::NAN, |v| v as f64 / 1e4),
            levels: Vec::with_capacity(numlev),
            skipped: Skipped::default(),
        };
        for k in 0..numlev {
            let (ln, line) = lines.next().ok_or_else(|| match (wanted, select) {
                (false, Some(time)) => {
                    SoundingProblem::NoSoundingAt { time, seen: seen.clone(), truncated: Some((numlev, k)) }
                }
                _ => SoundingProblem::Truncated { levels: numlev, read: k },
            })?;
            if line.starts_with('#') {
                return Err(SoundingProblem::HeaderInLevels { line: ln + 1, level: k + 1, levels: numlev });
            }
            if !wanted {
                continue;
            }
            // Each field in its file unit (Pa, m, 0.1 °C, °, 0.1 m/s), range-checked in the quantity's
            // unit (the value × `scale`), returned as read.
            let at = |from, to, q: &Quantity, scale: f64| -> Result<Option<f64>, SoundingProblem> {
                let here = Place::Columns { line: ln + 1, from, to };
                match igra_field(line, ln + 1, false, from, to)? {
                    Some(v) => in_range(q, v as f64 * scale, here).map(|_| Some(v as f64)),
                    None => Ok(None),
                }
            };
            let pressure_pa = at(10, 15, &PRESSURE_HPA, 0.01)?;
            let altitude_m = at(17, 21, &HEIGHT_GPM, 1.0)?.map(geometric_from_geopotential_m);
            let temperature_k = at(23, 27, &TEMPERATURE_C, 0.1)?.map(|t| t / 10.0 + 273.15);
            let wind_m_s = match (at(41, 45, &DIRECTION_DEG, 1.0)?, at(47, 51, &SPEED_M_S, 0.1)?) {
                (Some(dir), Some(spd)) => Some(wind_components(dir, spd / 10.0)),
                _ => None,
            };
            s.push(Level { pressure_pa, altitude_m, temperature_k, wind_m_s });
        }
        if wanted {
            return Ok(s);
        }
        seen.push(time.map_or("(no time)".to_string(), |t| t.to_string()));
    }
}

pub use crate::environment::weather::BLEND_DEPTH_M;

/// The atmosphere of a sounding: temperature linear and ln P linear in altitude between levels (the
/// pressure gradient is the derivative of that interpolant, so the gas equations see a consistent
/// P(z)); below the lowest level the lowest layer is extended. Above the top level the temperature
/// offset and the log-pressure ratio to USSA-1976 at the top fade linearly to zero over
/// [`BLEND_DEPTH_M`]: continuous at the top, the standard atmosphere from 5 km above it.
#[derive(Debug, Clone, PartialEq)]
pub struct SoundingAtmosphere {
    /// (altitude m, temperature K, ln pressure), strictly increasing altitude, strictly falling pressure.
    levels: Vec<(f64, f64, f64)>,
    standard: Ussa1976,
    /// Levels dropped because their pressure did not fall with height.
    pub dropped_levels: usize,
}

impl SoundingAtmosphere {
    /// Altitude of the top level, m.
    pub fn top_m(&self) -> f64 {
        self.levels.last().map_or(0.0, |l| l.0)
    }

    /// Altitude of the lowest level, m.
    pub fn bottom_m(&self) -> f64 {
        self.levels.first().map_or(0.0, |l| l.0)
    }

    /// The air at geometric altitude `altitude_m`.
    pub fn at(&self, altitude_m: f64) -> AirState {
        let z = altitude_m;
        let top = *self.levels.last().expect("two levels at least");
        let (t, lnp, dlnp_dz) = if z <= top.0 {
            let n = self.levels.len();
            let i = self.levels.partition_point(|l| l.0 <= z).clamp(1, n - 1);
            let (a, b) = (self.levels[i - 1], self.levels[i]);
            let w = (z - a.0) / (b.0 - a.0);
            let slope = (b.2 - a.2) / (b.0 - a.0);
            (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2), slope)
        } else {
            return blend_above_top(&self.standard, top.0, top.1, top.2, z);
        };
        let pressure_pa = lnp.exp();
        AirState {
            temperature_k: t,
            pressure_pa,
            density_kg_m3: pressure_pa / (R_AIR_J_KG_K * t),
            pressure_gradient_pa_m: pressure_pa * dlnp_dz,
        }
    }
}
