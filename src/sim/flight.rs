//! One flight from launch to its end: integrates the model segment by segment between discrete
//! events (float reached, full/slack, valve, ballast, touchdown, limits) and records the trajectory.

use crate::control::controller::{Action, Controller};
use crate::control::predictor::Predictor;
use crate::control::strategy::{AltitudeTrigger, Strategy};
use crate::environment::atmosphere::CEILING_M;
use crate::environment::earth::{self, MAX_LATITUDE_DEG};
use crate::environment::terrain::TERRAIN_CEILING_M;
use crate::environment::Environment;
use crate::sim::integrator::{integrate, Direction, Event, EventFn, Settings, StepLimits, Stop, Tolerances};
use crate::sim::model::{evaluate, fullness, fullness_of, Modes};
use crate::sim::onboard::OnboardModel;
use crate::sim::sensors::SensorModel;
use crate::sim::setup::{ActuatorFaults, FlightSetup};
use crate::sim::state::{FlightState, STATE_LEN};
use crate::sim::SimError;
use crate::warning::{Warning, WarningCode};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// How a flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum FlightOutcome {
    /// Touched down on the ground after lift-off.
    Landed,
    /// Still aloft at the scenario's time limit.
    TimeLimit,
    /// Helium fell below 0.1 % of the initial mass.
    GasExhausted,
    /// Crossed the top of the atmosphere model (86 km).
    Ceiling,
    /// Too little lift to leave the ground.
    NoLift,
    /// Reached the model's latitude limit (±85°, `environment::earth::MAX_LATITUDE_DEG`).
    PolarLimit,
    /// Cut down by a termination rule; the payload landed under its parachute.
    Terminated,
    /// Stopped because it climbed back after the ballast drop (only in the planner's own flights: see
    /// `PlannerSettings::climb_stop_m`).
    ClimbedBack,
    /// Stopped where its track came below the terrain ceiling over ground its DEM does not cover,
    /// with the DEM's `outside` rule `stop`.
    OutsideDem,
}

impl FlightOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            FlightOutcome::Landed => "landed",
            FlightOutcome::TimeLimit => "time_limit",
            FlightOutcome::GasExhausted => "gas_exhausted",
            FlightOutcome::Ceiling => "ceiling",
            FlightOutcome::NoLift => "no_lift",
            FlightOutcome::PolarLimit => "polar_limit",
            FlightOutcome::Terminated => "terminated",
            FlightOutcome::ClimbedBack => "climbed_back",
            FlightOutcome::OutsideDem => "outside_dem",
        }
    }
}

/// Helium below this fraction of the initial mass ends the flight as `gas_exhausted`.
pub const GAS_EXHAUSTED_FRACTION: f64 = 1e-3;

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum EventKind {
    FloatReached,
    BecameFull,
    BecameSlack,
    Control(Action),
    BallastEmpty,
    Touchdown,
    TimeLimit,
    GasExhausted,
    Ceiling,
    PolarLimit,
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct EventRecord {
    pub t_s: f64,
    pub kind: EventKind,
    pub state: FlightState,
}

/// One trajectory sample with the discrete modes in force.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Sample {
    pub t_s: f64,
    pub state: FlightState,
    pub modes: Modes,
}

/// Numerical settings of a flight: the integrator's tolerances and step limits, and the spacing of
/// the recorded samples. The defaults are the convergence study's (see [`SimOptions::default`]);
/// studies change them through the methods, e.g. `SimOptions::default().tolerances_scaled(0.1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    pub(crate) tolerances: Tolerances<STATE_LEN>,
    pub(crate) limits: StepLimits,
    /// Spacing of the recorded trajectory samples, s.
    pub(crate) sample_interval_s: f64,
    /// End the flight with outcome `climbed_back` once a recorded sample lies this far above the
    /// lowest one since the ballast drop started, m (`None`: fly on). For the planner, to which such
    /// a flight is a failure whatever it does afterwards.
    pub(crate) stop_climb_after_drop_m: Option<f64>,
}

impl SimOptions {
    /// Every tolerance (relative and absolute) multiplied by `factor` (0.1: ten times tighter).
    pub fn tolerances_scaled(self, factor: f64) -> Self {
        Self { tolerances: self.tolerances.scaled(factor), ..self }
    }

    /// The trajectory recorded every `seconds` (default 10 s).
    pub fn sample_interval_s(self, seconds: f64) -> Self {
        Self { sample_interval_s: seconds, ..self }
    }
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            // Absolute tolerances per component: altitude 0.1 mm, speed 10 µm/s, temperatures 10 µK,
            // masses 0.1 g, latitude/longitude 1e-11 rad (0.06 mm), valved helium 0.1 g. Chosen by
            // the convergence study: at these settings the baseline landing point moves ~60 m when
            // they are tightened tenfold (~240 m from rtol 1e-7, ~1 m from 1e-9 to 1e-10).
            tolerances: Tolerances { rtol: 1e-8, atol: [1e-4, 1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-11, 1e-11, 1e-4] },
            limits: StepLimits { initial_s: 1.0, max_s: 600.0, min_s: 1e-9, max_steps: 2_000_000 },
            sample_interval_s: 10.0,
            stop_climb_after_drop_m: None,
        }
    }
}

