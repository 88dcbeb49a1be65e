//! Scenarios: a scenario file validated once into the flight problem the simulator trusts, with the
//! folder its relative file names start from.

use crate::balloon::dynamics::DragModel;
use crate::balloon::geometry::Size;
use crate::balloon::heat::FilmOptics;
use crate::balloon::system::{BalloonParameters, BalloonSystem};
use crate::config::dispersions::MAX_LEAD_ERROR_M_S;
use crate::config::ensemble::EnsembleWeather;
use crate::config::scenario_file::{
    AtmosphereFile, BallastJamFile, BalloonFile, EnsembleSource, FaultsFile, GfsSource, GroundFile, InitialFile,
    LaunchFile, OpticsFile, PayloadFile, PerturbationFile, ScenarioFile, SoundingSource, TerrainFile, ValvesFile,
    WindBandFile, WindErrorBandFile, WindErrorFile, WindErrorRowFile, WindFile, WindPerturbationFile,
};
use crate::config::validate::{read_file, read_json, read_json_value, Interval, Validator};
use crate::config::weather_source::{load_sounding, GfsCache};
use crate::control::strategy::Strategy;
use crate::environment::atmosphere::Ussa1976;
use crate::environment::earth::{self, normalize_lon_deg, MAX_LATITUDE_DEG};
use crate::environment::ground::{GroundModel, GroundSource};
use crate::environment::sun::SunEphemeris;
use crate::environment::terrain::Dem;
use crate::environment::time::UtcInstant;
use crate::environment::weather::gfs::OutsideBox;
use crate::environment::weather::sounding::Sounding;
use crate::environment::weather::sounding::BLEND_DEPTH_M;
use crate::environment::wind::{WindProfile, WindTable};
use crate::environment::{Atmosphere, Environment, Ground, LeadTimeWindError, Wind, WindPerturbation};
use crate::error::{InputError, ZpbError};
use crate::sim::model::fullness;
use crate::sim::setup::{ActuatorFaults, BallastJam, FlightSetup, TermScales};
use crate::sim::state::FlightState;
use crate::sim::summary::Inputs;
use crate::warning::{Warning, WarningCode};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The paper's Table 1 scenario, built into the binary.
pub const EMBEDDED_PAPER_TABLE1: &str = include_str!("../../scenarios/paper-table1.json");

/// Longest flight a scenario may ask for, s (30 days).
pub const MAX_TIME_LIMIT_S: f64 = 30.0 * 86_400.0;

/// Smallest absorptivity + transmissivity of a film band: a perfect mirror (r = 1) makes the sum of
/// inner reflections r/(1 − r) infinite; 1 % keeps it below 99.
pub const MIN_ABSORBED_OR_TRANSMITTED: f64 = 0.01;

/// Smallest film areal density, kg/m² of the design surface 4.94 V_d^(2/3) (a thousandth of a 1 µm
/// polyethylene film). The film's thermal time constant is about ρ_A c_f/(h + 4εσT³) ≈ 300 s per
/// kg/m² (c_f 2092 J/(kg K), h ≈ 5 W/(m² K) at float): below this bound it is under 0.3 ms and the heat
/// balance becomes too stiff to integrate in a reasonable number of steps (1 g on the paper's envelope
/// took 2 million).
pub const MIN_FILM_AREAL_DENSITY_KG_M2: f64 = 1e-6;

/// Mean integration step per unit of the film's heat capacity per area, s per J/(m² K), where that
/// capacity sets the step (an explicit integrator's stability limit on the film temperature):
/// measured with the Table 1 balloon and films of 0.1–5 kg (`accepted_steps` over a whole flight:
/// 0.58 s per J/(m² K) at float and in the descent, 0.36 in the first 1 500 s of the ascent, where
/// forced convection is strongest); 0.3 keeps below the worst.
pub const FILM_STEP_PER_HEAT_CAPACITY_S: f64 = 0.3;

/// A film too light for its flight: its heat balance is so fast that the integrator's stability limit
/// (a step of about [`FILM_STEP_PER_HEAT_CAPACITY_S`] × ρ_A c_f) would need more steps than the
/// integrator's cap to reach `time_limit_s` (0.0063 and 0.07 kg passed the areal-density floor and
/// failed seconds or hours in with "more than 2000000 steps"). The message gives the lightest film
/// that fits.
fn check_film_integrable(v: &Validator<'_>, f: &ScenarioFile) -> Result<(), ZpbError> {
    let b = &f.balloon;
    if !(f.time_limit_s.is_finite() && f.time_limit_s > 0.0) {
        return Ok(()); // time_limit_s's own check names it
    }
    let area_m2 = Size::of(b.design_volume_m3).surface_area_m2();
    let max_steps = crate::sim::flight::SimOptions::default().limits.max_steps as f64;
    let min_capacity = f.time_limit_s / (FILM_STEP_PER_HEAT_CAPACITY_S * max_steps);
    let capacity = b.film_mass_kg / area_m2 * b.film_specific_heat_j_kg_k;
    if capacity >= min_capacity {
        return Ok(());
    }
    let min_kg = min_capacity / b.film_specific_heat_j_kg_k * area_m2;
    Err(v.fail(
        "balloon.film_mass_kg",
        b.film_mass_kg,
        format!(
            "the film is too light to integrate: its heat capacity is {capacity:.3e} J/(m² K) of the design surface ({area_m2:.0} m², film_specific_heat_J_kg_K {}), so its temperature moves so fast that a flight of time_limit_s {} s would need more than {max_steps} integration steps; it must be at least {min_kg} kg (or give a shorter time_limit_s; real balloon films weigh 5–40 g/m²)",
            b.film_specific_heat_j_kg_k,
            f.time_limit_s,
        ),
    ))
}

/// A validated scenario: the balloon, its load, the launch, the weather and the limits of one
/// flight, checked once. Built from a file ([`Scenario::from_path`]), JSON text
/// ([`Scenario::from_json`]) or a JSON value ([`Scenario::from_value`]); changed only through methods
/// that validate again ([`Scenario::with_helium_mass`], [`Scenario::with_launch_time`], …); written
/// back as a scenario file by [`Scenario::to_json`].
///
/// ```
/// let scenario = zpb::Scenario::from_json(zpb::EMBEDDED_PAPER_TABLE1)?;
/// assert_eq!(scenario.name(), "paper-table1");
/// assert_eq!(scenario.helium_mass_kg(), 626.5);
/// // A copy with more helium, checked like the file's value.
/// let heavier = scenario.with_helium_mass(676.0)?;
/// assert_eq!(heavier.helium_mass_kg(), 676.0);
/// // Too much helium for the envelope is an error naming the field.
/// let e = scenario.with_helium_mass(10_000.0).unwrap_err();
/// assert_eq!(e.field(), Some("initial.helium_mass_kg"));
/// # Ok::<(), zpb::ZpbError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    name: String,
    description: Option<String>,
    /// Where the scenario came from (for messages).
    path: String,
    /// The folder the file's relative paths (soundings, GRIB2, DEM) start from.
    base_dir: PathBuf,
    /// The flight problem: balloon, environment, initial state, time limit.
    pub(crate) setup: FlightSetup,
    /// The data files the scenario's weather and terrain were read from, as the file names them.
    sources: Sources,
    /// What the inputs rest on that the user should know (missing sounding values skipped, the
    /// ground assumed flat, …): the head of every summary's `warnings`.
    pub(super) warnings: Vec<Warning>,
    /// The ensemble forecast the weather comes from and the member flown (`None`: no ensemble).
    pub(super) ensemble: Option<EnsembleWeather>,
}

