//! Errors of the simulation layer. Physical outcomes (no lift, ceiling, …) are not errors.

use crate::sim::integrator::IntegrationError;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// (Not marked as the error's source: its text is already in this message, and error chains
    /// would print it twice.)
    #[error("the flight could not be integrated: {0}")]
    Integration(IntegrationError),
    #[error("internal error: `{field}` came out non-finite ({value}); please report this scenario")]
    NonFinite { field: &'static str, value: f64 },
}

impl From<IntegrationError> for SimError {
    fn from(e: IntegrationError) -> Self {
        SimError::Integration(e)
    }
}
