//! Kinematic flight profiles, as the tawhiri predictor (CUSF/SondeHub) flies them: the balloon's
//! vertical speed is prescribed, not computed from its physics, and it drifts with the wind.
//!
//! Two profiles, with tawhiri's names (its `tawhiri/models.py`):
//! - **standard** (`standard_profile`): ascent at a constant rate (`make_constant_ascent`) to the
//!   burst altitude, then descent under a parachute whose sea-level descent rate v0 is scaled with the
//!   air density (`make_drag_descent`): v(z) = v0·sqrt(ρ0/ρ(z)), the terminal speed of a fixed drag
//!   area, until the track reaches the ground;
//! - **float** (`float_profile`): ascent at a constant rate to the float altitude, then drift at that
//!   altitude until the stop time.
//!
//! The winds and the air are zpb's configured weather (a scenario's `atmosphere`, `wind` and
//! `terrain`: the paper fit, a wind table, a sounding or GFS), through the same
//! [`Environment`](crate::environment::Environment) the balloon flights use, and the horizontal
//! motion is that of zpb's flights (WGS-84 radii of curvature at the balloon's height, MODEL.md eqs
//! 45–48). Where zpb differs from tawhiri (deviations, each for a stated reason):
//! - the density ρ(z) is the configured atmosphere's at the balloon (tawhiri: NASA's standard
//!   atmosphere fit whatever the forecast), and ρ0 is USSA-1976's sea-level 1.2250 kg/m³, so v0 is
//!   the descent rate at sea level in the standard atmosphere (tawhiri's constant 1.1045 = sqrt(1.2200)
//!   against its own sea-level density 1.2252 makes its sea-level rate 0.2 % below v0);
//! - fourth-order Runge–Kutta as tawhiri, on 60 s steps, but shortened so that no step descends more
//!   than [`MAX_STEP_DROP_M`] (tawhiri's 60 s steps fall 5 km at once just after a 30 km burst); the
//!   touchdown is located on the trajectory by bisection of the step length (tawhiri: linear
//!   interpolation between two steps);
//! - the ground is the scenario's DEM (`terrain`) where it has one, else its `ground.elevation_m`
//!   everywhere (tawhiri: its own elevation data set);
//! - parameters outside physical ranges are refused, not clipped (SondeHub clips rates below 0.2 m/s).

use crate::config::scenario::{Scenario, MAX_TIME_LIMIT_S};
use crate::environment::earth::{self, Latitude, MAX_LATITUDE_DEG};
use crate::environment::terrain::DemMiss;
use crate::environment::time::UtcInstant;
use crate::environment::weather::gfs::{GfsField, OutsideTime};
use crate::environment::wind::{WindProfile, PAPER_FIT_RANGE_M};
use crate::environment::{Environment, Wind};
use std::sync::Arc;

/// USSA-1976 sea-level density, kg/m³ (U.S. Standard Atmosphere 1976, Table I): the ρ0 of the
/// descent law.
pub const SEA_LEVEL_DENSITY_KG_M3: f64 = 1.2250;
/// Integration step, s (tawhiri's `rk4(..., dt=60.0)`), and the spacing of the trajectory points.
pub const STEP_S: f64 = 60.0;
/// Largest descent per step, m: the step is shortened where the descent is fast.
pub const MAX_STEP_DROP_M: f64 = 250.0;
/// Highest launch, burst or float altitude, m: above the highest balloon flight (53.0 km, BU60-1,
/// 2002) and well inside the atmosphere model (86 km).
pub const MAX_ALTITUDE_M: f64 = 60_000.0;
/// Lowest launch altitude, m (as a scenario's ground: the Dead Sea shore is at −430 m).
pub const MIN_ALTITUDE_M: f64 = -500.0;
/// Allowed ascent rates, m/s.
pub const ASCENT_RATE_M_S: (f64, f64) = (0.1, 50.0);
/// Allowed sea-level descent rates, m/s.
pub const DESCENT_RATE_M_S: (f64, f64) = (0.1, 100.0);