/// The files a scenario's weather and terrain were read from, as its file names them (relative to
/// its folder), so that it can be written back; the data themselves are in the flight set-up.
#[derive(Debug, Clone, PartialEq, Default)]
struct Sources {
    /// For an atmosphere from a sounding or GFS files (`None`: the standard atmosphere).
    atmosphere: Option<WeatherFiles>,
    /// For a wind from a sounding or GFS files (`None`: the paper's fit or a table).
    wind: Option<WeatherFiles>,
    terrain: Option<TerrainFile>,
}

#[derive(Debug, Clone, PartialEq)]
enum WeatherFiles {
    Sounding(SoundingSource),
    Gfs(GfsSource),
    /// Every member's files; the member flown is the scenario's [`EnsembleWeather::flown`].
    Ensemble(EnsembleSource),
}

impl WeatherFiles {
    /// The files read for a flight: for an ensemble, those of member `member`.
    fn paths(&self, member: Option<u32>) -> Vec<&String> {
        match self {
            WeatherFiles::Sounding(s) => vec![&s.path],
            WeatherFiles::Gfs(g) => g.paths.iter().collect(),
            WeatherFiles::Ensemble(e) => {
                e.members.iter().filter(|m| Some(m.number) == member).flat_map(|m| &m.paths).collect()
            }
        }
    }
}

/// How JSON text or a JSON value is named in messages when it has no file.
const JSON_SOURCE: &str = crate::config::validate::JSON_TEXT;

