//! The recovery planner: argmin Nelder–Mead over the free timing/altitude decisions, and for each
//! timing a few Clarabel-solved convex steps over the ballast rates (see `subproblem`).
//!
//! Landing speed is steep in the ballast rate near the soft-landing threshold (a little too much and
//! the balloon climbs back), so each timing first brackets that threshold by bisection on a common
//! scale of the rates (the "soft start"), then improves the rates by linearised steps that are
//! accepted only if the re-simulated cost falls, with a shrinking trust region.

use crate::config::mission::{Decision, Mission, ValveClose};
use crate::control::strategy::{BallastAction, Strategy, Trigger, ValveAction};
use crate::environment::airspace::LocalPlane;
use crate::error::ZpbError;
use crate::planner::assess::{
    assess, Assessment, Requirement, RequirementKind, BALLAST_WEIGHT_PER_KG, REASCENT_TOLERANCE_M,
};
use crate::planner::subproblem::{self, RateStep};
use crate::progress::{Counter, Observer};
use crate::sim::flight::{simulate, SimOptions};
use crate::sim::summary::Summary;
use argmin::core::{CostFunction, Executor, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;

/// Finite-difference step for the rates, kg/s.
const FD_STEP_KG_S: f64 = 2e-3;
/// Convex steps per timing.
const MAX_RATE_STEPS: usize = 6;
/// Bisection steps of the soft start.
const SOFT_START_STEPS: usize = 14;
/// Nelder–Mead iterations.
const MAX_OUTER_ITERS: u64 = 40;

/// Concrete values of every decision.
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    pub valve_open_after_float_s: f64,
    pub valve_close: ValveCloseValue,
    pub ballast_drop_altitude_m: f64,
    pub rates_kg_s: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ValveCloseValue {
    AltitudeM(f64),
    DurationS(f64),
}

impl Controls {
    /// The strategy file these controls describe.
    pub fn strategy(&self, mission: &Mission) -> Strategy {
        let (close, duration_s) = match self.valve_close {
            ValveCloseValue::AltitudeM(z) => (Some(Trigger::DescendingThrough(z)), None),
            ValveCloseValue::DurationS(d) => (None, Some(d)),
        };
        let edges = mission.file.decisions.ballast_rate.lower_edges_m();
        let starts = std::iter::once(self.ballast_drop_altitude_m).chain(edges.iter().copied());
        Strategy::Timed {
            valve: vec![ValveAction { open: Trigger::AfterFloat(self.valve_open_after_float_s), close, duration_s }],
            ballast: starts
                .zip(&self.rates_kg_s)
                .map(|(z, &k)| BallastAction { start: Trigger::DescendingThrough(z), rate_kg_s: k, duration_s: None })
                .collect(),
        }
    }
}

/// The free timing decisions, in order: valve opening, valve close (altitude or duration), drop altitude.
fn timing_decisions(mission: &Mission) -> [Decision; 3] {
    let d = &mission.file.decisions;
    let close = match d.valve_close {
        ValveClose::AltitudeM(x) | ValveClose::DurationS(x) => x,
    };
    [d.valve_open_after_float_s, close, d.ballast_drop_altitude_m]
}

fn mid(d: &Decision) -> f64 {
    let [a, b] = d.bounds();
    0.5 * (a + b)
}

/// The planner's shared state.
struct Planner<'a> {
    mission: &'a Mission,
    plane: LocalPlane,
    /// Flights simulated (reported every 10).
    simulations: Counter<'a>,
    best: Mutex<Option<(Controls, Assessment)>>,
}

