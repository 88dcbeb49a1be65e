//! GFS GRIB2: decoded values against independent ecCodes values, interpolation against analytic
//! fields, time handling, and a flight through the forecast.

use crate::environment::atmosphere::Ussa1976;
use crate::environment::weather::gfs::{GfsField, GribProblem};
use crate::{fly, FlightOutcome, Scenario, Strategy};

const GRIB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/data/gfs-2p5deg-2011011012-f120.grib2");

fn field() -> GfsField {
    GfsField::from_files(vec![("gfs".into(), std::fs::read(GRIB).unwrap())]).unwrap()
}

#[test]
fn decoded_values_match_eccodes_at_40n_105e() {
    // ECMWF ecCodes 2.50, nearest grid point (shared/data/README.md): level hPa, height gpm, T K, u, v.
    let reference = [
        (850.0, 1528.628, 260.0, 1.97, -2.1),
        (500.0, 5465.04, 242.8, 16.72, -7.33),
        (250.0, 10087.55, 218.3, 37.6, -6.7),
        (100.0, 15911.6, 215.3, 31.31, -6.74),
        (50.0, 20290.99, 216.3, 16.22, -7.37),
        (10.0, 30722.2, 230.1, -8.6, -4.7),
    ];
    let f = field();
    assert_eq!(f.levels_pa().len(), 26);
    let t = f.time_span_unix_s().0;
    // Valid time 2011-01-15 12 UTC (run 2011-01-10 12 UTC + 120 h).
    assert_eq!(t, crate::environment::time::UtcInstant::parse("2011-01-15T12:00Z").unwrap().unix_seconds());
    let levels = f.levels_at(t, 40.0, 105.0);
    for (hpa, gpm, tk, u, v) in reference {
        let l =
            levels.iter().find(|l| (l.0 - hpa * 100.0).abs() < 1e-6).unwrap_or_else(|| panic!("no {hpa} hPa level"));
        // Heights are stored geometric; back to geopotential for the comparison. Values are f32 as
        // packed (7 significant digits).
        assert!(
            (Ussa1976::geopotential_m(l.1) - gpm).abs() < 0.01,
            "{hpa} hPa height {} vs {gpm}",
            Ussa1976::geopotential_m(l.1)
        );
        assert!((l.2 - tk).abs() < 1e-3, "{hpa} hPa T {}", l.2);
        assert!((l.3 - u).abs() < 1e-3 && (l.4 - v).abs() < 1e-3, "{hpa} hPa wind {} {}", l.3, l.4);
    }
    // The flight's own lookup at the 500 hPa height at that grid point gives the grid values.
    let z500 = levels.iter().find(|l| l.0 == 50_000.0).unwrap().1;
    let (air, wind) = f.at(t, 40.0, 105.0, z500);
    assert!((air.pressure_pa - 50_000.0).abs() < 1e-6 && (air.temperature_k - 242.8).abs() < 1e-3);
    assert!((wind.east_m_s - 16.72).abs() < 1e-3 && (wind.north_m_s + 7.33).abs() < 1e-3);
}

fn linear_field(times: Vec<f64>) -> GfsField {
    // Heights, temperature and wind linear in latitude, longitude and altitude; u also linear in time.
    GfsField::from_fn(
        vec![100_000.0, 70_000.0, 40_000.0, 10_000.0],
        (30.0, 2.5, 9),
        (100.0, 2.5, 9),
        times,
        |ti, k, lat, lon| {
            let z = [100.0, 3000.0, 7000.0, 16_000.0][k] + 10.0 * lat + 5.0 * lon;
            [
                z,
                300.0 - 0.0065 * z + 0.1 * lat,
                3.0 + 0.001 * z + 0.2 * lon + 4.0 * ti as f64,
                -1.0 + 0.0005 * z - 0.1 * lat,
            ]
        },
    )
}

#[test]
fn interpolation_reproduces_a_linear_field_exactly() {
    let f = linear_field(vec![0.0]);
    for (lat, lon, z) in [(31.3, 101.7, 2500.0), (37.49, 112.1, 9000.0), (35.0, 105.0, 5000.0), (30.0, 100.0, 1500.0)] {
        let (air, w) = f.at(0.0, lat, lon, z);
        assert!((air.temperature_k - (300.0 - 0.0065 * z + 0.1 * lat)).abs() < 1e-3, "T at {lat},{lon},{z}");
        assert!((w.east_m_s - (3.0 + 0.001 * z + 0.2 * lon)).abs() < 1e-4, "u at {lat},{lon},{z}");
        assert!((w.north_m_s - (-1.0 + 0.0005 * z - 0.1 * lat)).abs() < 1e-4, "v at {lat},{lon},{z}");
        // ln P is linear in altitude between levels: check the gradient against a finite difference.
        let fd = (f.at(0.0, lat, lon, z + 0.5).0.pressure_pa - f.at(0.0, lat, lon, z - 0.5).0.pressure_pa) / 1.0;
        assert!((fd / air.pressure_gradient_pa_m - 1.0).abs() < 1e-5);
    }
    // Exactly at a level's height the pressure is the level's.
    let zk = 3000.0 + 10.0 * 35.0 + 5.0 * 105.0;
    assert!((f.at(0.0, 35.0, 105.0, zk).0.pressure_pa - 70_000.0).abs() < 1e-3);
}

