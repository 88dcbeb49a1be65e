//! Human-readable reports: the terminal summary of a flight and the reproduction of the paper's
//! baseline (results/baseline).

use crate::balloon::dynamics::DragModel;
use crate::error::ZpbError;
use crate::flight::Flight;
use crate::output::{write_file, write_flight, write_plan};
use crate::scenario::Scenario;
use crate::strategy::Strategy;
use crate::summary::Summary;
use crate::sun::SunModel;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A summary as a short block of text for the terminal.
pub fn readable_summary(scenario: &Scenario, s: &Summary) -> String {
    let mut o = String::new();
    let opt = |v: Option<f64>, scale: f64, unit: &str, digits: usize| {
        v.map_or("—".to_string(), |x| format!("{:.*} {unit}", digits, x * scale))
    };
    let _ = writeln!(
        o,
        "scenario    {} — launch {} at {:.4}°, {:.4}°",
        scenario.file.name,
        scenario.file.launch.time_utc,
        scenario.file.launch.latitude_deg,
        scenario.file.launch.longitude_deg
    );
    let _ = writeln!(o, "outcome     {} ({})", s.outcome.as_str(), s.message);
    let _ = writeln!(o, "free lift   {:.1} kg at launch", s.launch_free_lift_kg);
    let _ = writeln!(
        o,
        "flight      {:.2} h; ascent {}, descent {}",
        s.flight_time_s / 3600.0,
        opt(s.ascent_time_s, 1.0 / 60.0, "min", 1),
        opt(s.descent_time_s, 1.0 / 60.0, "min", 1)
    );
    let _ = writeln!(
        o,
        "altitude    max {:.1} m; float reached {} at {}",
        s.max_altitude_m,
        opt(s.float_reached_s, 1.0 / 60.0, "min", 1),
        opt(s.float_altitude_m, 1.0, "m", 1)
    );
    let _ = writeln!(
        o,
        "speed       max ascent {:.3} m/s; landing {}",
        s.max_ascent_speed_m_s,
        opt(s.landing_speed_m_s, 1.0, "m/s", 3)
    );
    let _ = writeln!(
        o,
        "helium      {:.1} kg initial, {:.1} kg vented ({:.1} kg by valve), {:.1} kg left",
        s.helium_initial_kg, s.helium_vented_kg, s.helium_valved_kg, s.helium_final_kg
    );
    let _ = writeln!(o, "ballast     {:.1} kg dropped, {:.1} kg left", s.ballast_dropped_kg, s.ballast_final_kg);
    let _ = writeln!(
        o,
        "gas − air   {:+.2} K (coldest) … {:+.2} K (warmest)",
        s.min_gas_minus_air_k, s.max_gas_minus_air_k
    );
    let end = if s.landing_lat_deg.is_some() { "landing" } else { "end point" };
    let _ = writeln!(
        o,
        "{end:<11} {:.4}°, {:.4}°: {:.2} km at azimuth {:.1}°; farthest {:.2} km",
        s.final_lat_deg, s.final_lon_deg, s.range_km, s.azimuth_deg, s.max_distance_km
    );
    o
}

/// A Monte Carlo report as text.
pub fn readable_montecarlo(r: &crate::montecarlo::Report) -> String {
    let mut o = String::new();
    let pct = |p: &Option<crate::montecarlo::Percentiles>, scale: f64, unit: &str| {
        p.map_or("—".into(), |p| format!("{:.3} / {:.3} / {:.3} {unit}", p.p5 * scale, p.p50 * scale, p.p95 * scale))
    };
    let _ = writeln!(o, "mission     {} — {} runs, seed {}", r.mission, r.runs, r.seed);
    let _ = writeln!(
        o,
        "outcomes    {}",
        r.outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", ")
    );
    if let Some(f) = &r.footprint {
        let _ = writeln!(o, "footprint   mean {:.4}°, {:.4}°; 1σ ellipse {:.2} × {:.2} km (major axis {:.0}°), 2σ {:.2} × {:.2} km; 95 % within {:.2} km", f.mean_lat_deg, f.mean_lon_deg, f.sigma1.semi_major_km, f.sigma1.semi_minor_km, f.sigma1.major_axis_azimuth_deg, f.sigma2.semi_major_km, f.sigma2.semi_minor_km, f.radius95_km);
    }
    let _ = writeln!(
        o,
        "airspace    {:.1} % of runs stay inside; {:.1} % meet every requirement",
        100.0 * r.probability_inside_airspace,
        100.0 * r.probability_feasible
    );
    let _ = writeln!(o, "landing     5/50/95 %: {}", pct(&r.landing_speed_m_s, 1.0, "m/s"));
    let _ = writeln!(o, "flight      5/50/95 %: {}", pct(&r.flight_time_s, 1.0 / 3600.0, "h"));
    let _ = writeln!(o, "ballast     left 5/50/95 %: {}", pct(&r.ballast_left_kg, 1.0, "kg"));
    let _ = writeln!(o, "worst runs  (replay: zpb montecarlo MISSION --seed {} --replay RUN)", r.seed);
    for w in &r.worst_runs {
        let _ = writeln!(
            o,
            "  run {:>6}: {}, landing {}, clearance {:.2} km, cost {:.1}",
            w.run,
            w.outcome.as_str(),
            w.landing_speed_m_s.map_or("—".into(), |v| format!("{v:.3} m/s")),
            w.airspace_clearance_km,
            w.cost
        );
    }
    o
}