/// A simulated flight.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Flight {
    pub outcome: FlightOutcome,
    /// A sentence on how the flight ended, for people.
    pub message: String,
    /// Free lift at launch (buoyancy minus weight over g), kg.
    pub launch_free_lift_kg: f64,
    pub initial: FlightState,
    pub final_state: FlightState,
    pub final_time_s: f64,
    pub float_reached_s: Option<f64>,
    /// Samples every `sample_interval_s`, from launch to the last full interval.
    pub samples: Vec<Sample>,
    pub events: Vec<EventRecord>,
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    pub rhs_evaluations: usize,
    /// What the flight rests on that the user should know: a trigger it never met, ground it
    /// crossed that the DEM does not cover, time outside the forecast's box or valid times.
    pub warnings: Vec<Warning>,
}

impl Flight {
    /// When the ballast gate was first opened at a positive rate, s after launch.
    pub fn ballast_start_s(&self) -> Option<f64> {
        self.events
            .iter()
            .find(|e| matches!(e.kind, EventKind::Control(Action::SetBallastRate(k)) if k > 0.0))
            .map(|e| e.t_s)
    }

    /// Largest climb above the lowest altitude reached since the ballast drop started, m (0 without
    /// a drop), on the recorded samples.
    pub fn climb_after_ballast_start_m(&self) -> f64 {
        self.ballast_start_s().map_or(0.0, |t0| {
            let mut lowest = f64::INFINITY;
            let mut climb: f64 = 0.0;
            for s in self.samples.iter().filter(|s| s.t_s >= t0) {
                lowest = lowest.min(s.state.altitude_m);
                climb = climb.max(s.state.altitude_m - lowest);
            }
            climb
        })
    }
}

/// What an event function watches for.
#[derive(Clone, Copy)]
enum Watch {
    Touchdown,
    Ceiling,
    Gas,
    /// |latitude| reaches the model's limit.
    PolarLimit,
    Float,
    /// Slack → full: the free gas volume reaches the design volume.
    Full,
    /// Full → slack: the ducts would have to pass gas inward.
    Slack,
    BallastEmpty,
    /// An armed altitude rule of the controller (rule index, altitude).
    Rule(usize, AltitudeTrigger),
    /// The track leaves the horizontal box of a regional forecast whose `outside_box` is `error`.
    WeatherBox,
}

/// The fixed inputs of a segment's event functions.
#[derive(Clone, Copy)]
struct Segment<'a> {
    setup: &'a FlightSetup,
    modes: Modes,
    gas_floor_kg: f64,
    /// The right-hand side's last point with the duct demand and fullness it found there: the
    /// full ↔ slack events are evaluated at the end of every step, where the integrator's last stage
    /// has just evaluated the model (same t, same y), so they reuse that instead of evaluating the
    /// model (or the gas) again.
    last_rhs: &'a LastRhs,
}

/// The latest right-hand-side evaluation's point and what the mode events read from it.
#[derive(Clone, Copy)]
struct LastEvaluation {
    t_s: f64,
    y: [f64; STATE_LEN],
    duct_demand_kg_s: f64,
    fullness: f64,
}

type LastRhs = std::cell::Cell<Option<LastEvaluation>>;

impl LastEvaluation {
    /// What `read` takes from the last evaluation if it was at (t, y).
    fn at<T>(last: &LastRhs, t: f64, y: &[f64; STATE_LEN], read: impl Fn(&Self) -> T) -> Option<T> {
        last.get().filter(|l| l.t_s == t && l.y == *y).map(|l| read(&l))
    }
}

impl Watch {
    /// The integrator event that watches for this.
    fn event<'a>(self, seg: Segment<'a>) -> Event<'a, STATE_LEN, Watch> {
        fn state(y: &[f64; STATE_LEN]) -> FlightState {
            FlightState::from_vector(y)
        }
        let (g, direction): (EventFn<'a, STATE_LEN>, Direction) = match self {
            Watch::Touchdown => {
                let env = &seg.setup.environment;
                if env.ground_model.is_flat() {
                    let ground_m = env.ground_model.flat_m;
                    (Box::new(move |_, y| state(y).altitude_m - ground_m), Direction::Falling)
                } else {
                    (Box::new(move |_, y| height_above_terrain_m(env, &state(y))), Direction::Falling)
                }
            }
            Watch::WeatherBox => {
                let env = &seg.setup.environment;
                (
                    Box::new(move |_, y| {
                        let s = state(y);
                        env.weather_box_margin_deg(s.latitude_deg(), s.longitude_deg()).unwrap_or(1.0)
                    }),
                    Direction::Falling,
                )
            }
            Watch::Ceiling => (Box::new(|_, y| state(y).altitude_m - CEILING_M), Direction::Rising),
            Watch::Gas => (Box::new(move |_, y| state(y).helium_mass_kg - seg.gas_floor_kg), Direction::Falling),
            Watch::PolarLimit => {
                // A hair (1e-9 rad, 6 mm) beyond the limit, so that a flight launched on the limit
                // itself starts on the near side (g < 0): no crossing starts from g = 0, and such a
                // flight went on to the pole and a NaN.
                let limit_rad = MAX_LATITUDE_DEG.to_radians() + POLAR_LIMIT_MARGIN_RAD;
                (Box::new(move |_, y| state(y).latitude_rad.abs() - limit_rad), Direction::Rising)
            }
            Watch::Float => (Box::new(|_, y| state(y).vertical_speed_m_s), Direction::Falling),
            Watch::Full => (
                Box::new(move |t, y| {
                    LastEvaluation::at(seg.last_rhs, t, y, |l| l.fullness)
                        .unwrap_or_else(|| fullness(seg.setup, t, &state(y)))
                }),
                Direction::Rising,
            ),
            Watch::Slack => (
                Box::new(move |t, y| {
                    LastEvaluation::at(seg.last_rhs, t, y, |l| l.duct_demand_kg_s)
                        .unwrap_or_else(|| evaluate(seg.setup, t, &state(y), &seg.modes).diagnostics.duct_demand_kg_s)
                }),
                Direction::Rising,
            ),
            Watch::BallastEmpty => (Box::new(|_, y| state(y).ballast_mass_kg), Direction::Falling),
            Watch::Rule(_, a) if a.above_ground => {
                let setup = seg.setup;
                (
                    Box::new(move |_, y| {
                        let s = state(y);
                        s.altitude_m - flight_computer_ground_m(setup, s.latitude_deg(), s.longitude_deg()) - a.z_m
                    }),
                    Direction::Falling,
                )
            }
            Watch::Rule(_, a) => (Box::new(move |_, y| state(y).altitude_m - a.z_m), Direction::Falling),
        };
        Event { g, direction, tag: self }
    }

    /// What this segment watches for, in a fixed order (the first of simultaneous crossings wins).
    fn for_segment(setup: &FlightSetup, flight: &Flight, modes: &Modes, controller: &Controller) -> Vec<Watch> {
        let mut w = vec![Watch::Touchdown, Watch::Ceiling, Watch::Gas, Watch::PolarLimit];
        if setup.environment.stops_outside_weather_box() {
            w.push(Watch::WeatherBox);
        }
        if flight.float_reached_s.is_none() {
            w.push(Watch::Float);
        }
        w.push(if modes.full { Watch::Slack } else { Watch::Full });
        if modes.ballast_gate_open {
            w.push(Watch::BallastEmpty);
        }
        w.extend(controller.altitude_triggers().into_iter().map(|(i, a)| Watch::Rule(i, a)));
        w
    }
}

