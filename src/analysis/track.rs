//! `zpb track`: the model fitted to the telemetry of a flight under way, and the rest of the flight
//! predicted from its last point.
//!
//! - **Winds.** The model's balloon drifts with the wind (its horizontal position follows the wind,
//!   docs/MODEL.md §1), so the telemetry's drift measures the wind along the track. Per altitude band
//!   (the dispersions' `wind_band_m`) the correction to the forecast (east and north) is the linear
//!   least-squares fit of the observed displacements over [`WIND_WINDOW_S`] windows, with the prior
//!   N(0, [`WIND_PRIOR_SD_M_S`]²) per component: a band with few windows stays near the forecast.
//!   The correction is used again wherever the flight passes through the same heights (the descent
//!   through the ascent's winds), fading back into the forecast with time ([`WIND_MEMORY_S`]).
//! - **Vertical parameters.** The helium fill, a drag-coefficient scale and the film's solar
//!   absorptivity are fitted by least squares of the simulated altitude against the observed one
//!   (argmin's Nelder–Mead on the whitened parameters, with the priors as pseudo-observations: the
//!   MAP estimate). Their covariance is (JᵀJ/σ² + P⁻¹)⁻¹ with J the altitude's Jacobian at the optimum
//!   (central differences), σ² the residual variance inflated for the residuals' lag-1
//!   autocorrelation (n/n_eff), and P the prior covariance. A parameter whose posterior σ is still
//!   more than [`IDENTIFIED_RATIO`] of the prior's is not identified by the data so far: it is held at
//!   its prior with the prior's σ (the output says so), and the others are fitted again with it
//!   held.
//! - **Prediction.** From the last telemetry point: observed altitude, position and vertical speed,
//!   the fitted simulation's temperatures, helium and ballast; the fitted model, the forecast plus
//!   the observed winds. A seeded Monte Carlo over the fitted uncertainties gives the footprint (run k
//!   draws from stream k of the seed: the same numbers with one thread and with many).

use crate::analysis::montecarlo::sample::disperse_absorptivity;
use crate::analysis::montecarlo::stats::{footprint, Footprint};
use crate::analysis::replan::{check_mission_for, replan, FlightSoFar};
pub use crate::analysis::replan::{DecisionState, PlanStatus, PlannedDecision, PlannedLanding, TrackPlan};
use crate::config::dispersions::Dispersions;
use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::config::telemetry::{RejectedRow, Telemetry, TelemetryFormat, TelemetryPoint};
use crate::control::controller::Controller;
use crate::control::strategy::Strategy;
use crate::environment::earth;
use crate::environment::WindCorrection;
use crate::error::ZpbError;
use crate::numerics::standard_normal;
use crate::sim::flight::{continue_from, simulate, simulate_until, Flight, FlightOutcome, SimOptions, Start};
use crate::sim::setup::FlightSetup;
use crate::sim::summary::Summary;
use crate::warning::{Warning, WarningCode};
use nalgebra::{DMatrix, Matrix3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::{Arc, Mutex};

/// Altitude observations for the vertical fit are taken at least this far apart, s (1 Hz telemetry
/// holds little more about the fill and the drag than one point per half minute, and the fit's cost
/// is a flight per evaluation either way).
pub const FIT_SPACING_S: f64 = 30.0;

/// The windows over which the drift is measured, s: long enough that GPS noise (a few metres) is
/// small against the displacement (at 5 m/s, 300 m), short enough to resolve a 2 km band on ascent.
pub const WIND_WINDOW_S: f64 = 60.0;

/// The prior one-sigma error of a forecast wind component, m/s. An assumption, not calibrated here:
/// the vector RMS of GFS short-range winds against radiosondes is ~3–5 m/s in the troposphere
/// (WMO/CBS verification scores), about 3 m/s per component.
pub const WIND_PRIOR_SD_M_S: f64 = 3.0;

/// An observed wind fades back into the forecast with this time constant, s. An assumption, not
/// calibrated: forecast wind errors at one height persist for hours (synoptic scales), so 6 h.
pub const WIND_MEMORY_S: f64 = 6.0 * 3600.0;

/// The vertical correlation length of forecast wind errors, m: a band not observed takes the
/// nearest observed band's correction times exp(−Δz / this). An assumption, not calibrated: wind
/// errors of global forecasts are correlated over a few kilometres in height.
pub const WIND_VERTICAL_SCALE_M: f64 = 3000.0;

/// The altitude misfit assumed before the first fit, m (GPS height noise and model error together):
/// the second pass uses the misfit found.
const ALTITUDE_SD_START_M: f64 = 20.0;

/// A parameter is identified when its posterior σ is below this share of its prior σ.
pub const IDENTIFIED_RATIO: f64 = 0.7;

/// Fewer wind windows than this in a band leave it at the forecast (the band is not observed).
const MIN_WIND_WINDOWS: usize = 3;

/// Central-difference step of the Jacobian, prior σ.
const JACOBIAN_STEP: f64 = 0.05;

/// Nelder–Mead limits of the vertical fit.
const FIT_MAX_ITERS: u64 = 120;
const FIT_SD_TOLERANCE: f64 = 1e-4;

/// Recorded samples of the fitted flights, s (their altitude is interpolated at the telemetry times).
const FIT_SAMPLE_S: f64 = 5.0;

/// What `zpb track` is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    /// The prior σ of the fitted parameters and the wind bands' height (a mission's dispersions, or
    /// the defaults).
    pub priors: Dispersions,
    /// Monte Carlo runs of the footprint (0: none).
    pub runs: usize,
    pub seed: u64,
    /// A mission: its remaining decisions are re-planned from the current state (the report's
    /// `plan`). It must be for the tracked flight (the same launch, balloon and ballast).
    pub mission: Option<Mission>,
}

