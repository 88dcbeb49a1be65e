//! `zpb track --mission` (issue 22 item 2): the mission's open decisions re-planned from the last
//! telemetry point on the fitted model. The truth is a flight with hidden parameters (the synthetic
//! truth of `src/tests/track.rs`: 4 kg less helium, drag × 1.06, a wind error) under Mission A's
//! nominal strategy (the paper's 1.023 kg/s); the answer is checked on the truth itself, which the
//! planner never sees: the re-planned strategy flown on the truth's model from launch must meet the
//! mission's requirements.

use crate::analysis::replan::{DecisionState, PlanStatus};
use crate::analysis::track::synthetic::{telemetry, truth};
use crate::analysis::track::{track, TrackOptions};
use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::error::{PlanError, ZpbError};
use crate::planner::assess::assess;
use crate::sim::flight::{simulate, SimOptions};
use crate::sim::summary::Summary;

fn mission_a() -> Mission {
    Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap()
}

#[test]
fn at_float_the_rate_is_replanned_on_the_fitted_model_and_meets_the_requirements_on_the_truth() {
    let t = truth().unwrap();
    let mission = mission_a();
    let float_s = t.flight.float_reached_s.expect("the truth floats");
    let tel = telemetry(&t, float_s + 600.0);
    let opts = TrackOptions { runs: 0, mission: Some(mission.clone()), ..TrackOptions::default() };
    let r = track(&t.scenario, &t.strategy, &tel, &opts).unwrap();
    let plan = &r.report.plan;
    assert_eq!(plan.status, PlanStatus::Replanned, "{}", plan.message);
    assert_eq!(plan.prediction_flies, "given_strategy");
    // Mission A leaves only the rate free; nothing has passed 10 minutes into the float.
    let states: Vec<DecisionState> = plan.decisions.iter().map(|d| d.state).collect();
    use DecisionState::*;
    assert_eq!(states, [FixedByMission, FixedByMission, FixedByMission, Replanned]);
    let rate = &plan.decisions[3];
    assert_eq!(rate.old, Some(1.023));
    // The truth flown from launch with each strategy, judged against the mission.
    let judge = |s: &crate::control::strategy::Strategy| {
        let f = simulate(&t.setup, s, &SimOptions::default()).unwrap();
        let summary = Summary::new(&t.setup, &f).unwrap();
        assess(&mission, &f, summary)
    };
    let new = judge(plan.strategy.as_ref().unwrap());
    let old = judge(&t.strategy);
    eprintln!(
        "rate {:.4} -> {:.4} kg/s; on the truth: landing {:.2} -> {:.2} m/s, feasible {} -> {}; predicted {:?}",
        rate.old.unwrap(),
        rate.new,
        old.landing_speed_m_s,
        new.landing_speed_m_s,
        old.feasible,
        new.feasible,
        plan.landing.as_ref().and_then(|l| l.landing_speed_m_s)
    );
    // The nominal rate misses on the truth (it lands at ~11 m/s: the lighter fill and higher drag
    // leave it too little lift), so it is the re-planning that makes the flight meet the mission.
    assert!(!old.feasible && old.landing_speed_m_s > 1.0);
    assert!(new.feasible, "{:?}", new.binding());
}

#[test]
fn after_the_drop_has_started_nothing_is_left_and_every_decision_is_as_flown() {
    let t = truth().unwrap();
    let drop_s = t.flight.ballast_start_s().expect("the truth drops ballast");
    let tel = telemetry(&t, drop_s + 120.0);
    let opts = TrackOptions { runs: 0, mission: Some(mission_a()), ..TrackOptions::default() };
    let plan = track(&t.scenario, &t.strategy, &tel, &opts).unwrap().report.plan;
    assert_eq!(plan.status, PlanStatus::NothingLeft, "{}", plan.message);
    assert!(plan.decisions.iter().all(|d| d.state == DecisionState::Passed), "{:?}", plan.decisions);
    // As flown: the strategy's own values (the events are located exactly: the drop at 10 000 m,
    // the opening 1800 s after float).
    let old_new: Vec<(f64, f64)> = plan.decisions.iter().map(|d| (d.old.unwrap(), d.new)).collect();
    for (old, new) in old_new {
        assert!((old - new).abs() <= 1e-6 * old.abs().max(1.0), "{:?}", plan.decisions);
    }
}

#[test]
fn a_mission_for_another_flight_is_a_named_error_before_any_fit() {
    let t = truth().unwrap();
    let tel = telemetry(&t, 1200.0);
    let other = Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/bexus32.json")).unwrap();
    let opts = TrackOptions { runs: 0, mission: Some(mission_a()), ..TrackOptions::default() };
    match track(&other, &t.strategy, &tel, &opts) {
        Err(ZpbError::Plan { source: PlanError::OtherFlight { field, .. }, .. }) => assert_eq!(field, "launch time"),
        other => panic!("{:?}", other.map(|r| r.report.plan)),
    }
}

#[test]
fn on_the_descent_the_passed_opening_stays_and_the_open_altitudes_lie_below_the_balloon() {
    // strategies/mission-free.json leaves every decision free; the truth opened its valve 1800 s
    // after float and is descending through 12 km toward its 10 km drop.
    let t = truth().unwrap();
    let now_s = t
        .flight
        .samples
        .iter()
        .find(|s| s.state.vertical_speed_m_s < -1.0 && s.state.altitude_m < 12_000.0)
        .expect("the truth descends")
        .t_s;
    let altitude_now_m = t.flight.samples.iter().find(|s| s.t_s == now_s).unwrap().state.altitude_m;
    let mission = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-free.json"))
        .unwrap()
        .with_planner_settings(
            crate::config::planner_settings::PlannerSettings::builder().max_evaluations(40).build().unwrap(),
        )
        .unwrap();
    let tel = telemetry(&t, now_s);
    let opts = TrackOptions { runs: 0, mission: Some(mission), ..TrackOptions::default() };
    let plan = track(&t.scenario, &t.strategy, &tel, &opts).unwrap().report.plan;
    let d = &plan.decisions;
    assert_eq!(d[0].state, DecisionState::Passed);
    assert!((d[0].new - 1800.0).abs() < 1e-6, "{:?}", d[0]);
    // The valve's closing and the drop are still to come: re-planned below the balloon (10 m under
    // the lower of the observed and fitted altitudes; the telemetry's noise is 5 m).
    for k in [1, 2] {
        assert_eq!(d[k].state, DecisionState::Replanned, "{:?}", d[k]);
        let [lo, hi] = d[k].bounds.unwrap();
        assert_eq!(lo, 6000.0);
        assert!(hi < altitude_now_m - 10.0 + 20.0 && hi > altitude_now_m - 10.0 - 30.0, "{hi} vs {altitude_now_m}");
        assert!(d[k].new >= lo && d[k].new <= hi, "{:?}", d[k]);
    }
    // The re-planned strategy flown on the truth from launch is the truth's flight up to now: what
    // has passed was kept as flown, and nothing still to come acts before now.
    let f = simulate(&t.setup, plan.strategy.as_ref().unwrap(), &SimOptions::default().sample_interval_s(1.0)).unwrap();
    let at =
        |fl: &crate::sim::flight::Flight| fl.samples.iter().find(|s| s.t_s >= now_s - 0.5).unwrap().state.altitude_m;
    assert!((at(&f) - at(&t.flight)).abs() < 1.0, "{} vs {}", at(&f), at(&t.flight));
}
