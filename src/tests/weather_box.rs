//! The scenario's `outside_box` choice, flown (issue 20 item 7). A flight that leaves a regional
//! forecast's box: with `hold` it flies on, on the edge values, with an `outside_weather_box`
//! warning that says when and for how long; with `error` it stops with an error that names the
//! place. The field is synthetic: USSA-1976 levels with a uniform wind of 18 m/s east and 8 m/s north
//! over a 2° box around the launch, so the track must leave it through its east edge (a wind with
//! north and east components, as the guide asks).

use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::environment::ambient::{Atmosphere, Wind};
use crate::environment::atmosphere::Ussa1976;
use crate::environment::weather::gfs::{GfsField, OutsideBox};
use crate::sim::flight::{simulate, SimOptions};
use crate::sim::SimError;
use crate::warning::WarningCode;
use std::sync::Arc;

fn boxed_setup(outside_box: OutsideBox) -> crate::sim::setup::FlightSetup {
    let scenario = Scenario::embedded_default();
    let mut setup = scenario.setup.clone();
    let (lat0, lon0) = (setup.launch_lat_deg, setup.launch_lon_deg);
    let env = &mut setup.environment;
    let standard = Ussa1976::default();
    let altitudes_m: Vec<f64> = (0..=25).map(|k| 2000.0 * k as f64).collect();
    let levels_pa: Vec<f64> = altitudes_m.iter().map(|&z| standard.at(z).pressure_pa).collect();
    let field = GfsField::from_fn(
        levels_pa,
        (lat0 - 1.0, 0.5, 5),
        (lon0 - 1.0, 0.5, 5),
        vec![env.launch_time.unix_seconds()],
        |_, k, _, _| [altitudes_m[k], standard.at(altitudes_m[k]).temperature_k, 18.0, 8.0],
    );
    let field = Arc::new(field);
    env.atmosphere = Atmosphere::Gfs(field.clone());
    env.wind = Wind::Gfs(field);
    env.outside_box = outside_box;
    setup
}

#[test]
fn holding_the_edges_warns_with_the_time_outside() {
    let flight = simulate(&boxed_setup(OutsideBox::Hold), &Strategy::None {}, &SimOptions::default()).unwrap();
    let w = flight.warnings.iter().find(|w| w.code == WarningCode::OutsideWeatherBox).expect("a box warning");
    assert!(w.message.contains("left the forecast's box") && w.message.contains('%'), "{}", w.message);
    // 1° of longitude at 39° N is 86.5 km; at 19.7 m/s toward 66° the eastward 18 m/s crosses it in
    // 4800 s, so the track is outside long before the flight ends (hours later).
    let end_lon = flight.final_state.longitude_deg();
    assert!(end_lon > 106.0, "{end_lon}");
}

#[test]
fn an_error_box_stops_the_flight_at_its_edge() {
    let err = simulate(&boxed_setup(OutsideBox::Error), &Strategy::None {}, &SimOptions::default()).unwrap_err();
    match err {
        SimError::OutsideWeatherBox { lat_deg, lon_deg, t_s, .. } => {
            // Out through the east edge (105 + 1 = 106° E): the wind's eastward part is 2.25 × its
            // northward part, and the box is as tall as it is wide in degrees.
            assert!((lon_deg - 106.0).abs() < 0.01, "{lon_deg}");
            assert!(lat_deg > 39.0 && lat_deg < 40.0, "{lat_deg}");
            assert!(t_s > 3000.0 && t_s < 7000.0, "{t_s}");
        }
        e => panic!("{e}"),
    }
}