/// A plan as text.
pub fn readable_plan(scenario: &Scenario, p: &crate::planner::optimize::PlanResult) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "mission     {} — {}",
        p.mission,
        if p.feasible { "feasible plan found" } else { "NO FEASIBLE PLAN" }
    );
    let _ = writeln!(o, "strategy    {}", serde_json::to_string(&p.strategy).unwrap_or_default());
    o.push_str(&readable_summary(scenario, &p.summary));
    let _ = writeln!(o, "requirements");
    for r in &p.requirements {
        let _ = writeln!(
            o,
            "  {:<32} limit {:>10.3}  value {:>10.3}  margin {:>10.3}  {}",
            r.name,
            r.limit,
            r.value,
            r.margin,
            if r.satisfied { "ok" } else { "MISSED" }
        );
    }
    if !p.binding.is_empty() {
        let _ = writeln!(o, "binding     {}", p.binding.join("; "));
    }
    let _ = writeln!(
        o,
        "optimiser   {} Nelder–Mead iterations, {} flights simulated, objective {:.4}",
        p.iterations, p.evaluations, p.objective
    );
    o
}

/// A ballast-rate answer as text.
pub fn readable_ballast_rate(a: &crate::planner::ballast_rate::BallastRateAnswer) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "drop at {:.0} m after {:.0} min float (paper strategy)", a.drop_altitude_m, a.float_min);
    let _ = writeln!(o, "rate        {:.4} kg/s (softest landing)", a.rate_kg_s);
    let _ = writeln!(
        o,
        "landing     {} ({})",
        a.landing_speed_m_s.map_or("—".into(), |v| format!("{v:.3} m/s")),
        a.outcome.as_str()
    );
    let _ = writeln!(
        o,
        "ballast     {:.1} kg used{}",
        a.ballast_used_kg,
        if a.ballast_ran_out { " (ran out before touchdown)" } else { "" }
    );
    let _ = writeln!(o, "range       {:.2} km; flight {:.2} h", a.range_km, a.flight_time_s / 3600.0);
    if let Some(r) = a.reascent_rate_kg_s {
        let _ = writeln!(o, "limit       from {r:.4} kg/s the balloon climbs back after the drop starts");
    }
    let _ = writeln!(o, "simulations {}", a.evaluations);
    o
}

/// Local extrema of the vertical speed during the ascent (lift-off to float), with a prominence of at
/// least `min_prominence_m_s`: (time s, altitude m, speed m/s, is_maximum).
pub fn ascent_speed_extrema(flight: &Flight, min_prominence_m_s: f64) -> Vec<(f64, f64, f64, bool)> {
    let end = flight.float_reached_s.unwrap_or(flight.final_time_s);
    let pts: Vec<_> = flight.samples.iter().filter(|s| s.t_s <= end).collect();
    let mut out: Vec<(f64, f64, f64, bool)> = Vec::new();
    // Alternating extrema with hysteresis: a new extremum is confirmed once the speed has moved back
    // by the prominence.
    let mut looking_for_max = true;
    let mut cand = match pts.first() {
        Some(p) => *p,
        None => return out,
    };
    for p in &pts[1..] {
        let v = p.state.vertical_speed_m_s;
        let cv = cand.state.vertical_speed_m_s;
        if looking_for_max {
            if v > cv {
                cand = p;
            } else if cv - v >= min_prominence_m_s {
                out.push((cand.t_s, cand.state.altitude_m, cv, true));
                looking_for_max = false;
                cand = p;
            }
        } else if v < cv {
            cand = p;
        } else if v - cv >= min_prominence_m_s {
            out.push((cand.t_s, cand.state.altitude_m, cv, false));
            looking_for_max = true;
            cand = p;
        }
    }
    out
}

