//! The flight computer's model (`control::predictor::Predictor`): zpb's own model of the nominal
//! balloon in the nominal forecast (`FlightSetup::onboard_model`, never the run's perturbations),
//! flown under the commands the flight computer sent. It is kept on the estimate: at each call the
//! model is brought to the estimate's time under the commands that took effect, and its altitude,
//! vertical speed and position are set to the estimate's, while its temperatures, helium and ballast
//! stay its own (they are not measured). Its predictions are full flights of the simulator
//! ([`simulate_from`]) from that point.

use crate::control::closed_loop::Command;
use crate::control::estimation::Estimate;
use crate::control::predictor::{Predicted, Predictor, Tracked};
use crate::control::strategy::{BallastAction, ClosedLoop, Strategy, Trigger, ValveAction};
use crate::sim::flight::{simulate_from, Flight, FlightOutcome, SimOptions, Start};
use crate::sim::setup::FlightSetup;
use crate::sim::state::FlightState;

/// The lift-bias step of the sensitivity difference, kg.
const SENSITIVITY_STEP_KG: f64 = 1.0;

/// The flight computer's model of one flight.
#[derive(Debug, Clone)]
pub struct OnboardModel<'a> {
    setup: &'a FlightSetup,
    opts: SimOptions,
    t_s: f64,
    state: FlightState,
    float_reached_s: Option<f64>,
    valve_open: bool,
    ballast_rate_kg_s: f64,
    /// The model has been set to an estimate at least once.
    on_estimate: bool,
}

impl<'a> OnboardModel<'a> {
    /// The model at launch (the nominal initial state, valve closed, no ballast flow).
    pub fn new(setup: &'a FlightSetup) -> Self {
        // No trajectory samples: only the end points are read.
        let opts = SimOptions { sample_interval_s: f64::INFINITY, ..SimOptions::default() };
        Self {
            setup,
            opts,
            t_s: 0.0,
            state: setup.initial,
            float_reached_s: None,
            valve_open: false,
            ballast_rate_kg_s: 0.0,
            on_estimate: false,
        }
    }

    /// The model's state and time (for tests).
    #[cfg(test)]
    pub fn point(&self) -> (f64, FlightState) {
        (self.t_s, self.state)
    }

    /// The commands from now on as a timed strategy: the valve and the ballast flow as they are now,
    /// then each command at its time.
    fn schedule(&self, commands: &[(f64, Command)]) -> Strategy {
        let t0 = self.t_s;
        let mut valve = Vec::new();
        let mut open_since = self.valve_open.then_some(t0);
        let mut ballast = Vec::new();
        if self.ballast_rate_kg_s > 0.0 {
            ballast.push(BallastAction {
                start: Trigger::Time(t0),
                rate_kg_s: self.ballast_rate_kg_s,
                duration_s: None,
            });
        }
        for &(t, c) in commands {
            let t = t.max(t0);
            match c {
                Command::OpenValve => {
                    open_since.get_or_insert(t);
                }
                Command::CloseValve => {
                    if let Some(o) = open_since.take() {
                        valve.push(ValveAction {
                            open: Trigger::Time(o),
                            close: Some(Trigger::Time(t)),
                            duration_s: None,
                        });
                    }
                }
                Command::SetBallastRate(k) => {
                    ballast.push(BallastAction { start: Trigger::Time(t), rate_kg_s: k, duration_s: None })
                }
                Command::Terminate => {}
            }
        }
        if let Some(o) = open_since {
            valve.push(ValveAction { open: Trigger::Time(o), close: None, duration_s: None });
        }
        Strategy::Timed { valve, ballast }
    }

    /// The model's state with `bias_kg` of extra weight (carried as ballast that is never dropped).
    fn biased(&self, bias_kg: f64) -> FlightState {
        FlightState { ballast_mass_kg: (self.state.ballast_mass_kg + bias_kg).max(0.0), ..self.state }
    }

    fn fly(&self, state: FlightState, strategy: &Strategy, until_s: f64) -> Option<Flight> {
        let start = Start { t_s: self.t_s, state, float_reached_s: self.float_reached_s };
        simulate_from(self.setup, &start, strategy, &self.opts, until_s.min(self.setup.time_limit_s)).ok()
    }

    fn predicted(f: &Flight) -> Predicted {
        let s = f.final_state;
        Predicted {
            t_s: f.final_time_s,
            altitude_m: s.altitude_m,
            vertical_speed_m_s: s.vertical_speed_m_s,
            latitude_deg: s.latitude_deg(),
            longitude_deg: s.longitude_deg(),
            landed: f.outcome == FlightOutcome::Landed,
        }
    }
}

impl Predictor for OnboardModel<'_> {
    fn track(&mut self, estimate: &Estimate, applied: &[(f64, Command)], lift_bias_kg: f64) -> Option<Tracked> {
        let mut tracked = None;
        if estimate.t_s > self.t_s {
            let schedule = self.schedule(applied);
            let f = self.fly(self.biased(lift_bias_kg), &schedule, estimate.t_s)?;
            if self.on_estimate {
                let g = self.fly(self.biased(lift_bias_kg + SENSITIVITY_STEP_KG), &schedule, estimate.t_s)?;
                tracked = Some(Tracked {
                    vertical_speed_m_s: f.final_state.vertical_speed_m_s,
                    sensitivity_m_s_per_kg: (g.final_state.vertical_speed_m_s - f.final_state.vertical_speed_m_s)
                        / SENSITIVITY_STEP_KG,
                });
            }
            let dropped = self.biased(lift_bias_kg).ballast_mass_kg - f.final_state.ballast_mass_kg;
            self.state =
                FlightState { ballast_mass_kg: (self.state.ballast_mass_kg - dropped).max(0.0), ..f.final_state };
            self.float_reached_s = f.float_reached_s;
        }
        for &(_, c) in applied {
            match c {
                Command::OpenValve => self.valve_open = true,
                Command::CloseValve => self.valve_open = false,
                Command::SetBallastRate(k) => self.ballast_rate_kg_s = k,
                Command::Terminate => {}
            }
        }
        self.t_s = self.t_s.max(estimate.t_s);
        self.state.altitude_m = estimate.altitude_m;
        self.state.vertical_speed_m_s = estimate.vertical_speed_m_s;
        if let Some((lat, lon)) = estimate.position_deg {
            self.state.latitude_rad = lat.to_radians();
            self.state.longitude_rad = lon.to_radians();
        }
        self.on_estimate = true;
        tracked
    }

    fn predict(&mut self, lift_bias_kg: f64, queued: &[(f64, Command)], until_s: f64) -> Option<Predicted> {
        let f = self.fly(self.biased(lift_bias_kg), &self.schedule(queued), until_s)?;
        Some(Self::predicted(&f))
    }

    fn landing(&mut self, lift_bias_kg: f64, descent: &ClosedLoop) -> Option<Predicted> {
        let f = self.fly(self.biased(lift_bias_kg), &Strategy::ClosedLoop(descent.clone()), self.setup.time_limit_s)?;
        Some(Self::predicted(&f))
    }
}
