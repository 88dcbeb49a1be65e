//! argmin's Nelder–Mead over a cost that may fail, for both planners: the first error is kept and
//! returned after the run (argmin unwraps the costs of its first simplex, so an error returned from
//! the cost function would panic there), and the point that failed gets a cost no other beats. A
//! planner's limit ([`crate::PlannerSettings::max_evaluations`], `time_limit_s`) reached inside the
//! cost ends the run as its termination, not as an error.

use crate::error::{PlanError, ZpbError};
use crate::planner::budget::limit_of;
use crate::planner::optimize::Termination;
use argmin::core::{CostFunction, Executor, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use std::sync::Mutex;

/// The cost of a point whose evaluation failed (finite, so that the simplex arithmetic stays sane).
const FAILED_COST: f64 = 1e300;

/// A cost function that records its first error instead of returning it.
struct Guarded<'a> {
    cost: &'a (dyn Fn(&[f64]) -> Result<f64, ZpbError> + Sync),
    error: &'a Mutex<Option<ZpbError>>,
}

impl CostFunction for Guarded<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<Self::Output, argmin::core::Error> {
        match (self.cost)(x) {
            Ok(c) => Ok(c),
            Err(e) => {
                self.error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                Ok(FAILED_COST)
            }
        }
    }
}

/// Minimises `cost` from `simplex` (stopping when the standard deviation of the simplex's costs is
/// below `sd_tolerance`, or after `max_iters` iterations); returns the iterations run and why it
/// stopped, or the first error a cost met. `mission` names the plan in argmin's own failures.
pub fn minimise(
    cost: &(dyn Fn(&[f64]) -> Result<f64, ZpbError> + Sync),
    simplex: Vec<Vec<f64>>,
    max_iters: u64,
    sd_tolerance: f64,
    mission: &str,
) -> Result<(u64, Termination), ZpbError> {
    let fail = |source| ZpbError::Plan { mission: mission.to_string(), source };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(sd_tolerance)
        .map_err(|e| fail(PlanError::OptimiserSetup(e.into())))?;
    let error = Mutex::new(None);
    let res = Executor::new(Guarded { cost, error: &error }, solver)
        .configure(|s| s.max_iters(max_iters))
        .run()
        .map_err(|e| fail(PlanError::Optimiser(e.into())))?;
    if let Some(e) = error.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return match limit_of(&e) {
            Some(limit) => Ok((res.state().iter, Termination::from(limit))),
            None => Err(e),
        };
    }
    let termination = match &res.state().termination_status {
        TerminationStatus::Terminated(TerminationReason::MaxItersReached) => Termination::MaxIterations,
        TerminationStatus::Terminated(TerminationReason::SolverConverged) => Termination::Converged,
        other => Termination::Other(format!("{other:?}")),
    };
    Ok((res.state().iter, termination))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fail() -> ZpbError {
        ZpbError::Plan { mission: "test".into(), source: PlanError::NothingFlown }
    }

    #[test]
    fn finds_the_minimum_of_a_quadratic() {
        // (x − 0.3)² + 2 (y + 0.1)²: minimum at (0.3, −0.1) (analytic).
        let best = Mutex::new((f64::INFINITY, vec![]));
        let cost = |x: &[f64]| {
            let c = (x[0] - 0.3).powi(2) + 2.0 * (x[1] + 0.1).powi(2);
            let mut b = best.lock().unwrap();
            if c < b.0 {
                *b = (c, x.to_vec());
            }
            Ok(c)
        };
        let simplex = vec![vec![0.5, 0.5], vec![0.85, 0.5], vec![0.5, 0.85]];
        let (iterations, termination) = minimise(&cost, simplex, 200, 1e-3, "test").unwrap();
        assert_eq!(termination, Termination::Converged, "after {iterations} iterations");
        let (c, x) = best.into_inner().unwrap();
        // The tolerance is on the spread of the simplex's costs (1e-3), so the point is within about
        // √1e-3 ≈ 0.03 of the minimum.
        assert!((x[0] - 0.3).abs() < 0.05 && (x[1] + 0.1).abs() < 0.05 && c < 3e-3, "best {x:?} at {c}");
    }

    #[test]
    fn an_error_in_the_first_simplex_is_returned_not_a_panic() {
        // argmin unwraps the first simplex's costs; the error must come back as an error.
        let cost = |x: &[f64]| if x[0] > 0.8 { Err(fail()) } else { Ok(x[0] * x[0]) };
        let simplex = vec![vec![0.5], vec![0.85]];
        let e = minimise(&cost, simplex, 50, 1e-3, "test").unwrap_err();
        assert!(matches!(e, ZpbError::Plan { source: PlanError::NothingFlown, .. }), "{e}");
    }

    #[test]
    fn a_limit_reached_in_the_cost_is_the_termination() {
        // The third evaluation and every later one hit the budget: the run stops with its limit.
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let cost = |x: &[f64]| {
            if calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= 2 {
                let limit = crate::config::planner_settings::Limit::Evaluations;
                return Err(ZpbError::Plan { mission: "t".into(), source: PlanError::Budget(limit) });
            }
            Ok(x[0] * x[0])
        };
        let (_, termination) = minimise(&cost, vec![vec![0.5], vec![0.85]], 50, 1e-3, "t").unwrap();
        assert_eq!(termination, Termination::EvaluationLimit);
    }
}
