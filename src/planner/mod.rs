//! Planning on top of the simulator: requirements and objective of a flight, the recovery planner
//! (Nelder–Mead outer loop, Clarabel convex steps), the ballast rate for the paper's strategy and the
//! one-time valve calibration, and the robust planner's scenario-approach convex step.

pub mod assess;
pub mod ballast_rate;
pub mod budget;
pub mod calibrate;
pub mod chance;
pub mod nelder_mead;
pub mod optimize;
pub mod scenario_step;
pub mod subproblem;