impl Scenario {
    /// Reads and validates a scenario file; files it names (soundings, GRIB2, a DEM) are found
    /// relative to its folder.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ZpbError> {
        let path = path.as_ref();
        Self::from_json_at(&read_file(path)?, path)
    }

    /// Parses and validates scenario JSON text; files it names are found relative to the working
    /// folder.
    pub fn from_json(text: &str) -> Result<Self, ZpbError> {
        let file: ScenarioFile = read_json(JSON_SOURCE, text, "scenario")?;
        Self::from_file_in(JSON_SOURCE, file, Path::new(""))
    }

    /// Validates a scenario given as a JSON value (e.g. built in a program); files it names are
    /// found relative to the working folder.
    pub fn from_value(value: serde_json::Value) -> Result<Self, ZpbError> {
        let file: ScenarioFile = read_json_value(JSON_SOURCE, value, "scenario")?;
        Self::from_file_in(JSON_SOURCE, file, Path::new(""))
    }

    /// Validates a scenario given as a JSON value that `name` names in messages (e.g. a request of
    /// a server); files it names are found relative to `base`.
    pub fn from_value_in(value: serde_json::Value, name: &str, base: &Path) -> Result<Self, ZpbError> {
        let file: ScenarioFile = read_json_value(name, value, "scenario")?;
        Self::from_file_in(name, file, base)
    }

    /// Parses and validates scenario JSON text as if it were the file `path`: messages name that
    /// file and the files it names are found relative to its folder (for a scenario about to be
    /// written there).
    pub fn from_json_at(text: &str, path: &Path) -> Result<Self, ZpbError> {
        let name = path.display().to_string();
        let file: ScenarioFile = read_json(&name, text, "scenario")?;
        Self::from_file_in(&name, file, path.parent().unwrap_or(Path::new(".")))
    }

    /// The paper's Table 1 scenario (embedded copy of `scenarios/paper-table1.json`).
    pub fn embedded_default() -> Self {
        let file: ScenarioFile = read_json(EMBEDDED_NAME, EMBEDDED_PAPER_TABLE1, "scenario")
            .expect("the embedded scenario is valid (checked by a test)");
        Self::from_file_in(EMBEDDED_NAME, file, Path::new(""))
            .expect("the embedded scenario is valid (checked by a test)")
    }

    /// Validates a parsed scenario whose relative file names start at `base`; `path` names it in
    /// messages.
    pub(crate) fn from_file_in(path: &str, f: ScenarioFile, base: &Path) -> Result<Self, ZpbError> {
        Self::validate(path, f, base, GfsCache::default())
    }

    /// [`Scenario::from_file_in`] with the weather files `gfs` has read already (none, or those of
    /// the scenario this one is nested in).
    fn validate(path: &str, f: ScenarioFile, base: &Path, mut gfs: GfsCache) -> Result<Self, ZpbError> {
        let v = Validator { path };
        let mut notes: Vec<Warning> = Vec::new();
        let system = balloon_system(&v, &f)?;
        let initial = initial_state(&v, &f)?;
        let launch_time = launch_time(&v, &f)?;
        let ground = ground(&v, &f)?;
        v.positive("time_limit_s", f.time_limit_s, MAX_TIME_LIMIT_S, "s")?;
        check_writable_times(&v, &f, launch_time)?;
        let atmosphere = atmosphere(&v, &f, base, &mut gfs, &mut notes)?;
        let wind = wind(&v, &f, base, &mut gfs, &mut notes)?;
        let ensemble = gfs.ensemble_weather(&f);
        let flight_computer_model = flight_computer(&v, &f, base, &gfs)?;
        let dem = terrain(&v, &f, base)?;
        let (drag_scale, ballast_flow_factor, wind_perturbation) = perturbation(&v, f.perturbation.as_ref())?;
        let wind_error = wind_error(&v, f.perturbation.as_ref().and_then(|p| p.wind_error.as_ref()), &wind)?;
        let forecast = match (&atmosphere, &wind) {
            (Atmosphere::Gfs(g), _) | (_, Wind::Gfs(g)) => Some(g.clone()),
            _ => None,
        };
        let ground_model = GroundModel::new(dem, forecast, f.ground.elevation_m);
        ground_warnings(&v, &f, &ground_model, &mut notes)?;
        let box_of_atmosphere = match &f.atmosphere {
            AtmosphereFile::Gfs(a) => a.outside_box,
            AtmosphereFile::Ensemble(e) => e.outside_box,
            _ => OutsideBox::Hold,
        };
        let box_of_wind = match &f.wind {
            WindFile::Gfs(w) => w.outside_box,
            WindFile::Ensemble(e) => e.outside_box,
            _ => OutsideBox::Hold,
        };
        let outside_box = if [box_of_atmosphere, box_of_wind].contains(&OutsideBox::Error) {
            OutsideBox::Error
        } else {
            OutsideBox::Hold
        };
        let environment = Environment {
            atmosphere,
            wind,
            sun: SunEphemeris::new(f.sun, launch_time, f.time_limit_s),
            launch_time,
            wind_error,
            wind_perturbation,
            wind_correction: None,
            ground,
            ground_model,
            outside_box,
        };
        let setup = FlightSetup {
            system,
            environment,
            initial,
            launch_lat_deg: f.launch.latitude_deg,
            launch_lon_deg: normalize_lon_deg(f.launch.longitude_deg),
            time_limit_s: f.time_limit_s,
            scales: TermScales { drag: drag_scale, ..TermScales::MODEL },
            parachute: parachute(&v, &f)?,
            ballast_flow_factor,
            faults: faults(&v, f.perturbation.as_ref().and_then(|p| p.faults.as_ref()))?,
            flight_computer_model,
        };
        check_fill(&v, &setup)?;
        if let Some(e) = &ensemble {
            notes.push(Warning::new(WarningCode::EnsembleMember, e.flown_note()));
        }
        let files = |w: &_| match w {
            AtmosphereFile::Sounding(s) => Some(WeatherFiles::Sounding(s.clone())),
            AtmosphereFile::Gfs(g) => Some(WeatherFiles::Gfs(g.clone())),
            AtmosphereFile::Ensemble(e) => Some(WeatherFiles::Ensemble(e.clone())),
            AtmosphereFile::Ussa1976 { .. } => None,
        };
        let sources = Sources {
            atmosphere: files(&f.atmosphere),
            wind: match &f.wind {
                WindFile::Sounding(s) => Some(WeatherFiles::Sounding(s.clone())),
                WindFile::Gfs(g) => Some(WeatherFiles::Gfs(g.clone())),
                WindFile::Ensemble(e) => Some(WeatherFiles::Ensemble(e.clone())),
                WindFile::PaperFit {} | WindFile::Table { .. } => None,
            },
            terrain: f.terrain.clone(),
        };
        Ok(Self {
            name: f.name,
            description: f.description,
            path: path.to_string(),
            base_dir: base.to_path_buf(),
            setup,
            sources,
            warnings: notes,
            ensemble,
        })
    }

    /// The scenario's `name`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The ensemble forecast the weather comes from, with the member flown (`None`: no ensemble).
    pub(crate) fn ensemble(&self) -> Option<&EnsembleWeather> {
        self.ensemble.as_ref()
    }

    /// The scenario's `description`, if it has one.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// Where the scenario came from: its file, `<JSON text>`, or `<embedded paper-table1.json>`.
    pub fn source(&self) -> &str {
        &self.path
    }

    /// The folder the scenario's relative file names start from.
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    /// What the inputs rest on that the user should know (missing sounding values skipped, the
    /// ground assumed flat, a sounding far from the launch, …): the head of every summary's
    /// `warnings`.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Launch latitude and longitude, degrees (longitude in [−180, 180)).
    pub fn launch_deg(&self) -> (f64, f64) {
        (self.setup.launch_lat_deg, self.setup.launch_lon_deg)
    }

    /// The launch instant.
    pub fn launch_time(&self) -> UtcInstant {
        self.setup.environment.launch_time
    }

    /// The flight ends with outcome `time_limit` this long after launch, s.
    pub fn time_limit_s(&self) -> f64 {
        self.setup.time_limit_s
    }

    /// Initial helium mass, kg.
    pub fn helium_mass_kg(&self) -> f64 {
        self.setup.initial.helium_mass_kg
    }

    /// Everything hung under the balloon at launch, ballast included, kg.
    pub fn suspended_mass_kg(&self) -> f64 {
        self.setup.system.payload_mass_kg + self.setup.initial.ballast_mass_kg
    }

    /// Droppable ballast carried at launch, kg.
    pub fn ballast_kg(&self) -> f64 {
        self.setup.initial.ballast_mass_kg
    }

    /// The one way to derive a modified scenario: `change` edits the scenario as a file, which is
    /// then validated like the original, with the same base folder. `what` says what was changed,
    /// for messages.
    pub(crate) fn derive(&self, what: &str, change: impl FnOnce(&mut ScenarioFile)) -> Result<Self, ZpbError> {
        let mut f = self.to_file();
        change(&mut f);
        Self::from_file_in(&format!("{} ({what})", self.path), f, &self.base_dir)
    }

    /// A copy with the initial helium mass replaced (validated like the file's value).
    pub fn with_helium_mass(&self, helium_mass_kg: f64) -> Result<Self, ZpbError> {
        self.derive("helium mass changed", |f| f.initial.helium_mass_kg = helium_mass_kg)
    }

    /// A copy launched at `time` instead (validated like the file's value: a GFS forecast must
    /// still cover the flight).
    pub fn with_launch_time(&self, time: UtcInstant) -> Result<Self, ZpbError> {
        self.derive(&format!("launch at {time}"), |f| f.launch.time_utc = time.to_rfc3339_exact())
    }

    /// A copy with every apex valve of diameter `diameter_m` (count and coefficient kept).
    pub fn with_valve_diameter(&self, diameter_m: f64) -> Result<Self, ZpbError> {
        self.derive("valve diameter changed", |f| f.balloon.valves.diameter_m = diameter_m)
    }

    /// What the scenario's GFS source (the wind's, else the atmosphere's) says to do outside the
    /// forecast's valid times; `None` when neither comes from GFS.
    pub(crate) fn gfs_outside_time(&self) -> Option<crate::environment::weather::gfs::OutsideTime> {
        [&self.sources.wind, &self.sources.atmosphere].into_iter().find_map(|w| match w {
            Some(WeatherFiles::Gfs(g)) => Some(g.outside_time),
            _ => None,
        })
    }

    /// Adds a warning about the inputs (see [`Scenario::warnings`]).
    pub(crate) fn add_warning(&mut self, warning: Warning) {
        self.warnings.push(warning);
    }

    /// The echo of the inputs for a summary: this scenario, the strategy flown (and its file, if
    /// any) and the weather source with the files it reads (as found from the working folder).
    pub fn inputs_echo(&self, strategy: &Strategy, strategy_path: Option<&str>) -> Inputs {
        let env = &self.setup.environment;
        let ensemble = |w: &Option<WeatherFiles>| matches!(w, Some(WeatherFiles::Ensemble(_)));
        let atmosphere = match env.atmosphere {
            _ if ensemble(&self.sources.atmosphere) => "ensemble",
            Atmosphere::Standard(_) => "ussa1976",
            Atmosphere::Sounding(_) => "sounding",
            Atmosphere::Gfs(_) => "gfs",
        };
        let wind = match (&env.wind, &self.sources.wind) {
            _ if ensemble(&self.sources.wind) => "ensemble",
            (Wind::Gfs(_), _) => "gfs",
            (Wind::Profile(_), Some(_)) => "sounding",
            (Wind::Profile(WindProfile::PaperFit(_)), None) => "paper_fit",
            (Wind::Profile(WindProfile::Table(_)), None) => "table",
        };
        // An ensemble's files: those of the member flown.
        let member = self.ensemble_member();
        let files: Vec<&String> =
            self.sources.atmosphere.iter().chain(&self.sources.wind).flat_map(|w| w.paths(member)).collect();
        let mut weather_files: Vec<String> =
            files.iter().map(|p| self.base_dir.join(p).display().to_string()).collect();
        weather_files.dedup();
        Inputs {
            scenario_name: self.name.clone(),
            scenario_path: self.path.clone(),
            mission_path: None,
            strategy_kind: strategy.kind_name().to_string(),
            strategy_path: strategy_path.map(str::to_string),
            atmosphere: atmosphere.to_string(),
            wind: wind.to_string(),
            weather_files,
            ensemble_member: self.ensemble_member(),
        }
    }

    /// The scenario as a scenario file, with every file it names (soundings, GRIB2, the DEM) as an
    /// absolute path, so that the JSON can be saved anywhere: `Scenario::from_value` of it (or
    /// `zpb simulate` of the saved file) flies exactly this scenario. A Monte Carlo run's dispersed
    /// scenario ([`crate::DispersedRun`]) keeps its draws: the perturbed values in their fields, the
    /// launch delay in `launch.time_utc` (to the fraction of a second that reads back exactly), the
    /// drag and wind perturbations in its `perturbation` block, and the model its flight computer
    /// predicts with (the nominal scenario) as `perturbation.flight_computer`.
    ///
    /// ```
    /// let scenario = zpb::Scenario::embedded_default();
    /// let written = scenario.to_json();
    /// assert_eq!(written["initial"]["helium_mass_kg"], 626.5);
    /// // Read back, it is the same scenario.
    /// assert_eq!(zpb::Scenario::from_value(written.clone())?.to_json(), written);
    /// # Ok::<(), zpb::ZpbError>(())
    /// ```
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self.portable_file()).expect("a scenario file is plain data")
    }

    /// [`Scenario::to_json`] as the text of a scenario file: pretty-printed, its fields in the order
    /// the file format lists them, with a final newline.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(&self.portable_file()).expect("a scenario file is plain data") + "\n"
    }

    /// The scenario file with every file it names as an absolute path.
    fn portable_file(&self) -> ScenarioFile {
        let mut f = self.to_file();
        absolute_paths(&mut f, &self.base_dir);
        f
    }

    /// The scenario as its file says it, relative names kept (see [`Scenario::to_json`]).
    pub(crate) fn to_file(&self) -> ScenarioFile {
        self.file_of(&self.setup, self.ensemble_member())
    }

    /// The scenario file of `s`, this scenario's flight set-up or its flight computer's model,
    /// flying ensemble member `member` (with this scenario's name and weather files).
    fn file_of(&self, s: &FlightSetup, member: Option<u32>) -> ScenarioFile {
        let (sys, env, i) = (&s.system, &s.environment, &s.initial);
        let o = &sys.optics;
        let weather = |files: &Option<WeatherFiles>| files.clone().expect("a sounding or GFS source names its files");
        // An ensemble names the member flown (a Monte Carlo run's draw replays so).
        let member = |mut e: EnsembleSource| {
            e.member = member;
            e
        };
        let atmosphere = match &env.atmosphere {
            Atmosphere::Standard(u) => AtmosphereFile::Ussa1976 { temperature_offset_k: u.temperature_offset_k() },
            Atmosphere::Sounding(_) | Atmosphere::Gfs(_) => match weather(&self.sources.atmosphere) {
                WeatherFiles::Sounding(x) => AtmosphereFile::Sounding(x),
                WeatherFiles::Gfs(g) => AtmosphereFile::Gfs(g),
                WeatherFiles::Ensemble(e) => AtmosphereFile::Ensemble(member(e)),
            },
        };
        let wind = match (&env.wind, &self.sources.wind) {
            (Wind::Profile(WindProfile::PaperFit(_)), None) => WindFile::PaperFit {},
            (Wind::Profile(WindProfile::Table(t)), None) => WindFile::Table { rows: t.rows() },
            _ => match weather(&self.sources.wind) {
                WeatherFiles::Sounding(x) => WindFile::Sounding(x),
                WeatherFiles::Gfs(g) => WindFile::Gfs(g),
                WeatherFiles::Ensemble(e) => WindFile::Ensemble(member(e)),
            },
        };
        let wind_perturbation = env.wind_perturbation.as_ref().map(|w| WindPerturbationFile {
            speed_scale: w.speed_scale(),
            direction_offset_deg: w.rotation_deg(),
            band_m: w.band_m(),
            bands: w
                .bands_deg()
                .map(|(speed_scale, direction_offset_deg)| WindBandFile { speed_scale, direction_offset_deg })
                .collect(),
        });
        let drag_scale = (s.scales.drag != 1.0).then_some(s.scales.drag);
        let ballast_flow_scale = (s.ballast_flow_factor != 1.0).then_some(s.ballast_flow_factor);
        let wind_error = env.wind_error.as_ref().map(|e| WindErrorFile {
            sd_by_lead: e.sd_by_lead.iter().map(|&(lead_s, sd_m_s)| WindErrorRowFile { lead_s, sd_m_s }).collect(),
            band_m: e.band_m,
            bands: e.bands.iter().map(|&(east, north)| WindErrorBandFile { east, north }).collect(),
        });
        let fl = &s.faults;
        let faults = (*fl != ActuatorFaults::default()).then_some(FaultsFile {
            valve_stuck_closed_s: (fl.valve_stuck_closed_s > 0.0).then_some(fl.valve_stuck_closed_s),
            valve_stuck_open_s: (fl.valve_stuck_open_s > 0.0).then_some(fl.valve_stuck_open_s),
            ballast_jam: fl.ballast_jam.map(|j| BallastJamFile { start_s: j.start_s, duration_s: j.duration_s }),
        });
        // The flight computer's model (one level: a model has none of its own).
        let flight_computer = s.flight_computer_model.as_deref().map(|m| Box::new(self.file_of(m, self.member_of(m))));
        let perturbation = (drag_scale.is_some()
            || ballast_flow_scale.is_some()
            || wind_perturbation.is_some()
            || wind_error.is_some()
            || faults.is_some()
            || flight_computer.is_some())
        .then_some(PerturbationFile {
            drag_scale,
            ballast_flow_scale,
            wind: wind_perturbation,
            wind_error,
            faults,
            flight_computer,
        });
        ScenarioFile {
            name: self.name.clone(),
            description: self.description.clone(),
            balloon: BalloonFile {
                design_volume_m3: sys.design_volume_m3,
                film_mass_kg: sys.film_mass_kg,
                film_specific_heat_j_kg_k: sys.film_specific_heat_j_kg_k,
                optics: OpticsFile {
                    solar_absorptivity: o.solar_absorptivity,
                    solar_transmissivity: o.solar_transmissivity,
                    ir_absorptivity: o.ir_absorptivity,
                    ir_transmissivity: o.ir_transmissivity,
                    ir_emissivity: o.ir_emissivity,
                },
                valves: ValvesFile {
                    count: sys.valve_count,
                    diameter_m: sys.valve_diameter_m,
                    discharge_coefficient: sys.valve_coefficient,
                },
            },
            // The suspended mass as given when `payload + ballast` rounds back to it (it does
            // whenever the ballast is at least half the suspended mass, and for any ballast within a
            // rounding error of the last digit otherwise).
            payload: PayloadFile {
                suspended_mass_kg: sys.payload_mass_kg + i.ballast_mass_kg,
                ballast_kg: i.ballast_mass_kg,
            },
            initial: InitialFile {
                helium_mass_kg: i.helium_mass_kg,
                film_temperature_k: i.film_temperature_k,
                gas_temperature_k: i.gas_temperature_k,
            },
            launch: LaunchFile {
                latitude_deg: s.launch_lat_deg,
                longitude_deg: s.launch_lon_deg,
                time_utc: env.launch_time.to_rfc3339_exact(),
            },
            ground: GroundFile {
                elevation_m: env.ground.elevation_m,
                temperature_k: env.ground.temperature_k,
                albedo: env.ground.albedo,
                ir_emissivity: env.ground.ir_emissivity,
            },
            terrain: self.sources.terrain.clone(),
            atmosphere,
            wind,
            sun: env.sun.model(),
            drag: sys.drag,
            model: sys.form,
            time_limit_s: s.time_limit_s,
            parachute: s.parachute,
            perturbation,
        }
    }

    /// The number of the ensemble member the flight computer's model `m` flies: the member whose
    /// field its weather is (`None`: the weather is no ensemble).
    fn member_of(&self, m: &FlightSetup) -> Option<u32> {
        let e = self.ensemble.as_ref()?;
        let field = match (&m.environment.wind, &m.environment.atmosphere) {
            (Wind::Gfs(g), _) if e.wind => g,
            (_, Atmosphere::Gfs(g)) if e.atmosphere => g,
            _ => return self.ensemble_member(),
        };
        // The model's field is one of the ensemble's unpacked members (the nominal scenario's, a
        // clone of it, or read from the same files through `GfsCache::nested`).
        Some(e.members.number(e.members.index_of_field(field).unwrap_or(e.flown)))
    }

    /// A copy with `launch.time_utc` and `initial.helium_mass_kg` replaced where given (the hour a
    /// crew launches, the helium it filled), validated like the file's values; the same scenario
    /// when neither is given.
    pub fn with_launch_changes(
        &self,
        launch_time_utc: Option<&str>,
        helium_mass_kg: Option<f64>,
    ) -> Result<Self, ZpbError> {
        if launch_time_utc.is_none() && helium_mass_kg.is_none() {
            return Ok(self.clone());
        }
        self.derive("launch changed", |f| {
            if let Some(t) = launch_time_utc {
                f.launch.time_utc = t.to_string();
            }
            if let Some(m) = helium_mass_kg {
                f.initial.helium_mass_kg = m;
            }
        })
    }
}