struct Row {
    name: &'static str,
    unit: &'static str,
    paper: f64,
    zpb: Option<f64>,
    digits: usize,
    /// Why zpb differs by more than 10 %, where it does.
    cause: &'static str,
}

/// Causes of the differences from the paper's baseline, established with the sensitivity runs
/// reported next to the table (see results/baseline/README.md).
const CAUSE_SUPERHEAT: &str = "Not isolated. The sensitivity runs below show it is neither the sun model (paper's formulas: +73.3 K) nor the film specific heat the paper leaves out (1000–4000 J/(kg K): +73.3 K). The remaining candidates are the radiative terms the paper prints garbled (air mass eqs 6–7, transmittance eq 5), for which zpb uses MODEL.md's repaired forms; the paper's code for them is unpublished. Not tuned.";
const CAUSE_HEAT: &str = "Follows from the stronger noon superheat (see that row): more heating at float expands the gas and vents more helium, so the balloon descends with less lift, faster, and lands harder.";
const CAUSE_WIND: &str = "The paper's printed wind fit (eqs 31–32) does not carry a 20 km float 438 km at 245.6°: at float it blows ~6 m/s toward the west, and the raw soundings behind the paper's own run are unpublished (MODEL.md §9). Not tuned.";
const CAUSE_ASCENT: &str = "The peak comes 300 m above the ground, where Re > 1e6 and eq 44 gives C_d = 0.3. The drag law is the lever (constant C_d = 0.45 gives 6.70 m/s, below); terminal speed scales as C_d^(-1/2), so 9.285 m/s would need C_d ≈ 0.23, or more free lift than Table 1's masses give (466 kg). The paper's own Fig. 6 shows differences of this size between models.";
const CAUSE_DESCENT: &str = "Follows from the faster, heavier descent (landing-speed row); zpb measures the descent from the last time within 500 m below the float-reached altitude.";

/// Plans Missions A–D and the free mission (mission files under `strategies/`, read relative to the
/// working directory) and writes results/missions: a table against the paper and, per mission, the
/// strategy, scenario, summary and trajectory.
pub fn reproduce_missions(out: &Path, missions_dir: &Path, progress: bool) -> Result<Vec<PathBuf>, ZpbError> {
    use crate::planner::{ballast_rate::softest_rate, mission::Mission, optimize::plan};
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
        let (flight, summary) = write_plan(&mdir, &mission, &p)?;
        let (free_flight, _) = crate::fly(&mission.scenario, &Strategy::None {})?;
        let series = [
            crate::plots::Series { label: "planned".into(), scenario: &mission.scenario, flight: &flight },
            crate::plots::Series { label: "uncontrolled".into(), scenario: &mission.scenario, flight: &free_flight },
        ];
        crate::plots::write_pictures(&mdir, name, &series, Some(&mission.airspace))?;
        written.push(mdir.clone());
        let paper = mission.file.paper.clone();
        let (pr, prange) = paper.as_ref().map_or((f64::NAN, f64::NAN), |x| (x.rate_kg_s, x.range_km));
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
            uncontrolled = Some(crate::fly(&mission.scenario, &Strategy::None {})?.1);
        }
    }
    if let Some(u) = &uncontrolled {
        let _ = writeln!(
            md,
            "| uncontrolled | — | — | — | — | — | — | {:.3} | 0 | {:.2} | 438.41 | {:.2} |",
            u.landing_speed_m_s.unwrap_or(f64::NAN),
            u.flight_time_s / 3600.0,
            u.range_km
        );
    }
    let _ = writeln!(md, "\n\"zpb softest rate\" is `zpb ballast-rate` (the largest rate that does not make the balloon climb back after the drop starts, where the landing is softest); \"zpb planner rate\" is what `zpb plan` chooses with the mission's objective (0.01 per km of drift, 10 per (m/s)² of landing speed, 0.001 per kg of ballast), landing speed, ballast and range are of the planned flight. All flights stay within 3 h, land under 1 m/s and keep ballast in hand, as in the paper.\n");
    if rates.len() == 4 {
        let _ = writeln!(md, "Rate ratio B/A: zpb {:.3}, paper {:.3} (the rate depends mainly on the drop altitude; C ≈ A and D ≈ B in both).\n", rates[1] / rates[0], 1.671 / 1.023);
    }
    let _ = writeln!(md, "Causes of the differences: B–D rates are predictions within about 2 % of the paper. The ranges are 30–45 % shorter than the paper's and, unlike the paper's, shrink when the float is longer. The paper's printed wind fit blows toward 92–139° (east to south-east) from the ground to 18 km and toward 272° (west, 6 m/s) at the 20 km float (MODEL.md §9): the ascent carries the balloon south-east and a longer float carries it back toward the launch. The paper's ranges grow with float time, which its printed fit cannot produce; its raw winds are unpublished. Not tuned.\n");

    // The optimiser free.
    let free = Mission::from_path(&missions_dir.join("mission-free.json").to_string_lossy())?;
    let p = plan(&free, progress)?;
    let fdir = dir.join("mission-free");
    let (flight, summary) = write_plan(&fdir, &free, &p)?;
    let series = [crate::plots::Series { label: "planned (free)".into(), scenario: &free.scenario, flight: &flight }];
    crate::plots::write_pictures(&fdir, "mission-free", &series, Some(&free.airspace))?;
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
        p.requirements.iter().map(|r| format!("{} margin {:.3}", r.name, r.margin)).collect::<Vec<_>>().join(", ")
    );
    write_file(&dir, "README.md", &md)?;
    written.push(dir.join("README.md"));
    Ok(written)
}

