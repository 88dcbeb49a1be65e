//! Monte Carlo dispersion of a planned flight: what spread of landing points, speeds and times to
//! expect when the inputs are uncertain.
//!
//! Run k draws its perturbations from ChaCha8 seeded with the run seed and stream k, in a fixed order,
//! so each run depends only on (seed, k): the same numbers with one thread and with many, and any
//! run can be replayed alone. Normal deviates come from the Box–Muller transform.

use crate::environment::WindPerturbation;
use crate::error::ZpbError;
use crate::flight::{simulate, FlightOutcome, SimOptions};
use crate::planner::airspace::LocalPlane;
use crate::planner::assess::assess;
use crate::planner::mission::Mission;
use crate::scenario::Scenario;
use crate::strategy::Strategy;
use crate::summary::Summary;
use crate::sun::SunEphemeris;
use nalgebra::{Matrix2, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// One-sigma dispersions. Every field may be left out of a mission file; the defaults are listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dispersions {
    /// Initial helium mass, kg (default 3 kg, about 0.5 % of the fill).
    pub helium_mass_sd_kg: f64,
    /// Launch delay, s: the delay is |N(0, sd)| (default 600 s).
    pub launch_delay_sd_s: f64,
    /// Wind speed scale for the whole flight, relative (default 0.10).
    pub wind_speed_scale_sd: f64,
    /// Wind direction offset for the whole flight, degrees (default 10°).
    pub wind_direction_sd_deg: f64,
    /// Height of the altitude bands with their own extra wind dispersion, m (default 2000 m).
    pub wind_band_m: f64,
    /// Extra wind speed scale per band, relative (default 0.05).
    pub wind_band_speed_sd: f64,
    /// Extra wind direction offset per band, degrees (default 5°).
    pub wind_band_direction_sd_deg: f64,
    /// Drag coefficient scale, relative (default 0.05).
    pub drag_scale_sd: f64,
    /// Film solar absorptivity, absolute (default 0.02).
    pub solar_absorptivity_sd: f64,
    /// Film infrared emissivity, absolute (default 0.02).
    pub ir_emissivity_sd: f64,
    /// Valve discharge coefficient, relative (default 0.05).
    pub valve_coefficient_sd: f64,
    /// Ballast flow rate error, relative (default 0.02).
    pub ballast_rate_sd: f64,
}

impl Default for Dispersions {
    fn default() -> Self {
        Self {
            helium_mass_sd_kg: 3.0,
            launch_delay_sd_s: 600.0,
            wind_speed_scale_sd: 0.10,
            wind_direction_sd_deg: 10.0,
            wind_band_m: 2000.0,
            wind_band_speed_sd: 0.05,
            wind_band_direction_sd_deg: 5.0,
            drag_scale_sd: 0.05,
            solar_absorptivity_sd: 0.02,
            ir_emissivity_sd: 0.02,
            valve_coefficient_sd: 0.05,
            ballast_rate_sd: 0.02,
        }
    }
}

impl Dispersions {
    /// No dispersion at all (every run is the nominal flight).
    pub fn none() -> Self {
        Self {
            helium_mass_sd_kg: 0.0,
            launch_delay_sd_s: 0.0,
            wind_speed_scale_sd: 0.0,
            wind_direction_sd_deg: 0.0,
            wind_band_m: 2000.0,
            wind_band_speed_sd: 0.0,
            wind_band_direction_sd_deg: 0.0,
            drag_scale_sd: 0.0,
            solar_absorptivity_sd: 0.0,
            ir_emissivity_sd: 0.0,
            valve_coefficient_sd: 0.0,
            ballast_rate_sd: 0.0,
        }
    }

    /// Checks every value (finite, ≥ 0; band height ≥ 100 m); the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let v = serde_json::to_value(self).unwrap_or_default();
        if let Some(map) = v.as_object() {
            for (k, x) in map {
                let x = x.as_f64().unwrap_or(f64::NAN);
                if !(x.is_finite() && x >= 0.0) {
                    return Err(format!("dispersions.{k} = {x}: must be a finite standard deviation >= 0"));
                }
            }
        }
        if self.wind_band_m < 100.0 {
            return Err(format!("dispersions.wind_band_m = {}: must be >= 100 m", self.wind_band_m));
        }
        Ok(())
    }
}

/// Normal deviates from a run's stream (Box–Muller).
struct Normals(ChaCha8Rng);

