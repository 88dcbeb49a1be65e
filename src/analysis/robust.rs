//! The robust planner: Nelder–Mead over the closed-loop controller's free parameters, each candidate
//! flown over the same N dispersed samples (common random numbers), then scenario-approach convex
//! steps (`planner::scenario_step`, Clarabel) over the same samples, then validated out of sample by a
//! fresh Monte Carlo on another seed. `feasible` comes from the validation, never from the samples
//! the plan was tuned on.
//!
//! The in-sample cost of a candidate is the mean over the samples of
//! `1[run fails] + 0.3 max(0, v_touchdown/v_limit − 0.8) + 0.3 min(max(0, 0.5 − v_min)/0.5, 1) +
//! 0.01 ballast_used/ballast_carried`, with v_min the slowest descent speed after the drop began:
//! the failure fraction, plus graded terms that give Nelder–Mead a slope where the fraction is flat
//! (touchdown within 80 % of the limit; a descent that never slows below 0.5 m/s, the margin from
//! climbing back; ballast spent). The weights keep the graded terms at the size of a failed sample
//! or less; they were set once, not tuned to a result.
//!
//! A pass/fail count on N samples cannot see a tail of 1 %: a plan that passes all 32 samples can
//! still climb back in 1.1 % of the validation's runs (Mission C, kp 0.81, before this term). So the
//! cost also asks each chance requirement's margin (the slowest descent after the drop for
//! re-ascent, the touchdown speed, the airspace clearance, the ballast reserve and the flight-time
//! margin, each positive when met) to hold with its probability in the population, not just on the
//! samples: the samples' mean must lie at least k sample standard deviations above the failure line,
//! k the one-sided normal tolerance factor for N samples, coverage 1 − ε (ε the share of runs the
//! requirement may miss) and confidence 95 % (`planner::chance::tolerance_factor`). Each margin that
//! falls short adds `(k − mean/sd)/k` (at most 1: the size of every sample failing). The margins
//! and their bounds are reported with the plan (`in_sample_margins`).

use crate::analysis::montecarlo::{self, dispersed_run, Percentiles, Report};
use crate::config::mission::{Decision, Mission, Robust};
use crate::config::planner_settings::{Limit, PlannerSettings};
use crate::control::strategy::{ClosedLoop, Strategy, Trigger};
use crate::error::{PlanError, ZpbError};
use crate::planner::assess::assess;
use crate::planner::budget::{limit_of, with_settings, Budget};
use crate::planner::chance::{judge, tolerance_factor, zero_failure_samples, ChanceReport};
use crate::planner::nelder_mead;
use crate::planner::optimize::{PlanResult, Termination};
use crate::planner::scenario_step::{self, LinearSample, ScenarioStep};
use crate::progress::{Counter, Observer};
use crate::sim::flight::{simulate, SimOptions};
use crate::sim::summary::{Summary, FLOAT_BAND_M};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;

/// Weights of the in-sample score's graded terms (see the module comment): per unit of touchdown
/// speed over its limit above 80 % of it, and per unit of ballast fraction used.
const TOUCHDOWN_WEIGHT: f64 = 0.3;
/// The touchdown term counts above this fraction of the limit.
const TOUCHDOWN_KNEE: f64 = 0.8;
const BALLAST_WEIGHT: f64 = 0.01;
/// A descent that slows below this after the drop began is drifting towards re-ascent, m/s.
const MIN_SLOWEST_DESCENT_M_S: f64 = 0.5;
/// Confidence of the tolerance bounds on the samples' margins (see the module comment).
const TOLERANCE_CONFIDENCE: f64 = 0.95;
// The Nelder–Mead iterations and the scenario-approach convex steps after it (how many, their first
// trust radius and their finite-difference step, in scaled units: fractions of each parameter's
// range) are the planner's settings (`config::planner_settings`).

/// The out-of-sample check of a robust plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Validation {
    pub runs: usize,
    pub seed: u64,
    pub success_probability: f64,
    /// Wilson 95 % interval of the success probability.
    pub ci95: [f64; 2],
    pub p_reascent: f64,
    pub p_inside_airspace: f64,
    pub landing_speed_m_s: Option<Percentiles>,
    /// Every chance requirement against its probability.
    pub chance: ChanceReport,
}

