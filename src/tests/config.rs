//! Bad input: every invalid value is rejected with an error that names the field and the value
//! (the CLI tests check that the message also gives the allowed range); unknown fields are
//! rejected; nothing panics.

use crate::error::InputError;
use crate::tests::invalid;
use crate::{Scenario, Strategy, ZpbError};
use std::path::Path;

fn base_json() -> serde_json::Value {
    serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap()
}

fn set(v: &mut serde_json::Value, path: &str, new: serde_json::Value) {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        cur = cur.get_mut(*p).unwrap_or_else(|| panic!("no {p}"));
    }
    cur[parts[parts.len() - 1]] = new;
}

fn error_for(path: &str, new: serde_json::Value) -> ZpbError {
    let mut v = base_json();
    set(&mut v, path, new);
    match Scenario::from_json_at(&v.to_string(), Path::new("test.json")) {
        Ok(_) => panic!("{path} = {v} was accepted"),
        Err(e) => e,
    }
}

/// The field and value an error names, its source being `test.json`.
fn named(e: &ZpbError) -> (&str, &str) {
    match invalid(e) {
        Some(("test.json", field, value)) => (field, value),
        _ => panic!("not a field error of test.json: {e}"),
    }
}

#[test]
fn embedded_scenario_is_the_shipped_file_and_valid() {
    let shipped = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-table1.json")).unwrap();
    assert_eq!(shipped, crate::config::scenario::EMBEDDED_PAPER_TABLE1);
    let s = Scenario::from_json(&shipped).unwrap();
    // Table 1 values arrive where the model reads them.
    assert_eq!(s.setup.system.design_volume_m3, 44_930.5);
    assert!((s.setup.system.payload_mass_kg + s.setup.initial.ballast_mass_kg - 2930.87).abs() < 1e-9);
    assert_eq!(s.setup.initial.helium_mass_kg, 626.5);
}

#[test]
fn non_positive_masses_volume_and_temperatures_are_rejected_by_name() {
    for (path, val, value) in [
        ("balloon.film_mass_kg", -3.0, "-3"),
        ("balloon.film_mass_kg", 0.0, "0"),
        ("balloon.design_volume_m3", 0.0, "0"),
        ("payload.suspended_mass_kg", -1.0, "-1"),
        ("initial.helium_mass_kg", 0.0, "0"),
        ("initial.gas_temperature_K", -5.0, "-5"),
        ("initial.film_temperature_K", 0.0, "0"),
        ("ground.temperature_K", 0.0, "0"),
        ("time_limit_s", 0.0, "0"),
    ] {
        let e = error_for(path, serde_json::json!(val));
        assert!(matches!(e, ZpbError::Invalid { .. }), "{e}");
        assert_eq!(named(&e), (path, value), "{e}");
    }
}

#[test]
fn ballast_cannot_exceed_the_suspended_mass() {
    let e = error_for("payload.ballast_kg", serde_json::json!(3000.0));
    assert_eq!(named(&e), ("payload.ballast_kg", "3000"), "{e}");
    // The bound is the suspended mass.
    assert!(matches!(&e, ZpbError::Invalid { rule, .. } if rule.contains("2930.87")), "{e}");
}

#[test]
fn optics_that_sum_above_one_are_rejected() {
    let e = error_for("balloon.optics.solar_transmissivity", serde_json::json!(0.7));
    assert_eq!(named(&e).0, "balloon.optics.solar_absorptivity + solar_transmissivity", "{e}");
    let e = error_for("balloon.optics.ir_absorptivity", serde_json::json!(0.9));
    assert_eq!(named(&e).0, "balloon.optics.ir_absorptivity + ir_transmissivity", "{e}");
    let e = error_for("balloon.optics.ir_emissivity", serde_json::json!(1.5));
    assert_eq!(named(&e), ("balloon.optics.ir_emissivity", "1.5"), "{e}");
}

#[test]
fn latitude_outside_the_globe_is_rejected() {
    for lat in [91.0, -95.0, 85.5] {
        let e = error_for("launch.latitude_deg", serde_json::json!(lat));
        assert_eq!(named(&e), ("launch.latitude_deg", lat.to_string().as_str()), "{e}");
    }
}

#[test]
fn unparsable_timestamps_are_rejected() {
    for t in ["tomorrow", "2019-08-32T00:00Z", "2019-08-08T16:00"] {
        let e = error_for("launch.time_utc", serde_json::json!(t));
        assert_eq!(named(&e), ("launch.time_utc", format!("\"{t}\"").as_str()), "{e}");
        assert!(
            matches!(&e, ZpbError::Input { source, .. } if matches!(&**source, InputError::Time(p) if p.text == t)),
            "{e}"
        );
    }
}

