//! The flight computer's model as a controller sees it: a predictor it hands estimates and commands
//! (never a state) and that answers with predicted values. The simulator implements it with zpb's
//! own model of the nominal balloon in the nominal forecast (`sim::onboard`): the flight computer
//! knows what it commanded and what it estimates, not the run's true perturbations.

use crate::control::closed_loop::Command;
use crate::control::estimation::Estimate;
use crate::control::strategy::ClosedLoop;

/// A predicted point of the flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Predicted {
    pub t_s: f64,
    pub altitude_m: f64,
    /// Positive up, m/s.
    pub vertical_speed_m_s: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// The prediction ended at touchdown (the point is the touchdown).
    pub landed: bool,
}

/// What the model predicted for the estimate's time from its previous estimate (the one-sample
/// prediction that the lift bias is estimated from).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracked {
    /// The model's vertical speed at the estimate's time, m/s.
    pub vertical_speed_m_s: f64,
    /// Its change per kilogram of lift bias (extra weight), (m/s)/kg.
    pub sensitivity_m_s_per_kg: f64,
}

/// The flight computer's model. A `None` answer means the model could not predict (it failed or the
/// flight has ended); the controller then falls back on the estimate.
pub trait Predictor {
    /// Brings the model to the estimate's time under the commands that took effect since the last
    /// call (time, command), then sets its altitude, vertical speed and position to the estimate's.
    /// `lift_bias_kg` is extra weight the model carries. Returns the one-sample prediction, or None
    /// when the model was not set to an estimate before (its first call).
    fn track(&mut self, estimate: &Estimate, applied: &[(f64, Command)], lift_bias_kg: f64) -> Option<Tracked>;

    /// From the last tracked point: the flight under `queued` (commands not yet in effect, with the
    /// times they will take effect) until `until_s` or touchdown.
    fn predict(&mut self, lift_bias_kg: f64, queued: &[(f64, Command)], until_s: f64) -> Option<Predicted>;

    /// From the last tracked point: the touchdown of `descent` (a closed-loop descent flown with exact
    /// sensing and no latency, its first valve opening at the time it names).
    fn landing(&mut self, lift_bias_kg: f64, descent: &ClosedLoop) -> Option<Predicted>;
}
