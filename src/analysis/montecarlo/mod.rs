//! Monte Carlo dispersion of a planned flight: what spread of landing points, speeds and times to
//! expect when the inputs are uncertain.

pub mod run;
pub mod sample;
pub mod stats;

pub use run::{
    by_member, clusters, run, run_one, Cluster, ClusterKind, MemberLanding, MemberStats, Report, RunResult,
    VariantStats,
};
pub use sample::{perturbed, perturbed_run, run_inputs, PerturbedRun};
pub use stats::{footprint, percentiles, Ellipse, Footprint, Percentiles};

#[cfg(test)]
mod ensemble_tests;
