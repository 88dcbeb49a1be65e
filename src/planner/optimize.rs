//! The recovery planner: argmin Nelder–Mead over the free timing/altitude decisions, and for each
//! timing a few Clarabel-solved convex steps over the ballast rates (see `subproblem`).
//!
//! Landing speed is steep in the ballast rate near the soft-landing threshold (a little too much and
//! the balloon climbs back), so each timing first brackets that threshold by bisection on a common
//! scale of the rates (the "soft start"), then improves the rates by linearised steps that are
//! accepted only if the re-simulated cost falls, with a shrinking trust region.

use crate::config::mission::{Decision, Mission, ValveClose};
use crate::config::planner_settings::{Limit, PlannerSettings};
use crate::control::strategy::{BallastAction, Strategy, Trigger, ValveAction};
use crate::environment::airspace::LocalPlane;
use crate::error::{PlanError, ZpbError};
use crate::planner::assess::{
    assess, Assessment, Requirement, RequirementKind, BALLAST_WEIGHT_PER_KG, REASCENT_TOLERANCE_M,
};
use crate::planner::budget::{limit_of, with_settings, Budget};
use crate::planner::nelder_mead;
use crate::planner::subproblem::{self, RateStep};
use crate::progress::{Counter, Observer};
use crate::sim::flight::{continue_from, simulate, simulate_until, Flight, FlightOutcome, SimOptions, Start};
use crate::sim::setup::FlightSetup;
use crate::sim::summary::Summary;
use crate::warning::Warning;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The difference step is this fraction of the landing-side window, so that both difference points
/// (h and 2h) stay inside it even when the window is over-estimated fourfold (kept within the
/// settings' [`PlannerSettings::difference_step_min_kg_s`], `…_max_kg_s`).
const FD_WINDOW_FRACTION: f64 = 1.0 / 16.0;
// The other numbers of the method are the planner's settings (`config::planner_settings`, with
// their defaults and reasons): the convex steps per timing, the soft start's resolution and rounds,
// the difference steps' range, and where the planner's flights stop. A flight that climbs back
// after the drop flies on for many hours (Mission A: 17 h, against 2.2 h for one that lands), yet
// it misses the time limit either way: it stops at `flight_time_factor` × the mission's flight-time
// limit (cut short it still misses it, with a graded penalty), or once it has climbed
// `climb_stop_m` back after the drop (outcome `climbed_back`: such a flight has failed whatever it
// does next, and flying it on for hours made the pairs flown side by side wait on it), far above
// the 1 m re-ascent tolerance measured on the same 10 s samples, so a flight stopped there is one
// that [`climbs`] anyway. The plan's own flight is flown again in full.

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
    /// The timing decisions as [`Planner::controls`] takes them: valve opening, valve close
    /// (altitude or duration), drop altitude.
    fn timing(&self) -> [f64; 3] {
        let close = match self.valve_close {
            ValveCloseValue::AltitudeM(v) | ValveCloseValue::DurationS(v) => v,
        };
        [self.valve_open_after_float_s, close, self.ballast_drop_altitude_m]
    }

    /// The strategy file these controls describe.
    pub fn strategy(&self, mission: &Mission) -> Strategy {
        let (close, duration_s) = match self.valve_close {
            ValveCloseValue::AltitudeM(z) => (Some(Trigger::DescendingThrough(z)), None),
            ValveCloseValue::DurationS(d) => (None, Some(d)),
        };
        let edges = mission.decisions.ballast_rate.lower_edges_m();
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

/// A flight under way that a plan starts from (`zpb track --mission`): every candidate strategy is
/// flown on `to_now` (the fitted model, its time limit the current time) to give the control state of
/// the flight so far under that strategy (the decisions that have passed are the same in every
/// candidate, and the open ones cannot act before now, so this is the flown state), then on from
/// `start` (the observed state) with the mission's model; the judged flight is the two pieces joined.
#[derive(Debug, Clone)]
pub(crate) struct Resume {
    pub to_now: FlightSetup,
    pub start: Start,
}

impl Resume {
    /// `strategy` flown on `setup` from the current state, joined to the flight so far.
    pub(crate) fn fly(&self, setup: &FlightSetup, strategy: &Strategy, opts: &SimOptions) -> Result<Flight, ZpbError> {
        let (past, controller) = simulate_until(&self.to_now, strategy, &SimOptions::default(), self.start.t_s)?;
        let rest = continue_from(setup, &self.start, strategy, controller, opts, setup.time_limit_s)?;
        Ok(joined(past, rest))
    }
}

/// A flight's first piece (to the start of `rest`) followed by `rest`: the samples and events of
/// both, the launch values of the first, the end of the second.
pub(crate) fn joined(past: Flight, rest: Flight) -> Flight {
    let t0 = rest.samples.first().map_or(rest.final_time_s, |s| s.t_s);
    let mut samples: Vec<_> = past.samples.into_iter().filter(|s| s.t_s < t0).collect();
    samples.extend(rest.samples);
    // The first piece's end is no event of the flight, nor are its triggers still to come unmet.
    let mut events: Vec<_> =
        past.events.into_iter().filter(|e| e.t_s <= t0 && e.kind != crate::sim::flight::EventKind::TimeLimit).collect();
    events.extend(rest.events);
    let mut warnings: Vec<Warning> =
        past.warnings.into_iter().filter(|w| w.code != crate::warning::WarningCode::TriggerNeverMet).collect();
    for w in rest.warnings {
        if !warnings.contains(&w) {
            warnings.push(w);
        }
    }
    Flight {
        samples,
        events,
        warnings,
        initial: past.initial,
        launch_free_lift_kg: past.launch_free_lift_kg,
        accepted_steps: past.accepted_steps + rest.accepted_steps,
        rejected_steps: past.rejected_steps + rest.rejected_steps,
        rhs_evaluations: past.rhs_evaluations + rest.rhs_evaluations,
        ..rest
    }
}

/// The free timing decisions, in order: valve opening, valve close (altitude or duration), drop altitude.
pub(crate) fn timing_decisions(mission: &Mission) -> [Decision; 3] {
    let d = &mission.decisions;
    let close = match d.valve_close {
        ValveClose::AltitudeM(x) | ValveClose::DurationS(x) => x,
    };
    [d.valve_open_after_float_s, close, d.ballast_drop_altitude_m]
}

fn mid(d: &Decision) -> f64 {
    let [a, b] = d.bounds();
    0.5 * (a + b)
}

/// What the rate search found for one timing (reported for the plan's timing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct RateSearch {
    /// The lowest rates on the soft start's scale found to climb back after the drop (to within
    /// [`PlannerSettings::threshold_resolution_kg_s`]); `None` when even the upper bounds land.
    pub reascent_threshold_kg_s: Option<Vec<f64>>,
    /// The landing-side window below the threshold in which the landing speed meets its limit (an
    /// upper estimate from the soft start), kg/s on the widest free rate.
    pub window_kg_s: f64,
    /// The finite-difference step used, kg/s (a fraction of the window).
    pub difference_step_kg_s: f64,
    /// Convex steps that lowered the cost.
    pub steps_accepted: usize,
}

