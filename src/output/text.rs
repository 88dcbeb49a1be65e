//! Readable text for the terminal: flight summaries, plans, ballast-rate answers, Monte Carlo reports.

use crate::analysis::montecarlo::{Percentiles, Report};
use crate::config::scenario::Scenario;
use crate::control::strategy::{Strategy, TerminationRule, Trigger, ValveAction, ValveRule};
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
        scenario.name(),
        s.launch_utc,
        s.launch_lat_deg,
        s.launch_lon_deg
    );
    let form = &scenario.setup.system.form;
    if !form.is_default() {
        let _ = writeln!(o, "model form  {} (not the default: docs/MODEL.md as specified)", form.label());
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
        "altitude    max {} m; float reached {} at {}",
        grouped(s.max_altitude_m),
        opt(s.float_reached_s, 1.0 / 60.0, "min", 1),
        s.float_altitude_m.map_or("—".into(), |z| format!("{} m", grouped(z)))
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
        "{end:<11} {} at {:.4}°, {:.4}°{surface}: {:.2} km at azimuth {:.1}°; farthest {:.2} km",
        s.landing_utc.as_deref().unwrap_or(&s.final_utc),
        s.final_lat_deg,
        s.final_lon_deg,
        s.range_km,
        s.azimuth_deg,
        s.max_distance_km
    );
    o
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
    let _ = write!(o, "water       {:.1} % of runs land in water", 100.0 * r.probability_water_landing);
    let _ = match &r.water_landing {
        Some(q) => {
            writeln!(o, " (at most {:.1} % allowed: {})", 100.0 * q.required, if q.satisfied { "ok" } else { "MISSED" })
        }
        None => writeln!(o),
    };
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
    if !r.by_member.is_empty() {
        let _ = writeln!(
            o,
            "ensemble    per member (runs; inside airspace, every requirement met; mean landing point, 2σ ellipse; landing 5/50/95 %):"
        );
        for m in &r.by_member {
            let place = m.footprint.as_ref().map_or("—".into(), |f| {
                format!(
                    "{:.4}°, {:.4}°, {:.2} × {:.2} km",
                    f.mean_lat_deg, f.mean_lon_deg, f.sigma2.semi_major_km, f.sigma2.semi_minor_km
                )
            });
            let _ = writeln!(
                o,
                "  member {:>2}: {} runs; {:.1} % inside, {:.1} % feasible; {place}; landing {}",
                m.member,
                m.runs,
                100.0 * m.probability_inside_airspace,
                100.0 * m.probability_feasible,
                pct(&m.landing_speed_m_s, 1.0, "m/s")
            );
        }
    }
    let _ = writeln!(o, "worst runs  (replay: zpb montecarlo MISSION --seed {} --replay RUN)", r.seed);
    for w in &r.worst_runs {
        let _ = writeln!(
            o,
            "  run {:>6}: {}, landing {}, clearance {:.2} km, cost {:.1}{}{}",
            w.run,
            w.outcome.as_str(),
            w.landing_speed_m_s.map_or("—".into(), |v| format!("{v:.3} m/s")),
            w.airspace_clearance_km,
            w.cost,
            w.variant.as_ref().map_or(String::new(), |v| format!(", variant {v}")),
            w.member.map_or(String::new(), |m| format!(", member {m}"))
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
    let _ = writeln!(o, "strategy    {}", strategy_words(&p.strategy));
    o.push_str(&readable_summary(scenario, &p.summary));
    let _ = writeln!(o, "requirements");
    for r in &p.requirements {
        let name = r.kind.as_str();
        let _ = writeln!(
            o,
            "  {:<32} limit {:>12}  value {:>12}  margin {:>12}  {}",
            name,
            with_unit(name, r.limit),
            with_unit(name, r.value),
            with_unit(name, r.margin),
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
    let _ = writeln!(o, "drop at {} m after {:.0} min float (paper strategy)", grouped(a.drop_altitude_m), a.float_min);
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
    for m in &r.in_sample_margins {
        let _ = writeln!(
            o,
            "            {}: mean {:.3}, sd {:.3}, min {:.3}; mean - {:.2} sd = {:.3} (≥ 0 to trust it beyond the samples with {:.3} allowed below 0)",
            m.name, m.mean, m.sd, m.min, m.tolerance_factor, m.lower_bound, m.allowed_below
        );
    }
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
            if q.is_upper_bound() { "<=" } else { ">=" },
            q.required,
            if q.satisfied { "ok" } else { "MISSED" }
        );
    }
    o
}

/// A number rounded to whole units with a space between thousands (`10 000`, `-1 250`).
pub fn grouped(v: f64) -> String {
    let n = v.round() as i64;
    let digits = n.unsigned_abs().to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(c);
    }
    if n < 0 {
        format!("-{out}")
    } else {
        out
    }
}

