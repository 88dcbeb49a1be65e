//! Simulation: the named flight state, the model's right-hand side, a generic ODE integrator, one
//! flight from launch to its end, and its summary; the sensors that turn the true state into a
//! flight computer's measurements, and the flight computer's own model.

pub mod error;
pub mod flight;
pub mod integrator;
pub mod model;
pub mod onboard;
pub mod sensors;
pub mod setup;
pub mod state;
pub mod summary;
pub mod trajectory;

pub use error::SimError;