/// Makes every file `f` names (soundings, GRIB2, the DEM, and those of its flight computer's
/// model) an absolute path, from the folder `base` its relative names start at.
fn absolute_paths(f: &mut ScenarioFile, base: &Path) {
    let absolute = |p: &mut String| {
        let full = base.join(&*p);
        *p = full.canonicalize().unwrap_or(full).to_string_lossy().to_string();
    };
    match &mut f.atmosphere {
        AtmosphereFile::Sounding(s) => absolute(&mut s.path),
        AtmosphereFile::Gfs(g) => g.paths.iter_mut().for_each(absolute),
        AtmosphereFile::Ensemble(e) => e.members.iter_mut().flat_map(|m| &mut m.paths).for_each(absolute),
        AtmosphereFile::Ussa1976 { .. } => {}
    }
    match &mut f.wind {
        WindFile::Sounding(s) => absolute(&mut s.path),
        WindFile::Gfs(g) => g.paths.iter_mut().for_each(absolute),
        WindFile::Ensemble(e) => e.members.iter_mut().flat_map(|m| &mut m.paths).for_each(absolute),
        WindFile::PaperFit {} | WindFile::Table { .. } => {}
    }
    if let Some(t) = &mut f.terrain {
        absolute(&mut t.hgt_dir);
    }
    if let Some(onboard) = f.perturbation.as_mut().and_then(|p| p.flight_computer.as_deref_mut()) {
        absolute_paths(onboard, base);
    }
}

