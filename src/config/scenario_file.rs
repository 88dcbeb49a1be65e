//! The scenario file as written: serde types with unknown fields rejected. Validated into a
//! [`Scenario`](crate::config::scenario::Scenario) before use.

use crate::balloon::dynamics::DragModel;
use crate::balloon::form::ModelForm;
use crate::balloon::parachute::Parachute;
use crate::environment::sun::SunModel;
use crate::environment::terrain::OutsideDem;
use crate::environment::weather::gfs::{OutsideBox, OutsideTime};
use crate::environment::weather::sounding::SoundingFormat;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    pub balloon: BalloonFile,
    pub payload: PayloadFile,
    pub initial: InitialFile,
    pub launch: LaunchFile,
    pub ground: GroundFile,
    /// Terrain from a DEM (optional; without it the ground is at `ground.elevation_m` everywhere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainFile>,
    pub atmosphere: AtmosphereFile,
    pub wind: WindFile,
    /// Solar-position model; `noaa` when left out.
    #[serde(default)]
    pub sun: SunModel,
    /// Drag model; the Reynolds-number law of eq 44 when left out.
    #[serde(default = "default_drag")]
    pub drag: DragModel,
    /// Model form: which reading of the paper's ambiguous equations (docs/MODEL.md §9.1); every field
    /// optional, docs/MODEL.md as specified when left out (and then not written back).
    #[serde(default, skip_serializing_if = "ModelForm::is_default")]
    pub model: ModelForm,
    /// The flight ends with outcome `time_limit` at this many seconds after launch.
    pub time_limit_s: f64,
    /// The payload's recovery parachute (optional; needed by strategies that can cut down).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parachute: Option<Parachute>,
    /// The draws of one dispersed Monte Carlo run (optional; written by `zpb montecarlo --replay RUN
    /// --out DIR`, so that the scenario replays that run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perturbation: Option<PerturbationFile>,
}

/// A Monte Carlo run's perturbations that have no field of their own in a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct PerturbationFile {
    /// Multiplies the drag coefficient (1 when left out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_scale: Option<f64>,
    /// Multiplies the ballast flow the hopper delivers for a commanded one (1 when left out: a
    /// Monte Carlo run's flow error).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast_flow_scale: Option<f64>,
    /// Scales and turns the wind (unchanged when left out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindPerturbationFile>,
    /// Adds a wind error that grows with the forecast's lead time (a Monte Carlo run of
    /// `dispersions.wind: lead_time`; none when left out). The wind must be a forecast whose GRIB2
    /// files give its run: the lead time counts from the latest run among them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_error: Option<WindErrorFile>,
    /// The actuator faults the flight meets (a Monte Carlo run's draws of `dispersions.faults`;
    /// none when left out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faults: Option<FaultsFile>,
    /// The model a closed-loop strategy's flight computer predicts with (`law.predictive`,
    /// `descent_start`): a whole scenario, as this file's format, its files relative to this file's
    /// folder (a Monte Carlo run's: the nominal scenario launched when the run launched). Left out:
    /// the flight computer predicts with this scenario itself. It has no `flight_computer` of its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flight_computer: Option<Box<ScenarioFile>>,
}

/// Actuator faults of one flight: the valve stays closed this long after it is first commanded open,
/// or open this long after it is first commanded closed (s; left out: no such fault); the hopper
/// delivers nothing for `duration_s` from `start_s` after the first ballast command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct FaultsFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub valve_stuck_closed_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub valve_stuck_open_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast_jam: Option<BallastJamFile>,
}

/// A jam of the ballast hopper: from `start_s` after the first ballast command, for `duration_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct BallastJamFile {
    pub start_s: f64,
    pub duration_s: f64,
}