impl Default for TrackOptions {
    fn default() -> Self {
        Self { priors: Dispersions::default(), runs: 200, seed: 1, mission: None }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedParameter {
    pub name: &'static str,
    pub unit: &'static str,
    pub prior: f64,
    pub prior_sd: f64,
    pub value: f64,
    pub sd: f64,
    /// Whether the telemetry so far identifies it (posterior σ below [`IDENTIFIED_RATIO`] of the
    /// prior's); if not, `value` and `sd` are the prior's.
    pub identified: bool,
    /// The posterior σ over the prior σ.
    pub sd_ratio: f64,
}

/// The wind correction of one altitude band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindBand {
    pub bottom_m: f64,
    pub top_m: f64,
    /// Drift windows observed in the band.
    pub windows: usize,
    /// Whether the band was observed (at least [`MIN_WIND_WINDOWS`] windows); else at the forecast.
    pub observed: bool,
    pub east_m_s: f64,
    pub north_m_s: f64,
    pub east_sd_m_s: f64,
    pub north_sd_m_s: f64,
    /// For a band not observed: the bottom of the observed band its correction comes from (shrunk
    /// with the vertical distance, [`WIND_VERTICAL_SCALE_M`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from_band_m: Option<f64>,
    /// Mean time of the band's observations, s after launch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observed_t_s: Option<f64>,
}

/// What the telemetry held and what of it was used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TelemetryUse {
    pub name: String,
    pub format: TelemetryFormat,
    pub points: usize,
    /// Points in the flight (after the launch, before the time limit).
    pub used: usize,
    pub first_utc: String,
    pub last_utc: String,
    /// The last point, s after launch.
    pub last_t_s: f64,
    pub rejected: Vec<RejectedRow>,
}

/// The fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    pub telemetry: TelemetryUse,
    pub parameters: Vec<FittedParameter>,
    /// Correlations of the parameters (row-major, in their order).
    pub correlation: Vec<Vec<f64>>,
    pub wind_bands: Vec<WindBand>,
    pub altitude_points: usize,
    /// RMS of simulated minus observed altitude at the fit's points, before and after the fit, m.
    pub altitude_rms_prior_m: f64,
    pub altitude_rms_m: f64,
    /// Lag-1 autocorrelation of the altitude residuals (the σ are inflated by (1+ρ)/(1−ρ)).
    pub residual_autocorrelation: f64,
    pub evaluations: usize,
}

/// The predicted rest of the flight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackPrediction {
    /// The last telemetry point it starts from.
    pub from_utc: String,
    pub from_t_s: f64,
    pub from_altitude_m: f64,
    pub from_vertical_speed_m_s: f64,
    pub outcome: FlightOutcome,
    pub landing_utc: Option<String>,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    pub landing_speed_m_s: Option<f64>,
    /// The pre-flight prediction's landing (the scenario with the priors, forecast winds), for
    /// comparison.
    pub preflight_landing_lat_deg: Option<f64>,
    pub preflight_landing_lon_deg: Option<f64>,
    pub preflight_landing_utc: Option<String>,
    /// The predicted flight's summary (times after launch; `launch_free_lift_kg` is the fitted fill's).
    pub summary: Summary,
}

/// The Monte Carlo footprint over the fitted uncertainties.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackFootprint {
    pub runs: usize,
    pub seed: u64,
    pub landed: usize,
    /// None with fewer than two landings.
    pub footprint: Option<Footprint>,
    /// Landing times, UTC (5th, 50th, 95th percentiles).
    pub landing_utc_p5: Option<String>,
    pub landing_utc_p50: Option<String>,
    pub landing_utc_p95: Option<String>,
}

/// Everything `zpb track --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackReport {
    pub fit: Fit,
    pub prediction: TrackPrediction,
    pub footprint: TrackFootprint,
    pub plan: TrackPlan,
    pub warnings: Vec<Warning>,
}

/// The report with the flights behind it (for the files of `--out`).
#[derive(Debug, Clone)]
pub struct Tracked {
    pub report: TrackReport,
    /// The fitted model (with the observed winds): the scenario with the fitted fill, drag and film.
    pub fitted_scenario: Scenario,
    /// The fitted model flown from launch to the last telemetry point.
    pub fitted_flight: Flight,
    /// The prediction from the last telemetry point.
    pub predicted_flight: Flight,
    /// The telemetry points used, with their times after launch.
    pub observed: Vec<(f64, TelemetryPoint)>,
}

/// The vertical parameters, whitened: x = (θ − prior) / prior σ.
#[derive(Debug, Clone, Copy)]
struct Priors {
    helium_sd_kg: f64,
    drag_sd: f64,
    absorptivity_sd: f64,
}

