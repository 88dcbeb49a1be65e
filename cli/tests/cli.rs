//! The `zpb` binary end to end: output contracts, files, and errors with non-zero exits.

mod common;
use common::zpb;

const SUMMARY_FIELDS: [&str; 21] = [
    "outcome",
    "flight_time_s",
    "float_reached_s",
    "max_altitude_m",
    "max_ascent_speed_m_s",
    "landing_speed_m_s",
    "helium_initial_kg",
    "helium_vented_kg",
    "helium_valved_kg",
    "ballast_dropped_kg",
    "min_gas_minus_air_K",
    "max_gas_minus_air_K",
    "ascent_time_s",
    "descent_time_s",
    "landing_lat_deg",
    "landing_lon_deg",
    "range_km",
    "azimuth_deg",
    "max_distance_km",
    "message",
    "launch_free_lift_kg",
];

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("zpb-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn simulate_json_is_one_object_with_every_field() {
    let out = zpb(&["simulate", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "exactly one line of JSON");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for f in SUMMARY_FIELDS {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert_eq!(v["outcome"], "landed");
    assert!(v["landing_speed_m_s"].as_f64().unwrap() > 0.0);
    // The same scenario and the uncontrolled strategy from files give the same object, except for
    // the echo of the inputs, which names the files.
    let again = zpb(&["simulate", "scenarios/paper-table1.json", "--strategy", "strategies/none.json", "--json"]);
    let mut again: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(again["inputs"]["scenario_path"], "scenarios/paper-table1.json");
    assert_eq!(again["inputs"]["strategy_path"], "strategies/none.json");
    assert_eq!(v["inputs"]["strategy_path"], serde_json::Value::Null);
    assert_eq!(v["inputs"]["strategy_kind"], again["inputs"]["strategy_kind"]);
    let mut v = v;
    v.as_object_mut().unwrap().remove("inputs");
    again.as_object_mut().unwrap().remove("inputs");
    assert_eq!(again, v);
}

#[test]
fn simulate_without_arguments_prints_a_readable_summary() {
    let out = zpb(&["simulate"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for word in ["outcome", "landed", "helium", "landing", "azimuth"] {
        assert!(text.contains(word), "{word} missing from:\n{text}");
    }
}

#[test]
fn out_dir_gets_summary_trajectory_and_geojson() {
    let dir = temp_dir("out");
    let out =
        zpb(&["simulate", "--strategy", "strategies/paper-mission-a.json", "--out", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary, serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap());
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "time_s",
        "altitude_m",
        "vertical_speed_m_s",
        "latitude_deg",
        "longitude_deg",
        "film_temperature_K",
        "gas_temperature_K",
        "air_temperature_K",
        "helium_mass_kg",
        "ballast_mass_kg",
        "volume_m3",
        "duct_flow_kg_s",
        "valve_flow_kg_s",
        "solar_elevation_deg",
        "drag_coefficient",
    ] {
        assert!(header.contains(&col), "no column {col}");
    }
    // time_utc is launch + time_s: the embedded scenario launches at 2019-08-08T16:00:00Z (paper
    // Table 1), so the sample at 10 s is 16:00:10Z, and the last row is the summary's end.
    let utc_col = header.iter().position(|c| *c == "time_utc").expect("a time_utc column");
    let lines: Vec<&str> = lines.collect();
    let utc: Vec<&str> = lines.iter().map(|l| l.split(',').nth(utc_col).unwrap()).collect();
    assert_eq!(&utc[..2], ["2019-08-08T16:00:00Z", "2019-08-08T16:00:10Z"]);
    assert_eq!(utc.last().copied(), summary["final_utc"].as_str());
    assert_eq!(summary["launch_utc"], "2019-08-08T16:00:00Z");
    assert_eq!(summary["landing_utc"], summary["final_utc"]);
    assert_eq!(summary["schema_version"], 1);
    assert_eq!(summary["zpb_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(summary["inputs"]["strategy_path"], "strategies/paper-mission-a.json");
    assert_eq!(summary["inputs"]["strategy_kind"], "paper");
    assert_eq!(summary["inputs"]["wind"], "paper_fit");
    // The drag coefficient is empty where the balloon is (nearly) at rest (launch): read as 0 here.
    let rows: Vec<Vec<f64>> = lines
        .iter()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != utc_col)
                .map(|(_, c)| if c.is_empty() { 0.0 } else { c.parse::<f64>().unwrap() })
                .collect()
        })
        .collect();
    let flight_time = summary["flight_time_s"].as_f64().unwrap();
    assert!(rows.len() as f64 <= flight_time / 10.0 + 2.0, "{} rows for {flight_time} s", rows.len());
    assert!(rows.iter().all(|r| r.len() == header.len() - 1 && r.iter().all(|x| x.is_finite())));
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]));
    // The valve was used and ballast dropped in this strategy; the CSV shows both.
    assert!(rows.iter().any(|r| r[12] < 0.0) && rows.iter().any(|r| r[13] < 0.0));
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trajectory.geojson")).unwrap()).unwrap();
    let feats = gj["features"].as_array().unwrap();
    assert_eq!(feats[0]["geometry"]["type"], "LineString");
    assert_eq!(feats[1]["geometry"]["type"], "Point");
    assert_eq!(feats[2]["geometry"]["type"], "Point");
    // Leaflet is embedded in map.html: its BSD 2-Clause licence must come with it, word for word.
    let page = std::fs::read_to_string(dir.join("map.html")).unwrap();
    let licence = std::fs::read_to_string(std::path::Path::new(common::ROOT).join("vendor/leaflet/LICENSE")).unwrap();
    assert!(licence.contains("Redistributions in binary form must reproduce the above copyright notice"));
    assert!(page.contains(&licence), "map.html lacks Leaflet's licence");
    let _ = std::fs::remove_dir_all(&dir);
}

