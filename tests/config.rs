//! Bad input: every invalid value is rejected with a message that names the field and the allowed
//! range; unknown fields are rejected; nothing panics.

use zpb::{Scenario, Strategy, ZpbError};

fn base_json() -> serde_json::Value {
    serde_json::from_str(zpb::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap()
}

fn set(v: &mut serde_json::Value, path: &str, new: serde_json::Value) {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        cur = cur.get_mut(*p).unwrap_or_else(|| panic!("no {p}"));
    }
    cur[parts[parts.len() - 1]] = new;
}

fn error_for(path: &str, new: serde_json::Value) -> String {
    let mut v = base_json();
    set(&mut v, path, new);
    match Scenario::from_json("test.json", &v.to_string()) {
        Ok(_) => panic!("{path} = {v} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn embedded_scenario_is_the_shipped_file_and_valid() {
    let shipped = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-table1.json")).unwrap();
    assert_eq!(shipped, zpb::config::scenario::EMBEDDED_PAPER_TABLE1);
    let s = Scenario::from_json("paper-table1.json", &shipped).unwrap();
    // Table 1 values arrive where the model reads them.
    assert_eq!(s.setup.system.design_volume_m3, 44_930.5);
    assert!((s.setup.system.payload_mass_kg + s.setup.initial.ballast_mass_kg - 2930.87).abs() < 1e-9);
    assert_eq!(s.setup.initial.helium_mass_kg, 626.5);
}

#[test]
fn non_positive_masses_volume_and_temperatures_are_rejected_by_name() {
    for (path, val, unit) in [
        ("balloon.film_mass_kg", -3.0, "kg"),
        ("balloon.film_mass_kg", 0.0, "kg"),
        ("balloon.design_volume_m3", 0.0, "m³"),
        ("payload.suspended_mass_kg", -1.0, "kg"),
        ("initial.helium_mass_kg", 0.0, "kg"),
        ("initial.gas_temperature_K", -5.0, "K"),
        ("initial.film_temperature_K", 0.0, "K"),
        ("ground.temperature_K", 0.0, "K"),
        ("time_limit_s", 0.0, "s"),
    ] {
        let msg = error_for(path, serde_json::json!(val));
        assert!(msg.contains(path) && msg.contains("must be in") && msg.contains(unit), "{path}: {msg}");
    }
}

#[test]
fn ballast_cannot_exceed_the_suspended_mass() {
    let msg = error_for("payload.ballast_kg", serde_json::json!(3000.0));
    assert!(msg.contains("payload.ballast_kg") && msg.contains("2930.87"), "{msg}");
}

#[test]
fn optics_that_sum_above_one_are_rejected() {
    let msg = error_for("balloon.optics.solar_transmissivity", serde_json::json!(0.7));
    assert!(msg.contains("solar_absorptivity + solar_transmissivity") && msg.contains("at most 1"), "{msg}");
    let msg = error_for("balloon.optics.ir_absorptivity", serde_json::json!(0.9));
    assert!(msg.contains("ir_absorptivity + ir_transmissivity"), "{msg}");
    let msg = error_for("balloon.optics.ir_emissivity", serde_json::json!(1.5));
    assert!(msg.contains("balloon.optics.ir_emissivity") && msg.contains("(0, 1]"), "{msg}");
}

#[test]
fn latitude_outside_the_globe_is_rejected() {
    for lat in [91.0, -95.0, 85.5] {
        let msg = error_for("launch.latitude_deg", serde_json::json!(lat));
        assert!(msg.contains("launch.latitude_deg") && msg.contains("[-85, 85]"), "{msg}");
    }
}

#[test]
fn unparsable_timestamps_are_rejected() {
    for t in ["tomorrow", "2019-08-32T00:00Z", "2019-08-08T16:00"] {
        let msg = error_for("launch.time_utc", serde_json::json!(t));
        assert!(msg.contains("launch.time_utc") && msg.contains(t), "{msg}");
    }
}

#[test]
fn malformed_json_and_unknown_fields_are_rejected() {
    let e = Scenario::from_json("bad.json", "{ \"name\": ").unwrap_err();
    assert!(matches!(e, ZpbError::Json { .. }) && e.to_string().contains("bad.json"), "{e}");
    // Unknown fields at every level, including inside tagged enums.
    for (path, key) in [
        ("", "colour"),
        ("balloon", "mass"),
        ("balloon.optics", "albedo"),
        ("wind", "speed"),
        ("atmosphere", "offset"),
        ("drag", "cd"),
    ] {
        let mut v = base_json();
        let target = if path.is_empty() { &mut v } else { path.split('.').fold(&mut v, |c, p| c.get_mut(p).unwrap()) };
        target[key] = serde_json::json!(1);
        let e = Scenario::from_json("x.json", &v.to_string()).unwrap_err().to_string();
        assert!(e.contains("unknown field") && e.contains(key), "{path}.{key}: {e}");
    }
    // A missing physical parameter is an error, never a silent default.
    let mut v = base_json();
    v["balloon"].as_object_mut().unwrap().remove("film_mass_kg");
    let e = Scenario::from_json("x.json", &v.to_string()).unwrap_err().to_string();
    assert!(e.contains("missing field") && e.contains("film_mass_kg"), "{e}");
}

#[test]
fn wind_tables_must_increase_in_altitude() {
    let msg = error_for("wind", serde_json::json!({"kind": "table", "rows": [[0, 1, 1], [0, 2, 2]]}));
    assert!(msg.contains("wind.rows[1][0]") && msg.contains("increase"), "{msg}");
    let msg = error_for("wind", serde_json::json!({"kind": "table", "rows": [[0, 1, 1]]}));
    assert!(msg.contains("at least 2 rows"), "{msg}");
}

#[test]
fn strategies_are_validated() {
    let ok = Strategy::from_json(
        "s.json",
        r#"{"kind":"paper","float_duration_s":1800,"ballast_drop_altitude_m":10000,"ballast_rate_kg_s":1.0}"#,
    );
    assert!(ok.is_ok());
    let e = Strategy::from_json(
        "s.json",
        r#"{"kind":"paper","float_duration_s":-1,"ballast_drop_altitude_m":10000,"ballast_rate_kg_s":1.0}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("float_duration_s") && e.contains("[0,"), "{e}");
    let e = Strategy::from_json(
        "s.json",
        r#"{"kind":"paper","float_duration_s":1,"ballast_drop_altitude_m":10000,"ballast_rate_kg_s":1.0,"extra":2}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown field"), "{e}");
    let e =
        Strategy::from_json("s.json", r#"{"kind":"timed","valve":[{"open":{"time_s":10}}]}"#).unwrap_err().to_string();
    assert!(e.contains("valve[0]") && e.contains("exactly one of `close` and `duration_s`"), "{e}");
    let e = Strategy::from_json(
        "s.json",
        r#"{"kind":"timed","ballast":[{"start":{"descending_through_m":8000},"rate_kg_s":-2}]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("ballast[0].rate_kg_s"), "{e}");
    let e = Strategy::from_json("s.json", r#"{"kind":"none","colour":"red"}"#).unwrap_err().to_string();
    assert!(e.contains("unknown field `colour`"), "{e}");
    let e = Strategy::from_json("s.json", r#"{"kind":"sideways"}"#).unwrap_err().to_string();
    assert!(e.contains("unknown variant"), "{e}");
    for f in ["none", "paper-mission-a"] {
        let p = format!("{}/strategies/{f}.json", env!("CARGO_MANIFEST_DIR"));
        Strategy::from_path(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
    }
}