/// How the embedded scenario is named in messages and summaries.
const EMBEDDED_NAME: &str = "<embedded paper-table1.json>";

/// A Monte Carlo run's draws written into a scenario file (its `perturbation` block): the drag
/// scale and the wind perturbation, each in [0.1, 10] (speed scales in [0, 10]) and direction
/// offsets in [−3600°, 3600°]; the band height [100, 1e5] m, 1 to 1000 bands; the hopper's flow
/// scale (delivered over commanded ballast flow) in [0, 10].
fn perturbation(
    v: &Validator<'_>,
    p: Option<&PerturbationFile>,
) -> Result<(f64, f64, Option<WindPerturbation>), ZpbError> {
    let Some(p) = p else { return Ok((1.0, 1.0, None)) };
    let drag = match p.drag_scale {
        Some(k) => v.range("perturbation.drag_scale", k, Interval::closed(0.1, 10.0), "")?,
        None => 1.0,
    };
    let flow = match p.ballast_flow_scale {
        Some(k) => v.range("perturbation.ballast_flow_scale", k, Interval::closed(0.0, 10.0), "")?,
        None => 1.0,
    };
    let Some(w) = &p.wind else { return Ok((drag, flow, None)) };
    let scale = Interval::closed(0.0, 10.0);
    let turn = Interval::closed(-3600.0, 3600.0);
    v.range("perturbation.wind.speed_scale", w.speed_scale, scale, "")?;
    v.range("perturbation.wind.direction_offset_deg", w.direction_offset_deg, turn, "degrees")?;
    v.range("perturbation.wind.band_m", w.band_m, Interval::closed(100.0, 1.0e5), "m")?;
    if w.bands.is_empty() || w.bands.len() > 1000 {
        return Err(v.fail("perturbation.wind.bands", w.bands.len(), "needs 1 to 1000 bands"));
    }
    for (k, b) in w.bands.iter().enumerate() {
        v.range(&format!("perturbation.wind.bands[{k}].speed_scale"), b.speed_scale, scale, "")?;
        v.range(
            &format!("perturbation.wind.bands[{k}].direction_offset_deg"),
            b.direction_offset_deg,
            turn,
            "degrees",
        )?;
    }
    let bands = w.bands.iter().map(|b| (b.speed_scale, b.direction_offset_deg)).collect();
    Ok((drag, flow, Some(WindPerturbation::new(w.speed_scale, w.direction_offset_deg, w.band_m, bands))))
}

/// The field of the flight computer's model in a scenario file.
const FLIGHT_COMPUTER_FIELD: &str = "perturbation.flight_computer";

/// The flight computer's model a scenario file gives (`perturbation.flight_computer`): a scenario
/// of its own, validated as one (its relative file names from the same folder; the weather files
/// already read are not read again when it has the same launch, time limit and weather), its errors naming their fields under `perturbation.flight_computer`;
/// it may not name a model of its own.
fn flight_computer(
    v: &Validator<'_>,
    f: &ScenarioFile,
    base: &Path,
    gfs: &GfsCache,
) -> Result<Option<Arc<FlightSetup>>, ZpbError> {
    let Some(onboard) = f.perturbation.as_ref().and_then(|p| p.flight_computer.as_deref()) else { return Ok(None) };
    if onboard.perturbation.as_ref().is_some_and(|p| p.flight_computer.is_some()) {
        return Err(v.fail(
            &format!("{FLIGHT_COMPUTER_FIELD}.perturbation.flight_computer"),
            "{…}",
            "the flight computer's model has no flight computer of its own: leave it out",
        ));
    }
    let model = Scenario::validate(v.path, onboard.clone(), base, gfs.nested(f))
        .map_err(|e| within(FLIGHT_COMPUTER_FIELD, e))?;
    Ok(Some(Arc::new(model.setup)))
}

/// `e` with the field it names (if it names one) as a field inside `parent`.
fn within(parent: &str, e: ZpbError) -> ZpbError {
    match e {
        ZpbError::Invalid { path, field, value, rule } => {
            ZpbError::Invalid { path, field: format!("{parent}.{field}"), value, rule }
        }
        ZpbError::Input { path, field, value, source } => {
            ZpbError::Input { path, field: format!("{parent}.{field}"), value, source }
        }
        e => e,
    }
}

/// A Monte Carlo run's actuator faults written into a scenario file (`perturbation.faults`): each
/// duration in (0, 86 400] s as `dispersions.faults` allows, the jam's start in [0, 86 400] s.
fn faults(v: &Validator<'_>, f: Option<&FaultsFile>) -> Result<ActuatorFaults, ZpbError> {
    let Some(f) = f else { return Ok(ActuatorFaults::default()) };
    let d = Interval::left_open(0.0, 86_400.0);
    let duration = |name: &str, x: Option<f64>| x.map_or(Ok(0.0), |s| v.range(name, s, d, "s"));
    Ok(ActuatorFaults {
        valve_stuck_closed_s: duration("perturbation.faults.valve_stuck_closed_s", f.valve_stuck_closed_s)?,
        valve_stuck_open_s: duration("perturbation.faults.valve_stuck_open_s", f.valve_stuck_open_s)?,
        ballast_jam: match f.ballast_jam {
            Some(j) => Some(BallastJam {
                start_s: v.range(
                    "perturbation.faults.ballast_jam.start_s",
                    j.start_s,
                    Interval::closed(0.0, 86_400.0),
                    "s",
                )?,
                duration_s: v.range("perturbation.faults.ballast_jam.duration_s", j.duration_s, d, "s")?,
            }),
            None => None,
        },
    })
}

