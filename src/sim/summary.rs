//! The summary of a flight: the numbers an operator asks for first, as printed by
//! `zpb simulate --json` and written to `summary.json`.

use crate::control::controller::Action;
use crate::environment::earth;
use crate::environment::ground::GroundHeight;
use crate::environment::surface::{self, Surface};
use crate::sim::flight::{EventKind, Flight, FlightOutcome};
use crate::sim::setup::FlightSetup;
use crate::sim::SimError;
use crate::warning::{Warning, WarningCode};
use serde::{Deserialize, Serialize};

/// The float band used for the descent time: the balloon counts as at float while it is no more than
/// this far below the altitude at which float was reached.
pub const FLOAT_BAND_M: f64 = 500.0;

/// Version of the summary's layout (`schema_version` in `summary.json`): raised whenever a field is
/// renamed, removed or changes meaning (adding a field does not raise it). 1: the first versioned
/// layout (launch, landing and end UTC, launch position, `zpb_version`, `inputs`).
pub const SUMMARY_SCHEMA_VERSION: u32 = 1;

/// The version of zpb that wrote a summary (Cargo.toml's `version`).
pub const ZPB_VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a summary was computed from, echoed so that a `summary.json` names its inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Inputs {
    /// The scenario's `name` and the file it was read from (`<embedded paper-table1.json>` for the
    /// built-in one).
    pub scenario_name: String,
    pub scenario_path: String,
    /// The mission file, for a planned or dispersed flight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mission_path: Option<String>,
    /// The strategy's `kind` and its file (null: none given, or chosen by the planner).
    pub strategy_kind: String,
    pub strategy_path: Option<String>,
    /// The weather source: the atmosphere's and the wind's `kind`, and the data files they read.
    pub atmosphere: String,
    pub wind: String,
    pub weather_files: Vec<String>,
    /// The ensemble member flown (0 the control), when the weather is an ensemble.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ensemble_member: Option<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Summary {
    /// [`SUMMARY_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// [`ZPB_VERSION`].
    pub zpb_version: String,
    /// The inputs, when the caller knows them (the CLI always sets them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inputs: Option<Inputs>,
    pub outcome: FlightOutcome,
    pub message: String,
    /// Launch instant, ISO 8601 UTC to the second (e.g. `2019-08-08T16:00:00Z`).
    pub launch_utc: String,
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    pub launch_free_lift_kg: f64,
    pub flight_time_s: f64,
    pub float_reached_s: Option<f64>,
    pub float_altitude_m: Option<f64>,
    pub max_altitude_m: f64,
    pub max_ascent_speed_m_s: f64,
    /// Speed at touchdown (magnitude); null unless the outcome is `landed`.
    pub landing_speed_m_s: Option<f64>,
    pub helium_initial_kg: f64,
    /// Helium let out through ducts and valve together.
    pub helium_vented_kg: f64,
    pub helium_valved_kg: f64,
    pub helium_final_kg: f64,
    pub ballast_dropped_kg: f64,
    pub ballast_final_kg: f64,
    #[serde(rename = "min_gas_minus_air_K")]
    pub min_gas_minus_air_k: f64,
    #[serde(rename = "max_gas_minus_air_K")]
    pub max_gas_minus_air_k: f64,
    /// Lift-off (t = 0) to float reached; null if float was never reached.
    pub ascent_time_s: Option<f64>,
    /// Last time within the float band to touchdown; null unless landed after float.
    pub descent_time_s: Option<f64>,
    /// Touchdown instant, ISO 8601 UTC to the second; null unless landed (or terminated: the
    /// payload's touchdown).
    pub landing_utc: Option<String>,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    /// Land or water at the landing point (Natural Earth 1:50m land and lakes); null unless landed.
    pub landing_surface: Option<Surface>,
    /// The ground under the landing (or end) point: its height and where it came from (`dem`,
    /// `gfs_orography`, `flat`); null where the ground is unknown (outcome `outside_dem`).
    pub ground: Option<GroundHeight>,
    /// End of the simulation, ISO 8601 UTC to the second, whatever the outcome.
    pub final_utc: String,
    pub final_lat_deg: f64,
    pub final_lon_deg: f64,
    pub final_altitude_m: f64,
    /// Geodesic distance launch → landing point (or the final point when not landed), km.
    pub range_km: f64,
    /// Azimuth of the landing (or final) point seen from the launch, degrees from north.
    pub azimuth_deg: f64,
    /// Farthest geodesic distance from the launch at any time, km.
    pub max_distance_km: f64,
    /// Where and when the payload was cut down (only for outcome `terminated`; the landing fields
    /// are then the payload's touchdown under its parachute).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub termination: Option<CutDown>,
    /// What the result rests on that the user should know (`{code, message, count}`): the
    /// scenario's, the flight's and the landing's. `zpb` prints them on stderr from this list.
    pub warnings: Vec<Warning>,
}