#[test]
fn malformed_json_and_unknown_fields_are_rejected() {
    let e = Scenario::from_json_at("{ \"name\": ", Path::new("bad.json")).unwrap_err();
    assert!(matches!(&e, ZpbError::Json { path, .. } if path == "bad.json"), "{e}");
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
        // serde's error (no variants of its own to match): its message names the field.
        let e = Scenario::from_json(&v.to_string()).unwrap_err();
        assert!(matches!(e, ZpbError::Json { what: "scenario", .. }), "{e}");
        let e = e.chain();
        assert!(e.contains("unknown field") && e.contains(key), "{path}.{key}: {e}");
    }
    // A missing physical parameter is an error, never a silent default.
    let mut v = base_json();
    v["balloon"].as_object_mut().unwrap().remove("film_mass_kg");
    let e = Scenario::from_json(&v.to_string()).unwrap_err();
    assert!(matches!(e, ZpbError::Json { what: "scenario", .. }), "{e}");
    let e = e.chain();
    assert!(e.contains("missing field") && e.contains("film_mass_kg"), "{e}");
}

#[test]
fn a_perturbation_block_is_validated_and_written_back() {
    // The block `zpb montecarlo --replay RUN --out DIR` writes: read, validated, written back as read.
    let block = serde_json::json!({"drag_scale": 1.1, "wind": {"speed_scale": 0.9, "direction_offset_deg": 5.0,
        "band_m": 2000.0, "bands": [{"speed_scale": 1.05, "direction_offset_deg": -2.0}]}});
    let mut v = base_json();
    v["perturbation"] = block.clone();
    let sc = Scenario::from_value(v).unwrap();
    assert_eq!(sc.to_json()["perturbation"], block);
    assert!(Scenario::embedded_default().to_json().get("perturbation").is_none(), "no block when unperturbed");
    let e = error_for("perturbation", serde_json::json!({"drag_scale": 20.0}));
    assert_eq!(named(&e), ("perturbation.drag_scale", "20"), "{e}");
    let mut bad = block.clone();
    bad["wind"]["bands"][0]["speed_scale"] = serde_json::json!(-1.0);
    let e = error_for("perturbation", bad);
    assert_eq!(named(&e), ("perturbation.wind.bands[0].speed_scale", "-1"), "{e}");
    // Objects only, unknown fields refused.
    for bad in [serde_json::json!([1.1]), serde_json::json!({"drag_scale": 1.1, "lift": 2})] {
        assert!(matches!(error_for("perturbation", bad), ZpbError::Json { what: "scenario", .. }));
    }
}

#[test]
fn wind_tables_must_increase_in_altitude() {
    let e = error_for("wind", serde_json::json!({"kind": "table", "rows": [[0, 1, 1], [0, 2, 2]]}));
    assert_eq!(named(&e), ("wind.rows[1][0] (altitude)", "0"), "{e}");
    let e = error_for("wind", serde_json::json!({"kind": "table", "rows": [[0, 1, 1]]}));
    assert_eq!(named(&e), ("wind.rows", "1"), "{e}");
}