impl Planner<'_> {
    fn evaluate(&self, controls: &Controls) -> Result<Assessment, ZpbError> {
        let strategy = controls.strategy(self.mission);
        let setup = &self.mission.scenario.setup;
        let flight = simulate(setup, &strategy, &SimOptions::default())?;
        let summary = Summary::new(setup, &flight)?;
        let a = assess(self.mission, &flight, summary);
        let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
        if best.as_ref().is_none_or(|(_, b)| a.cost() < b.cost()) {
            *best = Some((controls.clone(), a.clone()));
        }
        let cost = best.as_ref().map_or(f64::NAN, |(_, b)| b.cost());
        drop(best);
        self.simulations.tick(|| format!("flights simulated, best cost {cost:.3}"));
        Ok(a)
    }

    fn controls(&self, timing: [f64; 3], rates: Vec<f64>) -> Controls {
        let close = match self.mission.file.decisions.valve_close {
            ValveClose::AltitudeM(_) => ValveCloseValue::AltitudeM(timing[1]),
            ValveClose::DurationS(_) => ValveCloseValue::DurationS(timing[1]),
        };
        Controls {
            valve_open_after_float_s: timing[0],
            valve_close: close,
            ballast_drop_altitude_m: timing[2],
            rates_kg_s: rates,
        }
    }

    /// Best rates for a timing: soft start, then convex steps.
    fn optimise_rates(&self, timing: [f64; 3]) -> Result<(Controls, Assessment), ZpbError> {
        let decisions = self.mission.file.decisions.ballast_rate.rates();
        let lower: Vec<f64> = decisions.iter().map(|d| d.bounds()[0]).collect();
        let upper: Vec<f64> = decisions.iter().map(|d| d.bounds()[1]).collect();
        let free: Vec<usize> = (0..decisions.len()).filter(|&i| decisions[i].is_free()).collect();
        // Soft start: rates = lower + s (upper − lower) with the largest s in [0, 1] that does not climb
        // back after the drop (bisection); fixed rates stay fixed.
        let at = |s: f64| -> Vec<f64> { lower.iter().zip(&upper).map(|(l, u)| l + s * (u - l)).collect() };
        let climbs = |a: &Assessment| {
            a.climb_after_drop_m > REASCENT_TOLERANCE_M || !a.requirement(RequirementKind::Landed).satisfied
        };
        let mut rates = at(0.0);
        let mut cur = self.evaluate(&self.controls(timing, rates.clone()))?;
        if !free.is_empty() {
            let top = self.evaluate(&self.controls(timing, at(1.0)))?;
            if climbs(&top) {
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..SOFT_START_STEPS {
                    let s = 0.5 * (lo + hi);
                    let a = self.evaluate(&self.controls(timing, at(s)))?;
                    if climbs(&a) {
                        hi = s;
                    } else {
                        lo = s;
                        if a.cost() < cur.cost() {
                            rates = at(s);
                            cur = a;
                        }
                    }
                }
            } else if top.cost() < cur.cost() {
                rates = at(1.0);
                cur = top;
            }
        }
        // Convex steps.
        let w = &self.mission.file.objective;
        let convex_airspace = self.mission.airspace.convex_form(&self.plane);
        let mut trust = free.iter().map(|&i| upper[i] - lower[i]).fold(0.0, f64::max).min(0.5) * 0.25;
        for _ in 0..MAX_RATE_STEPS {
            if free.is_empty() || trust < 1e-4 {
                break;
            }
            // One-sided differences that stay on the landing side of the threshold.
            let diffs: Vec<Result<(f64, Assessment), ZpbError>> = free
                .par_iter()
                .map(|&i| {
                    let mut h = if rates[i] + FD_STEP_KG_S <= upper[i] { FD_STEP_KG_S } else { -FD_STEP_KG_S };
                    let mut k = rates.clone();
                    k[i] += h;
                    let mut a = self.evaluate(&self.controls(timing, k.clone()))?;
                    if climbs(&a) && rates[i] - FD_STEP_KG_S >= lower[i] {
                        h = -FD_STEP_KG_S;
                        k[i] = rates[i] + h;
                        a = self.evaluate(&self.controls(timing, k))?;
                    }
                    Ok((h, a))
                })
                .collect();
            let m = rates.len();
            let (mut g_l, mut g_b) = (vec![0.0; m], vec![0.0; m]);
            let mut jac = [vec![0.0; m], vec![0.0; m]];
            for (&i, d) in free.iter().zip(diffs) {
                let (h, a) = d?;
                g_l[i] = (a.landing_speed_m_s - cur.landing_speed_m_s) / h;
                g_b[i] = (a.ballast_used_kg - cur.ballast_used_kg) / h;
                jac[0][i] = (a.end_point_km[0] - cur.end_point_km[0]) / h;
                jac[1][i] = (a.end_point_km[1] - cur.end_point_km[1]) / h;
            }
            let (lo_b, hi_b): (Vec<f64>, Vec<f64>) = (0..m)
                .map(|i| if decisions[i].is_free() { (lower[i], upper[i]) } else { (rates[i], rates[i]) })
                .unzip();
            let step = RateStep {
                rates_kg_s: rates.clone(),
                lower_kg_s: lo_b,
                upper_kg_s: hi_b,
                trust_kg_s: trust,
                landing_speed_m_s: cur.landing_speed_m_s,
                grad_landing_speed: g_l,
                end_point_km: cur.end_point_km,
                jac_end_point: jac,
                ballast_used_kg: cur.ballast_used_kg,
                grad_ballast: g_b,
                ballast_carried_kg: self.mission.file.requirements.ballast_kg,
                airspace: convex_airspace.clone(),
                landing_speed_weight: w.landing_speed_weight,
                drift_weight_per_km: w.drift_weight_per_km,
                ballast_weight_per_kg: BALLAST_WEIGHT_PER_KG,
            };
            let delta = match subproblem::solve(&step) {
                Ok(sol) => sol.delta_kg_s,
                // No linearised step keeps the constraints: shrink and retry.
                Err(_) => {
                    trust *= 0.25;
                    continue;
                }
            };
            if delta.iter().all(|d| d.abs() < 1e-5) {
                break;
            }
            let cand_rates: Vec<f64> = rates.iter().zip(&delta).map(|(k, d)| (k + d).clamp(0.0, 50.0)).collect();
            let cand = self.evaluate(&self.controls(timing, cand_rates.clone()))?;
            if cand.cost() < cur.cost() {
                rates = cand_rates;
                cur = cand;
                trust = (trust * 2.0).min(0.5);
            } else {
                trust *= 0.25;
            }
        }
        Ok((self.controls(timing, rates), cur))
    }
}

