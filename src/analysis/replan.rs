//! `zpb track --mission`: the mission's remaining decisions re-planned from the current state of a
//! flight under way, on the fitted model, with the recovery planner (`planner::optimize`).
//!
//! - **What has passed** is read from the fitted flight to the last telemetry point under the
//!   strategy as flown (the control state the prediction continues with): the valve opened, the valve
//!   closed, each ballast band started. A decision that has passed stays as flown (its value is the
//!   event's: the opening time after float, the altitude or duration of the closing, the drop's
//!   altitude, the band's rate) and is reported `passed`.
//! - **What is still open** keeps the mission's bounds, cut to what can still happen: a valve opening
//!   not before now, a closing or drop altitude below the current one (an altitude the balloon has
//!   descended through can no longer trigger), a duration not shorter than the valve has been open.
//!   An open decision whose whole range lies in the past is due now (its value is now) and says so.
//! - **The plan** is the mission's, with those decisions, on the fitted scenario: every candidate is
//!   flown from the last telemetry point (observed altitude, position and vertical speed) and judged
//!   as the whole flight (the fitted part so far joined to it), so that the float time, the ballast
//!   used and the airspace count from launch.
//!
//! Closed-loop strategies (their law's gains: the robust planner's problem) are not re-planned here.

use crate::config::mission::{BallastRate, Decision, Mission, ValveClose};
use crate::config::scenario::Scenario;
use crate::control::controller::Action;
use crate::control::strategy::Strategy;
use crate::error::{PlanError, ZpbError};
use crate::planner::assess::Requirement;
use crate::planner::optimize::{plan_from, timing_decisions, Resume, Termination};
use crate::progress::Quiet;
use crate::sim::flight::{EventKind, Flight, FlightOutcome, Start};
use crate::sim::setup::FlightSetup;
use serde::Serialize;

/// An altitude decision still open must lie at least this far below the current altitude, m (so that
/// its trigger is crossed after now, not at the start of the continued flight).
const BELOW_NOW_M: f64 = 10.0;

/// A time decision still open acts at least this long after now, s.
const AFTER_NOW_S: f64 = 1.0;

/// What became of the re-planning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PlanStatus {
    /// No mission was given.
    NotRequested,
    /// The open decisions were re-planned and the plan meets every requirement on the fitted model.
    Replanned,
    /// Every decision the mission leaves free has passed: the flight goes on as flown.
    NothingLeft,
    /// The best plan found misses a requirement (`message` and `binding` say which).
    Infeasible,
    /// The strategy flown is closed-loop (its gains are the robust planner's problem, not re-planned).
    Unsupported,
}

impl PlanStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            PlanStatus::NotRequested => "not_requested",
            PlanStatus::Replanned => "replanned",
            PlanStatus::NothingLeft => "nothing_left",
            PlanStatus::Infeasible => "infeasible",
            PlanStatus::Unsupported => "unsupported",
        }
    }
}

/// Where a decision stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DecisionState {
    /// Its moment has passed: as flown.
    Passed,
    /// Still to come, fixed by the mission.
    FixedByMission,
    /// Still to come and free: re-planned within `bounds`.
    Replanned,
    /// Still to come, but the mission's whole range lies in the past: it acts now.
    DueNow,
}

impl DecisionState {
    pub fn as_str(self) -> &'static str {
        match self {
            DecisionState::Passed => "passed",
            DecisionState::FixedByMission => "fixed_by_mission",
            DecisionState::Replanned => "replanned",
            DecisionState::DueNow => "due_now",
        }
    }
}

/// One decision, before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedDecision {
    /// `valve_open_after_float_s`, `valve_close_altitude_m` or `valve_close_duration_s`,
    /// `ballast_drop_altitude_m`, `ballast_rate_kg_s[k]` (band k from the drop down).
    pub name: String,
    pub state: DecisionState,
    /// Its value in the strategy as given (`None`: the strategy has no such decision).
    pub old: Option<f64>,
    /// Its value in the re-planned strategy (as flown when it has passed).
    pub new: f64,
    /// The range it was re-planned in (from now on), for a re-planned one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bounds: Option<[f64; 2]>,
}