/// A Monte Carlo run's lead-time wind error written into a scenario file (`perturbation.wind_error`):
/// standard deviations in [0, 50] m/s at leads in [0, 1000 h] s that increase, the band height
/// [100, 1e5] m, 1 to 1000 bands of standard-normal draws in [−100, 100]. The lead time counts from
/// the wind forecast's latest run, so the wind must be a forecast whose GRIB2 files give it.
fn wind_error(
    v: &Validator<'_>,
    e: Option<&WindErrorFile>,
    wind: &Wind,
) -> Result<Option<LeadTimeWindError>, ZpbError> {
    let Some(e) = e else { return Ok(None) };
    let Some(run_unix_s) = (match wind {
        Wind::Gfs(f) => f.latest_run_unix_s(),
        Wind::Profile(_) => None,
    }) else {
        return Err(v.fail(
            "perturbation.wind_error",
            "{…}",
            "the error grows from the wind forecast's run: the wind must be a forecast whose GRIB2 files give the run (`kind` `gfs` or `ensemble`)",
        ));
    };
    let rows = &e.sd_by_lead;
    if rows.is_empty() || rows.len() > 1000 {
        return Err(v.fail("perturbation.wind_error.sd_by_lead", rows.len(), "needs 1 to 1000 rows"));
    }
    for (k, r) in rows.iter().enumerate() {
        let field = format!("perturbation.wind_error.sd_by_lead[{k}]");
        v.range(&format!("{field}.lead_s"), r.lead_s, Interval::closed(0.0, 1000.0 * 3600.0), "s")?;
        v.range(&format!("{field}.sd_m_s"), r.sd_m_s, Interval::closed(0.0, MAX_LEAD_ERROR_M_S), "m/s")?;
        if k > 0 && r.lead_s <= rows[k - 1].lead_s {
            return Err(v.fail(
                &format!("{field}.lead_s"),
                r.lead_s,
                format!("lead times must increase (the row before gives {} s)", rows[k - 1].lead_s),
            ));
        }
    }
    v.range("perturbation.wind_error.band_m", e.band_m, Interval::closed(100.0, 1.0e5), "m")?;
    if e.bands.is_empty() || e.bands.len() > 1000 {
        return Err(v.fail("perturbation.wind_error.bands", e.bands.len(), "needs 1 to 1000 bands"));
    }
    let draw = Interval::closed(-100.0, 100.0);
    for (k, b) in e.bands.iter().enumerate() {
        v.range(&format!("perturbation.wind_error.bands[{k}].east"), b.east, draw, "")?;
        v.range(&format!("perturbation.wind_error.bands[{k}].north"), b.north, draw, "")?;
    }
    Ok(Some(LeadTimeWindError {
        run_unix_s,
        sd_by_lead: rows.iter().map(|r| (r.lead_s, r.sd_m_s)).collect(),
        band_m: e.band_m,
        bands: e.bands.iter().map(|b| (b.east, b.north)).collect(),
    }))
}

fn optics(v: &Validator<'_>, f: &ScenarioFile) -> Result<FilmOptics, ZpbError> {
    let o = &f.balloon.optics;
    for (name, val) in [
        ("balloon.optics.solar_absorptivity", o.solar_absorptivity),
        ("balloon.optics.solar_transmissivity", o.solar_transmissivity),
        ("balloon.optics.ir_absorptivity", o.ir_absorptivity),
        ("balloon.optics.ir_transmissivity", o.ir_transmissivity),
    ] {
        v.range(name, val, Interval::closed(0.0, 1.0), "")?;
    }
    v.range("balloon.optics.ir_emissivity", o.ir_emissivity, Interval::left_open(0.0, 1.0), "")?;
    for (band, a, t) in
        [("solar", o.solar_absorptivity, o.solar_transmissivity), ("ir", o.ir_absorptivity, o.ir_transmissivity)]
    {
        let field = format!("balloon.optics.{band}_absorptivity + {band}_transmissivity");
        if a + t > 1.0 + 1e-12 {
            return Err(v.fail(&field, a + t, "must be at most 1 (the rest is reflected)"));
        }
        if a + t < MIN_ABSORBED_OR_TRANSMITTED {
            return Err(v.fail(
                &field,
                a + t,
                format!("must be at least {MIN_ABSORBED_OR_TRANSMITTED}: a film that reflects everything makes the inner reflections r/(1 − r) of eq 14 infinite"),
            ));
        }
    }
    Ok(FilmOptics {
        solar_absorptivity: o.solar_absorptivity,
        solar_transmissivity: o.solar_transmissivity,
        ir_absorptivity: o.ir_absorptivity,
        ir_transmissivity: o.ir_transmissivity,
        ir_emissivity: o.ir_emissivity,
    })
}

fn balloon_system(v: &Validator<'_>, f: &ScenarioFile) -> Result<BalloonSystem, ZpbError> {
    let b = &f.balloon;
    v.positive("balloon.design_volume_m3", b.design_volume_m3, 5.0e6, "m³")?;
    v.positive("balloon.film_mass_kg", b.film_mass_kg, 1.0e5, "kg")?;
    let min_film_kg = MIN_FILM_AREAL_DENSITY_KG_M2 * Size::of(b.design_volume_m3).surface_area_m2();
    if b.film_mass_kg < min_film_kg {
        return Err(v.fail(
            "balloon.film_mass_kg",
            b.film_mass_kg,
            format!("must be at least {min_film_kg} kg for this envelope ({MIN_FILM_AREAL_DENSITY_KG_M2} kg/m² of its design surface: a lighter film's heat balance is too stiff to integrate)"),
        ));
    }
    v.range(
        "balloon.film_specific_heat_J_kg_K",
        b.film_specific_heat_j_kg_k,
        Interval::closed(100.0, 1.0e4),
        "J/(kg K)",
    )?;
    check_film_integrable(v, f)?;
    let optics = optics(v, f)?;
    let valves = &b.valves;
    if valves.count > 16 {
        return Err(v.fail("balloon.valves.count", valves.count, "must be in [0, 16]"));
    }
    v.positive("balloon.valves.diameter_m", valves.diameter_m, 5.0, "m")?;
    v.positive("balloon.valves.discharge_coefficient", valves.discharge_coefficient, 1.0, "")?;
    let p = &f.payload;
    v.positive("payload.suspended_mass_kg", p.suspended_mass_kg, 1.0e5, "kg")?;
    v.range(
        "payload.ballast_kg",
        p.ballast_kg,
        Interval::right_open(0.0, p.suspended_mass_kg),
        "kg (ballast is part of the suspended mass)",
    )?;
    if let DragModel::Constant { cd } = f.drag {
        v.positive("drag.cd", cd, 10.0, "")?;
    }
    Ok(BalloonSystem::new(BalloonParameters {
        design_volume_m3: b.design_volume_m3,
        film_mass_kg: b.film_mass_kg,
        film_specific_heat_j_kg_k: b.film_specific_heat_j_kg_k,
        optics,
        valve_count: valves.count,
        valve_diameter_m: valves.diameter_m,
        valve_coefficient: valves.discharge_coefficient,
        payload_mass_kg: p.suspended_mass_kg - p.ballast_kg,
        drag: f.drag,
        form: f.model,
    }))
}

