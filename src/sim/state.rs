//! The continuous flight state and its one mapping to the integrator's vector.

use crate::environment::earth::normalize_lon_deg;

/// Length of the integrator vector.
pub const STATE_LEN: usize = 9;

/// Continuous state of the balloon system (docs/MODEL.md §1), plus one accumulator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightState {
    /// Geometric altitude above mean sea level, m.
    pub altitude_m: f64,
    /// Vertical speed, positive up, m/s.
    pub vertical_speed_m_s: f64,
    pub film_temperature_k: f64,
    pub gas_temperature_k: f64,
    pub helium_mass_kg: f64,
    pub ballast_mass_kg: f64,
    pub latitude_rad: f64,
    pub longitude_rad: f64,
    /// Helium let out through the apex valve so far, kg. Not physical state: an accumulator integrated
    /// with the flight so that the valve/duct split of the vented helium is as accurate as the flight.
    pub helium_valved_kg: f64,
}

impl FlightState {
    /// Latitude, degrees.
    pub fn latitude_deg(&self) -> f64 {
        self.latitude_rad.to_degrees()
    }

    /// Longitude in [−180, 180), degrees (the integrated longitude may wind past ±180°).
    pub fn longitude_deg(&self) -> f64 {
        normalize_lon_deg(self.longitude_rad.to_degrees())
    }

    /// The integrator vector. This and [`FlightState::from_vector`] are the only places that know the
    /// order of the components.
    pub(crate) fn to_vector(self) -> [f64; STATE_LEN] {
        [
            self.altitude_m,
            self.vertical_speed_m_s,
            self.film_temperature_k,
            self.gas_temperature_k,
            self.helium_mass_kg,
            self.ballast_mass_kg,
            self.latitude_rad,
            self.longitude_rad,
            self.helium_valved_kg,
        ]
    }

    /// The state from an integrator vector.
    pub(crate) fn from_vector(y: &[f64; STATE_LEN]) -> Self {
        Self {
            altitude_m: y[0],
            vertical_speed_m_s: y[1],
            film_temperature_k: y[2],
            gas_temperature_k: y[3],
            helium_mass_kg: y[4],
            ballast_mass_kg: y[5],
            latitude_rad: y[6],
            longitude_rad: y[7],
            helium_valved_kg: y[8],
        }
    }
}
