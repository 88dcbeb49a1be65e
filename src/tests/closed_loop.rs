//! Closed-loop strategies flown by the simulator: sampling and zero-order hold, latency, seeded
//! noise, tracking of the reference, termination on each trigger kind, the parachute's terminal speed,
//! and clear errors for bad controller parameters.

use crate::balloon::parachute::Parachute;
use crate::control::closed_loop::reference_speed_m_s;
use crate::control::controller::Action;
use crate::control::strategy::{
    Actuators, BallastLaw, ClosedLoop, Sensing, Strategy, TerminationRule, Trigger, ValveAction,
};
use crate::environment::airspace::AirspaceFile;
use crate::sim::flight::{simulate, EventKind, SimOptions};
use crate::tests::{field, invalid};
use crate::{fly, FlightOutcome, Scenario};

const EXAMPLE: &str = include_str!("../../strategies/closed-loop-example.json");

fn example() -> ClosedLoop {
    match Strategy::from_json(EXAMPLE).unwrap() {
        Strategy::ClosedLoop(c) => c,
        _ => panic!("the example is closed-loop"),
    }
}

/// The baseline with a parachute (drag coefficient 1.5, 1000 m² canopy).
fn with_parachute() -> Scenario {
    Scenario::embedded_default()
        .derive("parachute", |f| f.parachute = Some(Parachute { drag_coefficient: 1.5, area_m2: 1000.0 }))
        .unwrap()
}

#[test]
fn commands_change_only_at_sample_instants_plus_latency() {
    let mut c = example();
    c.sensing.latency_s = 30.0;
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &Strategy::ClosedLoop(c.clone()), &SimOptions::default()).unwrap();
    let rates: Vec<(f64, f64)> = fl
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Control(Action::SetBallastRate(k)) => Some((e.t_s, k)),
            _ => None,
        })
        .collect();
    assert!(rates.len() > 50, "{} rate changes", rates.len());
    for (t, _) in &rates {
        // Samples at k·20 s, commands 30 s later: (t − 30)/20 is an integer.
        let k = (t - 30.0) / 20.0;
        assert!((k - k.round()).abs() < 1e-9, "rate change at {t} s");
    }
    // Zero-order hold: between changes the recorded ballast flow is the commanded constant (a
    // sample exactly at a change instant still belongs to the segment before it).
    for s in fl.samples.iter().filter(|s| s.modes.ballast_gate_open) {
        let held = rates.iter().rev().find(|(t, _)| *t < s.t_s).map(|r| r.1).unwrap();
        assert_eq!(s.modes.ballast_rate_kg_s, held);
    }
}

#[test]
fn a_noiseless_flight_tracks_the_reference_to_touchdown() {
    let c = example();
    let (fl, s) = fly(&Scenario::embedded_default(), &Strategy::ClosedLoop(c.clone())).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    // Stated band: below 2 km (after the law has taken up the fast valve descent) the descent speed
    // stays within 0.5 m/s of the reference, and touchdown within 0.3 m/s of the 1.5 m/s target.
    let start = fl.ballast_start_s().unwrap();
    let mut worst: f64 = 0.0;
    for p in fl.samples.iter().filter(|p| p.t_s > start && p.state.altitude_m < 2000.0) {
        let err = -p.state.vertical_speed_m_s - reference_speed_m_s(&c.reference, p.state.altitude_m);
        worst = worst.max(err.abs());
    }
    assert!(worst < 0.5, "largest tracking error below 2 km {worst} m/s");
    let v = s.landing_speed_m_s.unwrap();
    assert!((v - 1.5).abs() < 0.3, "touchdown {v} m/s");
}