/// The cut-down point of a terminated flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CutDown {
    pub time_s: f64,
    pub altitude_m: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
}

/// The warning for a landing in water (sea or lake), None on land.
pub fn water_landing_warning(surface: Option<Surface>, lat_deg: f64, lon_deg: f64) -> Option<Warning> {
    (surface == Some(Surface::Water)).then(|| {
        let what = if surface::in_lake(lat_deg, lon_deg) { "a lake" } else { "the sea" };
        Warning::new(
            WarningCode::WaterLanding,
            format!(
                "the landing point {lat_deg:.4}°, {:.4}° is in {what} (Natural Earth 1:50m land and lakes)",
                earth::normalize_lon_deg(lon_deg)
            ),
        )
    })
}

impl Summary {
    /// Summarises a flight. Errors only if a number came out non-finite (a bug, never a physical
    /// outcome).
    pub(crate) fn new(setup: &FlightSetup, flight: &Flight) -> Result<Self, SimError> {
        let (lat0, lon0) = (setup.launch_lat_deg, setup.launch_lon_deg);
        let (lat0r, lon0r) = (lat0.to_radians(), lon0.to_radians());
        let fin = flight.final_state;
        let env = &setup.environment;
        // All recorded points: the regular samples, the located events and the end.
        let points =
            flight.samples.iter().map(|s| (s.t_s, s.state)).chain(flight.events.iter().map(|e| (e.t_s, e.state)));
        let mut max_alt = f64::MIN;
        let mut max_up: f64 = 0.0;
        let (mut dmin, mut dmax) = (f64::MAX, f64::MIN);
        let (mut far_dot, mut far_pt) = (f64::INFINITY, (lat0r, lon0r));
        let launch = earth::unit_vector(lat0r, lon0r);
        // After a cut-down the gas is no longer tracked (the payload falls alone): its temperature
        // extremes are taken up to the cut.
        let cut_s = flight
            .events
            .iter()
            .find(|e| e.kind == EventKind::Control(Action::Terminate))
            .map_or(f64::INFINITY, |e| e.t_s);
        for (t, s) in points {
            max_alt = max_alt.max(s.altitude_m);
            max_up = max_up.max(s.vertical_speed_m_s);
            if t <= cut_s {
                let dt = s.gas_temperature_k - env.air(t, s.latitude_rad, s.longitude_rad, s.altitude_m).temperature_k;
                dmin = dmin.min(dt);
                dmax = dmax.max(dt);
            }
            let u = earth::unit_vector(s.latitude_rad, s.longitude_rad);
            let dot = u[0] * launch[0] + u[1] * launch[1] + u[2] * launch[2];
            if dot < far_dot {
                far_dot = dot;
                far_pt = (s.latitude_rad, s.longitude_rad);
            }
        }
        let (max_distance_m, _) = earth::geodesic_inverse(lat0, lon0, far_pt.0.to_degrees(), far_pt.1.to_degrees());
        let (fin_lat, fin_lon) = (fin.latitude_deg(), fin.longitude_deg());
        let (range_m, azimuth_deg) = earth::geodesic_inverse(lat0, lon0, fin_lat, fin_lon);
        // A terminated flight's payload touched down under its parachute: its landing fields are set.
        let landed = matches!(flight.outcome, FlightOutcome::Landed | FlightOutcome::Terminated);
        let termination = flight
            .events
            .iter()
            .find(|e| e.kind == EventKind::Control(Action::Terminate))
            .filter(|_| flight.outcome == FlightOutcome::Terminated)
            .map(|e| CutDown {
                time_s: e.t_s,
                altitude_m: e.state.altitude_m,
                lat_deg: e.state.latitude_rad.to_degrees(),
                lon_deg: e.state.longitude_rad.to_degrees(),
            });
        let float_altitude_m = flight
            .float_reached_s
            .and_then(|tf| flight.events.iter().find(|e| e.t_s == tf).map(|e| e.state.altitude_m));
        let descent_time_s = match (landed, float_altitude_m) {
            (true, Some(zf)) => {
                let band = zf - FLOAT_BAND_M;
                // Last sample at or above the band, then interpolate the crossing to the next sample.
                let s = &flight.samples;
                s.iter().rposition(|p| p.state.altitude_m >= band).map(|k| {
                    let t_cross = match s.get(k + 1) {
                        Some(n) => {
                            let (z0, z1) = (s[k].state.altitude_m, n.state.altitude_m);
                            s[k].t_s + (n.t_s - s[k].t_s) * (z0 - band) / (z0 - z1)
                        }
                        None => s[k].t_s,
                    };
                    flight.final_time_s - t_cross
                })
            }
            _ => None,
        };
        let launch = env.launch_time;
        let final_utc = launch.plus_seconds(flight.final_time_s).to_string();
        let landing_surface = landed.then(|| surface::surface_at(fin_lat, fin_lon));
        let mut warnings = flight.warnings.clone();
        if let Some(w) = water_landing_warning(landing_surface, fin_lat, fin_lon) {
            warnings.push(w);
        }
        let summary = Summary {
            schema_version: SUMMARY_SCHEMA_VERSION,
            zpb_version: ZPB_VERSION.to_string(),
            inputs: None,
            outcome: flight.outcome,
            message: flight.message.clone(),
            launch_utc: launch.to_string(),
            launch_lat_deg: lat0,
            launch_lon_deg: lon0,
            launch_free_lift_kg: flight.launch_free_lift_kg,
            flight_time_s: flight.final_time_s,
            float_reached_s: flight.float_reached_s,
            float_altitude_m,
            max_altitude_m: max_alt.max(flight.initial.altitude_m),
            max_ascent_speed_m_s: max_up,
            landing_speed_m_s: landed.then(|| fin.vertical_speed_m_s.abs()),
            helium_initial_kg: flight.initial.helium_mass_kg,
            helium_vented_kg: flight.initial.helium_mass_kg - fin.helium_mass_kg,
            helium_valved_kg: fin.helium_valved_kg,
            helium_final_kg: fin.helium_mass_kg,
            ballast_dropped_kg: flight.initial.ballast_mass_kg - fin.ballast_mass_kg,
            ballast_final_kg: fin.ballast_mass_kg,
            min_gas_minus_air_k: dmin,
            max_gas_minus_air_k: dmax,
            ascent_time_s: flight.float_reached_s,
            descent_time_s,
            landing_utc: landed.then(|| final_utc.clone()),
            landing_lat_deg: landed.then_some(fin_lat),
            landing_lon_deg: landed.then_some(fin_lon),
            landing_surface,
            ground: env.ground_at(fin.latitude_rad, fin.longitude_rad).ok(),
            final_utc,
            final_lat_deg: fin_lat,
            final_lon_deg: fin_lon,
            final_altitude_m: fin.altitude_m,
            range_km: range_m / 1000.0,
            azimuth_deg,
            max_distance_km: max_distance_m.max(range_m) / 1000.0,
            termination,
            warnings,
        };
        summary.check_finite()?;
        Ok(summary)
    }