/// A robust plan: the planner's answer (its `feasible` is the validation's) and the validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct RobustPlan {
    #[serde(flatten)]
    pub plan: PlanResult,
    /// The in-sample success fraction of the chosen controller on the planner's N samples.
    pub in_sample_success_probability: f64,
    /// Each chance requirement's margin over the planner's samples with its tolerance bound.
    pub in_sample_margins: Vec<SampleMargin>,
    /// The scenario-approach convex steps after Nelder–Mead.
    pub convex_steps: ConvexSteps,
    pub validation: Validation,
}

/// One chance requirement's margin over the planner's N samples (positive: met): its mean and
/// standard deviation, the share ε of runs allowed to miss it, the tolerance factor k for N samples
/// (coverage 1 − ε, confidence 95 %) and the bound mean − k·sd, which must be ≥ 0 for the
/// requirement to be trusted beyond the samples (on a normal margin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SampleMargin {
    /// `slowest_descent_m_s` (re-ascent), `touchdown_margin_m_s`, `airspace_margin_km`,
    /// `ballast_reserve_kg`, `flight_time_margin_s`.
    pub name: String,
    pub mean: f64,
    pub sd: f64,
    /// The smallest margin seen on the samples.
    pub min: f64,
    pub allowed_below: f64,
    pub tolerance_factor: f64,
    pub lower_bound: f64,
}

impl SampleMargin {
    fn new(name: &str, values: &[f64], allowed_below: f64) -> Self {
        let n = values.len().max(1) as f64;
        let mean = values.iter().sum::<f64>() / n;
        let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let eps = allowed_below.clamp(1e-6, 0.5);
        let k = tolerance_factor(values.len(), 1.0 - eps, TOLERANCE_CONFIDENCE);
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        Self { name: name.into(), mean, sd, min, allowed_below, tolerance_factor: k, lower_bound: mean - k * sd }
    }

    /// The cost of a bound below 0: (k − mean/sd)/k in [0, 1].
    fn shortfall(&self) -> f64 {
        if self.sd <= 0.0 {
            return if self.mean > 0.0 { 0.0 } else { 1.0 };
        }
        ((self.tolerance_factor - self.mean / self.sd) / self.tolerance_factor).clamp(0.0, 1.0)
    }
}

/// The scenario-approach steps (Clarabel) after Nelder–Mead: how many were flown and how many
/// lowered the in-sample cost and were kept.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ConvexSteps {
    pub tried: usize,
    pub kept: usize,
}

/// Number of parameters the robust planner can choose.
const N_PARAMS: usize = 7;

/// Index of the law start's altitude in the parameters.
const LAW_START: usize = 6;

/// The parameters in a fixed order: kp, ki, dead band, touchdown speed, reference scale, valve
/// opening after float, law start altitude (the last two fixed at the template's when the mission
/// leaves them out).
fn decisions(rb: &Robust) -> [Decision; N_PARAMS] {
    let f = &rb.free;
    let t = template_values(&rb.controller);
    [
        f.kp_kg_s_per_m_s,
        f.ki_kg_s_per_m,
        f.dead_band_m_s,
        f.touchdown_speed_m_s,
        f.reference_scale,
        f.valve_open_after_float_s.unwrap_or(Decision::Fixed(t[5])),
        f.law_start_altitude_m.unwrap_or(Decision::Fixed(t[LAW_START])),
    ]
}

/// The template's own values of the parameters.
fn template_values(c: &ClosedLoop) -> [f64; N_PARAMS] {
    let open = match c.valve.first().map(|a| a.open) {
        Some(Trigger::AfterFloat(s)) => s,
        _ => 0.0,
    };
    let law_start = c.ballast_start.altitude().map_or(0.0, |a| a.z_m);
    [c.law.kp_kg_s_per_m_s, c.law.ki_kg_s_per_m, c.law.dead_band_m_s, c.reference[0][1], 1.0, open, law_start]
}

