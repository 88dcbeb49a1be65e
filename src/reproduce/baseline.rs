//! results/baseline: the paper's Table 1 flight against every published baseline number, with the
//! sensitivity runs that locate the causes of the differences.

use crate::balloon::dynamics::DragModel;
use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::environment::sun::SunModel;
use crate::error::ZpbError;
use crate::output::files::{write_file, write_flight, write_pictures};
use crate::output::Series;
use crate::paper;
use crate::sim::flight::Flight;
use crate::sim::summary::Summary;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
    cause: String,
}

/// The sensitivity runs that locate the causes; each changes one modelling choice. In order: the
/// default, the paper's sun, constant C_d = 0.45, film specific heat 1000 and 4000 J/(kg K).
fn sensitivity_runs(scenario: &Scenario) -> Result<Vec<(String, Summary)>, ZpbError> {
    let mut variants: Vec<(String, Scenario)> = vec![("zpb default (MODEL.md)".into(), scenario.clone())];
    variants.push(("paper's sun formulas (eqs 8–13)".into(), scenario.derive("variant", |f| f.sun = SunModel::Paper)?));
    variants.push((
        "constant C_d = 0.45 (paper's validation runs)".into(),
        scenario.derive("variant", |f| f.drag = DragModel::Constant { cd: 0.45 })?,
    ));
    for cf in [1000.0, 4000.0] {
        variants.push((
            format!("film specific heat {cf:.0} J/(kg K) (paper gives none; default 2092)"),
            scenario.derive("variant", |f| f.balloon.film_specific_heat_j_kg_k = cf)?,
        ));
    }
    variants.into_iter().map(|(name, sc)| Ok((name, crate::fly(&sc, &Strategy::None {})?.1))).collect()
}

/// The causes of the differences from the paper's baseline, in words with the numbers of the runs
/// made now: (superheat, heat, wind, ascent, descent).
fn causes(s: &Summary, runs: &[(String, Summary)], peak_at_m: f64) -> [String; 5] {
    let (sun, cd045, film_lo, film_hi) = (&runs[1].1, &runs[2].1, &runs[3].1, &runs[4].1);
    let superheat = format!("Not isolated. The sensitivity runs below show it is neither the sun model (paper's formulas: {:+.1} K) nor the film specific heat the paper leaves out (1000–4000 J/(kg K): {:+.1} / {:+.1} K). The remaining candidates are the readings of the heat balance the paper leaves open (inner-wall gain, albedo area: `variants.md` flies each) and the radiative terms it prints garbled (air mass eqs 6–7, transmittance eq 5); `variants.md` also shows by float statics that the paper's own superheat, vented helium and maximum altitude cannot all hold. Not tuned.", sun.max_gas_minus_air_k, film_lo.max_gas_minus_air_k, film_hi.max_gas_minus_air_k);
    let heat = "Follows from the stronger noon superheat (see that row): more heating at float expands the gas and vents more helium, so the balloon descends with less lift, faster, and lands harder.".to_string();
    let fit = crate::environment::wind::WindProfile::PaperFit(Default::default());
    let w = fit.at(s.float_altitude_m.unwrap_or(s.max_altitude_m));
    let wind = format!("The paper's printed wind fit (eqs 31–32) does not carry a 20 km float {:.0} km at {}°: at float it blows {:.1} m/s toward {:.0}°, and the raw soundings behind the paper's own run are unpublished (docs/MODEL.md §9). Not tuned.", paper::baseline::RANGE_KM, paper::baseline::AZIMUTH_DEG, w.speed_m_s(), w.toward_deg());
    // Terminal speed scales as C_d^(-1/2): the C_d that would give the paper's peak at the same lift.
    let peak = paper::baseline::PEAK_ASCENT_SPEED_M_S;
    let cd_needed = 0.3 * (s.max_ascent_speed_m_s / peak).powi(2);
    let ascent = format!("The peak comes {peak_at_m:.0} m above the ground, where Re > 1e6 and eq 44 gives C_d = 0.3. The drag law is the lever (constant C_d = 0.45 gives {:.2} m/s, below); terminal speed scales as C_d^(-1/2), so {peak} m/s would need C_d ≈ {cd_needed:.2}, or more free lift than Table 1's masses give ({:.0} kg). The paper's own Fig. 6 shows differences of this size between models.", cd045.max_ascent_speed_m_s, s.launch_free_lift_kg);
    let descent = "Follows from the faster, heavier descent (landing-speed row); zpb measures the descent from the last time within 500 m below the float-reached altitude.".to_string();
    [superheat, heat, wind, ascent, descent]
}