const N_PARAMS: usize = 3;

fn setup_for(base: &FlightSetup, p: &Priors, x: &[f64]) -> FlightSetup {
    let mut s = base.clone();
    let helium = s.initial.helium_mass_kg;
    s.initial.helium_mass_kg = (helium + p.helium_sd_kg * x[0]).max(0.01 * helium);
    s.scales.drag = (base.scales.drag * (1.0 + p.drag_sd * x[1])).max(0.1);
    disperse_absorptivity(&mut s.system.optics, p.absorptivity_sd * x[2]);
    s
}

/// Linear interpolation of a flight's altitude at `t_s` (its last state after its end).
fn altitude_at(f: &Flight, t_s: f64) -> f64 {
    let s = &f.samples;
    if t_s >= f.final_time_s {
        return f.final_state.altitude_m;
    }
    let k = s.partition_point(|x| x.t_s <= t_s);
    if k == 0 {
        return s[0].state.altitude_m;
    }
    let a = &s[k - 1];
    let (tb, hb) = s.get(k).map_or((f.final_time_s, f.final_state.altitude_m), |b| (b.t_s, b.state.altitude_m));
    if tb <= a.t_s {
        return hb;
    }
    a.state.altitude_m + (hb - a.state.altitude_m) * (t_s - a.t_s) / (tb - a.t_s)
}

/// Points thinned to at least `spacing_s` apart (the last point always kept).
fn thinned(points: &[(f64, TelemetryPoint)], spacing_s: f64) -> Vec<(f64, TelemetryPoint)> {
    let mut out: Vec<(f64, TelemetryPoint)> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let last = i + 1 == points.len();
        if out.last().is_none_or(|q| p.0 - q.0 >= spacing_s) || last {
            if last && out.last().is_some_and(|q| p.0 - q.0 < 0.5 * spacing_s) && out.len() > 1 {
                out.pop();
            }
            out.push(*p);
        }
    }
    out
}

/// One vertical fit: the whitened parameters at the optimum, the residual scale (m) and lag-1
/// autocorrelation there, and the altitude's Jacobian (m per prior σ; 0 for a held parameter).
struct VerticalFit {
    x: [f64; N_PARAMS],
    sd_alt: f64,
    rho: f64,
    jac: DMatrix<f64>,
}

fn lag1(r: &[f64]) -> f64 {
    if r.len() < 3 {
        return 0.0;
    }
    let m = r.iter().sum::<f64>() / r.len() as f64;
    let v: f64 = r.iter().map(|x| (x - m).powi(2)).sum();
    if v <= 0.0 {
        return 0.0;
    }
    let c: f64 = r.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
    (c / v).clamp(0.0, 0.95)
}