/// The soft start's answer (see [`Planner::soft_start`]).
struct SoftStart {
    best_s: f64,
    best: Assessment,
    threshold_s: Option<f64>,
    window_s: f64,
}

/// Too much ballast: the flight climbs back after the drop or does not land.
fn climbs(a: &Assessment) -> bool {
    a.climb_after_drop_m > REASCENT_TOLERANCE_M || !a.requirement(RequirementKind::Landed).satisfied
}

/// The order in which equal-cost candidates are preferred, so that the plan does not depend on
/// which thread finished first.
fn tie_key(c: &Controls) -> Vec<f64> {
    c.timing().into_iter().chain(c.rates_kg_s.iter().copied()).collect()
}

fn better(a: &Assessment, ca: &Controls, b: &Assessment, cb: &Controls) -> bool {
    match a.cost().total_cmp(&b.cost()) {
        std::cmp::Ordering::Less => true,
        std::cmp::Ordering::Greater => false,
        std::cmp::Ordering::Equal => {
            tie_key(ca).iter().zip(tie_key(cb)).map(|(x, y)| x.total_cmp(&y)).find(|o| o.is_ne())
                == Some(std::cmp::Ordering::Less)
        }
    }
}

/// The planner's shared state.
struct Planner<'a> {
    mission: &'a Mission,
    settings: PlannerSettings,
    budget: Budget,
    /// The mission's flight set-up with the planning time limit
    /// ([`PlannerSettings::flight_time_factor`]).
    setup: FlightSetup,
    plane: LocalPlane,
    /// Flights simulated (reported every 10).
    simulations: Counter<'a>,
    best: Mutex<Option<(Controls, Assessment)>>,
    /// The rate search of every timing tried (the plan reports its own timing's).
    searches: Mutex<Vec<([f64; 3], RateSearch)>>,
    /// Set when the plan is not wanted any more (the ascent alone leaves the airspace).
    stop: &'a AtomicBool,
    /// The flight under way the plan starts from (`None`: from launch).
    resume: Option<&'a Resume>,
}