/// Height above the ground for the touchdown event when the ground is not flat, m: the altitude
/// minus the ground model's height under the point. Above [`TERRAIN_CEILING_M`] it is the altitude
/// itself (positive, as the true height is; the terrain is not read up there). Where the ground is
/// unknown (a DEM whose `outside` is `stop`, or a tile that cannot be read) it is −1, so that the
/// event is located where the track comes down over such ground, and the flight stops there.
pub fn height_above_terrain_m(env: &Environment, s: &FlightState) -> f64 {
    if s.altitude_m >= TERRAIN_CEILING_M {
        return s.altitude_m;
    }
    match env.ground_at(s.latitude_rad, s.longitude_rad) {
        Ok(g) => s.altitude_m - g.height_m,
        Err(_) => -1.0,
    }
}

/// A touchdown located where the ground is unknown: the DEM has no elevation and its rule is
/// `stop` (the flight ends with outcome `outside_dem`), or a tile cannot be read (an error that
/// names it).
fn check_terrain(env: &Environment, t_s: f64, s: &FlightState) -> Result<Option<FlightOutcome>, SimError> {
    match env.ground_at(s.latitude_rad, s.longitude_rad) {
        Ok(_) => Ok(None),
        Err(
            crate::environment::terrain::DemMiss::NoTile { .. } | crate::environment::terrain::DemMiss::Void { .. },
        ) => Ok(Some(FlightOutcome::OutsideDem)),
        Err(miss) => Err(SimError::Terrain {
            t_s,
            altitude_m: s.altitude_m,
            lat_deg: s.latitude_deg(),
            lon_deg: earth::normalize_lon_deg(s.longitude_deg()),
            miss,
        }),
    }
}

/// The flight computer's ground under its position estimate, m: it carries the region's terrain
/// (the scenario's ground model: DEM, forecast orography or flat), and where that has no answer it
/// takes `ground.elevation_m`. The position estimate is the measured one (exact today: no
/// position noise is modelled), so a filter that estimates the position replaces only the
/// arguments.
fn flight_computer_ground_m(setup: &FlightSetup, lat_deg: f64, lon_deg: f64) -> f64 {
    let model = &setup.environment.ground_model;
    model.at(lat_deg, lon_deg).map_or(model.flat_m, |g| g.height_m)
}

/// How far past [`MAX_LATITUDE_DEG`] the polar-limit event lies, rad (see `Watch::PolarLimit`).
const POLAR_LIMIT_MARGIN_RAD: f64 = 1e-9;

/// How one integration segment ended.
enum SegmentEnd {
    /// The flight is over.
    Over(FlightOutcome),
    /// Go on with the next segment.
    Continue,
}

/// Where a flight, or a piece of one, starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    pub t_s: f64,
    pub state: FlightState,
    /// When float was reached, if it was before `t_s`.
    pub float_reached_s: Option<f64>,
}

/// Flies `setup` under `strategy`.
pub fn simulate(setup: &FlightSetup, strategy: &Strategy, opts: &SimOptions) -> Result<Flight, SimError> {
    let start = Start { t_s: 0.0, state: setup.initial, float_reached_s: None };
    fly_from(setup, &start, strategy, None, opts, setup.time_limit_s, true).map(|(f, _)| f)
}

/// Flies `setup` under `strategy` from `start` (a point of a flight, its time after launch) until
/// `end_s` (outcome `time_limit` there) or an earlier end: what the flight computer's model predicts
/// with (`sim::onboard`). Time triggers at or before `start.t_s` fire at once.
pub fn simulate_from(
    setup: &FlightSetup,
    start: &Start,
    strategy: &Strategy,
    opts: &SimOptions,
    end_s: f64,
) -> Result<Flight, SimError> {
    fly_from(setup, start, strategy, None, opts, end_s, false).map(|(f, _)| f)
}