/// A wind error growing with lead time: per altitude band (band k covers [k·band_m, (k+1)·band_m) m,
/// the last one everything above) one standard-normal vector for the whole flight, times the
/// standard deviation per component at the lead time of the moment (`sd_by_lead`: rows with
/// increasing lead, linear between them, the ends held).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct WindErrorFile {
    pub sd_by_lead: Vec<WindErrorRowFile>,
    pub band_m: f64,
    pub bands: Vec<WindErrorBandFile>,
}

/// One row of a wind error's standard deviation (per component, m/s) against lead time after the
/// forecast's run (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct WindErrorRowFile {
    pub lead_s: f64,
    pub sd_m_s: f64,
}

/// One altitude band's standard-normal error draws, east and north.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct WindErrorBandFile {
    pub east: f64,
    pub north: f64,
}

/// Every wind vector scaled by `speed_scale` times its band's and turned by
/// `direction_offset_deg` plus its band's (clockwise seen from above: a positive angle veers the
/// wind); band k covers [k·band_m, (k+1)·band_m) m, the last one everything above.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct WindPerturbationFile {
    pub speed_scale: f64,
    pub direction_offset_deg: f64,
    pub band_m: f64,
    pub bands: Vec<WindBandFile>,
}

/// One altitude band's own wind scale and turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct WindBandFile {
    pub speed_scale: f64,
    pub direction_offset_deg: f64,
}

