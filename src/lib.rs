//! zpb — flight prediction and recovery planning for high-altitude zero-pressure balloons.
//!
//! The physical model is `docs/MODEL.md` (Tang et al., Aerospace 2022, 9, 622, with repairs). What a
//! user needs is at the crate root:
//!
//! - **Inputs**, validated once and then trusted: [`Scenario`] (balloon, load, launch, weather,
//!   limits), [`Strategy`] (valve and ballast commands, or a [`ClosedLoop`] controller),
//!   [`Mission`] (a scenario, requirements, free decisions, [`Dispersions`], [`PlannerSettings`]).
//!   Each is read from a file (`from_path`), JSON text (`from_json`) or a `serde_json::Value`
//!   (`from_value`); a scenario is changed through methods that validate again
//!   ([`Scenario::with_helium_mass`], …) and written back by [`Scenario::to_json`].
//! - **One flight**: [`fly`] (the [`Flight`] and its [`Summary`]), [`simulate`], [`trajectory`]
//!   (the rows of `trajectory.csv`), [`fly_with`] for other numerical [`SimOptions`].
//! - **Planning**: [`plan`] (open loop: [`PlanResult`]), [`plan_robust`] (closed loop, validated
//!   out of sample: [`RobustPlan`]), [`ballast_rate`], [`calibrate_valve`].
//! - **Many flights**: [`monte_carlo()`] (a [`Report`]), [`dispersed_run`] (one run's inputs, which
//!   replay it), the briefing tables [`ballast_table`], [`launch_time_table`], [`helium_table`],
//!   [`launch_window`], and [`weather_profile`] of a sounding or GRIB2 file.
//! - **Kinematic profiles** (tawhiri's standard and float profiles, `zpb serve`'s API):
//!   [`predict_profile`]; a chosen strategy judged against a mission: [`fly_mission`].
//! - **Errors and warnings**: [`ZpbError`], whose sources are the typed errors of [`error`];
//!   [`ZpbError::chain`] is the whole message. Every output's machine-readable warnings are
//!   [`Warning`]s. Long work reports to an [`Observer`] ([`Quiet`]).
//!
//! Inside, the folders are layers, each importing only the ones before it (`tests/architecture.rs`
//! checks it): environment (time, atmosphere, Earth, Sun, wind, weather, terrain, airspace; nothing
//! of the balloon), balloon (pure physics), control (strategies and the controller), sim (the
//! state, the model, the integrator, one flight), config (input files and their validation, the
//! lists of options), planner, analysis (Monte Carlo, sweeps, weather profiles, timing, kinematic
//! profiles), output,
//! reproduce; beside them `paper` (the published numbers, each once), `numerics` (tabulated power
//! laws), `objects` (input structs read from JSON objects only, never from arrays), `progress` and
//! `warning`.
//! They are private to the crate; the CLI (the `zpb-cli` crate, `cli/`) uses the root and the
//! modules [`output`] (its writers and texts), [`lists`] (the options' lists and ranges),
//! [`reproduce`], [`fetch`], [`ensemble`] (GRIB2 members written for tests and examples) and
//! [`bench`](mod@bench).
//!
//! Cargo features (all off by default, so that an embedder gets the physics without the writers):
//! `output` (SVG plots, KML/GeoJSON, map pages, tables and text), `reproduce` (regenerates results/),
//! `fetch` (`zpb weather fetch` over HTTP(S)).
//!
//! ```
//! use zpb::{fly, FlightOutcome, Scenario, Strategy};
//!
//! // The paper's Table 1 balloon, uncontrolled.
//! let scenario = Scenario::embedded_default();
//! let (_flight, summary) = fly(&scenario, &Strategy::none())?;
//! assert_eq!(summary.outcome, FlightOutcome::Landed);
//! // Float near 20 km (paper: 20 200.9 m maximum altitude).
//! assert!((summary.max_altitude_m - 20_200.0).abs() < 300.0);
//! # Ok::<(), zpb::ZpbError>(())
//! ```
// Every type a public item reaches is nameable from the crate root or a public module.
#![warn(unnameable_types)]

