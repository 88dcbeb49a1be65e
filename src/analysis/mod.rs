//! Studies made of many flights: Monte Carlo dispersion, briefing sweeps, and timing benchmarks.

pub mod bench;
pub mod montecarlo;
pub mod robust;
pub mod sweeps;
pub mod weather;
