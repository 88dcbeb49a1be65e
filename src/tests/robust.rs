//! The robust planner on synthetic missions with known answers, its determinism across thread
//! counts, and the Monte Carlo reproducing its validation.

use crate::analysis::{montecarlo, robust};
use crate::config::mission::{Mission, MissionFile};
use crate::progress::Quiet;
use std::path::Path;

const ROBUST_A: &str = include_str!("../../strategies/mission-a-robust.json");

/// Mission A robust with no dispersion and no sensor noise (every sample is the nominal flight), few
/// samples and a short validation; `edit` changes the JSON further.
fn synthetic(edit: impl FnOnce(&mut serde_json::Value)) -> Mission {
    let mut j: serde_json::Value = serde_json::from_str(ROBUST_A).unwrap();
    let zero = serde_json::json!({
        "helium_mass_sd_kg": 0.0, "launch_delay_sd_s": 0.0, "wind_speed_scale_sd": 0.0,
        "wind_direction_sd_deg": 0.0, "wind_band_speed_sd": 0.0, "wind_band_direction_sd_deg": 0.0,
        "drag_scale_sd": 0.0, "solar_absorptivity_sd": 0.0, "ir_emissivity_sd": 0.0,
        "valve_coefficient_sd": 0.0, "ballast_rate_sd": 0.0
    });
    j["dispersions"] = zero;
    let rb = &mut j["robust"];
    rb["controller"]["sensing"]["vertical_speed_noise_m_s"] = 0.0.into();
    rb["controller"]["sensing"]["altitude_noise_m"] = 0.0.into();
    rb["samples"] = 4.into();
    rb["validation"]["runs"] = 100.into();
    edit(&mut j);
    let file: MissionFile = serde_json::from_value(j).unwrap();
    Mission::from_file("synthetic.json", file, Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies"))).unwrap()
}

#[test]
fn the_planner_moves_a_failing_reference_to_a_soft_touchdown() {
    // Known answer: without dispersion every run is the nominal flight, so P(success) is 0 or 1. A
    // reference from 12 m/s at 10 km to 6 m/s at the ground (twice the 3 m/s limit) fails; the planner
    // may choose the touchdown reference in [1, 6] m/s (only that is free) and must find one that
    // lands under 3 m/s, which makes the validated probability exactly 1.
    let m = synthetic(|j| {
        let rb = &mut j["robust"];
        rb["controller"]["reference"] = serde_json::json!([[0, 6.0], [10000, 12.0]]);
        rb["free"] = serde_json::json!({
            "kp_kg_s_per_m_s": {"fixed": 0.5}, "ki_kg_s_per_m": {"fixed": 0.0}, "dead_band_m_s": {"fixed": 0.1},
            "touchdown_speed_m_s": {"free": [1.0, 6.0]}, "reference_scale": {"fixed": 1.0}
        });
    });
    let start =
        crate::fly(&m.scenario, &crate::Strategy::ClosedLoop(m.robust.as_ref().unwrap().controller.clone())).unwrap().1;
    assert!(start.landing_speed_m_s.unwrap() > 3.0, "the template must fail: {:?}", start.landing_speed_m_s);
    let r = robust::plan(&m, &Quiet).unwrap();
    assert!(r.plan.feasible, "{:?}", r.plan.binding);
    assert_eq!(r.validation.success_probability, 1.0);
    assert!(r.plan.summary.landing_speed_m_s.unwrap() <= 3.0);
    // Every sample is the nominal flight, so each margin has no spread and its mean is the planned
    // flight's own margin (the touchdown margin is the limit less the planned landing speed).
    let touchdown = r.in_sample_margins.iter().find(|m| m.name == "touchdown_margin_m_s").unwrap();
    assert!(touchdown.sd < 1e-9 && (touchdown.lower_bound - touchdown.mean).abs() < 1e-9, "{touchdown:?}");
    assert!((touchdown.mean - (3.0 - r.plan.summary.landing_speed_m_s.unwrap())).abs() < 1e-9, "{touchdown:?}");
    // Wilson interval for 100 of 100: lower end 100/(100 + 1.96²) = 0.9630.
    assert!((r.validation.ci95[0] - 0.9630).abs() < 1e-3 && r.validation.ci95[1] == 1.0);
}

#[test]
fn an_unreachable_target_is_reported_infeasible() {
    // Known answer: every touchdown reference allowed (5–6 m/s) lands well above the 3 m/s limit.
    let m = synthetic(|j| {
        let rb = &mut j["robust"];
        rb["controller"]["reference"] = serde_json::json!([[0, 6.0], [10000, 12.0]]);
        rb["free"] = serde_json::json!({
            "kp_kg_s_per_m_s": {"fixed": 0.5}, "ki_kg_s_per_m": {"fixed": 0.0}, "dead_band_m_s": {"fixed": 0.1},
            "touchdown_speed_m_s": {"free": [5.0, 6.0]}, "reference_scale": {"fixed": 1.0}
        });
    });
    let r = robust::plan(&m, &Quiet).unwrap();
    assert!(!r.plan.feasible);
    assert_eq!(r.validation.success_probability, 0.0);
    assert!(r.plan.binding.iter().any(|b| b.starts_with("success_probability")), "{:?}", r.plan.binding);
}

#[test]
fn the_plan_is_the_same_on_one_and_two_threads_and_the_monte_carlo_reproduces_its_validation() {
    // With the mission's own dispersions and noise, few samples.
    let mut j: serde_json::Value = serde_json::from_str(ROBUST_A).unwrap();
    j["robust"]["samples"] = 8.into();
    j["robust"]["validation"]["runs"] = 200.into();
    let file: MissionFile = serde_json::from_value(j).unwrap();
    let m = Mission::from_file("a.json", file, Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies"))).unwrap();
    let on = |n: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| robust::plan(&m, &Quiet).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one, two);
    let v = &one.validation;
    let report = montecarlo::run(&m, &one.plan.strategy, m.dispersions(), v.runs, v.seed, &Quiet).unwrap();
    assert_eq!(report.chance.as_ref(), Some(&v.chance));
    assert_eq!(report.probability_inside_airspace, v.p_inside_airspace);
}

#[test]
fn bad_robust_missions_are_clear_errors() {
    let check = |edit: &dyn Fn(&mut serde_json::Value), field: &str| {
        let mut j: serde_json::Value = serde_json::from_str(ROBUST_A).unwrap();
        edit(&mut j);
        let file: MissionFile = serde_json::from_value(j).unwrap();
        let e = Mission::from_file("bad.json", file, Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies")))
            .unwrap_err();
        assert_eq!(crate::tests::invalid(&e).map(|i| (i.0, i.1)), Some(("bad.json", field)), "{field}: {e}");
    };
    check(
        &|j| j["robust"]["controller"]["law"]["kp_kg_s_per_m_s"] = (-0.5).into(),
        "robust.controller.law.kp_kg_s_per_m_s",
    );
    check(
        &|j| j["robust"]["controller"]["actuators"]["max_ballast_rate_kg_s"] = 0.0.into(),
        "robust.controller.actuators.max_ballast_rate_kg_s",
    );
    check(
        &|j| j["robust"]["controller"]["sensing"]["latency_s"] = 20_000.0.into(),
        "robust.controller.sensing.latency_s",
    );
    check(&|j| j["robust"]["validation"]["seed"] = j["robust"]["sample_seed"].clone(), "robust.validation.seed");
    check(&|j| j["robust"]["chance"]["success_probability"] = 1.5.into(), "robust.chance.success_probability");
    check(
        &|j| j["robust"]["free"]["kp_kg_s_per_m_s"] = serde_json::json!({"free": [2.0, 1.0]}),
        "robust.free.kp_kg_s_per_m_s",
    );
    // A cut-down rule needs the scenario's parachute.
    check(&|j| j["scenario"] = "../scenarios/paper-table1.json".into(), "termination");
}

#[test]
fn the_shipped_robust_missions_have_the_samples_to_see_their_allowed_misses() {
    // The over-fitting of 32 samples: Mission C's plan passed all 32 and climbed back in 1.1 % of
    // the validation's runs, where 1 % is allowed. By the success-run theorem a requirement allowed
    // to miss in 1 % of the runs needs n runs without a miss with 0.99ⁿ ≤ 0.05 to be shown at 95 %
    // confidence: ln 0.05 / ln 0.99 = 298.07, so 299 (0.99²⁹⁹ = 0.0495). Fewer samples warn.
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies"));
    for x in ["a", "b", "c", "d", "west"] {
        let path = dir.join(format!("mission-{x}-robust.json"));
        let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let m = Mission::from_path(&path).unwrap();
        let rb = m.robust.as_ref().unwrap();
        assert!(rb.samples >= 299 && robust::few_samples_warning(rb).is_none(), "{x}: {} samples", rb.samples);
        j["robust"]["samples"] = 298.into();
        let file: MissionFile = serde_json::from_value(j).unwrap();
        let few = Mission::from_file("few.json", file, dir).unwrap();
        let w = robust::few_samples_warning(few.robust.as_ref().unwrap()).expect("298 samples must warn");
        assert_eq!(w.code, crate::warning::WarningCode::FewPlannerSamples);
        assert!(w.message.contains("299"), "{}", w.message);
    }
}

#[test]
fn a_free_law_start_needs_an_altitude_trigger_above_the_ground_and_below_the_float() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies"));
    let load = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut j: serde_json::Value = serde_json::from_str(ROBUST_A).unwrap();
        edit(&mut j);
        let file: MissionFile = serde_json::from_value(j).unwrap();
        Mission::from_file("law.json", file, dir)
    };
    let free = |lo: f64, hi: f64| {
        move |j: &mut serde_json::Value| {
            j["robust"]["free"]["law_start_altitude_m"] = serde_json::json!({"free": [lo, hi]});
        }
    };
    const FIELD: &str = "robust.free.law_start_altitude_m";
    let rejected = |e: crate::ZpbError, value: &str, says: &str| match &e {
        crate::ZpbError::Invalid { path, field, value: v, rule } => {
            assert_eq!((path.as_str(), field.as_str(), v.as_str()), ("law.json", FIELD, value), "{e}");
            assert!(rule.contains(says), "{e}");
        }
        other => panic!("not an Invalid error: {other}"),
    };
    // A law that starts on time, not on an altitude.
    let on_time = |j: &mut serde_json::Value| {
        free(5000.0, 9000.0)(j);
        j["robust"]["controller"]["ballast_start"] = serde_json::json!({"time_s": 9000});
    };
    rejected(load(&on_time).unwrap_err(), "[5000, 9000]", "ballast_start");
    // At the ground (paper-table1-recovery: ground elevation 0 m), above the 40 km ceiling,
    // unordered, and free without room.
    rejected(load(&free(0.0, 9000.0)).unwrap_err(), "[0, 9000]", "above the ground");
    rejected(load(&free(5000.0, 45_000.0)).unwrap_err(), "[5000, 45000]", "40000");
    rejected(load(&free(9000.0, 5000.0)).unwrap_err(), "[9000, 5000]", "ordered");
    rejected(load(&free(5000.0, 5000.0)).unwrap_err(), "[5000, 5000]", "lower < upper");
    // Above the ground under the balloon: the floor is 0 m above it.
    let above_ground = |lo: f64| {
        move |j: &mut serde_json::Value| {
            free(lo, 9000.0)(j);
            j["robust"]["controller"]["ballast_start"] =
                serde_json::json!({"descending_through_above_ground_m": 10000});
        }
    };
    rejected(load(&above_ground(-10.0)).unwrap_err(), "[-10, 9000]", "above the ground");
    assert!(load(&above_ground(100.0)).is_ok());

    // Below the float less its 500 m band: the float altitude from the template's own nominal flight
    // (flown here, not by the check).
    let m = load(&free(5000.0, 9000.0)).unwrap();
    let rb = m.robust.as_ref().unwrap();
    let float_m = crate::fly(&m.scenario, &crate::Strategy::ClosedLoop(rb.controller.clone()))
        .unwrap()
        .1
        .float_altitude_m
        .unwrap();
    assert!((19_000.0..21_000.0).contains(&float_m), "{float_m}");
    robust::check_law_start_below_float(&m, rb).unwrap();
    let near = float_m - 500.0 + 50.0;
    let high = load(&free(5000.0, near)).unwrap();
    rejected(
        robust::check_law_start_below_float(&high, high.robust.as_ref().unwrap()).unwrap_err(),
        &format!("[5000, {near}]"),
        &format!("at most {:.0} m", float_m - 500.0),
    );
    let below = load(&free(5000.0, float_m - 550.0)).unwrap();
    robust::check_law_start_below_float(&below, below.robust.as_ref().unwrap()).unwrap();
    // And `plan` refuses it before flying its samples.
    rejected(robust::plan(&high, &Quiet).unwrap_err(), &format!("[5000, {near}]"), "below the float");
}

#[test]
fn a_law_start_fixed_at_the_controllers_own_altitude_plans_as_without_the_field() {
    // Left out, the law start is the controller's own (10 km) and not a parameter: written as fixed
    // at that altitude the plan (its strategy's bytes, its cost, its flights) is the same.
    let small = |j: &mut serde_json::Value| j["planner"] = serde_json::json!({"max_evaluations": 24});
    let without = synthetic(small);
    let fixed = synthetic(|j| {
        small(j);
        j["robust"]["free"]["law_start_altitude_m"] = serde_json::json!({"fixed": 10000});
    });
    let (a, b) = (robust::plan(&without, &Quiet).unwrap(), robust::plan(&fixed, &Quiet).unwrap());
    assert_eq!(serde_json::to_string(&a.plan.strategy).unwrap(), serde_json::to_string(&b.plan.strategy).unwrap());
    assert_eq!((a.plan.objective, a.plan.evaluations), (b.plan.objective, b.plan.evaluations));
    let crate::Strategy::ClosedLoop(c) = &a.plan.strategy else { panic!("not closed loop") };
    assert_eq!(c.ballast_start, crate::control::strategy::Trigger::DescendingThrough(10000.0));
}