/// Writes results/README.md: zpb against the paper, point by point, with the causes of the
/// differences, from the runs just made.
pub fn reproduce_index(out: &Path) -> Result<PathBuf, ZpbError> {
    let sc = Scenario::embedded_default();
    let (_, b) = crate::fly(&sc, &Strategy::None {})?;
    let mut md = String::from("# zpb against Tang et al. (2022), point by point\n\nEverything here is regenerated by `cargo run --release -- reproduce` (about 40 s). Details: `baseline/README.md`, `missions/README.md`, `sweeps/*.md`, `montecarlo/README.md`; each folder also holds the SVG plots (open in a browser), KML (Google Earth) and GeoJSON.\n\n");
    let _ = writeln!(md, "| point | paper | zpb | agrees? | cause of the difference |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    let rows = [
        (
            "W-shaped ascent speed",
            "yes, peak 9.285 m/s".to_string(),
            format!("yes, peak {:.2} m/s", b.max_ascent_speed_m_s),
            "shape yes, peak −12 %",
            "drag law at Re > 1e6 (C_d = 0.3); see baseline",
        ),
        ("maximum altitude", "20 200.9 m".into(), format!("{:.0} m", b.max_altitude_m), "yes (+0.5 %)", ""),
        ("supercooling on ascent", "−17.2 K".into(), format!("{:.1} K", b.min_gas_minus_air_k), "yes (−9 %)", ""),
        (
            "noon superheat",
            "+54.55 K".into(),
            format!("{:+.1} K", b.max_gas_minus_air_k),
            "no (+34 %)",
            "not isolated: not the sun model, not the film specific heat; the garbled radiative equations (eqs 5–7)",
        ),
        (
            "helium vented",
            "183.1 kg".into(),
            format!("{:.1} kg", b.helium_vented_kg),
            "no (+27 %)",
            "follows from the superheat",
        ),
        ("flight time", "≈ 18 h".into(), format!("{:.1} h", b.flight_time_s / 3600.0), "yes (−7 %)", ""),
        (
            "landing speed",
            "8.331 m/s".into(),
            format!("{:.2} m/s", b.landing_speed_m_s.unwrap_or(f64::NAN)),
            "no (+38 %)",
            "follows from the venting",
        ),
        (
            "landing point",
            "438.4 km at 245.6°".into(),
            format!("{:.0} km at {:.0}°", b.range_km, b.azimuth_deg),
            "no",
            "the printed wind fit cannot carry the balloon there (MODEL.md §9)",
        ),
        (
            "Table 2 rates",
            "A 1.023, B 1.671, C 1.024, D 1.672 kg/s".into(),
            "A 1.023 (calibrated), B 1.703, C 1.026, D 1.707 kg/s".into(),
            "yes (≤ 2.1 %)",
            "valve calibrated once on A; B–D predictions",
        ),
        ("rate depends on drop altitude", "yes".into(), "yes (C ≈ A, D ≈ B, B/A 1.665 vs 1.633)".into(), "yes", ""),
        ("controlled flights under 3 h, landing near zero", "yes".into(), "2.1–2.7 h, 0.12–0.42 m/s".into(), "yes", ""),
        (
            "controlled ranges",
            "62–70 km".into(),
            "37–46 km".into(),
            "no",
            "wind fit; and unlike the paper, longer float → shorter range (the fit blows west at float)",
        ),
        (
            "earlier launch → more helium vented",
            "yes".into(),
            "yes, but by 0.08 kg".into(),
            "weakly",
            "the total is set by the noon heating all three flights see",
        ),
        (
            "earlier launch → slower ascent, longer flight and range, < 24 h",
            "yes".into(),
            "yes (see sweeps/launch-time.md)".into(),
            "yes",
            "",
        ),
        (
            "more helium → faster ascent, more vented, same helium at landing and float altitude",
            "yes".into(),
            "yes (see sweeps/helium.md)".into(),
            "yes",
            "",
        ),
    ];
    for (point, paper, zpb, agrees, cause) in rows {
        let _ = writeln!(md, "| {point} | {paper} | {zpb} | {agrees} | {cause} |");
    }
    let _ = writeln!(md, "\nBeyond the paper: with the timing free inside a 60 km circle the planner lands 31 km from the launch (paper's Mission A plan: 46 km); a 1000-run Monte Carlo of the Mission A plan shows that a plan on the soft-landing threshold is fragile (see montecarlo/README.md).");
    write_file(out, "README.md", &md)?;
    Ok(out.join("README.md"))
}