impl Normals {
    fn for_run(seed: u64, run: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(run);
        Self(rng)
    }
    fn next(&mut self) -> f64 {
        let u1: f64 = 1.0 - self.0.random::<f64>(); // (0, 1]
        let u2: f64 = self.0.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

fn scale_ballast(strategy: &Strategy, f: f64) -> Strategy {
    match strategy.clone() {
        Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => {
            Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s: ballast_rate_kg_s * f }
        }
        Strategy::Timed { valve, mut ballast } => {
            ballast.iter_mut().for_each(|b| b.rate_kg_s *= f);
            Strategy::Timed { valve, ballast }
        }
        s => s,
    }
}

/// The scenario and strategy of run `run` (perturbations drawn in a fixed order).
pub fn perturbed(
    scenario: &Scenario,
    strategy: &Strategy,
    d: &Dispersions,
    seed: u64,
    run: u64,
) -> (Scenario, Strategy) {
    let mut n = Normals::for_run(seed, run);
    let mut sc = scenario.clone();
    let helium = sc.initial.helium_mass_kg;
    sc.initial.helium_mass_kg = (helium + d.helium_mass_sd_kg * n.next()).max(0.01 * helium);
    let delay = (d.launch_delay_sd_s * n.next()).abs();
    if delay > 0.0 {
        sc.environment.launch_time = sc.environment.launch_time.plus_seconds(delay);
        sc.environment.sun = SunEphemeris::new(sc.environment.sun.model(), sc.environment.launch_time, sc.time_limit_s);
    }
    let speed_scale = (1.0 + d.wind_speed_scale_sd * n.next()).max(0.0);
    let rotation_rad = (d.wind_direction_sd_deg * n.next()).to_radians();
    let nbands = (40_000.0 / d.wind_band_m).ceil() as usize;
    let bands = (0..nbands)
        .map(|_| {
            ((1.0 + d.wind_band_speed_sd * n.next()).max(0.0), (d.wind_band_direction_sd_deg * n.next()).to_radians())
        })
        .collect();
    sc.environment.wind_perturbation =
        Some(WindPerturbation { speed_scale, rotation_rad, band_m: d.wind_band_m, bands });
    sc.system.drag_scale = (1.0 + d.drag_scale_sd * n.next()).max(0.1);
    let o = &mut sc.system.optics;
    o.solar_absorptivity =
        (o.solar_absorptivity + d.solar_absorptivity_sd * n.next()).clamp(0.0, 1.0 - o.solar_transmissivity);
    o.ir_emissivity = (o.ir_emissivity + d.ir_emissivity_sd * n.next()).clamp(0.01, 1.0);
    sc.system.valve_coefficient *= (1.0 + d.valve_coefficient_sd * n.next()).max(0.0);
    let ballast = (1.0 + d.ballast_rate_sd * n.next()).max(0.0);
    (sc, scale_ballast(strategy, ballast))
}

/// One run's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub run: u64,
    pub outcome: FlightOutcome,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    pub landing_speed_m_s: Option<f64>,
    pub flight_time_s: f64,
    pub ballast_left_kg: f64,
    /// Smallest airspace clearance over the trajectory, km (negative: it left the airspace).
    pub airspace_clearance_km: f64,
    pub feasible: bool,
    pub cost: f64,
}

/// Flies run `run` and judges it against the mission.
pub fn run_one(
    mission: &Mission,
    strategy: &Strategy,
    d: &Dispersions,
    seed: u64,
    run: u64,
) -> Result<(RunResult, Summary), ZpbError> {
    let (sc, st) = perturbed(&mission.scenario, strategy, d, seed, run);
    let flight = simulate(&sc, &st, &SimOptions::default())?;
    let summary = Summary::new(&sc, &flight)?;
    let a = assess(mission, &flight, summary.clone());
    let clearance = a.requirements.iter().find(|r| r.name == "airspace_clearance_km").map_or(f64::NAN, |r| r.value);
    Ok((
        RunResult {
            run,
            outcome: summary.outcome,
            landing_lat_deg: summary.landing_lat_deg,
            landing_lon_deg: summary.landing_lon_deg,
            landing_speed_m_s: summary.landing_speed_m_s,
            flight_time_s: summary.flight_time_s,
            ballast_left_kg: summary.ballast_final_kg,
            airspace_clearance_km: clearance,
            feasible: a.feasible,
            cost: a.cost(),
        },
        summary,
    ))
}

/// 5th, 50th and 95th percentiles (nearest rank).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
}

fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    let k = ((p / 100.0 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

/// Percentiles of the finite values (None when there are none).
pub fn percentiles(values: impl Iterator<Item = f64>) -> Option<Percentiles> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(Percentiles { p5: nearest_rank(&v, 5.0), p50: nearest_rank(&v, 50.0), p95: nearest_rank(&v, 95.0) })
}

/// A covariance ellipse on the ground: semi-axes (km) and the azimuth of the major axis (° from north).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ellipse {
    pub semi_major_km: f64,
    pub semi_minor_km: f64,
    pub major_axis_azimuth_deg: f64,
}

/// The landing footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Footprint {
    pub landed_runs: usize,
    pub mean_lat_deg: f64,
    pub mean_lon_deg: f64,
    /// Covariance of the landing points, km² (east-east, east-north, north-north).
    pub covariance_km2: [f64; 3],
    pub sigma1: Ellipse,
    pub sigma2: Ellipse,
    /// Radius around the mean landing point holding 95 % of the landings, km.
    pub radius95_km: f64,
}

