//! Errors of the simulation layer. Physical outcomes (no lift, ceiling, …) are not errors.

use crate::environment::terrain::DemMiss;
use crate::sim::integrator::IntegrationError;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// (Not marked as the error's source: its text is already in this message, and error chains
    /// would print it twice.)
    #[error("the flight could not be integrated: {0}")]
    Integration(IntegrationError),
    #[error("the track comes down to {altitude_m:.0} m at {lat_deg:.4}° N, {lon_deg:.4}° E, {t_s:.0} s after launch, where the DEM gives no ground elevation")]
    Terrain {
        t_s: f64,
        altitude_m: f64,
        lat_deg: f64,
        lon_deg: f64,
        #[source]
        miss: DemMiss,
    },
    #[error("the track leaves the forecast's horizontal box at {lat_deg:.4}° N, {lon_deg:.4}° E, {altitude_m:.0} m, {t_s:.0} s after launch (the scenario's `outside_box` is \"error\"; download a larger box, e.g. `zpb weather fetch --radius-km`, or choose \"hold\")")]
    OutsideWeatherBox { t_s: f64, altitude_m: f64, lat_deg: f64, lon_deg: f64 },
    #[error("internal error: `{field}` came out non-finite ({value}); please report this scenario")]
    NonFinite { field: &'static str, value: f64 },
}

impl From<IntegrationError> for SimError {
    fn from(e: IntegrationError) -> Self {
        SimError::Integration(e)
    }
}