/// The controller with parameters `p`: the law's gains and dead band, the reference
/// v(z) = touchdown + scale · (v_template(z) − v_template(lowest row)), the first valve opening
/// (when it opens after float) and the altitude where the law starts (when it starts on one,
/// above sea level or above the ground as the template's trigger is).
pub fn controller_with(template: &ClosedLoop, p: [f64; N_PARAMS]) -> ClosedLoop {
    let mut c = template.clone();
    if let Some(a) = c.valve.first_mut() {
        if matches!(a.open, Trigger::AfterFloat(_)) {
            a.open = Trigger::AfterFloat(p[5]);
        }
    }
    c.ballast_start = match template.ballast_start {
        Trigger::DescendingThrough(_) => Trigger::DescendingThrough(p[LAW_START]),
        Trigger::DescendingThroughAboveGround(_) => Trigger::DescendingThroughAboveGround(p[LAW_START]),
        other => other,
    };
    c.law.kp_kg_s_per_m_s = p[0];
    c.law.ki_kg_s_per_m = p[1];
    c.law.dead_band_m_s = p[2];
    let v0 = template.reference[0][1];
    c.reference = template.reference.iter().map(|r| [r[0], (p[3] + p[4] * (r[1] - v0)).max(0.0)]).collect();
    c
}

/// The slowest descent speed (positive down) on the recorded samples after the ballast drop began,
/// m/s (negative: it climbed); 0 without a drop.
fn slowest_descent_after_drop_m_s(flight: &crate::sim::flight::Flight) -> f64 {
    flight.ballast_start_s().map_or(0.0, |t0| {
        flight
            .samples
            .iter()
            .filter(|s| s.t_s > t0)
            .map(|s| -s.state.vertical_speed_m_s)
            .fold(f64::INFINITY, f64::min)
            .min(-flight.final_state.vertical_speed_m_s)
    })
}

/// The best candidate so far: cost, parameters, in-sample success, margins.
type Best = (f64, [f64; N_PARAMS], f64, Vec<SampleMargin>);

struct Problem<'a> {
    mission: &'a Mission,
    rb: &'a Robust,
    settings: PlannerSettings,
    budget: Budget,
    free: Vec<usize>,
    flights: Counter<'a>,
    best: Mutex<Option<Best>>,
}