/// The footprint of landing points (lat, lon in degrees); None with fewer than two points.
pub fn footprint(points: &[(f64, f64)]) -> Option<Footprint> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mean_lat = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_lon = points.iter().map(|p| p.1).sum::<f64>() / n;
    let plane = LocalPlane::new(mean_lat, mean_lon);
    let xy: Vec<[f64; 2]> = points.iter().map(|p| plane.project(p.0, p.1)).collect();
    let (mx, my) = (xy.iter().map(|p| p[0]).sum::<f64>() / n, xy.iter().map(|p| p[1]).sum::<f64>() / n);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in &xy {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let (sxx, sxy, syy) = (sxx / (n - 1.0), sxy / (n - 1.0), syy / (n - 1.0));
    let eig = SymmetricEigen::new(Matrix2::new(sxx, sxy, sxy, syy));
    let (imax, imin) = if eig.eigenvalues[0] >= eig.eigenvalues[1] { (0, 1) } else { (1, 0) };
    let axis = eig.eigenvectors.column(imax);
    let azimuth = axis[0].atan2(axis[1]).to_degrees().rem_euclid(180.0);
    let ellipse = |k: f64| Ellipse {
        semi_major_km: k * eig.eigenvalues[imax].max(0.0).sqrt(),
        semi_minor_km: k * eig.eigenvalues[imin].max(0.0).sqrt(),
        major_axis_azimuth_deg: azimuth,
    };
    let mut r: Vec<f64> = xy.iter().map(|p| ((p[0] - mx).powi(2) + (p[1] - my).powi(2)).sqrt()).collect();
    r.sort_by(f64::total_cmp);
    Some(Footprint {
        landed_runs: points.len(),
        mean_lat_deg: mean_lat,
        mean_lon_deg: mean_lon,
        covariance_km2: [sxx, sxy, syy],
        sigma1: ellipse(1.0),
        sigma2: ellipse(2.0),
        radius95_km: nearest_rank(&r, 95.0),
    })
}

/// The Monte Carlo report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub mission: String,
    pub runs: usize,
    pub seed: u64,
    pub dispersions: Dispersions,
    pub strategy: Strategy,
    pub outcomes: std::collections::BTreeMap<String, usize>,
    pub footprint: Option<Footprint>,
    /// Fraction of runs whose whole trajectory stayed inside the airspace.
    pub probability_inside_airspace: f64,
    /// Fraction of runs meeting every requirement.
    pub probability_feasible: f64,
    pub landing_speed_m_s: Option<Percentiles>,
    pub flight_time_s: Option<Percentiles>,
    pub ballast_left_kg: Option<Percentiles>,
    /// The five runs with the highest mission cost; replay one with `--replay RUN --seed SEED`.
    pub worst_runs: Vec<RunResult>,
    #[serde(skip)]
    pub results: Vec<RunResult>,
}

/// Flies `runs` dispersed runs of `strategy` for `mission`.
pub fn run(
    mission: &Mission,
    strategy: &Strategy,
    d: &Dispersions,
    runs: usize,
    seed: u64,
    progress: bool,
) -> Result<Report, ZpbError> {
    d.validate().map_err(|rule| ZpbError::Invalid {
        path: mission.file.name.clone(),
        field: "dispersions".into(),
        value: "…".into(),
        rule,
    })?;
    let done = AtomicUsize::new(0);
    let results: Vec<RunResult> = (0..runs as u64)
        .into_par_iter()
        .map(|k| {
            let r = run_one(mission, strategy, d, seed, k).map(|(r, _)| r);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if progress && (n % 10 == 0 || n == runs) {
                eprint!("\rmontecarlo: {n}/{runs} runs   ");
                if n == runs {
                    eprintln!();
                }
            }
            r
        })
        .collect::<Result<_, _>>()?;
    let mut outcomes = std::collections::BTreeMap::new();
    for r in &results {
        *outcomes.entry(r.outcome.as_str().to_string()).or_insert(0) += 1;
    }
    let points: Vec<(f64, f64)> =
        results.iter().filter_map(|r| Some((r.landing_lat_deg?, r.landing_lon_deg?))).collect();
    let frac = |f: &dyn Fn(&RunResult) -> bool| results.iter().filter(|r| f(r)).count() as f64 / runs.max(1) as f64;
    let mut worst = results.clone();
    worst.sort_by(|a, b| b.cost.total_cmp(&a.cost).then(a.run.cmp(&b.run)));
    worst.truncate(5);
    Ok(Report {
        mission: mission.file.name.clone(),
        runs,
        seed,
        dispersions: d.clone(),
        strategy: strategy.clone(),
        outcomes,
        footprint: footprint(&points),
        probability_inside_airspace: frac(&|r| r.airspace_clearance_km >= 0.0),
        probability_feasible: frac(&|r| r.feasible),
        landing_speed_m_s: percentiles(results.iter().filter_map(|r| r.landing_speed_m_s)),
        flight_time_s: percentiles(results.iter().map(|r| r.flight_time_s)),
        ballast_left_kg: percentiles(results.iter().map(|r| r.ballast_left_kg)),
        worst_runs: worst,
        results,
    })
}
