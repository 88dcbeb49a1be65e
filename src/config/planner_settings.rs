//! The planners' settings: tolerances, iteration and evaluation limits, a time limit and the threads,
//! in one struct with documented defaults, validated once (as Clarabel's `DefaultSettings` and
//! argmin's `configure`). A mission file may set the numerical ones in a `planner` block (unknown
//! fields rejected); the time limit and the threads are the caller's (they depend on the machine).

use crate::config::validate::{Interval, Validator};
use crate::error::ZpbError;
use serde::{Deserialize, Serialize};

/// The planners' settings. Build them with [`PlannerSettings::builder`] (validated by
/// [`PlannerSettingsBuilder::build`]) or take the defaults; a mission carries its own
/// ([`crate::Mission::planner_settings`]).
///
/// ```
/// let settings = zpb::PlannerSettings::builder().max_iterations(60).max_evaluations(2000).build()?;
/// assert_eq!(settings.max_iterations, 60);
/// assert_eq!(settings.simplex_tolerance, zpb::PlannerSettings::default().simplex_tolerance);
/// // Out of range: the error names the setting.
/// let e = zpb::PlannerSettings::builder().simplex_tolerance(-1.0).build().unwrap_err();
/// assert_eq!(e.field(), Some("planner.simplex_tolerance"));
/// # Ok::<(), zpb::ZpbError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PlannerSettings {
    /// Nelder–Mead iterations of both planners (the open-loop planner's timing decisions, the robust
    /// planner's controller parameters). Default 40; [1, 10 000].
    pub max_iterations: u64,
    /// Nelder–Mead stops when the standard deviation of its simplex's costs falls below this.
    /// Default 1e-3; (0, 1e3].
    pub simplex_tolerance: f64,
    /// Open loop: Clarabel-solved convex steps over the ballast rates per timing. Default 6; [0, 100].
    pub max_rate_steps: usize,
    /// Open loop: the soft start brackets the re-ascent threshold to this width on the widest free
    /// rate, kg/s (a hundredth of the narrowest feasible window seen: Mission A, 0.0009 kg/s, issue
    /// 10). Default 1e-5; [1e-9, 1].
    pub threshold_resolution_kg_s: f64,
    /// Open loop: trisection rounds of the soft start at most (3⁻¹⁴ of the scale: 1e-6 kg/s on a
    /// 5 kg/s range). Default 14; [1, 60].
    pub max_soft_start_rounds: usize,
    /// Open loop: the finite-difference step of the rates is 1/16 of the landing-side window, kept
    /// in [min, max] kg/s. Defaults 1e-5 (the landing speed then changes by about 1e-2 m/s near the
    /// threshold, far above the integrator's error on it) and 2e-3; each in (0, 1], min ≤ max.
    pub difference_step_min_kg_s: f64,
    pub difference_step_max_kg_s: f64,
    /// The planner's flights stop at this multiple of the mission's flight-time limit (the plan's
    /// own flight is flown again in full). Default 1.5; [1, 100].
    pub flight_time_factor: f64,
    /// The planner's flights stop once they climb this far back after the ballast drop (outcome
    /// `climbed_back`), m: far above the 1 m re-ascent tolerance, so only flights that have failed
    /// are cut. Default 100; [2, 1e5].
    pub climb_stop_m: f64,
    /// Robust planner: scenario-approach convex steps after Nelder–Mead. Default 3; [0, 100].
    pub scenario_steps: usize,
    /// Robust planner: first trust radius of the convex steps (scaled units: fractions of each
    /// parameter's range). Default 0.1; (0, 1].
    pub scenario_trust_radius: f64,
    /// Robust planner: finite-difference step of the convex steps (scaled units). Default 0.02;
    /// (0, 0.5].
    pub scenario_difference_step: f64,
    /// Stop after this many simulated planning flights and return the best plan so far
    /// (termination `evaluation_limit`; the count is checked between rounds of flights, so a plan
    /// may fly a round more, the same on any number of threads). A robust plan's validation Monte
    /// Carlo is flown in full whatever the limit: it decides `feasible`. Default none; at least 1.
    pub max_evaluations: Option<usize>,
    /// Stop after this much wall time and return the best plan so far (termination `time_limit`),
    /// s; checked where `max_evaluations` is, after the first flight. Default none; (0, 30 days].
    /// (A plan cut by the clock depends on the machine: API only, not in mission files.)
    pub time_limit_s: Option<f64>,
    /// Plan on this many threads (default: rayon's global pool, one per core). The plans are the
    /// same on any number. [1, 1024]. (API only, not in mission files.)
    pub threads: Option<usize>,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            max_iterations: 40,
            simplex_tolerance: 1e-3,
            max_rate_steps: 6,
            threshold_resolution_kg_s: 1e-5,
            max_soft_start_rounds: 14,
            difference_step_min_kg_s: 1e-5,
            difference_step_max_kg_s: 2e-3,
            flight_time_factor: 1.5,
            climb_stop_m: 100.0,
            scenario_steps: 3,
            scenario_trust_radius: 0.1,
            scenario_difference_step: 0.02,
            max_evaluations: None,
            time_limit_s: None,
            threads: None,
        }
    }
}

