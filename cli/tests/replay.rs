//! A dispersed Monte Carlo run written as files replays exactly that run: `zpb montecarlo --replay
//! RUN --out DIR` writes the run's scenario and strategy (`DIR/scenario.json`, `DIR/strategy.json`),
//! and `zpb simulate DIR/scenario.json --strategy DIR/strategy.json` of them lands where the Monte
//! Carlo's own record (`landings.csv`) says, within 1 m and 1e-6 m/s (the record's six decimals are
//! 0.11 m and 5e-7 m/s), for every one of 50 runs: of Mission A's plan (open loop: helium, launch
//! delay, wind, drag, optics, valve and ballast-rate draws), and of the closed-loop controller of
//! `strategies/mission-a-robust.json` (the same draws and its sensing noise, whose seed the run mixes
//! into the written strategy), and of the predictive controller of `strategies/mission-a-latency90.json`
//! (whose flight computer predicts with the nominal scenario: `perturbation.flight_computer`). Through an ensemble (`strategies/mission-ensemble-example.json`, 20
//! runs) each run's written scenario names the member it drew (`member`, the `member` column of
//! `landings.csv`), alone and with the lead-time wind error (`dispersions.wind: lead_time`, its draws
//! in the scenario's `perturbation.wind_error`).

mod common;
use common::{zpb, ROOT};
use std::path::{Path, PathBuf};

const RUNS: usize = 50;
/// Runs of the ensemble Monte Carlos (each replay reads the five members' files again).
const ENSEMBLE_RUNS: usize = 20;
const SEED: &str = "3";

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zpb-replay-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The scenario file written for run `k` of the Monte Carlo in `temp_dir(name)` (left by
/// [`every_run_replays`]).
fn written_scenario(name: &str, k: usize) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("zpb-replay-{}-{name}", std::process::id()));
    let text = std::fs::read_to_string(dir.join(format!("run-{k}")).join("scenario.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Removes a test's folders (`temp_dir` of each name) when the test ends, unless it failed (then
/// they stay for a look): a run of this file writes about 100 MB per Monte Carlo.
struct Cleanup(&'static [&'static str]);

impl Drop for Cleanup {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            for name in self.0 {
                let _ = std::fs::remove_dir_all(temp_dir(name));
            }
        }
    }
}

fn ok(out: std::process::Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Latitude, longitude (degrees) and speed (m/s) of a landing.
type Landing = (f64, f64, f64);

/// A run's outcome and landing (none unless it landed): a row of `landings.csv`, or a replay.
struct Record {
    outcome: String,
    landing: Option<Landing>,
    /// The ensemble member flown (none when the weather is no ensemble).
    member: Option<u64>,
}

fn records(dir: &Path) -> Vec<Record> {
    let text = std::fs::read_to_string(dir.join("landings.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (outcome, lat, lon, speed) =
        (col("outcome"), col("landing_lat_deg"), col("landing_lon_deg"), col("landing_speed_m_s"));
    let member = header.iter().position(|c| *c == "member");
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |k: usize| f[k].parse::<f64>().ok();
            Record {
                outcome: f[outcome].to_string(),
                landing: num(lat).and_then(|a| Some((a, num(lon)?, num(speed)?))),
                member: member.and_then(|k| f[k].parse().ok()),
            }
        })
        .collect()
}

/// Runs a `runs`-run Monte Carlo of `mission` under `strategy`, then replays every run through the
/// files `--replay --out` writes, two at a time (the machine's cores); at least `min_landed` runs
/// land.
fn every_run_replays(mission: &str, strategy: &Path, name: &str, runs: usize, min_landed: usize) {
    let dir = temp_dir(name);
    let (mission_s, strategy_s, dir_s) =
        (mission.to_string(), strategy.to_string_lossy().to_string(), dir.to_string_lossy().to_string());
    let runs_s = runs.to_string();
    ok(zpb(&[
        "montecarlo",
        &mission_s,
        "--strategy",
        &strategy_s,
        "--runs",
        &runs_s,
        "--seed",
        SEED,
        "--out",
        &dir_s,
        "--quiet",
    ]));
    let record = records(&dir);
    assert_eq!(record.len(), runs);
    let replay = |k: usize| -> Record {
        let out = dir.join(format!("run-{k}"));
        let out_s = out.to_string_lossy().to_string();
        let run = k.to_string();
        let args =
            ["montecarlo", &mission_s, "--strategy", &strategy_s, "--seed", SEED, "--replay", &run, "--out", &out_s];
        ok(zpb(&args));
        let written: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("scenario.json")).unwrap()).unwrap();
        let scenario = out.join("scenario.json").to_string_lossy().to_string();
        let strategy = out.join("strategy.json").to_string_lossy().to_string();
        let summary: serde_json::Value =
            serde_json::from_str(&ok(zpb(&["simulate", &scenario, "--strategy", &strategy, "--json"]))).unwrap();
        let landing = (|| {
            Some((
                summary["landing_lat_deg"].as_f64()?,
                summary["landing_lon_deg"].as_f64()?,
                summary["landing_speed_m_s"].as_f64()?,
            ))
        })();
        // The member the written scenario names, and the one its flight says it flew.
        let member = written["wind"]["member"].as_u64();
        assert_eq!(summary["inputs"]["ensemble_member"].as_u64(), member, "run {k}: the member flown");
        Record { outcome: summary["outcome"].as_str().unwrap().to_string(), landing, member }
    };
    let mut replayed: Vec<(usize, Record)> = Vec::new();
    for pair in (0..runs).collect::<Vec<_>>().chunks(2) {
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(|| replay(pair[0]));
            let b = pair.get(1).map(|&k| s.spawn(move || replay(k)));
            (a.join().unwrap(), b.map(|h| h.join().unwrap()))
        });
        replayed.push((pair[0], a));
        if let Some(b) = b {
            replayed.push((pair[1], b));
        }
    }
    let mut landed = 0;
    for (k, again) in replayed {
        let r = &record[k];
        assert_eq!(again.outcome, r.outcome, "run {k}: the replay's outcome");
        assert_eq!(again.member, r.member, "run {k}: the replay's ensemble member");
        match (again.landing, r.landing) {
            (Some((lat, lon, v)), Some((rlat, rlon, rv))) => {
                let (d_m, _) = zpb::geodesic(lat, lon, rlat, rlon);
                assert!(d_m < 1.0, "run {k}: the replay lands {d_m:.3} m from the Monte Carlo's record");
                assert!((v - rv).abs() < 1e-6, "run {k}: landing speed {v} against the record's {rv}");
                landed += 1;
            }
            (None, None) => {}
            (a, b) => panic!("run {k}: replay {a:?}, record {b:?}"),
        }
    }
    // The draws move the landings: a replay that ignored them would land on the nominal point.
    assert!(landed >= min_landed, "only {landed} of {runs} runs landed");
    let points: Vec<(f64, f64)> = record.iter().filter_map(|r| r.landing.map(|(a, b, _)| (a, b))).collect();
    let spread_m = points.iter().map(|p| zpb::geodesic(points[0].0, points[0].1, p.0, p.1).0).fold(0.0, f64::max);
    assert!(spread_m > 1000.0, "the runs land within {spread_m} m of each other: no dispersion?");
}

