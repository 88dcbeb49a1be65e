//! Scenario files: the balloon, its load, the launch and the environment. Read with serde (unknown
//! fields rejected), then validated once into the types the simulator trusts.

use crate::atmosphere::Ussa1976;
use crate::balloon::dynamics::DragModel;
use crate::balloon::heat::FilmOptics;
use crate::environment::{Atmosphere, Wind};
use crate::environment::{Environment, Ground};
use crate::error::{read_file, read_json, Interval, Validator, ZpbError};
use crate::model::BalloonSystem;
use crate::state::FlightState;
use crate::sun::{SunEphemeris, SunModel};
use crate::time::UtcInstant;
use crate::weather::gfs::{GfsField, OutsideTime};
use crate::weather::sounding::{Sounding, SoundingFormat, BLEND_DEPTH_M};
use crate::wind::{WindProfile, WindTable};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// The paper's Table 1 scenario, built into the binary.
pub const EMBEDDED_PAPER_TABLE1: &str = include_str!("../scenarios/paper-table1.json");

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    pub balloon: BalloonFile,
    pub payload: PayloadFile,
    pub initial: InitialFile,
    pub launch: LaunchFile,
    pub ground: GroundFile,
    pub atmosphere: AtmosphereFile,
    pub wind: WindFile,
    /// Solar-position model; `noaa` when left out.
    #[serde(default)]
    pub sun: SunModel,
    /// Drag model; the Reynolds-number law of eq 44 when left out.
    #[serde(default = "default_drag")]
    pub drag: DragModel,
    /// The flight ends with outcome `time_limit` at this many seconds after launch.
    pub time_limit_s: f64,
}

