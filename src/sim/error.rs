//! Errors of the simulation layer. Physical outcomes (no lift, ceiling, …) are not errors.

use crate::sim::integrator::IntegrationError;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("the flight could not be integrated: {0}")]
    Integration(#[from] IntegrationError),
    #[error("internal error: `{field}` came out non-finite ({value}); please report this scenario")]
    NonFinite { field: &'static str, value: f64 },
}
