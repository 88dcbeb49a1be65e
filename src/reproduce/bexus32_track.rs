//! results/validation/bexus32/track: `zpb track` on the real BEXUS 32 trace (issue 22). The GPS
//! trace (`data/flights/bexus32/gps-10s.csv`, the copy of `shared/data/flights/bexus32/` that
//! results/validation/bexus32 reads) is converted to zpb's telemetry CSV (GPS height minus the
//! geoid), cut at several times after launch, and each cut is given to [`track`] with
//! `scenarios/bexus32.json`, which predicts the rest of the flight. The later part of the trace is
//! the truth: the predicted position and altitude are compared with the real ones at stated later
//! times. The scenario has no forecast winds (there is no forecast of the day), so the prediction
//! without telemetry stays over the launch point: that is the baseline.

use crate::analysis::track::{track, TrackOptions, Tracked};
use crate::config::telemetry::{Telemetry, TelemetryPoint};
use crate::control::strategy::Strategy;
use crate::environment::earth::geodesic_inverse;
use crate::environment::time::UtcInstant;
use crate::error::ZpbError;
use crate::output::files::write_file;
use crate::output::plots::chart;
use crate::reproduce::validation::{
    self, Measured, GEOID_M, LAUNCH_UTC, SCENARIO_PATH, TRACE_CSV, TRACE_HEADER, TRACE_PATH,
};
use crate::sim::flight::{simulate, Flight, SimOptions};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The cuts, min after launch (and the time the trace reaches its float, added by [`cuts`]).
pub const CUTS_MIN: [f64; 4] = [30.0, 60.0, 90.0, 150.0];
/// The predicted position is compared with the real one this long after each cut, s (when the
/// trace reaches that far), and at the end of the trace.
pub const LEADS_S: [f64; 2] = [1800.0, 3600.0];
/// The header of zpb's telemetry CSV written by [`telemetry_csv`].
pub const TELEMETRY_HEADER: &str = "time_utc,latitude_deg,longitude_deg,altitude_m";

/// The GPS trace (`time_utc,latitude_deg,longitude_deg,height_m,satellites`) as zpb's telemetry CSV
/// (docs/telemetry.md): the same rows, altitude = GPS height − `geoid_m` (the model's altitude is
/// above mean sea level; the GPS height is above the WGS-84 ellipsoid). Every row is kept (the pad
/// rows before the launch too: `zpb track` leaves those out itself).
pub fn telemetry_csv(trace: &str, geoid_m: f64) -> Result<String, ZpbError> {
    let fail = |line: usize, rule: String| ZpbError::Invalid {
        path: TRACE_PATH.to_string(),
        field: format!("line {line}"),
        value: String::new(),
        rule,
    };
    let mut lines = trace.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == TRACE_HEADER => {}
        _ => return Err(fail(1, format!("expected the header {TRACE_HEADER}"))),
    }
    let mut out = String::from(TELEMETRY_HEADER);
    out.push('\n');
    for (i, line) in lines {
        let cols: Vec<&str> = line.trim().split(',').collect();
        if cols.len() != 5 {
            return Err(fail(i + 1, format!("{} columns, expected 5", cols.len())));
        }
        let h: f64 = cols[3].trim().parse().map_err(|_| fail(i + 1, format!("height_m \"{}\"", cols[3])))?;
        let _ = writeln!(out, "{},{},{},{:.3}", cols[0].trim(), cols[1].trim(), cols[2].trim(), h - geoid_m);
    }
    Ok(out)
}

/// The real trace as telemetry (read and checked as `zpb track --telemetry` reads a file).
pub fn real_telemetry() -> Result<Telemetry, ZpbError> {
    Telemetry::from_text(&telemetry_csv(TRACE_CSV, GEOID_M)?, TRACE_PATH)
}

/// The launch instant of the flight.
fn launch() -> UtcInstant {
    UtcInstant::parse(LAUNCH_UTC).expect("a valid constant")
}

/// The telemetry so far at `until_s` after launch: the points from the launch to then.
pub fn cut(telemetry: &Telemetry, until_s: f64) -> Telemetry {
    let (t0, t1) = (launch().unix_seconds(), launch().unix_seconds() + until_s);
    let points: Vec<TelemetryPoint> = telemetry
        .points()
        .iter()
        .filter(|p| p.time.unix_seconds() > t0 && p.time.unix_seconds() <= t1)
        .copied()
        .collect();
    Telemetry::from_points(telemetry.name(), points)
}

