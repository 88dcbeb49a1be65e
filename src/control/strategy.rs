//! Strategies: what the operators will do during the flight (valve and ballast commands). Read and
//! validated by `config::strategy`.

use serde::{Deserialize, Serialize};

/// When a command is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum Trigger {
    /// At this many seconds after launch.
    #[serde(rename = "time_s")]
    Time(f64),
    /// This many seconds after float is reached (the first apogee after lift-off).
    #[serde(rename = "after_float_s")]
    AfterFloat(f64),
    /// When the balloon descends through this altitude (m above mean sea level).
    #[serde(rename = "descending_through_m")]
    DescendingThrough(f64),
    /// When the balloon descends through this height above the ground under it (m), the ground
    /// being the flight computer's terrain model under its position (the scenario's ground model:
    /// DEM, forecast orography or flat).
    #[serde(rename = "descending_through_above_ground_m")]
    DescendingThroughAboveGround(f64),
}

impl Trigger {
    /// The altitude of a descending-through trigger, m, and whether it is above the ground (None
    /// for time triggers).
    pub(crate) fn altitude(&self) -> Option<AltitudeTrigger> {
        match *self {
            Trigger::DescendingThrough(z) => Some(AltitudeTrigger { z_m: z, above_ground: false }),
            Trigger::DescendingThroughAboveGround(h) => Some(AltitudeTrigger { z_m: h, above_ground: true }),
            Trigger::Time(_) | Trigger::AfterFloat(_) => None,
        }
    }
}

/// A descending-through altitude: above sea level, or above the ground under the balloon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AltitudeTrigger {
    pub z_m: f64,
    pub above_ground: bool,
}

/// One apex-valve opening.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ValveAction {
    pub open: Trigger,
    /// Close at this trigger (armed once the valve has opened) ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub close: Option<Trigger>,
    /// ... or after this many seconds open. Exactly one of `close` and `duration_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// One ballast release at a constant rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct BallastAction {
    pub start: Trigger,
    pub rate_kg_s: f64,
    /// Stop after this many seconds; left out, the gate stays open until touchdown or the ballast is gone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// A strategy file.
/// (Field-less variants are written `Variant {}`: serde ignores unknown keys on unit variants of
/// internally tagged enums, and `{}` makes `deny_unknown_fields` apply to them too.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
// A closed-loop strategy is the large variant (its sensing, law and rules); a flight holds one
// strategy and a Monte Carlo run clones it once, so boxing it would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Strategy {
    /// Uncontrolled flight.
    None {},
    /// The paper's §4.3 strategy: float `float_duration_s` after float is reached, then open the apex
    /// valve; close it when descending through `ballast_drop_altitude_m` and drop ballast from there
    /// at `ballast_rate_kg_s` until touchdown or until the ballast is gone.
    #[non_exhaustive]
    Paper { float_duration_s: f64, ballast_drop_altitude_m: f64, ballast_rate_kg_s: f64 },
    /// Plain commands.
    #[non_exhaustive]
    Timed {
        #[serde(default)]
        valve: Vec<ValveAction>,
        #[serde(default)]
        ballast: Vec<BallastAction>,
    },
    /// Feedback on the measured descent speed (see [`ClosedLoop`]).
    #[non_exhaustive]
    ClosedLoop(ClosedLoop),
}

impl Strategy {
    /// The strategy's `kind` as written in its file.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Strategy::None {} => "none",
            Strategy::Paper { .. } => "paper",
            Strategy::Timed { .. } => "timed",
            Strategy::ClosedLoop(_) => "closed_loop",
        }
    }

    /// The same strategy with its measurement-noise seed mixed with a Monte Carlo run's (seed, run),
    /// so that every run sees its own noise and any run replays alone. Open-loop strategies have no
    /// noise and are returned unchanged.
    pub(crate) fn with_noise_stream(&self, seed: u64, run: u64) -> Strategy {
        match self.clone() {
            Strategy::ClosedLoop(mut c) => {
                c.seed = crate::control::closed_loop::mix_seed(c.seed, seed, run);
                Strategy::ClosedLoop(c)
            }
            s => s,
        }
    }
}