fn initial_state(v: &Validator<'_>, f: &ScenarioFile) -> Result<FlightState, ZpbError> {
    let i = &f.initial;
    v.positive("initial.helium_mass_kg", i.helium_mass_kg, 1.0e5, "kg")?;
    v.range("initial.film_temperature_K", i.film_temperature_k, Interval::closed(150.0, 350.0), "K")?;
    v.range("initial.gas_temperature_K", i.gas_temperature_k, Interval::closed(150.0, 350.0), "K")?;
    let l = &f.launch;
    v.range(
        "launch.latitude_deg",
        l.latitude_deg,
        Interval::closed(-MAX_LATITUDE_DEG, MAX_LATITUDE_DEG),
        "degrees (the wind equations are singular at the poles; flights end at this latitude)",
    )?;
    v.range("launch.longitude_deg", l.longitude_deg, Interval::right_open(-180.0, 360.0), "degrees")?;
    Ok(FlightState {
        altitude_m: f.ground.elevation_m,
        vertical_speed_m_s: 0.0,
        film_temperature_k: i.film_temperature_k,
        gas_temperature_k: i.gas_temperature_k,
        helium_mass_kg: i.helium_mass_kg,
        ballast_mass_kg: f.payload.ballast_kg,
        latitude_rad: l.latitude_deg.to_radians(),
        longitude_rad: l.longitude_deg.to_radians(),
        helium_valved_kg: 0.0,
    })
}

fn launch_time(v: &Validator<'_>, f: &ScenarioFile) -> Result<UtcInstant, ZpbError> {
    let l = &f.launch;
    UtcInstant::parse(&l.time_utc).map_err(|e| v.unusable("launch.time_utc", format!("\"{}\"", l.time_utc), e))
}

/// Every time the flight may reach, launch to launch + `time_limit_s`, must be one RFC 3339 can
/// write (years 0000–9999): a flight launched at 9999-12-31T23:00Z printed `landing_utc`
/// "10000-01-01T11:14:58Z", which no RFC 3339 reader (zpb's own included) accepts.
fn check_writable_times(v: &Validator<'_>, f: &ScenarioFile, launch: UtcInstant) -> Result<(), ZpbError> {
    let end = launch.plus_seconds(f.time_limit_s);
    if launch.is_writable() && end.is_writable() {
        return Ok(());
    }
    let latest_launch = UtcInstant::LATEST.plus_seconds(-f.time_limit_s);
    Err(v.fail(
        "launch.time_utc",
        format!("\"{}\"", f.launch.time_utc),
        format!(
            "the flight may last until launch + time_limit_s ({} s) = {end}, outside the times RFC 3339 can write ({} to {}): launch from {} to {latest_launch}",
            f.time_limit_s,
            UtcInstant::EARLIEST,
            UtcInstant::LATEST,
            UtcInstant::EARLIEST
        ),
    ))
}

/// Allowed ground elevations, m: from the Dead Sea shore (−430 m) to the highest launch sites, with
/// margin.
pub const GROUND_ELEVATION_RANGE_M: (f64, f64) = (-500.0, 6000.0);

fn ground(v: &Validator<'_>, f: &ScenarioFile) -> Result<Ground, ZpbError> {
    let g = &f.ground;
    let (lo, hi) = GROUND_ELEVATION_RANGE_M;
    v.range("ground.elevation_m", g.elevation_m, Interval::closed(lo, hi), "m")?;
    v.range("ground.temperature_K", g.temperature_k, Interval::closed(180.0, 340.0), "K")?;
    v.range("ground.albedo", g.albedo, Interval::closed(0.0, 1.0), "")?;
    v.range("ground.ir_emissivity", g.ir_emissivity, Interval::left_open(0.0, 1.0), "")?;
    Ok(Ground {
        elevation_m: g.elevation_m,
        temperature_k: g.temperature_k,
        albedo: g.albedo,
        ir_emissivity: g.ir_emissivity,
    })
}

/// A DEM launch elevation this far from `ground.elevation_m` is worth a note, m (SRTM's absolute
/// height error is 16 m at 90 % by its specification; a pad may stand on a roof or in a pit).
pub const LAUNCH_ELEVATION_NOTE_M: f64 = 50.0;

/// The optional DEM: its folder indexed (names, sizes and tags checked).
fn terrain(v: &Validator<'_>, f: &ScenarioFile, base: &Path) -> Result<Option<Arc<Dem>>, ZpbError> {
    let Some(t) = &f.terrain else { return Ok(None) };
    let dir = base.join(&t.hgt_dir);
    let dem = Dem::open(&dir, t.outside).map_err(|e| v.unusable("terrain.hgt_dir", format!("\"{}\"", t.hgt_dir), e))?;
    Ok(Some(Arc::new(dem)))
}

/// The ground model checked at the launch point (a DEM that cannot answer there under `stop`, or
/// whose tile there is unreadable, is refused), with the warnings a user needs: the ground flat
/// everywhere, or a model that differs from `ground.elevation_m` at the launch.
fn ground_warnings(
    v: &Validator<'_>,
    f: &ScenarioFile,
    model: &GroundModel,
    notes: &mut Vec<Warning>,
) -> Result<(), ZpbError> {
    let (lat, lon) = (f.launch.latitude_deg, f.launch.longitude_deg);
    let pad = f.ground.elevation_m;
    if model.is_flat() {
        notes.push(Warning::new(
            WarningCode::GroundAssumedFlat,
            format!("the ground is assumed flat at ground.elevation_m ({pad} m) everywhere: the scenario has no `terrain` DEM and its weather no surface height"),
        ));
        return Ok(());
    }
    let hgt_dir = || format!("\"{}\"", f.terrain.as_ref().map_or("", |t| t.hgt_dir.as_str()));
    let at = model.at(lat, lon).map_err(|miss| {
        v.unusable("terrain.hgt_dir", hgt_dir(), InputError::LaunchElevation { lat_deg: lat, lon_deg: lon, miss })
    })?;
    if let Some(miss) = model.dem_miss(lat, lon) {
        notes.push(Warning::new(
            WarningCode::OutsideDem,
            format!(
                "the DEM has no elevation at the launch point ({miss}); the ground there comes from {}",
                at.source.as_str()
            ),
        ));
    }
    if (at.height_m - pad).abs() > LAUNCH_ELEVATION_NOTE_M {
        let what = match at.source {
            GroundSource::Dem => "the DEM",
            GroundSource::GfsOrography => "the forecast's surface height",
            GroundSource::Flat => "the flat ground",
        };
        notes.push(Warning::new(
            WarningCode::LaunchElevationDiffers,
            format!(
                "{what} gives {:.0} m at the launch point and ground.elevation_m is {pad:.0} m; the launch is at ground.elevation_m, touchdown where the track meets the ground model",
                at.height_m
            ),
        ));
    }
    Ok(())
}