/// `strategy` flown on `setup`, from launch or from the flight under way.
fn fly(
    resume: Option<&Resume>,
    setup: &FlightSetup,
    strategy: &Strategy,
    opts: &SimOptions,
) -> Result<Flight, ZpbError> {
    match resume {
        None => Ok(simulate(setup, strategy, opts)?),
        Some(r) => r.fly(setup, strategy, opts),
    }
}

impl Planner<'_> {
    fn evaluate(&self, controls: &Controls) -> Result<Assessment, ZpbError> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(ZpbError::Plan { mission: self.mission.path.clone(), source: PlanError::Stopped });
        }
        let strategy = controls.strategy(self.mission);
        let setup = &self.setup;
        let opts = SimOptions { stop_climb_after_drop_m: Some(self.settings.climb_stop_m), ..SimOptions::default() };
        let flight = fly(self.resume, setup, &strategy, &opts)?;
        let summary = Summary::new(setup, &flight)?;
        let a = assess(self.mission, &flight, summary);
        let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
        if best.as_ref().is_none_or(|(cb, b)| better(&a, controls, b, cb)) {
            *best = Some((controls.clone(), a.clone()));
        }
        let cost = best.as_ref().map_or(f64::NAN, |(_, b)| b.cost());
        drop(best);
        self.simulations.tick(|| format!("flights simulated, best cost {cost:.3}"));
        Ok(a)
    }

    fn controls(&self, timing: [f64; 3], rates: Vec<f64>) -> Controls {
        let close = match self.mission.decisions.valve_close {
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

    /// The budget checkpoint: between rounds of flights, so that the count is the same on any
    /// number of threads.
    fn within_budget(&self) -> Result<(), ZpbError> {
        self.budget.check(self.simulations.count())
    }

    /// [`Self::optimise_rates`], remembering its search.
    fn rates_for(&self, timing: [f64; 3]) -> Result<Assessment, ZpbError> {
        self.within_budget()?;
        let (_, a, search) = self.optimise_rates(timing)?;
        self.searches.lock().unwrap_or_else(|e| e.into_inner()).push((timing, search));
        Ok(a)
    }

    /// Best rates for a timing: the soft start brackets the re-ascent threshold, then convex steps
    /// sized to the landing-side window below it.
    fn optimise_rates(&self, timing: [f64; 3]) -> Result<(Controls, Assessment, RateSearch), ZpbError> {
        let decisions = self.mission.decisions.ballast_rate.rates();
        let lower: Vec<f64> = decisions.iter().map(|d| d.bounds()[0]).collect();
        let upper: Vec<f64> = decisions.iter().map(|d| d.bounds()[1]).collect();
        let free: Vec<usize> = (0..decisions.len()).filter(|&i| decisions[i].is_free()).collect();
        let span_kg_s = free.iter().map(|&i| upper[i] - lower[i]).fold(0.0, f64::max);
        let at = |s: f64| -> Vec<f64> { lower.iter().zip(&upper).map(|(l, u)| l + s * (u - l)).collect() };
        let eval = |rates: &[f64]| self.evaluate(&self.controls(timing, rates.to_vec()));
        let start = self.soft_start(&at, &eval, span_kg_s)?;
        let (mut rates, mut cur) = (at(start.best_s), start.best.clone());
        // The difference step and the first trust region come from the window, not from the bounds:
        // near the threshold the landing speed changes by metres per second within a thousandth of
        // a kg/s (issue 10: Mission A's feasible window is 0.0009 kg/s wide).
        let window_kg_s = start.window_s * span_kg_s;
        let step_kg_s = (FD_WINDOW_FRACTION * window_kg_s)
            .clamp(self.settings.difference_step_min_kg_s, self.settings.difference_step_max_kg_s);
        let mut search = RateSearch {
            reascent_threshold_kg_s: start.threshold_s.map(at),
            window_kg_s,
            difference_step_kg_s: step_kg_s,
            steps_accepted: 0,
        };
        let w = &self.mission.objective;
        let convex_airspace = self.mission.airspace().convex_form(&self.plane);
        let mut trust = window_kg_s.clamp(4.0 * step_kg_s, 0.5);
        for _ in 0..self.settings.max_rate_steps {
            if free.is_empty() || trust < 0.5 * step_kg_s {
                break;
            }
            self.within_budget()?;
            let grads = self.differences(&free, &rates, &cur, [&lower, &upper], step_kg_s, &eval)?;
            let m = rates.len();
            let (mut g_l, mut g_b) = (vec![0.0; m], vec![0.0; m]);
            let mut jac = [vec![0.0; m], vec![0.0; m]];
            for (&i, g) in free.iter().zip(grads) {
                [g_l[i], g_b[i], jac[0][i], jac[1][i]] = g;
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
                ballast_carried_kg: self.mission.requirements.ballast_kg,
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
            if delta.iter().all(|d| d.abs() < 1e-7) {
                break;
            }
            // The full step and the half step, flown side by side; the better one is kept if it
            // lowers the re-simulated cost.
            let tries: Vec<Result<(Vec<f64>, Assessment), ZpbError>> = [1.0, 0.5]
                .par_iter()
                .map(|&f| {
                    let k: Vec<f64> = rates.iter().zip(&delta).map(|(k, d)| (k + f * d).clamp(0.0, 50.0)).collect();
                    eval(&k).map(|a| (k, a))
                })
                .collect();
            let mut accepted = None;
            for (n, t) in tries.into_iter().enumerate() {
                let (k, a) = t?;
                if a.cost() < accepted.as_ref().map_or(cur.cost(), |(_, _, b): &(usize, Vec<f64>, Assessment)| b.cost())
                {
                    accepted = Some((n, k, a));
                }
            }
            match accepted {
                Some((n, k, a)) => {
                    rates = k;
                    cur = a;
                    search.steps_accepted += 1;
                    trust = if n == 0 { (trust * 2.0).min(0.5) } else { trust * 0.5 };
                }
                None => trust *= 0.25,
            }
        }
        Ok((self.controls(timing, rates), cur, search))
    }

    /// The soft start: rates = lower + s (upper − lower) on one common scale s ∈ [0, 1] (fixed
    /// rates stay fixed). Brackets the lowest s that climbs back after the drop by trisection —
    /// two flights per round, flown in parallel, the same rounds on any number of threads — until
    /// the bracket is [`PlannerSettings::threshold_resolution_kg_s`] wide, and keeps the best landing
    /// seen.
    fn soft_start(
        &self,
        at: &(dyn Fn(f64) -> Vec<f64> + Sync),
        eval: &(dyn Fn(&[f64]) -> Result<Assessment, ZpbError> + Sync),
        span_kg_s: f64,
    ) -> Result<SoftStart, ZpbError> {
        let pair = |a: f64, b: f64| -> Result<[Assessment; 2], ZpbError> {
            let (x, y) = rayon::join(|| eval(&at(a)), || eval(&at(b)));
            Ok([x?, y?])
        };
        // Nothing free (or no room): the rates as they are.
        if span_kg_s <= 0.0 {
            let a = eval(&at(0.0))?;
            return Ok(SoftStart { best_s: 0.0, best: a, threshold_s: None, window_s: 0.0 });
        }
        let [bottom, top] = pair(0.0, 1.0)?;
        let mut landing: Vec<(f64, Assessment)> = vec![(0.0, bottom)];
        let mut threshold_s = None;
        if climbs(&top) {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..self.settings.max_soft_start_rounds {
                if (hi - lo) * span_kg_s <= self.settings.threshold_resolution_kg_s {
                    break;
                }
                self.within_budget()?;
                let (s1, s2) = (lo + (hi - lo) / 3.0, lo + 2.0 * (hi - lo) / 3.0);
                let [a1, a2] = pair(s1, s2)?;
                // Below the lowest climbing point only (conservative if re-ascent is not monotone).
                if climbs(&a1) {
                    hi = s1;
                } else if climbs(&a2) {
                    (lo, hi) = (s1, s2);
                    landing.push((s1, a1));
                } else {
                    lo = s2;
                    landing.push((s1, a1));
                    landing.push((s2, a2));
                }
            }
            threshold_s = Some(hi);
        } else {
            landing.push((1.0, top));
        }
        let edge = threshold_s.unwrap_or(1.0);
        // The landing-side window: from the highest landing that misses the landing-speed limit up
        // to the threshold (an over-estimate by at most the bracket in which that landing was flown).
        let limit = self.mission.requirements.max_landing_speed_m_s;
        let hard = landing.iter().filter(|(_, a)| a.landing_speed_m_s > limit).map(|(s, _)| *s).fold(0.0, f64::max);
        let (best_s, best) = landing
            .into_iter()
            .reduce(|b, c| if c.1.cost() < b.1.cost() { c } else { b })
            .expect("the bottom of the scale was flown");
        Ok(SoftStart { best_s, best, threshold_s, window_s: edge - hard })
    }

    /// Per free rate: the derivatives of landing speed, ballast used and end point (east, north),
    /// by second-order one-sided differences at h and 2h on the landing side (downwards unless
    /// the lower bound is in the way), all flown in parallel. A side that climbs back falls back to
    /// the first-order difference on the point that lands, or to zero.
    fn differences(
        &self,
        free: &[usize],
        rates: &[f64],
        cur: &Assessment,
        [lower, upper]: [&[f64]; 2],
        step_kg_s: f64,
        eval: &(dyn Fn(&[f64]) -> Result<Assessment, ZpbError> + Sync),
    ) -> Result<Vec<[f64; 4]>, ZpbError> {
        let points: Vec<(usize, f64)> = free
            .iter()
            .flat_map(|&i| {
                let h = if rates[i] - 2.0 * step_kg_s >= lower[i] || rates[i] + 2.0 * step_kg_s > upper[i] {
                    -step_kg_s
                } else {
                    step_kg_s
                };
                [(i, h), (i, 2.0 * h)]
            })
            .collect();
        let flown: Vec<Result<Assessment, ZpbError>> = points
            .par_iter()
            .map(|&(i, h)| {
                let mut k = rates.to_vec();
                k[i] += h;
                eval(&k)
            })
            .collect();
        let values = |a: &Assessment| [a.landing_speed_m_s, a.ballast_used_kg, a.end_point_km[0], a.end_point_km[1]];
        let f0 = values(cur);
        let mut out = Vec::with_capacity(free.len());
        let mut it = points.iter().zip(flown);
        while let (Some((&(_, h), a1)), Some((_, a2))) = (it.next(), it.next()) {
            let (a1, a2) = (a1?, a2?);
            let (f1, f2) = (values(&a1), values(&a2));
            out.push(std::array::from_fn(|j| match (climbs(&a1), climbs(&a2)) {
                (false, false) => (-3.0 * f0[j] + 4.0 * f1[j] - f2[j]) / (2.0 * h),
                (false, true) => (f1[j] - f0[j]) / h,
                (true, false) => (f2[j] - f0[j]) / (2.0 * h),
                (true, true) => 0.0,
            }));
        }
        Ok(out)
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

    /// The best rates' cost at timing x; outside [0, 1] the clamped point's cost plus a distance
    /// penalty (bounds in the cost).
    fn cost(&self, x: &[f64]) -> Result<f64, ZpbError> {
        let outside: f64 = x.iter().map(|v| (v - v.clamp(0.0, 1.0)).abs()).sum();
        Ok(self.planner.rates_for(self.timing(x))?.cost() + 1e5 * outside)
    }
}

/// Why the planner stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Termination {
    /// No timing decision is free: only the rates were optimised.
    RatesOnly,
    /// Nelder–Mead's simplex shrank below its tolerance.
    Converged,
    /// Nelder–Mead used all its iterations.
    MaxIterations,
    /// The settings' evaluation limit was reached: the best plan so far.
    EvaluationLimit,
    /// The settings' time limit passed: the best plan so far.
    TimeLimit,
    /// Nelder–Mead stopped for another reason (argmin's words).
    Other(String),
    /// Nothing was optimised: the flight leaves the airspace before any decision can act (before the
    /// earliest valve opening), at `time_s` after launch.
    AscentLeavesAirspace { time_s: f64, clearance_km: f64 },
}

impl From<Limit> for Termination {
    fn from(limit: Limit) -> Self {
        match limit {
            Limit::Evaluations => Termination::EvaluationLimit,
            Limit::Time => Termination::TimeLimit,
        }
    }
}

/// The planner's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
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
    /// The re-ascent threshold, window and difference step found at the plan's timing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_search: Option<RateSearch>,
    /// What the plan rests on (`{code, message, count}`), printed on stderr by `zpb plan`: the
    /// scenario's and the planned flight's (a robust plan's: its validation's, aggregated per code
    /// over the runs).
    pub warnings: Vec<Warning>,
}

/// A plan's summary with the mission scenario's warnings first, as `zpb simulate` gives them.
pub fn with_scenario_warnings(mission: &Mission, mut summary: Summary) -> Summary {
    summary.warnings.splice(0..0, mission.scenario.warnings().iter().cloned());
    summary
}

/// The uncontrollable part of the flight: until the earliest valve opening (float reached + the
/// lowest `valve_open_after_float_s`) every decision's flight is the uncontrolled one. If that part
/// already leaves the airspace, no plan can meet it: the answer, found with one flight. That flight
/// is first flown only to the planning time limit `planning_limit_s` (its samples up to there are
/// those of the full flight: only the last step is cut), and in full only when the earliest opening
/// lies beyond it, or the airspace is left and the answer needs the whole flight.
fn ascent_leaves_airspace(mission: &Mission, planning_limit_s: f64) -> Result<Option<PlanResult>, ZpbError> {
    let full_setup = &mission.scenario.setup;
    let mut setup = full_setup.clone();
    setup.time_limit_s = setup.time_limit_s.min(planning_limit_s);
    let earliest_of = |f: &Flight| {
        f.float_reached_s.map_or(f.final_time_s, |t| t + mission.decisions.valve_open_after_float_s.bounds()[0])
    };
    let mut free = simulate(&setup, &Strategy::None {}, &SimOptions::default())?;
    let cut = |f: &Flight| f.outcome == FlightOutcome::TimeLimit && f.final_time_s < full_setup.time_limit_s;
    if cut(&free) && earliest_of(&free) >= free.final_time_s {
        free = simulate(full_setup, &Strategy::None {}, &SimOptions::default())?;
    }
    let earliest = earliest_of(&free);
    let exit = free.samples.iter().filter(|s| s.t_s <= earliest).find_map(|s| {
        let (lat, lon) = (s.state.latitude_deg(), s.state.longitude_deg());
        if mission.airspace().clearance_bounds_km(lat, lon).0 >= 0.0 {
            return None; // surely inside: no geodesic needed
        }
        let c = mission.airspace().clearance_km(lat, lon);
        (c < 0.0).then_some((s.t_s, c))
    });
    let Some((time_s, clearance_km)) = exit else { return Ok(None) };
    if cut(&free) {
        free = simulate(full_setup, &Strategy::None {}, &SimOptions::default())?;
    }
    let setup = full_setup;
    let summary = with_scenario_warnings(mission, Summary::new(setup, &free)?);
    let a = assess(mission, &free, summary);
    Ok(Some(PlanResult {
        mission: mission.name().to_string(),
        strategy: Strategy::None {},
        warnings: a.summary.warnings.clone(),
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
        rate_search: None,
    }))
}

/// Plans several missions side by side (each one's own flights in parallel as well, so that a
/// core that waits at the end of a pair in one mission works on another): the same plans as
/// [`plan`] one after the other, in the order given.
///
/// ```
/// let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies");
/// let missions = [zpb::Mission::from_path(format!("{dir}/mission-a.json"))?, zpb::Mission::from_path(format!("{dir}/mission-c.json"))?];
/// let plans = zpb::plan_each(&missions, &zpb::Quiet)?;
/// assert_eq!(plans[1], zpb::plan(&missions[1], &zpb::Quiet)?);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn plan_each(missions: &[Mission], progress: &dyn Observer) -> Result<Vec<PlanResult>, ZpbError> {
    missions.par_iter().map(|m| plan(m, progress)).collect()
}