/// Per band: the observed wind minus the forecast, fitted with its prior.
fn fit_winds(
    setup: &FlightSetup,
    points: &[(f64, TelemetryPoint)],
    band_m: f64,
    last_t_s: f64,
) -> (Vec<WindBand>, WindCorrection) {
    let windows = thinned(points, WIND_WINDOW_S);
    let top = windows.iter().map(|p| p.1.altitude_m).fold(0.0, f64::max);
    let nbands = ((top / band_m).floor() as usize + 1).max(1);
    let mut per: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new(); nbands];
    for w in windows.windows(2) {
        let ((ta, a), (tb, b)) = (w[0], w[1]);
        let dt = tb - ta;
        if dt <= 0.0 {
            continue;
        }
        let (lat_m, h_m, t_m) =
            ((a.latitude_deg + b.latitude_deg) / 2.0, (a.altitude_m + b.altitude_m) / 2.0, (ta + tb) / 2.0);
        let dlon = earth::lon_difference_deg(b.longitude_deg, a.longitude_deg);
        let lon_m = a.longitude_deg + dlon / 2.0;
        let lat_r = lat_m.to_radians();
        let lat = earth::Latitude::new(lat_r);
        // The model's position rates inverted (docs/MODEL.md eqs 26–27): R_N and R_M at the height.
        let east = dlon.to_radians() * lat_r.cos() * (earth::normal_radius_at(&lat) + h_m);
        let north = (b.latitude_deg - a.latitude_deg).to_radians() * (earth::meridian_radius_at(&lat) + h_m);
        let (_, fc) = setup.environment.air_and_wind(t_m, lat_r, lon_m.to_radians(), h_m);
        let k = ((h_m.max(0.0) / band_m) as usize).min(nbands - 1);
        per[k].push((east / dt - fc.east_m_s, north / dt - fc.north_m_s, t_m, dt));
    }
    let prior_var = WIND_PRIOR_SD_M_S.powi(2);
    let mut bands = Vec::new();
    let mut corr = Vec::new();
    for (k, obs) in per.iter().enumerate() {
        let n = obs.len();
        let mut band = WindBand {
            bottom_m: k as f64 * band_m,
            top_m: (k + 1) as f64 * band_m,
            windows: n,
            observed: n >= MIN_WIND_WINDOWS,
            east_m_s: 0.0,
            north_m_s: 0.0,
            east_sd_m_s: WIND_PRIOR_SD_M_S,
            north_sd_m_s: WIND_PRIOR_SD_M_S,
            observed_t_s: None,
            from_band_m: None,
        };
        if band.observed {
            let wsum: f64 = obs.iter().map(|o| o.3).sum();
            let t_obs = obs.iter().map(|o| o.2 * o.3).sum::<f64>() / wsum;
            let fit = |c: fn(&(f64, f64, f64, f64)) -> f64| {
                let m = obs.iter().map(|o| c(o) * o.3).sum::<f64>() / wsum;
                let r: Vec<f64> = obs.iter().map(|o| c(o) - m).collect();
                let s2 = r.iter().map(|x| x * x).sum::<f64>() / (n - 1) as f64;
                let rho = lag1(&r);
                // The variance of the mean, inflated for correlated windows, with a floor of the GPS
                // noise over a window (≈ 10 m / 60 s).
                let var_mean =
                    (s2 * (1.0 + rho) / (1.0 - rho) / n as f64).max((10.0 / WIND_WINDOW_S).powi(2) / n as f64);
                let post_var = 1.0 / (1.0 / var_mean + 1.0 / prior_var);
                (post_var * m / var_mean, post_var.sqrt())
            };
            let (e, es) = fit(|o| o.0);
            let (nn, ns) = fit(|o| o.1);
            band = WindBand {
                east_m_s: e,
                north_m_s: nn,
                east_sd_m_s: es,
                north_sd_m_s: ns,
                observed_t_s: Some(t_obs),
                ..band
            };
            corr.push(Some((e, nn, t_obs)));
        } else {
            corr.push(None);
        }
        bands.push(band);
    }
    // A band not observed takes the nearest observed band's correction, shrunk toward the forecast
    // with the vertical distance (forecast wind errors are vertically correlated over a few km).
    let observed: Vec<usize> = bands.iter().enumerate().filter(|(_, b)| b.observed).map(|(k, _)| k).collect();
    for k in 0..bands.len() {
        if bands[k].observed {
            continue;
        }
        if let Some(&j) = observed.iter().min_by_key(|&&j| j.abs_diff(k)) {
            let f = (-(j.abs_diff(k) as f64) * band_m / WIND_VERTICAL_SCALE_M).exp();
            let src = bands[j].clone();
            let sd = |s: f64| (f * f * s * s + (1.0 - f * f) * prior_var).sqrt();
            bands[k].east_m_s = f * src.east_m_s;
            bands[k].north_m_s = f * src.north_m_s;
            bands[k].east_sd_m_s = sd(src.east_sd_m_s);
            bands[k].north_sd_m_s = sd(src.north_sd_m_s);
            bands[k].observed_t_s = src.observed_t_s;
            bands[k].from_band_m = Some(src.bottom_m);
            corr[k] = Some((bands[k].east_m_s, bands[k].north_m_s, src.observed_t_s.unwrap_or(last_t_s)));
        }
    }
    // Above the highest band: the top band's correction holds (the flight may climb above the
    // telemetry so far).
    (bands, WindCorrection { band_m, bands: corr, memory_s: WIND_MEMORY_S, background: Vec::new() })
}

/// The simulated altitudes at the fit's points for whitened parameters `x`.
fn altitudes(
    base: &FlightSetup,
    p: &Priors,
    strategy: &Strategy,
    obs: &[(f64, f64)],
    x: &[f64],
) -> Result<(Vec<f64>, Flight, Controller), ZpbError> {
    let setup = setup_for(base, p, x);
    let opts = SimOptions::default().sample_interval_s(FIT_SAMPLE_S);
    let (f, c) = simulate_until(&setup, strategy, &opts, setup.time_limit_s)?;
    Ok((obs.iter().map(|(t, _)| altitude_at(&f, *t)).collect(), f, c))
}

fn rms(a: &[f64], b: &[(f64, f64)]) -> f64 {
    (a.iter().zip(b).map(|(x, (_, y))| (x - y).powi(2)).sum::<f64>() / a.len().max(1) as f64).sqrt()
}

