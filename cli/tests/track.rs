//! `zpb track` end to end: telemetry sampled from a flight zpb itself flew (so the prediction must
//! land where that flight landed), with bad rows that must be reported and not used.

mod common;
use common::zpb;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("zpb-track-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The first `until_s` seconds of the flight's trajectory.csv as telemetry, with two bad rows.
fn telemetry_from(trajectory: &str, until_s: f64) -> String {
    let mut lines = trajectory.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, utc, lat, lon, alt) =
        (col("time_s"), col("time_utc"), col("latitude_deg"), col("longitude_deg"), col("altitude_m"));
    let mut out = String::from("time_utc,latitude_deg,longitude_deg,altitude_m\n");
    for (k, l) in lines.enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        let ts: f64 = f[t].parse().unwrap();
        if ts <= 0.0 || ts > until_s {
            continue;
        }
        out.push_str(&format!("{},{},{},{}\n", f[utc], f[lat], f[lon], f[alt]));
        if k == 20 {
            out.push_str(&format!("{},95.0,{},{}\n", f[utc], f[lon], f[alt]));
            out.push_str("not,a,row\n");
        }
    }
    out
}

#[test]
fn track_json_fits_predicts_and_reports_the_bad_rows() {
    let dir = temp_dir("json");
    let truth = dir.join("truth");
    let out = zpb(&["simulate", "scenarios/paper-table1.json", "--out", truth.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let traj = std::fs::read_to_string(truth.join("trajectory.csv")).unwrap();
    let tel = dir.join("telemetry.csv");
    std::fs::write(&tel, telemetry_from(&traj, 2400.0)).unwrap();
    let files = dir.join("track");
    let out = zpb(&[
        "track",
        "scenarios/paper-table1.json",
        "--telemetry",
        tel.to_str().unwrap(),
        "--runs",
        "8",
        "--json",
        "--out",
        files.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["fit", "prediction", "footprint", "plan", "warnings"] {
        assert!(v.get(k).is_some(), "no `{k}`");
    }
    // The two bad rows (lines 22 and 23 of the file: header, 20 good rows): on stderr and in the JSON, with line and reason.
    let rejected = v["fit"]["telemetry"]["rejected"].as_array().unwrap();
    assert_eq!(rejected.len(), 2, "{rejected:?}");
    assert!(rejected[0]["reason"].as_str().unwrap().contains("latitude_deg = 95"));
    assert!(stderr.contains("line 22") && stderr.contains("line 23"), "{stderr}");
    assert!(v["warnings"].as_array().unwrap().iter().any(|w| w["code"] == "telemetry_row_rejected"));
    // The telemetry is the scenario's own flight: the prediction lands where it landed (within
    // 2 km of a 200 km flight: the restart from the observed state, rounded in trajectory.csv to 1 cm
    // and 1e-6°, is all that differs).
    let (lat, lon) =
        (v["prediction"]["landing_lat_deg"].as_f64().unwrap(), v["prediction"]["landing_lon_deg"].as_f64().unwrap());
    let (lat0, lon0) = (summary["landing_lat_deg"].as_f64().unwrap(), summary["landing_lon_deg"].as_f64().unwrap());
    let km = ((lat - lat0).powi(2) + ((lon - lon0) * lat0.to_radians().cos()).powi(2)).sqrt() * 111.2;
    assert!(km < 2.0, "predicted {lat}, {lon}; flown {lat0}, {lon0}: {km:.2} km");
    assert_eq!(v["plan"]["status"], "not_requested");
    for f in
        ["track.json", "summary.json", "trajectory.csv", "map.html", "trajectory.kml", "map.geojson", "altitude.svg"]
    {
        assert!(files.join(f).exists(), "{f} not written");
    }
    let kml = std::fs::read_to_string(files.join("trajectory.kml")).unwrap();
    assert!(kml.contains("telemetry"), "the telemetry is drawn beside the prediction");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn telemetry_without_a_usable_row_is_an_error_that_names_the_first_bad_line() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let tel = dir.join("t.csv");
    std::fs::write(&tel, "time_utc,latitude_deg,longitude_deg,altitude_m\n2019-08-08T16:10:00Z,39,105,\n").unwrap();
    let out = zpb(&["track", "scenarios/paper-table1.json", "--telemetry", tel.to_str().unwrap()]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no usable point") && stderr.contains("line 2") && stderr.contains("altitude_m is missing"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The time after float at which a flight's descent starts (the float's length), s: flight time
/// minus the ascent and the descent from 500 m below float (the summary's own split).
fn float_s(summary: &serde_json::Value) -> f64 {
    let f = |k: &str| summary[k].as_f64().unwrap_or_else(|| panic!("no `{k}`"));
    f("flight_time_s") - f("ascent_time_s") - f("descent_time_s")
}

/// Mission A flown as the paper flew it (strategies/paper-mission-a.json, 1.023 kg/s) is the truth;
/// its telemetry to `until_s` is tracked with the mission. Returns the `track --json` object and the
/// folder written by `--out`.
fn track_mission_a(dir: &std::path::Path, until_s: f64) -> (serde_json::Value, std::path::PathBuf) {
    let truth = dir.join("truth");
    let out = zpb(&[
        "simulate",
        "scenarios/paper-table1.json",
        "--strategy",
        "strategies/paper-mission-a.json",
        "--out",
        truth.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let traj = std::fs::read_to_string(truth.join("trajectory.csv")).unwrap();
    let tel = dir.join("telemetry.csv");
    std::fs::write(&tel, telemetry_from(&traj, until_s)).unwrap();
    let files = dir.join("track");
    let out = zpb(&[
        "track",
        "scenarios/paper-table1.json",
        "--telemetry",
        tel.to_str().unwrap(),
        "--strategy",
        "strategies/paper-mission-a.json",
        "--mission",
        "strategies/mission-a.json",
        "--runs",
        "0",
        "--json",
        "--out",
        files.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    (serde_json::from_slice(&out.stdout).unwrap(), files)
}

#[test]
fn track_with_a_mission_during_ascent_replans_the_rate_and_simulate_flies_it_within_the_requirements() {
    let dir = temp_dir("replan");
    // 40 minutes of ascent (float is reached at 55 min): nothing has passed.
    let (v, files) = track_mission_a(&dir, 2400.0);
    let plan = &v["plan"];
    assert_eq!(plan["status"], "replanned", "{plan}");
    assert_eq!(plan["prediction_flies"], "given_strategy");
    let d = plan["decisions"].as_array().unwrap();
    let names: Vec<&str> = d.iter().map(|x| x["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["valve_open_after_float_s", "valve_close_altitude_m", "ballast_drop_altitude_m", "ballast_rate_kg_s[0]"]
    );
    let states: Vec<&str> = d.iter().map(|x| x["state"].as_str().unwrap()).collect();
    assert_eq!(states, ["fixed_by_mission", "fixed_by_mission", "fixed_by_mission", "replanned"]);
    assert_eq!(d[3]["old"], 1.023);
    // The independent answer: the fitted model is the truth's own (the telemetry is its flight), so
    // the re-planned rate is the one `zpb plan` finds for the mission from launch.
    let out = zpb(&["plan", "strategies/mission-a.json", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let planned: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rate_from_launch = planned["strategy"]["ballast"][0]["rate_kg_s"].as_f64().unwrap();
    let rate = d[3]["new"].as_f64().unwrap();
    assert!((rate - rate_from_launch).abs() < 2e-4, "re-planned {rate}, from launch {rate_from_launch}");
    // The written strategy flown by `zpb simulate` on the scenario meets Mission A's requirements
    // (strategies/mission-a.json: 1 m/s, 150 km around the launch, 1500 kg of ballast, 3 h, 30 min float).
    let written = files.join("replanned-strategy.json");
    let out = zpb(&["simulate", "scenarios/paper-table1.json", "--strategy", written.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["outcome"], "landed");
    let f = |k: &str| s[k].as_f64().unwrap();
    assert!(f("landing_speed_m_s") <= 1.0, "{s}");
    assert!(f("max_distance_km") < 150.0 && f("ballast_final_kg") > 0.0 && f("flight_time_s") <= 10_800.0, "{s}");
    assert!(float_s(&s) >= 1800.0, "float {} s", float_s(&s));
    // The plan's predicted landing is that flight's (the same model from the observed state).
    let l = &plan["landing"];
    assert!((l["landing_speed_m_s"].as_f64().unwrap() - f("landing_speed_m_s")).abs() < 0.2, "{l} vs {s}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn track_with_a_mission_after_the_ballast_drop_has_nothing_left() {
    let dir = temp_dir("nothing-left");
    // The drop starts at 10 km on the descent (~6400 s): by 7000 s every decision has passed.
    let (v, _) = track_mission_a(&dir, 7000.0);
    let plan = &v["plan"];
    assert_eq!(plan["status"], "nothing_left", "{plan}");
    for d in plan["decisions"].as_array().unwrap() {
        assert_eq!(d["state"], "passed", "{d}");
        let (old, new) = (d["old"].as_f64().unwrap(), d["new"].as_f64().unwrap());
        assert!((old - new).abs() <= 1e-6 * old.max(1.0), "{d}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_mission_for_another_flight_is_an_error_that_names_what_differs() {
    let dir = temp_dir("other-flight");
    std::fs::create_dir_all(&dir).unwrap();
    // The same balloon launched a day later.
    let text = std::fs::read_to_string(format!("{}/scenarios/paper-table1.json", common::ROOT)).unwrap();
    let other = dir.join("next-day.json");
    std::fs::write(&other, text.replace("2019-08-08T16:00:00Z", "2019-08-09T16:00:00Z")).unwrap();
    let tel = dir.join("t.csv");
    std::fs::write(&tel, "time_utc,latitude_deg,longitude_deg,altitude_m\n2019-08-09T16:10:00Z,39,105,3000\n2019-08-09T16:11:00Z,39,105,3300\n").unwrap();
    let out = zpb(&[
        "track",
        other.to_str().unwrap(),
        "--telemetry",
        tel.to_str().unwrap(),
        "--mission",
        "strategies/mission-a.json",
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("another flight")
            && stderr.contains("launch time is 2019-08-08T16:00:00Z")
            && stderr.contains("2019-08-09T16:00:00Z"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn track_with_a_mission_no_plan_can_meet_is_infeasible_with_the_reason_and_a_closed_loop_is_unsupported() {
    let dir = temp_dir("infeasible");
    let truth = dir.join("truth");
    let out = zpb(&[
        "simulate",
        "scenarios/paper-table1.json",
        "--strategy",
        "strategies/paper-mission-a.json",
        "--out",
        truth.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let tel = dir.join("telemetry.csv");
    std::fs::write(&tel, telemetry_from(&std::fs::read_to_string(truth.join("trajectory.csv")).unwrap(), 2400.0))
        .unwrap();
    // Mission A with a 30 km circle: the flight lands ~46 km away, and `zpb plan` finds no rate that
    // keeps it inside from launch either (the independent answer).
    let text = std::fs::read_to_string(format!("{}/strategies/mission-a.json", common::ROOT)).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&text).unwrap();
    m["scenario"] = format!("{}/scenarios/paper-table1.json", common::ROOT).into();
    m["requirements"]["airspace"]["radius_km"] = 30.0.into();
    let small = dir.join("mission-a-30km.json");
    std::fs::write(&small, m.to_string()).unwrap();
    let out = zpb(&["plan", small.to_str().unwrap(), "--json"]);
    let from_launch: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(from_launch["feasible"], false);
    let run = |strategy: &str| {
        let out = zpb(&[
            "track",
            "scenarios/paper-table1.json",
            "--telemetry",
            tel.to_str().unwrap(),
            "--strategy",
            strategy,
            "--mission",
            small.to_str().unwrap(),
            "--runs",
            "0",
            "--json",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["plan"].clone()
    };
    let plan = run("strategies/paper-mission-a.json");
    assert_eq!(plan["status"], "infeasible", "{plan}");
    let binding = plan["binding"].as_array().unwrap();
    assert!(binding[0].as_str().unwrap().starts_with("airspace_clearance_km"), "{plan}");
    assert!(plan["message"].as_str().unwrap().contains("airspace_clearance_km"), "{plan}");
    // A closed-loop strategy's gains are not re-planned from a state aloft: said, not guessed.
    let plan = run("strategies/closed-loop-example.json");
    assert_eq!(plan["status"], "unsupported", "{plan}");
    assert!(plan.get("strategy").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}
