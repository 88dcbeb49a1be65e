//! The convex step for the ballast rates, solved with Clarabel.
//!
//! With the timing fixed, landing speed L, landing point p (km in the drift plane) and ballast used B
//! are linearised in the rate step Δ around the current rates k (finite differences). The step
//! minimises w_L (L0 + g_L·Δ)² + w_d ‖p0 + J_p Δ‖ + ε (g_B·Δ) + μ‖Δ‖² subject to k + Δ within bounds,
//! ‖Δ‖∞ ≤ trust radius, B0 + g_B·Δ ≤ ballast carried, and the linearised landing point inside the
//! airspace (a second-order cone for a circle, half-planes for a polygon's convex hull). The drift
//! norm is an epigraph variable t with (t, p0 + J_p Δ) in a second-order cone.

use crate::environment::airspace::ConvexAirspace;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// Regularisation of the step, per (kg/s)².
const STEP_REGULARISATION: f64 = 1e-6;

/// The linear model and limits of one rate step.
#[derive(Debug, Clone, PartialEq)]
pub struct RateStep {
    pub rates_kg_s: Vec<f64>,
    pub lower_kg_s: Vec<f64>,
    pub upper_kg_s: Vec<f64>,
    pub trust_kg_s: f64,
    pub landing_speed_m_s: f64,
    pub grad_landing_speed: Vec<f64>,
    pub end_point_km: [f64; 2],
    /// ∂p/∂k: two rows (east, north), one column per rate.
    pub jac_end_point: [Vec<f64>; 2],
    pub ballast_used_kg: f64,
    pub grad_ballast: Vec<f64>,
    pub ballast_carried_kg: f64,
    pub airspace: ConvexAirspace,
    pub landing_speed_weight: f64,
    pub drift_weight_per_km: f64,
    pub ballast_weight_per_kg: f64,
}

/// Why a step could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error("the linearised rate step is infeasible (Clarabel: {0:?}): no rates within bounds and trust region keep the landing inside the airspace with the ballast carried")]
    Infeasible(SolverStatus),
    #[error("Clarabel stopped without a solution ({0:?})")]
    Failed(SolverStatus),
    #[error("Clarabel rejected the problem: {0}")]
    Setup(String),
}

/// The solved step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSolution {
    pub delta_kg_s: Vec<f64>,
    /// True when Clarabel reported `AlmostSolved` (reduced accuracy), which is accepted.
    pub reduced_accuracy: bool,
}

/// A dense nalgebra matrix as Clarabel's compressed-column matrix (structural zeros dropped).
pub(crate) fn csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for c in 0..m.ncols() {
        for (r, &v) in m.column(c).iter().enumerate() {
            if v != 0.0 {
                rows.push(r);
                cols.push(c);
                vals.push(v);
            }
        }
    }
    CscMatrix::new_from_triplets(m.nrows(), m.ncols(), rows, cols, vals)
}

