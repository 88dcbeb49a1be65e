//! The recovery planner: the convex step, the graded objective, known optima, infeasibility reports,
//! and reproducibility of the written strategy.

use crate::config::mission::{Mission, MissionFile};
use crate::environment::airspace::ConvexAirspace;
use crate::planner::assess::{assess, PENALTY_BASE};
use crate::planner::optimize::plan;
use crate::planner::subproblem::{solve, RateStep};
use crate::sim::flight::{simulate, SimOptions};
use crate::tests::invalid;
use crate::{Strategy, Summary};

fn mission_json(name: &str) -> serde_json::Value {
    let path = format!("{}/strategies/{name}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn mission(v: &serde_json::Value) -> Result<Mission, crate::ZpbError> {
    let file: MissionFile = crate::config::validate::read_json_value("test-mission.json", v.clone(), "mission")?;
    Mission::from_file(
        "test-mission.json",
        file,
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies")),
    )
}

fn one_rate_step(trust: f64) -> RateStep {
    RateStep {
        rates_kg_s: vec![1.0],
        lower_kg_s: vec![0.0],
        upper_kg_s: vec![10.0],
        trust_kg_s: trust,
        landing_speed_m_s: 4.0,
        grad_landing_speed: vec![-2.0],
        end_point_km: [0.0, 0.0],
        jac_end_point: [vec![0.0], vec![0.0]],
        ballast_used_kg: 1000.0,
        grad_ballast: vec![100.0],
        ballast_carried_kg: 2000.0,
        airspace: ConvexAirspace::Disc { center: [0.0, 0.0], radius_km: 1000.0 },
        landing_speed_weight: 1.0,
        drift_weight_per_km: 0.0,
        ballast_weight_per_kg: 0.0,
    }
}

#[test]
fn convex_step_matches_hand_solutions() {
    // min (4 − 2Δ)² (+1e-6 Δ²): by hand Δ = 16/(8 + 2e-6) ≈ 2, where the linear landing speed is zero.
    let d = solve(&one_rate_step(5.0)).unwrap().delta_kg_s[0];
    assert!((d - 2.0).abs() < 1e-5, "Δ = {d}");
    // A trust radius of 1 binds: Δ = 1.
    let d = solve(&one_rate_step(1.0)).unwrap().delta_kg_s[0];
    assert!((d - 1.0).abs() < 1e-6, "Δ = {d}");
    // Ballast: 1000 + 100 Δ ≤ 1050 binds at Δ = 0.5.
    let mut s = one_rate_step(5.0);
    s.ballast_carried_kg = 1050.0;
    let d = solve(&s).unwrap().delta_kg_s[0];
    assert!((d - 0.5).abs() < 1e-6, "Δ = {d}");
    // No step satisfies an airspace the landing point cannot reach: reported as infeasible.
    let mut s = one_rate_step(0.1);
    s.end_point_km = [50.0, 0.0];
    s.jac_end_point = [vec![1.0], vec![0.0]];
    s.airspace = ConvexAirspace::Disc { center: [0.0, 0.0], radius_km: 10.0 };
    assert!(solve(&s).is_err());
}

#[test]
fn convex_step_satisfies_its_constraints() {
    // Two rates, drift and airspace active; constraints re-checked here without Clarabel.
    for airspace in [
        ConvexAirspace::Disc { center: [10.0, 0.0], radius_km: 45.0 },
        ConvexAirspace::HalfPlanes(vec![
            ([1.0, 0.0], 40.0),
            ([0.0, 1.0], 15.0),
            ([-1.0, 0.0], 40.0),
            ([0.0, -1.0], 40.0),
        ]),
    ] {
        let s = RateStep {
            rates_kg_s: vec![1.0, 1.5],
            lower_kg_s: vec![0.5, 0.0],
            upper_kg_s: vec![1.2, 3.0],
            trust_kg_s: 0.8,
            landing_speed_m_s: 3.0,
            grad_landing_speed: vec![-2.0, -1.0],
            end_point_km: [48.0, 20.0],
            jac_end_point: [vec![-20.0, -5.0], vec![-8.0, -12.0]],
            ballast_used_kg: 900.0,
            grad_ballast: vec![300.0, 200.0],
            ballast_carried_kg: 1200.0,
            airspace: airspace.clone(),
            landing_speed_weight: 10.0,
            drift_weight_per_km: 1.0,
            ballast_weight_per_kg: 1e-3,
        };
        let d = solve(&s).unwrap().delta_kg_s;
        let tol = 1e-6;
        for (i, di) in d.iter().enumerate() {
            let k = s.rates_kg_s[i] + di;
            assert!(k >= s.lower_kg_s[i] - tol && k <= s.upper_kg_s[i] + tol, "bounds {i}: {k}");
            assert!(di.abs() <= s.trust_kg_s + tol, "trust {i}");
        }
        assert!(s.ballast_used_kg + s.grad_ballast[0] * d[0] + s.grad_ballast[1] * d[1] <= s.ballast_carried_kg + tol);
        let p = [48.0 - 20.0 * d[0] - 5.0 * d[1], 20.0 - 8.0 * d[0] - 12.0 * d[1]];
        match airspace {
            ConvexAirspace::Disc { center, radius_km } => {
                assert!(((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt() <= radius_km + 1e-5)
            }
            ConvexAirspace::HalfPlanes(h) => {
                for (n, c) in h {
                    assert!(n[0] * p[0] + n[1] * p[1] <= c + 1e-5, "half-plane {n:?}");
                }
            }
        }
    }
}

#[test]
fn objective_is_finite_and_penalises_infeasible_outcomes() {
    let m = mission(&mission_json("mission-a")).unwrap();
    let mut saw_feasible = false;
    let mut saw_climb = false;
    // A sweep over the bounds plus the soft-landing rate of the calibrated valve (1.0230 kg/s).
    for rate in (0..=10).map(|k| 0.5 * k as f64).chain([1.0230]) {
        let s =
            Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: rate };
        let f = simulate(&m.scenario.setup, &s, &SimOptions::default()).unwrap();
        let a = assess(&m, &f, Summary::new(&m.scenario.setup, &f).unwrap());
        assert!(a.cost().is_finite() && a.objective.is_finite(), "rate {rate}");
        if a.feasible {
            saw_feasible = true;
            assert!(a.cost() < PENALTY_BASE);
        } else {
            assert!(a.penalty >= PENALTY_BASE, "infeasible at {rate} but penalty {}", a.penalty);
        }
        saw_climb |= a.climb_after_drop_m > 1.0;
    }
    // Too little ballast lands hard (infeasible); too much climbs back (infeasible).
    assert!(saw_climb && saw_feasible);
}

#[test]
fn planner_agrees_with_the_independent_threshold_search() {
    // Mission A with only the rate free: the planner's rate must sit at the soft-landing threshold that
    // the ballast-rate bisection finds by a different method.
    let m = mission(&mission_json("mission-a")).unwrap();
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    assert!(p.feasible, "{:?}", p.binding);
    let rate = match &p.strategy {
        Strategy::Timed { ballast, .. } => ballast[0].rate_kg_s,
        other => panic!("{other:?}"),
    };
    let b = crate::planner::ballast_rate::softest_rate(&m.scenario, 10_000.0, 1800.0).unwrap();
    assert!((rate - b.rate_kg_s).abs() < 0.01 * b.rate_kg_s, "planner {rate} vs threshold search {}", b.rate_kg_s);
    assert!(p.summary.landing_speed_m_s.unwrap() <= 1.0);
    assert!(p.summary.ballast_dropped_kg <= 1500.0);
}

/// The plan's single ballast rate, and the same strategy at another rate.
fn with_rate(s: &Strategy, rate_kg_s: f64) -> Strategy {
    let mut s = s.clone();
    if let Strategy::Timed { ballast, .. } = &mut s {
        ballast[0].rate_kg_s = rate_kg_s;
    }
    s
}

#[test]
fn rate_search_brackets_the_threshold_with_a_difference_step_inside_the_window() {
    // Issue 10: Mission A's feasible window is about 0.0009 kg/s wide, narrower than the old 0.002 kg/s
    // difference step. The planner must (a) find the re-ascent threshold that the ballast-rate
    // bisection (a different search, resolution RATE_RESOLUTION_KG_S) finds, and (b) use a
    // difference step whose two points (h and 2h on the landing side of the plan's rate) both land
    // without climbing back and within the landing-speed limit — checked here by flying them.
    let m = mission(&mission_json("mission-a")).unwrap();
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    let search = p.rate_search.clone().expect("a rate search");
    let threshold = search.reascent_threshold_kg_s.as_ref().expect("mission A has a re-ascent threshold")[0];
    let b = crate::planner::ballast_rate::softest_rate(&m.scenario, 10_000.0, 1800.0).unwrap();
    let independent = b.reascent_rate_kg_s.expect("the bisection finds a threshold");
    let tol = crate::planner::ballast_rate::RATE_RESOLUTION_KG_S + 1e-5;
    assert!((threshold - independent).abs() <= tol, "planner threshold {threshold} vs bisection {independent}");
    let Strategy::Timed { ballast, .. } = &p.strategy else { panic!("{:?}", p.strategy) };
    let rate = ballast[0].rate_kg_s;
    assert!(rate < threshold && threshold - rate < search.window_kg_s, "rate {rate}, threshold {threshold}");
    let h = search.difference_step_kg_s;
    assert!(h > 0.0 && h < 0.2 * search.window_kg_s, "step {h}, window {}", search.window_kg_s);
    let setup = &m.scenario.setup;
    for k in [rate - h, rate - 2.0 * h] {
        let f = simulate(setup, &with_rate(&p.strategy, k), &SimOptions::default()).unwrap();
        assert!(!crate::planner::assess::climbs_back(&f), "difference point {k} kg/s climbs back");
        let v = f.final_state.vertical_speed_m_s.abs();
        assert!(v <= m.requirements.max_landing_speed_m_s, "difference point {k} kg/s lands at {v} m/s");
    }
    // And the bracket's upper end really climbs back.
    let f = simulate(setup, &with_rate(&p.strategy, threshold), &SimOptions::default()).unwrap();
    assert!(crate::planner::assess::climbs_back(&f), "the threshold {threshold} kg/s does not climb back");
}

#[test]
fn plans_are_the_same_on_one_thread_and_on_several() {
    let m = mission(&mission_json("mission-c")).unwrap();
    let run = || plan(&m, &crate::progress::Quiet).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(run);
    let many = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap().install(run);
    assert_eq!(one, many);
}

#[test]
fn written_strategy_reproduces_the_plan_exactly() {
    let m = mission(&mission_json("mission-b")).unwrap();
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    let text = serde_json::to_string_pretty(&p.strategy).unwrap();
    let again = Strategy::from_json(&text).unwrap();
    let f = simulate(&m.scenario.setup, &again, &SimOptions::default()).unwrap();
    let s = crate::planner::optimize::with_scenario_warnings(&m, Summary::new(&m.scenario.setup, &f).unwrap());
    assert_eq!(s, p.summary);
}

#[test]
fn synthetic_mission_finds_the_known_optimum() {
    // Zero wind below 15 km and a steady 10 m/s easterly above it: drift is 10 m/s × time spent above
    // 15 km, so the best plan opens the valve as early as allowed (lower bound 1800 s).
    let mut v = mission_json("mission-a");
    let mut sc: serde_json::Value = serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap();
    sc["wind"] =
        serde_json::json!({"kind": "table", "rows": [[0, 0, 0], [15000, 0, 0], [15001, 10, 0], [40000, 10, 0]]});
    v["scenario"] = sc;
    v["decisions"]["valve_open_after_float_s"] = serde_json::json!({"free": [1800, 5400]});
    v["objective"]["drift_weight_per_km"] = serde_json::json!(1.0);
    let m = mission(&v).unwrap();
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    let open = match &p.strategy {
        Strategy::Timed { valve, .. } => match valve[0].open {
            crate::control::strategy::Trigger::AfterFloat(t) => t,
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    };
    assert!(open < 1800.0 + 0.05 * 3600.0, "valve opened {open} s after float (optimum 1800)");
    assert!(p.feasible);
}

#[test]
fn infeasible_missions_say_which_limit_binds() {
    let mut v = mission_json("mission-a");
    v["requirements"]["airspace"]["radius_km"] = serde_json::json!(5.0);
    let p = plan(&mission(&v).unwrap(), &crate::progress::Quiet).unwrap();
    assert!(!p.feasible);
    assert!(p.binding.iter().any(|b| b.starts_with("airspace_clearance_km")), "{:?}", p.binding);
}

#[test]
fn mission_files_are_validated() {
    use crate::error::{AirspaceError, InputError};
    let cases: Vec<(&str, serde_json::Value, &str, &str)> = vec![
        ("/requirements/airspace/radius_km", serde_json::json!(0.0), "requirements.airspace", "…"),
        (
            "/decisions/ballast_rate",
            serde_json::json!({"constant": {"free": [3.0, 1.0]}}),
            "decisions.ballast_rate[0]",
            "[3, 1]",
        ),
        (
            "/decisions/ballast_rate",
            serde_json::json!({"constant": {"free": [-1.0, 1.0]}}),
            "decisions.ballast_rate[0]",
            "[-1, 1]",
        ),
        (
            "/decisions/valve_open_after_float_s",
            serde_json::json!({"fixed": 600}),
            "decisions.valve_open_after_float_s",
            "[600.0, 600.0]",
        ),
        (
            "/requirements/airspace",
            serde_json::json!({"kind": "polygon", "vertices": [[38, 104], [38, 106], [40, 106], [40, 104]]}),
            "requirements.airspace",
            "…",
        ),
        (
            "/decisions/ballast_rate",
            serde_json::json!({"bands": {"lower_edges_m": [12000], "rates_kg_s": [{"fixed": 1}, {"fixed": 1}]}}),
            "decisions.ballast_rate.lower_edges_m[0]",
            "12000",
        ),
        ("/requirements/ballast_kg", serde_json::json!(5000.0), "requirements.ballast_kg", "5000"),
    ];
    for (ptr, val, field, value) in cases {
        let mut v = mission_json("mission-a");
        *v.pointer_mut(ptr).unwrap() = val;
        let e = mission(&v).unwrap_err();
        assert_eq!(invalid(&e), Some(("test-mission.json", field, value)), "{ptr}: {e}");
    }
    // The airspace's own error is kept as the cause.
    let mut v = mission_json("mission-a");
    v["requirements"]["airspace"]["radius_km"] = serde_json::json!(0.0);
    let e = mission(&v).unwrap_err();
    assert!(
        matches!(&e, crate::ZpbError::Input { source, .. } if matches!(**source, InputError::Airspace(AirspaceError::Radius(r)) if r == 0.0)),
        "{e}"
    );
    let mut v = mission_json("mission-a");
    v["requirements"]["max_altitude"] = serde_json::json!(1);
    assert!(matches!(mission(&v).unwrap_err(), crate::ZpbError::Json { what: "mission", .. }));
    for name in ["mission-a", "mission-b", "mission-c", "mission-d", "mission-free"] {
        Mission::from_path(format!("{}/strategies/{name}.json", env!("CARGO_MANIFEST_DIR")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn an_airspace_the_ascent_leaves_is_found_with_one_flight() {
    // The uncontrolled ascent drifts about 30 km south-east before float (results/missions): a 5 km
    // circle around the launch is left long before the valve may open, whatever the decisions.
    let mut v = mission_json("mission-free");
    v["requirements"]["airspace"] =
        serde_json::json!({"kind": "circle", "center_lat_deg": 39.0, "center_lon_deg": 105.0, "radius_km": 5.0});
    let p = plan(&mission(&v).unwrap(), &crate::progress::Quiet).unwrap();
    assert!(!p.feasible);
    assert_eq!(p.evaluations, 1);
    match p.termination {
        crate::planner::optimize::Termination::AscentLeavesAirspace { time_s, clearance_km } => {
            // Leaving a 5 km circle at under 30 m/s of wind takes at least 5000/30 ≈ 167 s.
            assert!(time_s > 160.0 && clearance_km < 0.0, "{time_s} s, {clearance_km} km");
        }
        t => panic!("termination {t:?}"),
    }
    assert!(p.binding[0].contains("uncontrollable ascent"), "{:?}", p.binding);
}

fn linear(v: f64, g: f64, m: f64, h: f64) -> crate::planner::scenario_step::LinearSample {
    crate::planner::scenario_step::LinearSample {
        touchdown_m_s: v,
        grad_touchdown: vec![g],
        slowest_descent_m_s: m,
        grad_slowest_descent: vec![h],
        ballast_fraction: 0.5,
        grad_ballast_fraction: vec![0.0],
    }
}

#[test]
fn scenario_step_matches_hand_solutions() {
    use crate::planner::scenario_step::{solve, ScenarioStep};
    // One parameter at x = 0.5, limit 3 m/s, the score counting above 0.8 of it (2.4 m/s). Sample A
    // lands at 2 − δ (under the knee), sample B at 2.9 − 2δ: its hinge vanishes at δ = 0.25, and
    // the regularisation picks the smallest such step. B's slowest descent 0.8 − δ must stay ≥ 0.5
    // (δ ≤ 0.3, not binding). By hand: every δ in [0.25, 0.3] zeroes the score; the tiny
    // regularisation prefers 0.25, which the interior-point solver reaches only to its tolerance on
    // such a flat objective.
    let mut s = ScenarioStep {
        x: vec![0.5],
        trust: 1.0,
        samples: vec![linear(2.0, -1.0, 1.0, -1.0), linear(2.9, -2.0, 0.8, -1.0)],
        touchdown_limit_m_s: 3.0,
        touchdown_knee: 0.8,
        min_slowest_descent_m_s: 0.5,
        touchdown_weight: 1.0,
        ballast_weight: 0.0,
    };
    let d = solve(&s).unwrap()[0];
    assert!((0.25 - 1e-4..0.26).contains(&d), "δ = {d}");
    // B's re-ascent margin binds first when it is smaller: 0.7 − δ ≥ 0.5 gives δ = 0.2.
    s.samples[1] = linear(2.9, -2.0, 0.7, -1.0);
    let d = solve(&s).unwrap()[0];
    assert!((d - 0.2).abs() < 1e-4, "δ = {d}");
    // A smaller trust region binds before either.
    s.trust = 0.1;
    let d = solve(&s).unwrap()[0];
    assert!((d - 0.1).abs() < 1e-4, "δ = {d}");
    // The parameter bound binds when the knee is far: x = 0.9, x + δ ≤ 1.
    s.trust = 1.0;
    s.x = vec![0.9];
    s.samples = vec![linear(2.9, -0.1, 5.0, -1.0)];
    let d = solve(&s).unwrap()[0];
    assert!((d - 0.1).abs() < 1e-4, "δ = {d}");
    // Two parameters, touchdown falling equally in both, a Euclidean trust region of 0.2 that binds
    // (the knee needs δ₁ + δ₂ = 0.5): the step goes along the diagonal, 0.2/√2 each.
    let two = crate::planner::scenario_step::LinearSample {
        touchdown_m_s: 2.9,
        grad_touchdown: vec![-1.0, -1.0],
        slowest_descent_m_s: 5.0,
        grad_slowest_descent: vec![0.0, 0.0],
        ballast_fraction: 0.5,
        grad_ballast_fraction: vec![0.0, 0.0],
    };
    let s2 = ScenarioStep { x: vec![0.5, 0.5], trust: 0.2, samples: vec![two], ..s.clone() };
    let d = solve(&s2).unwrap();
    let e = 0.2 / 2f64.sqrt();
    assert!((d[0] - e).abs() < 1e-4 && (d[1] - e).abs() < 1e-4, "δ = {d:?}");
    // A sample below its re-ascent margin with no way back: no feasible step.
    s.x = vec![0.5];
    s.samples = vec![linear(2.9, -2.0, 0.2, 0.0)];
    assert!(solve(&s).is_none());
}
