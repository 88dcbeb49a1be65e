//! The weather profile a flight will see, for checking data before a flight (`zpb weather`):
//! the levels of a sounding or of a GFS column as the simulator interpolates them.

use crate::config::scenario::GROUND_ELEVATION_RANGE_M;
use crate::config::validate::{read_bytes, read_text};
use crate::config::weather_source::{MAX_GRIB_BYTES, MAX_SOUNDING_BYTES};
use crate::environment::time::UtcInstant;
use crate::environment::weather::gfs::GfsField;
use crate::environment::weather::sounding::{speed_and_direction_from, Sounding, SoundingFormat};
use crate::environment::wind::WindProfile;
use crate::error::{InputError, ZpbError};
use serde::Serialize;
use std::path::Path;

/// `field` = `value` of the profile of `path` names something unusable, for the reason `source`.
fn unusable(path: &str, field: &str, value: &str, source: impl Into<InputError>) -> ZpbError {
    ZpbError::Input { path: path.into(), field: field.into(), value: value.into(), source: Box::new(source.into()) }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ProfileRow {
    pub altitude_m: f64,
    pub pressure_pa: Option<f64>,
    #[serde(rename = "temperature_K")]
    pub temperature_k: Option<f64>,
    pub u_m_s: Option<f64>,
    pub v_m_s: Option<f64>,
    pub speed_m_s: Option<f64>,
    /// Meteorological direction: where the wind blows from, degrees.
    pub direction_from_deg: Option<f64>,
    /// The level lies below the ground ([`Profile::ground_m`]); left out when the ground is unknown.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub below_ground: Option<bool>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Profile {
    pub source: String,
    pub station: String,
    pub time_utc: Option<String>,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub rows: Vec<ProfileRow>,
    /// The ground the levels are compared with, m (`--ground-m`, else a GFS file's surface height).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_m: Option<f64>,
    /// Where [`Profile::ground_m`] comes from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_source: Option<String>,
    pub notes: Vec<String>,
}

impl Profile {
    /// Flags the rows below `ground_m` and notes how many there are.
    fn set_ground(&mut self, ground_m: f64, source: String) {
        for r in &mut self.rows {
            r.below_ground = Some(r.altitude_m < ground_m);
        }
        let below = self.rows.iter().filter(|r| r.below_ground == Some(true)).count();
        self.notes.push(format!("ground at {ground_m:.1} m ({source}): {below} level(s) below it, flagged"));
        self.ground_m = Some(ground_m);
        self.ground_source = Some(source);
    }
}

/// The profile of a GFS GRIB2 file at a point and time: one row per isobaric level, with the level's
/// height at the point (bilinear between grid points) and its temperature and wind.
fn gfs_profile(path: &str, lat_deg: f64, lon_deg: f64, time_utc: Option<&str>) -> Result<Profile, ZpbError> {
    let invalid = |field: &str, value: String, rule: String| ZpbError::Invalid {
        path: path.into(),
        field: field.into(),
        value,
        rule,
    };
    if !(lat_deg.is_finite() && lat_deg.abs() <= 90.0 && lon_deg.is_finite()) {
        return Err(invalid(
            "--lat/--lon",
            format!("{lat_deg}, {lon_deg}"),
            "latitude must be in [-90, 90] and longitude finite".into(),
        ));
    }
    let bytes = read_bytes(Path::new(path), "GRIB2", MAX_GRIB_BYTES)?;
    let field = GfsField::from_files(vec![(path.to_string(), bytes)]).map_err(|e| unusable(path, "file", path, e))?;
    if !field.covers(lat_deg, lon_deg) {
        return Err(invalid("--lat/--lon", format!("{lat_deg}, {lon_deg}"), "outside the file's grid".into()));
    }
    let (t0, t1) = field.time_span_unix_s();
    let t = match time_utc {
        Some(s) => UtcInstant::parse(s).map_err(|e| unusable(path, "--time", s, e))?.unix_seconds(),
        None => t0,
    };
    let mut notes = Vec::new();
    if t < t0 || t > t1 {
        notes.push(format!(
            "the file is valid {} to {}; the nearest forecast is shown",
            UtcInstant::from_unix_seconds(t0),
            UtcInstant::from_unix_seconds(t1)
        ));
    }
    let rows = field
        .levels_at(t, lat_deg, lon_deg)
        .into_iter()
        .map(|(p, z, tk, u, v)| {
            let (speed, from) = speed_and_direction_from(u, v);
            ProfileRow {
                altitude_m: z,
                pressure_pa: Some(p),
                temperature_k: Some(tk),
                u_m_s: Some(u),
                v_m_s: Some(v),
                speed_m_s: Some(speed),
                direction_from_deg: Some(from),
                below_ground: None,
            }
        })
        .collect();
    let mut p = Profile {
        source: path.to_string(),
        station: "GFS".into(),
        time_utc: Some(UtcInstant::from_unix_seconds(t.clamp(t0, t1)).to_string()),
        latitude_deg: lat_deg,
        longitude_deg: lon_deg,
        rows,
        ground_m: None,
        ground_source: None,
        notes,
    };
    if let Some(z) = field.surface_altitude_m(t, lat_deg, lon_deg) {
        p.set_ground(z, "the forecast's surface height at the point".into());
    }
    Ok(p)
}

/// The profile of a weather file: a GRIB2 file (it starts with `GRIB`) needs the column's `lat`/`lon`;
/// a sounding is one column (the position, if given, is noted as ignored). `time` picks a sounding of
/// an IGRA2 file or the valid time of a forecast. Levels below the ground are flagged: the ground is
/// `ground_m` (the launch elevation) when given, else a GFS file's surface height if it has one.
///
/// ```
/// let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/data/sounding-boise-2010120911.csv");
/// let p = zpb::weather_profile(file, None, None, None, Some(874.0))?;
/// assert!(p.rows.len() > 50 && p.rows.iter().any(|r| r.below_ground == Some(false)));
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn profile(
    path: &str,
    lat_deg: Option<f64>,
    lon_deg: Option<f64>,
    time_utc: Option<&str>,
    ground_m: Option<f64>,
) -> Result<Profile, ZpbError> {
    let mut p = profile_of_file(path, lat_deg, lon_deg, time_utc)?;
    match ground_m {
        Some(z) => {
            let (lo, hi) = GROUND_ELEVATION_RANGE_M;
            if !(z.is_finite() && (lo..=hi).contains(&z)) {
                return Err(ZpbError::Invalid {
                    path: path.into(),
                    field: "--ground-m".into(),
                    value: z.to_string(),
                    rule: format!("the ground elevation must be in [{lo}, {hi}] m"),
                });
            }
            p.notes.retain(|n| !n.starts_with("ground at "));
            p.set_ground(z, "--ground-m".into());
        }
        None if p.ground_m.is_none() && p.station == "GFS" => {
            p.notes.push("ground unknown: give --ground-m (the launch elevation) to flag levels below it".into())
        }
        None => {}
    }
    Ok(p)
}

fn profile_of_file(
    path: &str,
    lat_deg: Option<f64>,
    lon_deg: Option<f64>,
    time_utc: Option<&str>,
) -> Result<Profile, ZpbError> {
    let invalid = |field: &str, rule: &str| ZpbError::Invalid {
        path: path.into(),
        field: field.into(),
        value: format!("{lat_deg:?}, {lon_deg:?}"),
        rule: rule.into(),
    };
    if is_grib(path) {
        return match (lat_deg, lon_deg) {
            (Some(la), Some(lo)) => gfs_profile(path, la, lo, time_utc),
            _ => {
                Err(invalid("--lat/--lon", "a GRIB2 file holds a grid: give the column with --lat and --lon (degrees)"))
            }
        };
    }
    let lower = path.to_lowercase();
    if [".grib2", ".grb2", ".grib", ".grb"].iter().any(|e| lower.ends_with(e)) {
        return Err(ZpbError::Invalid {
            path: path.into(),
            field: "file".into(),
            value: path.into(),
            rule: "named like a GRIB file but it does not start with `GRIB`: not a GRIB2 file (truncated or another format)".into(),
        });
    }
    let mut p = sounding_profile(path, time_utc)?;
    if lat_deg.is_some() || lon_deg.is_some() {
        p.notes.push("a sounding is one column; --lat/--lon are ignored".into());
    }
    Ok(p)
}

/// True when the file starts with the GRIB indicator.
fn is_grib(path: &str) -> bool {
    std::fs::File::open(path)
        .and_then(|mut f| {
            let mut magic = [0u8; 4];
            std::io::Read::read_exact(&mut f, &mut magic).map(|_| &magic == b"GRIB")
        })
        .unwrap_or(false)
}

/// The profile of a sounding file as the simulator will use it: at every level with a height, the
/// interpolated wind and (where the sounding has enough thermodynamic levels) pressure and
/// temperature.
fn sounding_profile(path: &str, time_utc: Option<&str>) -> Result<Profile, ZpbError> {
    let text = read_text(Path::new(path), "sounding", MAX_SOUNDING_BYTES)?;
    let invalid = |field: &str, value: &str, rule: String| ZpbError::Invalid {
        path: path.into(),
        field: field.into(),
        value: value.into(),
        rule,
    };
    let format = if path.to_lowercase().ends_with(".csv") {
        SoundingFormat::WyomingCsv
    } else if text.starts_with('#') {
        SoundingFormat::Igra2
    } else {
        return Err(invalid("file", path, "not a sounding: expected a University of Wyoming CSV (.csv) or an IGRA2 data file (header lines starting with `#`)".into()));
    };
    let select = match time_utc {
        Some(t) => Some(UtcInstant::parse(t).map_err(|e| unusable(path, "--time", t, e))?),
        None => None,
    };
    let s = Sounding::parse(&text, format, path, select).map_err(|e| unusable(path, "file", path, e))?;
    let wind = s.wind_table().ok().map(WindProfile::Table);
    let atm = s.atmosphere().ok();
    let mut rows: Vec<ProfileRow> = s
        .levels
        .iter()
        .filter_map(|l| l.altitude_m)
        .map(|z| {
            let w = wind.as_ref().map(|w| w.at(z));
            let a = atm.as_ref().map(|a| a.at(z));
            let sd = w.map(|w| speed_and_direction_from(w.east_m_s, w.north_m_s));
            ProfileRow {
                altitude_m: z,
                pressure_pa: a.map(|a| a.pressure_pa),
                temperature_k: a.map(|a| a.temperature_k),
                u_m_s: w.map(|w| w.east_m_s),
                v_m_s: w.map(|w| w.north_m_s),
                speed_m_s: sd.map(|x| x.0),
                direction_from_deg: sd.map(|x| x.1),
                below_ground: None,
            }
        })
        .collect();
    rows.sort_by(|a, b| a.altitude_m.total_cmp(&b.altitude_m));
    rows.dedup_by(|b, a| b.altitude_m <= a.altitude_m);
    let k = s.skipped;
    let notes = vec![format!(
        "{} levels read; missing values skipped: {} pressure, {} height, {} temperature, {} wind; {} levels dropped from the atmosphere (pressure not falling with height)",
        s.levels.len(),
        k.pressure,
        k.height,
        k.temperature,
        k.wind,
        atm.as_ref().map_or(0, |a| a.dropped_levels)
    )];
    Ok(Profile {
        source: path.to_string(),
        station: s.station.clone(),
        time_utc: s.time.map(|t| t.to_string()),
        latitude_deg: s.latitude_deg,
        longitude_deg: s.longitude_deg,
        rows,
        ground_m: None,
        ground_source: None,
        notes,
    })
}