/// A duration in words: seconds below 2 min, minutes below 2 h, hours above.
pub fn duration_words(s: f64) -> String {
    if s.abs() < 120.0 {
        format!("{s:.0} s")
    } else if s.abs() < 7200.0 {
        let min = s / 60.0;
        if (min - min.round()).abs() < 0.05 {
            format!("{min:.0} min")
        } else {
            format!("{min:.1} min")
        }
    } else {
        format!("{:.2} h", s / 3600.0)
    }
}

/// A requirement's number rounded with the unit its name ends in (`…_m_s`, `…_km`, `…_kg`, `…_s`).
fn with_unit(name: &str, v: f64) -> String {
    if name.ends_with("_m_s") {
        format!("{v:.3} m/s")
    } else if name.ends_with("_km") {
        format!("{v:.2} km")
    } else if name.ends_with("_kg") {
        format!("{v:.1} kg")
    } else if name.ends_with("_s") {
        format!("{} s", grouped(v))
    } else {
        format!("{v:.0}")
    }
}

fn trigger_words(t: &Trigger) -> String {
    match *t {
        Trigger::Time(s) => format!("{} after launch", duration_words(s)),
        Trigger::AfterFloat(s) => format!("{} after reaching float", duration_words(s)),
        Trigger::DescendingThrough(z) => format!("descending through {} m", grouped(z)),
        Trigger::DescendingThroughAboveGround(h) => {
            format!("descending through {} m above the ground", grouped(h))
        }
    }
}

fn valve_words(v: &ValveAction) -> String {
    let close = match (&v.close, v.duration_s) {
        (Some(c), _) => format!(", closed {}", trigger_words(c)),
        (None, Some(d)) => format!(" for {}", duration_words(d)),
        (None, None) => String::new(),
    };
    format!("valve open {}{close}", trigger_words(&v.open))
}

