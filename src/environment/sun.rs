//! Sun position (NOAA algorithm by default, the paper's eqs 8–13 as an option), extraterrestrial
//! irradiance and the horizon dip seen from altitude.

use crate::environment::earth::{Latitude, MEAN_RADIUS_M};
use crate::environment::time::UtcInstant;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which solar-position formulas to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SunModel {
    /// NOAA solar-position algorithm (Meeus-based; NOAA Global Monitoring Laboratory spreadsheet).
    /// **[repair]** the default, because the paper's declination is up to ~1° off.
    #[default]
    Noaa,
    /// The paper's eqs 8–13 (Cooper declination, its equation of time), kept for comparison.
    Paper,
}

/// Where the Sun stands for an observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunPosition {
    /// Sine of the elevation above the local horizontal (no refraction): the flux terms, the air
    /// mass and the horizon test need only the sine, so the arcsine is taken on request.
    pub sin_elevation: f64,
    decl: Declination,
    hour_angle_rad: f64,
    latitude: Latitude,
}

impl SunPosition {
    #[cfg(test)]
    /// Elevation above the local horizontal (no refraction), rad.
    pub fn elevation_rad(&self) -> f64 {
        self.sin_elevation.asin()
    }

    #[cfg(test)]
    /// Azimuth from north, eastward, rad (0..2π): atan2(−sin H cos δ, sin δ cos φ − cos δ sin φ cos H).
    /// Computed on request; the flight needs only the elevation.
    pub fn azimuth_rad(&self) -> f64 {
        let (sl, cl) = (self.latitude.sin, self.latitude.cos);
        let (sd, cd) = (self.decl.sin, self.decl.cos);
        let (sh, ch) = self.hour_angle_rad.sin_cos();
        (-sh * cd).atan2(sd * cl - cd * sl * ch).rem_euclid(2.0 * PI)
    }
}

/// Earth's orbital eccentricity used by the paper's eq 13.
const PAPER_ECCENTRICITY: f64 = 0.016_722;
/// Solar constant, W/m² (paper, docs/MODEL.md §2.3).
pub const SOLAR_CONSTANT_W_M2: f64 = 1367.0;

/// The declination with its sine and cosine (tabulated together by [`SunEphemeris`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Declination {
    rad: f64,
    sin: f64,
    cos: f64,
}

fn position_from(decl: Declination, hour_angle_rad: f64, latitude: &Latitude) -> SunPosition {
    let cos_h = crate::numerics::sin_cos(hour_angle_rad).1;
    let sin_el = (latitude.sin * decl.sin + latitude.cos * decl.cos * cos_h).clamp(-1.0, 1.0);
    SunPosition { sin_elevation: sin_el, decl, hour_angle_rad, latitude: *latitude }
}

/// NOAA solar declination (rad) and equation of time (min); with the hour angle they give the
/// position to ~0.01° for 1800–2100 before refraction.
fn noaa_time_terms(instant: UtcInstant) -> (f64, f64) {
    let jd = instant.julian_day();
    let t = (jd - 2_451_545.0) / 36_525.0;
    let l0 = (280.466_46 + t * (36_000.769_83 + t * 0.000_303_2)).rem_euclid(360.0);
    let m = 357.529_11 + t * (35_999.050_29 - 0.000_153_7 * t);
    let e = 0.016_708_634 - t * (0.000_042_037 + 0.000_000_126_7 * t);
    let mr = m.to_radians();
    let c = mr.sin() * (1.914_602 - t * (0.004_817 + 0.000_014 * t))
        + (2.0 * mr).sin() * (0.019_993 - 0.000_101 * t)
        + (3.0 * mr).sin() * 0.000_289;
    let true_long = l0 + c;
    let omega = (125.04 - 1934.136 * t).to_radians();
    let app_long = (true_long - 0.005_69 - 0.004_78 * omega.sin()).to_radians();
    let eps0 = 23.0 + (26.0 + (21.448 - t * (46.815 + t * (0.000_59 - t * 0.001_813))) / 60.0) / 60.0;
    let eps = (eps0 + 0.002_56 * omega.cos()).to_radians();
    let decl = (eps.sin() * app_long.sin()).asin();
    let y = (eps / 2.0).tan().powi(2);
    let l0r = l0.to_radians();
    let eot_min = 4.0
        * (y * (2.0 * l0r).sin() - 2.0 * e * mr.sin() + 4.0 * e * y * mr.sin() * (2.0 * l0r).cos()
            - 0.5 * y * y * (4.0 * l0r).sin()
            - 1.25 * e * e * (2.0 * mr).sin())
        .to_degrees();
    (decl, eot_min)
}

