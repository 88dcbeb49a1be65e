//! Input files: scenario, strategy, mission and dispersion files read with serde (unknown fields
//! rejected) and validated once into the types the rest of the code trusts.

pub mod dispersions;
pub mod ensemble;
pub mod lists;
pub mod mission;
pub mod planner_settings;
pub mod scenario;
pub mod scenario_file;
pub mod strategy;
pub mod validate;
pub mod weather_source;
