//! Position-aware descent start (issue 21 item 5): the flight computer opens the valve when the
//! landing it predicts is inside the recovery zone. The recovery point is where the same balloon lands
//! when its valve opens at a known time (5400 s after float), a flight of the simulator that the
//! watch never sees; the watch, told only the point, must find that opening by itself.

use crate::{fly, Scenario, Strategy};

/// Mission A's robust controller (valve after float, closed and ballast law from 10 km) with exact
/// sensing, its first valve opening `open_after_float_s` after float, and `descent_start` (JSON) if any.
fn controller(open_after_float_s: f64, descent_start: Option<serde_json::Value>) -> Strategy {
    let m: serde_json::Value = serde_json::from_str(include_str!("../../strategies/mission-a-robust.json")).unwrap();
    let mut c = m["robust"]["controller"].clone();
    c["kind"] = "closed_loop".into();
    c["sensing"]["altitude_noise_m"] = 0.0.into();
    c["sensing"]["vertical_speed_noise_m_s"] = 0.0.into();
    c["valve"][0]["open"] = serde_json::json!({ "after_float_s": open_after_float_s });
    if let Some(d) = descent_start {
        c["descent_start"] = d;
    }
    Strategy::from_json(&c.to_string()).unwrap()
}

fn landing(s: &Strategy) -> (f64, f64, f64) {
    let sc = Scenario::from_path("scenarios/paper-table1-recovery.json").unwrap();
    let (_, summary) = fly(&sc, s).unwrap();
    (summary.landing_lat_deg.unwrap(), summary.landing_lon_deg.unwrap(), summary.flight_time_s)
}

fn distance_km(a: (f64, f64, f64), b: (f64, f64, f64)) -> f64 {
    let (p1, p2) = (a.0.to_radians(), b.0.to_radians());
    let dl = (a.1 - b.1).to_radians();
    6371.0 * (p1.sin() * p2.sin() + p1.cos() * p2.cos() * dl.cos()).clamp(-1.0, 1.0).acos()
}

#[test]
fn the_valve_opens_when_the_predicted_landing_reaches_the_recovery_zone() {
    let target = landing(&controller(5400.0, None));
    let early = landing(&controller(1800.0, None));
    assert!(distance_km(early, target) > 15.0, "the earliest opening must land far from the point");
    let watch = |radius_km: f64, latest_after_float_s: f64| {
        controller(
            1800.0,
            Some(serde_json::json!({
                "recovery_lat_deg": target.0, "recovery_lon_deg": target.1, "radius_km": radius_km,
                "check_every_s": 300, "latest_after_float_s": latest_after_float_s
            })),
        )
    };
    // A 2 km zone, checks every 300 s (the float drifts about 2 km in that time): the landing is inside
    // the zone, give or take the model's own error (the prediction flies the descent without latency).
    let found = landing(&watch(2.0, 14_400.0));
    assert!(distance_km(found, target) < 2.5, "{} km from the recovery point", distance_km(found, target));
    assert!((found.2 - target.2).abs() < 900.0, "flight time {} s against {} s", found.2, target.2);
    // A latest time before the nearest point: the valve opens then, as a fixed opening at that time.
    let latest = landing(&watch(2.0, 3600.0));
    let fixed = landing(&controller(3600.0, None));
    assert!(distance_km(latest, fixed) < 0.5, "{} km from the fixed 3600 s opening", distance_km(latest, fixed));
}