/// A flight under way, in two pieces (`zpb track`): [`simulate`] until `end_s` with the control state
/// there (the rules that fired, a law's state), which [`continue_from`] takes on from another state.
pub fn simulate_until(
    setup: &FlightSetup,
    strategy: &Strategy,
    opts: &SimOptions,
    end_s: f64,
) -> Result<(Flight, Controller), SimError> {
    let start = Start { t_s: 0.0, state: setup.initial, float_reached_s: None };
    fly_from(setup, &start, strategy, None, opts, end_s, true)
}

/// Flies on from `start` with the control state `controller` of the flight so far (from
/// [`simulate_until`]): rules that fired before do not fire again, and an altitude trigger crossed
/// before is not waited for.
pub fn continue_from(
    setup: &FlightSetup,
    start: &Start,
    strategy: &Strategy,
    controller: Controller,
    opts: &SimOptions,
    end_s: f64,
) -> Result<Flight, SimError> {
    fly_from(setup, start, strategy, Some(controller), opts, end_s, false).map(|(f, _)| f)
}

fn fly_from(
    setup: &FlightSetup,
    start: &Start,
    strategy: &Strategy,
    controller: Option<Controller>,
    opts: &SimOptions,
    end_s: f64,
    at_launch: bool,
) -> Result<(Flight, Controller), SimError> {
    let mut state = start.state;
    let t0 = start.t_s;
    let mut modes = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let first = evaluate(setup, t0, &state, &modes);
    modes.full = first.diagnostics.gas.free_volume_m3 >= setup.system.design_volume_m3;
    let launch_free_lift_kg = first.diagnostics.free_lift_n / first.diagnostics.ambient.gravity_m_s2;
    let mut flight = Flight {
        outcome: FlightOutcome::NoLift,
        message: String::new(),
        launch_free_lift_kg,
        initial: state,
        final_state: state,
        final_time_s: t0,
        float_reached_s: start.float_reached_s,
        samples: vec![Sample { t_s: t0, state, modes }],
        events: Vec::new(),
        accepted_steps: 0,
        rejected_steps: 0,
        rhs_evaluations: 1,
        warnings: Vec::new(),
    };
    if at_launch && first.rates.vertical_speed_m_s <= 0.0 {
        flight.message = format!(
            "no lift: free lift at launch is {launch_free_lift_kg:.1} kg (buoyancy minus weight); add helium or lighten the load"
        );
        return Ok((flight, Controller::new(strategy, (setup.launch_lat_deg, setup.launch_lon_deg))));
    }
    let gas_floor_kg = GAS_EXHAUSTED_FRACTION * setup.initial.helium_mass_kg;
    let (sensors, onboard) = match strategy {
        Strategy::ClosedLoop(c) => {
            let needs_model = c.law.predictive.is_some() || c.descent_start.is_some();
            (Some(SensorModel::new(&c.sensing, c.seed)), needs_model.then(|| OnboardModel::new(setup.onboard_model())))
        }
        _ => (None, None),
    };
    let mut run = Run {
        setup,
        opts,
        controller: controller
            .unwrap_or_else(|| Controller::new(strategy, (setup.launch_lat_deg, setup.launch_lon_deg))),
        sensors,
        onboard,
        plant: Plant::default(),
        ballast_empty: state.ballast_mass_kg <= 0.0,
        gas_floor_kg,
        t: t0,
        end_s,
        h: opts.limits.initial_s,
        next_sample: t0 + opts.sample_interval_s,
        parachute: false,
        lowest_after_drop_m: f64::INFINITY,
        climbed_back: false,
    };
    let outcome = loop {
        if let SegmentEnd::Over(outcome) = run.segment(&mut flight, &mut state, &mut modes)? {
            break outcome;
        }
    };
    let t = run.t;
    let highest_m = flight.samples.iter().map(|s| s.state.altitude_m).fold(state.altitude_m, f64::max);
    for a in run.controller.unmet_altitude_triggers() {
        let what = if a.above_ground { "m above the ground" } else { "m" };
        flight.warnings.push(Warning::new(
            WarningCode::TriggerNeverMet,
            format!(
                "the strategy's trigger `descending through {} {what}` never happened (highest point {highest_m:.0} m), so its actions were not taken",
                a.z_m
            ),
        ));
    }
    flight.warnings.extend(run.plant.notes.into_iter().map(|message| Warning {
        code: WarningCode::ActuatorFault,
        message,
        count: 1,
    }));
    flight.outcome = outcome;
    flight.final_state = state;
    flight.final_time_s = t;
    let coverage = coverage_warnings(setup, &flight);
    flight.warnings.extend(coverage);
    flight.message = match outcome {
        FlightOutcome::Landed => format!("landed after {:.2} h", t / 3600.0),
        FlightOutcome::TimeLimit => {
            format!("still aloft at {:.0} m when the time limit of {:.0} s was reached", state.altitude_m, end_s)
        }
        FlightOutcome::GasExhausted => format!("helium fell below {:.1} kg at {:.0} m", gas_floor_kg, state.altitude_m),
        FlightOutcome::Ceiling => format!("crossed the {CEILING_M:.0} m top of the atmosphere model"),
        FlightOutcome::PolarLimit => format!(
            "reached latitude {:.2}° at {:.0} m, the model's limit of ±{MAX_LATITUDE_DEG}° (the wind equations are singular at the poles)",
            state.latitude_deg(),
            state.altitude_m
        ),
        FlightOutcome::ClimbedBack => format!(
            "stopped at {:.2} h at {:.0} m: it climbed {:.0} m back after the ballast drop",
            t / 3600.0,
            state.altitude_m,
            flight.climb_after_ballast_start_m()
        ),
        FlightOutcome::OutsideDem => format!(
            "stopped at {:.2} h at {:.0} m over {:.4}°, {:.4}°, where the DEM has no elevation (its `outside` is \"stop\")",
            t / 3600.0,
            state.altitude_m,
            state.latitude_deg(),
            earth::normalize_lon_deg(state.longitude_deg())
        ),
        FlightOutcome::NoLift => unreachable!(),
        FlightOutcome::Terminated => {
            let cut = flight.events.iter().find(|e| e.kind == EventKind::Control(Action::Terminate));
            let (tc, zc) = cut.map_or((t, state.altitude_m), |e| (e.t_s, e.state.altitude_m));
            format!(
                "cut down at {:.2} h at {zc:.0} m; the payload landed under its parachute after {:.2} h",
                tc / 3600.0,
                t / 3600.0
            )
        }
    };
    Ok((flight, run.controller))
}