/// The paper's eqs 9, 12 and 13: declination (rad) and time difference ΔTH (min). The day number is
/// taken continuously (day of year plus fraction), so that the right-hand side has no jump at
/// midnight.
fn paper_time_terms(instant: UtcInstant) -> (f64, f64) {
    let n = instant.day_of_year();
    let decl = (23.45 * (2.0 * PI * (n + 284.0) / 365.0).sin()).to_radians();
    let x = 2.0 * PI * n / 365.0;
    let e = PAPER_ECCENTRICITY;
    let w = x + 2.0 * e * x.sin() + 1.25 * e * e * (2.0 * x).sin();
    let dth_min = -0.00167 + 7.36629 * (w + 1.4981).cos()
        - 9.92745 * (2.0 * w - 1.26155).cos()
        - 0.32123 * (3.0 * w - 1.15710).cos();
    (decl, dth_min)
}

/// Position from declination, equation of time (min), UTC time of day (h) and place. True solar time
/// is UTC + 4 min per degree of longitude + equation of time (the paper's eq 11 with the time-zone
/// terms cancelled, docs/MODEL.md §2.3; the NOAA algorithm's true solar time); hour angle eq 10.
fn position_at(decl: Declination, eot_min: f64, utc_hours: f64, latitude: &Latitude, lon_rad: f64) -> SunPosition {
    let tst_min = utc_hours * 60.0 + 4.0 * lon_rad.to_degrees() + eot_min;
    let hour_angle = (tst_min / 4.0 - 180.0).to_radians();
    position_from(decl, hour_angle, latitude)
}

fn declination(rad: f64) -> Declination {
    let (sin, cos) = rad.sin_cos();
    Declination { rad, sin, cos }
}

impl SunModel {
    /// The time-only terms: declination (rad) and equation of time (min).
    pub fn time_terms(self, instant: UtcInstant) -> (f64, f64) {
        match self {
            SunModel::Noaa => noaa_time_terms(instant),
            SunModel::Paper => paper_time_terms(instant),
        }
    }

    #[cfg(test)]
    /// Sun position at an instant and place.
    pub fn position(self, instant: UtcInstant, lat_rad: f64, lon_rad: f64) -> SunPosition {
        let (decl, eot) = self.time_terms(instant);
        position_at(declination(decl), eot, instant.utc_hours(), &Latitude::new(lat_rad), lon_rad)
    }
}

/// Spacing of the tabulated time terms, s. Declination, equation of time and irradiance have second
/// derivatives below 0.01°/day², 0.02 min/day² and 0.3 W/m²/day², so linear interpolation over 10 min
/// is exact to ~1e-7° and ~1e-5 W/m².
const EPHEMERIS_STEP_S: f64 = 600.0;

/// The Sun's time-only terms tabulated over a flight, so that a right-hand-side evaluation needs only
/// the place-dependent trigonometry. Outside the table the terms are computed directly.
#[derive(Debug, Clone, PartialEq)]
pub struct SunEphemeris {
    model: SunModel,
    start: UtcInstant,
    /// (declination rad, its sine, its cosine, equation of time min, irradiance W/m²) every
    /// EPHEMERIS_STEP_S from `start` (the sine and cosine interpolated like the angle: the same
    /// second-derivative bound applies to them).
    table: Vec<[f64; 5]>,
    /// `start`'s hours into its UTC day.
    start_utc_hours: f64,
}