/// Nelder–Mead's view: x ∈ [0, 1]ⁿ scales the free timing decisions between their bounds.
struct OuterCost<'a> {
    planner: &'a Planner<'a>,
    free: Vec<usize>,
}

impl OuterCost<'_> {
    fn timing(&self, x: &[f64]) -> [f64; 3] {
        let dec = timing_decisions(self.planner.mission);
        let mut t = [mid(&dec[0]), mid(&dec[1]), mid(&dec[2])];
        for (&i, &xi) in self.free.iter().zip(x) {
            let [a, b] = dec[i].bounds();
            t[i] = a + xi.clamp(0.0, 1.0) * (b - a);
        }
        t
    }
}

impl CostFunction for OuterCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        // Outside [0, 1]: the clamped point's cost plus a distance penalty (bounds in the cost).
        let outside: f64 = x.iter().map(|v| (v - v.clamp(0.0, 1.0)).abs()).sum();
        let (_, a) = self.planner.optimise_rates(self.timing(x))?;
        Ok(a.cost() + 1e5 * outside)
    }
}

/// Why the planner stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// No timing decision is free: only the rates were optimised.
    RatesOnly,
    /// Nelder–Mead's simplex shrank below its tolerance.
    Converged,
    /// Nelder–Mead used all its iterations.
    MaxIterations,
    /// Nelder–Mead stopped for another reason (argmin's words).
    Other(String),
    /// Nothing was optimised: the flight leaves the airspace before any decision can act (before the
    /// earliest valve opening), at `time_s` after launch.
    AscentLeavesAirspace { time_s: f64, clearance_km: f64 },
}

/// The planner's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResult {
    pub mission: String,
    pub strategy: Strategy,
    pub summary: Summary,
    pub requirements: Vec<Requirement>,
    pub feasible: bool,
    /// Missed requirements, worst first (empty when feasible).
    pub binding: Vec<String>,
    pub objective: f64,
    pub iterations: u64,
    pub evaluations: usize,
    /// Why the outer loop stopped.
    pub termination: Termination,
}