/// The cuts: [`CUTS_MIN`] and the time the trace reaches its float (first within 200 m of the float
/// altitude, as results/validation/bexus32 defines it), in time order, with their labels.
pub fn cuts(measured: &Measured) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = CUTS_MIN.iter().map(|m| (format!("{m:.0} min"), m * 60.0)).collect();
    if let Some(t) = measured.observed.time_to_float_s {
        out.push((format!("float reached ({:.0} min)", t / 60.0), t));
    }
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    out
}

/// (latitude °, longitude °, altitude m) of the telemetry at `t_s` after launch, linear between
/// points (None outside the trace).
fn real_at(points: &[(f64, TelemetryPoint)], t_s: f64) -> Option<(f64, f64, f64)> {
    let k = points.partition_point(|p| p.0 < t_s);
    let b = points.get(k)?;
    if k == 0 {
        return (b.0 == t_s).then_some((b.1.latitude_deg, b.1.longitude_deg, b.1.altitude_m));
    }
    let a = &points[k - 1];
    let w = (t_s - a.0) / (b.0 - a.0);
    let mix = |x: f64, y: f64| x + (y - x) * w;
    Some((
        mix(a.1.latitude_deg, b.1.latitude_deg),
        mix(a.1.longitude_deg, b.1.longitude_deg),
        mix(a.1.altitude_m, b.1.altitude_m),
    ))
}

/// (latitude °, longitude °, altitude m) of a flight at `t_s` after launch, linear between samples
/// (its last state after its end).
fn flight_at(f: &Flight, t_s: f64) -> (f64, f64, f64) {
    let of = |s: &crate::sim::state::FlightState| (s.latitude_deg(), s.longitude_deg(), s.altitude_m);
    let mut pts: Vec<(f64, (f64, f64, f64))> = f.samples.iter().map(|s| (s.t_s, of(&s.state))).collect();
    pts.push((f.final_time_s, of(&f.final_state)));
    let k = pts.partition_point(|p| p.0 < t_s);
    match (k.checked_sub(1).map(|j| pts[j]), pts.get(k)) {
        (Some(a), Some(b)) if b.0 > a.0 => {
            let w = (t_s - a.0) / (b.0 - a.0);
            let mix = |x: f64, y: f64| x + (y - x) * w;
            (mix(a.1 .0, b.1 .0), mix(a.1 .1, b.1 .1), mix(a.1 .2, b.1 .2))
        }
        (_, Some(b)) => b.1,
        (Some(a), None) => a.1,
        (None, None) => of(&f.final_state),
    }
}

fn distance_km(a: (f64, f64, f64), b: (f64, f64, f64)) -> f64 {
    geodesic_inverse(a.0, a.1, b.0, b.1).0 / 1000.0
}

/// One comparison of a prediction with the trace at a later time.
struct Comparison {
    label: String,
    t_s: f64,
    predicted: (f64, f64, f64),
    measured: (f64, f64, f64),
    /// How far the real balloon moved from the cut's last point (or the launch) to then, km.
    travelled_km: f64,
}

impl Comparison {
    fn miss_km(&self) -> f64 {
        distance_km(self.predicted, self.measured)
    }

    fn altitude_error_m(&self) -> f64 {
        self.predicted.2 - self.measured.2
    }

    fn to_json(&self) -> Value {
        let utc = launch().plus_seconds(self.t_s).format(0);
        json!({
            "at": self.label,
            "utc": utc,
            "t_s": self.t_s,
            "predicted": {"latitude_deg": self.predicted.0, "longitude_deg": self.predicted.1, "altitude_m": self.predicted.2},
            "measured": {"latitude_deg": self.measured.0, "longitude_deg": self.measured.1, "altitude_m": self.measured.2},
            "horizontal_miss_km": self.miss_km(),
            "altitude_error_m": self.altitude_error_m(),
            "real_travel_since_cut_km": self.travelled_km,
        })
    }
}