impl Problem<'_> {
    /// The free parameters of `p` scaled into [0, 1] between their bounds: the inverse of
    /// [`Self::params`].
    fn scaled(&self, p: [f64; N_PARAMS]) -> Vec<f64> {
        let dec = decisions(self.rb);
        self.free
            .iter()
            .map(|&i| {
                let [a, b] = dec[i].bounds();
                ((p[i] - a) / (b - a)).clamp(0.0, 1.0)
            })
            .collect()
    }

    fn params(&self, x: &[f64]) -> [f64; N_PARAMS] {
        let dec = decisions(self.rb);
        let t = template_values(&self.rb.controller);
        let mut p = [0.0; N_PARAMS];
        for i in 0..N_PARAMS {
            let [a, b] = dec[i].bounds();
            p[i] = t[i].clamp(a, b);
        }
        for (&i, &xi) in self.free.iter().zip(x) {
            let [a, b] = dec[i].bounds();
            p[i] = a + xi.clamp(0.0, 1.0) * (b - a);
        }
        p
    }

    /// Every planner sample (the same samples for every candidate) flown with parameters `p`.
    fn samples(&self, p: [f64; N_PARAMS]) -> Result<Vec<SampleOutcome>, ZpbError> {
        let strategy = Strategy::ClosedLoop(controller_with(&self.rb.controller, p));
        let d = self.mission.dispersions();
        let r = &self.mission.requirements;
        let v_limit = self.rb.chance.touchdown_speed_m_s.value;
        (0..self.rb.samples as u64)
            .into_par_iter()
            .map(|k| {
                let run = dispersed_run(&self.mission.scenario, &strategy, d, self.rb.sample_seed, k);
                let (sc, st) = (run.scenario, run.strategy);
                let flight = simulate(&sc.setup, &st, &SimOptions::default())?;
                let summary = Summary::new(&sc.setup, &flight)?;
                let a = assess(self.mission, &flight, summary);
                let j = judge(self.mission, &flight, &a);
                self.flights.tick(String::new);
                let v = if a.requirement(crate::planner::assess::RequirementKind::Landed).satisfied {
                    a.landing_speed_m_s
                } else {
                    v_limit
                };
                let v_min = slowest_descent_after_drop_m_s(&flight);
                let ballast_fraction = a.ballast_used_kg / r.ballast_kg.max(1.0);
                let c = &self.rb.chance;
                let margins = [
                    v_min,
                    v_limit - v,
                    a.requirement(crate::planner::assess::RequirementKind::AirspaceClearanceKm).value
                        - c.airspace_margin_km.value,
                    r.ballast_kg - a.ballast_used_kg - c.ballast_reserve_kg.value,
                    r.max_flight_time_s - c.flight_time_margin_s.value - flight.final_time_s,
                ];
                let score = f64::from(u8::from(!j.success))
                    + TOUCHDOWN_WEIGHT * (v / v_limit - TOUCHDOWN_KNEE).max(0.0)
                    + 0.3 * ((MIN_SLOWEST_DESCENT_M_S - v_min).max(0.0) / MIN_SLOWEST_DESCENT_M_S).min(1.0)
                    + BALLAST_WEIGHT * ballast_fraction;
                Ok(SampleOutcome {
                    score,
                    success: j.success,
                    touchdown_m_s: v,
                    slowest_descent_m_s: v_min,
                    ballast_fraction,
                    margins,
                })
            })
            .collect()
    }

    /// The chance requirements' margins over the samples (see [`SampleMargin`]).
    fn margins(&self, per_run: &[SampleOutcome]) -> Vec<SampleMargin> {
        let allowed = allowed_misses(&self.rb.chance);
        MARGIN_NAMES
            .iter()
            .zip(allowed)
            .enumerate()
            .map(|(j, (name, eps))| {
                let values: Vec<f64> = per_run.iter().map(|o| o.margins[j]).collect();
                SampleMargin::new(name, &values, eps)
            })
            .collect()
    }

    /// Mean score over the planner's samples plus the margins' shortfalls, the in-sample success
    /// fraction, the samples' outcomes and the margins.
    fn score(&self, p: [f64; N_PARAMS]) -> Result<Scored, ZpbError> {
        let per_run = self.samples(p)?;
        let n = self.rb.samples as f64;
        let total: f64 = per_run.iter().map(|o| o.score).sum();
        let wins = per_run.iter().filter(|o| o.success).count();
        let margins = self.margins(&per_run);
        let tail: f64 = margins.iter().map(SampleMargin::shortfall).sum();
        Ok(Scored { cost: total / n + tail, success: wins as f64 / n, per_run, margins })
    }

    /// The scenario-approach convex steps after Nelder–Mead (see `planner::scenario_step`): from the
    /// best parameters, each free parameter is moved by the settings' `scenario_difference_step`
    /// over the same samples,
    /// Clarabel solves the linearised program, and the step is kept if the re-flown in-sample cost
    /// falls (otherwise the trust region halves). Returns (steps tried, steps kept, the limit
    /// of the settings that cut them short).
    fn scenario_steps(&self) -> Result<(usize, usize, Option<Limit>), ZpbError> {
        let Some((mut cost, p0)) = self.best.lock().unwrap_or_else(|e| e.into_inner()).as_ref().map(|b| (b.0, b.1))
        else {
            return Ok((0, 0, None));
        };
        let mut x = self.scaled(p0);
        let mut base = self.score(self.params(&x))?.per_run;
        let (mut tried, mut kept, mut trust) = (0, 0, self.settings.scenario_trust_radius);
        let v_limit = self.rb.chance.touchdown_speed_m_s.value;
        let fd = self.settings.scenario_difference_step;
        for _ in 0..self.settings.scenario_steps {
            if let Err(e) = self.budget.check(self.flights.count()) {
                return Ok((tried, kept, Some(limit_of(&e).ok_or(e)?)));
            }
            // One-sided differences away from the nearer bound.
            let steps: Vec<f64> = x.iter().map(|&xi| if xi + fd <= 1.0 { fd } else { -fd }).collect();
            let mut moved = Vec::with_capacity(x.len());
            for j in 0..x.len() {
                let mut xj = x.clone();
                xj[j] += steps[j];
                moved.push(self.samples(self.params(&xj))?);
            }
            let samples: Vec<LinearSample> = base
                .iter()
                .enumerate()
                .filter(|(_, o)| o.success)
                .map(|(i, o)| {
                    let grad = |f: fn(&SampleOutcome) -> f64| -> Vec<f64> {
                        (0..x.len()).map(|j| (f(&moved[j][i]) - f(o)) / steps[j]).collect()
                    };
                    LinearSample {
                        touchdown_m_s: o.touchdown_m_s,
                        grad_touchdown: grad(|s| s.touchdown_m_s),
                        slowest_descent_m_s: o.slowest_descent_m_s,
                        grad_slowest_descent: grad(|s| s.slowest_descent_m_s),
                        ballast_fraction: o.ballast_fraction,
                        grad_ballast_fraction: grad(|s| s.ballast_fraction),
                    }
                })
                .collect();
            let step = ScenarioStep {
                x: x.clone(),
                trust,
                samples,
                touchdown_limit_m_s: v_limit,
                touchdown_knee: TOUCHDOWN_KNEE,
                min_slowest_descent_m_s: MIN_SLOWEST_DESCENT_M_S,
                touchdown_weight: TOUCHDOWN_WEIGHT,
                ballast_weight: BALLAST_WEIGHT,
            };
            let Some(delta) = scenario_step::solve(&step) else { break };
            if delta.iter().all(|d| d.abs() < 1e-6) {
                break;
            }
            tried += 1;
            let xc: Vec<f64> = x.iter().zip(&delta).map(|(a, d)| (a + d).clamp(0.0, 1.0)).collect();
            let scored = self.score(self.params(&xc))?;
            let c = scored.cost;
            let per_run = self.offer(self.params(&xc), scored);
            if c < cost {
                (x, cost, base) = (xc, c, per_run);
                kept += 1;
            } else {
                trust *= 0.5;
            }
        }
        Ok((tried, kept, None))
    }
}

