//! Monte Carlo dispersion of a planned flight: what spread of landing points, speeds and times to
//! expect when the inputs are uncertain.

pub mod run;
pub mod sample;
pub mod stats;

pub use run::{run, Cluster, ClusterKind, MemberLanding, MemberStats, Report, RunResult, VariantStats};
pub use sample::{dispersed_run, DispersedRun};
pub use stats::{Ellipse, Footprint, Percentiles};