/// Fits the model to `telemetry` and predicts the rest of the flight.
pub fn track(
    scenario: &Scenario,
    strategy: &Strategy,
    telemetry: &Telemetry,
    options: &TrackOptions,
) -> Result<Tracked, ZpbError> {
    if let Some(m) = &options.mission {
        check_mission_for(m, scenario)?;
    }
    let mut warnings = telemetry.warnings();
    let launch = scenario.launch_time();
    let limit = scenario.time_limit_s();
    let all: Vec<(f64, TelemetryPoint)> =
        telemetry.points().iter().map(|p| (p.time.unix_seconds() - launch.unix_seconds(), *p)).collect();
    let observed: Vec<(f64, TelemetryPoint)> = all.iter().filter(|(t, _)| *t > 0.0 && *t <= limit).copied().collect();
    let outside = all.len() - observed.len();
    if outside > 0 {
        warnings.push(Warning::new(
            WarningCode::TelemetryOutsideFlight,
            format!(
                "{outside} telemetry points lie before the launch ({}) or after the time limit ({limit:.0} s): not used",
                launch.format(0)
            ),
        ));
    }
    if observed.len() < 2 {
        return Err(ZpbError::Fit {
            what: format!("telemetry `{}`", telemetry.name()),
            reason: "fewer than two points lie between the scenario's launch and its time limit (is `launch.time` the flight's?)",
        });
    }
    let (last_t, last) = *observed.last().expect("two points at least");
    let d = &options.priors;
    let priors = Priors {
        helium_sd_kg: d.helium_mass_sd_kg,
        drag_sd: d.drag_scale_sd,
        absorptivity_sd: d.solar_absorptivity_sd,
    };

    // Winds first: the horizontal motion does not depend on the vertical parameters.
    let (wind_bands, correction) = fit_winds(&scenario.setup, &observed, d.wind_band_m, last_t);
    let mut base = scenario.setup.clone();
    base.environment.wind_correction = Some(Arc::new(correction.clone()));
    let mut fit_base = base.clone();
    fit_base.time_limit_s = last_t;

    // The vertical fit.
    let obs: Vec<(f64, f64)> = thinned(&observed, FIT_SPACING_S).iter().map(|(t, p)| (*t, p.altitude_m)).collect();
    let evaluations = Mutex::new(0usize);
    let (prior_alt, _, _) = altitudes(&fit_base, &priors, strategy, &obs, &[0.0; N_PARAMS])?;
    let altitude_rms_prior_m = rms(&prior_alt, &obs);
    // One least-squares fit of the parameters marked `free` (the others held at their priors, x = 0),
    // from `x_start`, in up to two passes (the second with the residual scale of the first).
    let fit = |free: [bool; N_PARAMS], x_start: Vec<f64>, mut sd_alt: f64| -> Result<VerticalFit, ZpbError> {
        let dims: Vec<usize> = (0..N_PARAMS).filter(|&j| free[j]).collect();
        let full = |z: &[f64]| {
            let mut x = [0.0; N_PARAMS];
            for (k, &j) in dims.iter().enumerate() {
                x[j] = z[k];
            }
            x
        };
        let mut z_best: Vec<f64> = dims.iter().map(|&j| x_start[j]).collect();
        let mut out = VerticalFit { x: full(&z_best), sd_alt, rho: 0.0, jac: DMatrix::zeros(obs.len(), N_PARAMS) };
        for pass in 0..2 {
            if !dims.is_empty() {
                let best = Mutex::new((f64::INFINITY, z_best.clone()));
                let cost = |z: &[f64]| -> Result<f64, ZpbError> {
                    let x = full(z);
                    let (h, _, _) = altitudes(&fit_base, &priors, strategy, &obs, &x)?;
                    *evaluations.lock().unwrap_or_else(|e| e.into_inner()) += 1;
                    let c = h.iter().zip(&obs).map(|(a, (_, b))| ((a - b) / sd_alt).powi(2)).sum::<f64>()
                        + x.iter().map(|v| v * v).sum::<f64>();
                    let mut b = best.lock().unwrap_or_else(|e| e.into_inner());
                    if c < b.0 {
                        *b = (c, z.to_vec());
                    }
                    Ok(c)
                };
                let mut simplex = vec![z_best.clone()];
                for k in 0..dims.len() {
                    let mut v = z_best.clone();
                    v[k] += if pass == 0 { 1.0 } else { 0.3 };
                    simplex.push(v);
                }
                crate::planner::nelder_mead::minimise(&cost, simplex, FIT_MAX_ITERS, FIT_SD_TOLERANCE, "track fit")?;
                z_best = best.into_inner().unwrap_or_else(|e| e.into_inner()).1;
            }
            let x = full(&z_best);
            // Residuals and Jacobian (of the free parameters; a held one's column stays 0) at the optimum.
            let (h, _, _) = altitudes(&fit_base, &priors, strategy, &obs, &x)?;
            let r: Vec<f64> = h.iter().zip(&obs).map(|(a, (_, b))| a - b).collect();
            let dof = (obs.len() as f64 - dims.len() as f64).max(1.0);
            let residual_sd = (r.iter().map(|v| v * v).sum::<f64>() / dof).sqrt();
            let mut jac = DMatrix::<f64>::zeros(obs.len(), N_PARAMS);
            for &j in &dims {
                let (mut xp, mut xm) = (x, x);
                xp[j] += JACOBIAN_STEP;
                xm[j] -= JACOBIAN_STEP;
                let (hp, _, _) = altitudes(&fit_base, &priors, strategy, &obs, &xp)?;
                let (hm, _, _) = altitudes(&fit_base, &priors, strategy, &obs, &xm)?;
                for i in 0..obs.len() {
                    jac[(i, j)] = (hp[i] - hm[i]) / (2.0 * JACOBIAN_STEP);
                }
            }
            *evaluations.lock().unwrap_or_else(|e| e.into_inner()) += 1 + 2 * dims.len();
            let new_sd = residual_sd.max(1.0);
            let settled = pass == 0 && (new_sd / sd_alt - 1.0).abs() < 0.5;
            sd_alt = new_sd;
            out = VerticalFit { x, sd_alt, rho: lag1(&r), jac };
            if settled {
                break;
            }
        }
        Ok(out)
    };
    // The posterior covariance in units of the prior's σ: (JᵀJ/σ² + I)⁻¹, σ² the residual variance
    // inflated for the residuals' lag-1 autocorrelation. A held parameter's Jacobian column is 0, so
    // its row is the prior's.
    let covariance = |f: &VerticalFit| {
        let noise_var = f.sd_alt.powi(2) * (1.0 + f.rho) / (1.0 - f.rho);
        let jtj = f.jac.transpose() * &f.jac;
        let info = Matrix3::from_fn(|i, j| jtj[(i, j)] / noise_var + if i == j { 1.0 } else { 0.0 });
        info.try_inverse().unwrap_or_else(Matrix3::identity)
    };
    let sds = [priors.helium_sd_kg, priors.drag_sd * scenario.setup.scales.drag, priors.absorptivity_sd];
    let all_free = fit([true; N_PARAMS], vec![0.0; N_PARAMS], ALTITUDE_SD_START_M)?;
    let ratios: [f64; N_PARAMS] = {
        let c = covariance(&all_free);
        std::array::from_fn(|j| c[(j, j)].max(0.0).sqrt())
    };
    let identified: [bool; N_PARAMS] = std::array::from_fn(|j| ratios[j] < IDENTIFIED_RATIO && sds[j] > 0.0);
    // A parameter the data do not identify is held at its prior, and the others are fitted again
    // with it held: the values reported and flown are then the optimum of the model that is flown
    // (keeping the first fit's values of the others would carry the held one's fitted value into
    // them: on the real BEXUS 32 trace that left the fitted altitude worse than the unfitted one).
    let vertical = if identified.iter().all(|&i| i) {
        all_free
    } else {
        let start: Vec<f64> = (0..N_PARAMS).map(|j| if identified[j] { all_free.x[j] } else { 0.0 }).collect();
        fit(identified, start, all_free.sd_alt)?
    };
    let rho = vertical.rho;
    let mut cov = covariance(&vertical);
    let names = [("helium_mass_kg", "kg"), ("drag_scale", "1"), ("solar_absorptivity", "1")];
    let optics = &scenario.setup.system.optics;
    let prior_values = [scenario.setup.initial.helium_mass_kg, scenario.setup.scales.drag, optics.solar_absorptivity];
    let x_used = vertical.x.to_vec();
    let mut parameters = Vec::new();
    for j in 0..N_PARAMS {
        let (ratio, identified) = (ratios[j], identified[j]);
        if !identified {
            for k in 0..N_PARAMS {
                cov[(j, k)] = if j == k { 1.0 } else { 0.0 };
                cov[(k, j)] = cov[(j, k)];
            }
            if sds[j] > 0.0 {
                warnings.push(Warning::new(
                    WarningCode::ParameterAtPrior,
                    format!(
                        "the telemetry so far does not identify `{}` (its σ would be {:.0} % of the prior's): it stays at its prior {} ± {}, and the others are fitted with it there",
                        names[j].0,
                        100.0 * ratio,
                        prior_values[j],
                        sds[j]
                    ),
                ));
            }
        }
        let fitted = setup_for(&scenario.setup, &priors, &x_used);
        let value = [fitted.initial.helium_mass_kg, fitted.scales.drag, fitted.system.optics.solar_absorptivity][j];
        parameters.push(FittedParameter {
            name: names[j].0,
            unit: names[j].1,
            prior: prior_values[j],
            prior_sd: sds[j],
            value,
            sd: sds[j] * cov[(j, j)].max(0.0).sqrt(),
            identified,
            sd_ratio: ratio,
        });
    }
    let correlation = (0..N_PARAMS)
        .map(|i| {
            (0..N_PARAMS).map(|j| cov[(i, j)] / (cov[(i, i)] * cov[(j, j)]).max(1e-300).sqrt()).collect::<Vec<f64>>()
        })
        .collect();

    // The fitted flight to the last point, and the start of the prediction.
    let (fitted_alt, fitted_flight, controller) = altitudes(&fit_base, &priors, strategy, &obs, &x_used)?;
    let altitude_rms_m = rms(&fitted_alt, &obs);
    let vz_obs = last.vertical_speed_m_s.unwrap_or_else(|| {
        let back = observed.iter().rev().find(|(t, _)| last_t - t >= WIND_WINDOW_S).unwrap_or(&observed[0]);
        (last.altitude_m - back.1.altitude_m) / (last_t - back.0).max(1.0)
    });
    let mut state = fitted_flight.final_state;
    state.altitude_m = last.altitude_m;
    state.latitude_rad = last.latitude_deg.to_radians();
    state.longitude_rad = last.longitude_deg.to_radians();
    state.vertical_speed_m_s = vz_obs;
    let float_reached_s = fitted_flight.float_reached_s.filter(|t| *t <= last_t);
    let start = Start { t_s: last_t, state, float_reached_s };
    let fitted_setup = setup_for(&base, &priors, &x_used);
    let opts = SimOptions::default();
    let predicted_flight = continue_from(&fitted_setup, &start, strategy, controller.clone(), &opts, limit)?;
    let summary = Summary::new(&fitted_setup, &predicted_flight)?;
    warnings.extend(summary.warnings.iter().cloned());
    let preflight = simulate(&scenario.setup, strategy, &opts)?;
    let pre_landed = preflight.outcome == FlightOutcome::Landed;
    let landed = predicted_flight.outcome == FlightOutcome::Landed;
    let utc = |t_s: f64| launch.plus_seconds(t_s).format(0);
    let prediction = TrackPrediction {
        from_utc: last.time.format(0),
        from_t_s: last_t,
        from_altitude_m: last.altitude_m,
        from_vertical_speed_m_s: vz_obs,
        outcome: predicted_flight.outcome,
        landing_utc: summary.landing_utc.clone(),
        landing_lat_deg: summary.landing_lat_deg,
        landing_lon_deg: summary.landing_lon_deg,
        landing_speed_m_s: summary.landing_speed_m_s,
        preflight_landing_lat_deg: pre_landed.then(|| preflight.final_state.latitude_deg()),
        preflight_landing_lon_deg: pre_landed.then(|| preflight.final_state.longitude_deg()),
        preflight_landing_utc: pre_landed.then(|| utc(preflight.final_time_s)),
        summary,
    };
    let _ = landed;

    // The footprint: each run draws the vertical parameters from the posterior and every band's
    // wind correction from its own (or the prior's) σ.
    let chol = cov.cholesky().map(|c| c.l()).unwrap_or_else(Matrix3::identity);
    let runs: Vec<Option<(f64, f64, f64)>> = (0..options.runs as u64)
        .into_par_iter()
        .map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
            rng.set_stream(k);
            let mut normal = || standard_normal(&mut rng);
            let z = nalgebra::Vector3::new(normal(), normal(), normal());
            let dz = chol * z;
            let x: Vec<f64> = (0..N_PARAMS).map(|j| x_used[j] + dz[j]).collect();
            let mut s = setup_for(&scenario.setup, &priors, &x);
            // Each band: the observed correction drawn from its σ, and the forecast's own error
            // drawn from the prior, which takes over as the observation ages.
            let bands = wind_bands
                .iter()
                .map(|b| {
                    let t = b.observed_t_s.unwrap_or(last_t);
                    Some((b.east_m_s + b.east_sd_m_s * normal(), b.north_m_s + b.north_sd_m_s * normal(), t))
                })
                .collect();
            let background =
                wind_bands.iter().map(|_| (WIND_PRIOR_SD_M_S * normal(), WIND_PRIOR_SD_M_S * normal())).collect();
            s.environment.wind_correction = Some(Arc::new(WindCorrection { bands, background, ..correction.clone() }));
            let mut st = start;
            st.state.helium_mass_kg = (start.state.helium_mass_kg + priors.helium_sd_kg * dz[0]).max(0.0);
            let f = continue_from(&s, &st, strategy, controller.clone(), &opts, limit).ok()?;
            (f.outcome == FlightOutcome::Landed)
                .then(|| (f.final_state.latitude_deg(), f.final_state.longitude_deg(), f.final_time_s))
        })
        .collect();
    let landings: Vec<(f64, f64)> = runs.iter().flatten().map(|r| (r.0, r.1)).collect();
    let times = crate::analysis::montecarlo::stats::percentiles(runs.iter().flatten().map(|r| r.2));
    let footprint = TrackFootprint {
        runs: options.runs,
        seed: options.seed,
        landed: landings.len(),
        footprint: footprint(&landings),
        landing_utc_p5: times.map(|p| utc(p.p5)),
        landing_utc_p50: times.map(|p| utc(p.p50)),
        landing_utc_p95: times.map(|p| utc(p.p95)),
    };
    let first = observed[0].1;
    let fit = Fit {
        telemetry: TelemetryUse {
            name: telemetry.name().to_string(),
            format: telemetry.format(),
            points: telemetry.points().len(),
            used: observed.len(),
            first_utc: first.time.format(0),
            last_utc: last.time.format(0),
            last_t_s: last_t,
            rejected: telemetry.rejected().to_vec(),
        },
        parameters,
        correlation,
        wind_bands,
        altitude_points: obs.len(),
        altitude_rms_prior_m,
        altitude_rms_m,
        residual_autocorrelation: rho,
        evaluations: evaluations.into_inner().unwrap_or_else(|e| e.into_inner()),
    };
    let plan = match &options.mission {
        None => TrackPlan::not_requested(),
        Some(m) => replan(
            m,
            strategy,
            &FlightSoFar { fitted: &fitted_setup, flight: &fitted_flight, start, altitude_m: last.altitude_m },
        )?,
    };
    Ok(Tracked {
        report: TrackReport { fit, prediction, footprint, plan, warnings },
        fitted_scenario: {
            let mut sc = scenario.clone();
            sc.setup = fitted_setup;
            sc
        },
        fitted_flight,
        predicted_flight,
        observed,
    })
}

