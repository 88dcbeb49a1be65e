//! Snapshot tests of every output format (insta; the snapshots are in `snapshots/` beside this file
//! and committed): the summary JSON, the trajectory CSV, GeoJSON and KML of a flight, a table as
//! Markdown, CSV and JSON with its landings as KML and GeoJSON, a Monte Carlo report's JSON, landings
//! CSV and GeoJSON and its footprint maps, and a weather profile in its three layouts.
//!
//! A failing test here is a changed output format: review the difference (`cargo insta review`, or
//! the `.snap.new` file insta writes beside the snapshot), and accept it only when the change is
//! meant; say it in the commit. The flights are the embedded paper baseline sampled every 20 min
//! (so that each snapshot stays short enough to read) and short Monte Carlo runs of Mission A.

use crate::analysis::{montecarlo, sweeps, weather};
use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::output::files::{
    landings_csv, trajectory_csv, write_flight, write_montecarlo, write_pictures, write_sweep_landings,
};
use crate::output::weather_table::Units;
use crate::output::{maps, Series};
use crate::progress::Quiet;
use crate::sim::flight::{simulate, Flight, SimOptions};
use crate::sim::summary::Summary;
use std::path::{Path, PathBuf};

/// A folder under the system's temporary folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("zpb-snapshots-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }

    fn read(&self, name: &str) -> String {
        std::fs::read_to_string(self.0.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The baseline flight, sampled every 1200 s instead of 10 s.
fn baseline() -> (Scenario, Flight, Summary) {
    let scenario = Scenario::embedded_default();
    let options = SimOptions { sample_interval_s: 1200.0, ..SimOptions::default() };
    let flight = simulate(&scenario.setup, &Strategy::None {}, &options).unwrap();
    let summary = Summary::new(&scenario.setup, &flight).unwrap();
    (scenario, flight, summary)
}

#[test]
fn flight_files() {
    let (scenario, flight, summary) = baseline();
    let dir = Scratch::new("flight");
    write_flight(&dir.0, &scenario, &flight, &summary).unwrap();
    let series = [Series {
        label: "baseline".into(),
        scenario: &scenario,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    }];
    write_pictures(&dir.0, "paper-table1", &series, None).unwrap();
    assert_eq!(dir.read("trajectory.csv"), trajectory_csv(&scenario, &flight));
    insta::assert_snapshot!("summary.json", dir.read("summary.json"));
    insta::assert_snapshot!("trajectory.csv", dir.read("trajectory.csv"));
    insta::assert_snapshot!("trajectory.geojson", dir.read("trajectory.geojson"));
    insta::assert_snapshot!("trajectory.kml", dir.read("trajectory.kml"));
    insta::assert_snapshot!("map.geojson", dir.read("map.geojson"));
}

#[test]
fn tables_and_their_landings() {
    let scenario = Scenario::embedded_default();
    let (table, _) = sweeps::helium(&scenario, &[626.0, 726.0], &Strategy::None {}, &Quiet).unwrap();
    insta::assert_snapshot!("helium.md", table.markdown());
    insta::assert_snapshot!("helium.csv", table.csv());
    insta::assert_snapshot!("helium.json", serde_json::to_string_pretty(&table.json()).unwrap());
    let dir = Scratch::new("table");
    write_sweep_landings(&dir.0, &table, scenario.launch_deg(), None).unwrap();
    insta::assert_snapshot!("helium-landings.kml", dir.read("landings.kml"));
    insta::assert_snapshot!("helium-landings.geojson", dir.read("landings.geojson"));
    // A ballast row that cannot be flown (a drop above the float altitude) and text cells with commas.
    let ballast = sweeps::ballast(&scenario, &[25_000.0], &[30.0], &Quiet).unwrap();
    insta::assert_snapshot!("ballast-no-drop.md", ballast.markdown());
    insta::assert_snapshot!("ballast-no-drop.csv", ballast.csv());
}

fn montecarlo_of(mission: &str, runs: usize) -> (Mission, Strategy, montecarlo::Report) {
    let mission = Mission::from_path(mission).unwrap();
    let strategy = Strategy::from_path("strategies/paper-mission-a.json").unwrap();
    let report = montecarlo::run(&mission, &strategy, mission.dispersions(), runs, 1, &Quiet).unwrap();
    (mission, strategy, report)
}

#[test]
fn montecarlo_files() {
    let (mission, strategy, report) = montecarlo_of("strategies/mission-a.json", 6);
    let dir = Scratch::new("montecarlo");
    write_montecarlo(&dir.0, &report).unwrap();
    insta::assert_snapshot!("montecarlo.json", dir.read("montecarlo.json"));
    insta::assert_snapshot!("landings.csv", dir.read("landings.csv"));
    insta::assert_snapshot!("landings.geojson", dir.read("landings.geojson"));
    let options = SimOptions { sample_interval_s: 1200.0, ..SimOptions::default() };
    let flight = simulate(&mission.scenario.setup, &strategy, &options).unwrap();
    let nominal = [Series {
        label: "nominal plan".into(),
        scenario: &mission.scenario,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    }];
    let fp = Some(&report);
    insta::assert_snapshot!(
        "footprint.kml",
        maps::kml("Mission A Monte Carlo", &nominal, Some(mission.airspace()), fp)
    );
    insta::assert_snapshot!("footprint.geojson", maps::geojson(&nominal, Some(mission.airspace()), fp));
}

#[test]
fn montecarlo_landings_with_model_variants() {
    // The `variant` column appears only when the runs draw model variants.
    let (_, _, report) = montecarlo_of("strategies/mission-a-model-form.json", 4);
    insta::assert_snapshot!("landings-variants.csv", landings_csv(&report));
}

#[test]
fn weather_profiles() {
    let path = Path::new("scenarios/data/sounding-boise-2010120911.csv");
    let p = weather::profile(&path.to_string_lossy(), None, None, None, None).unwrap();
    insta::assert_snapshot!("boise-si.md", p.markdown(Units::Si));
    insta::assert_snapshot!("boise-operator.csv", p.csv(Units::Operator));
    insta::assert_snapshot!("boise-si.json", p.json(Units::Si));
}
