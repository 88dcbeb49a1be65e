//! Everything outside the balloon at one point in space and time: atmosphere, gravity, wind, Sun and
//! the radiative environment. Built only from the environment modules; it never sees the balloon.

use crate::environment::atmosphere::{AirState, Ussa1976, P0_PA};
use crate::environment::earth::{self, Latitude};
use crate::environment::ground::{GroundHeight, GroundModel};
use crate::environment::radiation::{self, RadiativeEnvironment};
use crate::environment::sun::{self, SunEphemeris};
use crate::environment::terrain::DemMiss;
use crate::environment::time::UtcInstant;
use crate::environment::weather::gfs::{GfsField, OutsideBox};
use crate::environment::weather::sounding::SoundingAtmosphere;
use crate::environment::wind::{WindProfile, WindVector};
use std::sync::Arc;

/// The ground under the flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// The launch altitude, and the ground everywhere when neither a DEM nor a forecast orography
    /// gives it ([`GroundModel::flat_m`]), m.
    pub elevation_m: f64,
    /// Surface temperature, also the Earth's infrared temperature T_earth, K.
    pub temperature_k: f64,
    pub albedo: f64,
    pub ir_emissivity: f64,
}

/// The atmosphere a flight flies through.
#[derive(Debug, Clone, PartialEq)]
pub enum Atmosphere {
    Standard(Ussa1976),
    /// A radiosonde profile below its top, blended into USSA-1976 above it.
    Sounding(SoundingAtmosphere),
    /// A GFS forecast field (shared with the wind when both come from it).
    Gfs(Arc<GfsField>),
}

/// The wind a flight drifts with.
#[derive(Debug, Clone, PartialEq)]
pub enum Wind {
    /// A profile in altitude only (paper fit, table, sounding).
    Profile(WindProfile),
    Gfs(Arc<GfsField>),
}

/// The environment a flight happens in.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    pub atmosphere: Atmosphere,
    pub wind: Wind,
    /// The Sun over the flight (tabulated from the launch time).
    pub sun: SunEphemeris,
    pub launch_time: UtcInstant,
    /// None as read from a scenario; Monte Carlo sets it.
    pub wind_perturbation: Option<WindPerturbation>,
    /// A wind error growing with the forecast's lead time: None as read from a scenario; a Monte
    /// Carlo with `wind: lead_time` sets it.
    pub wind_error: Option<LeadTimeWindError>,
    pub ground: Ground,
    /// The height of the ground under any point, with its source (DEM, forecast orography, flat).
    pub ground_model: GroundModel,
    /// What a flight that leaves a regional forecast's box meets: `error` if either GFS source of
    /// the scenario says so, else the edges held.
    pub outside_box: OutsideBox,
}

/// A change to the wind for dispersion studies: every wind vector is scaled and rotated, by a factor
/// and an angle for the whole flight times one per altitude band. Angles are given in degrees
/// (as a scenario file writes them) and turned into radians once, here.
#[derive(Debug, Clone, PartialEq)]
pub struct WindPerturbation {
    speed_scale: f64,
    /// Rotation of the wind vector, degrees and rad, clockwise seen from above (a positive angle
    /// veers the wind).
    rotation_deg: f64,
    rotation_rad: f64,
    /// Height of the altitude bands, m; band k covers [k·band, (k+1)·band).
    band_m: f64,
    /// Per band (from the ground up): (speed scale, rotation degrees, rotation rad); the last
    /// applies above.
    bands: Vec<(f64, f64, f64)>,
}

impl WindPerturbation {
    /// Scale `speed_scale` and rotation `rotation_deg` for the whole flight; per band of height
    /// `band_m` (from the ground up) its own (speed scale, rotation degrees).
    pub fn new(speed_scale: f64, rotation_deg: f64, band_m: f64, bands: Vec<(f64, f64)>) -> Self {
        Self {
            speed_scale,
            rotation_deg,
            rotation_rad: rotation_deg.to_radians(),
            band_m,
            bands: bands.into_iter().map(|(s, d)| (s, d, d.to_radians())).collect(),
        }
    }

    pub fn speed_scale(&self) -> f64 {
        self.speed_scale
    }