/// A strategy in words, with rounded numbers and units, e.g. "valve open 30 min after reaching
/// float, closed descending through 10 000 m; ballast 1.023 kg/s from descending through 10 000 m".
pub fn strategy_words(strategy: &Strategy) -> String {
    let mut parts: Vec<String> = Vec::new();
    match strategy {
        Strategy::None {} => parts.push("uncontrolled (no valve, no ballast)".into()),
        Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => {
            parts.push(format!(
                "valve open {} after reaching float, closed descending through {} m",
                duration_words(*float_duration_s),
                grouped(*ballast_drop_altitude_m)
            ));
            parts.push(format!(
                "ballast {ballast_rate_kg_s:.3} kg/s from {} m descending until touchdown or empty",
                grouped(*ballast_drop_altitude_m)
            ));
        }
        Strategy::Timed { valve, ballast } => {
            parts.extend(valve.iter().map(valve_words));
            let drops: Vec<String> = ballast
                .iter()
                .map(|b| {
                    let dur = b.duration_s.map_or(String::new(), |d| format!(" for {}", duration_words(d)));
                    format!("{:.3} kg/s from {}{dur}", b.rate_kg_s, trigger_words(&b.start))
                })
                .collect();
            if !drops.is_empty() {
                parts.push(format!("ballast {}", drops.join(", then ")));
            }
            if parts.is_empty() {
                parts.push("no commands".into());
            }
        }
        Strategy::ClosedLoop(c) => {
            parts.extend(c.valve.iter().map(valve_words));
            for r in &c.valve_rules {
                parts.push(match *r {
                    ValveRule::CloseAboveDescentSpeedMS(v) => format!("valve closed above {v:.1} m/s descent"),
                    ValveRule::CloseBelowAltitudeM(z) => format!("valve closed below {} m", grouped(z)),
                    ValveRule::CloseBelowAboveGroundM(h) => {
                        format!("valve closed below {} m above the ground", grouped(h))
                    }
                });
            }
            let datum = if c.reference_above_ground { " above the ground" } else { "" };
            let reference: Vec<String> =
                c.reference.iter().map(|[z, v]| format!("{v:.1} m/s at {} m{datum}", grouped(*z))).collect();
            parts.push(format!(
                "ballast by feedback from {}: {}PI law kp {:.3} (kg/s)/(m/s), ki {:.4} (kg/s)/m, dead band {:.2} m/s, up to {:.3} kg/s, towards a descent of {}; samples every {}, latency {}{}",
                trigger_words(&c.ballast_start),
                c.law.predictive.map_or(String::new(), |p| format!(
                    "predictive (the onboard model {} beyond the latency) ",
                    duration_words(p.horizon_s)
                )),
                c.law.kp_kg_s_per_m_s,
                c.law.ki_kg_s_per_m,
                c.law.dead_band_m_s,
                c.actuators.max_ballast_rate_kg_s,
                reference.join(", "),
                duration_words(c.sensing.sample_period_s),
                duration_words(c.sensing.latency_s),
                match (c.sensing.estimator, c.sensing.dropout_probability) {
                    (Some(_), p) if p > 0.0 => format!(", Kalman filter, {:.0} % of samples lost", 100.0 * p),
                    (Some(_), _) => ", Kalman filter".into(),
                    (None, p) if p > 0.0 => format!(", {:.0} % of samples lost", 100.0 * p),
                    (None, _) => String::new(),
                }
            ));
            for t in &c.termination {
                parts.push(match t {
                    TerminationRule::TimeS(s) => format!("cut down {} after launch", duration_words(*s)),
                    TerminationRule::AboveAltitudeM(z) => format!("cut down above {} m", grouped(*z)),
                    TerminationRule::AboveGroundM(h) => format!("cut down above {} m above the ground", grouped(*h)),
                    TerminationRule::DistanceFromLaunchKm(d) => format!("cut down beyond {d:.1} km from launch"),
                    TerminationRule::AirspaceClearance { min_clearance_km, .. } => {
                        format!("cut down within {min_clearance_km:.1} km of the airspace boundary")
                    }
                    TerminationRule::ClimbAfterBallastM(h) => {
                        format!("cut down after climbing {} m during the ballast drop", grouped(*h))
                    }
                });
            }
        }
    }
    parts.join("; ")
}

