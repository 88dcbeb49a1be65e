//! Issue 19 (hardening round 3) through the binary: lost output, unwritable stderr, output folders,
//! and the messages that name the real cause. Each test failed before its fix.

mod common;
use common::{zpb, ROOT};
use std::process::{Command, Stdio};

/// A fresh folder under the system's temporary folder, removed when dropped.
struct TempDir(std::path::PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("zpb-h19-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn join(&self, name: &str) -> std::path::PathBuf {
        self.0.join(name)
    }
    fn str(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn dev_full() -> std::fs::File {
    std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full")
}

/// Runs zpb with stdout (`to_stdout`) or stderr sent to /dev/full.
fn zpb_full(args: &[&str], to_stdout: bool) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_zpb"));
    c.args(args).current_dir(ROOT).stdin(Stdio::null());
    if to_stdout {
        c.stdout(dev_full()).stderr(Stdio::piped());
    } else {
        c.stdout(Stdio::piped()).stderr(dev_full());
    }
    c.output().expect("run zpb")
}

#[test]
fn help_and_version_that_cannot_be_written_are_a_failure() {
    // clap's own printing ignores the write error and exits 0 (issue 19 item 6).
    for args in [&["--help"][..], &["--version"], &["simulate", "--help"], &["help"], &["table", "--help"]] {
        let out = zpb_full(args, true);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {out:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("cannot write") && !err.contains("panicked"), "{args:?}: {err}");
        // Written to a pipe they still succeed, with the text.
        let ok = zpb(args);
        assert!(ok.status.success() && !ok.stdout.is_empty(), "{args:?}");
    }
    // A usage error is still clap's, status 2.
    assert_eq!(zpb(&["simulate", "--no-such-option"]).status.code(), Some(2));
}

#[test]
fn an_unwritable_stderr_never_panics_and_stdout_still_comes_out() {
    // A warning (the GFS example lands in water), a note (the Boise sounding skips missing values)
    // and an error, each with stderr on /dev/full (item 8: `eprintln!` panicked, exit 101).
    for scenario in ["scenarios/gfs-2011-01-15.json", "scenarios/boise-sounding.json"] {
        let noisy = zpb(&["simulate", scenario, "--json"]);
        assert!(!noisy.stderr.is_empty(), "{scenario} writes a diagnostic");
        let out = zpb_full(&["simulate", scenario, "--json"], false);
        assert_eq!(out.status.code(), Some(0), "{scenario}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the summary on stdout");
        assert_eq!(v, serde_json::from_slice::<serde_json::Value>(&noisy.stdout).unwrap());
    }
    let out = zpb_full(&["simulate", "no/such/file.json"], false);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    // And a usage error with stderr full.
    assert_eq!(zpb_full(&["simulate", "--no-such-option"], false).status.code(), Some(2));
}

#[test]
fn the_drag_coefficient_at_rest_is_left_empty() {
    // Item 7: at t = 0 (zero speed) eq 44's 36/Re term gave 36 000 009.6.
    let dir = TempDir::new("drag");
    let out = zpb(&["simulate", "--out", dir.str(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (cd, v) = (col("drag_coefficient"), col("vertical_speed_m_s"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][v].parse::<f64>().unwrap(), 0.0, "the launch is at rest");
    assert_eq!(rows[0][cd], "", "no drag coefficient at rest");
    // Moving, eq 44 gives the sphere's values: between 0.05 and 2 at every Re a balloon reaches
    // (10^4–10^7 here; Hoerner's sphere curve stays within that band).
    for r in rows.iter().filter(|r| r[v].parse::<f64>().unwrap().abs() > 0.01) {
        let c: f64 = r[cd].parse().unwrap_or_else(|_| panic!("no C_d at speed {}", r[v]));
        assert!((0.05..2.0).contains(&c), "C_d {c} at speed {}", r[v]);
    }
}

#[test]
fn a_folder_in_the_way_of_one_file_leaves_the_output_folder_as_it_was() {
    // Item 4: with a folder named map.html in DIR, summary.json and nine other files had been
    // replaced before the run failed.
    let dir = TempDir::new("blocked");
    std::fs::create_dir_all(dir.join("map.html")).unwrap();
    for name in ["summary.json", "trajectory.csv", "altitude.svg"] {
        std::fs::write(dir.join(name), "old\n").unwrap();
    }
    let out = zpb(&["simulate", "--out", dir.str(), "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("map.html") && err.contains("not a file"), "{err}");
    for name in ["summary.json", "trajectory.csv", "altitude.svg"] {
        assert_eq!(std::fs::read_to_string(dir.join(name)).unwrap(), "old\n", "{name} was replaced");
    }
    let mut left: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    left.sort();
    assert_eq!(left, ["altitude.svg", "map.html", "summary.json", "trajectory.csv"], "no lock, staging or new file");
}

fn embedded_scenario() -> serde_json::Value {
    serde_json::from_str(zpb::EMBEDDED_PAPER_TABLE1).unwrap()
}

/// Fails with status 1, no panic, nothing on stdout, and every needle on stderr.
fn assert_refused(out: &std::process::Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked") && out.stdout.is_empty(), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

#[test]
fn objects_given_as_arrays_are_refused_naming_the_field() {
    // Item 2: serde's sequence form of a struct read these by position (and `"law": [0.002, 0.5, 0]`
    // swapped kp and ki without a word).
    let dir = TempDir::new("arrays");
    let write = |name: &str, v: &serde_json::Value| {
        let p = dir.join(name);
        std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let mut v = embedded_scenario();
    v["model"] = serde_json::json!(["sphere"]);
    assert_refused(&zpb(&["simulate", &write("model.json", &v)]), &["`model` as an object", "sequence"]);
    let mut v = embedded_scenario();
    v["launch"] = serde_json::json!([39, 105, "2019-08-08T16:00:00Z"]);
    assert_refused(&zpb(&["simulate", &write("launch.json", &v)]), &["`launch` as an object", "sequence"]);
    let mut v = embedded_scenario();
    v["drag"] = serde_json::json!(["constant", 0.45]);
    assert_refused(&zpb(&["simulate", &write("drag.json", &v)]), &["`drag` as an object"]);
    let mut v = embedded_scenario();
    v["balloon"]["optics"] = serde_json::json!([0.33, 0.65, 0.8, 0.1, 0.8]);
    assert_refused(&zpb(&["simulate", &write("optics.json", &v)]), &["`balloon.optics` as an object"]);
    let strategy: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{ROOT}/strategies/closed-loop-example.json")).unwrap())
            .unwrap();
    for law in [serde_json::json!([0.5, 0.002, 0]), serde_json::json!([0.002, 0.5, 0])] {
        let mut s = strategy.clone();
        s["law"] = law;
        let p = write("law.json", &s);
        assert_refused(&zpb(&["simulate", "--strategy", &p]), &["`law` as an object", "law.json"]);
    }
    let mut s = strategy.clone();
    s["valve"] = serde_json::json!([[{"after_float_s": 1800}, {"descending_through_m": 10000}]]);
    assert_refused(&zpb(&["simulate", "--strategy", &write("valve.json", &s)]), &["`valve` as an object"]);
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{ROOT}/strategies/mission-a.json")).unwrap()).unwrap();
    m["objective"]["drift_from"] = serde_json::json!({"point": [39.0, 105.0]});
    assert_refused(&zpb(&["plan", &write("mission.json", &m)]), &["mission.json", "invalid type: sequence"]);
    // The objects themselves still read (the example flies).
    let ok = zpb(&["simulate", "--strategy", &write("ok.json", &strategy), "--json"]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
}

#[test]
fn a_flight_cannot_reach_a_time_rfc_3339_cannot_write() {
    // Item 3: `--times 9999-12-31T23:00Z` printed landing_utc "10000-01-01T11:14:58Z".
    let out = zpb(&["table", "launch-time", "--times", "9999-12-31T23:00Z", "--format", "json"]);
    assert_refused(&out, &["launch.time_utc", "9999-12-31T23:59:59Z", "RFC 3339"]);
    // The embedded scenario's time limit is 172 800 s (2 days): the last launch whose flight stays
    // within 9999-12-31T23:59:59Z is two days before (Python's datetime gives the same instants).
    assert_eq!(embedded_scenario()["time_limit_s"], 172_800.0);
    let dir = TempDir::new("times");
    for (launch, ok) in [
        ("9999-12-31T23:00:00Z", false),
        ("9999-12-30T00:00:00Z", false),
        ("9999-12-29T23:59:59Z", true),
        ("0000-01-01T00:30:00+01:00", false),
        ("0000-01-01T00:00:00Z", true),
    ] {
        let mut v = embedded_scenario();
        v["launch"]["time_utc"] = serde_json::json!(launch);
        let p = dir.join("t.json");
        std::fs::write(&p, v.to_string()).unwrap();
        let out = zpb(&["simulate", p.to_str().unwrap(), "--json"]);
        if ok {
            assert!(out.status.success(), "{launch}: {}", String::from_utf8_lossy(&out.stderr));
            let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            for key in ["launch_utc", "landing_utc", "final_utc"] {
                let t = s[key].as_str().unwrap();
                assert!(t.len() == 20 && t.ends_with('Z'), "{key} {t}");
            }
        } else {
            assert_refused(&out, &["launch.time_utc", "outside the times RFC 3339 can write", "9999-12-29T23:59:59Z"]);
        }
    }
}

#[test]
fn every_dispersion_is_bounded_in_the_mission() {
    // Item 15: `valve_coefficient_sd: 1e308` passed and failed hours into a run.
    let dir = TempDir::new("dispersions");
    let mission: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{ROOT}/strategies/mission-a.json")).unwrap()).unwrap();
    let scenario_path = format!("{ROOT}/strategies/{}", mission["scenario"].as_str().unwrap());
    for (field, value, range) in [
        ("valve_coefficient_sd", 1e308, "[0, 1]"),
        ("drag_scale_sd", 1.5, "[0, 1]"),
        ("wind_direction_sd_deg", 400.0, "[0, 180]"),
        ("solar_absorptivity_sd", 0.9, "[0, 0.5]"),
        ("launch_delay_sd_s", 1e9, "[0, 86400]"),
        ("helium_mass_sd_kg", 1e308, "10 %"),
    ] {
        let mut m = mission.clone();
        m["scenario"] = serde_json::json!(scenario_path);
        m["dispersions"] = serde_json::json!({ field: value });
        let p = dir.join("m.json");
        std::fs::write(&p, m.to_string()).unwrap();
        let out = zpb(&["montecarlo", p.to_str().unwrap(), "--runs", "2", "--json"]);
        assert_refused(&out, &[&format!("dispersions.{field}"), range]);
    }
    // At the bounds a Monte Carlo runs (and its runs fly).
    let mut m = mission.clone();
    m["scenario"] = serde_json::json!(scenario_path);
    m["dispersions"] = serde_json::json!({"valve_coefficient_sd": 1.0, "drag_scale_sd": 1.0, "ballast_rate_sd": 1.0});
    let p = dir.join("m.json");
    std::fs::write(&p, m.to_string()).unwrap();
    let strategy = format!("{ROOT}/strategies/paper-mission-a.json");
    let out = zpb(&["montecarlo", p.to_str().unwrap(), "--strategy", &strategy, "--runs", "20", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_valve_that_never_opens_is_named_as_the_cause() {
    // Item 13: `--float-min 1e9 --drop-altitudes 10000` said "choose a drop altitude below the
    // float altitude", though 10 km is below the 20 km float: the valve never opens in 2 days.
    let out = zpb(&["ballast-rate", "--drop-altitude", "10000", "--float-min", "1e9"]);
    assert_refused(&out, &["float_min", "the valve never opens", "choose a shorter float time"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("below the float altitude"));
    let out = zpb(&["table", "ballast", "--drop-altitudes", "10000", "--float-min", "1e9", "--format", "json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("the valve never opens") && !text.contains("below the float altitude"), "{text}");
    // A drop above the float altitude is still named as such.
    let out = zpb(&["ballast-rate", "--drop-altitude", "30000"]);
    assert_refused(&out, &["drop_altitude_m", "reached only", "below the float altitude"]);
}

#[test]
fn a_monte_carlo_with_fewer_than_two_landings_writes_what_it_can() {
    // Item 16: `--out` saved nothing (the scatter plot failed) and left an empty folder.
    let dir = TempDir::new("mc-few");
    let mut sc = embedded_scenario();
    sc["time_limit_s"] = serde_json::json!(3600.0);
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{ROOT}/strategies/mission-a.json")).unwrap()).unwrap();
    m["scenario"] = sc;
    m["requirements"]["max_flight_time_s"] = serde_json::json!(2000.0);
    let p = dir.join("m.json");
    std::fs::write(&p, m.to_string()).unwrap();
    let out_dir = dir.join("out");
    let strategy = format!("{ROOT}/strategies/none.json");
    let args = ["montecarlo", p.to_str().unwrap(), "--strategy", &strategy, "--runs", "3", "--json"];
    let out = zpb(&[&args[..], &["--out", out_dir.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["outcomes"]["time_limit"], 3, "no run lands within an hour");
    assert!(r["footprint"].is_null());
    let few = r["warnings"].as_array().unwrap().iter().find(|w| w["code"] == "few_landings");
    let warning = few.and_then(|w| w["message"].as_str()).expect("a machine-readable warning");
    assert!(warning.contains("only 0 of 3 runs landed"), "{warning}");
    assert!(String::from_utf8_lossy(&out.stderr).contains(warning));
    for name in
        ["montecarlo.json", "landings.csv", "landings.geojson", "footprint.kml", "footprint.geojson", "map.html"]
    {
        assert!(out_dir.join(name).is_file(), "{name} missing");
    }
    assert!(!out_dir.join("landing_scatter.svg").exists());
}