pub(crate) mod analysis;
pub(crate) mod balloon;
pub(crate) mod config;
pub(crate) mod control;
pub(crate) mod environment;
pub mod error;
pub(crate) mod numerics;
mod objects;
#[cfg(feature = "output")]
pub mod output;
pub(crate) mod paper;
pub(crate) mod planner;
pub(crate) mod progress;
#[cfg(feature = "reproduce")]
pub mod reproduce;
pub(crate) mod sim;
#[cfg(test)]
mod tests;
pub(crate) mod warning;

// Inputs: validated once, then trusted.
pub use balloon::form::{AlbedoArea, ConvectionArea, DragArea, DragLaw, ModelForm, SkyConstant, WallGain};
pub use config::dispersions::{Dispersions, Fault, Faults, Jam, LeadError, ModelVariant, WindDispersion};
pub use config::mission::{BallastRate, Decision, Decisions, LandingSurfaceRule, Mission, Requirements, ValveClose};
pub use config::planner_settings::{Limit, PlannerSettings, PlannerSettingsBuilder};
pub use config::scenario::{Scenario, EMBEDDED_PAPER_TABLE1};
pub use control::strategy::{
    Actuators, BallastAction, BallastLaw, ClosedLoop, DescentStart, Estimator, Kalman, Predictive, Sensing, Strategy,
    TerminationRule, Trigger, ValveAction, ValveRule,
};
pub use environment::airspace::{Airspace, AirspaceFile, LocalPlane};
pub use environment::ground::{GroundHeight, GroundSource};
pub use environment::surface::Surface;
pub use environment::time::UtcInstant;
pub use paper::{PaperMission, Table2Row};

// One flight.
pub use control::controller::Action;
pub use sim::flight::{EventKind, EventRecord, Flight, FlightOutcome, Sample, SimOptions};
pub use sim::model::Modes;
pub use sim::state::FlightState;
pub use sim::summary::{CutDown, Inputs, Summary, SUMMARY_SCHEMA_VERSION, ZPB_VERSION};
pub use sim::trajectory::TrajectoryRow;

// Planning.
pub use analysis::robust::{
    plan as plan_robust, plan_and_report as plan_robust_with_report, ConvexSteps, RobustPlan, SampleMargin, Validation,
};
pub use planner::assess::{Requirement, RequirementKind};
pub use planner::ballast_rate::{softest_rate as ballast_rate, BallastRateAnswer};
pub use planner::calibrate::{valve_diameter_for_rate as calibrate_valve, ValveCalibration, CALIBRATION_MISSION};
pub use planner::chance::{ChanceReport, ChanceResult};
pub use planner::optimize::{plan, plan_each, PlanResult, RateSearch, Termination};

// Studies of many flights.
pub use analysis::montecarlo::{
    dispersed_run, run as monte_carlo, Cluster, ClusterKind, DispersedRun, Ellipse, Footprint, MemberLanding,
    MemberStats, Percentiles, Report, RunResult, VariantStats,
};
pub use analysis::sweeps::{
    ballast as ballast_table, helium as helium_table, launch_time as launch_time_table, launch_window, Cell, SweepCase,
    SweepLanding, Table,
};
pub use analysis::track::{
    track, DecisionState, Fit, FittedParameter, PlanStatus, PlannedDecision, PlannedLanding, TelemetryUse,
    TrackFootprint, TrackOptions, TrackPlan, TrackPrediction, TrackReport, Tracked, WindBand,
};
pub use analysis::weather::{profile as weather_profile, Profile, ProfileRow};
pub use config::telemetry::{RejectedRow, RowProblem, Telemetry, TelemetryFormat, TelemetryPoint};
pub use error::ZpbError;
pub use progress::{Observer, Quiet};
pub use warning::{Warning, WarningCode};

// Kinematic profiles (`zpb serve`'s tawhiri API) and a chosen strategy judged against a mission.
pub use analysis::kinematic::{
    dataset_time, descent_speed_m_s, predict as predict_profile, KinematicError, Launch, Prediction,
    Profile as KinematicProfile, ProfileRequest, ProfileWarning, Stage, StageKind, TrackPoint,
};
pub use planner::assess::{fly_mission, MissionFlight};