#[test]
fn every_run_of_an_open_loop_monte_carlo_replays_from_its_files() {
    let _cleanup = Cleanup(&["open"]);
    let strategy = Path::new(ROOT).join("results/missions/mission-a/strategy.json");
    every_run_replays("strategies/mission-a.json", &strategy, "open", RUNS, RUNS / 2);
}

/// A robust mission's controller as its file writes it, as a strategy file in `temp_dir(name)`.
fn controller_file(mission: &str, name: &str) -> (PathBuf, serde_json::Value) {
    let text = std::fs::read_to_string(Path::new(ROOT).join(mission)).unwrap();
    let mission: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut controller = mission["robust"]["controller"].clone();
    assert!(controller["sensing"]["vertical_speed_noise_m_s"].as_f64().unwrap() > 0.0, "a noisy controller");
    controller["kind"] = "closed_loop".into();
    let dir = temp_dir(name);
    std::fs::create_dir_all(&dir).unwrap();
    let strategy = dir.join("controller.json");
    std::fs::write(&strategy, controller.to_string()).unwrap();
    (strategy, controller)
}

#[test]
fn every_run_of_a_closed_loop_monte_carlo_with_sensing_noise_replays_from_its_files() {
    let _cleanup = Cleanup(&["closed", "closed-strategy"]);
    // The robust mission's controller (sensing noise 0.3 m/s and 10 m, 30 s latency, 20 s samples).
    let (strategy, _) = controller_file("strategies/mission-a-robust.json", "closed-strategy");
    every_run_replays("strategies/mission-a-robust.json", &strategy, "closed", RUNS, RUNS / 2);
}

#[test]
fn every_run_of_a_predictive_closed_loop_monte_carlo_replays_from_its_files() {
    let _cleanup = Cleanup(&["predictive", "predictive-strategy"]);
    // The 90 s latency mission's controller: its predictive law flies the flight computer's model
    // (the nominal balloon in the nominal forecast, launched when the run launched) while the truth
    // is the dispersed run, so the written scenario must carry that model
    // (`perturbation.flight_computer`): flown with the run's own scenario as its model, run 0 lands
    // 150 m from the record.
    let mission = "strategies/mission-a-latency90.json";
    let (strategy, controller) = controller_file(mission, "predictive-strategy");
    assert!(controller["law"]["predictive"].is_object(), "a predictive law");
    every_run_replays(mission, &strategy, "predictive", RUNS, RUNS / 2);
    // Each written model is the nominal fill, not the run's dispersed one.
    let nominal: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(ROOT).join("scenarios/paper-table1-recovery.json")).unwrap(),
    )
    .unwrap();
    for k in 0..RUNS {
        let written = written_scenario("predictive", k);
        let model = &written["perturbation"]["flight_computer"];
        assert_eq!(model["initial"], nominal["initial"], "run {k}: the model's fill");
        assert_ne!(written["initial"], nominal["initial"], "run {k}: the run's own fill");
        assert_eq!(model["launch"]["time_utc"], written["launch"]["time_utc"], "run {k}: the model's launch");
    }
}