/// Plans a mission's open-loop decisions (valve timing, drop altitude, ballast rates) with its
/// settings ([`Mission::planner_settings`]), reporting the flights simulated to `progress`.
///
/// ```
/// let mission = zpb::Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json"))?;
/// let plan = zpb::plan(&mission, &zpb::Quiet)?;
/// // Mission A's requirement: touch down under 1 m/s (only the ballast rate is free).
/// assert!(plan.feasible && plan.summary.landing_speed_m_s.unwrap() < 1.0);
/// assert_eq!(plan.termination, zpb::Termination::RatesOnly);
/// // With an evaluation limit the planner returns its best plan so far.
/// let quick = mission.with_planner_settings(zpb::PlannerSettings::builder().max_evaluations(4).build()?)?;
/// assert_eq!(zpb::plan(&quick, &zpb::Quiet)?.termination, zpb::Termination::EvaluationLimit);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn plan(mission: &Mission, progress: &dyn Observer) -> Result<PlanResult, ZpbError> {
    with_settings(mission, |settings| plan_on_this_pool(mission, settings, progress))
}

fn plan_on_this_pool(
    mission: &Mission,
    settings: &PlannerSettings,
    progress: &dyn Observer,
) -> Result<PlanResult, ZpbError> {
    let planning_limit_s = settings.flight_time_factor * mission.requirements.max_flight_time_s;
    // The ascent check and the planning side by side (the check is one flight the planning need not
    // wait for); when the ascent already leaves the airspace, the planning is stopped and its
    // answer dropped.
    let leaves = AtomicBool::new(false);
    let (ascent, planned) = rayon::join(
        || {
            let a = ascent_leaves_airspace(mission, planning_limit_s);
            if matches!(a, Ok(Some(_))) {
                leaves.store(true, Ordering::Relaxed);
            }
            a
        },
        || optimise(mission, settings, planning_limit_s, &leaves, None, progress),
    );
    match ascent? {
        Some(answer) => Ok(answer),
        None => planned,
    }
}

