//! Radiosonde soundings: parsing checked by hand against the files' own text, interpolation against
//! analytic fields, the blend into USSA-1976, and a flight through a constant-wind sounding.

use crate::environment::atmosphere::Ussa1976;
use crate::environment::time::UtcInstant;
use crate::environment::weather::sounding::{geometric_from_geopotential_m, Sounding, SoundingFormat, SoundingProblem};
use crate::{fly, FlightOutcome, Scenario, Strategy};

fn data(name: &str) -> String {
    std::fs::read_to_string(format!("{}/scenarios/data/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn boise_wyoming_csv_rows_and_values() {
    let s = Sounding::parse(&data("sounding-boise-2010120911.csv"), SoundingFormat::WyomingCsv, "boise", None).unwrap();
    // 133 lines = header + 132 levels.
    assert_eq!(s.levels.len(), 132);
    assert_eq!(s.time, Some(UtcInstant::parse("2010-12-09T11:06:00Z").unwrap()));
    assert!((s.latitude_deg - 43.56).abs() < 1e-9 && (s.longitude_deg + 116.21).abs() < 1e-9);
    // First row: 919.0 hPa, 874 gpm, −0.1 °C, wind from 240° at 1.5 m/s:
    // u = −1.5 sin 240° = +1.299, v = −1.5 cos 240° = +0.750 (by hand).
    let l = s.levels[0];
    assert_eq!(l.pressure_pa, Some(91_900.0));
    assert!((l.altitude_m.unwrap() - 874.120).abs() < 1e-3);
    assert!((l.temperature_k.unwrap() - 273.05).abs() < 1e-9);
    let (u, v) = l.wind_m_s.unwrap();
    assert!((u - 1.299_04).abs() < 1e-4 && (v - 0.75).abs() < 1e-9);
    // The top row (7.5 hPa, 32 485 gpm, −56.9 °C) has no wind.
    let top = s.levels[131];
    assert_eq!(top.pressure_pa, Some(750.0));
    assert!(top.wind_m_s.is_none());
    assert_eq!(s.skipped.wind, 1);
    assert_eq!(s.skipped.temperature, 0);
    // The repeated 20 hPa level is dropped from the atmosphere, not read as a pressure inversion.
    assert_eq!(s.atmosphere().unwrap().dropped_levels, 1);
}

#[test]
fn igra2_soundings_rows_and_values() {
    let text = data("igra2-USM00070026-data.txt");
    let s = Sounding::parse(&text, SoundingFormat::Igra2, "igra", None).unwrap();
    // Header: `#USM00070026 2010 06 01 00 2303  158 … 712889 -1567833`.
    assert_eq!(s.station, "USM00070026");
    assert_eq!(s.levels.len(), 158);
    assert!((s.latitude_deg - 71.2889).abs() < 1e-9 && (s.longitude_deg + 156.7833).abs() < 1e-9);
    // `21     0 100980B   12     0B 1000     0    20    51`: 100 980 Pa, 12 gpm, 0.0 °C, 20° at 5.1 m/s.
    let l = s.levels[0];
    assert_eq!(l.pressure_pa, Some(100_980.0));
    assert!((l.altitude_m.unwrap() - 12.0).abs() < 1e-4);
    assert!((l.temperature_k.unwrap() - 273.15).abs() < 1e-9);
    let (u, v) = l.wind_m_s.unwrap();
    assert!((u + 5.1 * 20f64.to_radians().sin()).abs() < 1e-9 && (v + 5.1 * 20f64.to_radians().cos()).abs() < 1e-9);
    // `10    12 100000    90B   -7B  936     9 -9999 -9999`: wind missing, never read as −9999.
    let l = s.levels[1];
    assert!((l.temperature_k.unwrap() - 272.45).abs() < 1e-9);
    assert!(l.wind_m_s.is_none());
    // Wind-only levels (type 3) have no pressure or temperature.
    assert!(s.skipped.pressure > 50 && s.skipped.pressure == s.skipped.temperature);
    // The second and third soundings by time.
    let s2 =
        Sounding::parse(&text, SoundingFormat::Igra2, "igra", Some(UtcInstant::parse("2010-06-01T12:00Z").unwrap()))
            .unwrap();
    assert_eq!(s2.levels.len(), 157);
    // The shipped file ends right after the third header (318 lines = 3 headers + 158 + 157 levels),
    // although that header announces 147 levels: a real truncated sounding, reported as such.
    let s3 =
        Sounding::parse(&text, SoundingFormat::Igra2, "igra", Some(UtcInstant::parse("2010-06-02T00:00Z").unwrap()));
    assert_eq!(s3.unwrap_err().problem, SoundingProblem::Truncated { levels: 147, read: 0 });
    let two_soundings: String = text.lines().take(317).collect::<Vec<_>>().join("\n");
    let none = Sounding::parse(
        &two_soundings,
        SoundingFormat::Igra2,
        "igra",
        Some(UtcInstant::parse("2011-01-01T00:00Z").unwrap()),
    );
    let e = none.unwrap_err();
    assert!(matches!(&e.problem, SoundingProblem::NoSoundingAt { seen, .. } if seen.len() == 2), "{e}");
}

#[test]
fn truncated_and_wrong_format_files_give_clear_errors() {
    let igra = data("igra2-USM00070026-data.txt");
    let cut: String = igra.lines().take(50).collect::<Vec<_>>().join("\n");
    let e = Sounding::parse(&cut, SoundingFormat::Igra2, "cut.txt", None).unwrap_err();
    assert!(matches!(e.problem, SoundingProblem::Truncated { .. }) && e.source_name == "cut.txt", "{e}");
    let csv = data("sounding-boise-2010120911.csv");
    let e = Sounding::parse(&csv, SoundingFormat::Igra2, "boise.csv", None).unwrap_err();
    assert!(matches!(e.problem, SoundingProblem::NotAHeader { line: 1, .. }), "{e}");
    let e = Sounding::parse(&igra, SoundingFormat::WyomingCsv, "igra.txt", None).unwrap_err();
    assert!(matches!(e.problem, SoundingProblem::NoColumn(_)), "{e}");
    let short: String =
        csv.lines().take(5).collect::<Vec<_>>().join("\n") + "\n2010-12-09 11:06:00,-116.2100,43.5600, 850.0";
    let e = Sounding::parse(&short, SoundingFormat::WyomingCsv, "short.csv", None).unwrap_err();
    assert!(matches!(e.problem, SoundingProblem::RowLength { row: 6, .. }), "{e}");
}

#[test]
fn geopotential_conversion_inverts_ussa() {
    for h in [0.0, 874.0, 10_000.0, 32_485.0] {
        assert!((Ussa1976::geopotential_m(geometric_from_geopotential_m(h)) - h).abs() < 1e-6);
    }
    // 10 000 gpm is 10 015.76 m geometric: r0 H/(r0 − H) with r0 = 6 356 766 m (by hand).
    assert!((geometric_from_geopotential_m(10_000.0) - 10_015.756).abs() < 1e-3);
}

#[test]
fn sounding_atmosphere_interpolates_and_blends_continuously() {
    let s = Sounding::parse(&data("sounding-boise-2010120911.csv"), SoundingFormat::WyomingCsv, "boise", None).unwrap();
    let atm = s.atmosphere().unwrap();
    // At a level it returns the level's values.
    let l = s.levels[10];
    let a = atm.at(l.altitude_m.unwrap());
    assert!((a.pressure_pa / l.pressure_pa.unwrap() - 1.0).abs() < 1e-12);
    assert!((a.temperature_k - l.temperature_k.unwrap()).abs() < 1e-9);
    // Midway: the mean temperature and the geometric-mean pressure (linear in T and ln P).
    let (l0, l1) = (s.levels[20], s.levels[21]);
    let zm = 0.5 * (l0.altitude_m.unwrap() + l1.altitude_m.unwrap());
    let m = atm.at(zm);
    assert!((m.temperature_k - 0.5 * (l0.temperature_k.unwrap() + l1.temperature_k.unwrap())).abs() < 1e-9);
    assert!((m.pressure_pa - (l0.pressure_pa.unwrap() * l1.pressure_pa.unwrap()).sqrt()).abs() < 1e-6);
    // The reported gradient is the derivative of P(z) (finite difference), below and above the top.
    for z in [5_000.3, atm.top_m() + 1234.5] {
        let fd = (atm.at(z + 0.5).pressure_pa - atm.at(z - 0.5).pressure_pa) / 1.0;
        assert!((fd / atm.at(z).pressure_gradient_pa_m - 1.0).abs() < 1e-5, "at {z}");
    }
    // Continuous at the top; the standard atmosphere from 5 km above it.
    let top = atm.top_m();
    let (below, above) = (atm.at(top - 1e-6), atm.at(top + 1e-6));
    assert!(
        (below.temperature_k - above.temperature_k).abs() < 1e-5
            && (below.pressure_pa / above.pressure_pa - 1.0).abs() < 1e-8
    );
    let std = Ussa1976::default();
    let far = top + 5_000.0 + 100.0;
    assert!((atm.at(far).temperature_k - std.at(far).temperature_k).abs() < 1e-9);
    assert!((atm.at(far).pressure_pa / std.at(far).pressure_pa - 1.0).abs() < 1e-12);
}

#[test]
fn constant_wind_sounding_drifts_wind_times_time() {
    // A sounding with a 10 m/s wind from 270° (blowing east) at every level: the balloon drifts
    // 10 m/s × flight time eastward (to the geodesic's and the altitude factor's accuracy, 0.5 %).
    let dir = std::env::temp_dir().join(format!("zpb-sounding-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("time,longitude,latitude,pressure_hPa,geopotential height_m,temperature_C,dew point temperature_C,ice point temperature_C,relative humidity_%,humidity wrt ice_%,mixing ratio_g/kg,wind direction_degree,wind speed_m/s\n");
    for k in 0..=40 {
        let h = k as f64 * 1000.0;
        let std = Ussa1976::default().at(geometric_from_geopotential_m(h));
        csv += &format!(
            "2019-08-08 16:00:00,105.0,39.0,{:.3},{h:.0},{:.2},,,,,,270,10.0\n",
            std.pressure_pa / 100.0,
            std.temperature_k - 273.15
        );
    }
    std::fs::write(dir.join("const.csv"), csv).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap();
    v["wind"] = serde_json::json!({"kind": "sounding", "path": "const.csv"});
    v["atmosphere"] = serde_json::json!({"kind": "sounding", "path": "const.csv"});
    let path = dir.join("scenario.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let sc = Scenario::from_path(&path).unwrap();
    let (_, s) = fly(&sc, &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    let expect_km = 10.0 * s.flight_time_s / 1000.0;
    assert!((s.range_km / expect_km - 1.0).abs() < 0.005, "{} km vs {expect_km} km", s.range_km);
    assert!((s.azimuth_deg - 90.0).abs() < 3.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn example_sounding_scenarios_fly() {
    for name in ["boise-sounding", "utqiagvik-igra2"] {
        let sc = Scenario::from_path(format!("{}/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert!(sc.warnings().iter().any(|n| n.message.contains("skipped")), "{:?}", sc.warnings());
        let (_, s) = fly(&sc, &Strategy::None {}).unwrap();
        assert_eq!(s.outcome, FlightOutcome::Landed, "{name}");
    }
}