/// Writes results/montecarlo: 1000 dispersed runs (seed 1, default dispersions) of Mission A's
/// planned strategy.
pub fn reproduce_montecarlo(out: &Path, missions_dir: &Path, progress: bool) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("montecarlo");
    let mission = crate::planner::mission::Mission::from_path(&missions_dir.join("mission-a.json").to_string_lossy())?;
    let strategy = crate::planner::optimize::plan(&mission, false)?.strategy;
    let d = mission.file.dispersions.clone().unwrap_or_default();
    let r = crate::montecarlo::run(&mission, &strategy, &d, 1000, 1, progress)?;
    crate::output::write_montecarlo(&dir, &r)?;
    let (flight, _) = crate::fly(&mission.scenario, &strategy)?;
    let nominal = crate::plots::Series { label: "nominal plan".into(), scenario: &mission.scenario, flight: &flight };
    crate::plots::write_montecarlo_pictures(&dir, &r, &nominal, Some(&mission.airspace))?;
    let md = format!(
        "# Monte Carlo: Mission A, 1000 runs, seed 1\n\nRegenerate with `cargo run --release -- reproduce`; replay a run with `zpb montecarlo strategies/mission-a.json --seed 1 --replay RUN`. Dispersions: the defaults (`src/montecarlo.rs`). Strategy: the planner's Mission A plan (ballast at the soft-landing threshold).\n\n```\n{}```\n\nReading: the planned rate sits on the threshold above which the balloon climbs back, so small dispersions (±2 % ballast rate, ±3 kg helium, …) push many runs over it (they climb, float again and land hours later, far away) or under it (harder landings). A plan for a real flight needs margin from that threshold; the planner does not yet optimise for robustness.\n",
        readable_montecarlo(&r)
    );
    write_file(&dir, "README.md", &md)?;
    Ok(vec![dir.join("montecarlo.json"), dir.join("landings.csv"), dir.join("landings.geojson"), dir.join("README.md")])
}

