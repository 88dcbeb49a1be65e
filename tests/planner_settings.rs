//! The planners' settings (issue 18 item 5): a mission file's `planner` block sets the numerical
//! ones (unknown fields refused, each value range-checked, the defaults for the rest), the API sets
//! every one; the limits stop a plan with its best candidate and a named termination, the same on
//! any number of threads.

use zpb::{Mission, PlannerSettings, Quiet, Termination, ZpbError};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies");

/// A shipped mission file as JSON, its scenario named by an absolute path (so that it can be read
/// from text).
fn mission_json(name: &str) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/{name}.json")).unwrap()).unwrap();
    let scenario = v["scenario"].as_str().unwrap().to_string();
    v["scenario"] = format!("{DIR}/{scenario}").into();
    v
}

fn with_planner(name: &str, planner: serde_json::Value) -> Result<Mission, ZpbError> {
    let mut v = mission_json(name);
    v["planner"] = planner;
    Mission::from_value(v)
}

#[test]
fn an_empty_planner_block_is_the_defaults_and_plans_as_before() {
    let plain = Mission::from_value(mission_json("mission-a")).unwrap();
    let empty = with_planner("mission-a", serde_json::json!({})).unwrap();
    assert_eq!(*empty.planner_settings(), PlannerSettings::default());
    assert_eq!(zpb::plan(&empty, &Quiet).unwrap(), zpb::plan(&plain, &Quiet).unwrap());
}

#[test]
fn the_evaluation_limit_stops_the_plan_with_its_best_candidate_on_any_number_of_threads() {
    // Mission-free has its timing free (Nelder–Mead over three decisions): unlimited it flies
    // thousands of flights; with 300 it stops after the round in which the 300th was flown.
    let m = with_planner("mission-free", serde_json::json!({"max_evaluations": 300})).unwrap();
    assert_eq!(m.planner_settings().max_evaluations, Some(300));
    let on = |threads: usize| {
        let settings = PlannerSettings::builder().max_evaluations(300).threads(threads).build().unwrap();
        zpb::plan(&m.with_planner_settings(settings).unwrap(), &Quiet).unwrap()
    };
    let one = on(1);
    assert_eq!(one.termination, Termination::EvaluationLimit);
    // A round is at most the difference points of the three free rates and the two trial steps.
    assert!((300..300 + 8).contains(&one.evaluations), "{} flights", one.evaluations);
    assert_eq!(one, on(2), "the limit is checked between rounds: the same plan on two threads");
    assert_eq!(one, zpb::plan(&m, &Quiet).unwrap(), "the mission file's limit is the API's");
    // The best candidate so far, flown in full: its summary is the strategy's own flight.
    let (_, summary) = zpb::fly(m.scenario(), &one.strategy).unwrap();
    assert_eq!(summary.landing_lat_deg, one.summary.landing_lat_deg);
}

#[test]
fn the_iteration_limit_reaches_nelder_mead() {
    let m = with_planner("mission-free", serde_json::json!({"max_iterations": 2, "max_evaluations": 2000})).unwrap();
    let p = zpb::plan(&m, &Quiet).unwrap();
    assert!(p.iterations <= 2, "{} iterations", p.iterations);
    assert!(matches!(p.termination, Termination::MaxIterations | Termination::EvaluationLimit), "{:?}", p.termination);
}

#[test]
fn a_time_limit_stops_the_plan_after_its_first_round() {
    let m = Mission::from_value(mission_json("mission-free")).unwrap();
    let settings = PlannerSettings::builder().time_limit_s(1e-9).build().unwrap();
    let p = zpb::plan(&m.with_planner_settings(settings).unwrap(), &Quiet).unwrap();
    assert_eq!(p.termination, Termination::TimeLimit);
    assert!(p.evaluations >= 1 && p.evaluations <= 8, "{} flights", p.evaluations);
}

#[test]
fn bad_planner_blocks_are_refused_naming_the_setting() {
    for (block, field) in [
        (serde_json::json!({"max_iterations": 0}), "planner.max_iterations"),
        (serde_json::json!({"simplex_tolerance": -1.0}), "planner.simplex_tolerance"),
        (serde_json::json!({"flight_time_factor": 0.5}), "planner.flight_time_factor"),
        (serde_json::json!({"difference_step_min_kg_s": 0.01}), "planner.difference_step_min_kg_s"),
        (serde_json::json!({"max_evaluations": 0}), "planner.max_evaluations"),
    ] {
        let e = with_planner("mission-a", block.clone()).unwrap_err();
        assert!(
            matches!(&e, ZpbError::Invalid { path, field: f, .. } if path == "<JSON text>" && f == field),
            "{block}: {e}"
        );
    }
    // Unknown fields, and the settings that are the caller's (threads, a wall-clock limit), are
    // not mission fields.
    for block in [
        serde_json::json!({"iterations": 3}),
        serde_json::json!({"threads": 2}),
        serde_json::json!({"time_limit_s": 9}),
    ] {
        let e = with_planner("mission-a", block.clone()).unwrap_err();
        assert!(matches!(e, ZpbError::Json { what: "mission", .. }), "{block}: {e}");
    }
    // The API's own values are checked the same way.
    let e = PlannerSettings::builder().threads(0).build().unwrap_err();
    assert_eq!(e.field(), Some("planner.threads"));
}
