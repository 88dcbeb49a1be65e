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