/// The landing under the re-planned strategy on the fitted model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedLanding {
    pub outcome: FlightOutcome,
    pub landing_utc: Option<String>,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    pub landing_speed_m_s: Option<f64>,
    pub flight_time_s: f64,
    pub ballast_final_kg: f64,
}

/// Re-planning of the remaining decisions (`plan` of `zpb track --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackPlan {
    pub status: PlanStatus,
    pub message: String,
    /// The mission's name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mission: Option<String>,
    /// What `prediction` and `footprint` fly: always the strategy as given (the re-planned one is
    /// a proposal until the crew commands it).
    pub prediction_flies: &'static str,
    pub decisions: Vec<PlannedDecision>,
    /// The re-planned strategy (a strategy file; `--out` writes it as `replanned-strategy.json`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strategy: Option<Strategy>,
    /// The predicted landing under it (the fitted model from the last telemetry point).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub landing: Option<PlannedLanding>,
    /// The mission's requirements judged on the whole flight (so far as fitted, then as planned).
    pub requirements: Vec<Requirement>,
    /// Missed requirements, worst first.
    pub binding: Vec<String>,
    pub evaluations: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub termination: Option<Termination>,
}

impl TrackPlan {
    fn bare(status: PlanStatus, mission: Option<&Mission>, message: String) -> Self {
        Self {
            status,
            message,
            mission: mission.map(|m| m.name().to_string()),
            prediction_flies: "given_strategy",
            decisions: Vec::new(),
            strategy: None,
            landing: None,
            requirements: Vec::new(),
            binding: Vec::new(),
            evaluations: 0,
            termination: None,
        }
    }

    /// No mission given.
    pub(crate) fn not_requested() -> Self {
        Self::bare(PlanStatus::NotRequested, None, "no mission given".into())
    }
}