fn default_drag() -> DragModel {
    DragModel::Reynolds {}
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BalloonFile {
    pub design_volume_m3: f64,
    pub film_mass_kg: f64,
    #[serde(rename = "film_specific_heat_J_kg_K")]
    pub film_specific_heat_j_kg_k: f64,
    pub optics: OpticsFile,
    pub valves: ValvesFile,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpticsFile {
    pub solar_absorptivity: f64,
    pub solar_transmissivity: f64,
    pub ir_absorptivity: f64,
    pub ir_transmissivity: f64,
    pub ir_emissivity: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValvesFile {
    pub count: u32,
    pub diameter_m: f64,
    pub discharge_coefficient: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadFile {
    /// Everything hung under the balloon, ballast included, kg.
    pub suspended_mass_kg: f64,
    /// The part of the suspended mass that is droppable ballast, kg.
    pub ballast_kg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialFile {
    pub helium_mass_kg: f64,
    #[serde(rename = "film_temperature_K")]
    pub film_temperature_k: f64,
    #[serde(rename = "gas_temperature_K")]
    pub gas_temperature_k: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// RFC 3339 instant, e.g. `2019-08-08T16:00:00Z`.
    pub time_utc: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundFile {
    pub elevation_m: f64,
    #[serde(rename = "temperature_K")]
    pub temperature_k: f64,
    pub albedo: f64,
    pub ir_emissivity: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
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
}

/// GFS GRIB2 files named by a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GfsSource {
    /// One or more files (one forecast time each), relative to the scenario file.
    pub paths: Vec<String>,
    /// `error`: refuse a flight that may outlast the forecast's valid times; `hold`: keep the nearest.
    pub outside_time: OutsideTime,
}

/// A sounding file named by a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindFile {
    /// The paper's sum-of-sines fit (eqs 31–32), 0–32 km.
    PaperFit {},
    /// Rows of [altitude m, eastward u m/s, northward v m/s], linear interpolation.
    Table { rows: Vec<[f64; 3]> },
    /// The winds of a radiosonde sounding (linear interpolation between its levels, ends held).
    Sounding(SoundingSource),
    /// The winds of a GFS forecast, in 4-D.
    Gfs(GfsSource),
}

/// The GFS field of a scenario, decoded once even when the atmosphere and the wind both name it.
#[derive(Default)]
struct GfsCache {
    loaded: Option<(Vec<String>, Arc<GfsField>)>,
}

impl GfsCache {
    fn load(
        &mut self,
        v: &Validator<'_>,
        field: &str,
        src: &GfsSource,
        base: &Path,
        f: &ScenarioFile,
        notes: &mut Vec<String>,
    ) -> Result<Arc<GfsField>, ZpbError> {
        if let Some((paths, field)) = &self.loaded {
            if *paths == src.paths {
                return Ok(field.clone());
            }
        }
        if src.paths.is_empty() {
            return Err(v.fail(&format!("{field}.paths"), "[]", "name at least one GRIB2 file"));
        }
        let mut files = Vec::new();
        for p in &src.paths {
            let full = base.join(p).to_string_lossy().to_string();
            let bytes = std::fs::read(&full).map_err(|cause| ZpbError::Io { path: full.clone(), cause })?;
            files.push((full, bytes));
        }
        let gfs = GfsField::from_files(files)
            .map_err(|e| v.fail(&format!("{field}.paths"), format!("{:?}", src.paths), e.to_string()))?;
        if !gfs.covers(f.launch.latitude_deg, f.launch.longitude_deg) {
            return Err(v.fail(
                "launch",
                format!("{}, {}", f.launch.latitude_deg, f.launch.longitude_deg),
                format!("the launch point is outside the {field} field's grid"),
            ));
        }
        let (t0, t1) = gfs.time_span_unix_s();
        let launch = UtcInstant::parse(&f.launch.time_utc).map(|t| t.unix_seconds()).unwrap_or(t0);
        let span = format!("{} to {}", UtcInstant::from_unix_seconds(t0), UtcInstant::from_unix_seconds(t1));
        match src.outside_time {
            OutsideTime::Error if launch < t0 - 1.0 || launch + f.time_limit_s > t1 + 1.0 => {
                return Err(v.fail(&format!("{field}.outside_time"), "error", format!("the forecast is valid {span} but the flight may run from launch to launch + time_limit_s; shorten time_limit_s, add forecast files, or choose `hold`")));
            }
            OutsideTime::Hold => {
                notes.push(format!("{field} from GFS, valid {span}; outside that span the nearest forecast is held"))
            }
            OutsideTime::Error => notes.push(format!("{field} from GFS, valid {span}")),
        }
        let shared = Arc::new(gfs);
        self.loaded = Some((src.paths.clone(), shared.clone()));
        Ok(shared)
    }
}

/// Reads the sounding a scenario names; errors name the field.
fn load_sounding(v: &Validator<'_>, field: &str, src: &SoundingSource, base: &Path) -> Result<Sounding, ZpbError> {
    let full = base.join(&src.path);
    let full_s = full.to_string_lossy().to_string();
    let text = read_file(&full_s)?;
    let format = match src.format {
        Some(f) => f,
        None if src.path.to_lowercase().ends_with(".csv") => SoundingFormat::WyomingCsv,
        None if text.starts_with('#') => SoundingFormat::Igra2,
        None => {
            return Err(v.fail(
                &format!("{field}.format"),
                "(left out)",
                "cannot tell the layout from the file: give `wyoming_csv` or `igra2`",
            ))
        }
    };
    let select = match &src.time_utc {
        Some(t) => Some(UtcInstant::parse(t).map_err(|e| v.fail(&format!("{field}.time_utc"), t, e.reason))?),
        None => None,
    };
    Sounding::parse(&text, format, &full_s, select)
        .map_err(|e| v.fail(&format!("{field}.path"), &src.path, e.to_string()))
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub file: ScenarioFile,
    pub system: BalloonSystem,
    pub environment: Environment,
    pub initial: FlightState,
    pub time_limit_s: f64,
    /// Things worth telling the user about the inputs (missing sounding values skipped, …).
    pub notes: Vec<String>,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn from_path(path: &str) -> Result<Self, ZpbError> {
        Self::from_json(path, &read_file(path)?)
    }

    /// The paper's Table 1 scenario (embedded copy of `scenarios/paper-table1.json`).
    pub fn embedded_default() -> Self {
        Self::from_json("<embedded paper-table1.json>", EMBEDDED_PAPER_TABLE1)
            .expect("the embedded scenario is valid (checked by a test)")
    }

    /// Parses and validates scenario JSON; `path` names the source in messages, and files the scenario
    /// names (soundings) are looked up relative to its folder.
    pub fn from_json(path: &str, text: &str) -> Result<Self, ZpbError> {
        let file: ScenarioFile = read_json(path, text, "scenario")?;
        Self::from_file_in(path, file, Path::new(path).parent().unwrap_or(Path::new(".")))
    }

    /// Validates a parsed scenario (relative file names from the working directory).
    pub fn from_file(path: &str, f: ScenarioFile) -> Result<Self, ZpbError> {
        Self::from_file_in(path, f, Path::new("."))
    }

    /// Validates a parsed scenario whose relative file names start at `base`.
    pub fn from_file_in(path: &str, f: ScenarioFile, base: &Path) -> Result<Self, ZpbError> {
        let v = Validator { path };
        let mut notes = Vec::new();
        let mut gfs = GfsCache::default();
        let b = &f.balloon;
        v.positive("balloon.design_volume_m3", b.design_volume_m3, 5.0e6, "m³")?;
        v.positive("balloon.film_mass_kg", b.film_mass_kg, 1.0e5, "kg")?;
        v.range(
            "balloon.film_specific_heat_J_kg_K",
            b.film_specific_heat_j_kg_k,
            Interval::closed(100.0, 1.0e4),
            "J/(kg K)",
        )?;
        let o = &b.optics;
        for (name, val) in [
            ("balloon.optics.solar_absorptivity", o.solar_absorptivity),
            ("balloon.optics.solar_transmissivity", o.solar_transmissivity),
            ("balloon.optics.ir_absorptivity", o.ir_absorptivity),
            ("balloon.optics.ir_transmissivity", o.ir_transmissivity),
        ] {
            v.range(name, val, Interval::closed(0.0, 1.0), "")?;
        }
        v.range("balloon.optics.ir_emissivity", o.ir_emissivity, Interval::left_open(0.0, 1.0), "")?;
        if o.solar_absorptivity + o.solar_transmissivity > 1.0 + 1e-12 {
            return Err(v.fail(
                "balloon.optics.solar_absorptivity + solar_transmissivity",
                o.solar_absorptivity + o.solar_transmissivity,
                "must be at most 1 (the rest is reflected)",
            ));
        }
        if o.ir_absorptivity + o.ir_transmissivity > 1.0 + 1e-12 {
            return Err(v.fail(
                "balloon.optics.ir_absorptivity + ir_transmissivity",
                o.ir_absorptivity + o.ir_transmissivity,
                "must be at most 1 (the rest is reflected)",
            ));
        }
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
        let i = &f.initial;
        v.positive("initial.helium_mass_kg", i.helium_mass_kg, 1.0e5, "kg")?;
        v.range("initial.film_temperature_K", i.film_temperature_k, Interval::closed(150.0, 350.0), "K")?;
        v.range("initial.gas_temperature_K", i.gas_temperature_k, Interval::closed(150.0, 350.0), "K")?;
        let l = &f.launch;
        v.range(
            "launch.latitude_deg",
            l.latitude_deg,
            Interval::closed(-89.0, 89.0),
            "degrees (the wind equations are singular at the poles)",
        )?;
        v.range("launch.longitude_deg", l.longitude_deg, Interval::right_open(-180.0, 360.0), "degrees")?;
        let launch_time = UtcInstant::parse(&l.time_utc).map_err(|e| {
            v.fail(
                "launch.time_utc",
                format!("\"{}\"", l.time_utc),
                format!("must be an RFC 3339 UTC timestamp like 2019-08-08T16:00:00Z ({})", e.reason),
            )
        })?;
        let g = &f.ground;
        v.range("ground.elevation_m", g.elevation_m, Interval::closed(-500.0, 6000.0), "m")?;
        v.range("ground.temperature_K", g.temperature_k, Interval::closed(180.0, 340.0), "K")?;
        v.range("ground.albedo", g.albedo, Interval::closed(0.0, 1.0), "")?;
        v.range("ground.ir_emissivity", g.ir_emissivity, Interval::left_open(0.0, 1.0), "")?;
        let atmosphere = match &f.atmosphere {
            AtmosphereFile::Ussa1976 { temperature_offset_k } => {
                v.range("atmosphere.temperature_offset_K", *temperature_offset_k, Interval::closed(-40.0, 40.0), "K")?;
                Atmosphere::Standard(Ussa1976::with_offset(*temperature_offset_k))
            }
            AtmosphereFile::Gfs(src) => Atmosphere::Gfs(gfs.load(&v, "atmosphere", src, base, &f, &mut notes)?),
            AtmosphereFile::Sounding(src) => {
                let sounding = load_sounding(&v, "atmosphere", src, base)?;
                let atm = sounding.atmosphere().map_err(|e| v.fail("atmosphere.path", &src.path, e))?;
                notes.push(format!(
                    "atmosphere from {}: {} levels, {} without pressure, {} without height, {} without temperature skipped, {} dropped (pressure not falling with height); above {:.0} m it blends into USSA-1976 over {:.0} m",
                    src.path, sounding.levels.len(), sounding.skipped.pressure, sounding.skipped.height, sounding.skipped.temperature, atm.dropped_levels, atm.top_m(), BLEND_DEPTH_M
                ));
                if g.elevation_m < atm.bottom_m() - 100.0 {
                    notes.push(format!("the ground ({:.0} m) is below the sounding's lowest level ({:.0} m): its lowest layer is extended down", g.elevation_m, atm.bottom_m()));
                }
                Atmosphere::Sounding(atm)
            }
        };
        let wind = match &f.wind {
            WindFile::Gfs(src) => Wind::Gfs(gfs.load(&v, "wind", src, base, &f, &mut notes)?),
            WindFile::PaperFit {} => Wind::Profile(WindProfile::PaperFit(Default::default())),
            WindFile::Table { rows } => {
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
                Wind::Profile(WindProfile::Table(WindTable::new(rows)))
            }
            WindFile::Sounding(src) => {
                let sounding = load_sounding(&v, "wind", src, base)?;
                let table = sounding.wind_table().map_err(|e| v.fail("wind.path", &src.path, e))?;
                notes.push(format!(
                    "wind from {}: {} levels, {} without wind or height skipped",
                    src.path,
                    sounding.levels.len(),
                    sounding.levels.iter().filter(|l| l.wind_m_s.is_none() || l.altitude_m.is_none()).count()
                ));
                Wind::Profile(WindProfile::Table(table))
            }
        };
        if let DragModel::Constant { cd } = f.drag {
            v.positive("drag.cd", cd, 10.0, "")?;
        }
        v.positive("time_limit_s", f.time_limit_s, 30.0 * 86_400.0, "s")?;

        let valve_area_m2 = f64::from(valves.count) * std::f64::consts::PI * valves.diameter_m.powi(2) / 4.0;
        let system = BalloonSystem {
            design_volume_m3: b.design_volume_m3,
            design_size: crate::balloon::geometry::Size::of(b.design_volume_m3),
            film_mass_kg: b.film_mass_kg,
            film_specific_heat_j_kg_k: b.film_specific_heat_j_kg_k,
            optics: FilmOptics {
                solar_absorptivity: o.solar_absorptivity,
                solar_transmissivity: o.solar_transmissivity,
                ir_absorptivity: o.ir_absorptivity,
                ir_transmissivity: o.ir_transmissivity,
                ir_emissivity: o.ir_emissivity,
            },
            valve_area_m2,
            valve_coefficient: valves.discharge_coefficient,
            payload_mass_kg: p.suspended_mass_kg - p.ballast_kg,
            drag: f.drag,
            drag_scale: 1.0,
            adiabatic_gas: false,
        };
        let environment = Environment {
            atmosphere,
            wind,
            sun: SunEphemeris::new(f.sun, launch_time, f.time_limit_s),
            launch_time,
            wind_perturbation: None,
            ground: Ground {
                elevation_m: g.elevation_m,
                temperature_k: g.temperature_k,
                albedo: g.albedo,
                ir_emissivity: g.ir_emissivity,
            },
        };
        let initial = FlightState {
            altitude_m: g.elevation_m,
            vertical_speed_m_s: 0.0,
            film_temperature_k: i.film_temperature_k,
            gas_temperature_k: i.gas_temperature_k,
            helium_mass_kg: i.helium_mass_kg,
            ballast_mass_kg: p.ballast_kg,
            latitude_rad: l.latitude_deg.to_radians(),
            longitude_rad: l.longitude_deg.to_radians(),
            helium_valved_kg: 0.0,
        };
        let time_limit_s = f.time_limit_s;
        Ok(Self { file: f, system, environment, initial, time_limit_s, notes })
    }

    /// Launch latitude and longitude, degrees.
    pub fn launch_deg(&self) -> (f64, f64) {
        (self.file.launch.latitude_deg, self.file.launch.longitude_deg)
    }

    /// A copy with the initial helium mass replaced (validated like the file's value).
    pub fn with_helium_mass(&self, helium_mass_kg: f64) -> Result<Self, ZpbError> {
        let mut f = self.file.clone();
        f.initial.helium_mass_kg = helium_mass_kg;
        Self::from_file("<modified scenario>", f)
    }
}