/// The comparisons of `flight` (predicted from `from_s`) with the trace: [`LEADS_S`] after `from_s`
/// and the end of the trace.
fn compare(flight: &Flight, from_s: f64, points: &[(f64, TelemetryPoint)]) -> Vec<Comparison> {
    let end = points.last().map_or(0.0, |p| p.0);
    let start = real_at(points, from_s).unwrap_or_else(|| {
        let p = &points[0].1;
        (p.latitude_deg, p.longitude_deg, p.altitude_m)
    });
    let mut at: Vec<(String, f64)> = LEADS_S
        .iter()
        .filter(|l| from_s + *l < end)
        .map(|l| (format!("{:.0} min after the cut", l / 60.0), from_s + l))
        .collect();
    at.push(("end of the trace".into(), end));
    at.into_iter()
        .filter_map(|(label, t_s)| {
            let measured = real_at(points, t_s)?;
            Some(Comparison {
                label,
                t_s,
                predicted: flight_at(flight, t_s),
                measured,
                travelled_km: distance_km(start, measured),
            })
        })
        .collect()
}

/// The mean drift velocity (east, north, m/s) of the trace between `t0_s` and `t1_s`.
fn drift_m_s(points: &[(f64, TelemetryPoint)], t0_s: f64, t1_s: f64) -> Option<(f64, f64)> {
    let (a, b) = (real_at(points, t0_s)?, real_at(points, t1_s)?);
    let (d, azimuth) = geodesic_inverse(a.0, a.1, b.0, b.1);
    let az = azimuth.to_radians();
    Some((d * az.sin() / (t1_s - t0_s), d * az.cos() / (t1_s - t0_s)))
}