/// Where and when the prediction starts: a launch, or the balloon's current position during a flight
/// (as chase software re-requests it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Launch {
    pub time: UtcInstant,
    /// Degrees north, within ±85° (zpb's polar limit).
    pub latitude_deg: f64,
    /// Degrees east, in [−180, 360) (tawhiri takes 0–360).
    pub longitude_deg: f64,
    /// Metres above sea level; `None`: the ground there (the DEM's, else the scenario's ground).
    pub altitude_m: Option<f64>,
}

/// The vertical profile to fly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// Ascent at `ascent_rate`, burst at `burst_altitude`, descent at `descent_rate` (at sea level).
    Standard { ascent_rate_m_s: f64, burst_altitude_m: f64, descent_rate_m_s: f64 },
    /// Ascent at `ascent_rate` to `float_altitude`, then float until `stop`.
    Float { ascent_rate_m_s: f64, float_altitude_m: f64, stop: UtcInstant },
}

/// A prediction request: launch and profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileRequest {
    pub launch: Launch,
    pub profile: Profile,
}

/// A stage of the flight (tawhiri's stage names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageKind {
    Ascent,
    Descent,
    Float,
}

impl StageKind {
    pub fn as_str(self) -> &'static str {
        match self {
            StageKind::Ascent => "ascent",
            StageKind::Descent => "descent",
            StageKind::Float => "float",
        }
    }
}

/// One point of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    pub time: UtcInstant,
    pub latitude_deg: f64,
    /// Degrees east in [−180, 180).
    pub longitude_deg: f64,
    pub altitude_m: f64,
}

/// A stage and its trajectory; each stage starts where the one before ended (the point repeated, as
/// tawhiri does).
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    pub kind: StageKind,
    pub points: Vec<TrackPoint>,
}

/// Something the caller should know about the prediction, with how often it happened (tawhiri's
/// `warnings`: a name, a count and a description).
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileWarning {
    /// `altitude_too_high` (tawhiri's), `outside_forecast_area`, `outside_forecast_time`,
    /// `polar_limit`, `stopped_before_float`.
    pub name: &'static str,
    /// Steps it applied to (1 for a one-off event).
    pub count: usize,
    pub description: String,
}

/// The predicted flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The launch altitude flown (the request's, or the ground at the launch).
    pub launch_altitude_m: f64,
    /// The stages of the profile in order (standard: ascent, descent; float: ascent, float). A flight
    /// stopped at the polar limit has only the stages it began.
    pub stages: Vec<Stage>,
    pub warnings: Vec<ProfileWarning>,
}

/// Why a request cannot be predicted. Every variant is the request's doing (a value out of range,
/// or a flight the configured weather or terrain does not cover), never the predictor's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicError {
    /// A parameter outside its allowed range; `field` is the tawhiri parameter name.
    #[error("{field} = {value}: {rule}")]
    Invalid { field: &'static str, value: String, rule: String },
    /// The launch lies outside the configured forecast (its grid or, with `outside_time: error`, its
    /// valid times).
    #[error("{field} = {value}: {rule}")]
    OutsideWeather { field: &'static str, value: String, rule: String },
    /// The track came down over ground the configured DEM has no elevation for.
    #[error(
        "the descent reaches ground the configured terrain does not cover at {lat_deg:.4}° N, {lon_deg:.4}° E ({time})"
    )]
    NoGround {
        lat_deg: f64,
        lon_deg: f64,
        time: String,
        #[source]
        cause: DemMiss,
    },
}

fn invalid(field: &'static str, value: f64, rule: impl Into<String>) -> KinematicError {
    // As written in a request: 1e300 stays 1e300 (Display would print all 301 digits).
    let value =
        if value != 0.0 && !(1e-4..1e15).contains(&value.abs()) { format!("{value:e}") } else { value.to_string() };
    KinematicError::Invalid { field, value, rule: rule.into() }
}

fn in_range(field: &'static str, value: f64, (lo, hi): (f64, f64), unit: &str) -> Result<(), KinematicError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(invalid(field, value, format!("must be in [{lo}, {hi}] {unit}")))
    }
}