/// A closed-loop descent controller: the valve by triggers (and state rules), the ballast by
/// feedback on the estimated descent speed, termination rules; flown as a discrete-time controller
/// that sees only measurements (see `control::controller`). Its altitude triggers and float
/// detection act on the estimate, at sample instants, one latency late.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
#[non_exhaustive]
pub struct ClosedLoop {
    /// Seed of the measurement noise (a Monte Carlo run mixes its own stream into it).
    pub seed: u64,
    /// Apex-valve openings, as for `timed` strategies.
    #[serde(default)]
    pub valve: Vec<ValveAction>,
    /// Valve rules that react to the measured state at each sample instant.
    #[serde(default)]
    pub valve_rules: Vec<ValveRule>,
    /// The ballast law starts at this trigger (e.g. descending through 10 km).
    pub ballast_start: Trigger,
    /// Target descent speed (positive down) against altitude: rows [altitude m, descent speed m/s],
    /// strictly increasing altitude, linear between rows, ends held.
    pub reference: Vec<[f64; 2]>,
    /// The reference's altitudes are heights above the ground under the balloon (the flight
    /// computer's terrain model under its position), not above sea level (default false).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub reference_above_ground: bool,
    pub law: BallastLaw,
    pub sensing: Sensing,
    pub actuators: Actuators,
    /// Cut-down rules: the first to fire separates the payload, which descends under its parachute.
    #[serde(default)]
    pub termination: Vec<TerminationRule>,
    /// Open the first valve on the predicted landing point instead of at its trigger (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub descent_start: Option<DescentStart>,
}

/// The ballast law: PI on the descent-speed error with a dead band and anti-windup. Without
/// `predictive` the error is the estimated descent speed's (as measured, late by the latency); with it
/// the error is the one the flight computer's model predicts (a Smith predictor with look-ahead, see
/// `control::closed_loop`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct BallastLaw {
    /// Proportional gain, (kg/s) per (m/s) of descent faster than the reference.
    pub kp_kg_s_per_m_s: f64,
    /// Integral gain, (kg/s) per metre of integrated speed error.
    pub ki_kg_s_per_m: f64,
    /// Errors smaller than this are treated as zero (and larger ones reduced by it), m/s.
    pub dead_band_m_s: f64,
    /// Predict the error with the flight computer's model instead of reading it off the estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictive: Option<Predictive>,
}

/// The predictive form of the ballast law: at each sample the flight computer flies its own copy of
/// zpb's model (the nominal balloon and forecast, never the run's perturbations) from the estimated
/// state through the commands already sent and not yet in effect (the latency), then `horizon_s`
/// further with no more ballast, and the PI law acts on the descent speed it predicts there against
/// the reference at the predicted altitude. A lift bias (kg, what the model gets wrong about the
/// balloon's weight: venting, helium fill, drag, the hopper's flow) is estimated from how the model's
/// one-sample predictions miss the estimate, by a scalar Kalman filter on a random walk.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Predictive {
    /// Look-ahead beyond the latency, s (0: a plain Smith predictor).
    pub horizon_s: f64,
    /// One-sigma prior of the lift bias, kg.
    pub lift_bias_sd_kg: f64,
    /// One-sigma random-walk step of the lift bias per sample, kg.
    pub lift_bias_walk_kg: f64,
}