#[test]
fn time_is_interpolated_linearly_and_held_outside() {
    let f = linear_field(vec![0.0, 21_600.0]);
    let u = |t: f64| f.at(t, 35.0, 105.0, 5000.0).1.east_m_s;
    // u grows by 4 m/s from the first to the second forecast.
    assert!((u(10_800.0) - (u(0.0) + 2.0)).abs() < 1e-4);
    assert!((u(-5000.0) - u(0.0)).abs() < 1e-9 && (u(50_000.0) - u(21_600.0)).abs() < 1e-9);
}

#[test]
fn global_grid_wraps_in_longitude() {
    let f = field();
    let t = f.time_span_unix_s().0;
    // 358.75° E lies between the last column (357.5°) and the first (0°): both −1.25° and 358.75°
    // name the same place.
    let a = f.at(t, 40.0, 358.75, 5000.0).1;
    let b = f.at(t, 40.0, -1.25, 5000.0).1;
    assert!((a.east_m_s - b.east_m_s).abs() < 1e-9);
    assert!(f.covers(40.0, -179.0) && f.covers(-90.0, 0.0));
}

#[test]
fn forecast_span_is_enforced_when_asked() {
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap(),
    )
    .unwrap();
    v["atmosphere"]["outside_time"] = serde_json::json!("error");
    v["wind"]["outside_time"] = serde_json::json!("error");
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/");
    let at = std::path::Path::new(dir).join("strict.json");
    let e = Scenario::from_json_at(&v.to_string(), &at).unwrap_err();
    assert!(
        matches!(&e, crate::ZpbError::Invalid { field, value, .. } if field == "atmosphere.outside_time" && value == "error"),
        "{e}"
    );
    // A broken file is reported, not decoded.
    let bad = GfsField::from_files(vec![("bad.grib2".into(), b"GRIB this is not really GRIB".to_vec())]).unwrap_err();
    assert!(bad.source_name == "bad.grib2" && matches!(bad.problem, GribProblem::Unreadable(_)), "{bad}");
}

/// The atmosphere and the wind read the same files once; each field's own `outside_time` is still
/// checked (the wind's `error` was skipped when the atmosphere, with `hold`, had read those files
/// first, and the flight then held the forecast silently), and each field gets its own note.
#[test]
fn each_field_sharing_forecast_files_is_checked_against_its_own_outside_time() {
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(v["atmosphere"]["paths"], v["wind"]["paths"], "the test needs both fields on the same files");
    let at = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/")).join("strict.json");
    // One forecast file, a flight of hours: the wind's `error` cannot be met.
    let mut long = v.clone();
    long["atmosphere"]["outside_time"] = serde_json::json!("hold");
    long["wind"]["outside_time"] = serde_json::json!("error");
    let e = Scenario::from_json_at(&long.to_string(), &at).unwrap_err();
    assert!(
        matches!(&e, crate::ZpbError::Invalid { field, value, .. } if field == "wind.outside_time" && value == "error"),
        "{e}"
    );
    // A one-second flight fits the single forecast time, so `error` passes: each field's note then
    // says what its own `outside_time` does.
    let mut short = v.clone();
    short["time_limit_s"] = serde_json::json!(1.0);
    short["atmosphere"]["outside_time"] = serde_json::json!("error");
    short["wind"]["outside_time"] = serde_json::json!("hold");
    let sc = Scenario::from_json_at(&short.to_string(), &at).unwrap();
    let notes: Vec<_> = sc
        .warnings()
        .iter()
        .filter(|n| n.code == crate::WarningCode::WeatherSource)
        .map(|n| (n.message.split(" from GFS").next().unwrap_or_default(), n.message.contains("is held")))
        .collect();
    assert_eq!(notes, [("atmosphere", false), ("wind", true)], "{:?}", sc.warnings());
}

#[test]
fn flight_through_the_forecast_lands() {
    let sc = Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap();
    let (_, s) = fly(&sc, &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    // Float at ~20 km, where the forecast blows 16 m/s from the west-north-west: the flight goes east.
    assert!((19_000.0..21_000.0).contains(&s.max_altitude_m));
    assert!((60.0..140.0).contains(&s.azimuth_deg), "azimuth {}", s.azimuth_deg);
}