/// The descent speed at air density `density_kg_m3` of a parachute that descends at
/// `sea_level_rate_m_s` at sea level: v0·sqrt(ρ0/ρ) (the terminal speed of a fixed drag area).
pub fn descent_speed_m_s(sea_level_rate_m_s: f64, density_kg_m3: f64) -> f64 {
    sea_level_rate_m_s * (SEA_LEVEL_DENSITY_KG_M3 / density_kg_m3).sqrt()
}

/// The time the configured weather is for, as tawhiri's `dataset` (its forecast's model run): for
/// GFS the latest model run of its files (GRIB2 reference time), else the scenario's launch time.
pub fn dataset_time(weather: &Scenario) -> UtcInstant {
    let env = &weather.setup.environment;
    match gfs_of(env) {
        Some(f) => f.latest_run_unix_s().map_or(env.launch_time, UtcInstant::from_unix_seconds),
        None => env.launch_time,
    }
}

/// The GFS field the winds come from, if any.
fn gfs_of(env: &Environment) -> Option<&Arc<GfsField>> {
    match &env.wind {
        Wind::Gfs(f) => Some(f),
        Wind::Profile(_) => None,
    }
}

/// The position (latitude rad, longitude rad, altitude m) the integrator moves.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Position {
    lat_rad: f64,
    lon_rad: f64,
    altitude_m: f64,
}

impl Position {
    fn plus(self, k: f64, d: [f64; 3]) -> Self {
        Self {
            lat_rad: self.lat_rad + k * d[0],
            lon_rad: self.lon_rad + k * d[1],
            altitude_m: self.altitude_m + k * d[2],
        }
    }
}

/// The vertical law of a stage.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Vertical {
    Rate(f64),
    /// Descent with this sea-level rate, scaled with the air density.
    Drag(f64),
}

/// Flies profiles through one scenario's weather.
struct Flyer<'a> {
    env: &'a Environment,
    /// Unix time of the environment's t = 0.
    epoch_unix_s: f64,
    step_s: f64,
    gfs: Option<&'a GfsField>,
    /// Above this the winds are held at their top value (profiles; GFS: per point, see `wind_top_m`).
    profile_top_m: f64,
    counts: Counts,
}

/// Steps flown outside what the weather describes.
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    above_top: usize,
    outside_area: usize,
    outside_time: usize,
}