impl Tracked {
    /// The telemetry as a flight to draw beside the prediction: one sample per `FIT_SPACING_S`, at
    /// the observed altitude and position (the other components are the fitted flight's there).
    pub fn telemetry_flight(&self) -> Flight {
        let mut f = self.fitted_flight.clone();
        let pts = thinned(&self.observed, FIT_SPACING_S);
        let state_at = |t: f64| {
            let s = &self.fitted_flight.samples;
            let k = s.partition_point(|x| x.t_s <= t).saturating_sub(1);
            s.get(k).map_or(self.fitted_flight.final_state, |x| x.state)
        };
        let Some(modes) = f.samples.first().map(|s| s.modes) else { return f };
        f.samples = pts
            .iter()
            .map(|(t, p)| {
                let mut state = state_at(*t);
                state.altitude_m = p.altitude_m;
                state.latitude_rad = p.latitude_deg.to_radians();
                state.longitude_rad = p.longitude_deg.to_radians();
                crate::sim::flight::Sample { t_s: *t, state, modes }
            })
            .collect();
        if let Some(last) = f.samples.pop() {
            f.final_time_s = last.t_s;
            f.final_state = last.state;
        }
        f.events.clear();
        f
    }
}

/// Synthetic truths for the validation of the fit (the tests and results/validation/track): a truth
/// flight with hidden parameters and a wind error, sampled as noisy telemetry.
#[cfg(any(test, feature = "reproduce"))]
pub(crate) mod synthetic {
    use crate::config::scenario::Scenario;
    use crate::config::telemetry::{Telemetry, TelemetryPoint};
    use crate::control::strategy::Strategy;
    use crate::environment::WindCorrection;
    use crate::error::ZpbError;
    use crate::numerics::standard_normal;
    use crate::sim::flight::{simulate, Flight, SimOptions};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;

