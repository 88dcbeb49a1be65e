//! One flight from launch to its end: integrates the model segment by segment between discrete
//! events (float reached, full/slack, valve, ballast, touchdown, limits) and records the trajectory.

use crate::atmosphere::CEILING_M;
use crate::balloon::gas::GasBubble;
use crate::control::{Action, Controller};
use crate::earth;
use crate::error::ZpbError;
use crate::integrator::{integrate, Direction, Event, StepLimits, Stop, Tolerances};
use crate::model::{evaluate, Modes};
use crate::scenario::Scenario;
use crate::state::{FlightState, STATE_LEN};
use crate::strategy::Strategy;
use serde::{Deserialize, Serialize};

/// How a flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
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
}

impl FlightOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            FlightOutcome::Landed => "landed",
            FlightOutcome::TimeLimit => "time_limit",
            FlightOutcome::GasExhausted => "gas_exhausted",
            FlightOutcome::Ceiling => "ceiling",
            FlightOutcome::NoLift => "no_lift",
        }
    }
}

/// Helium below this fraction of the initial mass ends the flight as `gas_exhausted`.
pub const GAS_EXHAUSTED_FRACTION: f64 = 1e-3;

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord {
    pub t_s: f64,
    pub kind: EventKind,
    pub state: FlightState,
}

/// One trajectory sample with the discrete modes in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    pub state: FlightState,
    pub modes: Modes,
}

/// Numerical settings of a flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    pub tolerances: Tolerances<STATE_LEN>,
    pub limits: StepLimits,
    /// Spacing of the recorded trajectory samples, s.
    pub sample_interval_s: f64,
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
        }
    }
}

/// A simulated flight.
#[derive(Debug, Clone, PartialEq)]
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
}

#[derive(Clone, Copy)]
enum Watch {
    Touchdown,
    Float,
    Full,
    Slack,
    Ceiling,
    Gas,
    BallastEmpty,
    Rule(usize),
}

