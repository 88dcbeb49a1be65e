//! The limits a plan works within ([`PlannerSettings::max_evaluations`],
//! [`PlannerSettings::time_limit_s`]), checked at points where every flight started before has
//! finished, so that a plan stopped by its evaluation limit is the same on any number of threads.

use crate::config::mission::Mission;
use crate::config::planner_settings::{Limit, PlannerSettings};
use crate::error::{PlanError, ZpbError};
use std::time::Instant;

/// The evaluation and time limits of one plan, from its start.
pub(crate) struct Budget {
    started: Instant,
    max_evaluations: Option<usize>,
    time_limit_s: Option<f64>,
    mission: String,
}

impl Budget {
    pub(crate) fn new(settings: &PlannerSettings, mission: &str) -> Self {
        Self {
            started: Instant::now(),
            max_evaluations: settings.max_evaluations,
            time_limit_s: settings.time_limit_s,
            mission: mission.to_string(),
        }
    }

    /// An error [`PlanError::Budget`] once `flights` flights use up the evaluation limit or the time
    /// limit has passed (never before the first flight: a plan always has a candidate).
    pub(crate) fn check(&self, flights: usize) -> Result<(), ZpbError> {
        let limit = if flights == 0 {
            return Ok(());
        } else if self.max_evaluations.is_some_and(|n| flights >= n) {
            Limit::Evaluations
        } else if self.time_limit_s.is_some_and(|t| self.started.elapsed().as_secs_f64() >= t) {
            Limit::Time
        } else {
            return Ok(());
        };
        Err(ZpbError::Plan { mission: self.mission.clone(), source: PlanError::Budget(limit) })
    }
}

/// The limit a planner's error reports, if it is one (the planners then return their best plan).
pub(crate) fn limit_of(e: &ZpbError) -> Option<Limit> {
    match e {
        ZpbError::Plan { source: PlanError::Budget(limit), .. } => Some(*limit),
        _ => None,
    }
}

/// Runs `work` with the mission's planner settings: on their number of threads when they give one
/// (a pool of its own), else on rayon's global pool.
pub(crate) fn with_settings<T: Send>(
    mission: &Mission,
    work: impl FnOnce(&PlannerSettings) -> Result<T, ZpbError> + Send,
) -> Result<T, ZpbError> {
    let settings = *mission.planner_settings();
    match settings.threads {
        None => work(&settings),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| ZpbError::Plan { mission: mission.path.clone(), source: PlanError::Threads(e) })?
            .install(|| work(&settings)),
    }
}