/// A limit of [`PlannerSettings`] that stopped a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Limit {
    /// `max_evaluations` flights were simulated.
    Evaluations,
    /// `time_limit_s` passed.
    Time,
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Limit::Evaluations => "evaluation limit (planner.max_evaluations)",
            Limit::Time => "time limit (planner.time_limit_s)",
        })
    }
}

impl PlannerSettings {
    /// A builder starting from the defaults.
    pub fn builder() -> PlannerSettingsBuilder {
        PlannerSettingsBuilder { settings: Self::default(), source: "planner settings".into() }
    }

    /// Checks every setting against its range; `path` names the source in messages (fields are
    /// named `planner.…`).
    pub(crate) fn validate(&self, path: &str) -> Result<(), ZpbError> {
        let v = Validator { path };
        let count = |field: &str, n: f64, lo: f64, hi: f64| v.range(field, n, Interval::closed(lo, hi), "").map(|_| ());
        count("planner.max_iterations", self.max_iterations as f64, 1.0, 1e4)?;
        v.positive("planner.simplex_tolerance", self.simplex_tolerance, 1e3, "")?;
        count("planner.max_rate_steps", self.max_rate_steps as f64, 0.0, 100.0)?;
        v.range(
            "planner.threshold_resolution_kg_s",
            self.threshold_resolution_kg_s,
            Interval::closed(1e-9, 1.0),
            "kg/s",
        )?;
        count("planner.max_soft_start_rounds", self.max_soft_start_rounds as f64, 1.0, 60.0)?;
        v.positive("planner.difference_step_min_kg_s", self.difference_step_min_kg_s, 1.0, "kg/s")?;
        v.positive("planner.difference_step_max_kg_s", self.difference_step_max_kg_s, 1.0, "kg/s")?;
        if self.difference_step_min_kg_s > self.difference_step_max_kg_s {
            return Err(v.fail(
                "planner.difference_step_min_kg_s",
                self.difference_step_min_kg_s,
                format!("must not exceed planner.difference_step_max_kg_s = {}", self.difference_step_max_kg_s),
            ));
        }
        v.range("planner.flight_time_factor", self.flight_time_factor, Interval::closed(1.0, 100.0), "")?;
        v.range("planner.climb_stop_m", self.climb_stop_m, Interval::closed(2.0, 1e5), "m")?;
        count("planner.scenario_steps", self.scenario_steps as f64, 0.0, 100.0)?;
        v.positive("planner.scenario_trust_radius", self.scenario_trust_radius, 1.0, "")?;
        v.positive("planner.scenario_difference_step", self.scenario_difference_step, 0.5, "")?;
        if let Some(n) = self.max_evaluations {
            count("planner.max_evaluations", n as f64, 1.0, f64::MAX)?;
        }
        if let Some(t) = self.time_limit_s {
            v.positive("planner.time_limit_s", t, 30.0 * 86_400.0, "s")?;
        }
        if let Some(n) = self.threads {
            count("planner.threads", n as f64, 1.0, 1024.0)?;
        }
        Ok(())
    }

    /// The settings a mission file's `planner` block gives (the defaults for the rest).
    pub(crate) fn from_file(file: &PlannerFile) -> Self {
        let d = Self::default();
        Self {
            max_iterations: file.max_iterations.unwrap_or(d.max_iterations),
            simplex_tolerance: file.simplex_tolerance.unwrap_or(d.simplex_tolerance),
            max_rate_steps: file.max_rate_steps.unwrap_or(d.max_rate_steps),
            threshold_resolution_kg_s: file.threshold_resolution_kg_s.unwrap_or(d.threshold_resolution_kg_s),
            max_soft_start_rounds: file.max_soft_start_rounds.unwrap_or(d.max_soft_start_rounds),
            difference_step_min_kg_s: file.difference_step_min_kg_s.unwrap_or(d.difference_step_min_kg_s),
            difference_step_max_kg_s: file.difference_step_max_kg_s.unwrap_or(d.difference_step_max_kg_s),
            flight_time_factor: file.flight_time_factor.unwrap_or(d.flight_time_factor),
            climb_stop_m: file.climb_stop_m.unwrap_or(d.climb_stop_m),
            scenario_steps: file.scenario_steps.unwrap_or(d.scenario_steps),
            scenario_trust_radius: file.scenario_trust_radius.unwrap_or(d.scenario_trust_radius),
            scenario_difference_step: file.scenario_difference_step.unwrap_or(d.scenario_difference_step),
            max_evaluations: file.max_evaluations,
            time_limit_s: None,
            threads: None,
        }
    }
}

/// Builds validated [`PlannerSettings`] from the defaults.
#[derive(Debug, Clone)]
pub struct PlannerSettingsBuilder {
    settings: PlannerSettings,
    source: String,
}

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident: $ty:ty),+ $(,)?) => {
        $(
            $(#[$doc])*
            pub fn $name(mut self, value: $ty) -> Self {
                self.settings.$name = value;
                self
            }
        )+
    };
}