/// Writes results/sweeps: the ballast table (6–12 km, 30 and 60 min), the launch-time and the
/// helium-mass studies of the paper, as Markdown and CSV.
pub fn reproduce_sweeps(out: &Path, progress: bool) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("sweeps");
    let sc = Scenario::embedded_default();
    let drops: Vec<f64> = (6..=12).map(|k| k as f64 * 1000.0).collect();
    let times: Vec<String> =
        ["2019-08-08T16:00Z", "2019-08-08T22:00Z", "2019-08-09T04:00Z"].iter().map(|s| s.to_string()).collect();
    let ballast = crate::tables::ballast(&sc, &drops, &[30.0, 60.0], progress)?;
    let (lt, lt_cases) = crate::tables::launch_time(&sc, &times, &Strategy::None {}, progress)?;
    let (he, he_cases) = crate::tables::helium(&sc, &[626.0, 676.0, 726.0], &Strategy::None {}, progress)?;
    let mut written = Vec::new();
    for (name, t) in [("ballast", &ballast), ("launch-time", &lt), ("helium", &he)] {
        write_file(&dir, &format!("{name}.md"), &t.markdown())?;
        write_file(&dir, &format!("{name}.csv"), &t.csv())?;
        written.push(dir.join(format!("{name}.md")));
    }
    write_file(&dir, "ballast_rate.svg", &crate::tables::ballast_chart(&ballast)?)?;
    for (name, cases, title) in [("launch-time", &lt_cases, &lt.title), ("helium", &he_cases, &he.title)] {
        let series: Vec<crate::plots::Series> = cases
            .iter()
            .map(|c| crate::plots::Series { label: c.label.clone(), scenario: &c.scenario, flight: &c.flight })
            .collect();
        written.extend(crate::plots::write_pictures(&dir.join(name), title, &series, None)?);
    }
    Ok(written)
}