/// The mission must be for the tracked flight: the same launch (time and site), balloon and ballast.
/// Otherwise a named error ([`PlanError::OtherFlight`]).
pub(crate) fn check_mission_for(mission: &Mission, scenario: &Scenario) -> Result<(), ZpbError> {
    let (m, s) = (&mission.scenario, scenario);
    let (ml, sl) = (m.launch_deg(), s.launch_deg());
    let checks: [(&'static str, String, String, bool); 4] = [
        (
            "launch time",
            m.launch_time().format(0),
            s.launch_time().format(0),
            (m.launch_time().unix_seconds() - s.launch_time().unix_seconds()).abs() < 1.0,
        ),
        (
            "launch site (lat, lon)",
            format!("{:.6}, {:.6}", ml.0, ml.1),
            format!("{:.6}, {:.6}", sl.0, sl.1),
            (ml.0 - sl.0).abs() < 1e-6 && crate::environment::earth::lon_difference_deg(ml.1, sl.1).abs() < 1e-6,
        ),
        (
            "balloon design volume (m3)",
            format!("{}", m.setup.system.design_volume_m3),
            format!("{}", s.setup.system.design_volume_m3),
            (m.setup.system.design_volume_m3 - s.setup.system.design_volume_m3).abs() < 1e-6,
        ),
        (
            "ballast carried (kg; the mission's requirements.ballast_kg)",
            format!("{}", m.ballast_kg()),
            format!("{}", s.ballast_kg()),
            (m.ballast_kg() - s.ballast_kg()).abs() < 1e-6,
        ),
    ];
    match checks.into_iter().find(|c| !c.3) {
        None => Ok(()),
        Some((field, mission_value, scenario_value, _)) => Err(ZpbError::Plan {
            mission: mission.path.clone(),
            source: PlanError::OtherFlight { field, mission_value, scenario_value },
        }),
    }
}

/// What the flight so far did: the first valve opening and closing, the ballast starts (time,
/// altitude, rate), up to `now_s`.
struct Flown {
    open: Option<(f64, f64)>,
    close: Option<(f64, f64)>,
    ballast: Vec<(f64, f64, f64)>,
}

fn flown(flight: &Flight, now_s: f64) -> Flown {
    let ev = flight.events.iter().filter(|e| e.t_s <= now_s);
    let mut f = Flown { open: None, close: None, ballast: Vec::new() };
    for e in ev {
        match e.kind {
            EventKind::Control(Action::OpenValve) if f.open.is_none() => f.open = Some((e.t_s, e.state.altitude_m)),
            EventKind::Control(Action::CloseValve) if f.open.is_some() && f.close.is_none() => {
                f.close = Some((e.t_s, e.state.altitude_m));
            }
            EventKind::Control(Action::SetBallastRate(k)) if k > 0.0 => f.ballast.push((e.t_s, e.state.altitude_m, k)),
            _ => {}
        }
    }
    f
}

/// The given strategy's values of the mission's decisions (in the planner's order: valve opening,
/// valve close, drop altitude, then the rates), where it has them.
fn old_values(
    strategy: &Strategy,
    close_by_altitude: bool,
    bands: usize,
) -> (Option<f64>, Option<f64>, Option<f64>, Vec<Option<f64>>) {
    use crate::control::strategy::Trigger;
    match strategy {
        Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => {
            let mut rates = vec![None; bands];
            rates[0] = Some(*ballast_rate_kg_s);
            (
                Some(*float_duration_s),
                close_by_altitude.then_some(*ballast_drop_altitude_m),
                Some(*ballast_drop_altitude_m),
                rates,
            )
        }
        Strategy::Timed { valve, ballast } => {
            let v = valve.first();
            let open = v.and_then(|a| match a.open {
                Trigger::AfterFloat(s) => Some(s),
                _ => None,
            });
            let close = v.and_then(|a| match (close_by_altitude, a.close, a.duration_s) {
                (true, Some(Trigger::DescendingThrough(z)), _) => Some(z),
                (false, None, Some(d)) => Some(d),
                _ => None,
            });
            let drop = ballast.first().and_then(|b| match b.start {
                Trigger::DescendingThrough(z) => Some(z),
                _ => None,
            });
            let rates = (0..bands).map(|k| ballast.get(k).map(|b| b.rate_kg_s)).collect();
            (open, close, drop, rates)
        }
        _ => (None, None, None, vec![None; bands]),
    }
}

/// An open decision cut to `[lo, hi]` (what can still happen): fixed values outside it and ranges
/// wholly outside it become due now at the nearest end.
fn cut(d: Decision, lo: f64, hi: f64) -> (Decision, DecisionState) {
    match d {
        Decision::Fixed(v) if v >= lo && v <= hi => (d, DecisionState::FixedByMission),
        Decision::Fixed(v) => (Decision::Fixed(v.clamp(lo, hi)), DecisionState::DueNow),
        Decision::Free([a, b]) => {
            let (a2, b2) = (a.max(lo), b.min(hi));
            if a2 <= b2 {
                (Decision::Free([a2, b2]), DecisionState::Replanned)
            } else {
                (Decision::Fixed(if b < lo { lo } else { hi }), DecisionState::DueNow)
            }
        }
    }
}

/// The inputs of [`replan`]: the fitted model and the flight so far.
pub(crate) struct FlightSoFar<'a> {
    /// The fitted model (scenario time limit).
    pub fitted: &'a FlightSetup,
    /// The fitted flight to the last telemetry point under the strategy as given.
    pub flight: &'a Flight,
    /// The state the prediction starts from.
    pub start: Start,
    /// The observed altitude now, m.
    pub altitude_m: f64,
}