#[test]
fn seeded_noise_replays_exactly_and_depends_on_the_seed() {
    let mut c = example();
    c.sensing.vertical_speed_noise_m_s = 0.3;
    c.sensing.altitude_noise_m = 10.0;
    c.sensing.filter_time_constant_s = Some(60.0);
    let sc = Scenario::embedded_default();
    let fly_seed = |seed: u64| {
        let mut c = c.clone();
        c.seed = seed;
        fly(&sc, &Strategy::ClosedLoop(c)).unwrap().1
    };
    let (a, b, other) = (fly_seed(5), fly_seed(5), fly_seed(6));
    assert_eq!(a, b);
    assert_ne!(a.landing_speed_m_s, other.landing_speed_m_s);
    // The Monte Carlo stream mixes in: the same (seed, run) gives the same strategy, another run not.
    let s = Strategy::ClosedLoop(c);
    assert_eq!(s.with_noise_stream(1, 2), s.with_noise_stream(1, 2));
    assert_ne!(s.with_noise_stream(1, 2), s.with_noise_stream(1, 3));
}

/// A cut-down by `rule` on the baseline with a parachute.
fn cut(rule: TerminationRule) -> (crate::Flight, crate::Summary) {
    let mut c = example();
    c.termination = vec![rule];
    fly(&with_parachute(), &Strategy::ClosedLoop(c)).unwrap()
}

#[test]
fn termination_fires_on_time() {
    let (_, s) = cut(TerminationRule::TimeS(5000.0));
    assert_eq!(s.outcome, FlightOutcome::Terminated);
    assert_eq!(s.termination.unwrap().time_s, 5000.0);
    assert!(s.landing_lat_deg.is_some() && s.landing_speed_m_s.is_some());
    // Until 5000 s (before the valve opens at float + 1800 s ≈ 5090 s) the flight is the uncontrolled
    // one, and the gas is not tracked after the cut: its temperature extremes lie within the
    // uncontrolled flight's.
    let (_, free) = fly(&Scenario::embedded_default(), &Strategy::None {}).unwrap();
    assert!(s.min_gas_minus_air_k >= free.min_gas_minus_air_k - 1e-9, "{}", s.min_gas_minus_air_k);
    assert!(s.max_gas_minus_air_k <= free.max_gas_minus_air_k + 1e-9);
}

#[test]
fn termination_fires_above_an_altitude() {
    let (_, s) = cut(TerminationRule::AboveAltitudeM(15_000.0));
    let t = s.termination.unwrap();
    // At the first 20 s sample above 15 km: at most one sample's climb (< 10 m/s · 20 s) beyond it.
    assert!((15_000.0..15_200.0).contains(&t.altitude_m), "{}", t.altitude_m);
    assert_eq!(t.time_s % 20.0, 0.0);
}

#[test]
fn termination_fires_on_distance_and_airspace_clearance() {
    let (_, s) = cut(TerminationRule::DistanceFromLaunchKm(10.0));
    let t = s.termination.unwrap();
    let d = crate::environment::earth::haversine_m(
        39f64.to_radians(),
        105f64.to_radians(),
        t.lat_deg.to_radians(),
        t.lon_deg.to_radians(),
    ) / 1000.0;
    // Wind under ~30 m/s moves the balloon less than 0.6 km per 20 s sample.
    assert!((10.0..10.6).contains(&d), "cut at {d} km");
    // A 20 km circle around the launch with 5 km clearance: the same cut at 15 km.
    let circle = AirspaceFile::Circle { center_lat_deg: 39.0, center_lon_deg: 105.0, radius_km: 20.0 };
    let (_, s) = cut(TerminationRule::AirspaceClearance { airspace: circle, min_clearance_km: 5.0 });
    let t = s.termination.unwrap();
    let d = crate::environment::earth::haversine_m(
        39f64.to_radians(),
        105f64.to_radians(),
        t.lat_deg.to_radians(),
        t.lon_deg.to_radians(),
    ) / 1000.0;
    // (The airspace measures on the ellipsoid, haversine on a sphere: they differ by up to ~0.3 %.)
    assert!((14.95..15.6).contains(&d), "cut at {d} km");
}