fn assert_clean_error(out: &std::process::Output, needles: &[&str]) {
    assert!(!out.status.success(), "should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    assert!(out.stdout.is_empty(), "nothing on stdout on error");
}

#[test]
fn bad_input_exits_non_zero_with_a_named_field() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let base: serde_json::Value = serde_json::from_str(zpb::EMBEDDED_PAPER_TABLE1).unwrap();
    let write = |name: &str, v: &serde_json::Value| {
        let p = dir.join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let mut v = base.clone();
    v["balloon"]["film_mass_kg"] = serde_json::json!(-487.0);
    assert_clean_error(
        &zpb(&["simulate", &write("neg.json", &v), "--json"]),
        &["balloon.film_mass_kg", "-487", "(0, 100000]"],
    );
    let mut v = base.clone();
    v["launch"]["latitude_deg"] = serde_json::json!(123.0);
    assert_clean_error(&zpb(&["simulate", &write("lat.json", &v)]), &["launch.latitude_deg", "123"]);
    let mut v = base.clone();
    v["balloon"]["optics"]["solar_absorptivity"] = serde_json::json!(0.5);
    assert_clean_error(
        &zpb(&["simulate", &write("optics.json", &v)]),
        &["solar_absorptivity + solar_transmissivity", "at most 1"],
    );
    let mut v = base.clone();
    v["launch"]["time_utc"] = serde_json::json!("8 August 2019");
    assert_clean_error(&zpb(&["simulate", &write("time.json", &v)]), &["launch.time_utc", "RFC 3339"]);
    let mut v = base.clone();
    v["ballast"] = serde_json::json!(3);
    assert_clean_error(&zpb(&["simulate", &write("unknown.json", &v)]), &["unknown field `ballast`"]);
    std::fs::write(dir.join("broken.json"), "{ \"name\": \"x\", ").unwrap();
    assert_clean_error(
        &zpb(&["simulate", dir.join("broken.json").to_str().unwrap()]),
        &["broken.json", "not a valid scenario file"],
    );
    assert_clean_error(&zpb(&["simulate", "no/such/file.json"]), &["no/such/file.json"]);
    assert_clean_error(&zpb(&["simulate", "--strategy", "no/such/strategy.json"]), &["no/such/strategy.json"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_lift_is_an_outcome_not_an_error() {
    let dir = temp_dir("nolift");
    std::fs::create_dir_all(&dir).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(zpb::EMBEDDED_PAPER_TABLE1).unwrap();
    v["initial"]["helium_mass_kg"] = serde_json::json!(300.0);
    let p = dir.join("heavy.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let out = zpb(&["simulate", p.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["outcome"], "no_lift");
    assert!(s["launch_free_lift_kg"].as_f64().unwrap() < 0.0);
    assert!(s["message"].as_str().unwrap().contains("free lift"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ballast_rate_answers_the_calibrated_mission_a() {
    // The valve was calibrated once so that this returns the paper's 1.023 kg/s (Table 2, Mission A).
    let out = zpb(&["ballast-rate", "--drop-altitude", "10000", "--float-min", "30", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for f in [
        "drop_altitude_m",
        "float_min",
        "rate_kg_s",
        "landing_speed_m_s",
        "ballast_used_kg",
        "range_km",
        "flight_time_s",
        "outcome",
    ] {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert!((v["rate_kg_s"].as_f64().unwrap() - 1.023).abs() < 0.002, "{}", v["rate_kg_s"]);
    assert_eq!(v["outcome"], "landed");
    assert!(v["landing_speed_m_s"].as_f64().unwrap() < 1.0);
    assert!(v["flight_time_s"].as_f64().unwrap() < 3.0 * 3600.0);
    assert_clean_error(
        &zpb(&["ballast-rate", "--drop-altitude", "25000"]),
        &["drop_altitude_m", "25000", "below the float altitude"],
    );
}

#[test]
fn plan_writes_a_strategy_that_simulate_reproduces() {
    let dir = temp_dir("plan");
    let out = zpb(&["plan", "strategies/mission-a.json", "--json", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // No progress when stderr is not a terminal: only the warnings the plan rests on (the paper's
    // flat ground), the lines of its `warnings` list.
    let err = String::from_utf8_lossy(&out.stderr);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(err.lines().count(), v["warnings"].as_array().unwrap().len(), "{err}");
    assert!(err.lines().all(|l| l.starts_with("warning: ") || l.starts_with("note: ")), "{err}");
    assert_eq!(v["warnings"][0]["code"], "ground_assumed_flat");
    for f in ["strategy", "summary", "requirements", "feasible", "iterations", "evaluations"] {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert_eq!(v["feasible"], true);
    for r in v["requirements"].as_array().unwrap() {
        for k in ["name", "limit", "value", "margin", "satisfied"] {
            assert!(r.get(k).is_some(), "requirement without {k}");
        }
    }
    let again = zpb(&[
        "simulate",
        dir.join("scenario.json").to_str().unwrap(),
        "--strategy",
        dir.join("strategy.json").to_str().unwrap(),
        "--json",
    ]);
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(written, v["summary"]);
    assert_eq!(v["summary"]["inputs"]["mission_path"], "strategies/mission-a.json");
    // The flight is reproduced exactly; only the echo of the inputs names other files.
    let mut again: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(again["inputs"]["strategy_path"], dir.join("strategy.json").to_str().unwrap());
    let mut planned = v["summary"].clone();
    again.as_object_mut().unwrap().remove("inputs");
    planned.as_object_mut().unwrap().remove("inputs");
    assert_eq!(again, planned);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn weather_shows_the_profile_in_three_formats() {
    let md = zpb(&["weather", "scenarios/data/sounding-boise-2010120911.csv"]);
    assert!(md.status.success(), "{}", String::from_utf8_lossy(&md.stderr));
    let text = String::from_utf8(md.stdout).unwrap();
    assert!(text
        .contains("| altitude (m) | pressure (Pa) | temperature (K) | u (m/s) | v (m/s) | speed (m/s) | from (°) |"));
    // First level of the file: 874 gpm (874.1 m), 919 hPa, −0.1 °C, 240° at 1.5 m/s.
    assert!(text.contains("| 874.1 | 91900.0 | 273.05 | 1.30 | 0.75 | 1.50 | 240.0 |"), "{text}");
    assert!(String::from_utf8_lossy(&md.stderr).contains("1 wind"));
    let csv = zpb(&[
        "weather",
        "scenarios/data/igra2-USM00070026-data.txt",
        "--time",
        "2010-06-01T12:00Z",
        "--format",
        "csv",
    ]);
    assert!(csv.status.success());
    let csv = String::from_utf8(csv.stdout).unwrap();
    assert!(
        csv.starts_with(
            "altitude_m,pressure_Pa,temperature_K,u_m_s,v_m_s,speed_m_s,direction_from_deg\n12.0,100840.0,271.45,"
        ),
        "{csv}"
    );
    let json = zpb(&["weather", "scenarios/data/igra2-USM00070026-data.txt", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["station"], "USM00070026");
    assert!((v["rows"][0]["altitude_m"].as_f64().unwrap() - 12.0).abs() < 1e-3);
    assert_clean_error(&zpb(&["weather", "scenarios/paper-table1.json"]), &["not a sounding"]);
    assert_clean_error(
        &zpb(&["weather", "scenarios/data/igra2-USM00070026-data.txt", "--time", "2011-01-01T00:00Z"]),
        &["2011-01-01"],
    );
}

#[test]
fn montecarlo_reports_and_replays() {
    let dir = temp_dir("mc");
    let out = zpb(&[
        "montecarlo",
        "strategies/mission-a.json",
        "--runs",
        "20",
        "--seed",
        "3",
        "--strategy",
        "strategies/paper-mission-a.json",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.lines().all(|l| l.starts_with("note: ") || l.starts_with("warning: ")),
        "no progress when piped: {err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Every line on stderr is one of the report's warnings (the paper's flat ground among them).
    let warnings = v["warnings"].as_array().unwrap();
    assert_eq!(err.lines().count(), warnings.len());
    assert!(warnings.iter().any(|w| w["code"] == "ground_assumed_flat"), "{warnings:?}");
    for f in [
        "footprint",
        "probability_inside_airspace",
        "landing_speed_m_s",
        "flight_time_s",
        "ballast_left_kg",
        "worst_runs",
        "outcomes",
        "seed",
    ] {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert_eq!(v["runs"], 20);
    for f in ["montecarlo.json", "landings.csv", "landings.geojson"] {
        assert!(dir.join(f).exists(), "{f} not written");
    }
    // Each run's landing UTC is its launch plus its flight time (the columns of the same row).
    let csv = std::fs::read_to_string(dir.join("landings.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|c| *c == name).unwrap();
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        if cells[col("outcome")] != "landed" {
            continue;
        }
        let secs = |c: &str| zpb::UtcInstant::parse(c).unwrap().unix_seconds();
        let flown = secs(cells[col("landing_utc")]) - secs(cells[col("launch_utc")]);
        let t: f64 = cells[col("flight_time_s")].parse().unwrap();
        assert!((flown - t).abs() <= 1.0, "{line}");
    }
    // The worst run replays alone with the same landing speed.
    let worst = &v["worst_runs"][0];
    let k = worst["run"].as_u64().unwrap().to_string();
    let replay = zpb(&[
        "montecarlo",
        "strategies/mission-a.json",
        "--seed",
        "3",
        "--strategy",
        "strategies/paper-mission-a.json",
        "--replay",
        &k,
        "--json",
    ]);
    let s: serde_json::Value = serde_json::from_slice(&replay.stdout).unwrap();
    assert_eq!(s["landing_speed_m_s"], worst["landing_speed_m_s"]);
    assert_clean_error(&zpb(&["montecarlo", "strategies/mission-a.json", "--runs", "0"]), &["--runs"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn model_variants_through_the_cli() {
    // A shipped variant flies; a bad model value names the field and the allowed values.
    let out = zpb(&["simulate", "scenarios/variants/sphere-drag.json", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = zpb(&["simulate", "scenarios/variants/sphere-drag.json"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("model form  drag on the equal-volume sphere"));
    let dir = temp_dir("badmodel");
    std::fs::create_dir_all(&dir).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(zpb::EMBEDDED_PAPER_TABLE1).unwrap();
    v["model"] = serde_json::json!({"convection_area": "inside"});
    let p = dir.join("model.json");
    std::fs::write(&p, v.to_string()).unwrap();
    assert_clean_error(
        &zpb(&["simulate", p.to_str().unwrap()]),
        &["model.json", "model.convection_area", "\"effective\", \"surface\""],
    );
    // Monte Carlo with variants: per-variant statistics, the variant column, and the replay names it.
    let out = zpb(&[
        "montecarlo",
        "strategies/mission-a-model-form.json",
        "--runs",
        "8",
        "--strategy",
        "strategies/paper-mission-a.json",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let by = r["by_variant"].as_array().unwrap();
    assert_eq!(by.len(), 4);
    assert_eq!(by.iter().map(|b| b["runs"].as_u64().unwrap()).sum::<u64>(), 8);
    let csv = std::fs::read_to_string(dir.join("landings.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",variant"), "{csv}");
    let w = &r["worst_runs"][0];
    let replay = zpb(&[
        "montecarlo",
        "strategies/mission-a-model-form.json",
        "--strategy",
        "strategies/paper-mission-a.json",
        "--replay",
        &w["run"].to_string(),
    ]);
    let text = String::from_utf8_lossy(&replay.stdout);
    assert!(text.contains(&format!("model variant {}", w["variant"].as_str().unwrap())), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn robust_plan_json_carries_the_validation_and_the_monte_carlo_reproduces_it() {
    let dir = temp_dir("robust-plan");
    // The shipped mission with 16 planner samples (its 299 are slow in a debug build).
    let mut j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{}/strategies/mission-a-robust.json", common::ROOT)).unwrap(),
    )
    .unwrap();
    j["scenario"] = format!("{}/scenarios/paper-table1-recovery.json", common::ROOT).into();
    j["robust"]["samples"] = 16.into();
    let mission = dir.join("mission-a-robust-16.json");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&mission, j.to_string()).unwrap();
    let mission = mission.to_str().unwrap();
    let out = zpb(&["plan", mission, "--json", "--out", dir.join("plan").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let val = &v["validation"];
    for f in ["runs", "seed", "success_probability", "ci95", "p_reascent", "p_inside_airspace", "landing_speed_m_s"] {
        assert!(!val[f].is_null(), "validation without {f}");
    }
    assert!(val["runs"].as_u64().unwrap() >= 1000);
    for p in ["p5", "p50", "p95"] {
        assert!(val["landing_speed_m_s"][p].is_f64());
    }
    assert_eq!(v["strategy"]["kind"], "closed_loop");
    // feasible is the validation's verdict.
    let target = val["chance"]["required_success_probability"].as_f64().unwrap();
    assert_eq!(v["feasible"].as_bool().unwrap(), val["chance"]["satisfied"].as_bool().unwrap());
    assert!(!v["feasible"].as_bool().unwrap() || val["success_probability"].as_f64().unwrap() >= target);
    let seed = val["seed"].to_string();
    let runs = val["runs"].to_string();
    let mc = zpb(&[
        "montecarlo",
        mission,
        "--strategy",
        dir.join("plan/strategy.json").to_str().unwrap(),
        "--runs",
        &runs,
        "--seed",
        &seed,
        "--json",
        "--quiet",
    ]);
    assert!(mc.status.success(), "{}", String::from_utf8_lossy(&mc.stderr));
    let m: serde_json::Value = serde_json::from_slice(&mc.stdout).unwrap();
    assert_eq!(m["chance"], val["chance"]);
    assert_eq!(m["probability_inside_airspace"], val["p_inside_airspace"]);
    // 16 samples cannot see the 1 % re-ascent allowance: the plan says so.
    assert!(v["warnings"].as_array().unwrap().iter().any(|w| w["code"] == "few_planner_samples"), "{}", v["warnings"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_robust_plan_writes_its_law_start_into_the_strategy_and_simulate_confirms_it_lands_in_time() {
    // Mission A robust without dispersions or sensor noise (every sample and every validation run is
    // the nominal flight), only the law start free in [6, 7.2] km (bounds that exclude the
    // controller's own 10 km), and a flight-time limit of 8300 s. Known answer, flown here with
    // `zpb simulate` and not by the planner: the controller as written (law from 10 km) lands after
    // 8340 s, too late; a law that starts lower lets the balloon fall faster below 10 km and lands in
    // time (6 km: 8269 s, 7 km: 8280 s, measured with `zpb simulate`). The plan must write a start
    // within its bounds into its strategy, and that strategy, flown alone, must land within 8300 s and
    // under 3 m/s, as its validation says.
    let dir = temp_dir("law-start");
    std::fs::create_dir_all(&dir).unwrap();
    let mut j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{}/strategies/mission-a-robust.json", common::ROOT)).unwrap(),
    )
    .unwrap();
    j["scenario"] = format!("{}/scenarios/paper-table1-recovery.json", common::ROOT).into();
    j["dispersions"] = serde_json::json!({
        "helium_mass_sd_kg": 0.0, "launch_delay_sd_s": 0.0, "wind_speed_scale_sd": 0.0,
        "wind_direction_sd_deg": 0.0, "wind_band_speed_sd": 0.0, "wind_band_direction_sd_deg": 0.0,
        "drag_scale_sd": 0.0, "solar_absorptivity_sd": 0.0, "ir_emissivity_sd": 0.0,
        "valve_coefficient_sd": 0.0, "ballast_rate_sd": 0.0
    });
    j["requirements"]["max_flight_time_s"] = 8300.0.into();
    let rb = &mut j["robust"];
    rb["controller"]["sensing"]["vertical_speed_noise_m_s"] = 0.0.into();
    rb["controller"]["sensing"]["altitude_noise_m"] = 0.0.into();
    rb["samples"] = 4.into();
    rb["validation"]["runs"] = 100.into();
    rb["free"] = serde_json::json!({
        "kp_kg_s_per_m_s": {"fixed": 0.5}, "ki_kg_s_per_m": {"fixed": 0.0}, "dead_band_m_s": {"fixed": 0.1},
        "touchdown_speed_m_s": {"fixed": 2.0}, "reference_scale": {"fixed": 1.0},
        "law_start_altitude_m": {"free": [6000.0, 7200.0]}
    });
    let mut written = j["robust"]["controller"].clone();
    written["kind"] = "closed_loop".into();
    let written_path = dir.join("written.json");
    std::fs::write(&written_path, written.to_string()).unwrap();
    let mission = dir.join("law-start.json");
    std::fs::write(&mission, j.to_string()).unwrap();
    let fly = |strategy: &std::path::Path| -> serde_json::Value {
        let out = zpb(&[
            "simulate",
            "scenarios/paper-table1-recovery.json",
            "--strategy",
            strategy.to_str().unwrap(),
            "--json",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let late = fly(&written_path);
    assert!(late["flight_time_s"].as_f64().unwrap() > 8300.0, "the controller as written must land late: {late}");

    let out =
        zpb(&["plan", mission.to_str().unwrap(), "--json", "--quiet", "--out", dir.join("plan").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let z = v["strategy"]["ballast_start"]["descending_through_m"].as_f64().unwrap();
    assert!((6000.0..=7200.0).contains(&z), "law start {z} m");
    assert_eq!(v["feasible"], true, "{}", v["binding"]);
    assert_eq!(v["validation"]["success_probability"], 1.0);
    let flown = fly(&dir.join("plan/strategy.json"));
    assert_eq!(flown["outcome"], "landed");
    assert!(flown["flight_time_s"].as_f64().unwrap() <= 8300.0, "{flown}");
    assert!(flown["landing_speed_m_s"].as_f64().unwrap() <= 3.0, "{flown}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A mission on the GFS example (it lands in the Yellow Sea) with the water requirements of issue 20:
/// `landing_surface: land` and `max_water_probability`.
fn water_mission(dir: &std::path::Path, scenario: &str) -> String {
    let text = serde_json::json!({
        "name": "water-test",
        "scenario": format!("{}/scenarios/{scenario}", common::ROOT),
        "requirements": {
            "min_float_s": 0, "max_landing_speed_m_s": 50.0, "ballast_kg": 100.0, "max_flight_time_s": 200000.0,
            "airspace": {"kind": "circle", "center_lat_deg": 36.0, "center_lon_deg": 118.0, "radius_km": 3000.0},
            "landing_surface": "land", "max_water_probability": 0.25
        },
        "decisions": {
            "valve_open_after_float_s": {"fixed": 3600.0}, "valve_close": {"altitude_m": {"fixed": 6000.0}},
            "ballast_drop_altitude_m": {"fixed": 6000.0}, "ballast_rate": {"constant": {"fixed": 0.1}}
        },
        "objective": {"drift_weight_per_km": 0.0, "landing_speed_weight": 0.0, "drift_from": "launch"}
    });
    let path = dir.join(format!("mission-{scenario}"));
    std::fs::write(&path, text.to_string()).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn water_landings_miss_the_land_and_water_probability_requirements() {
    // The GFS example comes down in the Yellow Sea (Natural Earth: water): the per-flight requirement
    // `landing_on_land` is missed by each run that lands in water, and their share exceeds the 0.25
    // allowed. Its count must be the report's own P(water).
    let dir = std::env::temp_dir().join(format!("zpb-water-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let m = water_mission(&dir, "gfs-2011-01-15.json");
    let out = zpb(&["montecarlo", &m, "--strategy", "strategies/none.json", "--runs", "8", "--json", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The default dispersions scatter the landings over 1000 km: most in the sea, some ashore (6 of
    // 8). Every other requirement is loose, so exactly the runs ashore are feasible.
    let p_water = v["probability_water_landing"].as_f64().unwrap();
    assert!(p_water >= 0.5, "{p_water}");
    assert_eq!(v["probability_feasible"].as_f64().unwrap(), 1.0 - p_water);
    let w = &v["water_landing"];
    assert_eq!(
        (w["probability"].as_f64(), w["required"].as_f64(), w["satisfied"].as_bool()),
        (Some(p_water), Some(0.25), Some(false))
    );
    for r in v["worst_runs"].as_array().unwrap() {
        assert_eq!(r["feasible"].as_bool(), Some(r["landing_surface"] == "land"), "{r}");
    }
    // The paper's baseline lands inland (39 N, 102 E): the same requirements hold there.
    let m = water_mission(&dir, "paper-table1.json");
    let out = zpb(&["montecarlo", &m, "--strategy", "strategies/none.json", "--runs", "8", "--json", "--quiet"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["probability_water_landing"], 0.0);
    assert_eq!(v["water_landing"]["satisfied"], true);
    // Out of range: named with its range.
    let text = std::fs::read_to_string(&m).unwrap().replace("0.25", "1.5");
    std::fs::write(&m, text).unwrap();
    let out = zpb(&["montecarlo", &m, "--runs", "8"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("requirements.max_water_probability") && err.contains("1.5"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_water_landing_is_reported_and_warned_about() {
    // The GFS example lands in the Yellow Sea (issue 13) with the forecast as its ground source, at sea
    // level (issue 20's done-when: the sea's surface is 0 m above mean sea level, though the forecast's
    // 2.5° grid blends the Shandong coast into +5.7 m there); the paper baseline inland (39 N 102 E) on
    // its flat ground.
    let out = zpb(&["simulate", "scenarios/gfs-2011-01-15.json", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["landing_surface"], "water");
    assert_eq!(v["ground"]["source"], "gfs_orography");
    assert_eq!(v["ground"]["height_m"], 0.0);
    assert!(v["final_altitude_m"].as_f64().unwrap().abs() < 1e-3, "{}", v["final_altitude_m"]);
    let codes: Vec<&str> = v["warnings"].as_array().unwrap().iter().map(|w| w["code"].as_str().unwrap()).collect();
    assert!(codes.contains(&"water_landing") && codes.contains(&"outside_weather_time"), "{codes:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: the landing point") && err.contains("is in the sea"), "{err}");
    assert_eq!(err.lines().count(), codes.len(), "stderr prints the list, once: {err}");
    let out = zpb(&["simulate", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["landing_surface"], "land");
    assert_eq!(v["ground"]["source"], "flat");
    assert_eq!(v["warnings"][0]["code"], "ground_assumed_flat");
    assert!(!String::from_utf8_lossy(&out.stderr).contains("in the sea"));
    let text = String::from_utf8_lossy(&zpb(&["simulate"]).stdout).to_string();
    assert!(text.contains("(land, ground 0 m)"), "{text}");
}

#[test]
fn sweep_out_maps_every_landing_with_its_case_and_time() {
    let dir = temp_dir("sweep-landings");
    let out = zpb(&["table", "helium", "--masses", "626,726", "--format", "json", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("landings.geojson")).unwrap()).unwrap();
    let feats = gj["features"].as_array().unwrap();
    // The launch (39 N 105 E, paper Table 1) and one point per case, at the table's landing point.
    assert_eq!(feats.len(), 3);
    assert_eq!(feats[0]["geometry"]["coordinates"], serde_json::json!([105.0, 39.0]));
    for (f, row) in feats[1..].iter().zip(t["rows"].as_array().unwrap()) {
        assert_eq!(f["properties"]["landing_utc"], row["landing_utc"]);
        let lat = f["geometry"]["coordinates"][1].as_f64().unwrap();
        assert!((lat - row["landing_lat_deg"].as_f64().unwrap()).abs() < 1e-6);
    }
    assert_eq!(feats[1]["properties"]["case"], "helium 626 kg");
    let kml = std::fs::read_to_string(dir.join("landings.kml")).unwrap();
    assert!(kml.contains("<name>helium 726 kg</name>"), "{kml}");
    let when = format!("<TimeStamp><when>{}</when></TimeStamp>", t["rows"][1]["landing_utc"].as_str().unwrap());
    assert!(kml.contains(&when), "{kml}");
    let licence = std::fs::read_to_string(std::path::Path::new(common::ROOT).join("vendor/leaflet/LICENSE")).unwrap();
    assert!(std::fs::read_to_string(dir.join("landings.html")).unwrap().contains(&licence));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn brief_writes_a_briefing_and_its_json_with_the_same_numbers() {
    let dir = temp_dir("brief");
    let out = zpb(&[
        "brief",
        "strategies/mission-a.json",
        "--times",
        "2019-08-08T16:00:00Z,2019-08-08T18:00:00Z",
        "--runs",
        "20",
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("briefing.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(dir.join("briefing.html")).unwrap();
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["launch_window"].as_array().unwrap().len(), 2);
    assert_eq!(v["montecarlo"]["runs"], 20);
    // The cluster shares add up to one; P(…) are probabilities.
    let shares: f64 =
        v["montecarlo"]["clusters"].as_array().unwrap().iter().map(|c| c["probability"].as_f64().unwrap()).sum();
    assert!((shares - 1.0).abs() < 1e-9, "cluster shares sum to {shares}");
    for p in ["probability_success", "probability_inside_airspace", "probability_water"] {
        assert!((0.0..=1.0).contains(&v["montecarlo"][p].as_f64().unwrap()), "{p}");
    }
    // Local time beside UTC: 39° N 105° E is China Standard Time, UTC+8 (IANA Asia/Shanghai).
    assert_eq!(v["time_zone"]["name"], "Asia/Shanghai");
    assert_eq!(v["plan"]["launch"]["utc"], "2019-08-08T16:00:00Z");
    assert_eq!(v["plan"]["launch"]["local"], "2019-08-09 00:00 CST (UTC+08:00)");
    // The mission file's hash, as sha256sum computes it.
    let sha = std::process::Command::new("sha256sum")
        .arg("strategies/mission-a.json")
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    let sha = String::from_utf8(sha.stdout).unwrap().split_whitespace().next().unwrap().to_string();
    let mission = v["inputs"].as_array().unwrap().iter().find(|i| i["role"] == "mission").unwrap();
    assert_eq!(mission["sha256"], sha.as_str());
    // The page shows the JSON's numbers and is self-contained (no script or style fetched).
    let pct = |p: &serde_json::Value| format!("{:.1} %", 100.0 * p.as_f64().unwrap());
    assert!(html.contains(&pct(&v["montecarlo"]["probability_success"])));
    assert!(html.contains(&pct(&v["montecarlo"]["probability_water"])));
    assert!(html.contains(&sha) && html.contains("2019-08-09 00:00 CST"));
    assert!(!html.contains("<script src=") && !html.contains("<link rel=\"stylesheet\""));
    // Every warning on stderr is in the JSON too.
    for w in v["warnings"].as_array().unwrap() {
        assert!(w["code"].is_string() && w["count"].as_u64().unwrap() >= 1, "{w}");
    }
    assert_clean_error(
        &zpb(&["brief", "strategies/mission-a.json", "--runs", "0", "--out", dir.to_str().unwrap()]),
        &["--runs"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