    pub fn rotation_deg(&self) -> f64 {
        self.rotation_deg
    }

    pub fn band_m(&self) -> f64 {
        self.band_m
    }

    /// Per band: (speed scale, rotation degrees).
    pub fn bands_deg(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.bands.iter().map(|&(s, d, _)| (s, d))
    }

    fn apply(&self, w: WindVector, altitude_m: f64) -> WindVector {
        let k = ((altitude_m.max(0.0) / self.band_m) as usize).min(self.bands.len().saturating_sub(1));
        let (bs, br) = self.bands.get(k).map_or((1.0, 0.0), |&(s, _, r)| (s, r));
        let (scale, rot) = (self.speed_scale * bs, self.rotation_rad + br);
        let (s, c) = rot.sin_cos();
        // The direction the wind blows toward turns clockwise by `rot`.
        WindVector {
            east_m_s: scale * (w.east_m_s * c + w.north_m_s * s),
            north_m_s: scale * (w.north_m_s * c - w.east_m_s * s),
        }
    }
}

/// A wind error that grows with the forecast's lead time: per altitude band one standard-normal
/// vector (east, north) for the whole flight, scaled by the forecast's error standard deviation (per
/// component) at the lead time of the moment. The errors are thus correlated in time and, within a
/// band, in height, and grow as the flight goes further from the run's analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct LeadTimeWindError {
    /// The forecast's run (reference time), Unix s.
    pub run_unix_s: f64,
    /// (lead after the run s, standard deviation per component m/s), leads increasing; linear
    /// between rows, the ends held.
    pub sd_by_lead: Vec<(f64, f64)>,
    /// Height of the altitude bands, m; band k covers [k·band, (k+1)·band).
    pub band_m: f64,
    /// Per band (from the ground up): the standard-normal (east, north) draws; the last applies above.
    pub bands: Vec<(f64, f64)>,
}

impl LeadTimeWindError {
    /// The standard deviation per component at `lead_s` after the run, m/s.
    pub fn sd_m_s(&self, lead_s: f64) -> f64 {
        let rows = &self.sd_by_lead;
        match rows.iter().position(|r| r.0 > lead_s) {
            None => rows.last().map_or(0.0, |r| r.1),
            Some(0) => rows[0].1,
            Some(k) => {
                let (a, b) = (rows[k - 1], rows[k]);
                a.1 + (lead_s - a.0) / (b.0 - a.0) * (b.1 - a.1)
            }
        }
    }

    fn apply(&self, w: WindVector, unix_s: f64, altitude_m: f64) -> WindVector {
        let k = ((altitude_m.max(0.0) / self.band_m) as usize).min(self.bands.len().saturating_sub(1));
        let (ne, nn) = self.bands.get(k).copied().unwrap_or((0.0, 0.0));
        let sd = self.sd_m_s(unix_s - self.run_unix_s);
        WindVector { east_m_s: w.east_m_s + sd * ne, north_m_s: w.north_m_s + sd * nn }
    }
}

/// Ambient conditions at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ambient {
    pub air: AirState,
    pub gravity_m_s2: f64,
    /// The point's latitude with its sine and cosine (for the radii of curvature and the
    /// longitude rate).
    pub latitude: Latitude,
    pub wind: WindVector,
    pub radiative: RadiativeEnvironment,
}

impl Environment {
    /// The GFS fields the flight reads (the atmosphere's and the wind's, once when shared).
    pub fn gfs_fields(&self) -> Vec<&Arc<GfsField>> {
        let mut v = Vec::new();
        if let Atmosphere::Gfs(a) = &self.atmosphere {
            v.push(a);
        }
        if let Wind::Gfs(w) = &self.wind {
            if !v.iter().any(|a| Arc::ptr_eq(a, w)) {
                v.push(w);
            }
        }
        v
    }

    /// Whether the flight stops where it leaves a regional forecast's box.
    pub fn stops_outside_weather_box(&self) -> bool {
        self.outside_box == OutsideBox::Error && self.gfs_fields().iter().any(|g| !g.is_global())
    }