/// Re-plans `mission`'s open decisions from the current state (see the module's notes).
pub(crate) fn replan(mission: &Mission, given: &Strategy, so_far: &FlightSoFar<'_>) -> Result<TrackPlan, ZpbError> {
    if matches!(given, Strategy::ClosedLoop(_)) {
        return Ok(TrackPlan::bare(
            PlanStatus::Unsupported,
            Some(mission),
            "the strategy flown is closed-loop: re-planning its law's gains from a state aloft (the robust planner's problem) is not done; the prediction flies it as given".into(),
        ));
    }
    let now = so_far.start.t_s;
    let f = flown(so_far.flight, now);
    let float_s = so_far.start.float_reached_s;
    // Altitude triggers still to come must lie below the balloon now (by the observation and the model).
    let below = so_far.altitude_m.min(so_far.start.state.altitude_m) - BELOW_NOW_M;
    let descending = f.open.is_some();
    let dec = &mission.decisions;
    let bands = dec.ballast_rate.rates().len();
    let close_by_altitude = matches!(dec.valve_close, ValveClose::AltitudeM(_));
    let (old_open, old_close, old_drop, old_rates) = old_values(given, close_by_altitude, bands);
    let mut states = Vec::new();

    // Valve opening, s after float.
    let open = match (f.open, float_s) {
        (Some((t, _)), Some(tf)) => (Decision::Fixed(t - tf), DecisionState::Passed),
        (Some(_), None) => {
            return Ok(TrackPlan::bare(
                PlanStatus::Unsupported,
                Some(mission),
                "the valve opened before float was reached: the mission's `valve_open_after_float_s` cannot describe the flight so far".into(),
            ))
        }
        (None, Some(tf)) => cut(dec.valve_open_after_float_s, now - tf + AFTER_NOW_S, f64::INFINITY),
        (None, None) => state_of(dec.valve_open_after_float_s),
    };
    states.push(("valve_open_after_float_s".to_string(), open, old_open));
    // Valve closing.
    let (close_name, close_decision) = match dec.valve_close {
        ValveClose::AltitudeM(d) => ("valve_close_altitude_m", d),
        ValveClose::DurationS(d) => ("valve_close_duration_s", d),
    };
    let close = match (f.close, f.open) {
        (Some((t, z)), Some((t_open, _))) => {
            (Decision::Fixed(if close_by_altitude { z } else { t - t_open }), DecisionState::Passed)
        }
        (None, Some(_)) if close_by_altitude => cut(close_decision, f64::NEG_INFINITY, below),
        (None, Some((t_open, _))) => cut(close_decision, now - t_open + AFTER_NOW_S, f64::INFINITY),
        _ => state_of(close_decision),
    };
    states.push((close_name.to_string(), close, old_close));
    // Drop altitude.
    let drop = match f.ballast.first() {
        Some(&(_, z, _)) => (Decision::Fixed(z), DecisionState::Passed),
        None if descending => cut(dec.ballast_drop_altitude_m, f64::NEG_INFINITY, below),
        None => state_of(dec.ballast_drop_altitude_m),
    };
    states.push(("ballast_drop_altitude_m".to_string(), drop, old_drop));
    // Rates: band k has passed once its start fired (the k-th ballast start).
    let rates: Vec<(Decision, DecisionState)> = dec
        .ballast_rate
        .rates()
        .into_iter()
        .enumerate()
        .map(|(k, d)| match f.ballast.get(k) {
            Some(&(_, _, rate)) => (Decision::Fixed(rate), DecisionState::Passed),
            None => state_of(d),
        })
        .collect();
    for (k, r) in rates.iter().enumerate() {
        states.push((format!("ballast_rate_kg_s[{k}]"), *r, old_rates[k]));
    }

    let mut planned = mission.clone();
    let d = &mut planned.decisions;
    d.valve_open_after_float_s = open.0;
    d.valve_close = match d.valve_close {
        ValveClose::AltitudeM(_) => ValveClose::AltitudeM(close.0),
        ValveClose::DurationS(_) => ValveClose::DurationS(close.0),
    };
    d.ballast_drop_altitude_m = drop.0;
    let new_rates: Vec<Decision> = rates.iter().map(|r| r.0).collect();
    d.ballast_rate = match &d.ballast_rate {
        BallastRate::Constant(_) => BallastRate::Constant(new_rates[0]),
        BallastRate::Bands { lower_edges_m, .. } => {
            BallastRate::Bands { lower_edges_m: lower_edges_m.clone(), rates_kg_s: new_rates }
        }
    };
    let mut scenario = mission.scenario.clone();
    let time_limit_s = scenario.setup.time_limit_s;
    scenario.setup = so_far.fitted.clone();
    scenario.setup.time_limit_s = time_limit_s;
    planned.scenario = scenario;
    let mut to_now = so_far.fitted.clone();
    to_now.time_limit_s = now;
    let resume = Resume { to_now, start: so_far.start };
    let open_free = states.iter().any(|(_, (_, st), _)| *st == DecisionState::Replanned);
    let result = plan_from(&planned, &resume, &Quiet)?;
    let decisions = states
        .iter()
        .enumerate()
        .map(|(i, (name, (d, st), old))| PlannedDecision {
            name: name.clone(),
            state: *st,
            old: *old,
            new: planned_value(&result.strategy, i, close_by_altitude).unwrap_or(d.bounds()[0]),
            bounds: (*st == DecisionState::Replanned).then(|| d.bounds()),
        })
        .collect();
    let s = &result.summary;
    let landing = PlannedLanding {
        outcome: s.outcome,
        landing_utc: s.landing_utc.clone(),
        landing_lat_deg: s.landing_lat_deg,
        landing_lon_deg: s.landing_lon_deg,
        landing_speed_m_s: s.landing_speed_m_s,
        flight_time_s: s.flight_time_s,
        ballast_final_kg: s.ballast_final_kg,
    };
    let (status, message) = if !open_free && timing_or_rates_free(mission) {
        (
            PlanStatus::NothingLeft,
            "every decision the mission leaves free has passed (or is due now): the flight goes on as flown"
                .to_string(),
        )
    } else if !open_free {
        (PlanStatus::NothingLeft, "the mission leaves no decision free: nothing to re-plan".to_string())
    } else if result.feasible {
        (
            PlanStatus::Replanned,
            format!(
                "the open decisions re-planned from {now:.0} s after launch on the fitted model: every requirement met"
            ),
        )
    } else {
        (
            PlanStatus::Infeasible,
            format!(
                "no plan from {now:.0} s after launch meets every requirement on the fitted model; the best misses: {}",
                result.binding.join("; ")
            ),
        )
    };
    Ok(TrackPlan {
        status,
        message,
        mission: Some(mission.name().to_string()),
        prediction_flies: "given_strategy",
        decisions,
        strategy: Some(result.strategy),
        landing: Some(landing),
        requirements: result.requirements,
        binding: result.binding,
        evaluations: result.evaluations,
        termination: Some(result.termination),
    })
}

fn state_of(d: Decision) -> (Decision, DecisionState) {
    (d, if d.is_free() { DecisionState::Replanned } else { DecisionState::FixedByMission })
}

fn timing_or_rates_free(m: &Mission) -> bool {
    timing_decisions(m).iter().any(Decision::is_free) || m.decisions.ballast_rate.rates().iter().any(Decision::is_free)
}

/// Decision `i` (in the order of [`replan`]'s table) in a planned (timed) strategy.
fn planned_value(s: &Strategy, i: usize, close_by_altitude: bool) -> Option<f64> {
    let Strategy::Timed { ballast, .. } = s else { return None };
    let (old_open, old_close, old_drop, rates) = old_values(s, close_by_altitude, ballast.len());
    match i {
        0 => old_open,
        1 => old_close,
        2 => old_drop,
        k => rates.get(k - 3).copied().flatten(),
    }
}