/// One candidate flown over the samples.
struct Scored {
    cost: f64,
    success: f64,
    per_run: Vec<SampleOutcome>,
    margins: Vec<SampleMargin>,
}

/// The margins of [`SampleOutcome::margins`], in order.
const MARGIN_NAMES: [&str; 5] =
    ["slowest_descent_m_s", "touchdown_margin_m_s", "airspace_margin_km", "ballast_reserve_kg", "flight_time_margin_s"];

/// One planner sample's outcome under a candidate.
struct SampleOutcome {
    score: f64,
    success: bool,
    touchdown_m_s: f64,
    slowest_descent_m_s: f64,
    ballast_fraction: f64,
    /// The chance requirements' margins ([`MARGIN_NAMES`]), positive when met.
    margins: [f64; 5],
}

impl Problem<'_> {
    /// Flies one candidate over the samples and keeps the best; outside [0, 1] the clamped point's
    /// cost plus a distance penalty (bounds in the cost).
    /// (Nelder–Mead's view of the problem: x ∈ [0, 1]ⁿ scales the free parameters between their bounds.)
    fn candidate(&self, x: &[f64]) -> Result<f64, ZpbError> {
        self.budget.check(self.flights.count())?;
        let outside: f64 = x.iter().map(|v| (v - v.clamp(0.0, 1.0)).abs()).sum();
        let p = self.params(x);
        let scored = self.score(p)?;
        let cost = scored.cost;
        self.offer(p, scored);
        Ok(cost + 10.0 * outside)
    }

    /// Keeps the candidate if it is the best so far; returns its samples' outcomes.
    fn offer(&self, p: [f64; N_PARAMS], s: Scored) -> Vec<SampleOutcome> {
        let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
        if best.as_ref().is_none_or(|b| s.cost < b.0) {
            *best = Some((s.cost, p, s.success, s.margins));
        }
        s.per_run
    }
}

/// The allowed misses of the chance requirements: re-ascent, touchdown, airspace, ballast reserve,
/// flight-time margin (the order of [`MARGIN_NAMES`]).
fn allowed_misses(c: &crate::config::mission::ChanceRequirements) -> [f64; 5] {
    [
        c.max_reascent_probability,
        1.0 - c.touchdown_speed_m_s.probability,
        1.0 - c.airspace_margin_km.probability,
        1.0 - c.ballast_reserve_kg.probability,
        1.0 - c.flight_time_margin_s.probability,
    ]
}

/// A warning when the planner's samples are fewer than the zero-failure count of the tightest
/// allowed miss (success included) at the tolerance bounds' confidence: with fewer, a plan can pass
/// every sample and still miss that requirement too often in the population.
pub(crate) fn few_samples_warning(rb: &Robust) -> Option<crate::warning::Warning> {
    let c = &rb.chance;
    let tightest =
        allowed_misses(c).into_iter().chain([1.0 - c.success_probability]).filter(|e| *e > 0.0).fold(1.0, f64::min);
    let needed = zero_failure_samples(tightest, TOLERANCE_CONFIDENCE);
    (rb.samples < needed).then(|| {
        crate::warning::Warning::new(
            crate::warning::WarningCode::FewPlannerSamples,
            format!(
                "robust.samples is {}: fewer than the {needed} samples on which a requirement allowed to miss in {tightest} of the runs would show a miss with {} % confidence; the plan may over-fit its samples",
                rb.samples,
                TOLERANCE_CONFIDENCE * 100.0
            ),
        )
    })
}

