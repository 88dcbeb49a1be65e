//! "Which ballast flow rate do we need if we start dropping at M metres?" — the paper's strategy
//! (float, open the valve, close it and drop ballast at the drop altitude) searched over the rate.
//!
//! Landing speed falls as the rate grows, down to near zero at the threshold above which the balloon
//! stops before the ground and climbs back up (a little too much ballast). The search brackets that
//! threshold by doubling, bisects it, then scans the rates below it in parallel, because a rate that
//! empties the ballast before touchdown can land harder than a slightly smaller one.

use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::error::ZpbError;
use crate::planner::assess::climbs_back;
use crate::sim::flight::{simulate, EventKind, FlightOutcome, SimOptions};
use crate::sim::summary::Summary;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Resolution of the threshold bisection, kg/s.
pub const RATE_RESOLUTION_KG_S: f64 = 1e-4;
/// Highest rate tried, kg/s.
pub const MAX_RATE_KG_S: f64 = 50.0;

/// The answer to a ballast-rate question.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct BallastRateAnswer {
    pub drop_altitude_m: f64,
    pub float_min: f64,
    /// The rate with the softest landing, kg/s.
    pub rate_kg_s: f64,
    pub landing_speed_m_s: Option<f64>,
    pub ballast_used_kg: f64,
    pub range_km: f64,
    pub flight_time_s: f64,
    pub outcome: FlightOutcome,
    /// Smallest rate found to make the balloon climb back after the drop starts, kg/s (null if none up
    /// to the largest rate tried).
    pub reascent_rate_kg_s: Option<f64>,
    /// Whether the ballast ran out before touchdown at the chosen rate.
    pub ballast_ran_out: bool,
    /// Simulations run.
    pub evaluations: usize,
    /// The strategy that realises the answer (a `paper` strategy file).
    pub strategy: Strategy,
}

/// One trial of the paper strategy at a rate.
struct Trial {
    rate_kg_s: f64,
    summary: Summary,
    /// Climbed after the ballast started (or never landed).
    reascends: bool,
    /// When the strategy's valve opened (None: it never did).
    valve_opened_s: Option<f64>,
    ballast_started: bool,
    ballast_ran_out: bool,
}

fn strategy(drop_altitude_m: f64, float_duration_s: f64, rate_kg_s: f64) -> Strategy {
    Strategy::Paper { float_duration_s, ballast_drop_altitude_m: drop_altitude_m, ballast_rate_kg_s: rate_kg_s }
}

fn trial(scenario: &Scenario, drop_altitude_m: f64, float_duration_s: f64, rate_kg_s: f64) -> Result<Trial, ZpbError> {
    let strategy = strategy(drop_altitude_m, float_duration_s, rate_kg_s);
    let flight = simulate(&scenario.setup, &strategy, &SimOptions::default())?;
    let summary = Summary::new(&scenario.setup, &flight)?;
    Ok(Trial {
        rate_kg_s,
        reascends: climbs_back(&flight),
        valve_opened_s: flight
            .events
            .iter()
            .find(|e| e.kind == EventKind::Control(crate::control::controller::Action::OpenValve))
            .map(|e| e.t_s),
        ballast_started: flight.ballast_start_s().is_some(),
        ballast_ran_out: flight.events.iter().any(|e| e.kind == EventKind::BallastEmpty),
        summary,
    })
}

/// Why no ballast rate can be given: the real cause of the drop never happening (no float, a valve
/// that never opens within the flight, a drop above the float altitude, or none of these).
fn no_drop(scenario: &Scenario, drop_altitude_m: f64, float_duration_s: f64, t: &Trial) -> ZpbError {
    let s = &t.summary;
    let ended = format!("the flight ended after {:.0} s with outcome {}", s.flight_time_s, s.outcome.as_str());
    let (field, value, rule) = match (s.float_reached_s, t.valve_opened_s) {
        (None, _) => (
            "drop_altitude_m",
            format!("{drop_altitude_m}"),
            format!("the balloon never reaches float, so the valve never opens ({ended})"),
        ),
        (Some(tf), None) => (
            "float_min",
            format!("{}", float_duration_s / 60.0),
            format!(
                "the valve never opens: it would open {float_duration_s} s after float (reached at {tf:.0} s), at {:.0} s, but {ended} (time_limit_s {} s); choose a shorter float time",
                tf + float_duration_s,
                scenario.setup.time_limit_s
            ),
        ),
        (Some(_), Some(_)) if s.max_altitude_m < drop_altitude_m => (
            "drop_altitude_m",
            format!("{drop_altitude_m}"),
            format!(
                "the balloon never descends through this altitude: it reached only {:.0} m; choose a drop altitude below the float altitude",
                s.max_altitude_m
            ),
        ),
        (Some(_), Some(to)) => (
            "drop_altitude_m",
            format!("{drop_altitude_m}"),
            format!(
                "the valve opened at {to:.0} s but the balloon never descended through this altitude before {ended} (it reached {:.0} m)",
                s.max_altitude_m
            ),
        ),
    };
    ZpbError::Invalid { path: "ballast-rate".into(), field: field.into(), value, rule }
}