/// Flies a scenario under a strategy with the default numerical settings and summarises it; the
/// summary's warnings are the scenario's followed by the flight's.
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let (flight, summary) = zpb::fly(&scenario, &zpb::Strategy::paper(1800.0, 10_000.0, 1.023)?)?;
/// assert_eq!(summary.outcome, zpb::FlightOutcome::Landed);
/// // The paper's Mission A lands softly (Tang et al. 2022, §4.3: under 1 m/s).
/// assert!(summary.landing_speed_m_s.unwrap() < 1.0);
/// assert!(flight.samples.len() > 100);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn fly(scenario: &Scenario, strategy: &Strategy) -> Result<(Flight, Summary), ZpbError> {
    fly_with(scenario, strategy, &SimOptions::default())
}

/// Flies a scenario under a strategy with the default numerical settings (the flight alone, without
/// its summary: see [`fly`]).
///
/// ```
/// let flight = zpb::simulate(&zpb::Scenario::embedded_default(), &zpb::Strategy::none())?;
/// assert_eq!(flight.outcome, zpb::FlightOutcome::Landed);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn simulate(scenario: &Scenario, strategy: &Strategy) -> Result<Flight, ZpbError> {
    simulate_with(scenario, strategy, &SimOptions::default())
}

/// [`simulate`] with other numerical settings (a convergence study's tighter tolerances, a finer
/// record of the trajectory).
pub fn simulate_with(scenario: &Scenario, strategy: &Strategy, options: &SimOptions) -> Result<Flight, ZpbError> {
    Ok(sim::flight::simulate(&scenario.setup, strategy, options)?)
}

/// [`fly`] with other numerical settings.
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let coarse = zpb::SimOptions::default().sample_interval_s(60.0);
/// let (flight, summary) = zpb::fly_with(&scenario, &zpb::Strategy::none(), &coarse)?;
/// let (fine, _) = zpb::fly(&scenario, &zpb::Strategy::none())?;
/// // A sample every 60 s instead of every 10 s: a sixth as many, the same flight (the samples are
/// // read off the integrator's dense output).
/// assert!(flight.samples.len() <= fine.samples.len() / 6 + 1);
/// assert_eq!(summary.flight_time_s, fine.final_time_s);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn fly_with(scenario: &Scenario, strategy: &Strategy, options: &SimOptions) -> Result<(Flight, Summary), ZpbError> {
    let flight = simulate_with(scenario, strategy, options)?;
    let mut summary = Summary::new(&scenario.setup, &flight)?;
    summary.warnings.splice(0..0, scenario.warnings().iter().cloned());
    Ok((flight, summary))
}

/// Geodesic distance (m) and initial azimuth (degrees from north) from point 1 to point 2 on the
/// WGS-84 ellipsoid (Karney's algorithm), as the summaries' `range_km` and `azimuth_deg`.
///
/// ```
/// // One degree of longitude on the equator: a π/180 with a = 6 378 137 m, due east.
/// let (d, az) = zpb::geodesic(0.0, 0.0, 0.0, 1.0);
/// assert!((d - 111_319.490_8).abs() < 1e-3 && (az - 90.0).abs() < 1e-9);
/// ```
pub fn geodesic(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> (f64, f64) {
    environment::earth::geodesic_inverse(lat1_deg, lon1_deg, lat2_deg, lon2_deg)
}

/// The trajectory of a flight of `scenario` as rows (every recorded sample and the end point), with
/// the quantities the model computes there: the columns of `trajectory.csv`.
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let (flight, summary) = zpb::fly(&scenario, &zpb::Strategy::none())?;
/// let rows = zpb::trajectory(&scenario, &flight);
/// let top = rows.iter().map(|r| r.altitude_m).fold(f64::MIN, f64::max);
/// assert!((top - summary.max_altitude_m).abs() < 50.0);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn trajectory(scenario: &Scenario, flight: &Flight) -> Vec<TrajectoryRow> {
    sim::trajectory::rows(&scenario.setup, flight)
}