/// Runs the baseline and writes results/baseline: summary, trajectory and the comparison table.
pub fn reproduce(out: &Path) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("baseline");
    let scenario = Scenario::embedded_default();
    let (flight, mut s) = crate::fly(&scenario, &Strategy::None {})?;
    s.inputs = Some(scenario.inputs_echo(&Strategy::None {}, None));
    write_flight(&dir, &scenario, &flight, &s)?;
    let series = [Series {
        label: "uncontrolled".into(),
        scenario: &scenario,
        flight: &flight,
        kind: crate::output::TrackKind::Uncontrolled,
    }];
    write_pictures(&dir, "paper-table1 baseline", &series, None)?;
    let ext = ascent_speed_extrema(&flight, 0.3);
    let w_shape = ext.len() >= 4 && ext[0].3 && !ext[1].3 && ext[2].3 && !ext[3].3;
    let runs = sensitivity_runs(&scenario)?;
    let [cause_superheat, cause_heat, cause_wind, cause_ascent, cause_descent] =
        causes(&s, &runs, ext.first().map_or(f64::NAN, |e| e.1));

    let rows = [
        Row {
            name: "maximum altitude",
            unit: "m",
            paper: paper::baseline::MAX_ALTITUDE_M,
            zpb: Some(s.max_altitude_m),
            digits: 1,
            cause: String::new(),
        },
        Row {
            name: "peak ascent speed",
            unit: "m/s",
            paper: paper::baseline::PEAK_ASCENT_SPEED_M_S,
            zpb: Some(s.max_ascent_speed_m_s),
            digits: 3,
            cause: cause_ascent.clone(),
        },
        Row {
            name: "supercooling (gas − air, min)",
            unit: "K",
            paper: paper::baseline::SUPERCOOLING_K,
            zpb: Some(s.min_gas_minus_air_k),
            digits: 2,
            cause: String::new(),
        },
        Row {
            name: "noon superheat (gas − air, max)",
            unit: "K",
            paper: paper::baseline::SUPERHEAT_K,
            zpb: Some(s.max_gas_minus_air_k),
            digits: 2,
            cause: cause_superheat.clone(),
        },
        Row {
            name: "helium vented",
            unit: "kg",
            paper: paper::baseline::HELIUM_VENTED_KG,
            zpb: Some(s.helium_vented_kg),
            digits: 1,
            cause: cause_heat.clone(),
        },
        Row {
            name: "flight time",
            unit: "h",
            paper: paper::baseline::FLIGHT_TIME_H,
            zpb: Some(s.flight_time_s / 3600.0),
            digits: 2,
            cause: String::new(),
        },
        Row {
            name: "landing speed",
            unit: "m/s",
            paper: paper::baseline::LANDING_SPEED_M_S,
            zpb: s.landing_speed_m_s,
            digits: 3,
            cause: cause_heat.clone(),
        },
        Row {
            name: "descent time − ascent time",
            unit: "min",
            paper: paper::baseline::DESCENT_MINUS_ASCENT_MIN,
            zpb: s.descent_time_s.zip(s.ascent_time_s).map(|(d, a)| (d - a) / 60.0),
            digits: 1,
            cause: cause_descent.clone(),
        },
        Row {
            name: "range launch → landing",
            unit: "km",
            paper: paper::baseline::RANGE_KM,
            zpb: Some(s.range_km),
            digits: 3,
            cause: cause_wind.clone(),
        },
        Row {
            name: "azimuth launch → landing",
            unit: "°",
            paper: paper::baseline::AZIMUTH_DEG,
            zpb: Some(s.azimuth_deg),
            digits: 1,
            cause: cause_wind.clone(),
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
                    if rel.abs() > 0.10 { r.cause.as_str() } else { "" },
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
    for (name, v) in &runs {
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
    let _ = writeln!(md, "\nThe paper's ambiguous readings of its printed equations (docs/MODEL.md §9.1) as model variants, against every number above, with the float-statics check of which paper numbers can hold together: `variants.md`.");
    let readme = dir.join("README.md");
    write_file(&dir, "README.md", &md)?;
    Ok(vec![dir.join("summary.json"), dir.join("trajectory.csv"), dir.join("trajectory.geojson"), readme])
}