/// The softest-landing ballast rate for a drop at `drop_altitude_m` after `float_duration_s` of float.
///
/// ```
/// // The paper's Mission A (10 km after 30 min): 1.023 kg/s in its Table 2. (The embedded scenario's
/// // valve was calibrated on this case, so this is the calibration, not a prediction.)
/// let a = zpb::ballast_rate(&zpb::Scenario::embedded_default(), 10_000.0, 1800.0)?;
/// assert!((a.rate_kg_s - 1.023).abs() < 5e-4, "{}", a.rate_kg_s);
/// assert!(a.reascent_rate_kg_s.unwrap() > a.rate_kg_s);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn softest_rate(
    scenario: &Scenario,
    drop_altitude_m: f64,
    float_duration_s: f64,
) -> Result<BallastRateAnswer, ZpbError> {
    if scenario.setup.initial.ballast_mass_kg <= 0.0 {
        return Err(ZpbError::Invalid {
            path: scenario.source().to_string(),
            field: "payload.ballast_kg".into(),
            value: format!("{}", scenario.setup.initial.ballast_mass_kg),
            rule: "there is no ballast to drop: give the droppable ballast carried (kg)".into(),
        });
    }
    let evaluations = std::cell::Cell::new(0usize);
    let run = |rate: f64| {
        evaluations.set(evaluations.get() + 1);
        trial(scenario, drop_altitude_m, float_duration_s, rate)
    };
    // The drop must happen at all.
    let probe = run(RATE_RESOLUTION_KG_S)?;
    if !probe.ballast_started {
        return Err(no_drop(scenario, drop_altitude_m, float_duration_s, &probe));
    }
    // Bracket the re-ascent threshold by doubling.
    let (mut lo, mut hi) = (RATE_RESOLUTION_KG_S, None);
    let mut r = 0.25;
    while r <= MAX_RATE_KG_S {
        if run(r)?.reascends {
            hi = Some(r);
            break;
        }
        lo = r;
        r *= 2.0;
    }
    // Bisect it.
    if let Some(mut h) = hi {
        while h - lo > RATE_RESOLUTION_KG_S {
            let mid = 0.5 * (lo + h);
            if run(mid)?.reascends {
                h = mid;
            } else {
                lo = mid;
            }
        }
        hi = Some(h);
    }
    // Scan the feasible range in parallel for the softest landing (ballast may run out first).
    let grid: Vec<f64> = (1..=16).map(|k| lo * k as f64 / 16.0).collect();
    let scanned: Vec<Trial> = grid
        .par_iter()
        .map(|&rate| trial(scenario, drop_altitude_m, float_duration_s, rate))
        .collect::<Result<_, _>>()?;
    evaluations.set(evaluations.get() + scanned.len());
    let speed = |t: &Trial| t.summary.landing_speed_m_s.unwrap_or(f64::INFINITY);
    let best = scanned
        .into_iter()
        .filter(|t| !t.reascends)
        .min_by(|a, b| speed(a).total_cmp(&speed(b)).then(b.rate_kg_s.total_cmp(&a.rate_kg_s)));
    let best = match best {
        Some(b) => b,
        None => run(lo)?,
    };
    let s = &best.summary;
    Ok(BallastRateAnswer {
        drop_altitude_m,
        float_min: float_duration_s / 60.0,
        rate_kg_s: best.rate_kg_s,
        landing_speed_m_s: s.landing_speed_m_s,
        ballast_used_kg: s.ballast_dropped_kg,
        range_km: s.range_km,
        flight_time_s: s.flight_time_s,
        outcome: s.outcome,
        reascent_rate_kg_s: hi,
        ballast_ran_out: best.ballast_ran_out,
        evaluations: evaluations.get(),
        strategy: strategy(drop_altitude_m, float_duration_s, best.rate_kg_s),
    })
}