/// The uncontrollable part of the flight: until the earliest valve opening (float reached + the
/// lowest `valve_open_after_float_s`) every decision's flight is the uncontrolled one. If that part
/// already leaves the airspace, no plan can meet it: the answer, found with one flight.
fn ascent_leaves_airspace(mission: &Mission) -> Result<Option<PlanResult>, ZpbError> {
    let setup = &mission.scenario.setup;
    let free = simulate(setup, &Strategy::None {}, &SimOptions::default())?;
    let earliest = free
        .float_reached_s
        .map_or(free.final_time_s, |t| t + mission.file.decisions.valve_open_after_float_s.bounds()[0]);
    let exit = free.samples.iter().filter(|s| s.t_s <= earliest).find_map(|s| {
        let c = mission.airspace.clearance_km(s.state.latitude_rad.to_degrees(), s.state.longitude_rad.to_degrees());
        (c < 0.0).then_some((s.t_s, c))
    });
    let Some((time_s, clearance_km)) = exit else { return Ok(None) };
    let summary = Summary::new(setup, &free)?;
    let a = assess(mission, &free, summary);
    Ok(Some(PlanResult {
        mission: mission.file.name.clone(),
        strategy: Strategy::None {},
        summary: a.summary.clone(),
        requirements: a.requirements.clone(),
        feasible: false,
        binding: vec![format!(
            "airspace_clearance_km: the uncontrollable ascent leaves the airspace {time_s:.0} s after launch \
             (clearance {clearance_km:.3} km), before the earliest valve opening at {earliest:.0} s"
        )],
        objective: a.objective,
        iterations: 0,
        evaluations: 1,
        termination: Termination::AscentLeavesAirspace { time_s, clearance_km },
    }))
}

/// Plans a mission, reporting the flights simulated to `progress`.
pub fn plan(mission: &Mission, progress: &dyn Observer) -> Result<PlanResult, ZpbError> {
    let fail = |reason: String| ZpbError::Plan { mission: mission.path.clone(), reason };
    if let Some(answer) = ascent_leaves_airspace(mission)? {
        return Ok(answer);
    }
    let (olat, olon) = mission.drift_origin_deg();
    let planner = Planner {
        mission,
        plane: LocalPlane::new(olat, olon),
        simulations: Counter::new(progress, "plan", None, 10),
        best: Mutex::new(None),
    };
    let dec = timing_decisions(mission);
    let free: Vec<usize> = (0..3).filter(|&i| dec[i].is_free()).collect();
    let (mut iterations, mut termination) = (0, Termination::RatesOnly);
    if free.is_empty() {
        planner.optimise_rates([mid(&dec[0]), mid(&dec[1]), mid(&dec[2])])?;
    } else {
        let cost = OuterCost { planner: &planner, free: free.clone() };
        let n = free.len();
        let x0 = vec![0.5; n];
        let mut simplex = vec![x0.clone()];
        for i in 0..n {
            let mut v = x0.clone();
            v[i] = 0.85;
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(1e-3)
            .map_err(|e| fail(format!("optimiser setup failed: {e}")))?;
        let res =
            Executor::new(cost, solver).configure(|s| s.max_iters(MAX_OUTER_ITERS)).run().map_err(|e| match e
                .downcast::<ZpbError>()
            {
                Ok(z) => z,
                Err(e) => fail(format!("optimiser failed: {e}")),
            })?;
        iterations = res.state().iter;
        termination = match &res.state().termination_status {
            TerminationStatus::Terminated(argmin::core::TerminationReason::MaxItersReached) => {
                Termination::MaxIterations
            }
            TerminationStatus::Terminated(argmin::core::TerminationReason::SolverConverged) => Termination::Converged,
            other => Termination::Other(format!("{other:?}")),
        };
    }
    let evaluations = planner.simulations.count();
    drop(planner.simulations);
    let best = planner.best.into_inner().unwrap_or_else(|e| e.into_inner());
    let (controls, a) = best.ok_or_else(|| fail("no flight was simulated".into()))?;
    Ok(PlanResult {
        mission: mission.file.name.clone(),
        strategy: controls.strategy(mission),
        binding: a
            .binding()
            .iter()
            .map(|r| format!("{} (limit {}, value {:.3}, margin {:.3})", r.kind.as_str(), r.limit, r.value, r.margin))
            .collect(),
        feasible: a.feasible,
        objective: a.objective,
        requirements: a.requirements,
        summary: a.summary,
        iterations,
        evaluations,
        termination,
    })
}