/// Flies `scenario` under `strategy`.
pub fn simulate(scenario: &Scenario, strategy: &Strategy, opts: &SimOptions) -> Result<Flight, ZpbError> {
    let sys = &scenario.system;
    let env = &scenario.environment;
    let ground_m = env.ground.elevation_m;
    let mut state = scenario.initial;
    let mut t = 0.0;
    let mut modes = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let first = evaluate(sys, env, t, &state, &modes);
    modes.full = first.diagnostics.gas.free_volume_m3 >= sys.design_volume_m3;
    let launch_free_lift_kg = first.diagnostics.free_lift_n / first.diagnostics.ambient.gravity_m_s2;
    let mut flight = Flight {
        outcome: FlightOutcome::NoLift,
        message: String::new(),
        launch_free_lift_kg,
        initial: state,
        final_state: state,
        final_time_s: 0.0,
        float_reached_s: None,
        samples: vec![Sample { t_s: 0.0, state, modes }],
        events: Vec::new(),
        accepted_steps: 0,
        rejected_steps: 0,
        rhs_evaluations: 1,
    };
    if first.rates.vertical_speed_m_s <= 0.0 {
        flight.message = format!(
            "no lift: free lift at launch is {launch_free_lift_kg:.1} kg (buoyancy minus weight); add helium or lighten the load"
        );
        return Ok(flight);
    }
    let gas_floor_kg = GAS_EXHAUSTED_FRACTION * state.helium_mass_kg;
    let mut controller = Controller::new(strategy);
    let mut ballast_empty = state.ballast_mass_kg <= 0.0;
    let mut h = opts.limits.initial_s;
    let mut next_sample = opts.sample_interval_s;
    let outcome = loop {
        for a in controller.fire_due(t, flight.float_reached_s) {
            flight.events.push(EventRecord { t_s: t, kind: EventKind::Control(a), state });
        }
        modes.valve_open = controller.valve_open();
        modes.ballast_rate_kg_s = controller.ballast_rate_kg_s();
        modes.ballast_gate_open = modes.ballast_rate_kg_s > 0.0 && !ballast_empty;
        let t_end = controller
            .next_time_s(flight.float_reached_s)
            .map_or(scenario.time_limit_s, |n| n.min(scenario.time_limit_s));

        let m = modes;
        let rhs =
            |t: f64, y: &[f64; STATE_LEN]| evaluate(sys, env, t, &FlightState::from_vector(y), &m).rates.to_vector();
        let mut watches: Vec<Watch> = vec![Watch::Touchdown, Watch::Ceiling, Watch::Gas];
        let mut events: Vec<Event<'_, STATE_LEN>> = vec![
            Event {
                g: Box::new(move |_, y| FlightState::from_vector(y).altitude_m - ground_m),
                direction: Direction::Falling,
            },
            Event {
                g: Box::new(|_, y| FlightState::from_vector(y).altitude_m - CEILING_M),
                direction: Direction::Rising,
            },
            Event {
                g: Box::new(move |_, y| FlightState::from_vector(y).helium_mass_kg - gas_floor_kg),
                direction: Direction::Falling,
            },
        ];
        if flight.float_reached_s.is_none() {
            watches.push(Watch::Float);
            events.push(Event {
                g: Box::new(|_, y| FlightState::from_vector(y).vertical_speed_m_s),
                direction: Direction::Falling,
            });
        }
        if modes.full {
            // Full → slack when the ducts would have to pass gas inward.
            watches.push(Watch::Slack);
            events.push(Event {
                g: Box::new(move |t, y| {
                    evaluate(sys, env, t, &FlightState::from_vector(y), &m).diagnostics.duct_demand_kg_s
                }),
                direction: Direction::Rising,
            });
        } else {
            // Slack → full when the free gas volume reaches the design volume.
            watches.push(Watch::Full);
            events.push(Event {
                g: Box::new(move |t, y| {
                    let s = FlightState::from_vector(y);
                    let air = env.air(t, s.latitude_rad, s.longitude_rad, s.altitude_m);
                    let g = earth::gravity_m_s2(s.latitude_rad, s.altitude_m);
                    GasBubble::solve(
                        s.helium_mass_kg,
                        s.gas_temperature_k,
                        air.pressure_pa,
                        air.density_kg_m3,
                        g,
                        sys.design_volume_m3,
                    )
                    .free_volume_m3
                        / sys.design_volume_m3
                        - 1.0
                }),
                direction: Direction::Rising,
            });
        }
        if modes.ballast_gate_open {
            watches.push(Watch::BallastEmpty);
            events.push(Event {
                g: Box::new(|_, y| FlightState::from_vector(y).ballast_mass_kg),
                direction: Direction::Falling,
            });
        }
        for (i, z) in controller.altitude_triggers() {
            watches.push(Watch::Rule(i));
            events.push(Event {
                g: Box::new(move |_, y| FlightState::from_vector(y).altitude_m - z),
                direction: Direction::Falling,
            });
        }

        let limits = StepLimits { initial_s: h, ..opts.limits };
        let interval = opts.sample_interval_s;
        let samples = &mut flight.samples;
        let out = integrate(rhs, t, state.to_vector(), t_end, &events, &opts.tolerances, &limits, |step, t_stop| {
            while next_sample <= t_stop {
                samples.push(Sample {
                    t_s: next_sample,
                    state: FlightState::from_vector(&step.eval(next_sample)),
                    modes: m,
                });
                next_sample += interval;
            }
        })?;
        drop(events);
        flight.accepted_steps += out.accepted_steps;
        flight.rejected_steps += out.rejected_steps;
        flight.rhs_evaluations += out.rhs_evaluations;
        t = out.t;
        state = FlightState::from_vector(&out.y);
        h = out.next_step_s;
        let j = match out.stop {
            Stop::EndTime if t >= scenario.time_limit_s => {
                flight.events.push(EventRecord { t_s: t, kind: EventKind::TimeLimit, state });
                break FlightOutcome::TimeLimit;
            }
            Stop::EndTime => continue,
            Stop::Event(j) => j,
        };
        let mut record = |kind| flight.events.push(EventRecord { t_s: t, kind, state });
        match watches[j] {
            Watch::Touchdown => {
                record(EventKind::Touchdown);
                break FlightOutcome::Landed;
            }
            Watch::Ceiling => {
                record(EventKind::Ceiling);
                break FlightOutcome::Ceiling;
            }
            Watch::Gas => {
                record(EventKind::GasExhausted);
                break FlightOutcome::GasExhausted;
            }
            Watch::Float => {
                record(EventKind::FloatReached);
                flight.float_reached_s = Some(t);
            }
            Watch::Full => {
                record(EventKind::BecameFull);
                modes.full = true;
            }
            Watch::Slack => {
                record(EventKind::BecameSlack);
                modes.full = false;
            }
            Watch::BallastEmpty => {
                state.ballast_mass_kg = 0.0;
                ballast_empty = true;
                flight.events.push(EventRecord { t_s: t, kind: EventKind::BallastEmpty, state });
            }
            Watch::Rule(i) => {
                for a in controller.fire_altitude(i, t) {
                    flight.events.push(EventRecord { t_s: t, kind: EventKind::Control(a), state });
                }
            }
        }
    };
    flight.outcome = outcome;
    flight.final_state = state;
    flight.final_time_s = t;
    flight.message = match outcome {
        FlightOutcome::Landed => format!("landed after {:.2} h", t / 3600.0),
        FlightOutcome::TimeLimit => format!(
            "still aloft at {:.0} m when the time limit of {:.0} s was reached",
            state.altitude_m, scenario.time_limit_s
        ),
        FlightOutcome::GasExhausted => format!("helium fell below {:.1} kg at {:.0} m", gas_floor_kg, state.altitude_m),
        FlightOutcome::Ceiling => format!("crossed the {CEILING_M:.0} m top of the atmosphere model"),
        FlightOutcome::NoLift => unreachable!(),
    };
    Ok(flight)
}