/// What the valve and the hopper do, given what they are commanded and the flight's faults: the
/// times of the first opening, closing and ballast command that the faults count from.
#[derive(Debug, Clone, Default)]
struct Plant {
    first_open_s: Option<f64>,
    first_close_s: Option<f64>,
    first_drop_s: Option<f64>,
    /// The faults that acted, in words.
    notes: Vec<String>,
}

impl Plant {
    /// The valve state and ballast rate delivered at `t_s` (before the flow factor).
    fn realise(&mut self, f: &ActuatorFaults, t_s: f64, valve: bool, rate_kg_s: f64) -> (bool, f64) {
        if valve && self.first_open_s.is_none() {
            self.first_open_s = Some(t_s);
            if f.valve_stuck_closed_s > 0.0 {
                self.notes.push(format!(
                    "fault: the valve stuck closed for {:.0} s after it was commanded open at {t_s:.0} s",
                    f.valve_stuck_closed_s
                ));
            }
        }
        if !valve && self.first_open_s.is_some() && self.first_close_s.is_none() {
            self.first_close_s = Some(t_s);
            if f.valve_stuck_open_s > 0.0 {
                self.notes.push(format!(
                    "fault: the valve stuck open for {:.0} s after it was commanded closed at {t_s:.0} s",
                    f.valve_stuck_open_s
                ));
            }
        }
        if rate_kg_s > 0.0 && self.first_drop_s.is_none() {
            self.first_drop_s = Some(t_s);
            if let Some(j) = f.ballast_jam {
                self.notes.push(format!(
                    "fault: the ballast hopper jammed for {:.0} s from {:.0} s",
                    j.duration_s,
                    t_s + j.start_s
                ));
            }
        }
        let within = |from: Option<f64>, d: f64| d > 0.0 && from.is_some_and(|a| t_s + 1e-9 >= a && t_s + 1e-9 < a + d);
        let mut open = valve;
        if within(self.first_open_s, f.valve_stuck_closed_s) {
            open = false;
        }
        if within(self.first_close_s, f.valve_stuck_open_s) {
            open = true;
        }
        let jammed = f.ballast_jam.is_some_and(|j| within(self.first_drop_s.map(|d| d + j.start_s), j.duration_s));
        (open, if jammed { 0.0 } else { rate_kg_s })
    }

    /// The next time after `t_s` at which a fault starts or ends.
    fn next_change_s(&self, f: &ActuatorFaults, t_s: f64) -> Option<f64> {
        let mut times = Vec::new();
        if let Some(o) = self.first_open_s.filter(|_| f.valve_stuck_closed_s > 0.0) {
            times.push(o + f.valve_stuck_closed_s);
        }
        if let Some(c) = self.first_close_s.filter(|_| f.valve_stuck_open_s > 0.0) {
            times.push(c + f.valve_stuck_open_s);
        }
        if let (Some(d), Some(j)) = (self.first_drop_s, f.ballast_jam) {
            times.extend([d + j.start_s, d + j.start_s + j.duration_s]);
        }
        times.into_iter().filter(|&x| x > t_s + 1e-9).min_by(f64::total_cmp)
    }
}

/// The spans of a flight (on its recorded samples and its end point) where `outside(t, state)`
/// holds: (seconds outside, number of separate spans, the first such point).
fn time_outside(
    flight: &Flight,
    outside: impl Fn(f64, &FlightState) -> bool,
) -> (f64, u32, Option<(f64, FlightState)>) {
    let points: Vec<(f64, FlightState)> = flight
        .samples
        .iter()
        .map(|s| (s.t_s, s.state))
        .chain(std::iter::once((flight.final_time_s, flight.final_state)))
        .collect();
    let (mut secs, mut spans, mut first, mut was) = (0.0, 0u32, None, false);
    for (k, (t, s)) in points.iter().enumerate() {
        let out = outside(*t, s);
        if out {
            secs += points.get(k + 1).map_or(0.0, |n| n.0 - t);
            first = first.or(Some((*t, *s)));
            spans += u32::from(!was);
        }
        was = out;
    }
    (secs, spans, first)
}

