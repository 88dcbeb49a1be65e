//! Whole flights: conservation laws, analytic limits, convergence and named outcomes.

use crate::balloon::gas::GAMMA_HE;
use crate::config::scenario_file::{ScenarioFile, WindFile};
use crate::control::strategy::{Strategy, Trigger, ValveAction};
use crate::sim::flight::{simulate, EventKind, Sample, SimOptions};
use crate::sim::model::evaluate;
use crate::{fly, Flight, FlightOutcome, Scenario};

fn baseline_file() -> ScenarioFile {
    Scenario::embedded_default().to_file()
}

fn scenario(f: ScenarioFile) -> Scenario {
    crate::tests::scenario_from_file("<test>", f).expect("valid test scenario")
}

fn paper_strategy() -> Strategy {
    Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 0.5 }
}

/// Trapezoid integral of a per-sample flow over the recorded samples.
fn integrate_flow(sc: &Scenario, fl: &Flight, flow: impl Fn(&crate::sim::model::Diagnostics) -> f64) -> f64 {
    let vals: Vec<(f64, f64)> = fl
        .samples
        .iter()
        .map(|s: &Sample| (s.t_s, flow(&evaluate(&sc.setup, s.t_s, &s.state, &s.modes).diagnostics)))
        .collect();
    vals.windows(2).map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0)).sum()
}

#[test]
fn baseline_lands_within_the_expected_envelope() {
    // Ranges from the simulator issue (what the docs/MODEL.md physics should give for Table 1).
    let (_, s) = fly(&Scenario::embedded_default(), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    assert!((19_900.0..=20_500.0).contains(&s.max_altitude_m), "{}", s.max_altitude_m);
    assert!((14.0..=20.0).contains(&(s.flight_time_s / 3600.0)));
    assert!((6.5..=10.5).contains(&s.max_ascent_speed_m_s));
    assert!((6.0..=14.0).contains(&s.landing_speed_m_s.unwrap()));
    assert!((150.0..=260.0).contains(&s.helium_vented_kg));
    assert!((-25.0..=-12.0).contains(&s.min_gas_minus_air_k));
    assert!((45.0..=85.0).contains(&s.max_gas_minus_air_k));
}

#[test]
fn helium_is_conserved_and_never_increases() {
    let sc = Scenario::embedded_default();
    let strategy = paper_strategy();
    let fl = simulate(&sc.setup, &strategy, &SimOptions::default()).unwrap();
    let m: Vec<f64> = fl.samples.iter().map(|s| s.state.helium_mass_kg).collect();
    assert!(m.windows(2).all(|w| w[1] <= w[0] + 1e-9), "helium mass increased");
    // Initial − final equals the time integral of duct + valve flows (trapezoid over 10 s samples):
    // an independent quadrature of the flows against the integrated state.
    let lost = fl.initial.helium_mass_kg - fl.final_state.helium_mass_kg;
    let flowed = -integrate_flow(&sc, &fl, |d| d.duct_flow_kg_s + d.valve_flow_kg_s);
    assert!((lost - flowed).abs() < 0.02 * lost, "lost {lost} kg, flows integrate to {flowed} kg");
    // The valve share alone, against its accumulator.
    let valved = -integrate_flow(&sc, &fl, |d| d.valve_flow_kg_s);
    assert!(fl.final_state.helium_valved_kg > 1.0);
    assert!((fl.final_state.helium_valved_kg - valved).abs() < 0.02 * valved);
    assert!(fl.final_state.helium_valved_kg <= lost + 1e-9);
}

#[test]
fn ballast_dropped_is_rate_times_gate_time() {
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &paper_strategy(), &SimOptions::default()).unwrap();
    let start = fl
        .events
        .iter()
        .find(|e| matches!(e.kind, EventKind::Control(crate::control::controller::Action::SetBallastRate(_))))
        .expect("ballast started")
        .t_s;
    let end = fl.events.iter().find(|e| e.kind == EventKind::BallastEmpty).map_or(fl.final_time_s, |e| e.t_s);
    let dropped = fl.initial.ballast_mass_kg - fl.final_state.ballast_mass_kg;
    assert!((dropped - 0.5 * (end - start)).abs() < 1e-3, "dropped {dropped}, rate × time {}", 0.5 * (end - start));
    assert!(fl.final_state.ballast_mass_kg >= 0.0);
}

#[test]
fn temperatures_stay_physical() {
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &paper_strategy(), &SimOptions::default()).unwrap();
    for s in &fl.samples {
        for t in [s.state.film_temperature_k, s.state.gas_temperature_k] {
            assert!((150.0..400.0).contains(&t), "temperature {t} K at {} s", s.t_s);
        }
    }
}

