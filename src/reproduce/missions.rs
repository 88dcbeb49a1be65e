//! results/missions: Missions A–D against the paper's Table 2, and the optimiser free.

use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
use crate::error::ZpbError;
use crate::output::files::{write_file, write_pictures, write_plan};
use crate::output::Series;
use crate::paper::{self, PaperMission};
use crate::planner::ballast_rate::softest_rate;
use crate::planner::optimize::{plan, plan_each};
use crate::progress::Observer;
use crate::reproduce::extent;
use crate::sim::summary::Summary;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Plans Missions A–D and the free mission (mission files under `strategies/`, read relative to the
/// working directory) and writes results/missions: a table against the paper and, per mission, the
/// strategy, scenario, summary and trajectory.
/// The numbers of the missions run that the index cites.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionFigures {
    /// Per Table 2 mission: its softest-landing rate (kg/s) and the planned flight's summary.
    pub missions: Vec<(PaperMission, f64, Summary)>,
    /// The free optimiser's planned flight.
    pub free: Summary,
}

pub fn reproduce(
    out: &Path,
    missions_dir: &Path,
    progress: &dyn Observer,
) -> Result<(Vec<PathBuf>, MissionFigures), ZpbError> {
    let dir = out.join("missions");
    let mut written = Vec::new();
    let mut md = String::new();
    let mut intro = String::from("# Missions A–D: zpb against Tang et al. (2022), Table 2\n\n");
    let _ = writeln!(md, "| mission | float (min) | drop (km) | paper rate (kg/s) | zpb softest rate (kg/s) | difference | zpb planner rate (kg/s) | landing (m/s) | ballast used (kg) | flight (h) | paper range (km) | zpb range (km) |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut uncontrolled: Option<Summary> = None;
    let mut rates = Vec::new();
    let mut figures = Vec::new();
    let names = ["mission-a", "mission-b", "mission-c", "mission-d"];
    let missions: Vec<Mission> = names
        .iter()
        .map(|name| Mission::from_path(missions_dir.join(format!("{name}.json"))))
        .collect::<Result<_, _>>()?;
    // The four plans side by side (the files are written in order below).
    let plans = plan_each(&missions, progress)?;
    for ((name, mission), p) in names.into_iter().zip(missions).zip(plans) {
        let d = &mission.decisions;
        let float_s = d.valve_open_after_float_s.bounds()[0];
        let drop_m = d.ballast_drop_altitude_m.bounds()[0];
        let soft = softest_rate(&mission.scenario, drop_m, float_s)?;
        let planner_rate = match &p.strategy {
            Strategy::Timed { ballast, .. } => ballast.first().map_or(f64::NAN, |b| b.rate_kg_s),
            _ => f64::NAN,
        };
        let mdir = dir.join(name);
        let (flight, _) = crate::fly(&mission.scenario, &p.strategy)?;
        let summary = &p.summary;
        write_plan(&mdir, &mission, &p, &flight)?;
        let (free_flight, free_summary) = crate::fly(&mission.scenario, &Strategy::None {})?;
        let series = [
            Series {
                label: "planned".into(),
                scenario: &mission.scenario,
                flight: &flight,
                kind: crate::output::TrackKind::Planned,
            },
            Series {
                label: "uncontrolled".into(),
                scenario: &mission.scenario,
                flight: &free_flight,
                kind: crate::output::TrackKind::Uncontrolled,
            },
        ];
        write_pictures(&mdir, name, &series, Some(mission.airspace()))?;
        written.push(mdir.clone());
        let paper = mission.paper_mission.map(|m| m.row());
        let (pr, prange) = paper.map_or((f64::NAN, f64::NAN), |x| (x.rate_kg_s, x.range_km));
        rates.push(soft.rate_kg_s);
        if let Some(m) = mission.paper_mission {
            figures.push((m, soft.rate_kg_s, p.summary.clone()));
        }
        let _ = writeln!(
            md,
            "| {} | {:.0} | {:.0} | {:.3} | {:.4} | {:+.1} % | {:.4} | {:.3} | {:.0} | {:.2} | {:.2} | {:.2} |",
            name.trim_start_matches("mission-").to_uppercase(),
            float_s / 60.0,
            drop_m / 1000.0,
            pr,
            soft.rate_kg_s,
            (soft.rate_kg_s / pr - 1.0) * 100.0,
            planner_rate,
            summary.landing_speed_m_s.unwrap_or(f64::NAN),
            summary.ballast_dropped_kg,
            summary.flight_time_s / 3600.0,
            prange,
            summary.range_km
        );
        if uncontrolled.is_none() {
            uncontrolled = Some(free_summary);
        }
    }
    if let Some(u) = &uncontrolled {
        let _ = writeln!(
            md,
            "| uncontrolled | — | — | — | — | — | — | {:.3} | 0 | {:.2} | {} | {:.2} |",
            u.landing_speed_m_s.unwrap_or(f64::NAN),
            u.flight_time_s / 3600.0,
            paper::baseline::RANGE_KM,
            u.range_km
        );
    }
    let first = Mission::from_path(missions_dir.join("mission-a.json"))?;
    let valves = &first.scenario.setup.system;
    let calibrated = crate::planner::calibrate::CALIBRATION_MISSION;
    let _ = writeln!(intro, "Regenerate with `cargo run --release -- reproduce`. Mission files: `strategies/mission-{{a,b,c,d,free}}.json`. The paper's strategy: float, open the apex valve, close it when descending through the drop altitude and drop ballast from there at a constant rate. The valve ({} valves, c = {}) was calibrated **once**, on Mission {calibrated:?}: diameter {} m makes its softest-landing rate {} kg/s (`zpb calibrate-valve`), so row {calibrated:?} matches by construction and the others are predictions.\n", valves.valve_count, valves.valve_coefficient, valves.valve_diameter_m, calibrated.row().rate_kg_s);
    let w = &first.objective;
    let all_ok = figures.iter().all(|(m, _, s): &(PaperMission, f64, Summary)| {
        s.flight_time_s / 3600.0 < m.row().max_flight_time_h
            && s.landing_speed_m_s.is_some_and(|v| v < 1.0)
            && s.ballast_final_kg > 0.0
    });
    let _ = writeln!(md, "\n\"zpb softest rate\" is `zpb ballast-rate` (the largest rate that does not make the balloon climb back after the drop starts, where the landing is softest); \"zpb planner rate\" is what `zpb plan` chooses with the mission's objective ({} per km of drift, {} per (m/s)² of landing speed, {} per kg of ballast), landing speed, ballast and range are of the planned flight. {}\n", w.drift_weight_per_km, w.landing_speed_weight, crate::planner::assess::BALLAST_WEIGHT_PER_KG, if all_ok { "All flights stay within the paper's 3 h, land under 1 m/s and keep ballast in hand, as in the paper." } else { "NOT every flight stays within 3 h, lands under 1 m/s and keeps ballast in hand (see the table)." });
    if rates.len() == 4 {
        let _ = writeln!(md, "Rate ratio B/A: zpb {:.3}, paper {:.3} (the rate depends mainly on the drop altitude; C ≈ A and D ≈ B in both).\n", rates[1] / rates[0], paper::PaperMission::B.row().rate_kg_s / paper::PaperMission::A.row().rate_kg_s);
    }
    let predicted = figures.iter().filter(|(m, _, _)| *m != calibrated);
    let worst = predicted.map(|(m, r, _)| (r / m.row().rate_kg_s - 1.0).abs()).fold(0.0, f64::max);
    let shorter: Vec<f64> = figures.iter().map(|(m, _, s)| 1.0 - s.range_km / m.row().range_km).collect();
    let (lo, hi) = extent(shorter);
    let fit = crate::environment::wind::WindProfile::PaperFit(Default::default());
    let (l0, l1) = extent((0..=18).map(|k| fit.at(k as f64 * 1000.0).toward_deg()));
    let float_wind = fit.at(20_000.0);
    let (d20, s20) = (float_wind.toward_deg(), float_wind.speed_m_s());
    let _ = writeln!(md, "Causes of the differences: the predicted rates are within {:.1} % of the paper. The ranges are {:.0}–{:.0} % shorter than the paper's and, unlike the paper's, shrink when the float is longer. The paper's printed wind fit blows toward {l0:.0}–{l1:.0}° from the ground to 18 km and toward {d20:.0}° ({s20:.1} m/s) at the 20 km float (docs/MODEL.md §9): the ascent carries the balloon one way and a longer float carries it back toward the launch. The paper's ranges grow with float time, which its printed fit cannot produce; its raw winds are unpublished. Not tuned.\n", worst * 100.0, lo * 100.0, hi * 100.0);

    // The optimiser free.
    let free = Mission::from_path(missions_dir.join("mission-free.json"))?;
    let p = plan(&free, progress)?;
    let fdir = dir.join("mission-free");
    let (flight, _) = crate::fly(&free.scenario, &p.strategy)?;
    let summary = &p.summary;
    write_plan(&fdir, &free, &p, &flight)?;
    let series = [Series {
        label: "planned (free)".into(),
        scenario: &free.scenario,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    }];
    write_pictures(&fdir, "mission-free", &series, Some(free.airspace()))?;
    written.push(fdir);
    let _ = writeln!(md, "## The optimiser free (`strategies/mission-free.json`)\n");
    let edges: Vec<String> =
        free.decisions.ballast_rate.lower_edges_m().iter().map(|e| format!("{:.0} km", e / 1000.0)).collect();
    let region = match free.airspace() {
        crate::environment::airspace::Airspace::Circle { radius_km, .. } => format!("{radius_km} km circle"),
        crate::environment::airspace::Airspace::Polygon { vertices, .. } => {
            format!("polygon of {} vertices", vertices.len() - 1)
        }
    };
    let fw = &free.objective;
    let _ = writeln!(md, "Valve timing, valve-close altitude, drop altitude and a {}-band ballast schedule (band edges at {}) free; {region}; at least {:.0} min float; objective {} per km of drift, {} per (m/s)² of landing speed.\n", edges.len() + 1, edges.join(", "), free.requirements.min_float_s / 60.0, fw.drift_weight_per_km, fw.landing_speed_weight);
    let _ = writeln!(
        md,
        "| plan | feasible | range (km) | farthest (km) | landing (m/s) | flight (h) | ballast used (kg) |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|");
    let _ = writeln!(
        md,
        "| planner | {} | {:.2} | {:.2} | {:.3} | {:.2} | {:.0} |",
        p.feasible,
        summary.range_km,
        summary.max_distance_km,
        summary.landing_speed_m_s.unwrap_or(f64::NAN),
        summary.flight_time_s / 3600.0,
        summary.ballast_dropped_kg
    );
    let _ = writeln!(
        md,
        "\nStrategy found ({} Nelder–Mead iterations, {} flights): `{}`.\n",
        p.iterations,
        p.evaluations,
        serde_json::to_string(&p.strategy).unwrap_or_default()
    );
    let _ = writeln!(
        md,
        "Requirements: {}.\n",
        p.requirements
            .iter()
            .map(|r| format!("{} margin {:.3}", r.kind.as_str(), r.margin))
            .collect::<Vec<_>>()
            .join(", ")
    );
    write_file(&dir, "README.md", &(intro + &md))?;
    written.push(dir.join("README.md"));
    Ok((written, MissionFigures { missions: figures, free: p.summary.clone() }))
}
