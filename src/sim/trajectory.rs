//! The trajectory as rows: one per recorded sample (every `sample_interval_s`) plus the final
//! point, each with the quantities the model computes there (air temperature, volume, flows, …).
//! `trajectory.csv` and the bindings' arrays are these rows.

use crate::balloon::dynamics::DragModel;
use crate::sim::flight::Flight;
use crate::sim::model::{evaluate, Diagnostics};
use crate::sim::setup::FlightSetup;

/// Below this Reynolds number the trajectory leaves the drag coefficient out: eq 44's 36/Re term
/// makes C_d of a balloon (nearly) at rest a huge number that describes nothing (36 000 009.6 at
/// t = 0), while the drag force ½ρC_dAv² it enters tends to zero. Re = 1 is a speed of about
/// 4e-7 m/s for the Table 1 balloon at the ground (D ≈ 40 m, ν ≈ 1.5e-5 m²/s): only launch and
/// turning points.
pub const MIN_REPORTED_REYNOLDS: f64 = 1.0;

/// The drag coefficient a trajectory reports: none for eq 44 at Re below [`MIN_REPORTED_REYNOLDS`]
/// (a constant C_d is reported at any speed).
fn reported_drag_coefficient(setup: &FlightSetup, d: &Diagnostics) -> Option<f64> {
    let by_reynolds = matches!(setup.system.drag, DragModel::Reynolds {});
    (!(by_reynolds && d.reynolds_number < MIN_REPORTED_REYNOLDS)).then_some(d.drag_coefficient)
}

/// One row of a flight's trajectory (units in the names).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct TrajectoryRow {
    /// Seconds since launch.
    pub time_s: f64,
    pub altitude_m: f64,
    /// Positive up.
    pub vertical_speed_m_s: f64,
    pub latitude_deg: f64,
    /// In [−180, 180).
    pub longitude_deg: f64,
    pub film_temperature_k: f64,
    pub gas_temperature_k: f64,
    pub air_temperature_k: f64,
    pub helium_mass_kg: f64,
    pub ballast_mass_kg: f64,
    pub volume_m3: f64,
    pub duct_flow_kg_s: f64,
    pub valve_flow_kg_s: f64,
    pub ballast_flow_kg_s: f64,
    pub helium_valved_kg: f64,
    pub solar_elevation_deg: f64,
    /// None for eq 44 below [`MIN_REPORTED_REYNOLDS`] (a constant C_d is given at any speed).
    pub drag_coefficient: Option<f64>,
    pub valve_open: bool,
}

/// The rows of `flight` (flown from `setup`): every sample, then the final point when it is later
/// than the last sample (with the last sample's modes).
pub fn rows(setup: &FlightSetup, flight: &Flight) -> Vec<TrajectoryRow> {
    let last = flight.events.last().map(|e| (e.t_s, e.state, flight.samples.last().map(|s| s.modes)));
    flight
        .samples
        .iter()
        .map(|s| (s.t_s, s.state, Some(s.modes)))
        .chain(last.filter(|(t, _, _)| flight.samples.last().is_none_or(|s| *t > s.t_s)))
        .filter_map(|(t, s, modes)| {
            let modes = modes?;
            let d = evaluate(setup, t, &s, &modes).diagnostics;
            Some(TrajectoryRow {
                time_s: t,
                altitude_m: s.altitude_m,
                vertical_speed_m_s: s.vertical_speed_m_s,
                latitude_deg: s.latitude_deg(),
                longitude_deg: s.longitude_deg(),
                film_temperature_k: s.film_temperature_k,
                gas_temperature_k: s.gas_temperature_k,
                air_temperature_k: d.ambient.air.temperature_k,
                helium_mass_kg: s.helium_mass_kg,
                ballast_mass_kg: s.ballast_mass_kg,
                volume_m3: d.gas.volume_m3,
                duct_flow_kg_s: d.duct_flow_kg_s,
                valve_flow_kg_s: d.valve_flow_kg_s,
                ballast_flow_kg_s: d.ballast_flow_kg_s,
                helium_valved_kg: s.helium_valved_kg,
                solar_elevation_deg: d.ambient.radiative.solar_elevation_rad().to_degrees(),
                drag_coefficient: reported_drag_coefficient(setup, &d),
                valve_open: modes.valve_open,
            })
        })
        .collect()
}
