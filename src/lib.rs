//! zpb — flight prediction and recovery planning for high-altitude zero-pressure balloons.
//!
//! The physical model is `MODEL.md` (Tang et al., Aerospace 2022, 9, 622, with repairs).
//! Environment modules (`atmosphere`, `earth`, `sun`, `radiation`, `wind`, `environment`) know nothing
//! of the balloon; `balloon` holds its physics as pure functions; `model` assembles the right-hand
//! side; `integrator` is a generic ODE solver; `control` makes decisions; `flight` runs a flight.
//!
//! ```
//! use zpb::{fly, FlightOutcome, Scenario, Strategy};
//!
//! // The paper's Table 1 balloon, uncontrolled.
//! let scenario = Scenario::embedded_default();
//! let (_flight, summary) = fly(&scenario, &Strategy::None {}).unwrap();
//! assert_eq!(summary.outcome, FlightOutcome::Landed);
//! // Float near 20 km (paper: 20 200.9 m maximum altitude).
//! assert!((summary.max_altitude_m - 20_200.0).abs() < 300.0);
//! ```

pub mod atmosphere;
pub mod balloon;
pub mod bench;
pub mod control;
pub mod earth;
pub mod environment;
pub mod error;
pub mod flight;
pub mod integrator;
pub mod model;
pub mod montecarlo;
pub mod output;
pub mod planner;
pub mod plots;
pub mod radiation;
pub mod report;
pub mod scenario;
pub mod state;
pub mod strategy;
pub mod summary;
pub mod sun;
pub mod tables;
pub mod time;
pub mod weather;
pub mod wind;

pub use error::ZpbError;
pub use flight::{simulate, Flight, FlightOutcome, SimOptions};
pub use scenario::Scenario;
pub use strategy::Strategy;
pub use summary::Summary;

/// Flies a scenario under a strategy with the default numerical settings and summarises it.
pub fn fly(scenario: &Scenario, strategy: &Strategy) -> Result<(Flight, Summary), ZpbError> {
    let flight = simulate(scenario, strategy, &SimOptions::default())?;
    let summary = Summary::new(scenario, &flight)?;
    Ok((flight, summary))
}
