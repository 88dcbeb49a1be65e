//! Planning on top of the simulator: the ballast rate for the paper's strategy and the one-time
//! valve calibration.

pub mod airspace;
pub mod assess;
pub mod ballast_rate;
pub mod calibrate;
pub mod mission;
pub mod optimize;
pub mod subproblem;
