//! The bad-input battery, through the binary as a user meets it: every case exits with status 1,
//! says on stderr which file and which field (or option) is wrong, prints nothing on stdout and
//! leaves no output folder behind.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// A scratch folder under the system's temporary folder, removed when dropped (a passing test
/// leaves nothing behind).
#[derive(Debug)]
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("zpb-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// The paper scenario with `change` applied, written into `dir/name`.
fn scenario_with(dir: &Path, name: &str, change: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(zpb::EMBEDDED_PAPER_TABLE1).unwrap();
    change(&mut v);
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p.to_string_lossy().to_string()
}

/// Runs zpb with `args` plus `--out OUT` and checks the contract of a rejected input.
fn rejected(args: &[&str], out: &Path, must_name: &[&str]) {
    let mut all: Vec<&str> = args.to_vec();
    let out_s = out.to_string_lossy().to_string();
    let takes_out = matches!(args[0], "simulate" | "plan" | "montecarlo");
    if takes_out {
        all.extend(["--out", &out_s]);
    }
    let r = Command::new(env!("CARGO_BIN_EXE_zpb")).args(&all).current_dir(root()).output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{args:?}: exit {:?}, stderr {err}", r.status.code());
    assert!(r.stdout.is_empty(), "{args:?} printed on stdout: {}", String::from_utf8_lossy(&r.stdout));
    assert!(err.starts_with("error: ") || err.contains("\nerror: "), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for name in must_name {
        assert!(err.contains(name), "{args:?}: the message does not name `{name}`: {err}");
    }
    if takes_out {
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

/// An edit of the scenario JSON.
type Change = Box<dyn FnOnce(&mut serde_json::Value)>;

#[test]
fn bad_scenarios_are_rejected_with_file_and_field() {
    let d = scratch("scenarios");
    let out = d.join("out");
    let cases: Vec<(&str, Change, &str)> = vec![
        (
            "negative-volume.json",
            Box::new(|v| v["balloon"]["design_volume_m3"] = (-1.0).into()),
            "balloon.design_volume_m3",
        ),
        ("unknown.json", Box::new(|v| v["balloon"]["colour"] = "red".into()), "colour"),
        ("overfill.json", Box::new(|v| v["initial"]["helium_mass_kg"] = 7700.0.into()), "initial.helium_mass_kg"),
        ("pole.json", Box::new(|v| v["launch"]["latitude_deg"] = 89.0.into()), "launch.latitude_deg"),
        ("time.json", Box::new(|v| v["launch"]["time_utc"] = "yesterday".into()), "launch.time_utc"),
        (
            "mirror.json",
            Box::new(|v| {
                v["balloon"]["optics"]["solar_absorptivity"] = 0.0.into();
                v["balloon"]["optics"]["solar_transmissivity"] = 0.0.into();
            }),
            "solar_absorptivity + solar_transmissivity",
        ),
        ("film.json", Box::new(|v| v["balloon"]["film_mass_kg"] = 1e-3.into()), "balloon.film_mass_kg"),
        ("wind-kind.json", Box::new(|v| v["wind"] = serde_json::json!({"kind": "breeze"})), "breeze"),
        (
            "wind-rows.json",
            Box::new(|v| v["wind"] = serde_json::json!({"kind": "table", "rows": [[0, 1, 1], [0, 2, 2]]})),
            "wind.rows[1][0]",
        ),
        ("limit.json", Box::new(|v| v["time_limit_s"] = 0.0.into()), "time_limit_s"),
        (
            "sounding.json",
            Box::new(|v| v["wind"] = serde_json::json!({"kind": "sounding", "path": "missing.csv"})),
            "missing.csv",
        ),
        (
            "dem-dir.json",
            Box::new(|v| v["terrain"] = serde_json::json!({"hgt_dir": "no-such-dem", "outside": "stop"})),
            "terrain.hgt_dir",
        ),
        (
            "dem-outside.json",
            Box::new(|v| v["terrain"] = serde_json::json!({"hgt_dir": "dem", "outside": "nearest"})),
            "nearest",
        ),
        (
            "dem-field.json",
            Box::new(|v| v["terrain"] = serde_json::json!({"hgt_dir": "dem", "outside": "stop", "cache": true})),
            "cache",
        ),
        (
            // The GLOBE test tiles (Everest, Issyk-Kul) do not cover the launch at 39 N 105 E.
            "dem-launch.json",
            Box::new(|v| {
                let dir = root().join("tests/data/dem/globe").to_string_lossy().to_string();
                v["terrain"] = serde_json::json!({"hgt_dir": dir, "outside": "stop"});
            }),
            "N39E105",
        ),
    ];
    for (name, change, field) in cases {
        let path = scenario_with(&d, name, change);
        rejected(&["simulate", &path], &out, &[name, field]);
    }
    // Not JSON, not an object, an empty file, a device with no end.
    std::fs::write(d.join("garbage.json"), "{ not json").unwrap();
    rejected(&["simulate", &d.join("garbage.json").to_string_lossy()], &out, &["garbage.json", "not a valid scenario"]);
    std::fs::write(d.join("array.json"), "[1, 2]").unwrap();
    rejected(&["simulate", &d.join("array.json").to_string_lossy()], &out, &["array.json", "one JSON object"]);
    std::fs::write(d.join("empty.json"), "").unwrap();
    rejected(&["simulate", &d.join("empty.json").to_string_lossy()], &out, &["empty.json", "empty"]);
    rejected(&["simulate", "/dev/zero"], &out, &["/dev/zero", "bytes"]);
    rejected(&["simulate", "no/such/file.json"], &out, &["no/such/file.json"]);
}

#[test]
fn bad_strategies_missions_and_options_are_rejected() {
    let d = scratch("others");
    let out = d.join("out");
    std::fs::write(
        d.join("strategy.json"),
        r#"{"kind": "paper", "float_duration_s": -5, "ballast_drop_altitude_m": 10000, "ballast_rate_kg_s": 1}"#,
    )
    .unwrap();
    rejected(
        &["simulate", "--strategy", &d.join("strategy.json").to_string_lossy()],
        &out,
        &["strategy.json", "float_duration_s", "[0, 2592000]"],
    );
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("strategies/mission-a.json")).unwrap()).unwrap();
    m["scenario"] = serde_json::json!([1, 2]);
    std::fs::write(d.join("mission.json"), m.to_string()).unwrap();
    rejected(
        &["plan", &d.join("mission.json").to_string_lossy()],
        &out,
        &["mission.json", "`scenario` must be a path"],
    );
    let mut m2 = m.clone();
    let mut inline: serde_json::Value = serde_json::from_str(zpb::EMBEDDED_PAPER_TABLE1).unwrap();
    inline["payload"]["suspended_mass_kg"] = "heavy".into();
    m2["scenario"] = inline;
    std::fs::write(d.join("inline.json"), m2.to_string()).unwrap();
    rejected(&["plan", &d.join("inline.json").to_string_lossy()], &out, &["inline.json", "inline scenario", "heavy"]);
    // --runs 0 is refused before any planning.
    rejected(&["montecarlo", "strategies/mission-a.json", "--runs", "0"], &out, &["--runs"]);
    // Options with values out of range.
    rejected(&["ballast-rate", "--drop-altitude", "10000", "--float-min=-3"], &out, &["--float-min"]);
    rejected(&["table", "helium", "--masses", "1,x"], &out, &["--masses"]);
    // Issue 18: a list mixing `,` and `:` returned one row at 626 kg; now it shows the forms.
    rejected(&["table", "helium", "--masses", "626,676:726"], &out, &["--masses", "mixes", "a,b,c", "from:to:step"]);
    // Issue 19.9: ranges counted before they are built (these aborted allocating 80 GB and 32 GB).
    rejected(&["table", "helium", "--masses", "600:700:1e-8"], &out, &["--masses", "10000000001 values"]);
    let fetch_out = d.join("fetch-out").to_string_lossy().to_string();
    rejected(
        &["weather", "fetch", "--run", "2026-12-13T00Z", "--hours", "0:4294967295:1", "--lat", "40", "--lon", "105"]
            .into_iter()
            .chain(["--radius-km", "100", "--out", &fetch_out])
            .collect::<Vec<_>>(),
        &out,
        &["--hours", "4294967295", "[0, 384]"],
    );
    assert!(!d.join("fetch-out").exists(), "a refused fetch creates no folder");
    // Issue 19.11: the cap is on the table's cases (250 000 here), not only on each list.
    rejected(
        &["table", "ballast", "--drop-altitudes", "2000:11980:20", "--float-min", "1:500:1"],
        &out,
        &["250000 cases", "500 --drop-altitudes × 500 --float-min", "--max-cases"],
    );
    rejected(&["table", "ballast", "--float-min=-5,30"], &out, &["--float-min", "-5", "≥ 0"]);
    // Issue 19.17: a range of launch times without its step.
    rejected(
        &["table", "launch-time", "--times", "2026-12-13T00:00Z:2026-12-14T00:00Z"],
        &out,
        &["--times", "no step", "START:END:STEP"],
    );
    rejected(
        &["table", "launch-time", "--times", "2026-12-14T00:00Z:2026-12-13T00:00Z:3h"],
        &out,
        &["--times", "before START"],
    );
    rejected(
        &["table", "launch-window", "strategies/mission-a.json", "--times", "2026-12-13T00:00Z:2026-12-14T00:00Z:1m"],
        &out,
        &["--times", "1441 values", "more than the 500 allowed", "--max-cases"],
    );
    rejected(
        &["table", "launch-window", "strategies/mission-a.json", "--times", "2026-12-13T00:00Z:2026-12-14T00:00Z:1x"],
        &out,
        &["--times", "`x` is not a unit"],
    );
    rejected(&["weather", "scenarios/data/gfs-2p5deg-2011011012-f120.grib2"], &out, &["--lat"]);
    std::fs::write(d.join("random.grib2"), b"\x00\x01not a grib file at all").unwrap();
    rejected(&["weather", &d.join("random.grib2").to_string_lossy()], &out, &["random.grib2", "not a GRIB2 file"]);
    rejected(
        &["weather", "scenarios/data/igra2-USM00070026-data.txt", "--time", "2010-06-05T00:00Z"],
        &out,
        &["no sounding at 2010-06-05", "2010-06-01T00:00:00Z, 2010-06-01T12:00:00Z"],
    );
    // --out naming a file, not a folder: refused, and the file is left alone.
    let file = d.join("a-file");
    std::fs::write(&file, "keep me").unwrap();
    let r = Command::new(env!("CARGO_BIN_EXE_zpb"))
        .args(["simulate", "--out", &file.to_string_lossy()])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("not a folder"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
}

#[test]
fn an_output_folder_in_use_is_refused_and_a_finished_run_leaves_no_staging() {
    let d = scratch("lock");
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // The lock of a run that is going on (this test process; a lock whose process is gone is taken over).
    std::fs::write(out.join(zpb::output::LOCK_FILE), format!("{}\n", std::process::id())).unwrap();
    let r =
        Command::new(env!("CARGO_BIN_EXE_zpb")).args(["simulate", "--out", &out.to_string_lossy()]).output().unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("another zpb run"));
    assert!(!out.join("summary.json").exists());
    std::fs::remove_file(out.join(zpb::output::LOCK_FILE)).unwrap();
    let r =
        Command::new(env!("CARGO_BIN_EXE_zpb")).args(["simulate", "--out", &out.to_string_lossy()]).output().unwrap();
    assert!(r.status.success());
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    assert!(names.contains(&"summary.json".to_string()) && names.iter().all(|n| !n.starts_with(".zpb")), "{names:?}");
}

#[test]
fn a_closed_pipe_is_not_a_crash() {
    // `zpb simulate --json | head -c 10`: the reader goes away; zpb must neither panic (exit 101) nor
    // report an error.
    use std::io::Read as _;
    let mut child = Command::new(env!("CARGO_BIN_EXE_zpb"))
        .args(["simulate", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 10];
    child.stdout.take().unwrap().read_exact(&mut first).ok();
    // The stdout handle is dropped here: the pipe's read end is closed before zpb finishes writing
    // (the summary is one line of ~900 bytes, more than was read).
    let r = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(r.status.code(), Some(101), "{err}");
}