/// Where the flight's data ran out: the DEM's cover (below the terrain ceiling), a regional
/// forecast's box and the forecast's valid times, each with when it started, how long and what
/// fraction of the flight, on the recorded samples (every `sample_interval_s`).
fn coverage_warnings(setup: &FlightSetup, flight: &Flight) -> Vec<Warning> {
    let env = &setup.environment;
    let total_s = flight.final_time_s.max(f64::MIN_POSITIVE);
    let share =
        |secs: f64| format!("{:.1} h of {:.1} h ({:.0} %)", secs / 3600.0, total_s / 3600.0, 100.0 * secs / total_s);
    let place =
        |s: &FlightState| format!("{:.4}°, {:.4}°", s.latitude_deg(), earth::normalize_lon_deg(s.longitude_deg()));
    let mut out = Vec::new();
    let model = &env.ground_model;
    if model.dem.is_some() {
        let miss = |s: &FlightState| {
            (s.altitude_m < TERRAIN_CEILING_M).then(|| model.dem_miss(s.latitude_deg(), s.longitude_deg())).flatten()
        };
        let (secs, spans, first) = time_outside(flight, |_, s| miss(s).is_some());
        if let Some((t, s)) = first {
            let fallback = match (model.dem.as_ref().map(|d| d.outside), model.fallback()) {
                (Some(crate::environment::terrain::OutsideDem::Stop), _) => "the flight stopped there".to_string(),
                (Some(crate::environment::terrain::OutsideDem::SeaLevel), _) => "the ground there is sea level".into(),
                (_, crate::environment::ground::GroundSource::GfsOrography) => {
                    "the ground there is the forecast's surface height".into()
                }
                _ => format!("the ground there is ground.elevation_m ({:.0} m)", model.flat_m),
            };
            let why = miss(&s).map_or(String::new(), |m| format!(": {m}"));
            out.push(Warning {
                code: WarningCode::OutsideDem,
                message: format!(
                    "the track came below {TERRAIN_CEILING_M:.0} m over ground the DEM does not cover at {t:.0} s ({}{why}) and was there for {}; {fallback}",
                    place(&s),
                    share(secs)
                ),
                count: spans,
            });
        }
    }
    for g in env.gfs_fields() {
        if !g.is_global() {
            let (secs, spans, first) = time_outside(flight, |_, s| !g.covers(s.latitude_deg(), s.longitude_deg()));
            if let Some((t, s)) = first {
                let [so, no, we, ea] = g.bounds_deg();
                out.push(Warning {
                    code: WarningCode::OutsideWeatherBox,
                    message: format!(
                        "the track left the forecast's box ({so}° to {no}° N, {we}° to {ea}° E) at {t:.0} s ({}) and was outside it for {}: the values at its edges were held",
                        place(&s),
                        share(secs)
                    ),
                    count: spans,
                });
            }
        }
        let (t0, t1) = g.time_span_unix_s();
        let launch = env.launch_time.unix_seconds();
        let (secs, spans, first) = time_outside(flight, |t, _| launch + t < t0 - 1.0 || launch + t > t1 + 1.0);
        if let Some((t, _)) = first {
            let span = format!(
                "{} to {}",
                crate::environment::time::UtcInstant::from_unix_seconds(t0),
                crate::environment::time::UtcInstant::from_unix_seconds(t1)
            );
            out.push(Warning {
                code: WarningCode::OutsideWeatherTime,
                message: format!(
                    "the flight was outside the forecast's valid times ({span}) from {t:.0} s for {}: the nearest forecast was held",
                    share(secs)
                ),
                count: spans,
            });
        }
    }
    out
}

/// The running state of the flight loop between segments.
struct Run<'a> {
    setup: &'a FlightSetup,
    opts: &'a SimOptions,
    controller: Controller,
    /// A closed-loop strategy's sensors.
    sensors: Option<SensorModel>,
    /// Its flight computer's model (when its law or landing watch predicts).
    onboard: Option<OnboardModel<'a>>,
    plant: Plant,
    ballast_empty: bool,
    gas_floor_kg: f64,
    t: f64,
    /// The flight ends here with `time_limit` (the scenario's limit, or a prediction's horizon).
    end_s: f64,
    /// Step size to start the next segment with, s.
    h: f64,
    next_sample: f64,
    /// Cut down: the payload descends under its parachute.
    parachute: bool,
    /// The lowest recorded altitude since the ballast drop started, m (for
    /// [`SimOptions::stop_climb_after_drop_m`]).
    lowest_after_drop_m: f64,
    /// The climb watch stopped the flight.
    climbed_back: bool,
}

