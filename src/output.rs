//! Files written by `--out DIR`: `summary.json`, `trajectory.csv`, `trajectory.geojson`.

use crate::error::ZpbError;
use crate::flight::Flight;
use crate::model::evaluate;
use crate::scenario::Scenario;
use crate::summary::Summary;
use std::fmt::Write as _;
use std::path::Path;

/// Column names of `trajectory.csv`, with units.
pub const TRAJECTORY_COLUMNS: [&str; 18] = [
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
    "ballast_flow_kg_s",
    "helium_valved_kg",
    "solar_elevation_deg",
    "drag_coefficient",
    "valve_open",
];

/// The trajectory as CSV, one row per sample (every `sample_interval_s`) plus the final point.
pub fn trajectory_csv(scenario: &Scenario, flight: &Flight) -> String {
    let mut out = TRAJECTORY_COLUMNS.join(",");
    out.push('\n');
    let last = flight.events.last().map(|e| (e.t_s, e.state, flight.samples.last().map(|s| s.modes)));
    let rows = flight
        .samples
        .iter()
        .map(|s| (s.t_s, s.state, Some(s.modes)))
        .chain(last.filter(|(t, _, _)| flight.samples.last().is_none_or(|s| *t > s.t_s)));
    for (t, s, modes) in rows {
        let Some(modes) = modes else { continue };
        let ev = evaluate(&scenario.system, &scenario.environment, t, &s, &modes);
        let d = ev.diagnostics;
        let _ =
            writeln!(
            out,
            "{:.1},{:.2},{:.4},{:.6},{:.6},{:.3},{:.3},{:.3},{:.4},{:.3},{:.1},{:.6},{:.6},{:.4},{:.4},{:.3},{:.4},{}",
            t, s.altitude_m, s.vertical_speed_m_s, s.latitude_rad.to_degrees(), s.longitude_rad.to_degrees(),
            s.film_temperature_k, s.gas_temperature_k, d.ambient.air.temperature_k, s.helium_mass_kg, s.ballast_mass_kg,
            d.gas.volume_m3, d.duct_flow_kg_s, d.valve_flow_kg_s, d.ballast_flow_kg_s, s.helium_valved_kg,
            d.ambient.radiative.solar_elevation_rad.to_degrees(), d.drag_coefficient, u8::from(modes.valve_open)
        );
    }
    out
}

/// The ground track as GeoJSON: a LineString with altitude plus launch and end points.
pub fn trajectory_geojson(scenario: &Scenario, flight: &Flight, summary: &Summary) -> String {
    let coords: Vec<serde_json::Value> = flight
        .samples
        .iter()
        .step_by(6)
        .map(|s| s.state)
        .chain(std::iter::once(flight.final_state))
        .map(|s| {
            serde_json::json!([
                round(s.longitude_rad.to_degrees(), 6),
                round(s.latitude_rad.to_degrees(), 6),
                round(s.altitude_m, 1)
            ])
        })
        .collect();
    let (lat0, lon0) = scenario.launch_deg();
    let end_name = if summary.landing_lat_deg.is_some() { "landing" } else { "end of simulation" };
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "features": [
            { "type": "Feature", "properties": { "name": "trajectory", "outcome": summary.outcome },
              "geometry": { "type": "LineString", "coordinates": coords } },
            { "type": "Feature", "properties": { "name": "launch", "time_utc": scenario.file.launch.time_utc },
              "geometry": { "type": "Point", "coordinates": [lon0, lat0] } },
            { "type": "Feature", "properties": { "name": end_name, "flight_time_s": round(summary.flight_time_s, 1),
                "range_km": round(summary.range_km, 3), "landing_speed_m_s": summary.landing_speed_m_s.map(|v| round(v, 3)) },
              "geometry": { "type": "Point", "coordinates": [round(summary.final_lon_deg, 6), round(summary.final_lat_deg, 6)] } }
        ]
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

fn round(v: f64, digits: i32) -> f64 {
    let p = 10f64.powi(digits);
    (v * p).round() / p
}

/// Writes `text` to `dir/name`, creating `dir`.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), ZpbError> {
    let path = dir.join(name);
    std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(&path, text))
        .map_err(|cause| ZpbError::Write { path: path.display().to_string(), cause })
}

/// Writes `summary.json`, `trajectory.csv` and `trajectory.geojson` into `dir`.
pub fn write_flight(dir: &Path, scenario: &Scenario, flight: &Flight, summary: &Summary) -> Result<(), ZpbError> {
    write_file(dir, "summary.json", &pretty(summary))?;
    write_file(dir, "trajectory.csv", &trajectory_csv(scenario, flight))?;
    write_file(dir, "trajectory.geojson", &(trajectory_geojson(scenario, flight, summary) + "\n"))
}

fn pretty<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).unwrap_or_default() + "\n"
}

/// Writes a plan into `dir`: the flight files of its strategy re-simulated (`summary.json`,
/// `trajectory.csv`, `trajectory.geojson`), `strategy.json`, `scenario.json` (the mission's scenario,
/// ballast included, so that `zpb simulate DIR/scenario.json --strategy DIR/strategy.json` reproduces
/// the plan) and `plan.json`.
pub fn write_plan(
    dir: &Path,
    mission: &crate::planner::mission::Mission,
    plan: &crate::planner::optimize::PlanResult,
) -> Result<(Flight, Summary), ZpbError> {
    let (flight, summary) = crate::fly(&mission.scenario, &plan.strategy)?;
    write_flight(dir, &mission.scenario, &flight, &summary)?;
    write_file(dir, "strategy.json", &pretty(&plan.strategy))?;
    write_file(dir, "scenario.json", &pretty(&mission.scenario.file))?;
    write_file(dir, "plan.json", &pretty(plan))?;
    Ok((flight, summary))
}

/// Writes a Monte Carlo report: `montecarlo.json`, `landings.csv` (one row per run) and
/// `landings.geojson` (landing points and the mean point).
pub fn write_montecarlo(dir: &Path, r: &crate::montecarlo::Report) -> Result<(), ZpbError> {
    write_file(dir, "montecarlo.json", &pretty(r))?;
    let mut csv = String::from("run,outcome,landing_lat_deg,landing_lon_deg,landing_speed_m_s,flight_time_s,ballast_left_kg,airspace_clearance_km,feasible\n");
    let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6}"));
    for x in &r.results {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.1},{:.3},{:.3},{}",
            x.run,
            x.outcome.as_str(),
            o(x.landing_lat_deg),
            o(x.landing_lon_deg),
            o(x.landing_speed_m_s),
            x.flight_time_s,
            x.ballast_left_kg,
            x.airspace_clearance_km,
            x.feasible
        );
    }
    write_file(dir, "landings.csv", &csv)?;
    let mut features: Vec<serde_json::Value> = r
        .results
        .iter()
        .filter_map(|x| Some((x, x.landing_lat_deg?, x.landing_lon_deg?)))
        .map(|(x, la, lo)| serde_json::json!({"type": "Feature", "properties": {"run": x.run, "landing_speed_m_s": x.landing_speed_m_s}, "geometry": {"type": "Point", "coordinates": [round(lo, 6), round(la, 6)]}}))
        .collect();
    if let Some(f) = &r.footprint {
        features.push(serde_json::json!({"type": "Feature", "properties": {"name": "mean landing point", "radius95_km": f.radius95_km}, "geometry": {"type": "Point", "coordinates": [round(f.mean_lon_deg, 6), round(f.mean_lat_deg, 6)]}}));
    }
    write_file(
        dir,
        "landings.geojson",
        &pretty(&serde_json::json!({"type": "FeatureCollection", "features": features})),
    )
}