/// Writes results/validation/bexus32/track (README.md, validation.json, miss.svg).
pub fn reproduce(out: &Path) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("validation").join("bexus32").join("track");
    let scenario = validation::scenario()?;
    let measured = Measured::bexus32(GEOID_M)?;
    let telemetry = real_telemetry()?;
    let all = cut(&telemetry, f64::INFINITY);
    let t0 = launch().unix_seconds();
    let points: Vec<(f64, TelemetryPoint)> = all.points().iter().map(|p| (p.time.unix_seconds() - t0, *p)).collect();
    let end_s = points.last().map_or(0.0, |p| p.0);
    let end_utc = launch().plus_seconds(end_s).format(0);
    let float_s = measured.observed.time_to_float_s;

    // The baseline: the scenario flown without telemetry (no wind: it stays over the launch point).
    let preflight = simulate(&scenario.setup, &Strategy::None {}, &SimOptions::default())?;
    let baseline = compare(&preflight, 0.0, &points);
    let cut_list = cuts(&measured);
    let runs: Vec<(String, f64, Tracked)> = cut_list
        .iter()
        .map(|(label, s)| {
            let tel = cut(&telemetry, *s);
            let options = TrackOptions { runs: 0, ..TrackOptions::default() };
            Ok((label.clone(), *s, track(&scenario, &Strategy::None {}, &tel, &options)?))
        })
        .collect::<Result<_, ZpbError>>()?;

    let mut md = String::new();
    let _ = writeln!(md, "# `zpb track` on a real flight: BEXUS 32\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce` (or this page alone: `cargo run --release -- reproduce --only track-bexus32`; `src/reproduce/bexus32_track.rs`). Every number below was computed in that run; `validation.json` holds them all.\n");
    let _ = writeln!(md, "**The truth is the real trace.** `{TRACE_PATH}` (the copy of `shared/data/flights/bexus32/`, provenance in its README; the file results/validation/bexus32 reads) is converted to zpb's telemetry CSV (`{TELEMETRY_HEADER}`, altitude = GPS height − {GEOID_M} m, the geoid above the WGS-84 ellipsoid at Esrange) and read as `zpb track --telemetry` reads a file: {} points accepted, {} rows rejected; {} points from the launch ({LAUNCH_UTC}) to the end of the trace ({end_utc}). At each cut the telemetry from the launch to then is given to `zpb track {SCENARIO_PATH}` (no strategy: BEXUS flies no valve and no ballast), which fits the helium fill, the drag scale, the film's solar absorptivity and the winds per 2 km band on it and predicts the rest of the flight; the prediction is compared with the real position and altitude later in the trace. No footprint Monte Carlo (`runs` 0): the scenario's time limit ends the flight at float, so there is no landing to draw.\n",
        telemetry.points().len(), telemetry.rejected().len(), points.len());
    let _ = writeln!(md, "**The baseline has no telemetry.** There is no forecast of the day, so the scenario's wind is zero and the prediction without telemetry stays over the launch point: at the end of the trace it is {:.1} km from the real balloon (altitude error {:+.0} m). Everything the predictions below know of the wind they learned from the telemetry so far.\n",
        baseline.last().map_or(f64::NAN, Comparison::miss_km), baseline.last().map_or(f64::NAN, Comparison::altitude_error_m));

    let _ = writeln!(md, "| telemetry up to | points used | helium (kg) | drag scale | absorptivity | float reached, predicted (measured {}) | miss {:.0} min later (km) | miss {:.0} min later (km) | at the end of the trace ({end_utc}): miss (km) | real travel since the cut (km) | altitude error (m) | altitude RMS before / after the fit (m) |",
        float_s.map_or("—".into(), |t| launch().plus_seconds(t).format(0)), LEADS_S[0] / 60.0, LEADS_S[1] / 60.0);
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|");
    let f1 = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.1}"));
    let lead = |c: &[Comparison], l: f64| {
        c.iter().find(|x| x.label.starts_with(&format!("{:.0} min", l / 60.0))).map(Comparison::miss_km)
    };
    {
        let last = baseline.last();
        let _ = writeln!(md, "| no telemetry (launch point) | 0 | {:.2} (scenario) | {:.2} (scenario) | {:.5} (scenario) | {} | {} | {} | {} | {} | {} | — |",
            scenario.helium_mass_kg(), scenario.setup.scales.drag, scenario.setup.system.optics.solar_absorptivity,
            preflight.float_reached_s.map_or("—".into(), |t| launch().plus_seconds(t).format(0)),
            f1(lead(&baseline, LEADS_S[0])), f1(lead(&baseline, LEADS_S[1])),
            f1(last.map(Comparison::miss_km)), f1(last.map(|c| c.travelled_km)), last.map_or("—".into(), |c| format!("{:+.0}", c.altitude_error_m())));
    }
    let mut rows = Vec::new();
    let (mut end_line, mut lead_lines) = (Vec::new(), [Vec::new(), Vec::new()]);
    for (label, until_s, t) in &runs {
        let r = &t.report;
        let from = r.prediction.from_t_s;
        let comps = compare(&t.predicted_flight, from, &points);
        let par = |k: usize| {
            let x = &r.fit.parameters[k];
            let d = if k == 2 {
                5
            } else if k == 1 {
                3
            } else {
                2
            };
            let prior = if x.identified { "" } else { " (prior)" };
            format!("{:.d$} ± {:.d$}{prior}", x.value, x.sd)
        };
        // The predicted float: the fitted flight's when the cut is at float already.
        let float_pred = t.predicted_flight.float_reached_s.or(t.fitted_flight.float_reached_s);
        let last = comps.last();
        let _ = writeln!(
            md,
            "| {label} ({}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} / {:.0} |",
            r.fit.telemetry.last_utc,
            r.fit.telemetry.used,
            par(0),
            par(1),
            par(2),
            float_pred.map_or("—".into(), |t| format!("{} ({:.0} s)", launch().plus_seconds(t).format(0), t)),
            f1(lead(&comps, LEADS_S[0])),
            f1(lead(&comps, LEADS_S[1])),
            f1(last.map(Comparison::miss_km)),
            f1(last.map(|c| c.travelled_km)),
            last.map_or("—".into(), |c| format!("{:+.0}", c.altitude_error_m())),
            r.fit.altitude_rms_prior_m,
            r.fit.altitude_rms_m
        );
        let minutes = until_s / 60.0;
        end_line.extend(last.map(|c| (minutes, c.miss_km())));
        for (k, l) in LEADS_S.iter().enumerate() {
            lead_lines[k].extend(lead(&comps, *l).map(|m| (minutes, m)));
        }
        rows.push(json!({
            "telemetry_until": label,
            "until_s": until_s,
            "telemetry": {"points_used": r.fit.telemetry.used, "first_utc": r.fit.telemetry.first_utc, "last_utc": r.fit.telemetry.last_utc, "last_t_s": r.fit.telemetry.last_t_s},
            "fitted": r.fit.parameters,
            "correlation": r.fit.correlation,
            "altitude_rms_prior_m": r.fit.altitude_rms_prior_m,
            "altitude_rms_m": r.fit.altitude_rms_m,
            "residual_autocorrelation": r.fit.residual_autocorrelation,
            "wind_bands": r.fit.wind_bands,
            "predicted_float_reached_s": float_pred,
            "measured_float_reached_s": float_s,
            "comparisons": comps.iter().map(Comparison::to_json).collect::<Vec<_>>(),
            "warnings": r.warnings,
        }));
    }
    let _ = writeln!(md, "\nMiss: geodesic distance of the predicted position from the real one at that time (the trace interpolated between its 10 s points). Real travel: how far the real balloon moved from the cut's last point to then (for the baseline, from the launch point). Altitude error: predicted − measured. Float reached: the prediction's first arrival at float; for a cut at or after the float, the fitted flight's (the model flown from the launch with the fitted parameters), which is a fit, not a prediction. Helium, drag and absorptivity: the fit's value ± its σ ((JᵀJ/σ² + P⁻¹)⁻¹, docs/telemetry.md); \"(prior)\" marks a parameter the telemetry so far does not identify. [`miss.svg`](miss.svg) draws the misses against the telemetry time.\n");

    // The reading, from the numbers above.
    let _ = writeln!(md, "## Where it deviates, and the likely cause\n");
    let helium: Vec<(&str, f64, f64)> = runs
        .iter()
        .map(|(l, _, t)| (l.as_str(), t.report.fit.parameters[0].value, t.report.fit.parameters[0].sd))
        .collect();
    let (lo, hi) = helium.iter().fold((helium[0], helium[0]), |(lo, hi), h| {
        (if h.1 < lo.1 { *h } else { lo }, if h.1 > hi.1 { *h } else { hi })
    });
    let z = (hi.1 - lo.1) / (hi.2.powi(2) + lo.2.powi(2)).sqrt();
    let (rms_lo, rms_hi) = super::extent(runs.iter().map(|r| r.2.report.fit.altitude_rms_m));
    let rho_hi = super::extent(runs.iter().map(|r| r.2.report.fit.residual_autocorrelation)).1;
    let _ = writeln!(md, "- **The fitted helium moves by more than its σ as the telemetry grows.** It ranges from {:.2} ± {:.2} kg ({}) to {:.2} ± {:.2} kg ({}): {z:.1} combined σ apart. The σ is what the Jacobian of the altitude gives when the model's form is right and only its parameters are unknown. Here the form is not right: after the fit the altitude residuals are {rms_lo:.0}–{rms_hi:.0} m RMS with a lag-1 autocorrelation up to {rho_hi:.2}, a systematic misfit far above the GPS height's noise (results/validation/bexus32/README.md shows where the climb's speed departs from the model's: this polyethylene film's heating of the gas at a low September sun, and no sounding of the day). Each cut's fit absorbs that error into the fill (and the film's absorptivity) differently, so the stated σ is too small: read it as the telemetry's precision, not as the fill's uncertainty.",
        lo.1, lo.2, lo.0, hi.1, hi.2, hi.0);
    let worse: Vec<&str> = runs
        .iter()
        .filter(|r| r.2.report.fit.altitude_rms_m > r.2.report.fit.altitude_rms_prior_m)
        .map(|r| r.0.as_str())
        .collect();
    let drag_free = runs.iter().filter(|r| !r.2.report.fit.parameters[1].identified).count();
    if drag_free > 0 {
        let _ = writeln!(md, "- **The drag scale is not identified** at {drag_free} of {} cuts: with the residuals' autocorrelation the telemetry's information on it stays below the threshold, so it is held at its prior (docs/telemetry.md).{}",
            runs.len(),
            if worse.is_empty() { String::new() } else { format!(" At {} the altitude RMS after the fit is larger than before it (table): the fit moved the drag with the fill, then put the drag back to its prior without refitting the fill, so the fill of those cuts carries a drag the prediction does not fly. That is a defect of `zpb track`'s fit, shown here, not corrected.", worse.join(", ")) });
    }
    let before: Vec<&(String, f64, Tracked)> =
        runs.iter().filter(|(_, s, _)| float_s.is_some_and(|f| *s < f)).collect();
    let after: Vec<&(String, f64, Tracked)> = runs.iter().filter(|(_, s, _)| float_s.is_none_or(|f| *s >= f)).collect();
    let utc = |t: Option<f64>| t.map_or("—".into(), |v| launch().plus_seconds(v).format(0));
    let _ = writeln!(
        md,
        "- **Time to float** (measured {}): predicted {}.",
        utc(float_s),
        before
            .iter()
            .map(|(l, _, t)| {
                let fp = t.predicted_flight.float_reached_s;
                format!(
                    "{} with telemetry up to {l} ({})",
                    utc(fp),
                    fp.zip(float_s).map_or("—".into(), |(a, b)| format!("{:+.1} min", (a - b) / 60.0))
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    );
    let end_miss = |r: &(String, f64, Tracked)| {
        compare(&r.2.predicted_flight, r.2.report.prediction.from_t_s, &points).last().map(Comparison::miss_km)
    };
    let _ = writeln!(md, "- **The horizontal miss is the wind's.** The model's balloon drifts with the wind, and the only wind it has is the one observed so far: per 2 km band, the drift measured on the climb through it (a band with too few windows takes the nearest observed band's, shrunk over 3 km, `WIND_VERTICAL_SCALE_M`, an assumption); above the highest point so far, the top band's; and every observed correction fades into the forecast (zero here) with the time since it was observed (6 h, `WIND_MEMORY_S`, an assumption). The misses at the end of the trace with the cuts before float are {} km; with the cuts at or after float {} km. Most of each miss is made at float: the table below compares the wind each cut's prediction starts the float with (the correction of the band that holds the measured float altitude) against the real mean drift from the float (or the cut, if later) to the end of the trace.\n",
        before.iter().map(|r| f1(end_miss(r))).collect::<Vec<_>>().join(", "),
        after.iter().map(|r| f1(end_miss(r))).collect::<Vec<_>>().join(", "));
    let float_z = measured.observed.float_altitude_m.unwrap_or(f64::NAN);
    let _ = writeln!(md, "| telemetry up to | band of the float altitude (km) | its windows | wind used at float, E / N (m/s) | its weight at the end of the trace | real mean drift after it, E / N (m/s) | difference (m/s) |");
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|");
    let mut float_winds = Vec::new();
    for (label, until_s, t) in &runs {
        let bands = &t.report.fit.wind_bands;
        let in_band = bands.iter().find(|b| b.bottom_m <= float_z && float_z < b.top_m);
        let Some(b) = in_band.or(bands.last()) else { continue };
        let from = float_s.map_or(*until_s, |f| f.max(*until_s));
        let real = drift_m_s(&points, from, end_s);
        let weight = b.observed_t_s.map(|o| (-(end_s - o).abs() / crate::analysis::track::WIND_MEMORY_S).exp());
        let diff = real.map(|r| ((r.0 - b.east_m_s).powi(2) + (r.1 - b.north_m_s).powi(2)).sqrt());
        let source = match (b.observed, b.from_band_m) {
            _ if in_band.is_none() => {
                format!("not reached: the top band's, {:.0}–{:.0}", b.bottom_m / 1000.0, b.top_m / 1000.0)
            }
            (true, _) => format!("{:.0}–{:.0}", b.bottom_m / 1000.0, b.top_m / 1000.0),
            (false, Some(src)) => format!(
                "{:.0}–{:.0} (not observed: from {:.0}–{:.0})",
                b.bottom_m / 1000.0,
                b.top_m / 1000.0,
                src / 1000.0,
                (src + b.top_m - b.bottom_m) / 1000.0
            ),
            (false, None) => format!("{:.0}–{:.0} (not observed)", b.bottom_m / 1000.0, b.top_m / 1000.0),
        };
        let _ = writeln!(
            md,
            "| {label} | {source} | {} | {:.1} / {:.1} | {} | {} | {} |",
            b.windows,
            b.east_m_s,
            b.north_m_s,
            weight.map_or("—".into(), |w| format!("{w:.2}")),
            real.map_or("—".into(), |r| format!("{:.1} / {:.1}", r.0, r.1)),
            diff.map_or("—".into(), |d| format!("{d:.1}"))
        );
        float_winds.push(json!({"telemetry_until": label, "band": b, "weight_at_end_of_trace": weight, "real_mean_drift_after_m_s": real.map(|r| json!({"east": r.0, "north": r.1})), "difference_m_s": diff}));
    }
    let _ = writeln!(md);
    if let Some(f) = float_s {
        let third = (end_s - f) / 3.0;
        if let (Some(a), Some(b)) = (drift_m_s(&points, f, f + third), drift_m_s(&points, end_s - third, end_s)) {
            let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
            let _ = writeln!(md, "  The real float wind changed during the float: the mean drift over its first third ({:.0} min from {}) was ({:.1} E, {:.1} N) m/s and over its last third ({:.1} E, {:.1} N) m/s, {d:.1} m/s apart. A wind measured in the few minutes of the climb through the float band, or early in the float, is not the float's wind an hour later; with no forecast of the day there is nothing else to fly, and the observed correction also fades toward the zero forecast as it ages, which slows the predicted drift.\n",
                third / 60.0, utc(Some(f)), a.0, a.1, b.0, b.1);
        }
    }
    let alt_end: Vec<String> = runs
        .iter()
        .filter_map(|r| {
            compare(&r.2.predicted_flight, r.2.report.prediction.from_t_s, &points)
                .last()
                .map(|c| format!("{:+.0}", c.altitude_error_m()))
        })
        .collect();
    let model_drift = validation::Profile::of_flight(&preflight).slope_m_h(measured.window);
    let _ = writeln!(md, "- **Altitude.** At the end of the trace the altitude errors are {} m (cut by cut, in the table's order). The float altitude is the balloon's mass balance, and the suspended mass of `{SCENARIO_PATH}` was fitted on the float of this very trace (results/validation/bexus32), so the float height is not an independent prediction here. What is predicted is its stability: over the last hour of the trace the model's float drifts {} m/h and the real one {:.0} m/h. The model has no gas loss through the film or the duct and its gas temperature at float follows its own heat balance; a real float that sinks points at a gas colder than the model's (the low sun at 68 N, the albedo below) or at gas lost, which the trace alone cannot tell apart.\n",
        alt_end.join(", "), model_drift.map_or("—".into(), |v| format!("{v:+.0}")), measured.observed.float_drift_m_h.unwrap_or(f64::NAN));
    write_file(&dir, "README.md", &md)?;

    let body = json!({
        "scenario": SCENARIO_PATH,
        "trace": TRACE_PATH,
        "definitions": {
            "altitude": format!("GPS height above the WGS-84 ellipsoid minus the geoid ({GEOID_M} m at Esrange)"),
            "launch_utc": LAUNCH_UTC,
            "cut": "the telemetry from the launch to the cut's time is given to `zpb track`; the rest of the trace is the truth",
            "horizontal_miss_km": "geodesic distance of the predicted position from the real one (the trace interpolated linearly between its points)",
            "altitude_error_m": "predicted minus measured altitude",
            "measured_float_reached": "first time within 200 m of the float altitude (results/validation/bexus32)",
        },
        "telemetry": {"points": telemetry.points().len(), "rejected": telemetry.rejected(), "after_launch": points.len(), "end_utc": end_utc},
        "baseline_no_telemetry": {"float_reached_s": preflight.float_reached_s, "comparisons": baseline.iter().map(Comparison::to_json).collect::<Vec<_>>()},
        "cuts": rows,
        "float_wind": float_winds,
    });
    write_file(&dir, "validation.json", &(serde_json::to_string_pretty(&body).unwrap_or_default() + "\n"))?;

    let x = |c: &[(String, f64)]| (c.first().map_or(0.0, |v| v.1 / 60.0), c.last().map_or(0.0, |v| v.1 / 60.0));
    let (x0, x1) = x(&cut_list);
    let base_end = baseline.last().map_or(f64::NAN, Comparison::miss_km);
    let lines = [
        (format!("at the end of the trace ({end_utc})"), end_line),
        (format!("{:.0} min after the cut", LEADS_S[0] / 60.0), std::mem::take(&mut lead_lines[0])),
        (format!("{:.0} min after the cut", LEADS_S[1] / 60.0), std::mem::take(&mut lead_lines[1])),
        ("no telemetry, at the end of the trace".to_string(), vec![(x0, base_end), (x1, base_end)]),
    ];
    write_file(
        &dir,
        "miss.svg",
        &chart(
            "BEXUS 32: zpb track's horizontal miss vs telemetry time",
            "telemetry up to (min after launch)",
            "horizontal miss (km)",
            &lines,
        )?,
    )?;
    Ok(vec![dir.join("README.md"), dir.join("validation.json"), dir.join("miss.svg")])
}