#[test]
fn paper_strategy_fires_in_order_at_the_right_moments() {
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &paper_strategy(), &SimOptions::default()).unwrap();
    let tf = fl.float_reached_s.unwrap();
    let open =
        fl.events.iter().find(|e| e.kind == EventKind::Control(crate::control::controller::Action::OpenValve)).unwrap();
    assert!((open.t_s - (tf + 1800.0)).abs() < 1e-6);
    let close = fl
        .events
        .iter()
        .find(|e| e.kind == EventKind::Control(crate::control::controller::Action::CloseValve))
        .unwrap();
    assert!((close.state.altitude_m - 10_000.0).abs() < 0.01, "closed at {} m", close.state.altitude_m);
    assert!(close.state.vertical_speed_m_s < 0.0);
    // Float reached is the first apogee: vertical speed zero there.
    let fe = fl.events.iter().find(|e| e.kind == EventKind::FloatReached).unwrap();
    assert!(fe.state.vertical_speed_m_s.abs() < 1e-4);
}

#[test]
fn full_balloon_keeps_its_design_volume() {
    // While the ducts vent, the free gas volume must stay at the design volume (the venting law holds
    // V = V_d); drift here would be an error of the rate-form eq 49.
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &Strategy::None {}, &SimOptions::default()).unwrap();
    let vd = sc.setup.system.design_volume_m3;
    let mut worst: f64 = 0.0;
    for s in fl.samples.iter().filter(|s| s.modes.full) {
        let d = evaluate(&sc.setup, s.t_s, &s.state, &s.modes).diagnostics;
        if d.duct_flow_kg_s < 0.0 {
            worst = worst.max((d.gas.free_volume_m3 / vd - 1.0).abs());
        }
    }
    assert!(worst < 5e-3, "free volume drifted {worst} from the design volume while venting");
}

#[test]
fn zero_wind_flight_lands_where_it_launched() {
    let mut f = baseline_file();
    f.wind = WindFile::Table { rows: vec![[0.0, 0.0, 0.0], [40_000.0, 0.0, 0.0]] };
    let (_, s) = fly(&scenario(f), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    assert!(s.range_km < 1e-6 && s.max_distance_km < 1e-6, "range {} km", s.range_km);
}

#[test]
fn constant_wind_drifts_wind_times_time() {
    // u = 10 m/s eastward at all heights: the ground track is ≈ 10 m/s × flight time, shortened by the
    // altitude factor R/(R+z) (≤ 0.3 %) and the parallel-vs-geodesic difference (< 0.1 % here).
    let mut f = baseline_file();
    f.wind = WindFile::Table { rows: vec![[0.0, 10.0, 0.0], [40_000.0, 10.0, 0.0]] };
    let (_, s) = fly(&scenario(f), &Strategy::None {}).unwrap();
    let expect_km = 10.0 * s.flight_time_s / 1000.0;
    assert!((s.range_km / expect_km - 1.0).abs() < 0.005, "{} vs {expect_km}", s.range_km);
    assert!((s.azimuth_deg - 90.0).abs() < 3.0, "azimuth {}", s.azimuth_deg);
    assert!((s.landing_lat_deg.unwrap() - 39.0).abs() < 1e-9);
}

#[test]
fn closed_adiabatic_ascent_follows_the_isentrope() {
    // Ducts never open (envelope far larger than the gas) and no film-to-gas heat: the gas follows
    // T P^(−(γ−1)/γ) = const (analytic isentrope) over the whole flight.
    let mut f = baseline_file();
    f.balloon.design_volume_m3 = 5.0e6;
    f.time_limit_s = 3000.0;
    // An adiabatic gas supercools and loses lift fast; extra helium keeps it climbing for the check.
    f.initial.helium_mass_kg = 1200.0;
    let mut sc = scenario(f);
    sc.setup.scales.internal_convection = 0.0;
    let fl = simulate(&sc.setup, &Strategy::None {}, &SimOptions::default()).unwrap();
    assert!(fl.samples.iter().all(|s| !s.modes.full));
    let k = (GAMMA_HE - 1.0) / GAMMA_HE;
    let inv = |s: &Sample| {
        s.state.gas_temperature_k
            * sc.setup
                .environment
                .air(s.t_s, s.state.latitude_rad, s.state.longitude_rad, s.state.altitude_m)
                .pressure_pa
                .powf(-k)
    };
    let c0 = inv(&fl.samples[0]);
    let top = fl.samples.iter().map(|s| s.state.altitude_m).fold(0.0, f64::max);
    assert!(top > 10_000.0, "climbed only to {top} m");
    for s in &fl.samples {
        assert!((inv(s) / c0 - 1.0).abs() < 1e-6, "isentrope broken at {} m", s.state.altitude_m);
    }
}

#[test]
fn tightening_the_tolerance_tenfold_barely_moves_the_landing() {
    let sc = Scenario::embedded_default();
    let opts = SimOptions::default();
    let tight = opts.tolerances_scaled(0.1);
    let a = crate::Summary::new(&sc.setup, &simulate(&sc.setup, &Strategy::None {}, &opts).unwrap()).unwrap();
    let b = crate::Summary::new(&sc.setup, &simulate(&sc.setup, &Strategy::None {}, &tight).unwrap()).unwrap();
    let (moved_m, _) =
        crate::environment::earth::geodesic_inverse(a.final_lat_deg, a.final_lon_deg, b.final_lat_deg, b.final_lon_deg);
    assert!(moved_m < 200.0, "landing point moved {moved_m} m");
    assert!((a.landing_speed_m_s.unwrap() - b.landing_speed_m_s.unwrap()).abs() < 0.05);
}

#[test]
fn too_little_helium_is_no_lift_with_the_free_lift_named() {
    let mut f = baseline_file();
    f.initial.helium_mass_kg = 400.0;
    let (_, s) = fly(&scenario(f), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::NoLift);
    assert!(s.launch_free_lift_kg < 0.0);
    assert!(
        s.message.contains("free lift") && s.message.contains(&format!("{:.1} kg", s.launch_free_lift_kg)),
        "{}",
        s.message
    );
    assert_eq!(s.flight_time_s, 0.0);
    assert_eq!(s.landing_speed_m_s, None);
}

#[test]
fn time_limit_is_a_named_outcome() {
    let mut f = baseline_file();
    f.time_limit_s = 7200.0;
    let (_, s) = fly(&scenario(f), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::TimeLimit);
    assert!((s.flight_time_s - 7200.0).abs() < 1e-9);
    assert!(s.landing_lat_deg.is_none() && s.final_altitude_m > 15_000.0);
}

#[test]
fn leaving_the_atmosphere_model_is_a_named_outcome() {
    // A huge, almost weightless envelope would float above 86 km: it stops at the model's ceiling.
    let mut f = baseline_file();
    f.balloon.design_volume_m3 = 5.0e6;
    f.balloon.film_mass_kg = 1.0;
    f.payload = crate::config::scenario_file::PayloadFile { suspended_mass_kg: 1.0, ballast_kg: 0.0 };
    f.initial.helium_mass_kg = 5.0;
    // It gets there in about 68 min; a 2 h limit keeps the 1 kg film integrable (a film this light
    // needs a short flight: `balloon.film_mass_kg`'s bound follows time_limit_s).
    f.time_limit_s = 7200.0;
    let (_, s) = fly(&scenario(f), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Ceiling, "{}", s.message);
    assert!((s.final_altitude_m - 86_000.0).abs() < 0.1, "stopped at {} m", s.final_altitude_m);
}

#[test]
fn emptying_the_envelope_is_a_named_outcome() {
    // Sixteen 3 m valves opened at float empty the balloon within seconds.
    let mut f = baseline_file();
    f.balloon.valves =
        crate::config::scenario_file::ValvesFile { count: 16, diameter_m: 3.0, discharge_coefficient: 0.6 };
    let strategy = Strategy::Timed {
        valve: vec![ValveAction { open: Trigger::AfterFloat(0.0), close: None, duration_s: Some(3600.0) }],
        ballast: vec![],
    };
    let (_, s) = fly(&scenario(f), &strategy).unwrap();
    assert_eq!(s.outcome, FlightOutcome::GasExhausted, "{}", s.message);
    assert!(s.helium_final_kg < 1e-3 * s.helium_initial_kg + 1e-9);
}

#[test]
fn samples_are_ten_seconds_apart() {
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &Strategy::None {}, &SimOptions::default()).unwrap();
    assert!(fl.samples.windows(2).all(|w| (w[1].t_s - w[0].t_s - 10.0).abs() < 1e-9));
    assert!(fl.samples.last().unwrap().t_s <= fl.final_time_s);
}