fn default_drag() -> DragModel {
    DragModel::Reynolds {}
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct BalloonFile {
    pub design_volume_m3: f64,
    pub film_mass_kg: f64,
    #[serde(rename = "film_specific_heat_J_kg_K")]
    pub film_specific_heat_j_kg_k: f64,
    pub optics: OpticsFile,
    pub valves: ValvesFile,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct OpticsFile {
    pub solar_absorptivity: f64,
    pub solar_transmissivity: f64,
    pub ir_absorptivity: f64,
    pub ir_transmissivity: f64,
    pub ir_emissivity: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ValvesFile {
    pub count: u32,
    pub diameter_m: f64,
    pub discharge_coefficient: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct PayloadFile {
    /// Everything hung under the balloon, ballast included, kg.
    pub suspended_mass_kg: f64,
    /// The part of the suspended mass that is droppable ballast, kg.
    pub ballast_kg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct InitialFile {
    pub helium_mass_kg: f64,
    #[serde(rename = "film_temperature_K")]
    pub film_temperature_k: f64,
    #[serde(rename = "gas_temperature_K")]
    pub gas_temperature_k: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct LaunchFile {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// RFC 3339 instant, e.g. `2019-08-08T16:00:00Z`.
    pub time_utc: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct GroundFile {
    pub elevation_m: f64,
    #[serde(rename = "temperature_K")]
    pub temperature_k: f64,
    pub albedo: f64,
    pub ir_emissivity: f64,
}

/// A DEM named by a scenario: a folder of SRTM `.hgt` (or `.hgt.gz`) tiles and GeoTIFF rasters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct TerrainFile {
    /// Folder of tiles, relative to the scenario file.
    pub hgt_dir: String,
    /// Where the folder has no elevation: `fallback` (the default: the forecast's surface height,
    /// else `ground.elevation_m`), `sea_level` or `stop`.
    #[serde(default)]
    pub outside: OutsideDem,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AtmosphereFile {
    /// US Standard Atmosphere 1976, optionally with every temperature shifted.
    Ussa1976 {
        #[serde(rename = "temperature_offset_K")]
        temperature_offset_k: f64,
    },
    /// Temperature and pressure of a radiosonde sounding, blended into USSA-1976 above its top.
    Sounding(SoundingSource),
    /// Temperature and pressure of a GFS forecast (GRIB2), blended into USSA-1976 above its top level.
    Gfs(GfsSource),
    /// Temperature and pressure of one member of an ensemble forecast (each member as `gfs`).
    Ensemble(EnsembleSource),
}

/// GFS GRIB2 files named by a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct GfsSource {
    /// One or more files (one forecast time each), relative to the scenario file.
    pub paths: Vec<String>,
    /// `error`: refuse a flight that may outlast the forecast's valid times; `hold`: keep the nearest.
    pub outside_time: OutsideTime,
    /// `hold` (the default): a flight that leaves a regional grid's box flies on the values at its
    /// edges, with a warning; `error`: it stops with an error there.
    #[serde(default, skip_serializing_if = "is_hold")]
    pub outside_box: OutsideBox,
}

fn is_hold(b: &OutsideBox) -> bool {
    *b == OutsideBox::Hold
}

/// An ensemble forecast named by a scenario (e.g. the GEFS, from `zpb weather fetch --model gefs`):
/// its members, each GRIB2 files as a `gfs` source. A flight flies one member; a Monte Carlo draws
/// one per run, with equal weights. When both the atmosphere and the wind name an ensemble it must be
/// the same one (a run flies one member for both).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct EnsembleSource {
    pub members: Vec<EnsembleMemberSource>,
    /// As for `gfs`, for every member.
    pub outside_time: OutsideTime,
    /// As for `gfs`.
    #[serde(default, skip_serializing_if = "is_hold")]
    pub outside_box: OutsideBox,
    /// The `number` of the member `simulate`, `plan` and the tables fly (`zpb simulate --member N`
    /// sets it); when left out the control (number 0), or the first member if there is no control.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub member: Option<u32>,
}

/// One member of an ensemble: its number (0 the control, 1… the perturbed members, as GRIB2's
/// perturbation number) and its files (one forecast time each), relative to the scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct EnsembleMemberSource {
    pub number: u32,
    pub paths: Vec<String>,
}

/// A sounding file named by a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct SoundingSource {
    /// Path relative to the scenario file.
    pub path: String,
    /// `wyoming_csv` or `igra2`; detected from the file when left out (`.csv` → Wyoming, `#` header → IGRA2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<SoundingFormat>,
    /// For IGRA2 files holding several soundings: the nominal time of the one to use (default: the first).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_utc: Option<String>,
}

/// (Field-less variants are written `Variant {}`: serde ignores unknown keys on unit variants of
/// internally tagged enums, and `{}` makes `deny_unknown_fields` apply to them too.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindFile {
    /// The paper's sum-of-sines fit (eqs 31–32), 0–32 km.
    PaperFit {},
    /// Rows of [altitude m, eastward u m/s, northward v m/s], linear interpolation.
    Table { rows: Vec<[f64; 3]> },
    /// The winds of a radiosonde sounding (linear interpolation between its levels, ends held).
    Sounding(SoundingSource),
    /// The winds of a GFS forecast, in 4-D.
    Gfs(GfsSource),
    /// The winds of one member of an ensemble forecast, in 4-D (see [`EnsembleSource`]).
    Ensemble(EnsembleSource),
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(
    ScenarioFile => "scenario",
    BalloonFile => "balloon",
    OpticsFile => "balloon.optics",
    ValvesFile => "balloon.valves",
    PayloadFile => "payload",
    InitialFile => "initial",
    LaunchFile => "launch",
    GroundFile => "ground",
    TerrainFile => "terrain",
    AtmosphereFile => "atmosphere",
    GfsSource => "atmosphere` or `wind",
    EnsembleSource => "atmosphere` or `wind",
    EnsembleMemberSource => "members[*]",
    SoundingSource => "atmosphere` or `wind",
    WindFile => "wind",
    PerturbationFile => "perturbation",
    WindPerturbationFile => "perturbation.wind",
    WindBandFile => "perturbation.wind.bands[*]",
    WindErrorFile => "perturbation.wind_error",
    WindErrorRowFile => "perturbation.wind_error.sd_by_lead[*]",
    WindErrorBandFile => "perturbation.wind_error.bands[*]",
    FaultsFile => "perturbation.faults",
    BallastJamFile => "perturbation.faults.ballast_jam",
);
