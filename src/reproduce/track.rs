//! results/validation/track: `zpb track` against a synthetic truth (issue 22, item 3). The truth is
//! the paper's balloon under Mission A's strategy with hidden parameters (helium −4 kg, drag × 1.06)
//! and a forecast wind wrong by (−3 E, +2 N) m/s, sampled as 1 Hz telemetry with GPS-like noise
//! (`analysis::track::synthetic`). As the telemetry accumulates, the table shows the fitted
//! parameters against the truth and the landing-prediction error against the pre-flight one.

use crate::analysis::track::synthetic::{self, miss_km};
use crate::analysis::track::{track, TrackOptions, TrackReport};
use crate::error::ZpbError;
use crate::output::files::write_file;
use crate::output::plots::chart;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Footprint runs per row.
const RUNS: usize = 100;

/// Writes results/validation/track (README.md, track.json).
pub fn reproduce(out: &Path) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("validation").join("track");
    let t = synthetic::truth()?;
    let float_s = t.flight.float_reached_s.unwrap_or(f64::INFINITY);
    let mut times: Vec<(String, f64)> = [20.0, 40.0, 60.0].iter().map(|m| (format!("{m:.0} min"), m * 60.0)).collect();
    times.push(("float reached".into(), float_s + 60.0));
    times.push(("float + 30 min (valve opens)".into(), float_s + 1860.0));
    times.push(("2 h".into(), 7200.0));
    times.retain(|(_, s)| *s < t.flight.final_time_s);
    times.sort_by(|a, b| a.1.total_cmp(&b.1));
    let truth_helium = t.scenario.helium_mass_kg() + synthetic::HELIUM_OFFSET_KG;
    let mut md = String::new();
    let _ = writeln!(md, "# `zpb track` against a synthetic truth\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce` (or this page alone: `cargo run --release -- reproduce --only track`). Every number below was computed in that run.\n");
    let _ = writeln!(md, "The truth: the paper's Table 1 balloon under Mission A's strategy (30 min float, vent to 10 km, ballast 1.023 kg/s) with hidden parameters — helium {truth_helium:.1} kg (the scenario says {:.1} kg; prior σ 3 kg), drag × {} (prior σ 0.05) — and a forecast wind wrong by ({:+}, {:+}) m/s (east, north) at every height. Telemetry: the truth every second, with 5 m (altitude) and 3 m (position) of noise. The tracker is given the nominal scenario and the strategy. The truth lands at {} after {:.2} h (with 4 kg less helium it climbs back after the ballast drop and floats on: a long flight, so the winds of the float dominate the landing error).\n",
        t.scenario.helium_mass_kg(), synthetic::DRAG_SCALE, synthetic::WIND_ERROR_M_S.0, synthetic::WIND_ERROR_M_S.1,
        t.scenario.launch_time().plus_seconds(t.flight.final_time_s).format(0), t.flight.final_time_s / 3600.0);
    let _ = writeln!(md, "| telemetry up to | helium (kg) | drag scale | absorptivity | bands observed | landing error (km) | pre-flight error (km) | ratio | footprint 95 % radius (km) |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rows = Vec::new();
    // The plot's lines: (telemetry up to min, km) per row.
    let (mut now_line, mut pre_line, mut radius_line) = (Vec::new(), Vec::new(), Vec::new());
    // The largest |fitted − truth| / σ of the fill and the drag over the rows, and where.
    let mut worst: (f64, String) = (0.0, String::new());
    for (label, until_s) in &times {
        let tel = synthetic::telemetry(&t, *until_s);
        let r = track(&t.scenario, &t.strategy, &tel, &TrackOptions { runs: RUNS, ..TrackOptions::default() })?.report;
        let p = &r.prediction;
        let now = miss_km(p.landing_lat_deg, p.landing_lon_deg, &t.flight);
        let pre = miss_km(p.preflight_landing_lat_deg, p.preflight_landing_lon_deg, &t.flight);
        let par = |k: usize| {
            let x = &r.fit.parameters[k];
            if x.identified {
                format!("{:.3} ± {:.3}", x.value, x.sd)
            } else {
                format!("{:.3} ± {:.3} (prior)", x.value, x.sd)
            }
        };
        for (k, truth) in [(0, truth_helium), (1, synthetic::DRAG_SCALE)] {
            let x = &r.fit.parameters[k];
            let z = (x.value - truth).abs() / x.sd;
            if z > worst.0 {
                worst = (z, format!("{} at {label}", x.name));
            }
        }
        let f = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.1}"));
        let ratio = now.zip(pre).map(|(a, b)| a / b);
        let _ = writeln!(
            md,
            "| {label} ({until_s:.0} s) | {} | {} | {} | {} of {} | {} | {} | {} | {} |",
            par(0),
            par(1),
            par(2),
            r.fit.wind_bands.iter().filter(|b| b.observed).count(),
            r.fit.wind_bands.len(),
            f(now),
            f(pre),
            ratio.map_or("—".into(), |x| format!("{x:.2}")),
            f(r.footprint.footprint.as_ref().map(|fp| fp.radius95_km)),
        );
        rows.push(row_json(label, *until_s, &r, now, pre));
        let minutes = until_s / 60.0;
        now_line.extend(now.map(|v| (minutes, v)));
        pre_line.extend(pre.map(|v| (minutes, v)));
        radius_line.extend(r.footprint.footprint.as_ref().map(|fp| (minutes, fp.radius95_km)));
    }
    let _ = writeln!(md, "\nTruth: helium {truth_helium:.1} kg, drag scale {}, absorptivity 0.330 (not perturbed). Landing error: geodesic distance of the predicted landing from the truth's. The issue's target (by float the error at most a third of the pre-flight one) is the `ratio` column at `float reached`; `src/tests/track.rs` asserts it. [`error.svg`](error.svg) draws the landing error, the pre-flight error and the footprint's 95 % radius against the telemetry time.\n", synthetic::DRAG_SCALE);
    let _ = writeln!(md, "## Reading\n");
    let _ = writeln!(
        md,
        "The largest |fitted − truth| / σ of the fill and the drag over the rows: {:.2} ({}).\n",
        worst.0, worst.1
    );
    let _ = writeln!(md, "The ascent-speed profile separates the fill and the drag (the fill sets the free lift, the drag the speed it buys); the film's absorptivity is not seen by these flights (the truth's is the prior's, and its effect on the altitude is below the noise) and stays at its prior. The footprint draws each band's correction from its σ and the forecast's own error (3 m/s per component) with the weight the correction loses as it ages, so it widens with the flight still ahead. What remains of the landing error by float comes from the hours of flight still ahead at the float altitude, where the observed correction fades into the forecast over 6 h (`WIND_MEMORY_S`, an assumption): against this truth, whose error never fades, that assumption costs most of the remaining error; against a real forecast, whose errors do change over hours, holding them forever would cost instead.\n");
    write_file(&dir, "README.md", &md)?;
    let body = json!({"truth": {"helium_mass_kg": truth_helium, "drag_scale": synthetic::DRAG_SCALE, "wind_error_east_m_s": synthetic::WIND_ERROR_M_S.0, "wind_error_north_m_s": synthetic::WIND_ERROR_M_S.1, "landing_utc": t.scenario.launch_time().plus_seconds(t.flight.final_time_s).format(0)}, "rows": rows});
    write_file(&dir, "track.json", &(serde_json::to_string_pretty(&body).unwrap_or_default() + "\n"))?;
    let lines = [
        ("landing error".to_string(), now_line),
        ("pre-flight landing error".to_string(), pre_line),
        ("footprint 95 % radius".to_string(), radius_line),
    ];
    write_file(
        &dir,
        "error.svg",
        &chart(
            "zpb track against a synthetic truth: landing error vs telemetry time",
            "telemetry up to (min after launch)",
            "distance (km)",
            &lines,
        )?,
    )?;
    Ok(vec![dir.join("README.md"), dir.join("track.json"), dir.join("error.svg")])
}

fn row_json(label: &str, until_s: f64, r: &TrackReport, now: Option<f64>, pre: Option<f64>) -> serde_json::Value {
    json!({
        "telemetry_until": label,
        "until_s": until_s,
        "parameters": r.fit.parameters,
        "landing_error_km": now,
        "preflight_error_km": pre,
        "landing_utc": r.prediction.landing_utc,
        "footprint_radius95_km": r.footprint.footprint.as_ref().map(|f| f.radius95_km),
    })
}