/// The example ensemble mission's plan (made on the control member), as a strategy file.
fn ensemble_plan(name: &str) -> PathBuf {
    let dir = temp_dir(&format!("{name}-plan"));
    let dir_s = dir.to_string_lossy().to_string();
    ok(zpb(&["plan", "strategies/mission-ensemble-example.json", "--out", &dir_s, "--quiet"]));
    dir.join("strategy.json")
}

#[test]
fn every_run_of_an_ensemble_monte_carlo_replays_from_its_files_with_its_member() {
    let _cleanup = Cleanup(&["ensemble", "ensemble-plan"]);
    let plan = ensemble_plan("ensemble");
    // The open-loop plan made on the control climbs back in about 40 % of the dispersed runs (the
    // rest land), so a quarter of the runs landing is the check that they are flown at all.
    every_run_replays("strategies/mission-ensemble-example.json", &plan, "ensemble", ENSEMBLE_RUNS, ENSEMBLE_RUNS / 4);
}

#[test]
fn every_run_with_the_lead_time_wind_error_replays_from_its_files() {
    let _cleanup = Cleanup(&["lead-time", "lead-time-plan", "lead-time-mission"]);
    // The example ensemble mission with the lead-time wind error on top (rows made up for the test:
    // 0 m/s at the members' run, 2 m/s at +5 days).
    let root = Path::new(ROOT);
    let text = std::fs::read_to_string(root.join("strategies/mission-ensemble-example.json")).unwrap();
    let mut mission: serde_json::Value = serde_json::from_str(&text).unwrap();
    mission["scenario"] = root.join("scenarios/ensemble-example.json").to_string_lossy().to_string().into();
    mission["dispersions"] = serde_json::json!({
        "wind": "lead_time",
        "wind_error_by_lead": [{"lead_h": 0.0, "rms_m_s": 0.0}, {"lead_h": 120.0, "rms_m_s": 2.0}]
    });
    let dir = temp_dir("lead-time-mission");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mission.json");
    std::fs::write(&path, mission.to_string()).unwrap();
    every_run_replays(
        &path.to_string_lossy(),
        &ensemble_plan("lead-time"),
        "lead-time",
        ENSEMBLE_RUNS,
        ENSEMBLE_RUNS / 4,
    );
    // The written scenarios carry the run's lead-time draws.
    let written = written_scenario("lead-time", 0);
    let e = &written["perturbation"]["wind_error"];
    assert!(e["bands"].as_array().is_some_and(|b| !b.is_empty()), "{e}");
    assert_eq!(e["sd_by_lead"][1]["sd_m_s"].as_f64(), Some(2.0 / 2f64.sqrt()), "{e}");
}

#[test]
fn every_run_with_actuator_faults_replays_from_its_files() {
    let _cleanup = Cleanup(&["faults", "faults-mission"]);
    // Mission A's plan with faults drawn often (probabilities made up for the test): the valve stuck
    // closed 10 min or open 2 min, the hopper jammed 5 min within the first 30 min of ballast.
    let root = Path::new(ROOT);
    let text = std::fs::read_to_string(root.join("strategies/mission-a.json")).unwrap();
    let mut mission: serde_json::Value = serde_json::from_str(&text).unwrap();
    mission["scenario"] = root.join("scenarios/paper-table1.json").to_string_lossy().to_string().into();
    mission["dispersions"] = serde_json::json!({ "faults": {
        "valve_stuck_closed": {"probability": 0.4, "duration_s": 600.0},
        "valve_stuck_open": {"probability": 0.3, "duration_s": 120.0},
        "ballast_jam": {"probability": 0.5, "duration_s": 300.0, "within_s": 1800.0}
    }});
    let dir = temp_dir("faults-mission");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mission.json");
    std::fs::write(&path, mission.to_string()).unwrap();
    let strategy = root.join("results/missions/mission-a/strategy.json");
    every_run_replays(&path.to_string_lossy(), &strategy, "faults", ENSEMBLE_RUNS, ENSEMBLE_RUNS / 4);
    // The written scenarios carry the runs' faults: with these probabilities most runs have one.
    let with_faults =
        (0..ENSEMBLE_RUNS).filter(|&k| written_scenario("faults", k)["perturbation"]["faults"].is_object()).count();
    assert!(with_faults >= ENSEMBLE_RUNS / 2, "{with_faults} of {ENSEMBLE_RUNS} runs wrote faults");
}