/// Lists and ranges of options (`626,676,726`, `6000:12000:1000`, launch times with a step), read
/// by one parser for every command (see its module documentation).
pub use config::lists;

/// Ensemble members written as GRIB2 files from a GFS file (a crop with its winds shifted): the
/// members of the tests, the benchmarks and `scenarios/ensemble-example.json`
/// (`cargo run --example ensemble_members`). A real ensemble comes from `zpb weather fetch --model gefs`.
pub mod ensemble {
    pub use crate::environment::weather::ensemble::{member_file, MemberRecipe};
}

/// Timing of flights, shared by `zpb bench` and the benchmarks.
pub mod bench {
    pub use crate::analysis::bench::{median, median_time, time_baseline, time_scenario, BenchReport};

    /// Unpacks every member of the scenario's ensemble not unpacked yet, the members in parallel
    /// (a scenario reads and checks every member but unpacks only the one it flies); nothing for a
    /// scenario whose weather is no ensemble.
    pub fn unpack_ensemble(scenario: &crate::Scenario) {
        if let Some(e) = scenario.ensemble() {
            e.members.decode_all();
        }
    }
}

/// Downloading GFS forecasts for a flight (`zpb weather fetch`, feature `fetch`).
#[cfg(feature = "fetch")]
pub mod fetch {
    pub use crate::environment::weather::fetch::{
        fetch, parse_run, DownloadFailure, FetchError, FetchRequest, FetchedFile, GeoBox, NotGrib, Refusal, Resolution,
        TransferError, VerifyError, DEFAULT_DEADLINE_S, GEFS_LEVELS_HPA, GEFS_MEMBERS, GFS_LEVELS_HPA, GFS_VARIABLES,
        MAX_FORECAST_HOUR, NOMADS_FILTER_BASE,
    };
    pub use crate::environment::weather::gfs::OutsideTime;
    // DEM tiles for a flight (`zpb terrain fetch`).
    pub use crate::environment::terrain::tile_name;
    pub use crate::environment::terrain_fetch::{
        fetch_tiles, FetchedTile as FetchedTerrainTile, TerrainRequest, TileStatus, MAX_TILES, SKADI_BASE,
    };

    /// The scenario's `atmosphere` or `wind` object for GFS files `paths` (relative to the scenario
    /// file), e.g. `{"kind": "gfs", "paths": [...], "outside_time": "error"}`.
    pub fn gfs_source(paths: Vec<String>, outside_time: OutsideTime) -> serde_json::Value {
        let mut block = serde_json::to_value(crate::config::scenario_file::GfsSource {
            paths,
            outside_time,
            outside_box: Default::default(),
        })
        .expect("a GFS source is plain data");
        if let Some(object) = block.as_object_mut() {
            object.insert("kind".into(), "gfs".into());
        }
        block
    }

    /// The scenario's `atmosphere` or `wind` object for an ensemble whose members are GRIB2 files
    /// (member number, its paths relative to the scenario file), e.g. `{"kind": "ensemble",
    /// "members": [{"number": 0, "paths": [...]}, ...], "outside_time": "error"}`.
    pub fn ensemble_source(members: Vec<(u32, Vec<String>)>, outside_time: OutsideTime) -> serde_json::Value {
        use crate::config::scenario_file::{EnsembleMemberSource, EnsembleSource};
        let members = members.into_iter().map(|(number, paths)| EnsembleMemberSource { number, paths }).collect();
        let source = EnsembleSource { members, outside_time, outside_box: Default::default(), member: None };
        let mut block = serde_json::to_value(source).expect("an ensemble source is plain data");
        if let Some(object) = block.as_object_mut() {
            object.insert("kind".into(), "ensemble".into());
        }
        block
    }

    /// Reads a JSON input file (at most 16 MiB, as every input file), e.g. a scenario to give a
    /// downloaded forecast.
    pub fn read_json_text(path: &std::path::Path) -> Result<String, crate::ZpbError> {
        crate::config::validate::read_file(path)
    }
}
