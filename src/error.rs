//! The library's errors: each message says what is wrong and what would be accepted.
//!
//! The layers below the input files (environment, balloon, sim, control) have errors of their own
//! and never import this module; [`ZpbError`] is the error of the layers above (config, planner,
//! analysis, output), and keeps a lower layer's error as its [`source`](std::error::Error::source).
//! A message is the chain: `ZpbError`'s own words, then each source's (`{:#}` of `anyhow`, or
//! [`ZpbError::chain`]), e.g. "`m.json`: field `atmosphere.paths` = f120.grib2: cannot read
//! `data/f120.grib2`: No such file or directory (os error 2)".

pub use crate::balloon::form::UnknownChoice;
pub use crate::config::dispersions::UnknownVariant;
pub use crate::config::lists::{DurationError, ListError, ListProblem, TooManyCases};
pub use crate::config::telemetry::{RowProblem, TelemetryError};
pub use crate::environment::airspace::AirspaceError;
pub use crate::environment::surface::TopoJsonError;
pub use crate::environment::terrain::{DemError, DemMiss, OutsideDem, RasterError};
pub use crate::environment::time::TimeParseError;
pub use crate::environment::weather::gfs::{GribError, GribProblem};
pub use crate::environment::weather::grib2::write::MemberError;
pub use crate::environment::weather::grib2::{MessageError, MessageProblem, PackingError};
pub use crate::environment::weather::sounding::{Place, SoundingError, SoundingProblem};
pub use crate::sim::integrator::IntegrationError;
pub use crate::sim::SimError;
use std::error::Error as StdError;
use std::path::PathBuf;