    /// How far inside every regional forecast's box a point is, degrees (None: no regional field).
    pub fn weather_box_margin_deg(&self, lat_deg: f64, lon_deg: f64) -> Option<f64> {
        self.gfs_fields()
            .iter()
            .filter(|g| !g.is_global())
            .map(|g| g.box_margin_deg(lat_deg, lon_deg))
            .min_by(f64::total_cmp)
    }

    /// The ground under a point (radians): its height and source ([`GroundModel::at`]).
    pub fn ground_at(&self, latitude_rad: f64, longitude_rad: f64) -> Result<GroundHeight, DemMiss> {
        self.ground_model.at(latitude_rad.to_degrees(), longitude_rad.to_degrees())
    }

    /// Air and wind `t_s` seconds after launch at latitude/longitude (rad) and altitude (m); a GFS
    /// field that serves both is evaluated once.
    pub fn air_and_wind(
        &self,
        t_s: f64,
        latitude_rad: f64,
        longitude_rad: f64,
        altitude_m: f64,
    ) -> (AirState, WindVector) {
        let unix_s = self.launch_time.unix_seconds() + t_s;
        let (lat, lon) = (latitude_rad.to_degrees(), longitude_rad.to_degrees());
        let perturb = |w: WindVector| {
            let w = match &self.wind_perturbation {
                Some(p) => p.apply(w, altitude_m),
                None => w,
            };
            match &self.wind_error {
                Some(e) => e.apply(w, unix_s, altitude_m),
                None => w,
            }
        };
        if let (Atmosphere::Gfs(a), Wind::Gfs(w)) = (&self.atmosphere, &self.wind) {
            if Arc::ptr_eq(a, w) {
                let (air, wind) = a.at(unix_s, lat, lon, altitude_m);
                return (air, perturb(wind));
            }
        }
        let air = self.air(t_s, latitude_rad, longitude_rad, altitude_m);
        let wind = match &self.wind {
            Wind::Profile(p) => p.at(altitude_m),
            Wind::Gfs(f) => f.at(unix_s, lat, lon, altitude_m).1,
        };
        (air, perturb(wind))
    }

    /// The air `t_s` seconds after launch at a place and altitude (the wind is not evaluated).
    pub fn air(&self, t_s: f64, latitude_rad: f64, longitude_rad: f64, altitude_m: f64) -> AirState {
        let unix_s = || self.launch_time.unix_seconds() + t_s;
        match &self.atmosphere {
            Atmosphere::Standard(a) => a.at(altitude_m),
            Atmosphere::Sounding(a) => a.at(altitude_m),
            Atmosphere::Gfs(f) => f.at(unix_s(), latitude_rad.to_degrees(), longitude_rad.to_degrees(), altitude_m).0,
        }
    }

    /// Ambient conditions `t_s` seconds after launch at latitude/longitude (rad) and altitude (m).
    pub fn ambient(&self, t_s: f64, latitude_rad: f64, longitude_rad: f64, altitude_m: f64) -> Ambient {
        let (air, wind) = self.air_and_wind(t_s, latitude_rad, longitude_rad, altitude_m);
        let latitude = Latitude::new(latitude_rad);
        let (sun_pos, irradiance_w_m2) = self.sun.at(t_s, &latitude, longitude_rad);
        let sin_elevation = sun_pos.sin_elevation;
        let p_ratio = air.pressure_pa / P0_PA;
        let air_mass = radiation::air_mass_from_sine(sin_elevation, p_ratio);
        Ambient {
            air,
            gravity_m_s2: earth::gravity_at(&latitude, altitude_m),
            latitude,
            wind,
            radiative: RadiativeEnvironment {
                irradiance_w_m2,
                sun_visible: sun::sun_visible(sin_elevation, altitude_m),
                sin_solar_elevation: sin_elevation,
                air_mass,
                direct_transmittance: radiation::direct_transmittance(air_mass),
                ir_transmittance: radiation::ir_transmittance(p_ratio),
                view_factor: radiation::earth_view_factor(altitude_m),
                ground_albedo: self.ground.albedo,
                ground_ir_emissivity: self.ground.ir_emissivity,
                ground_temperature_k: self.ground.temperature_k,
                air_temperature_k: air.temperature_k,
            },
        }
    }
}
