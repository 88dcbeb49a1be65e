//! Sun position (NOAA algorithm by default, the paper's eqs 8–13 as an option), extraterrestrial
//! irradiance and the horizon dip seen from altitude.

use crate::earth::MEAN_RADIUS_M;
use crate::time::UtcInstant;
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
    /// Elevation above the local horizontal (no refraction), rad.
    pub elevation_rad: f64,
    /// Azimuth from north, eastward, rad (0..2π).
    pub azimuth_rad: f64,
}

/// Earth's orbital eccentricity used by the paper's eq 13.
const PAPER_ECCENTRICITY: f64 = 0.016_722;
/// Solar constant, W/m² (paper, MODEL.md §2.3).
pub const SOLAR_CONSTANT_W_M2: f64 = 1367.0;

fn position_from(decl_rad: f64, hour_angle_rad: f64, lat_rad: f64) -> SunPosition {
    let (sl, cl) = lat_rad.sin_cos();
    let (sd, cd) = decl_rad.sin_cos();
    let (sh, ch) = hour_angle_rad.sin_cos();
    let sin_el = (sl * sd + cl * cd * ch).clamp(-1.0, 1.0);
    // Azimuth from north: atan2(−sin H cos δ, sin δ cos φ − cos δ sin φ cos H).
    let az = (-sh * cd).atan2(sd * cl - cd * sl * ch).rem_euclid(2.0 * PI);
    SunPosition { elevation_rad: sin_el.asin(), azimuth_rad: az }
}

/// NOAA solar position (declination, equation of time, hour angle); accurate to ~0.01° for
/// 1800–2100 before refraction.
fn noaa(instant: UtcInstant, lat_rad: f64, lon_rad: f64) -> SunPosition {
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
    let tst_min = instant.utc_hours() * 60.0 + eot_min + 4.0 * lon_rad.to_degrees();
    let hour_angle = (tst_min / 4.0 - 180.0).to_radians();
    position_from(decl, hour_angle, lat_rad)
}

/// The paper's eqs 8–13. The day number is taken continuously (day of year plus fraction), so that
/// the right-hand side has no jump at midnight.
fn paper(instant: UtcInstant, lat_rad: f64, lon_rad: f64) -> SunPosition {
    let n = instant.day_of_year();
    let decl = (23.45 * (2.0 * PI * (n + 284.0) / 365.0).sin()).to_radians();
    let x = 2.0 * PI * n / 365.0;
    let e = PAPER_ECCENTRICITY;
    let w = x + 2.0 * e * x.sin() + 1.25 * e * e * (2.0 * x).sin();
    let dth_min = -0.00167 + 7.36629 * (w + 1.4981).cos()
        - 9.92745 * (2.0 * w - 1.26155).cos()
        - 0.32123 * (3.0 * w - 1.15710).cos();
    // Eq 11 with the time-zone terms cancelled: TST = UTC + λ/15 + ΔTH/60 (MODEL.md §2.3).
    let tst_h = instant.utc_hours() + lon_rad.to_degrees() / 15.0 + dth_min / 60.0;
    let hour_angle = ((tst_h - 12.0) * 15.0).to_radians();
    position_from(decl, hour_angle, lat_rad)
}

impl SunModel {
    /// Sun position at an instant and place.
    pub fn position(self, instant: UtcInstant, lat_rad: f64, lon_rad: f64) -> SunPosition {
        match self {
            SunModel::Noaa => noaa(instant, lat_rad, lon_rad),
            SunModel::Paper => paper(instant, lat_rad, lon_rad),
        }
    }
}

/// Extraterrestrial irradiance, W/m²: 1367 (1 + 0.033 cos(2πN/365)) (MODEL.md §2.3).
pub fn irradiance_w_m2(instant: UtcInstant) -> f64 {
    SOLAR_CONSTANT_W_M2 * (1.0 + 0.033 * (2.0 * PI * instant.day_of_year() / 365.0).cos())
}

/// Depression of the visible horizon below the horizontal at `altitude_m`, rad:
/// acos(R_e/(R_e + z)); 4.5° at 20 km. **[repair]** the paper switches the Sun off at h = 0.
pub fn horizon_dip_rad(altitude_m: f64) -> f64 {
    (MEAN_RADIUS_M / (MEAN_RADIUS_M + altitude_m.max(0.0))).acos()
}
