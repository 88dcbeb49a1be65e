//! argmin's Nelder–Mead over a cost that may fail, for both planners: the first error is kept and
//! returned after the run (argmin unwraps the costs of its first simplex, so an error returned from
//! the cost function would panic there), and the point that failed gets a cost no other beats.

use crate::error::ZpbError;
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

/// Minimises `cost` from `simplex` (standard deviation tolerance 1e-3, at most `max_iters`
/// iterations); returns the iterations run and why it stopped, or the first error a cost met.
/// `fail` words argmin's own failures.
pub fn minimise(
    cost: &(dyn Fn(&[f64]) -> Result<f64, ZpbError> + Sync),
    simplex: Vec<Vec<f64>>,
    max_iters: u64,
    fail: &dyn Fn(String) -> ZpbError,
) -> Result<(u64, Termination), ZpbError> {
    let solver =
        NelderMead::new(simplex).with_sd_tolerance(1e-3).map_err(|e| fail(format!("optimiser setup failed: {e}")))?;
    let error = Mutex::new(None);
    let res = Executor::new(Guarded { cost, error: &error }, solver)
        .configure(|s| s.max_iters(max_iters))
        .run()
        .map_err(|e| fail(format!("optimiser failed: {e}")))?;
    if let Some(e) = error.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(e);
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

    fn fail(reason: String) -> ZpbError {
        ZpbError::Plan { mission: "test".into(), reason }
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
        let (iterations, termination) = minimise(&cost, simplex, 200, &fail).unwrap();
        assert_eq!(termination, Termination::Converged, "after {iterations} iterations");
        let (c, x) = best.into_inner().unwrap();
        // The tolerance is on the spread of the simplex's costs (1e-3), so the point is within about
        // √1e-3 ≈ 0.03 of the minimum.
        assert!((x[0] - 0.3).abs() < 0.05 && (x[1] + 0.1).abs() < 0.05 && c < 3e-3, "best {x:?} at {c}");
    }

    #[test]
    fn an_error_in_the_first_simplex_is_returned_not_a_panic() {
        // argmin unwraps the first simplex's costs; the error must come back as an error.
        let cost = |x: &[f64]| if x[0] > 0.8 { Err(fail("a flight failed".into())) } else { Ok(x[0] * x[0]) };
        let simplex = vec![vec![0.5], vec![0.85]];
        let e = minimise(&cost, simplex, 50, &fail).unwrap_err();
        assert!(e.to_string().contains("a flight failed"), "{e}");
    }
}