    /// The hidden truth: −4 kg of helium (prior σ 3 kg), drag × 1.06 (prior σ 0.05), and a forecast
    /// whose wind is wrong by (east −3, north +2) m/s at every height, constant in time.
    pub const HELIUM_OFFSET_KG: f64 = -4.0;
    pub const DRAG_SCALE: f64 = 1.06;
    pub const WIND_ERROR_M_S: (f64, f64) = (-3.0, 2.0);

    /// GPS-like noise of the telemetry: 5 m in altitude, 3 m horizontally (one σ).
    pub const ALT_NOISE_M: f64 = 5.0;
    pub const POS_NOISE_M: f64 = 3.0;

    pub struct Truth {
        /// The nominal scenario (what the tracker is given).
        pub scenario: Scenario,
        pub strategy: Strategy,
        /// The truth's flight, sampled every second.
        pub flight: Flight,
        /// The truth's model (the hidden parameters and winds), to fly other strategies on (the
        /// re-planning tests; results/validation/track does not).
        #[cfg_attr(not(test), allow(dead_code))]
        pub setup: crate::sim::setup::FlightSetup,
    }

    /// The paper's Table 1 balloon under Mission A's strategy (Tang et al. 2022, Table 2: 30 min
    /// float, vent to 10 km, ballast 1.023 kg/s), flown with the hidden parameters.
    pub fn truth() -> Result<Truth, ZpbError> {
        let scenario = Scenario::embedded_default();
        let strategy = Strategy::paper(1800.0, 10_000.0, 1.023)?;
        let mut s = scenario.setup.clone();
        s.initial.helium_mass_kg += HELIUM_OFFSET_KG;
        s.scales.drag *= DRAG_SCALE;
        s.environment.wind_correction = Some(Arc::new(WindCorrection {
            band_m: 1000.0,
            bands: vec![Some((WIND_ERROR_M_S.0, WIND_ERROR_M_S.1, 0.0)); 60],
            memory_s: f64::INFINITY,
            background: Vec::new(),
        }));
        let flight = simulate(&s, &strategy, &SimOptions::default().sample_interval_s(1.0))?;
        Ok(Truth { scenario, strategy, flight, setup: s })
    }