    fn check_finite(&self) -> Result<(), SimError> {
        let opt = |v: Option<f64>| v.unwrap_or(0.0);
        let fields: [(&'static str, f64); 25] = [
            ("launch_free_lift_kg", self.launch_free_lift_kg),
            ("flight_time_s", self.flight_time_s),
            ("float_reached_s", opt(self.float_reached_s)),
            ("float_altitude_m", opt(self.float_altitude_m)),
            ("max_altitude_m", self.max_altitude_m),
            ("max_ascent_speed_m_s", self.max_ascent_speed_m_s),
            ("landing_speed_m_s", opt(self.landing_speed_m_s)),
            ("helium_initial_kg", self.helium_initial_kg),
            ("helium_vented_kg", self.helium_vented_kg),
            ("helium_valved_kg", self.helium_valved_kg),
            ("helium_final_kg", self.helium_final_kg),
            ("ballast_dropped_kg", self.ballast_dropped_kg),
            ("ballast_final_kg", self.ballast_final_kg),
            ("min_gas_minus_air_K", self.min_gas_minus_air_k),
            ("max_gas_minus_air_K", self.max_gas_minus_air_k),
            ("descent_time_s", opt(self.descent_time_s)),
            ("landing_lat_deg", opt(self.landing_lat_deg)),
            ("landing_lon_deg", opt(self.landing_lon_deg)),
            ("final_lat_deg", self.final_lat_deg),
            ("final_lon_deg", self.final_lon_deg),
            ("final_altitude_m", self.final_altitude_m),
            ("range_km", self.range_km),
            ("azimuth_deg", self.azimuth_deg),
            ("max_distance_km", self.max_distance_km),
            ("ground.height_m", self.ground.map_or(0.0, |g| g.height_m)),
        ];
        match fields.iter().find(|(_, v)| !v.is_finite()) {
            Some(&(field, value)) => Err(SimError::NonFinite { field, value }),
            None => Ok(()),
        }
    }
}