#[test]
fn a_balloon_that_climbs_back_after_the_valve_closes_is_slack_and_keeps_its_helium() {
    // Valve open at float from 5000 s to 6850 s (down to about 7.4 km), then ballast at 2.5 kg/s for
    // 550 s, which stops the descent near 1.5 km at about 7390 s and makes it climb back. The valve's
    // opening makes the full envelope slack at once (what it lets out the ducts would have to take
    // in), and at 1.5 km the gas fills a fraction of the design volume, so neither duct nor valve
    // lets helium out while it climbs. (Before, the full → slack change at the opening was missed:
    // the duct demand jumps above zero between segments, with no crossing to locate, and the
    // envelope stayed "full" down to the ground, venting through the ducts on the climb back.)
    let s = Strategy::Timed {
        valve: vec![ValveAction { open: Trigger::Time(5000.0), close: Some(Trigger::Time(6850.0)), duration_s: None }],
        ballast: vec![crate::control::strategy::BallastAction {
            start: Trigger::Time(6850.0),
            rate_kg_s: 2.5,
            duration_s: Some(550.0),
        }],
    };
    let sc = Scenario::embedded_default();
    let fl = simulate(&sc.setup, &s, &SimOptions::default()).unwrap();
    let slack = fl.events.iter().rev().find(|e| e.kind == EventKind::BecameSlack).unwrap();
    assert_eq!(slack.t_s, 5000.0, "slack when the valve opens");
    assert!(!fl.events.iter().any(|e| e.kind == EventKind::BecameFull && e.t_s > 5000.0));
    let at = |t: f64| fl.samples.iter().find(|p| (p.t_s - t).abs() < 1e-9).unwrap();
    let (low, later) = (at(7390.0), at(7600.0));
    assert!(later.state.altitude_m > low.state.altitude_m + 100.0, "it climbs back");
    assert!(!later.modes.full);
    assert_eq!(later.state.helium_mass_kg, low.state.helium_mass_kg, "no helium lost while climbing slack");
}
