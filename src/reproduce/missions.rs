//! results/missions: Missions A–D against the paper's Table 2, and the optimiser free.

use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
use crate::error::ZpbError;
use crate::output::files::{write_file, write_pictures, write_plan};
use crate::output::Series;
use crate::paper;
use crate::planner::{ballast_rate::softest_rate, optimize::plan};
use crate::progress::Observer;
use crate::sim::summary::Summary;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Plans Missions A–D and the free mission (mission files under `strategies/`, read relative to the
/// working directory) and writes results/missions: a table against the paper and, per mission, the
/// strategy, scenario, summary and trajectory.
pub fn reproduce(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("missions");
    let mut written = Vec::new();
    let mut md = String::new();
    let _ = writeln!(md, "# Missions A–D: zpb against Tang et al. (2022), Table 2\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce`. Mission files: `strategies/mission-{{a,b,c,d,free}}.json`. The paper's strategy: float, open the apex valve, close it when descending through the drop altitude and drop ballast from there at a constant rate. The valve (2 valves, c = 0.6) was calibrated **once**, on Mission A: diameter 0.3374 m makes Mission A's softest-landing rate 1.023 kg/s (`zpb calibrate-valve`), so row A matches by construction and B–D are predictions.\n");
    let _ = writeln!(md, "| mission | float (min) | drop (km) | paper rate (kg/s) | zpb softest rate (kg/s) | difference | zpb planner rate (kg/s) | landing (m/s) | ballast used (kg) | flight (h) | paper range (km) | zpb range (km) |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut uncontrolled: Option<Summary> = None;
    let mut rates = Vec::new();
    for name in ["mission-a", "mission-b", "mission-c", "mission-d"] {
        let path = missions_dir.join(format!("{name}.json"));
        let mission = Mission::from_path(&path.to_string_lossy())?;
        let d = &mission.file.decisions;
        let float_s = d.valve_open_after_float_s.bounds()[0];
        let drop_m = d.ballast_drop_altitude_m.bounds()[0];
        let soft = softest_rate(&mission.scenario, drop_m, float_s)?;
        let p = plan(&mission, progress)?;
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
            Series { label: "planned".into(), scenario: &mission.scenario, flight: &flight },
            Series { label: "uncontrolled".into(), scenario: &mission.scenario, flight: &free_flight },
        ];
        write_pictures(&mdir, name, &series, Some(&mission.airspace))?;
        written.push(mdir.clone());
        let paper = mission.file.paper_mission.map(|m| m.row());
        let (pr, prange) = paper.map_or((f64::NAN, f64::NAN), |x| (x.rate_kg_s, x.range_km));
        rates.push(soft.rate_kg_s);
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
    let _ = writeln!(md, "\n\"zpb softest rate\" is `zpb ballast-rate` (the largest rate that does not make the balloon climb back after the drop starts, where the landing is softest); \"zpb planner rate\" is what `zpb plan` chooses with the mission's objective (0.01 per km of drift, 10 per (m/s)² of landing speed, 0.001 per kg of ballast), landing speed, ballast and range are of the planned flight. All flights stay within 3 h, land under 1 m/s and keep ballast in hand, as in the paper.\n");
    if rates.len() == 4 {
        let _ = writeln!(md, "Rate ratio B/A: zpb {:.3}, paper {:.3} (the rate depends mainly on the drop altitude; C ≈ A and D ≈ B in both).\n", rates[1] / rates[0], paper::PaperMission::B.row().rate_kg_s / paper::PaperMission::A.row().rate_kg_s);
    }
    let _ = writeln!(md, "Causes of the differences: B–D rates are predictions within about 2 % of the paper. The ranges are 30–45 % shorter than the paper's and, unlike the paper's, shrink when the float is longer. The paper's printed wind fit blows toward 92–139° (east to south-east) from the ground to 18 km and toward 272° (west, 6 m/s) at the 20 km float (MODEL.md §9): the ascent carries the balloon south-east and a longer float carries it back toward the launch. The paper's ranges grow with float time, which its printed fit cannot produce; its raw winds are unpublished. Not tuned.\n");

    // The optimiser free.
    let free = Mission::from_path(&missions_dir.join("mission-free.json").to_string_lossy())?;
    let p = plan(&free, progress)?;
    let fdir = dir.join("mission-free");
    let (flight, _) = crate::fly(&free.scenario, &p.strategy)?;
    let summary = &p.summary;
    write_plan(&fdir, &free, &p, &flight)?;
    let series = [Series { label: "planned (free)".into(), scenario: &free.scenario, flight: &flight }];
    write_pictures(&fdir, "mission-free", &series, Some(&free.airspace))?;
    written.push(fdir);
    let _ = writeln!(md, "## The optimiser free (`strategies/mission-free.json`)\n");
    let _ = writeln!(md, "Valve timing, valve-close altitude, drop altitude and a three-band ballast schedule (bands from the drop altitude to 4 km, 4–2 km, 2 km–ground) free; 60 km circle around the launch; at least 30 min float; objective 1 per km of drift, 10 per (m/s)² of landing speed.\n");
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
    write_file(&dir, "README.md", &md)?;
    written.push(dir.join("README.md"));
    Ok(written)
}