impl SunEphemeris {
    /// Tabulates `model` from `start` over `span_s` seconds.
    pub fn new(model: SunModel, start: UtcInstant, span_s: f64) -> Self {
        let n = (span_s.max(0.0) / EPHEMERIS_STEP_S).ceil() as usize + 2;
        let table = (0..n)
            .map(|k| {
                let t = start.plus_seconds(k as f64 * EPHEMERIS_STEP_S);
                let (d, e) = model.time_terms(t);
                let (sd, cd) = d.sin_cos();
                [d, sd, cd, e, irradiance_w_m2(t)]
            })
            .collect();
        Self { model, start, table, start_utc_hours: start.utc_hours() }
    }

    pub fn model(&self) -> SunModel {
        self.model
    }

    /// Sun position and extraterrestrial irradiance (W/m²) `t_s` seconds after the table's start.
    pub fn at(&self, t_s: f64, latitude: &Latitude, lon_rad: f64) -> (SunPosition, f64) {
        // Hours of the UTC day, not reduced to 0–24: the hour angle enters only through sines and
        // cosines, so the calendar need not be recomputed at every evaluation.
        let x = t_s / EPHEMERIS_STEP_S;
        // `x as usize` is floor(x) for x ≥ 0 (without a libm call on baseline x86-64).
        let (decl, eot, irradiance, utc_hours) = if x >= 0.0 && (x as usize) + 1 < self.table.len() {
            let k = x as usize;
            let (a, b) = (self.table[k], self.table[k + 1]);
            let w = x - k as f64;
            let t: [f64; 5] = std::array::from_fn(|j| a[j] + w * (b[j] - a[j]));
            (Declination { rad: t[0], sin: t[1], cos: t[2] }, t[3], t[4], self.start_utc_hours + t_s / 3600.0)
        } else {
            // Beyond the table: exactly what [`SunModel::position`] gives.
            let instant = self.start.plus_seconds(t_s);
            let (d, e) = self.model.time_terms(instant);
            (declination(d), e, irradiance_w_m2(instant), instant.utc_hours())
        };
        (position_at(decl, eot, utc_hours, latitude, lon_rad), irradiance)
    }
}

/// Extraterrestrial irradiance, W/m²: 1367 (1 + 0.033 cos(2πN/365)) (docs/MODEL.md §2.3).
pub fn irradiance_w_m2(instant: UtcInstant) -> f64 {
    SOLAR_CONSTANT_W_M2 * (1.0 + 0.033 * (2.0 * PI * instant.day_of_year() / 365.0).cos())
}

#[cfg(test)]
/// Depression of the visible horizon below the horizontal at `altitude_m`, rad:
/// acos(R_e/(R_e + z)); 4.5° at 20 km. **[repair]** the paper switches the Sun off at h = 0.
pub fn horizon_dip_rad(altitude_m: f64) -> f64 {
    (MEAN_RADIUS_M / (MEAN_RADIUS_M + altitude_m.max(0.0))).acos()
}

/// Sine of [`horizon_dip_rad`]: √(1 − (R_e/(R_e + z))²) = √(z (2R_e + z))/(R_e + z).
pub fn horizon_dip_sine(altitude_m: f64) -> f64 {
    let z = altitude_m.max(0.0);
    (z * (2.0 * MEAN_RADIUS_M + z)).sqrt() / (MEAN_RADIUS_M + z)
}

/// Whether the Sun whose elevation has sine `sin_elevation` is above the horizon dipped for
/// `altitude_m`: elevation > −dip, compared as sines (both angles lie in [−90°, 90°], where the sine
/// increases), so that neither arcsine nor arccosine is needed.
pub fn sun_visible(sin_elevation: f64, altitude_m: f64) -> bool {
    sin_elevation > 0.0 || sin_elevation > -horizon_dip_sine(altitude_m)
}