/// A free law start (`robust.free.law_start_altitude_m`) must lie below the float of the nominal
/// flight less the float band ([`FLOAT_BAND_M`]): a law armed in the band could start on the float's
/// own oscillations, and one above the float never starts. The float altitude needs a flight, so this
/// part of the field's validation is the planner's (the rest is the mission's).
pub(crate) fn check_law_start_below_float(mission: &Mission, rb: &Robust) -> Result<(), ZpbError> {
    let (Some(d), Some(trigger)) = (rb.free.law_start_altitude_m, rb.controller.ballast_start.altitude()) else {
        return Ok(());
    };
    let setup = &mission.scenario.setup;
    let flight = simulate(setup, &Strategy::ClosedLoop(rb.controller.clone()), &SimOptions::default())?;
    let float = flight.float_reached_s.and_then(|tf| flight.events.iter().find(|e| e.t_s == tf)).map(|e| e.state);
    let [a, b] = d.bounds();
    let v = crate::config::validate::Validator { path: &mission.path };
    let field = "robust.free.law_start_altitude_m";
    let Some(s) = float else {
        return Err(v.fail(
            field,
            format!("[{a}, {b}]"),
            "the nominal flight never reaches float, so the law start cannot be placed below it",
        ));
    };
    let (float_m, unit) = if trigger.above_ground {
        let ground_m = setup
            .environment
            .ground_at(s.latitude_rad, s.longitude_rad)
            .map_or(setup.environment.ground.elevation_m, |g| g.height_m);
        (s.altitude_m - ground_m, "m above the ground")
    } else {
        (s.altitude_m, "m")
    };
    let highest_m = float_m - FLOAT_BAND_M;
    if b > highest_m {
        return Err(v.fail(
            field,
            format!("[{a}, {b}]"),
            format!(
                "the law must start below the float: the upper bound at most {highest_m:.0} {unit} (the nominal float at {float_m:.0} {unit} less the {FLOAT_BAND_M} m float band)"
            ),
        ));
    }
    Ok(())
}

/// Plans a robust mission (one with a `robust` block): the closed-loop controller's parameters by
/// Nelder–Mead over the mission's dispersed samples, scenario-approach convex steps, then the
/// validation Monte Carlo on a fresh seed, which decides `feasible`.
///
/// ```
/// // Mission A's robust problem made small: 4 samples, a 100-run validation, 12 planning flights.
/// let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies");
/// let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(format!("{dir}/mission-a-robust.json")).unwrap()).unwrap();
/// m["scenario"] = format!("{dir}/../scenarios/paper-table1-recovery.json").into();
/// m["robust"]["samples"] = 4.into();
/// m["robust"]["validation"]["runs"] = 100.into();
/// m["planner"] = serde_json::json!({"max_evaluations": 12});
/// let plan = zpb::plan_robust(&zpb::Mission::from_value(m)?, &zpb::Quiet)?;
/// assert_eq!(plan.plan.termination, zpb::Termination::EvaluationLimit);
/// assert_eq!(plan.validation.runs, 100);
/// // `feasible` is the validation's verdict, never the samples'.
/// assert_eq!(plan.plan.feasible, plan.validation.chance.satisfied);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn plan(mission: &Mission, progress: &dyn Observer) -> Result<RobustPlan, ZpbError> {
    plan_and_report(mission, progress).map(|(p, _)| p)
}

/// [`plan`], with the validation's whole Monte Carlo report.
pub fn plan_and_report(mission: &Mission, progress: &dyn Observer) -> Result<(RobustPlan, Report), ZpbError> {
    with_settings(mission, |settings| plan_on_this_pool(mission, settings, progress))
}