impl Flyer<'_> {
    /// d(lat, lon, altitude)/dt at `unix_s`: the wind over the WGS-84 radii at the balloon's height
    /// (as `sim::model`), and the stage's vertical speed.
    fn rates(&self, unix_s: f64, p: Position, vertical: Vertical) -> [f64; 3] {
        let (air, wind) = self.env.air_and_wind(unix_s - self.epoch_unix_s, p.lat_rad, p.lon_rad, p.altitude_m);
        let lat = Latitude::new(p.lat_rad);
        let vz = match vertical {
            Vertical::Rate(r) => r,
            Vertical::Drag(v0) => -descent_speed_m_s(v0, air.density_kg_m3),
        };
        [
            wind.north_m_s / (earth::meridian_radius_at(&lat) + p.altitude_m),
            wind.east_m_s / ((earth::normal_radius_at(&lat) + p.altitude_m) * lat.cos),
            vz,
        ]
    }

    /// One classical Runge–Kutta step of `h` seconds.
    fn rk4(&self, unix_s: f64, p: Position, h: f64, v: Vertical) -> Position {
        let k1 = self.rates(unix_s, p, v);
        let k2 = self.rates(unix_s + h / 2.0, p.plus(h / 2.0, k1), v);
        let k3 = self.rates(unix_s + h / 2.0, p.plus(h / 2.0, k2), v);
        let k4 = self.rates(unix_s + h, p.plus(h, k3), v);
        let d: [f64; 3] = std::array::from_fn(|i| (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0);
        p.plus(h, d)
    }

    /// Counts the weather's limits at the start of a step.
    fn note(&mut self, unix_s: f64, p: Position) {
        let (lat, lon) = (p.lat_rad.to_degrees(), p.lon_rad.to_degrees());
        let top = match self.gfs {
            Some(f) => f.levels_at(unix_s, lat, lon).last().map_or(f64::INFINITY, |l| l.1),
            None => self.profile_top_m,
        };
        self.counts.above_top += usize::from(p.altitude_m > top);
        if let Some(f) = self.gfs {
            self.counts.outside_area += usize::from(!f.covers(lat, lon));
            let (t0, t1) = f.time_span_unix_s();
            self.counts.outside_time += usize::from(unix_s < t0 || unix_s > t1);
        }
    }

    fn ground_m(&self, unix_s: f64, p: Position) -> Result<f64, KinematicError> {
        self.env.ground_at(p.lat_rad, p.lon_rad).map(|g| g.height_m).map_err(|cause| KinematicError::NoGround {
            lat_deg: p.lat_rad.to_degrees(),
            lon_deg: earth::normalize_lon_deg(p.lon_rad.to_degrees()),
            time: UtcInstant::from_unix_seconds(unix_s).format(1),
            cause,
        })
    }

    /// Flies one stage from (`unix_s`, `p`) until `end` says so; returns the points and whether the
    /// stage stopped at the polar limit.
    fn stage(
        &mut self,
        mut unix_s: f64,
        mut p: Position,
        vertical: Vertical,
        end: StageEnd,
    ) -> Result<(Vec<(f64, Position)>, bool), KinematicError> {
        let mut points = vec![(unix_s, p)];
        let polar = MAX_LATITUDE_DEG.to_radians();
        loop {
            if p.lat_rad.abs() >= polar {
                return Ok((points, true));
            }
            self.note(unix_s, p);
            let mut h = self.step_s;
            if let Vertical::Drag(v0) = vertical {
                let vz = self.rates(unix_s, p, Vertical::Drag(v0))[2].abs();
                h = h.min(MAX_STEP_DROP_M / vz.max(1e-9));
            }
            // Ends known in advance (an altitude at a constant rate, a time) cut the step exactly.
            let remaining = match (end, vertical) {
                (StageEnd::Altitude(z), Vertical::Rate(r)) => Some((z - p.altitude_m) / r),
                (StageEnd::Time(t), _) => Some(t - unix_s),
                _ => None,
            };
            if let Some(rest) = remaining {
                if rest <= 0.0 {
                    return Ok((points, false));
                }
                if rest <= h {
                    let last = self.rk4(unix_s, p, rest, vertical);
                    let last = match end {
                        StageEnd::Altitude(z) => Position { altitude_m: z, ..last },
                        _ => last,
                    };
                    points.push((unix_s + rest, last));
                    return Ok((points, false));
                }
            }
            let next = self.rk4(unix_s, p, h, vertical);
            if end == StageEnd::Ground {
                let above = |s: &Self, t: f64, q: Position| s.ground_m(t, q).map(|g| q.altitude_m - g);
                if above(self, unix_s + h, next)? <= 0.0 {
                    // Touchdown inside this step: bisect its length on the trajectory itself.
                    let (mut lo, mut hi) = (0.0, h);
                    for _ in 0..48 {
                        let mid = 0.5 * (lo + hi);
                        if above(self, unix_s + mid, self.rk4(unix_s, p, mid, vertical))? > 0.0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    let q = self.rk4(unix_s, p, hi, vertical);
                    let ground = self.ground_m(unix_s + hi, q)?;
                    points.push((unix_s + hi, Position { altitude_m: ground, ..q }));
                    return Ok((points, false));
                }
            }
            unix_s += h;
            p = next;
            points.push((unix_s, p));
        }
    }
}

/// How a stage ends.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StageEnd {
    /// Reaching this altitude (at a constant rate).
    Altitude(f64),
    /// At this Unix time.
    Time(f64),
    /// At the ground.
    Ground,
}