impl PlannerSettingsBuilder {
    /// Starts from `settings` instead of the defaults (e.g. a mission's).
    pub fn from(settings: PlannerSettings) -> Self {
        Self { settings, source: "planner settings".into() }
    }

    setters!(
        /// See [`PlannerSettings::max_iterations`].
        max_iterations: u64,
        /// See [`PlannerSettings::simplex_tolerance`].
        simplex_tolerance: f64,
        /// See [`PlannerSettings::max_rate_steps`].
        max_rate_steps: usize,
        /// See [`PlannerSettings::threshold_resolution_kg_s`].
        threshold_resolution_kg_s: f64,
        /// See [`PlannerSettings::max_soft_start_rounds`].
        max_soft_start_rounds: usize,
        /// See [`PlannerSettings::difference_step_min_kg_s`].
        difference_step_min_kg_s: f64,
        /// See [`PlannerSettings::difference_step_max_kg_s`].
        difference_step_max_kg_s: f64,
        /// See [`PlannerSettings::flight_time_factor`].
        flight_time_factor: f64,
        /// See [`PlannerSettings::climb_stop_m`].
        climb_stop_m: f64,
        /// See [`PlannerSettings::scenario_steps`].
        scenario_steps: usize,
        /// See [`PlannerSettings::scenario_trust_radius`].
        scenario_trust_radius: f64,
        /// See [`PlannerSettings::scenario_difference_step`].
        scenario_difference_step: f64,
    );

    /// See [`PlannerSettings::max_evaluations`].
    pub fn max_evaluations(mut self, flights: usize) -> Self {
        self.settings.max_evaluations = Some(flights);
        self
    }

    /// See [`PlannerSettings::time_limit_s`].
    pub fn time_limit_s(mut self, seconds: f64) -> Self {
        self.settings.time_limit_s = Some(seconds);
        self
    }

    /// See [`PlannerSettings::threads`].
    pub fn threads(mut self, threads: usize) -> Self {
        self.settings.threads = Some(threads);
        self
    }

    /// The settings, each checked against its range (the error names the setting).
    pub fn build(self) -> Result<PlannerSettings, ZpbError> {
        self.settings.validate(&self.source)?;
        Ok(self.settings)
    }
}

/// A mission file's `planner` block: every field optional, the defaults of [`PlannerSettings`]
/// for the rest.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct PlannerFile {
    pub max_iterations: Option<u64>,
    pub simplex_tolerance: Option<f64>,
    pub max_rate_steps: Option<usize>,
    pub threshold_resolution_kg_s: Option<f64>,
    pub max_soft_start_rounds: Option<usize>,
    pub difference_step_min_kg_s: Option<f64>,
    pub difference_step_max_kg_s: Option<f64>,
    pub flight_time_factor: Option<f64>,
    pub climb_stop_m: Option<f64>,
    pub scenario_steps: Option<usize>,
    pub scenario_trust_radius: Option<f64>,
    pub scenario_difference_step: Option<f64>,
    pub max_evaluations: Option<usize>,
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(PlannerFile => "planner");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_every_range_is_checked() {
        PlannerSettings::default().validate("t").unwrap();
        let bad = [
            PlannerSettings::builder().max_iterations(0),
            PlannerSettings::builder().simplex_tolerance(0.0),
            PlannerSettings::builder().threshold_resolution_kg_s(f64::NAN),
            PlannerSettings::builder().difference_step_min_kg_s(0.01),
            PlannerSettings::builder().flight_time_factor(0.5),
            PlannerSettings::builder().scenario_trust_radius(2.0),
            PlannerSettings::builder().max_evaluations(0),
            PlannerSettings::builder().time_limit_s(-1.0),
            PlannerSettings::builder().threads(0),
        ];
        let fields = [
            "planner.max_iterations",
            "planner.simplex_tolerance",
            "planner.threshold_resolution_kg_s",
            "planner.difference_step_min_kg_s",
            "planner.flight_time_factor",
            "planner.scenario_trust_radius",
            "planner.max_evaluations",
            "planner.time_limit_s",
            "planner.threads",
        ];
        for (b, field) in bad.into_iter().zip(fields) {
            let e = b.build().unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
        }
    }

    #[test]
    fn a_planner_block_sets_only_what_it_names() {
        let f: PlannerFile = serde_json::from_str(r#"{"max_iterations": 7, "max_evaluations": 90}"#).unwrap();
        let s = PlannerSettings::from_file(&f);
        assert_eq!((s.max_iterations, s.max_evaluations), (7, Some(90)));
        assert_eq!(PlannerSettings { max_iterations: 40, max_evaluations: None, ..s }, PlannerSettings::default());
        assert!(serde_json::from_str::<PlannerFile>(r#"{"threads": 2}"#).is_err(), "threads are the caller's");
        let e = serde_json::from_str::<PlannerFile>("[7]").unwrap_err().to_string();
        assert!(e.contains("`planner` as an object"), "{e}");
    }
}