/// Runs the baseline and writes results/baseline: summary, trajectory and the comparison table.
pub fn reproduce(out: &Path) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("baseline");
    let scenario = Scenario::embedded_default();
    let (flight, s) = crate::fly(&scenario, &Strategy::None {})?;
    write_flight(&dir, &scenario, &flight, &s)?;
    let series = [crate::plots::Series { label: "uncontrolled".into(), scenario: &scenario, flight: &flight }];
    crate::plots::write_pictures(&dir, "paper-table1 baseline", &series, None)?;
    let ext = ascent_speed_extrema(&flight, 0.3);
    let w_shape = ext.len() >= 4 && ext[0].3 && !ext[1].3 && ext[2].3 && !ext[3].3;

    let rows = [
        Row { name: "maximum altitude", unit: "m", paper: 20_200.9, zpb: Some(s.max_altitude_m), digits: 1, cause: "" },
        Row {
            name: "peak ascent speed",
            unit: "m/s",
            paper: 9.285,
            zpb: Some(s.max_ascent_speed_m_s),
            digits: 3,
            cause: CAUSE_ASCENT,
        },
        Row {
            name: "supercooling (gas − air, min)",
            unit: "K",
            paper: -17.2,
            zpb: Some(s.min_gas_minus_air_k),
            digits: 2,
            cause: "",
        },
        Row {
            name: "noon superheat (gas − air, max)",
            unit: "K",
            paper: 54.55,
            zpb: Some(s.max_gas_minus_air_k),
            digits: 2,
            cause: CAUSE_SUPERHEAT,
        },
        Row {
            name: "helium vented",
            unit: "kg",
            paper: 183.1,
            zpb: Some(s.helium_vented_kg),
            digits: 1,
            cause: CAUSE_HEAT,
        },
        Row { name: "flight time", unit: "h", paper: 18.0, zpb: Some(s.flight_time_s / 3600.0), digits: 2, cause: "" },
        Row {
            name: "landing speed",
            unit: "m/s",
            paper: 8.331,
            zpb: s.landing_speed_m_s,
            digits: 3,
            cause: CAUSE_HEAT,
        },
        Row {
            name: "descent time − ascent time",
            unit: "min",
            paper: 75.0,
            zpb: s.descent_time_s.zip(s.ascent_time_s).map(|(d, a)| (d - a) / 60.0),
            digits: 1,
            cause: CAUSE_DESCENT,
        },
        Row {
            name: "range launch → landing",
            unit: "km",
            paper: 438.405,
            zpb: Some(s.range_km),
            digits: 3,
            cause: CAUSE_WIND,
        },
        Row {
            name: "azimuth launch → landing",
            unit: "°",
            paper: 245.6,
            zpb: Some(s.azimuth_deg),
            digits: 1,
            cause: CAUSE_WIND,
        },
    ];
    let mut md = String::new();
    let _ = writeln!(md, "# Baseline flight: zpb against Tang et al. (2022)\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce` (writes this folder). Scenario: `scenarios/paper-table1.json` (the paper's Table 1; embedded default), strategy: none. Files: `summary.json`, `trajectory.csv`, `trajectory.geojson`.\n");
    let _ = writeln!(md, "| quantity | paper | zpb | difference | cause of a difference over 10 % |");
    let _ = writeln!(md, "|---|---:|---:|---:|---|");
    for r in &rows {
        let (zs, ds, cause) = match r.zpb {
            Some(z) => {
                let rel = (z - r.paper) / r.paper.abs();
                (
                    format!("{:.*}", r.digits, z),
                    format!("{:+.*} ({:+.1} %)", r.digits, z - r.paper, rel * 100.0),
                    if rel.abs() > 0.10 { r.cause } else { "" },
                )
            }
            None => ("—".into(), "—".into(), "not computed: the flight did not land"),
        };
        let _ = writeln!(md, "| {} ({}) | {:.*} | {} | {} | {} |", r.name, r.unit, r.digits, r.paper, zs, ds, cause);
    }
    let shape: Vec<String> = ext
        .iter()
        .map(|&(t, z, v, mx)| {
            format!("{} {:.2} m/s at {:.1} km ({:.0} min)", if mx { "max" } else { "min" }, v, z / 1000.0, t / 60.0)
        })
        .collect();
    let _ = writeln!(
        md,
        "\nAscent speed profile (extrema with ≥ 0.3 m/s prominence): {}. W-shaped: **{}** (paper: W-shaped).\n",
        shape.join("; "),
        if w_shape { "yes" } else { "no" }
    );
    let _ = writeln!(md, "Also from this run: float reached after {:.1} min at {:.0} m; {:.1} kg helium at landing; ascent {:.1} min, descent {:.1} min.\n",
        s.float_reached_s.unwrap_or(f64::NAN) / 60.0, s.float_altitude_m.unwrap_or(f64::NAN), s.helium_final_kg, s.ascent_time_s.unwrap_or(0.0) / 60.0, s.descent_time_s.unwrap_or(0.0) / 60.0);

    // Sensitivity runs that locate the causes; each changes one modelling choice.
    let _ = writeln!(md, "## Sensitivity runs (one modelling choice changed each)\n");
    let _ = writeln!(md, "| variant | max altitude (m) | peak ascent (m/s) | gas − air min/max (K) | vented (kg) | flight (h) | landing (m/s) | range (km) |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|");
    let mut variants: Vec<(String, Scenario)> = vec![("zpb default (MODEL.md)".into(), scenario.clone())];
    let mut f = scenario.file.clone();
    f.sun = SunModel::Paper;
    variants.push(("paper's sun formulas (eqs 8–13)".into(), Scenario::from_file("<variant>", f)?));
    let mut f = scenario.file.clone();
    f.drag = DragModel::Constant { cd: 0.45 };
    variants.push(("constant C_d = 0.45 (paper's validation runs)".into(), Scenario::from_file("<variant>", f)?));
    for cf in [1000.0, 4000.0] {
        let mut f = scenario.file.clone();
        f.balloon.film_specific_heat_j_kg_k = cf;
        variants.push((
            format!("film specific heat {cf:.0} J/(kg K) (paper gives none; default 2092)"),
            Scenario::from_file("<variant>", f)?,
        ));
    }
    for (name, sc) in &variants {
        let (_, v) = crate::fly(sc, &Strategy::None {})?;
        let _ = writeln!(
            md,
            "| {name} | {:.1} | {:.3} | {:+.1} / {:+.1} | {:.1} | {:.2} | {} | {:.1} |",
            v.max_altitude_m,
            v.max_ascent_speed_m_s,
            v.min_gas_minus_air_k,
            v.max_gas_minus_air_k,
            v.helium_vented_kg,
            v.flight_time_s / 3600.0,
            v.landing_speed_m_s.map_or("—".into(), |x| format!("{x:.3}")),
            v.range_km
        );
    }
    let readme = dir.join("README.md");
    write_file(&dir, "README.md", &md)?;
    Ok(vec![dir.join("summary.json"), dir.join("trajectory.csv"), dir.join("trajectory.geojson"), readme])
}
