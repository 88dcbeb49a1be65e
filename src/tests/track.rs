//! `zpb track` against synthetic truths (issue 22, item 3): a truth flight with hidden parameters
//! (helium fill, drag scale) and a wind error with east and north components, sampled at 1 Hz with
//! GPS-like noise; the fit must find the hidden parameters within its stated uncertainty, and by float
//! its landing prediction must be at least three times better than the pre-flight one. The truth's
//! parameters are independent of the fit: they are chosen here, and the truth is zpb's own flight of
//! them (what is tested is the inversion, not the physics).

use crate::analysis::track::{track, TrackOptions};
use crate::config::scenario::Scenario;
use crate::config::telemetry::{Telemetry, TelemetryPoint};
use crate::control::strategy::Strategy;
use crate::environment::WindCorrection;
use crate::sim::flight::{simulate, Flight, FlightOutcome, SimOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// The hidden truth: −4 kg of helium (prior σ 3 kg), drag × 1.06 (prior σ 0.05), and a forecast
/// whose wind is wrong by (east −3, north +2) m/s at every height, constant in time.
const HELIUM_OFFSET_KG: f64 = -4.0;
const DRAG_SCALE: f64 = 1.06;
const WIND_ERROR_M_S: (f64, f64) = (-3.0, 2.0);

/// GPS-like noise of the telemetry: 5 m in altitude, 3 m horizontally (one σ).
const ALT_NOISE_M: f64 = 5.0;
const POS_NOISE_M: f64 = 3.0;

struct Truth {
    scenario: Scenario,
    strategy: Strategy,
    flight: Flight,
}

fn truth() -> Truth {
    let scenario = Scenario::embedded_default();
    // Mission A's strategy (Tang et al. 2022, Table 2): 30 min float, vent to 10 km, ballast 1.023 kg/s.
    let strategy = Strategy::paper(1800.0, 10_000.0, 1.023).unwrap();
    let mut s = scenario.setup.clone();
    s.initial.helium_mass_kg += HELIUM_OFFSET_KG;
    s.scales.drag *= DRAG_SCALE;
    s.environment.wind_correction = Some(Arc::new(WindCorrection {
        band_m: 1000.0,
        bands: vec![Some((WIND_ERROR_M_S.0, WIND_ERROR_M_S.1, 0.0)); 60],
        memory_s: f64::INFINITY,
    }));
    let flight = simulate(&s, &strategy, &SimOptions::default().sample_interval_s(1.0)).unwrap();
    assert_eq!(flight.outcome, FlightOutcome::Landed);
    Truth { scenario, strategy, flight }
}

/// The truth's samples up to `until_s` as 1 Hz telemetry with noise (seeded).
fn telemetry(t: &Truth, until_s: f64) -> Telemetry {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut normal = || {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    };
    let launch = t.scenario.launch_time();
    let points = t
        .flight
        .samples
        .iter()
        .filter(|s| s.t_s > 0.0 && s.t_s <= until_s)
        .enumerate()
        .map(|(i, s)| {
            let lat = s.state.latitude_deg();
            let dn = POS_NOISE_M * normal() / 111_000.0;
            let de = POS_NOISE_M * normal() / (111_000.0 * lat.to_radians().cos());
            TelemetryPoint {
                line: i + 2,
                time: launch.plus_seconds(s.t_s),
                latitude_deg: lat + dn,
                longitude_deg: s.state.longitude_deg() + de,
                altitude_m: s.state.altitude_m + ALT_NOISE_M * normal(),
                pressure_pa: None,
                air_temperature_k: None,
                gas_temperature_k: None,
                vertical_speed_m_s: None,
            }
        })
        .collect();
    Telemetry::from_points("truth", points)
}

fn miss_km(lat: Option<f64>, lon: Option<f64>, truth: &Flight) -> f64 {
    let (lat, lon) = (lat.expect("a landing"), lon.expect("a landing"));
    crate::environment::earth::geodesic_inverse(
        lat,
        lon,
        truth.final_state.latitude_deg(),
        truth.final_state.longitude_deg(),
    )
    .0 / 1000.0
}

#[test]
fn at_float_the_fit_finds_the_hidden_truth_and_the_landing_error_shrinks_threefold() {
    let t = truth();
    let float_s = t.flight.float_reached_s.expect("the truth floats");
    let tel = telemetry(&t, float_s + 60.0);
    let opts = TrackOptions { runs: 20, ..TrackOptions::default() };
    let r = track(&t.scenario, &t.strategy, &tel, &opts).unwrap();
    let rep = &r.report;
    let helium = &rep.fit.parameters[0];
    let truth_helium = t.scenario.helium_mass_kg() + HELIUM_OFFSET_KG;
    assert!(
        (helium.value - truth_helium).abs() <= 2.0 * helium.sd,
        "helium {} ± {} against the truth {truth_helium}",
        helium.value,
        helium.sd
    );
    let drag = &rep.fit.parameters[1];
    assert!((drag.value - DRAG_SCALE).abs() <= 2.0 * drag.sd, "drag {} ± {} against {DRAG_SCALE}", drag.value, drag.sd);
    // Every observed band's wind correction within 2σ of the truth's error, both components.
    let observed: Vec<_> = rep.fit.wind_bands.iter().filter(|b| b.observed).collect();
    assert!(observed.len() >= 8, "{} bands observed", observed.len());
    for b in &observed {
        assert!((b.east_m_s - WIND_ERROR_M_S.0).abs() <= 2.0 * b.east_sd_m_s + 0.2, "{b:?}");
        assert!((b.north_m_s - WIND_ERROR_M_S.1).abs() <= 2.0 * b.north_sd_m_s + 0.2, "{b:?}");
    }
    let p = &rep.prediction;
    let pre = miss_km(p.preflight_landing_lat_deg, p.preflight_landing_lon_deg, &t.flight);
    let now = miss_km(p.landing_lat_deg, p.landing_lon_deg, &t.flight);
    eprintln!("landing error: pre-flight {pre:.2} km, at float {now:.2} km");
    assert!(now <= pre / 3.0, "at float {now:.2} km, pre-flight {pre:.2} km");
}

#[test]
fn the_footprint_is_the_same_with_one_thread_and_many_and_the_fit_says_what_it_cannot_see() {
    let t = truth();
    // Twenty minutes of ascent only.
    let tel = telemetry(&t, 1200.0);
    let opts = TrackOptions { runs: 16, seed: 7, ..TrackOptions::default() };
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let a = one.install(|| track(&t.scenario, &t.strategy, &tel, &opts)).unwrap();
    let b = track(&t.scenario, &t.strategy, &tel, &opts).unwrap();
    assert_eq!(a.report.footprint, b.report.footprint);
    assert!(a.report.footprint.landed > 0);
    // The film's absorptivity is not seen by 20 minutes of ascent: held at its prior, with its σ, and
    // a note says so.
    let alpha = &a.report.fit.parameters[2];
    assert!(!alpha.identified);
    assert_eq!((alpha.value, alpha.sd), (alpha.prior, alpha.prior_sd));
    assert!(a
        .report
        .warnings
        .iter()
        .any(|w| w.code == crate::warning::WarningCode::ParameterAtPrior && w.message.contains("solar_absorptivity")));
    // Bands above the telemetry's top are not observed.
    let top = a.report.fit.wind_bands.last().unwrap();
    assert!(a.report.fit.wind_bands.iter().any(|b| b.observed) && top.top_m <= 8000.0, "{top:?}");
}