/// An error of zpb's inputs, plans, studies or outputs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ZpbError {
    /// A file could not be read.
    #[error("cannot read `{}`", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An input file is larger than its kind may be (read up to the limit only).
    #[error("`{}` is {size} bytes, more than the {limit} bytes a {what} file may have", .path.display())]
    TooLarge { path: PathBuf, what: &'static str, size: u64, limit: u64 },
    /// An input is not the JSON it should be (`path` names it: a file, or `<JSON text>`).
    #[error("`{path}` is not a valid {what} file")]
    Json {
        path: String,
        what: &'static str,
        #[source]
        source: JsonError,
    },
    /// A field's value breaks a rule (`rule` says which and what is allowed). `path` names the
    /// source: a file, `<JSON text>`, or `command line` for an option.
    #[error("`{path}`: field `{field}` = {value}: {rule}")]
    Invalid { path: String, field: String, value: String, rule: String },
    /// A field names something that cannot be used (a sounding, GRIB2 files, a DEM, an airspace, a
    /// time); the source says why.
    #[error("`{path}`: field `{field}` = {value}")]
    Input {
        path: String,
        field: String,
        value: String,
        #[source]
        source: Box<InputError>,
    },
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A list or range of an option (`--masses`, `--times`, `--hours`) that cannot be read.
    #[error(transparent)]
    List(#[from] crate::config::lists::ListError),
    #[error("planning `{mission}` failed")]
    Plan {
        mission: String,
        #[source]
        source: PlanError,
    },
    /// One run of a Monte Carlo failed (the source says why); the message says how to fly it alone.
    #[error("run {run} of the Monte Carlo (seed {seed}; `--replay {run} --seed {seed}` flies it alone) failed")]
    Run {
        run: u64,
        seed: u64,
        #[source]
        source: Box<ZpbError>,
    },
    /// A calibration against observations that found no answer (`reason` says why).
    #[error("fitting `{what}` failed: {reason}")]
    Fit { what: String, reason: &'static str },
    /// A telemetry file that cannot be used at all (`zpb track`); single bad rows are warnings.
    #[error("telemetry `{path}`")]
    Telemetry {
        path: String,
        #[source]
        source: crate::config::telemetry::TelemetryError,
    },
    #[error("cannot write `{}`", .path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An output folder that is a file.
    #[error("cannot write `{}`: it exists and is not a folder; name a folder for --out", .0.display())]
    NotAFolder(PathBuf),
    /// An output folder another run is writing into (`holder`: the process its lock names).
    #[error("cannot write `{}`: another zpb run{} is writing into this folder (its lock {} exists; remove it if no run is going on)", .dir.display(), .holder.as_ref().map_or(String::new(), |h| format!(" ({h})")), .lock.display())]
    Locked { dir: PathBuf, lock: PathBuf, holder: Option<String> },
    #[cfg(feature = "output")]
    #[error("cannot draw `{path}`")]
    Plot {
        path: String,
        #[source]
        source: DrawError,
    },
}

impl ZpbError {
    /// The whole message: this error's words and every source's, joined by `": "` (what the CLI
    /// prints, and the text to show a user anywhere else, e.g. a Python exception).
    pub fn chain(&self) -> String {
        chain(self)
    }

    /// The field a validation error names (`Invalid` and `Input`), e.g. `launch.latitude_deg`.
    pub fn field(&self) -> Option<&str> {
        match self {
            ZpbError::Invalid { field, .. } | ZpbError::Input { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// The whole message of any error: its words and every source's, joined by `": "` (as `{:#}` of
/// `anyhow` prints it); [`ZpbError::chain`] for zpb's own.
pub fn chain(e: &(dyn StdError + 'static)) -> String {
    let mut text = e.to_string();
    let mut next = e.source();
    while let Some(e) = next {
        text.push_str(": ");
        text.push_str(&e.to_string());
        next = e.source();
    }
    text
}

impl From<IntegrationError> for ZpbError {
    fn from(e: IntegrationError) -> Self {
        ZpbError::Sim(SimError::Integration(e))
    }
}

#[cfg(feature = "output")]
/// Why a chart could not be drawn (the chart is named by [`ZpbError::Plot`], which holds this).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DrawError {
    /// The SVG backend failed (plotters' error, kept as it is).
    #[error("the SVG backend failed")]
    Backend(#[from] plotters::drawing::DrawingAreaErrorKind<std::io::Error>),
    /// A chart that cannot be drawn from the data it was given (`0` says what is missing).
    #[error("nothing to draw: {0}")]
    NothingToDraw(&'static str),
}

/// Why a JSON input could not be read as the object it should be.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JsonError {
    #[error("the file is empty")]
    Empty,
    #[error("it must hold one JSON object `{{…}}`, but it starts with `{0}`")]
    NotAnObject(char),
    /// serde's message, with Rust type names in the words of the file (`struct ScenarioFile` → "a
    /// `scenario` object").
    #[error("{}", crate::config::validate::plain_words(&.0.to_string()))]
    Syntax(serde_json::Error),
    /// An inline scenario of a mission, with its own problem.
    #[error("in the inline scenario: {0}")]
    InlineScenario(Box<JsonError>),
}

/// Why a thing an input field names cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file it names cannot be read.
    #[error(transparent)]
    Read(Box<ZpbError>),
    #[error(transparent)]
    Sounding(#[from] SoundingError),
    /// A problem of a sounding as a whole (too few levels for a wind or an atmosphere).
    #[error(transparent)]
    SoundingUse(#[from] SoundingProblem),
    #[error(transparent)]
    Grib(#[from] GribError),
    #[error(transparent)]
    Dem(#[from] DemError),
    #[error(transparent)]
    Airspace(#[from] AirspaceError),
    #[error(transparent)]
    Time(#[from] TimeParseError),
    /// More helium than the envelope holds at the launch pressure and gas temperature.
    #[error("more than the design volume holds at launch: at most {capacity_kg} kg at the launch pressure and gas temperature (the excess would vent on the ground)")]
    OverFilled { capacity_kg: f64 },
    /// A DEM without an elevation at the launch point (`terrain.outside` is "stop", or a tile
    /// there cannot be read).
    #[error("{}", launch_elevation(*.lat_deg, *.lon_deg, .miss))]
    LaunchElevation {
        lat_deg: f64,
        lon_deg: f64,
        #[source]
        miss: DemMiss,
    },
}

fn launch_elevation(lat: f64, lon: f64, miss: &DemMiss) -> String {
    match miss {
        DemMiss::Read { .. } => format!("cannot give the elevation at the launch point ({lat}°, {lon}°)"),
        _ => format!("has no elevation at the launch point ({lat}°, {lon}°) (`terrain.outside` is \"stop\"; add the tile, or choose \"fallback\" or \"sea_level\")"),
    }
}

impl From<ZpbError> for InputError {
    fn from(e: ZpbError) -> Self {
        InputError::Read(Box::new(e))
    }
}

/// Why a plan could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    #[error("the mission has no `robust` block")]
    NotRobust,
    #[error("no flight was simulated")]
    NothingFlown,
    #[error("the optimiser could not be set up")]
    OptimiserSetup(#[source] Box<dyn StdError + Send + Sync>),
    #[error("the optimiser failed")]
    Optimiser(#[source] Box<dyn StdError + Send + Sync>),
    #[error("the planner's thread pool could not be built")]
    Threads(#[source] rayon::ThreadPoolBuildError),
    #[error("the validation Monte Carlo has no chance report")]
    NoChanceReport,
    /// `zpb track --mission`: the mission's scenario is not the tracked flight's.
    #[error("the mission is for another flight: its scenario's {field} is {mission_value}, the tracked scenario's {scenario_value}")]
    OtherFlight { field: &'static str, mission_value: String, scenario_value: String },
    /// The planning was stopped from outside (the ascent check found the answer first); never
    /// returned by [`crate::plan`].
    #[error("stopped")]
    Stopped,
    /// A limit of the planner's settings was reached; the planners return their best plan so far
    /// with this as the termination, never as an error.
    #[error("the {0} was reached")]
    Budget(crate::config::planner_settings::Limit),
}