/// What the controller sees: sampled, noisy, late (the sensor model of `sim::sensors` makes the
/// measurements from the true state; the controller gets nothing else), and how it estimates the
/// state from them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Sensing {
    /// Time between samples, s (samples at k · period after launch).
    pub sample_period_s: f64,
    /// One-sigma noise on each altitude sample, m.
    pub altitude_noise_m: f64,
    /// One-sigma noise on each vertical-speed sample, m/s.
    pub vertical_speed_noise_m_s: f64,
    /// Delay from a sample to the command it produces taking effect, s (the whole loop: sensing,
    /// telemetry, decision, uplink, actuation).
    pub latency_s: f64,
    /// The first-order low-pass filter on the vertical speed (the altitude read as measured), s (0: no
    /// filter). Exactly one of this and `estimator`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter_time_constant_s: Option<f64>,
    /// The state estimator instead of the low-pass filter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<Estimator>,
    /// Probability that a sample is lost (telemetry dropout): the estimator predicts through it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropout_probability: f64,
    /// One-sigma bias of the altitude sensor (drawn once per flight), m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub altitude_bias_sd_m: f64,
    /// One-sigma drift rate of the altitude sensor (drawn once per flight), m per hour.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub altitude_drift_sd_m_per_h: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// A state estimator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Estimator {
    /// A discrete Kalman filter on altitude, vertical speed and vertical acceleration (constant
    /// acceleration with piecewise-constant white jerk), updated by the altitude and vertical-speed
    /// samples with the sensing noises as their variances.
    Kalman(Kalman),
}

/// The Kalman filter's process noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Kalman {
    /// One-sigma jerk, held over each sample interval, m/s³.
    pub jerk_sd_m_s3: f64,
}

/// Actuator limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Actuators {
    /// The hopper's largest flow, kg/s (commands are clamped to [0, this]).
    pub max_ballast_rate_kg_s: f64,
    /// A valve rule may not change the valve until it has held its state this long, s.
    pub valve_min_dwell_s: f64,
    /// The hopper drops ballast in pulses of this mass, kg (0: a continuous flow). Each sample's rate
    /// becomes a whole number of pulses over the sample period, the remainder carried to the next.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ballast_quantum_kg: f64,
    /// Once opened, the valve stays open at least this long, s (a close before then waits).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub valve_min_open_s: f64,
}

/// Position-aware descent start (rapid recovery): from the first valve opening's trigger on, every
/// `check_every_s` the flight computer predicts where the balloon would land if it opened the valve
/// now (its model from the estimated state, the nominal forecast, the strategy's descent flown
/// ideally along its reference), and opens the valve when that landing is inside the recovery zone or
/// has passed its nearest point to the recovery point; at the latest `latest_after_float_s` after
/// float.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct DescentStart {
    pub recovery_lat_deg: f64,
    pub recovery_lon_deg: f64,
    /// Radius of the recovery zone around the recovery point, km.
    pub radius_km: f64,
    pub check_every_s: f64,
    pub latest_after_float_s: f64,
}

/// A valve rule evaluated at every sample instant on the estimated state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum ValveRule {
    /// Close the valve when the estimated descent speed exceeds this, m/s.
    CloseAboveDescentSpeedMS(f64),
    /// Close the valve when the estimated altitude is below this while descending, m.
    CloseBelowAltitudeM(f64),
    /// Close the valve when the measured height above the ground is below this while descending, m.
    CloseBelowAboveGroundM(f64),
}

/// When to cut the payload down (evaluated at sample instants on the estimated state, except `time_s`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum TerminationRule {
    /// At this many seconds after launch.
    TimeS(f64),
    /// When the estimated altitude exceeds this, m.
    AboveAltitudeM(f64),
    /// When the measured height above the ground exceeds this, m.
    AboveGroundM(f64),
    /// When the distance from the launch point exceeds this, km.
    DistanceFromLaunchKm(f64),
    /// When the clearance from this airspace's boundary falls below `min_clearance_km`, at the
    /// position the estimate predicts for the time the cut takes effect (one latency later).
    AirspaceClearance { airspace: crate::environment::airspace::AirspaceFile, min_clearance_km: f64 },
    /// When the estimated altitude climbs this far above the lowest estimate since the ballast law
    /// started, m ("climbing again after the ballast drop").
    ClimbAfterBallastM(f64),
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(
    ValveAction => "valve",
    BallastAction => "ballast",
    Strategy => "strategy",
    ClosedLoop => "closed_loop",
    BallastLaw => "law",
    Predictive => "law.predictive",
    Sensing => "sensing",
    Kalman => "sensing.estimator.kalman",
    Actuators => "actuators",
    DescentStart => "descent_start",
    TerminationRule => "termination",
);
