//! The robust planner's convex step: a scenario-approach second-order cone program over the sampled
//! dispersions, solved with Clarabel.
//!
//! Around the controller's free parameters x (scaled to [0, 1] between their bounds) each sampled
//! run i that meets every requirement is linearised in the step δ (finite differences over the same
//! samples): touchdown speed v_i + g_i·δ, slowest descent after the drop began m_i + h_i·δ (the
//! margin from climbing back) and ballast used (as a fraction of the ballast carried) b_i + c_i·δ.
//! The step minimises the linearised in-sample score of the robust planner over the samples that
//! succeed now, and requires each of them to keep succeeding in the linear model (the scenario
//! approach, with the samples that fail now discarded):
//!
//! ```text
//!   minimise   w_v mean_i s_i + w_b mean_i (b_i + c_i·δ) + μ‖δ‖²
//!   subject to s_i ≥ 0,  s_i ≥ (v_i + g_i·δ)/v_lim − knee   (the touchdown term, a hinge)
//!              v_i + g_i·δ ≤ v_lim                          (the touchdown limit)
//!              m_i + h_i·δ ≥ m_min                          (no sample slows towards re-ascent)
//!              0 ≤ x + δ ≤ 1,  ‖δ‖₂ ≤ ρ                     (bounds; the trust region, a cone)
//! ```

use crate::planner::subproblem::csc;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// Regularisation of the step, per (scaled unit)².
const STEP_REGULARISATION: f64 = 1e-6;

/// One sampled run, linearised.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSample {
    pub touchdown_m_s: f64,
    pub grad_touchdown: Vec<f64>,
    pub slowest_descent_m_s: f64,
    pub grad_slowest_descent: Vec<f64>,
    pub ballast_fraction: f64,
    pub grad_ballast_fraction: Vec<f64>,
}

/// The linear model of one scenario step.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioStep {
    /// The current scaled parameters, each in [0, 1].
    pub x: Vec<f64>,
    /// Trust radius ρ (Euclidean, scaled units).
    pub trust: f64,
    /// The samples kept (those that meet every requirement at `x`).
    pub samples: Vec<LinearSample>,
    /// Touchdown speed limit v_lim, m/s, and the fraction of it above which the score counts.
    pub touchdown_limit_m_s: f64,
    pub touchdown_knee: f64,
    /// Smallest slowest-descent speed allowed, m/s.
    pub min_slowest_descent_m_s: f64,
    /// Objective weights: per unit of the touchdown hinge, per unit of ballast fraction (means).
    pub touchdown_weight: f64,
    pub ballast_weight: f64,
}

/// Solves the step: δ, or `None` when the linear model has no feasible step (or Clarabel fails),
/// in which case the caller keeps its parameters.
pub fn solve(step: &ScenarioStep) -> Option<Vec<f64>> {
    let k = step.x.len();
    let n_s = step.samples.len();
    if k == 0 || n_s == 0 {
        return None;
    }
    let n = k + n_s; // z = (δ, s)
    let w = 1.0 / n_s as f64;
    let mut p = DMatrix::zeros(n, n);
    p.view_mut((0, 0), (k, k)).copy_from(&(DMatrix::<f64>::identity(k, k) * (2.0 * STEP_REGULARISATION)));
    let mut q = DVector::zeros(n);
    for (i, smp) in step.samples.iter().enumerate() {
        for j in 0..k {
            q[j] += step.ballast_weight * w * smp.grad_ballast_fraction[j];
        }
        q[k + i] = step.touchdown_weight * w;
    }
    // b − A z ∈ K: first the non-negative rows, then the trust cone.
    let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    let v_lim = step.touchdown_limit_m_s;
    for (i, smp) in step.samples.iter().enumerate() {
        let g = |scale: f64| smp.grad_touchdown.iter().enumerate().map(move |(j, &gj)| (j, gj * scale));
        // −s ≤ 0
        rows.push((vec![(k + i, -1.0)], 0.0));
        // g·δ/v_lim − s ≤ knee − v/v_lim
        rows.push((g(1.0 / v_lim).chain([(k + i, -1.0)]).collect(), step.touchdown_knee - smp.touchdown_m_s / v_lim));
        // g·δ ≤ v_lim − v
        rows.push((g(1.0).collect(), v_lim - smp.touchdown_m_s));
        // −h·δ ≤ m − m_min
        rows.push((
            smp.grad_slowest_descent.iter().enumerate().map(|(j, &h)| (j, -h)).collect(),
            smp.slowest_descent_m_s - step.min_slowest_descent_m_s,
        ));
    }
    for j in 0..k {
        rows.push((vec![(j, 1.0)], 1.0 - step.x[j])); // x + δ ≤ 1
        rows.push((vec![(j, -1.0)], step.x[j])); // x + δ ≥ 0
    }
    let n_nonneg = rows.len();
    let mut a = DMatrix::zeros(n_nonneg + 1 + k, n);
    let mut b = DVector::zeros(n_nonneg + 1 + k);
    for (r, (coeffs, rhs)) in rows.iter().enumerate() {
        for &(c, v) in coeffs {
            a[(r, c)] = v;
        }
        b[r] = *rhs;
    }
    // (ρ, δ) ∈ SOC(k + 1).
    b[n_nonneg] = step.trust;
    for j in 0..k {
        a[(n_nonneg + 1 + j, j)] = -1.0;
    }
    let cones = [SupportedConeT::NonnegativeConeT(n_nonneg), SupportedConeT::SecondOrderConeT(k + 1)];
    let settings = DefaultSettingsBuilder::default().verbose(false).build().ok()?;
    let (q, b): (Vec<f64>, Vec<f64>) = (q.iter().copied().collect(), b.iter().copied().collect());
    let mut solver = DefaultSolver::new(&csc(&p.upper_triangle()), &q, &csc(&a), &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        _ => return None,
    }
    let delta = solver.solution.x[..k].to_vec();
    delta.iter().all(|d| d.is_finite()).then_some(delta)
}