#[test]
fn strategies_are_validated() {
    let ok = Strategy::from_json(
        r#"{"kind":"paper","float_duration_s":1800,"ballast_drop_altitude_m":10000,"ballast_rate_kg_s":1.0}"#,
    );
    assert!(ok.is_ok());
    let field = |json: &str| {
        let e = Strategy::from_json(json).unwrap_err();
        crate::tests::field(&e).to_string()
    };
    let e = field(r#"{"kind":"paper","float_duration_s":-1,"ballast_drop_altitude_m":10000,"ballast_rate_kg_s":1.0}"#);
    assert_eq!(e, "float_duration_s");
    assert_eq!(field(r#"{"kind":"timed","valve":[{"open":{"time_s":10}}]}"#), "valve[0]");
    let e = field(r#"{"kind":"timed","ballast":[{"start":{"descending_through_m":8000},"rate_kg_s":-2}]}"#);
    assert_eq!(e, "ballast[0].rate_kg_s");
    // serde's errors (unknown field, unknown kind): a `Json` error whose message names them.
    for (json, words) in [
        (
            r#"{"kind":"paper","float_duration_s":1,"ballast_drop_altitude_m":10000,"ballast_rate_kg_s":1.0,"extra":2}"#,
            "unknown field",
        ),
        (r#"{"kind":"none","colour":"red"}"#, "unknown field `colour`"),
        (r#"{"kind":"sideways"}"#, "unknown variant"),
    ] {
        let e = Strategy::from_json(json).unwrap_err();
        assert!(matches!(e, ZpbError::Json { what: "strategy", .. }) && e.chain().contains(words), "{e}");
    }
    for f in ["none", "paper-mission-a"] {
        let p = format!("{}/strategies/{f}.json", env!("CARGO_MANIFEST_DIR"));
        Strategy::from_path(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
    }
}

#[test]
fn a_flight_computers_model_is_validated_as_a_scenario_one_level_deep() {
    // `perturbation.flight_computer` holds a whole scenario, read and validated as one; its errors
    // name their fields under it.
    let mut model = base_json();
    model["initial"]["helium_mass_kg"] = serde_json::json!(600.0);
    model["perturbation"] = serde_json::json!({"drag_scale": 1.2});
    let mut v = base_json();
    v["perturbation"] = serde_json::json!({ "flight_computer": model.clone() });
    let sc = Scenario::from_value(v).unwrap();
    let onboard = sc.setup.flight_computer_model.as_deref().unwrap();
    assert_eq!((onboard.initial.helium_mass_kg, onboard.scales.drag), (600.0, 1.2));
    assert_eq!(sc.setup.onboard_model().initial.helium_mass_kg, 600.0);
    assert_eq!(sc.helium_mass_kg(), 626.5, "the truth keeps its own fill");
    assert_eq!(sc.to_json()["perturbation"]["flight_computer"], model);
    let mut bad = model.clone();
    bad["initial"]["helium_mass_kg"] = serde_json::json!(-1.0);
    let e = error_for("perturbation", serde_json::json!({ "flight_computer": bad }));
    assert_eq!(named(&e), ("perturbation.flight_computer.initial.helium_mass_kg", "-1"), "{e}");
    // No model inside the model.
    let mut deeper = model.clone();
    deeper["perturbation"]["flight_computer"] = base_json();
    let e = error_for("perturbation", serde_json::json!({ "flight_computer": deeper }));
    assert_eq!(named(&e).0, "perturbation.flight_computer.perturbation.flight_computer", "{e}");
    // Objects only, unknown fields refused.
    let mut unknown = model.clone();
    unknown["balloon"]["colour"] = serde_json::json!("red");
    for bad in [unknown, serde_json::json!([1.0])] {
        let e = error_for("perturbation", serde_json::json!({ "flight_computer": bad }));
        assert!(matches!(e, ZpbError::Json { what: "scenario", .. }), "{e}");
    }
}

#[test]
fn a_flight_computers_model_shares_the_forecast_read_only_for_the_same_flight() {
    // The model of a GFS scenario names the same files: for the same launch it flies the field
    // already read (one decode); launched outside the grid it is checked afresh and refused.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(dir.join("gfs-2011-01-15.json")).unwrap();
    let outer: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut v = outer.clone();
    v["perturbation"] = serde_json::json!({ "flight_computer": outer.clone() });
    let sc = Scenario::from_value_in(v.clone(), "test.json", &dir).unwrap();
    let (crate::environment::Wind::Gfs(truth), crate::environment::Wind::Gfs(model)) =
        (&sc.setup.environment.wind, &sc.setup.flight_computer_model.as_deref().unwrap().environment.wind)
    else {
        panic!("GFS winds")
    };
    assert!(std::sync::Arc::ptr_eq(truth, model), "the model reads the files again");
    // Launched elsewhere, it reads the files itself; asked to stay within the forecast's valid
    // times (one forecast time, so no flight does), it is checked as a scenario of its own.
    v["perturbation"]["flight_computer"]["launch"]["latitude_deg"] = serde_json::json!(40.5);
    let sc = Scenario::from_value_in(v.clone(), "test.json", &dir).unwrap();
    let model = &sc.setup.flight_computer_model.as_deref().unwrap().environment.wind;
    assert!(matches!(model, crate::environment::Wind::Gfs(m) if !std::sync::Arc::ptr_eq(truth, m)));
    v["perturbation"]["flight_computer"]["launch"]["latitude_deg"] = serde_json::json!(40.0);
    for source in ["atmosphere", "wind"] {
        v["perturbation"]["flight_computer"][source]["outside_time"] = serde_json::json!("error");
    }
    let e = Scenario::from_value_in(v, "test.json", &dir).unwrap_err();
    assert_eq!(named(&e), ("perturbation.flight_computer.atmosphere.outside_time", "error"), "{e}");
}