fn plan_on_this_pool(
    mission: &Mission,
    settings: &PlannerSettings,
    progress: &dyn Observer,
) -> Result<(RobustPlan, Report), ZpbError> {
    let fail = |source| ZpbError::Plan { mission: mission.path.clone(), source };
    let rb = mission.robust.as_ref().ok_or_else(|| fail(PlanError::NotRobust))?;
    check_law_start_below_float(mission, rb)?;
    let dec = decisions(rb);
    let free: Vec<usize> = (0..N_PARAMS).filter(|&i| dec[i].is_free()).collect();
    let problem = Problem {
        mission,
        rb,
        settings: *settings,
        budget: Budget::new(settings, &mission.path),
        free: free.clone(),
        flights: Counter::new(progress, "robust plan flights", None, 32),
        best: Mutex::new(None),
    };
    let (mut iterations, mut termination) = (0, Termination::RatesOnly);
    // The template's own values, scaled into [0, 1] (the simplex starts there).
    let x0 = problem.scaled(template_values(&rb.controller));
    if free.is_empty() {
        if let Err(e) = problem.candidate(&x0) {
            termination = limit_of(&e).ok_or(e)?.into();
        }
    } else {
        let mut simplex = vec![x0.clone()];
        for k in 0..free.len() {
            let mut v = x0.clone();
            v[k] = if v[k] > 0.7 { v[k] - 0.25 } else { v[k] + 0.25 };
            simplex.push(v);
        }
        (iterations, termination) = nelder_mead::minimise(
            &|x| problem.candidate(x),
            simplex,
            settings.max_iterations,
            settings.simplex_tolerance,
            &mission.path,
        )?;
    }
    let (convex_tried, convex_kept, stopped) = match termination {
        Termination::EvaluationLimit | Termination::TimeLimit => (0, 0, None),
        _ => problem.scenario_steps()?,
    };
    if let Some(limit) = stopped {
        termination = limit.into();
    }
    let evaluations = problem.flights.count();
    drop(problem.flights);
    let (objective, p, in_sample, in_sample_margins) =
        problem.best.into_inner().unwrap_or_else(|e| e.into_inner()).ok_or_else(|| fail(PlanError::NothingFlown))?;
    let strategy = Strategy::ClosedLoop(controller_with(&rb.controller, p));

    // Out of sample: a fresh Monte Carlo on the validation seed.
    let d = mission.dispersions();
    let report = montecarlo::run(mission, &strategy, d, rb.validation.runs, rb.validation.seed, progress)?;
    let chance = report.chance.clone().ok_or_else(|| fail(PlanError::NoChanceReport))?;
    let validation = Validation {
        runs: report.runs,
        seed: report.seed,
        success_probability: chance.success_probability,
        ci95: chance.ci95,
        p_reascent: chance.p_reascent,
        p_inside_airspace: report.probability_inside_airspace,
        landing_speed_m_s: report.landing_speed_m_s,
        chance: chance.clone(),
    };

    // The nominal flight (no dispersion; the strategy's own noise seed).
    let setup = &mission.scenario.setup;
    let flight = simulate(setup, &strategy, &SimOptions::default())?;
    let summary = crate::planner::optimize::with_scenario_warnings(mission, Summary::new(setup, &flight)?);
    let a = assess(mission, &flight, summary);
    let mut warnings = report.warnings.clone();
    for w in &a.summary.warnings {
        if !warnings.iter().any(|x| x.code == w.code) {
            warnings.push(w.clone());
        }
    }
    if let Some(w) = few_samples_warning(rb) {
        warnings.push(w);
    }
    let mut binding: Vec<String> = Vec::new();
    if chance.success_probability < chance.required_success_probability {
        binding.push(format!(
            "success_probability (required {}, validated {:.4})",
            chance.required_success_probability, chance.success_probability
        ));
    }
    binding.extend(
        chance
            .requirements
            .iter()
            .filter(|r| !r.satisfied)
            .map(|r| format!("{} at {} (required {}, validated {:.4})", r.name, r.value, r.required, r.probability)),
    );
    let plan = RobustPlan {
        plan: PlanResult {
            mission: mission.name().to_string(),
            strategy,
            summary: a.summary.clone(),
            requirements: a.requirements.clone(),
            feasible: chance.satisfied,
            binding,
            objective,
            iterations,
            evaluations,
            termination,
            rate_search: None,
            warnings,
        },
        in_sample_success_probability: in_sample,
        in_sample_margins,
        convex_steps: ConvexSteps { tried: convex_tried, kept: convex_kept },
        validation,
    };
    Ok((plan, report))
}
