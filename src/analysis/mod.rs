//! Studies made of many flights: Monte Carlo dispersion, briefing sweeps, and timing benchmarks; and
//! kinematic (tawhiri-style) profiles through the configured weather.

pub mod bench;
pub mod kinematic;
pub mod montecarlo;
pub mod replan;
pub mod robust;
pub mod sweeps;
pub mod track;
pub mod weather;