#[test]
fn termination_fires_when_climbing_again_after_the_drop() {
    // A law that dumps ballast at the hopper's full rate from 10 km makes the balloon climb back.
    let mut c = example();
    c.law = BallastLaw { kp_kg_s_per_m_s: 50.0, ki_kg_s_per_m: 0.0, dead_band_m_s: 0.0, predictive: None };
    c.reference = vec![[0.0, 0.0]];
    c.actuators.max_ballast_rate_kg_s = 10.0;
    let (_, free) = fly(&Scenario::embedded_default(), &Strategy::ClosedLoop(c.clone())).unwrap();
    assert!(free.flight_time_s > 4.0 * 3600.0, "without a cut-down it climbs back and flies on");
    c.termination = vec![TerminationRule::ClimbAfterBallastM(200.0)];
    let (fl, s) = fly(&with_parachute(), &Strategy::ClosedLoop(c)).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Terminated);
    let t = s.termination.unwrap();
    let lowest = fl
        .samples
        .iter()
        .filter(|p| p.t_s >= fl.ballast_start_s().unwrap() && p.t_s <= t.time_s)
        .map(|p| p.state.altitude_m)
        .fold(f64::INFINITY, f64::min);
    assert!(t.altitude_m - lowest >= 200.0 - 1.0, "cut {} m above the lowest point", t.altitude_m - lowest);
}

#[test]
fn the_parachute_lands_at_the_analytic_terminal_speed() {
    // Cut down at 3000 s; the payload (suspended mass without ballast + the ballast left, none
    // dropped yet: 2930.87 kg) lands at sea level at v = sqrt(2 m g / (ρ C_d A)).
    // Independent values: ρ = 1.2250 kg/m³ (USSA-1976 sea level), g = 9.80150 m/s² at 39° N
    // (Somigliana, WGS-84: 9.7803253359 (1 + 0.00193185265241 sin²φ) / sqrt(1 − 0.00669437999013 sin²φ)).
    let (_, s) = cut(TerminationRule::TimeS(3000.0));
    assert_eq!(s.outcome, FlightOutcome::Terminated);
    let m = 2930.87;
    let sin2 = 39f64.to_radians().sin().powi(2);
    let g = 9.780_325_335_9 * (1.0 + 0.001_931_852_652_41 * sin2) / (1.0 - 0.006_694_379_990_13 * sin2).sqrt();
    let v = (2.0 * m * g / (1.225 * 1.5 * 1000.0)).sqrt();
    let got = s.landing_speed_m_s.unwrap();
    assert!((got - v).abs() < 0.005 * v, "landed at {got} m/s, terminal speed {v} m/s");
}

#[test]
fn bad_controller_parameters_are_clear_errors() {
    let base: serde_json::Value = serde_json::from_str(EXAMPLE).unwrap();
    let bad = |path: &[&str], value: serde_json::Value| {
        let mut j = base.clone();
        let mut node = &mut j;
        for p in &path[..path.len() - 1] {
            node = &mut node[*p];
        }
        node[path[path.len() - 1]] = value;
        Strategy::from_value(j).unwrap_err()
    };
    let e = bad(&["law", "kp_kg_s_per_m_s"], (-1.0).into());
    assert_eq!(invalid(&e), Some(("<JSON text>", "law.kp_kg_s_per_m_s", "-1")), "{e}");
    let e = bad(&["actuators", "max_ballast_rate_kg_s"], 0.0.into());
    assert_eq!(invalid(&e), Some(("<JSON text>", "actuators.max_ballast_rate_kg_s", "0")), "{e}");
    let e = bad(&["sensing", "vertical_speed_noise_m_s"], (-0.1).into());
    assert_eq!(field(&e), "sensing.vertical_speed_noise_m_s", "{e}");
    let e = bad(&["reference"], serde_json::json!([[1000, 2.0], [500, 1.0]]));
    assert_eq!(invalid(&e).map(|i| (i.1, i.2)), Some(("reference[1][0]", "500")), "{e}");
    // Latency as long as the flight's time limit.
    let mut c = example();
    c.sensing.latency_s = 172_800.0;
    let e = Strategy::ClosedLoop(c).check_for("s.json", &Scenario::embedded_default()).unwrap_err();
    assert_eq!(invalid(&e), Some(("s.json", "sensing.latency_s", "172800")), "{e}");
    // A cut-down rule without a parachute in the scenario.
    let mut c = example();
    c.termination = vec![TerminationRule::TimeS(100.0)];
    let e = Strategy::ClosedLoop(c).check_for("s.json", &Scenario::embedded_default()).unwrap_err();
    assert_eq!(field(&e), "termination", "{e}");
}