fn atmosphere(
    v: &Validator<'_>,
    f: &ScenarioFile,
    base: &Path,
    gfs: &mut GfsCache,
    notes: &mut Vec<Warning>,
) -> Result<Atmosphere, ZpbError> {
    Ok(match &f.atmosphere {
        AtmosphereFile::Ussa1976 { temperature_offset_k } => {
            v.range("atmosphere.temperature_offset_K", *temperature_offset_k, Interval::closed(-40.0, 40.0), "K")?;
            Atmosphere::Standard(Ussa1976::with_offset(*temperature_offset_k))
        }
        AtmosphereFile::Gfs(src) => Atmosphere::Gfs(gfs.load(v, "atmosphere", src, base, f, notes)?),
        AtmosphereFile::Ensemble(src) => Atmosphere::Gfs(gfs.ensemble(v, "atmosphere", src, base, f, notes)?),
        AtmosphereFile::Sounding(src) => {
            let sounding = load_sounding(v, "atmosphere", src, base)?;
            let atm = sounding.atmosphere().map_err(|e| v.unusable("atmosphere.path", &src.path, e))?;
            notes.push(Warning::new(WarningCode::SoundingLevels, format!(
                "atmosphere from {}: {} levels, {} without pressure, {} without height, {} without temperature skipped, {} dropped (pressure not falling with height); above {:.0} m it blends into USSA-1976 over {:.0} m",
                src.path, sounding.levels.len(), sounding.skipped.pressure, sounding.skipped.height, sounding.skipped.temperature, atm.dropped_levels, atm.top_m(), BLEND_DEPTH_M
            )));
            if f.ground.elevation_m < atm.bottom_m() - 100.0 {
                notes.push(Warning::new(WarningCode::GroundBelowSounding, format!("the ground ({:.0} m) is below the sounding's lowest level ({:.0} m): its lowest layer is extended down", f.ground.elevation_m, atm.bottom_m())));
            }
            Atmosphere::Sounding(atm)
        }
    })
}

fn wind_table(v: &Validator<'_>, rows: &[[f64; 3]]) -> Result<WindTable, ZpbError> {
    if rows.len() < 2 {
        return Err(v.fail("wind.rows", rows.len(), "needs at least 2 rows of [altitude_m, u_m_s, v_m_s]"));
    }
    for (k, r) in rows.iter().enumerate() {
        v.range(&format!("wind.rows[{k}][0] (altitude)"), r[0], Interval::closed(-500.0, 86_000.0), "m")?;
        v.range(&format!("wind.rows[{k}][1] (u)"), r[1], Interval::closed(-200.0, 200.0), "m/s")?;
        v.range(&format!("wind.rows[{k}][2] (v)"), r[2], Interval::closed(-200.0, 200.0), "m/s")?;
        if k > 0 && r[0] <= rows[k - 1][0] {
            return Err(v.fail(
                &format!("wind.rows[{k}][0] (altitude)"),
                r[0],
                format!("altitudes must increase strictly (previous row: {})", rows[k - 1][0]),
            ));
        }
    }
    Ok(WindTable::new(rows))
}

fn wind(
    v: &Validator<'_>,
    f: &ScenarioFile,
    base: &Path,
    gfs: &mut GfsCache,
    notes: &mut Vec<Warning>,
) -> Result<Wind, ZpbError> {
    Ok(match &f.wind {
        WindFile::Gfs(src) => Wind::Gfs(gfs.load(v, "wind", src, base, f, notes)?),
        WindFile::Ensemble(src) => Wind::Gfs(gfs.ensemble(v, "wind", src, base, f, notes)?),
        WindFile::PaperFit {} => Wind::Profile(WindProfile::PaperFit(Default::default())),
        WindFile::Table { rows } => Wind::Profile(WindProfile::Table(wind_table(v, rows)?)),
        WindFile::Sounding(src) => {
            let sounding = load_sounding(v, "wind", src, base)?;
            let table = sounding.wind_table().map_err(|e| v.unusable("wind.path", &src.path, e))?;
            notes.push(Warning::new(
                WarningCode::SoundingLevels,
                format!(
                    "wind from {}: {} levels, {} without wind or height skipped",
                    src.path,
                    sounding.levels.len(),
                    sounding.levels.iter().filter(|l| l.wind_m_s.is_none() || l.altitude_m.is_none()).count()
                ),
            ));
            sounding_warnings(f, &src.path, &sounding, table.top_m(), notes);
            Wind::Profile(WindProfile::Table(table))
        }
    })
}

/// Refuses a launch with more helium than the envelope holds at the launch pressure and gas
/// temperature: the excess would spill from the ducts on the ground, and the model (which vents only
/// in rate form, as the full balloon's volume is held) would otherwise carry it for the whole flight.
fn check_fill(v: &Validator<'_>, setup: &FlightSetup) -> Result<(), ZpbError> {
    let over = |helium_mass_kg: f64| {
        let s = FlightState { helium_mass_kg, ..setup.initial };
        fullness(setup, 0.0, &s)
    };
    let m = setup.initial.helium_mass_kg;
    if over(m) <= 0.0 {
        return Ok(());
    }
    // The largest mass that just fills the design volume (bisection; fullness grows with the mass).
    // It is printed in full: the limit named is the one checked (a rounded 7652.6 kg refused 7652.59).
    let (mut lo, mut hi) = (0.0, m);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if over(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Err(v.unusable("initial.helium_mass_kg", m, InputError::OverFilled { capacity_kg: lo }))
}

/// A sounding more than this far from the launch (time) is worth a warning, s.
pub const SOUNDING_TIME_WARNING_S: f64 = 12.0 * 3600.0;
/// A sounding more than this far from the launch (place) is worth a warning, km.
pub const SOUNDING_DISTANCE_WARNING_KM: f64 = 200.0;

/// Warnings about a wind sounding: far in time or place from the launch, and the wind held above
/// its highest level.
fn sounding_warnings(f: &ScenarioFile, path: &str, s: &Sounding, top_m: f64, notes: &mut Vec<Warning>) {
    if let (Some(t), Ok(launch)) = (s.time, UtcInstant::parse(&f.launch.time_utc)) {
        let dt_h = (launch.unix_seconds() - t.unix_seconds()) / 3600.0;
        if dt_h.abs() * 3600.0 > SOUNDING_TIME_WARNING_S {
            notes.push(Warning::new(
                WarningCode::SoundingFarInTime,
                format!("the sounding {path} was launched at {t}, {:.1} h from the flight's launch", dt_h.abs()),
            ));
        }
    }
    if s.latitude_deg.is_finite() && s.longitude_deg.is_finite() {
        let rad = |d: f64| d.to_radians();
        let d_km = earth::haversine_m(
            rad(f.launch.latitude_deg),
            rad(f.launch.longitude_deg),
            rad(s.latitude_deg),
            rad(s.longitude_deg),
        ) / 1000.0;
        if d_km > SOUNDING_DISTANCE_WARNING_KM {
            notes.push(Warning::new(
                WarningCode::SoundingFarInPlace,
                format!("the sounding {path} was made {d_km:.0} km from the launch point"),
            ));
        }
    }
    notes.push(Warning::new(
        WarningCode::WindHeldAboveTop,
        format!("above {top_m:.0} m (the sounding's highest wind) the wind is held at its top value"),
    ));
}

/// The optional parachute: drag coefficient (0, 5], canopy area (0, 1e5] m².
fn parachute(v: &Validator<'_>, f: &ScenarioFile) -> Result<Option<crate::balloon::parachute::Parachute>, ZpbError> {
    if let Some(p) = &f.parachute {
        v.positive("parachute.drag_coefficient", p.drag_coefficient, 5.0, "")?;
        v.positive("parachute.area_m2", p.area_m2, 1.0e5, "m2")?;
    }
    Ok(f.parachute)
}