impl Run<'_> {
    /// Applies the controller's due actions, integrates to the next event or control time, and
    /// handles what stopped the integration.
    fn segment(
        &mut self,
        flight: &mut Flight,
        state: &mut FlightState,
        modes: &mut Modes,
    ) -> Result<SegmentEnd, SimError> {
        let setup = self.setup;
        if self.controller.sample_due(self.t) {
            if let Some(sensors) = self.sensors.as_mut() {
                let m = sensors.measure(self.t, state, |la, lo| flight_computer_ground_m(setup, la, lo));
                self.controller.sample(&m, self.onboard.as_mut().map(|o| o as &mut dyn Predictor));
            }
        }
        for a in self.controller.fire_due(self.t, flight.float_reached_s) {
            flight.events.push(EventRecord { t_s: self.t, kind: EventKind::Control(a), state: *state });
        }
        if self.controller.terminated() && !self.parachute {
            self.parachute = true;
        }
        if self.parachute {
            return self.parachute_segment(flight, state, modes);
        }
        let (valve, rate) = self.plant.realise(
            &setup.faults,
            self.t,
            self.controller.valve_open(),
            self.controller.ballast_rate_kg_s(),
        );
        modes.valve_open = valve;
        modes.ballast_rate_kg_s = rate * setup.ballast_flow_factor;
        modes.ballast_gate_open = modes.ballast_rate_kg_s > 0.0 && !self.ballast_empty;
        let t_end = self
            .controller
            .next_time_s(flight.float_reached_s)
            .into_iter()
            .chain(self.plant.next_change_s(&setup.faults, self.t))
            .fold(self.end_s, f64::min);
        // A full balloon whose ducts would have to pass gas inward is slack. The full → slack event
        // finds the demand rising through zero inside a segment; a mode change at a segment's start
        // (the valve closing: its outflow was holding the demand below zero) makes it jump above zero
        // with no crossing to find, and the envelope stayed "full" (venting through the ducts at any
        // altitude the balloon later climbed at). Checked here, where the modes change.
        if modes.full && evaluate(setup, self.t, state, modes).diagnostics.duct_demand_kg_s > 0.0 {
            modes.full = false;
            flight.events.push(EventRecord { t_s: self.t, kind: EventKind::BecameSlack, state: *state });
        }

        let m = *modes;
        let last_rhs = LastRhs::new(None);
        let seg = Segment { setup, modes: m, gas_floor_kg: self.gas_floor_kg, last_rhs: &last_rhs };
        let events: Vec<_> =
            Watch::for_segment(setup, flight, modes, &self.controller).into_iter().map(|w| w.event(seg)).collect();
        let rhs = |t: f64, y: &[f64; STATE_LEN]| {
            let ev = evaluate(setup, t, &FlightState::from_vector(y), &m);
            last_rhs.set(Some(LastEvaluation {
                t_s: t,
                y: *y,
                duct_demand_kg_s: ev.diagnostics.duct_demand_kg_s,
                fullness: fullness_of(setup, &ev.diagnostics.gas),
            }));
            ev.rates.to_vector()
        };
        let stop = self.advance(rhs, t_end, &events, m, flight, state)?;
        let t = self.t;
        // The climb watch ends the flight whatever else stopped the integration at the same time
        // (an event located there, or the end of the segment).
        if self.climbed_back {
            return Ok(SegmentEnd::Over(FlightOutcome::ClimbedBack));
        }
        let watch = match stop {
            Stop::EndTime if t >= self.end_s => {
                flight.events.push(EventRecord { t_s: t, kind: EventKind::TimeLimit, state: *state });
                return Ok(SegmentEnd::Over(FlightOutcome::TimeLimit));
            }
            Stop::EndTime => return Ok(SegmentEnd::Continue),
            // A closed-loop command falls due: the next segment applies it.
            Stop::Observer => return Ok(SegmentEnd::Continue),
            Stop::Event(j) => events[j].tag,
        };
        drop(events);
        if matches!(watch, Watch::Touchdown) {
            if let Some(outcome) = check_terrain(&setup.environment, t, state)? {
                return Ok(SegmentEnd::Over(outcome));
            }
        }
        if matches!(watch, Watch::WeatherBox) {
            return Err(SimError::OutsideWeatherBox {
                t_s: t,
                altitude_m: state.altitude_m,
                lat_deg: state.latitude_deg(),
                lon_deg: earth::normalize_lon_deg(state.longitude_deg()),
            });
        }
        Ok(self.handle(watch, flight, state, modes))
    }

    /// Integrates from the current time and state to `t_end` or the first of `events`, recording the
    /// samples on the way (with the modes `m` held) and the step counts; returns why it stopped.
    fn advance<F>(
        &mut self,
        rhs: F,
        t_end: f64,
        events: &[Event<'_, STATE_LEN, Watch>],
        m: Modes,
        flight: &mut Flight,
        state: &mut FlightState,
    ) -> Result<Stop, SimError>
    where
        F: FnMut(f64, &[f64; STATE_LEN]) -> [f64; STATE_LEN],
    {
        let opts = self.opts;
        let settings =
            Settings { tolerances: opts.tolerances, limits: StepLimits { initial_s: self.h, ..opts.limits } };
        // The climb watch: armed once the drop has started, never under the parachute.
        let watch = opts.stop_climb_after_drop_m.filter(|_| !self.parachute).zip(flight.ballast_start_s());
        let (lowest, climbed) = (&mut self.lowest_after_drop_m, &mut self.climbed_back);
        let (controller, sensors, onboard) = (&mut self.controller, &mut self.sensors, &mut self.onboard);
        let setup = self.setup;
        let (interval, samples, next_sample) = (opts.sample_interval_s, &mut flight.samples, &mut self.next_sample);
        // Within each step, in time order: the trajectory samples; the closed-loop controller's
        // samples, measured on the step's dense output (the integration goes on through them); and
        // the commands they queue, where the integration stops so that the next segment applies them.
        let out = integrate(rhs, self.t, state.to_vector(), t_end, events, &settings, |step, t_stop| loop {
            let (t_sample, t_command) = (controller.next_sample_s(), controller.next_command_s());
            let t_control = t_sample.into_iter().chain(t_command).min_by(f64::total_cmp);
            if *next_sample <= t_stop && t_control.is_none_or(|c| *next_sample <= c) {
                let sample =
                    Sample { t_s: *next_sample, state: FlightState::from_vector(&step.eval(*next_sample)), modes: m };
                samples.push(sample);
                *next_sample += interval;
                if let Some((stop_m, _)) = watch.filter(|&(_, t0)| sample.t_s >= t0) {
                    *lowest = lowest.min(sample.state.altitude_m);
                    if sample.state.altitude_m - *lowest > stop_m {
                        *climbed = true;
                        return ControlFlow::Break(sample.t_s);
                    }
                }
                continue;
            }
            match (t_command, t_sample) {
                (Some(c), _) if c <= t_stop && t_sample.is_none_or(|s| c <= s) => return ControlFlow::Break(c),
                (_, Some(ts)) if ts <= t_stop => {
                    if let Some(sensors) = sensors.as_mut() {
                        let truth = FlightState::from_vector(&step.eval(ts));
                        let m = sensors.measure(ts, &truth, |la, lo| flight_computer_ground_m(setup, la, lo));
                        controller.sample(&m, onboard.as_mut().map(|o| o as &mut dyn Predictor));
                    }
                }
                _ => return ControlFlow::Continue(()),
            }
        })?;
        flight.accepted_steps += out.accepted_steps;
        flight.rejected_steps += out.rejected_steps;
        flight.rhs_evaluations += out.rhs_evaluations;
        self.t = out.t;
        *state = FlightState::from_vector(&out.y);
        self.h = out.next_step_s;
        Ok(out.stop)
    }

    /// After a cut-down: the payload under its parachute, to touchdown or the time limit.
    fn parachute_segment(
        &mut self,
        flight: &mut Flight,
        state: &mut FlightState,
        modes: &mut Modes,
    ) -> Result<SegmentEnd, SimError> {
        let setup = self.setup;
        modes.valve_open = false;
        modes.ballast_gate_open = false;
        modes.ballast_rate_kg_s = 0.0;
        let m = *modes;
        let last_rhs = LastRhs::new(None);
        let seg = Segment { setup, modes: m, gas_floor_kg: self.gas_floor_kg, last_rhs: &last_rhs };
        let events = [Watch::Touchdown.event(seg)];
        let rhs =
            |t: f64, y: &[f64; STATE_LEN]| parachute_rates(setup, t, &FlightState::from_vector(y), &m).to_vector();
        let stop = self.advance(rhs, self.end_s, &events, m, flight, state)?;
        let kind = if matches!(stop, Stop::Event(_)) { EventKind::Touchdown } else { EventKind::TimeLimit };
        if kind == EventKind::Touchdown {
            if let Some(outcome) = check_terrain(&setup.environment, self.t, state)? {
                return Ok(SegmentEnd::Over(outcome));
            }
        }
        flight.events.push(EventRecord { t_s: self.t, kind, state: *state });
        Ok(SegmentEnd::Over(if kind == EventKind::Touchdown {
            FlightOutcome::Terminated
        } else {
            FlightOutcome::TimeLimit
        }))
    }

    /// Records the event that stopped a segment at `self.t` and applies its effect.
    fn handle(&mut self, watch: Watch, flight: &mut Flight, state: &mut FlightState, modes: &mut Modes) -> SegmentEnd {
        let t = self.t;
        let mut record = |kind, state: &FlightState| flight.events.push(EventRecord { t_s: t, kind, state: *state });
        // The events that end the flight, with their outcomes.
        let end = match watch {
            Watch::Touchdown => Some((EventKind::Touchdown, FlightOutcome::Landed)),
            Watch::Ceiling => Some((EventKind::Ceiling, FlightOutcome::Ceiling)),
            Watch::Gas => Some((EventKind::GasExhausted, FlightOutcome::GasExhausted)),
            Watch::PolarLimit => Some((EventKind::PolarLimit, FlightOutcome::PolarLimit)),
            _ => None,
        };
        if let Some((kind, outcome)) = end {
            record(kind, state);
            return SegmentEnd::Over(outcome);
        }
        match watch {
            Watch::Touchdown | Watch::Ceiling | Watch::Gas | Watch::PolarLimit | Watch::WeatherBox => {}
            Watch::Float => {
                record(EventKind::FloatReached, state);
                flight.float_reached_s = Some(t);
            }
            Watch::Full => {
                record(EventKind::BecameFull, state);
                modes.full = true;
            }
            Watch::Slack => {
                record(EventKind::BecameSlack, state);
                modes.full = false;
            }
            Watch::BallastEmpty => {
                state.ballast_mass_kg = 0.0;
                self.ballast_empty = true;
                record(EventKind::BallastEmpty, state);
            }
            Watch::Rule(i, _) => {
                for a in self.controller.fire_altitude(i, t) {
                    record(EventKind::Control(a), state);
                }
            }
        }
        SegmentEnd::Continue
    }
}

/// The payload's rates under its parachute (mass: the payload and the ballast left; only altitude,
/// speed and position change). The horizontal rates are the model's own (drift with the wind).
fn parachute_rates(setup: &FlightSetup, t_s: f64, s: &FlightState, modes: &Modes) -> FlightState {
    let e = evaluate(setup, t_s, s, modes);
    let amb = e.diagnostics.ambient;
    let mass_kg = setup.system.payload_mass_kg + s.ballast_mass_kg;
    let v = s.vertical_speed_m_s;
    let dv = match setup.parachute {
        Some(p) => p.acceleration_m_s2(mass_kg, amb.air.density_kg_m3, amb.gravity_m_s2, v),
        None => -amb.gravity_m_s2,
    };
    FlightState {
        altitude_m: v,
        vertical_speed_m_s: dv,
        latitude_rad: e.rates.latitude_rad,
        longitude_rad: e.rates.longitude_rad,
        ..FlightState::default()
    }
}