/// `zpb track`'s readable report: the telemetry used, each fitted parameter, the observed winds, the
/// prediction from the last point and its footprint.
pub fn readable_track(r: &crate::analysis::track::TrackReport) -> String {
    let mut s = String::new();
    let t = &r.fit.telemetry;
    let _ = writeln!(
        s,
        "telemetry {}: {} points ({} used, {} rows rejected), {} to {} ({} after launch)",
        t.name,
        t.points,
        t.used,
        t.rejected.len(),
        t.first_utc,
        t.last_utc,
        duration_words(t.last_t_s)
    );
    let _ = writeln!(
        s,
        "fit: altitude RMS {:.1} m (pre-flight model {:.1} m) over {} points, {} flights",
        r.fit.altitude_rms_m, r.fit.altitude_rms_prior_m, r.fit.altitude_points, r.fit.evaluations
    );
    for p in &r.fit.parameters {
        let note = if p.identified { String::new() } else { "  (not identified yet: the prior)".to_string() };
        let _ = writeln!(
            s,
            "  {:<20} {:>10.4} ± {:<8.4} prior {:.4} ± {:.4} {}{note}",
            p.name, p.value, p.sd, p.prior, p.prior_sd, p.unit
        );
    }
    let seen: Vec<_> = r.fit.wind_bands.iter().filter(|b| b.observed).collect();
    let _ = writeln!(s, "observed winds minus forecast, {} of {} bands:", seen.len(), r.fit.wind_bands.len());
    for b in seen {
        let _ = writeln!(
            s,
            "  {:>6.0}–{:<6.0} m  east {:+.2} ± {:.2}  north {:+.2} ± {:.2} m/s  ({} windows)",
            b.bottom_m, b.top_m, b.east_m_s, b.east_sd_m_s, b.north_m_s, b.north_sd_m_s, b.windows
        );
    }
    let p = &r.prediction;
    let _ = writeln!(
        s,
        "prediction from {} ({:.0} m, {:+.1} m/s): {}",
        p.from_utc,
        p.from_altitude_m,
        p.from_vertical_speed_m_s,
        p.outcome.as_str()
    );
    if let (Some(lat), Some(lon), Some(utc)) = (p.landing_lat_deg, p.landing_lon_deg, &p.landing_utc) {
        let _ =
            writeln!(s, "  landing {utc} at {lat:.4}°, {lon:.4}°, {:.2} m/s", p.landing_speed_m_s.unwrap_or(f64::NAN));
    }
    if let (Some(lat), Some(lon)) = (p.preflight_landing_lat_deg, p.preflight_landing_lon_deg) {
        let _ = writeln!(s, "  (pre-flight prediction: {lat:.4}°, {lon:.4}°)");
    }
    let f = &r.footprint;
    match &f.footprint {
        Some(fp) => {
            let _ = writeln!(
                s,
                "footprint ({} of {} runs landed, seed {}): mean {:.4}°, {:.4}°, 95 % within {:.1} km, 1σ ellipse {:.1} × {:.1} km; landing {} … {}",
                f.landed,
                f.runs,
                f.seed,
                fp.mean_lat_deg,
                fp.mean_lon_deg,
                fp.radius95_km,
                fp.sigma1.semi_major_km,
                fp.sigma1.semi_minor_km,
                f.landing_utc_p5.as_deref().unwrap_or("?"),
                f.landing_utc_p95.as_deref().unwrap_or("?")
            );
        }
        None => {
            let _ = writeln!(s, "footprint: {} of {} runs landed (no footprint)", f.landed, f.runs);
        }
    }
    let plan = &r.plan;
    let _ = writeln!(s, "plan: {} ({})", plan.status.as_str(), plan.message);
    for d in &plan.decisions {
        let old = d.old.map_or_else(|| "-".to_string(), |v| format!("{v:.4}"));
        let _ = writeln!(s, "  {:<26} {:<16} {old:>12} -> {:.4}", d.name, d.state.as_str(), d.new);
    }
    if let Some(l) = &plan.landing {
        if let (Some(lat), Some(lon), Some(utc)) = (l.landing_lat_deg, l.landing_lon_deg, &l.landing_utc) {
            let _ = writeln!(
                s,
                "  under the re-planned strategy: landing {utc} at {lat:.4}°, {lon:.4}°, {:.2} m/s, {:.0} kg ballast left",
                l.landing_speed_m_s.unwrap_or(f64::NAN),
                l.ballast_final_kg
            );
        } else {
            let _ = writeln!(s, "  under the re-planned strategy: {}", l.outcome.as_str());
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strategies_read_as_words_with_rounded_numbers() {
        // The paper's Mission A (Tang et al. 2022, §4.3): 30 min float, drop at 10 km, 1.023 kg/s.
        let a = Strategy::Paper {
            float_duration_s: 1800.0,
            ballast_drop_altitude_m: 10_000.0,
            ballast_rate_kg_s: 1.0230712890624503,
        };
        assert_eq!(
            strategy_words(&a),
            "valve open 30 min after reaching float, closed descending through 10 000 m; ballast 1.023 kg/s from 10 000 m descending until touchdown or empty"
        );
        let t: Strategy = serde_json::from_str(r#"{"kind":"timed","valve":[{"open":{"after_float_s":4960.262889454096},"duration_s":600}],"ballast":[{"start":{"descending_through_m":6729.95},"rate_kg_s":1.88262939453125},{"start":{"time_s":9000},"rate_kg_s":0.5,"duration_s":90}]}"#).unwrap();
        // 4960.26 s = 82.67 min; 9000 s = 2.50 h.
        assert_eq!(
            strategy_words(&t),
            "valve open 82.7 min after reaching float for 10 min; ballast 1.883 kg/s from descending through 6 730 m, then 0.500 kg/s from 2.50 h after launch for 90 s"
        );
        assert_eq!(grouped(-1250.4), "-1 250");
        assert_eq!(grouped(999.6), "1 000");
    }
}