/// Checks a request against the allowed ranges and the weather's coverage; returns the launch
/// altitude to fly.
fn check(weather: &Scenario, req: &ProfileRequest) -> Result<f64, KinematicError> {
    let l = &req.launch;
    in_range("launch_latitude", l.latitude_deg, (-MAX_LATITUDE_DEG, MAX_LATITUDE_DEG), "degrees (zpb's polar limit)")?;
    if !(l.longitude_deg.is_finite() && (-180.0..360.0).contains(&l.longitude_deg)) {
        return Err(invalid("launch_longitude", l.longitude_deg, "must be in [-180, 360) degrees east"));
    }
    let env = &weather.setup.environment;
    if let Some(f) = gfs_of(env) {
        if !f.covers(l.latitude_deg, l.longitude_deg) {
            return Err(KinematicError::OutsideWeather {
                field: "launch_latitude",
                value: format!("{}, launch_longitude = {}", l.latitude_deg, l.longitude_deg),
                rule: "the launch is outside the configured GFS forecast's grid".into(),
            });
        }
        let (t0, t1) = f.time_span_unix_s();
        let t = l.time.unix_seconds();
        if weather.gfs_outside_time() == Some(OutsideTime::Error) && !(t0..=t1).contains(&t) {
            return Err(KinematicError::OutsideWeather {
                field: "launch_datetime",
                value: l.time.to_string(),
                rule: format!(
                    "outside the configured forecast's valid times [{}, {}] (its `outside_time` is `error`)",
                    UtcInstant::from_unix_seconds(t0),
                    UtcInstant::from_unix_seconds(t1)
                ),
            });
        }
    }
    let launch_altitude_m = match l.altitude_m {
        Some(z) => {
            in_range("launch_altitude", z, (MIN_ALTITUDE_M, MAX_ALTITUDE_M), "m")?;
            z
        }
        None => {
            let (la, lo) = (l.latitude_deg.to_radians(), l.longitude_deg.to_radians());
            env.ground_at(la, lo).map(|g| g.height_m).map_err(|cause| KinematicError::NoGround {
                lat_deg: l.latitude_deg,
                lon_deg: l.longitude_deg,
                time: l.time.to_string(),
                cause,
            })?
        }
    };
    let top = |field: &'static str, z: f64| {
        if z.is_finite() && z > launch_altitude_m && z <= MAX_ALTITUDE_M {
            Ok(())
        } else {
            Err(invalid(
                field,
                z,
                format!("must be above the launch altitude ({launch_altitude_m} m) and at most {MAX_ALTITUDE_M} m"),
            ))
        }
    };
    let (rate, z) = match req.profile {
        Profile::Standard { ascent_rate_m_s, burst_altitude_m, descent_rate_m_s } => {
            in_range("descent_rate", descent_rate_m_s, DESCENT_RATE_M_S, "m/s (at sea level)")?;
            top("burst_altitude", burst_altitude_m)?;
            (ascent_rate_m_s, burst_altitude_m)
        }
        Profile::Float { ascent_rate_m_s, float_altitude_m, stop } => {
            top("float_altitude", float_altitude_m)?;
            let dt = stop.unix_seconds() - l.time.unix_seconds();
            if !(dt > 0.0 && dt <= MAX_TIME_LIMIT_S) {
                return Err(KinematicError::Invalid {
                    field: "stop_datetime",
                    value: stop.to_string(),
                    rule: format!(
                        "must be after the launch ({}) by at most {} days",
                        l.time,
                        MAX_TIME_LIMIT_S / 86_400.0
                    ),
                });
            }
            (ascent_rate_m_s, float_altitude_m)
        }
    };
    in_range("ascent_rate", rate, ASCENT_RATE_M_S, "m/s")?;
    let ascent_s = (z - launch_altitude_m) / rate;
    if ascent_s > MAX_TIME_LIMIT_S {
        return Err(invalid(
            "ascent_rate",
            rate,
            format!(
                "the ascent would take {:.1} days, more than the {} days a flight may last",
                ascent_s / 86_400.0,
                MAX_TIME_LIMIT_S / 86_400.0
            ),
        ));
    }
    Ok(launch_altitude_m)
}

/// Predicts a kinematic profile through `weather`'s atmosphere, wind and terrain (its balloon is not
/// used). Parameters out of range and launches outside the weather are errors; a flight that
/// reaches the polar limit stops there with a warning.
pub fn predict(weather: &Scenario, req: &ProfileRequest) -> Result<Prediction, KinematicError> {
    predict_with_step(weather, req, STEP_S)
}

