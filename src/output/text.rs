//! Readable text for the terminal: flight summaries, plans, ballast-rate answers, Monte Carlo reports.

use crate::analysis::montecarlo::{Percentiles, Report};
use crate::config::scenario::Scenario;
use crate::environment::surface::Surface;
use crate::planner::ballast_rate::BallastRateAnswer;
use crate::planner::optimize::PlanResult;
use crate::sim::summary::Summary;
use std::fmt::Write as _;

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
    let form = &scenario.setup.system.form;
    if !form.is_default() {
        let _ = writeln!(o, "model form  {} (a MODEL.md §9.1 variant, not the default)", form.label());
    }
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
    if let Some(c) = &s.termination {
        let _ = writeln!(
            o,
            "cut down    at {:.2} h, {:.0} m, {:.4}°, {:.4}°; the payload landed under its parachute (below)",
            c.time_s / 3600.0,
            c.altitude_m,
            c.lat_deg,
            c.lon_deg
        );
    }
    let end = if s.landing_lat_deg.is_some() { "landing" } else { "end point" };
    // (The located touchdown may lie a fraction of a millimetre below the ground: no "-0 m".)
    let ground_m = if s.final_altitude_m.abs() < 0.5 { 0.0 } else { s.final_altitude_m };
    let surface = s.landing_surface.map_or(String::new(), |x| format!(" ({}, ground {ground_m:.0} m)", x.as_str()));
    let _ = writeln!(
        o,
        "{end:<11} {:.4}°, {:.4}°{surface}: {:.2} km at azimuth {:.1}°; farthest {:.2} km",
        s.final_lat_deg, s.final_lon_deg, s.range_km, s.azimuth_deg, s.max_distance_km
    );
    o
}

/// The warning printed when a flight lands in water (None on land or when it did not land).
pub fn landing_warning(s: &Summary) -> Option<String> {
    (s.landing_surface == Some(Surface::Water)).then(|| {
        format!(
            "the landing point {:.4}°, {:.4}° is in water (Natural Earth 1:50m land polygons; lakes count as land)",
            s.final_lat_deg, s.final_lon_deg
        )
    })
}

/// A Monte Carlo report as text.
pub fn readable_montecarlo(r: &Report) -> String {
    let mut o = String::new();
    let pct = |p: &Option<Percentiles>, scale: f64, unit: &str| {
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
    for c in &r.clusters {
        let where_ = c.footprint.as_ref().map_or(String::new(), |f| {
            format!(
                ": mean {:.4}°, {:.4}°, 2σ ellipse {:.2} × {:.2} km",
                f.mean_lat_deg, f.mean_lon_deg, f.sigma2.semi_major_km, f.sigma2.semi_minor_km
            )
        });
        let _ = writeln!(
            o,
            "cluster     {:<15} {:>5.1} % ({} runs){where_}",
            c.kind.as_str(),
            100.0 * c.probability,
            c.runs
        );
    }
    if let Some(c) = &r.chance {
        let _ = writeln!(
            o,
            "chance      P(success) {:.4} (95 % CI {:.4}–{:.4}, required {}), P(re-ascent) {:.4}",
            c.success_probability, c.ci95[0], c.ci95[1], c.required_success_probability, c.p_reascent
        );
        o.push_str(&chance_lines(c));
    }
    let _ = writeln!(o, "water       {:.1} % of runs land in water", 100.0 * r.probability_water_landing);
    let _ = writeln!(o, "landing     5/50/95 %: {}", pct(&r.landing_speed_m_s, 1.0, "m/s"));
    let _ = writeln!(o, "flight      5/50/95 %: {}", pct(&r.flight_time_s, 1.0 / 3600.0, "h"));
    let _ = writeln!(o, "ballast     left 5/50/95 %: {}", pct(&r.ballast_left_kg, 1.0, "kg"));
    if !r.by_variant.is_empty() {
        let _ = writeln!(
            o,
            "model form  per variant (probability, runs; inside airspace, every requirement met; landing 5/50/95 %):"
        );
        for v in &r.by_variant {
            let _ = writeln!(
                o,
                "  {}: p {:.3}, {} runs; {:.1} % inside, {:.1} % feasible; landing {}",
                v.name,
                v.probability,
                v.runs,
                100.0 * v.probability_inside_airspace,
                100.0 * v.probability_feasible,
                pct(&v.landing_speed_m_s, 1.0, "m/s")
            );
        }
    }
    let _ = writeln!(o, "worst runs  (replay: zpb montecarlo MISSION --seed {} --replay RUN)", r.seed);
    for w in &r.worst_runs {
        let _ = writeln!(
            o,
            "  run {:>6}: {}, landing {}, clearance {:.2} km, cost {:.1}{}",
            w.run,
            w.outcome.as_str(),
            w.landing_speed_m_s.map_or("—".into(), |v| format!("{v:.3} m/s")),
            w.airspace_clearance_km,
            w.cost,
            w.variant.as_ref().map_or(String::new(), |v| format!(", variant {v}"))
        );
    }
    o
}

/// A plan as text.
pub fn readable_plan(scenario: &Scenario, p: &PlanResult) -> String {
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
            r.kind.as_str(),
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
pub fn readable_ballast_rate(a: &BallastRateAnswer) -> String {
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

/// A robust plan as text: the plan, then its validation.
pub fn readable_robust_plan(scenario: &Scenario, r: &crate::analysis::robust::RobustPlan) -> String {
    let mut o = readable_plan(scenario, &r.plan);
    let v = &r.validation;
    let _ = writeln!(o, "in sample   success {:.3} on the planner's samples", r.in_sample_success_probability);
    o.push_str(&readable_validation(v));
    o
}

/// The validation Monte Carlo of a robust plan as text.
pub fn readable_validation(v: &crate::analysis::robust::Validation) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "validation  {} fresh runs, seed {}: P(success) {:.4} (95 % CI {:.4}–{:.4}, required {}), P(re-ascent) {:.4}, P(inside airspace) {:.4}",
        v.runs, v.seed, v.success_probability, v.ci95[0], v.ci95[1], v.chance.required_success_probability, v.p_reascent, v.p_inside_airspace
    );
    if let Some(p) = v.landing_speed_m_s {
        let _ = writeln!(o, "            landing speed 5/50/95 %: {:.3} / {:.3} / {:.3} m/s", p.p5, p.p50, p.p95);
    }
    o.push_str(&chance_lines(&v.chance));
    o
}

/// One line per chance requirement.
fn chance_lines(c: &crate::planner::chance::ChanceReport) -> String {
    let mut o = String::new();
    for q in &c.requirements {
        let _ = writeln!(
            o,
            "  {:<24} at {:>8.3}: probability {:.4} (required {} {}) {}",
            q.name,
            q.value,
            q.probability,
            if q.name == "reascent" { "<=" } else { ">=" },
            q.required,
            if q.satisfied { "ok" } else { "MISSED" }
        );
    }
    o
}