    /// The truth's samples up to `until_s` as 1 Hz telemetry with noise (seeded).
    pub fn telemetry(t: &Truth, until_s: f64) -> Telemetry {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let mut normal = || standard_normal(&mut rng);
        let launch = t.scenario.launch_time();
        let points = t
            .flight
            .samples
            .iter()
            .filter(|s| s.t_s > 0.0 && s.t_s <= until_s)
            .enumerate()
            .map(|(i, s)| {
                let lat = s.state.latitude_deg();
                let dn = POS_NOISE_M * normal() / 111_000.0;
                let de = POS_NOISE_M * normal() / (111_000.0 * lat.to_radians().cos());
                TelemetryPoint {
                    line: i + 2,
                    time: launch.plus_seconds(s.t_s),
                    latitude_deg: lat + dn,
                    longitude_deg: s.state.longitude_deg() + de,
                    altitude_m: s.state.altitude_m + ALT_NOISE_M * normal(),
                    pressure_pa: None,
                    air_temperature_k: None,
                    gas_temperature_k: None,
                    vertical_speed_m_s: None,
                }
            })
            .collect();
        Telemetry::from_points("truth", points)
    }

    /// Distance of a predicted landing from the truth's, km.
    pub fn miss_km(lat: Option<f64>, lon: Option<f64>, truth: &Flight) -> Option<f64> {
        let (lat, lon) = (lat?, lon?);
        let (d, _) = crate::environment::earth::geodesic_inverse(
            lat,
            lon,
            truth.final_state.latitude_deg(),
            truth.final_state.longitude_deg(),
        );
        Some(d / 1000.0)
    }
}