fn predict_with_step(weather: &Scenario, req: &ProfileRequest, step_s: f64) -> Result<Prediction, KinematicError> {
    let launch_altitude_m = check(weather, req)?;
    let env = &weather.setup.environment;
    let gfs = gfs_of(env).map(|f| &**f);
    let profile_top_m = match &env.wind {
        Wind::Profile(WindProfile::PaperFit(_)) => PAPER_FIT_RANGE_M.1,
        Wind::Profile(WindProfile::Table(t)) => t.top_m(),
        Wind::Gfs(_) => f64::INFINITY,
    };
    let mut flyer = Flyer {
        env,
        epoch_unix_s: env.launch_time.unix_seconds(),
        step_s,
        gfs,
        profile_top_m,
        counts: Counts::default(),
    };
    let l = &req.launch;
    let start = Position {
        lat_rad: l.latitude_deg.to_radians(),
        lon_rad: earth::normalize_lon_deg(l.longitude_deg).to_radians(),
        altitude_m: launch_altitude_m,
    };
    let t0 = l.time.unix_seconds();
    let (ascent_rate, top, second) = match req.profile {
        Profile::Standard { ascent_rate_m_s, burst_altitude_m, descent_rate_m_s } => (
            ascent_rate_m_s,
            burst_altitude_m,
            (StageKind::Descent, Vertical::Drag(descent_rate_m_s), StageEnd::Ground),
        ),
        Profile::Float { ascent_rate_m_s, float_altitude_m, stop } => (
            ascent_rate_m_s,
            float_altitude_m,
            (StageKind::Float, Vertical::Rate(0.0), StageEnd::Time(stop.unix_seconds())),
        ),
    };
    let mut warnings = Vec::new();
    let mut stages = Vec::new();
    let (ascent, mut polar) = flyer.stage(t0, start, Vertical::Rate(ascent_rate), StageEnd::Altitude(top))?;
    let &(t1, p1) = ascent.last().expect("a stage has its start point");
    stages.push(Stage { kind: StageKind::Ascent, points: track(&ascent) });
    if !polar {
        let (kind, vertical, end) = second;
        if let StageEnd::Time(stop) = end {
            if stop <= t1 {
                warnings.push(ProfileWarning {
                    name: "stopped_before_float",
                    count: 1,
                    description: format!(
                        "stop_datetime comes before the float altitude is reached ({}): the float stage is its first point only",
                        UtcInstant::from_unix_seconds(t1).format(1)
                    ),
                });
            }
        }
        let end = match end {
            StageEnd::Time(stop) => StageEnd::Time(stop.max(t1)),
            e => e,
        };
        let (points, stopped) = flyer.stage(t1, p1, vertical, end)?;
        polar = stopped;
        stages.push(Stage { kind, points: track(&points) });
    }
    if polar {
        warnings.push(ProfileWarning {
            name: "polar_limit",
            count: 1,
            description: format!(
                "the track reached ±{MAX_LATITUDE_DEG}° latitude, zpb's polar limit: the prediction stops there"
            ),
        });
    }
    let c = flyer.counts;
    for (name, count, description) in [
        (
            "altitude_too_high",
            c.above_top,
            "The altitude went too high, above the max forecast wind. Wind data will be unreliable",
        ),
        (
            "outside_forecast_area",
            c.outside_area,
            "The track left the forecast's grid: the winds of its edge were used",
        ),
        (
            "outside_forecast_time",
            c.outside_time,
            "The flight went on outside the forecast's valid times: the nearest forecast was held",
        ),
    ] {
        if count > 0 {
            warnings.push(ProfileWarning { name, count, description: description.to_string() });
        }
    }
    Ok(Prediction { launch_altitude_m, stages, warnings })
}

fn track(points: &[(f64, Position)]) -> Vec<TrackPoint> {
    points
        .iter()
        .map(|&(t, p)| TrackPoint {
            time: UtcInstant::from_unix_seconds(t),
            latitude_deg: p.lat_rad.to_degrees(),
            longitude_deg: earth::normalize_lon_deg(p.lon_rad.to_degrees()),
            altitude_m: p.altitude_m,
        })
        .collect()
}

#[cfg(test)]
mod tests;