/// Plans `mission`'s decisions for a flight under way (`zpb track --mission`): every candidate flies
/// from `resume`'s current state on the mission's scenario (the fitted model), and is judged as the
/// whole flight, the part flown so far included. The decisions that have passed are the mission's
/// fixed ones (the caller fixes them as flown).
pub(crate) fn plan_from(mission: &Mission, resume: &Resume, progress: &dyn Observer) -> Result<PlanResult, ZpbError> {
    with_settings(mission, |settings| {
        let planning_limit_s = settings.flight_time_factor * mission.requirements.max_flight_time_s;
        optimise(mission, settings, planning_limit_s, &AtomicBool::new(false), Some(resume), progress)
    })
}

/// The planning proper (see [`plan`]); gives up with an error as soon as `stop` is set.
fn optimise(
    mission: &Mission,
    settings: &PlannerSettings,
    planning_limit_s: f64,
    stop: &AtomicBool,
    resume: Option<&Resume>,
    progress: &dyn Observer,
) -> Result<PlanResult, ZpbError> {
    let fail = |source| ZpbError::Plan { mission: mission.path.clone(), source };
    let (olat, olon) = mission.drift_origin_deg();
    let mut setup = mission.scenario.setup.clone();
    setup.time_limit_s = setup.time_limit_s.min(planning_limit_s);
    let planner = Planner {
        mission,
        settings: *settings,
        budget: Budget::new(settings, &mission.path),
        setup,
        plane: LocalPlane::new(olat, olon),
        simulations: Counter::new(progress, "plan", None, 10),
        best: Mutex::new(None),
        searches: Mutex::new(Vec::new()),
        stop,
        resume,
    };
    let dec = timing_decisions(mission);
    let free: Vec<usize> = (0..3).filter(|&i| dec[i].is_free()).collect();
    let (mut iterations, mut termination) = (0, Termination::RatesOnly);
    if free.is_empty() {
        if let Err(e) = planner.rates_for([mid(&dec[0]), mid(&dec[1]), mid(&dec[2])]) {
            termination = limit_of(&e).ok_or(e)?.into();
        }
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
        (iterations, termination) = nelder_mead::minimise(
            &|x| cost.cost(x),
            simplex,
            settings.max_iterations,
            settings.simplex_tolerance,
            &mission.path,
        )?;
    }
    let evaluations = planner.simulations.count();
    drop(planner.simulations);
    let best = planner.best.into_inner().unwrap_or_else(|e| e.into_inner());
    let (controls, short) = best.ok_or_else(|| fail(PlanError::NothingFlown))?;
    // The plan's flight in full (the same flight when it ended before the planning time limit and
    // was not stopped for climbing back).
    let a = if short.summary.flight_time_s < planner.setup.time_limit_s
        && short.summary.outcome != FlightOutcome::ClimbedBack
    {
        short
    } else {
        let setup = &mission.scenario.setup;
        let flight = fly(resume, setup, &controls.strategy(mission), &SimOptions::default())?;
        assess(mission, &flight, Summary::new(setup, &flight)?)
    };
    let timing = controls.timing();
    let rate_search = planner
        .searches
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .find(|(t, _)| *t == timing)
        .map(|(_, s)| s);
    // The scenario's warnings first, then the planned flight's: the list `zpb plan` prints.
    let warnings = with_scenario_warnings(mission, a.summary.clone()).warnings;
    Ok(PlanResult {
        mission: mission.name().to_string(),
        strategy: controls.strategy(mission),
        warnings,
        binding: a
            .binding()
            .iter()
            .map(|r| format!("{} (limit {}, value {:.3}, margin {:.3})", r.kind.as_str(), r.limit, r.value, r.margin))
            .collect(),
        feasible: a.feasible,
        objective: a.objective,
        requirements: a.requirements,
        summary: with_scenario_warnings(mission, a.summary),
        iterations,
        evaluations,
        termination,
        rate_search,
    })
}
