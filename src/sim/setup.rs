//! What one flight needs: the balloon, its environment, the initial state, the time limit, and the
//! multipliers that studies put on single model terms.

use crate::balloon::parachute::Parachute;
use crate::balloon::system::BalloonSystem;
use crate::environment::Environment;
use crate::sim::state::FlightState;
use std::sync::Arc;

/// Multipliers on single terms of the model, for dispersion and verification studies. Not scenario
/// options: [`TermScales::MODEL`] (every factor 1) is docs/MODEL.md as written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TermScales {
    /// Multiplies the drag coefficient (Monte Carlo disperses it).
    pub drag: f64,
    /// Multiplies the film-to-gas convection Q_int (0 leaves the gas adiabatic, for the isentrope
    /// check).
    pub internal_convection: f64,
    /// Multiplies the film-to-air convection Q_ext (the ascent-physics study, results/validation).
    pub external_convection: f64,
    /// Multiplies the virtual-mass coefficient C_vir = 0.5 of eq 43 (the ascent-physics study).
    pub virtual_mass: f64,
}

impl TermScales {
    /// The model as written.
    pub const MODEL: TermScales =
        TermScales { drag: 1.0, internal_convection: 1.0, external_convection: 1.0, virtual_mass: 1.0 };
}

impl Default for TermScales {
    fn default() -> Self {
        Self::MODEL
    }
}

/// A flight problem, ready to integrate.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightSetup {
    pub system: BalloonSystem,
    pub environment: Environment,
    pub initial: FlightState,
    /// The launch point as given, degrees (the initial state holds it in radians); ranges and
    /// azimuths are measured from here.
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    /// The flight ends with outcome `time_limit` this many seconds after launch.
    pub time_limit_s: f64,
    pub scales: TermScales,
    /// The payload's recovery parachute, used after a cut-down (none: it falls without one).
    pub parachute: Option<Parachute>,
    /// The hopper delivers this multiple of the ballast flow it is commanded (a Monte Carlo disperses
    /// it; 1: as commanded).
    pub ballast_flow_factor: f64,
    /// Actuator faults of this flight (none unless a Monte Carlo draws them).
    pub faults: ActuatorFaults,
    /// The model a closed-loop strategy's flight computer predicts with: the nominal balloon in the
    /// nominal forecast when this flight is a dispersed run of it (None: this setup itself, i.e. the
    /// truth is the nominal).
    pub flight_computer_model: Option<Arc<FlightSetup>>,
}

/// Actuator faults of one flight: what the valve and the hopper do instead of what they are told.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorFaults {
    /// The valve stays closed this long after it is first commanded open, s (0: no fault).
    pub valve_stuck_closed_s: f64,
    /// The valve stays open this long after it is first commanded closed, s (0: no fault).
    pub valve_stuck_open_s: f64,
    /// The hopper jams: it delivers nothing from `start_s` after the first ballast command for
    /// `duration_s`.
    pub ballast_jam: Option<BallastJam>,
}

/// A jam of the ballast hopper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallastJam {
    pub start_s: f64,
    pub duration_s: f64,
}

impl FlightSetup {
    /// The model the flight computer of a closed-loop strategy predicts with.
    pub fn onboard_model(&self) -> &FlightSetup {
        self.flight_computer_model.as_deref().unwrap_or(self)
    }
}