/// Solves the step.
pub fn solve(step: &RateStep) -> Result<StepSolution, StepError> {
    let m = step.rates_kg_s.len();
    let n = m + 1; // x = (Δ, t): the rate step and the drift epigraph
    let g_l = DVector::from_column_slice(&step.grad_landing_speed);
    let g_b = DVector::from_column_slice(&step.grad_ballast);
    let j_p = DMatrix::from_fn(2, m, |r, c| step.jac_end_point[r][c]);
    let p0 = DVector::from_column_slice(&step.end_point_km);

    // Objective ½ xᵀPx + qᵀx.
    let mut p = DMatrix::zeros(n, n);
    p.view_mut((0, 0), (m, m)).copy_from(
        &(&g_l * g_l.transpose() * (2.0 * step.landing_speed_weight)
            + DMatrix::identity(m, m) * (2.0 * STEP_REGULARISATION)),
    );
    let mut q = DVector::zeros(n);
    q.rows_mut(0, m).copy_from(
        &(&g_l * (2.0 * step.landing_speed_weight * step.landing_speed_m_s) + &g_b * step.ballast_weight_per_kg),
    );
    q[m] = step.drift_weight_per_km;

    // Constraints b − A x ∈ K, block by block.
    let mut blocks: Vec<(DMatrix<f64>, DVector<f64>)> = Vec::new();
    // Bounds and trust region: Δ ≤ min(ρ, k_max − k), −Δ ≤ min(ρ, k − k_min).
    let upper = DVector::from_fn(m, |i, _| step.trust_kg_s.min(step.upper_kg_s[i] - step.rates_kg_s[i]).max(0.0));
    let lower = DVector::from_fn(m, |i, _| step.trust_kg_s.min(step.rates_kg_s[i] - step.lower_kg_s[i]).max(0.0));
    let eye = DMatrix::<f64>::identity(m, m);
    blocks.push((eye.clone().insert_column(m, 0.0), upper));
    blocks.push(((-eye).insert_column(m, 0.0), lower));
    // Ballast: g_B·Δ ≤ carried − used.
    let one_row = |coeffs: &DVector<f64>| DMatrix::from_iterator(1, n, coeffs.iter().copied().chain([0.0]));
    blocks.push((one_row(&g_b), DVector::from_element(1, step.ballast_carried_kg - step.ballast_used_kg)));
    // Polygon hull: n·(p0 + J_p Δ) ≤ c.
    if let ConvexAirspace::HalfPlanes(hp) = &step.airspace {
        for (nrm, c) in hp {
            let nv = DVector::from_column_slice(nrm);
            blocks.push((one_row(&(j_p.transpose() * &nv)), DVector::from_element(1, c - nv.dot(&p0))));
        }
    }
    let n_nonneg: usize = blocks.iter().map(|(a, _)| a.nrows()).sum();
    // Drift epigraph (t, p0 + J_p Δ) ∈ SOC(3).
    let mut soc = DMatrix::zeros(3, n);
    soc[(0, m)] = -1.0;
    soc.view_mut((1, 0), (2, m)).copy_from(&(-&j_p));
    blocks.push((soc, DVector::from_vec(vec![0.0, p0[0], p0[1]])));
    let mut cones = vec![SupportedConeT::NonnegativeConeT(n_nonneg), SupportedConeT::SecondOrderConeT(3)];
    // Disc airspace (R, p0 − centre + J_p Δ) ∈ SOC(3).
    if let ConvexAirspace::Disc { center, radius_km } = &step.airspace {
        let mut disc = DMatrix::zeros(3, n);
        disc.view_mut((1, 0), (2, m)).copy_from(&(-&j_p));
        blocks.push((disc, DVector::from_vec(vec![*radius_km, p0[0] - center[0], p0[1] - center[1]])));
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    let rows: usize = blocks.iter().map(|(a, _)| a.nrows()).sum();
    let mut a_all = DMatrix::zeros(rows, n);
    let mut b_all = DVector::zeros(rows);
    let mut r0 = 0;
    for (a, b) in &blocks {
        a_all.view_mut((r0, 0), (a.nrows(), n)).copy_from(a);
        b_all.rows_mut(r0, b.len()).copy_from(b);
        r0 += a.nrows();
    }
    let p_csc = csc(&p.upper_triangle());
    let a_csc = csc(&a_all);
    let (q, b): (Vec<f64>, Vec<f64>) = (q.iter().copied().collect(), b_all.iter().copied().collect());
    let settings =
        DefaultSettingsBuilder::default().verbose(false).build().map_err(|e| StepError::Setup(format!("{e:?}")))?;
    let mut solver =
        DefaultSolver::new(&p_csc, &q, &a_csc, &b, &cones, settings).map_err(|e| StepError::Setup(format!("{e:?}")))?;
    solver.solve();
    let status = solver.solution.status;
    let reduced_accuracy = match status {
        SolverStatus::Solved => false,
        SolverStatus::AlmostSolved => true,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(StepError::Infeasible(status))
        }
        other => return Err(StepError::Failed(other)),
    };
    let delta_kg_s = solver.solution.x[..m].to_vec();
    if delta_kg_s.iter().any(|d| !d.is_finite()) {
        return Err(StepError::Failed(status));
    }
    Ok(StepSolution { delta_kg_s, reduced_accuracy })
}
