//! Everything outside the balloon: time, atmosphere, gravity and geodesy, the Sun and the radiative
//! environment, wind, real weather, the terrain and land/water, and the airspace on the ground. Nothing here imports the balloon.

pub mod airspace;
pub mod ambient;
pub mod atmosphere;
pub mod earth;
pub mod ground;
pub mod radiation;
pub mod sun;
pub mod surface;
pub mod terrain;
#[cfg(feature = "fetch")]
pub mod terrain_fetch;
pub mod time;
pub mod weather;
pub mod wind;

pub use ambient::{Ambient, Atmosphere, Environment, Ground, LeadTimeWindError, Wind, WindPerturbation};