#[test]
fn a_closed_loop_strategy_built_in_code_flies() {
    // The types are usable without a file (the planner builds them).
    let c = ClosedLoop {
        seed: 0,
        valve: vec![ValveAction {
            open: Trigger::AfterFloat(1800.0),
            close: Some(Trigger::DescendingThrough(10_000.0)),
            duration_s: None,
        }],
        valve_rules: vec![],
        ballast_start: Trigger::DescendingThrough(10_000.0),
        reference: vec![[0.0, 1.5], [10_000.0, 12.0]],
        reference_above_ground: false,
        law: BallastLaw { kp_kg_s_per_m_s: 0.5, ki_kg_s_per_m: 0.002, dead_band_m_s: 0.1, predictive: None },
        sensing: Sensing {
            sample_period_s: 20.0,
            altitude_noise_m: 0.0,
            vertical_speed_noise_m_s: 0.0,
            latency_s: 0.0,
            filter_time_constant_s: Some(0.0),
            estimator: None,
            dropout_probability: 0.0,
            altitude_bias_sd_m: 0.0,
            altitude_drift_sd_m_per_h: 0.0,
        },
        actuators: Actuators {
            max_ballast_rate_kg_s: 3.0,
            valve_min_dwell_s: 0.0,
            ballast_quantum_kg: 0.0,
            valve_min_open_s: 0.0,
        },
        termination: vec![],
        descent_start: None,
    };
    let (_, s) = fly(&Scenario::embedded_default(), &Strategy::ClosedLoop(c)).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
}

#[test]
fn a_valve_rule_closes_on_the_measured_descent_speed_after_its_dwell() {
    // The valve opens 30 min after float with no closing trigger; the rule closes it once the measured
    // descent speed exceeds 5 m/s, but not before it has been open 600 s (dwell), and the close takes
    // effect 30 s (latency) after the sample that asked for it.
    let mut c = example();
    c.valve = vec![ValveAction { open: Trigger::AfterFloat(1800.0), close: None, duration_s: Some(86_400.0) }];
    c.valve_rules = vec![crate::control::strategy::ValveRule::CloseAboveDescentSpeedMS(5.0)];
    c.actuators.valve_min_dwell_s = 600.0;
    c.sensing.latency_s = 30.0;
    let fl = simulate(&Scenario::embedded_default().setup, &Strategy::ClosedLoop(c), &SimOptions::default()).unwrap();
    let at = |a: Action| fl.events.iter().find(|e| e.kind == EventKind::Control(a)).map(|e| e.t_s).unwrap();
    let (opened, closed) = (at(Action::OpenValve), at(Action::CloseValve));
    assert!(closed - opened >= 600.0, "closed {} s after opening", closed - opened);
    // The sample that asked: 30 s before the close, on the 20 s grid.
    let asked = closed - 30.0;
    assert_eq!(asked % 20.0, 0.0);
    let speed_at = |t: f64| {
        let s = fl.samples.iter().min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs())).unwrap();
        -s.state.vertical_speed_m_s
    };
    // Noiseless sensing, unfiltered: the true descent speed exceeded 5 m/s at the asking sample, and
    // one sample earlier it had not (or the dwell had not passed yet).
    assert!(speed_at(asked) > 5.0, "{} m/s at {asked} s", speed_at(asked));
    assert!(speed_at(asked - 20.0) <= 5.0 || asked - 20.0 - opened < 600.0);
}
