//! The `zpb` command line: a thin layer over the library.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use zpb::analysis::{bench, montecarlo, robust, sweeps, weather};
use zpb::config::mission::Mission;
use zpb::output::files::{
    write_file, write_flight, write_montecarlo, write_montecarlo_pictures, write_pictures, write_plan, OutDir,
};
use zpb::output::progress::wanted;
use zpb::output::weather_table::Units;
use zpb::output::{text, Series};
use zpb::planner::{ballast_rate, calibrate, optimize};
use zpb::{Scenario, Strategy};

#[derive(Parser)]
#[command(name = "zpb", version, about = "Flight prediction and recovery planning for zero-pressure balloons")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly one scenario (default: the paper's Table 1 baseline, embedded) and summarise the flight.
    Simulate {
        /// Scenario file (JSON); the embedded paper-table1 scenario when left out.
        scenario: Option<PathBuf>,
        /// Strategy file (JSON); uncontrolled flight when left out.
        #[arg(long)]
        strategy: Option<PathBuf>,
        /// Print exactly one JSON object (the summary) on stdout.
        #[arg(long)]
        json: bool,
        /// Also write summary.json, trajectory.csv and trajectory.geojson into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Plan a mission: choose valve timing, ballast drop altitude and rates within the mission's limits.
    Plan {
        /// Mission file (JSON), e.g. strategies/mission-a.json.
        mission: PathBuf,
        /// Print one JSON object: strategy, summary, requirements, feasible, iterations, evaluations.
        #[arg(long)]
        json: bool,
        /// Also write strategy.json, scenario.json, summary.json and the trajectory into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// No progress on stderr.
        #[arg(long)]
        quiet: bool,
    },
    /// The softest-landing ballast rate for the paper's strategy with a drop at the given altitude.
    BallastRate {
        /// Start dropping ballast (and close the valve) when descending through this altitude, m.
        #[arg(long, value_name = "M")]
        drop_altitude: f64,
        /// Float duration before the valve opens, minutes.
        #[arg(long, value_name = "MIN", default_value_t = 30.0)]
        float_min: f64,
        /// Scenario file; the embedded paper-table1 scenario when left out.
        scenario: Option<PathBuf>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Calibrate the apex-valve diameter (count and coefficient fixed) so that the softest ballast rate
    /// of a reference mission equals a target (default: the paper's Mission A, 1.023 kg/s).
    CalibrateValve {
        /// The softest-landing rate to reach, kg/s (default: the paper's Mission A).
        #[arg(long, default_value_t = calibrate::CALIBRATION_MISSION.row().rate_kg_s)]
        target_rate: f64,
        /// Ballast drop altitude of the reference mission, m.
        #[arg(long, default_value_t = calibrate::CALIBRATION_MISSION.row().drop_altitude_m)]
        drop_altitude: f64,
        /// Float time of the reference mission, minutes.
        #[arg(long, default_value_t = calibrate::CALIBRATION_MISSION.row().float_min)]
        float_min: f64,
        /// Scenario file; the embedded paper-table1 scenario when left out.
        scenario: Option<PathBuf>,
    },
    /// Show the weather profile the simulator will use (altitude, pressure, temperature, u, v, speed,
    /// direction) from a sounding or a GFS GRIB2 file, so that the data can be checked before a flight;
    /// `zpb weather fetch` downloads a GFS forecast.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Weather {
        #[command(subcommand)]
        fetch: Option<WeatherCommand>,
        /// University of Wyoming CSV (.csv), IGRA2 (starts with `#`) or GRIB2 (starts with `GRIB`).
        #[arg(required = true)]
        file: Option<PathBuf>,
        /// GRIB2: latitude of the column, degrees.
        #[arg(long, allow_hyphen_values = true)]
        lat: Option<f64>,
        /// GRIB2: longitude of the column, degrees.
        #[arg(long, allow_hyphen_values = true)]
        lon: Option<f64>,
        /// IGRA2: the nominal time of the sounding to show; GRIB2: the valid time.
        #[arg(long)]
        time: Option<String>,
        /// Output layout.
        #[arg(long, value_enum, default_value_t = TableFormat::Md)]
        format: TableFormat,
        /// Units: `si` (Pa, K, m/s) or `operator` (hPa, °C, knots); altitude in metres either way.
        #[arg(long, value_enum, default_value_t = WeatherUnits::Si)]
        units: WeatherUnits,
        /// The ground (launch elevation), m: levels below it are flagged. Default: a GFS file's
        /// surface height at the point, when the file has one.
        #[arg(long, value_name = "M", allow_hyphen_values = true)]
        ground_m: Option<f64>,
    },
    /// Monte Carlo dispersion of a mission's plan: landing footprint, probability of staying inside
    /// the airspace, percentiles, worst runs with their seeds.
    Montecarlo {
        /// Mission file; its `dispersions` (or the defaults) set the uncertainties.
        mission: PathBuf,
        #[arg(long, default_value_t = 1000)]
        runs: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Strategy to disperse; without it the mission is planned first.
        #[arg(long)]
        strategy: Option<PathBuf>,
        /// Fly run RUN of seed SEED alone and print its summary (replays a worst run).
        #[arg(long, value_name = "RUN")]
        replay: Option<u64>,
        #[arg(long)]
        json: bool,
        /// Write montecarlo.json, landings.csv and landings.geojson (or, with --replay, the run's flight files) into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[arg(long)]
        quiet: bool,
    },
    /// Briefing tables: ballast rate by drop altitude and float time; launch-time and helium studies.
    Table {
        #[command(subcommand)]
        kind: TableKind,
    },
    /// Time the full baseline flight (release build: `cargo run --release -- bench`).
    Bench {
        /// Number of timed flights.
        #[arg(long, default_value_t = 200)]
        runs: usize,
    },
    /// Regenerate the tables and files under results/ (baseline, missions, sweeps). Run from the
    /// repository root: the mission files are read from strategies/.
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Folder with mission-a … mission-d and mission-free.json.
        #[arg(long, default_value = "strategies")]
        missions: PathBuf,
        /// No progress on stderr.
        #[arg(long)]
        quiet: bool,
    },
}

#[derive(Subcommand)]
enum WeatherCommand {
    /// Download a GFS forecast for a flight from the NOMADS GRIB filter.
    ///
    /// The fields zpb flies through (HGT, TMP, UGRD, VGRD on isobaric levels, and the surface height)
    /// for a box around the launch, one model run and its forecast hours. Resumable: files already in DIR and verified are kept; each new file is
    /// verified (GRIB2, the fields and levels asked for, valid at run + hour, covering the launch and
    /// the box) before it takes its name. Writes DIR/gfs-source.json (the scenario block) and, with
    /// --scenario, DIR/scenario.json ready for `zpb simulate`.
    Fetch(Box<FetchArgs>),
}

/// Units of the `zpb weather` table.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum WeatherUnits {
    /// Pa, K, m/s
    Si,
    /// hPa, °C, knots
    Operator,
}

/// GFS grid spacing (one NOMADS filter each).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum GfsGrid {
    /// 0.25° (filter_gfs_0p25.pl)
    #[value(name = "0p25")]
    Deg0p25,
    /// 0.5° (filter_gfs_0p50.pl)
    #[value(name = "0p50")]
    Deg0p50,
    /// 1° (filter_gfs_1p00.pl)
    #[value(name = "1p00")]
    Deg1p00,
}

/// What the written GFS source does when the flight outlasts the downloaded forecast hours.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OutsideTimeArg {
    /// Refuse a scenario that may fly outside the valid times.
    Error,
    /// Hold the nearest forecast.
    Hold,
}

/// The options of `zpb weather fetch`.
#[derive(clap::Args)]
struct FetchArgs {
    /// Model run (cycle) in UTC: 2026-12-13T00Z (runs start at 00, 06, 12 and 18 UTC).
    #[arg(long)]
    run: String,
    /// Forecast hours: START:END:STEP with END included (0:24:3), or a list (0,3,6); each 0–384.
    #[arg(long)]
    hours: String,
    /// Launch latitude, degrees north; every file must cover the launch.
    #[arg(long, allow_hyphen_values = true)]
    lat: f64,
    /// Launch longitude, degrees east.
    #[arg(long, allow_hyphen_values = true)]
    lon: f64,
    /// Download the box reaching this far from the launch in every direction, km (widened to whole
    /// grid steps). Give it or --box.
    #[arg(
        long,
        value_name = "KM",
        allow_hyphen_values = true,
        required_unless_present = "area",
        conflicts_with = "area"
    )]
    radius_km: Option<f64>,
    /// Download this box instead of --radius-km: SOUTH,NORTH,WEST,EAST in degrees.
    #[arg(long = "box", value_name = "S,N,W,E", allow_hyphen_values = true)]
    area: Option<String>,
    /// Grid spacing of the forecast.
    #[arg(long, value_enum, default_value_t = GfsGrid::Deg0p25)]
    grid: GfsGrid,
    /// Isobaric levels, hPa, comma-separated; the default is the 31 GFS levels 1000–1 hPa.
    #[arg(long, value_name = "HPA,…")]
    levels: Option<String>,
    /// Folder for the files (created if needed).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// A scenario to copy to DIR/scenario.json with its atmosphere and wind taken from the downloaded
    /// files (checked as `zpb simulate` would).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// What the written GFS source does outside the downloaded valid times.
    #[arg(long, value_enum, default_value_t = OutsideTimeArg::Error)]
    outside_time: OutsideTimeArg,
    /// Folder of the filter CGI (a mirror, or a test server on 127.0.0.1).
    #[arg(long, value_name = "URL", default_value = zpb::environment::weather::fetch::NOMADS_FILTER_BASE)]
    base_url: String,
    /// Attempts after a failed one (timeouts, dropped connections, 5xx, bad files), per file.
    #[arg(long, default_value_t = 3)]
    retries: u32,
    /// Wait before the first retry, s; doubled before each next one.
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    retry_wait_s: f64,
    /// Connect, response and per-read timeout, s.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    timeout_s: f64,
    /// No progress on stderr.
    #[arg(long)]
    quiet: bool,
}

#[derive(Subcommand)]
enum TableKind {
    /// Softest-landing ballast rate, ballast used, landing speed, range, farthest distance and flight
    /// time for each float time and drop altitude (the paper's strategy).
    Ballast {
        /// Drop altitudes, m: from:to:step or a,b,c.
        #[arg(long, default_value = "6000:12000:1000")]
        drop_altitudes: String,
        /// Float times, minutes: a,b,c.
        #[arg(long, default_value = "30,60")]
        float_min: String,
        #[command(flatten)]
        common: TableOptions,
    },
    /// One flight per launch time (UTC, comma-separated).
    LaunchTime {
        #[arg(long, default_value = "2019-08-08T16:00Z,2019-08-08T22:00Z,2019-08-09T04:00Z")]
        times: String,
        #[arg(long)]
        strategy: Option<PathBuf>,
        #[command(flatten)]
        common: TableOptions,
    },
    /// One flight per initial helium mass (kg, comma-separated or from:to:step).
    Helium {
        #[arg(long, default_value = "626,676,726")]
        masses: String,
        #[arg(long)]
        strategy: Option<PathBuf>,
        #[command(flatten)]
        common: TableOptions,
    },
}

/// Options every table takes.
#[derive(clap::Args)]
struct TableOptions {
    /// Scenario file; the embedded paper-table1 scenario when left out.
    scenario: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = TableFormat::Md)]
    format: TableFormat,
    /// No progress on stderr.
    #[arg(long)]
    quiet: bool,
    /// Also write table.md, table.csv and SVG plots (and KML/GeoJSON for flights) into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

fn print_table(t: &sweeps::Table, format: TableFormat) -> Result<String> {
    let mut shown = String::new();
    match format {
        TableFormat::Md => shown.push_str(&t.markdown()),
        TableFormat::Csv => shown.push_str(&t.csv()),
        TableFormat::Json => shown.push_str(&(serde_json::to_string(&t.json())? + "\n")),
    }
    Ok(shown)
}

fn load_strategy(path: &Option<PathBuf>) -> Result<Strategy> {
    Ok(match path {
        Some(p) => Strategy::from_path(&p.to_string_lossy())?,
        None => Strategy::None {},
    })
}

/// A strategy file checked against the scenario it will fly (latency, parachute).
fn load_strategy_for(path: &Option<PathBuf>, scenario: &Scenario) -> Result<Strategy> {
    let s = load_strategy(path)?;
    s.check_for(&path.as_ref().map(|p| p.to_string_lossy().to_string()).unwrap_or_default(), scenario)?;
    Ok(s)
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TableFormat {
    Md,
    Csv,
    Json,
}

fn load_scenario(path: &Option<PathBuf>) -> Result<Scenario> {
    let s = match path {
        Some(p) => Scenario::from_path(&p.to_string_lossy())?,
        None => Scenario::embedded_default(),
    };
    print_notes(&s);
    Ok(s)
}

fn load_mission(path: &std::path::Path) -> Result<Mission> {
    let m = Mission::from_path(&path.to_string_lossy())?;
    print_notes(&m.scenario);
    Ok(m)
}

/// Notes about the inputs (e.g. missing sounding values skipped) go to stderr.
fn print_notes(s: &Scenario) {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
}

fn simulate(scenario: Option<PathBuf>, strategy: Option<PathBuf>, json: bool, out: Option<PathBuf>) -> Result<String> {
    let mut shown = String::new();
    let scenario = load_scenario(&scenario)?;
    let strategy = load_strategy_for(&strategy, &scenario)?;
    let (flight, summary) = zpb::fly(&scenario, &strategy)?;
    for w in flight.warnings.iter().cloned().chain(text::landing_warning(&summary)) {
        eprintln!("warning: {w}");
    }
    if let Some(target) = &out {
        let staged = OutDir::open(target)?;
        let dir = staged.path();
        write_flight(dir, &scenario, &flight, &summary)
            .with_context(|| format!("writing results into {}", target.display()))?;
        let series = [Series { label: scenario.file.name.clone(), scenario: &scenario, flight: &flight }];
        write_pictures(dir, &scenario.file.name, &series, None)?;
        staged.commit()?;
    }
    if json {
        shown.push_str(&(serde_json::to_string(&summary)? + "\n"));
    } else {
        shown.push_str(&text::readable_summary(&scenario, &summary));
        if let Some(dir) = &out {
            shown.push_str(&(format!("files written to {}", dir.display()) + "\n"));
        }
    }
    Ok(shown)
}

fn plan(mission: PathBuf, json: bool, out: Option<PathBuf>, quiet: bool) -> Result<String> {
    let mut shown = String::new();
    let mission = load_mission(&mission)?;
    if mission.file.robust.is_some() {
        return robust_plan(&mission, json, out, quiet);
    }
    let result = optimize::plan(&mission, wanted(quiet))?;
    if let Some(w) = text::landing_warning(&result.summary) {
        eprintln!("warning: the plan's {w}");
    }
    if let Some(target) = &out {
        let staged = OutDir::open(target)?;
        let dir = staged.path();
        let (flight, _) = zpb::fly(&mission.scenario, &result.strategy)?;
        write_plan(dir, &mission, &result, &flight)?;
        let (free, _) = zpb::fly(&mission.scenario, &Strategy::None {})?;
        let series = [
            Series { label: "planned".into(), scenario: &mission.scenario, flight: &flight },
            Series { label: "uncontrolled".into(), scenario: &mission.scenario, flight: &free },
        ];
        write_pictures(dir, &mission.file.name, &series, Some(&mission.airspace))?;
        staged.commit()?;
    }
    if json {
        shown.push_str(&(serde_json::to_string(&result)? + "\n"));
    } else {
        shown.push_str(&text::readable_plan(&mission.scenario, &result));
    }
    Ok(shown)
}

fn robust_plan(mission: &Mission, json: bool, out: Option<PathBuf>, quiet: bool) -> Result<String> {
    let result = robust::plan(mission, wanted(quiet))?;
    if let Some(w) = text::landing_warning(&result.plan.summary) {
        eprintln!("warning: the plan's {w}");
    }
    if let Some(target) = &out {
        let staged = OutDir::open(target)?;
        let dir = staged.path();
        let (flight, _) = zpb::fly(&mission.scenario, &result.plan.strategy)?;
        write_plan(dir, mission, &result.plan, &flight)?;
        write_file(dir, "plan.json", &(serde_json::to_string_pretty(&result)? + "\n"))?;
        let series = [Series { label: "robust plan".into(), scenario: &mission.scenario, flight: &flight }];
        write_pictures(dir, &mission.file.name, &series, Some(&mission.airspace))?;
        staged.commit()?;
    }
    Ok(if json {
        serde_json::to_string(&result)? + "\n"
    } else {
        text::readable_robust_plan(&mission.scenario, &result)
    })
}

fn ballast_rate(drop_altitude: f64, float_min: f64, scenario: Option<PathBuf>, json: bool) -> Result<String> {
    let mut shown = String::new();
    let scenario = load_scenario(&scenario)?;
    if !(float_min.is_finite() && float_min >= 0.0) {
        anyhow::bail!("--float-min = {float_min}: must be a number of minutes >= 0");
    }
    let a = ballast_rate::softest_rate(&scenario, drop_altitude, float_min * 60.0)?;
    if json {
        shown.push_str(&(serde_json::to_string(&a)? + "\n"));
    } else {
        shown.push_str(&text::readable_ballast_rate(&a));
    }
    Ok(shown)
}

fn calibrate_valve(target_rate: f64, drop_altitude: f64, float_min: f64, scenario: Option<PathBuf>) -> Result<String> {
    let mut shown = String::new();
    let scenario = load_scenario(&scenario)?;
    let c = calibrate::valve_diameter_for_rate(&scenario, target_rate, drop_altitude, float_min * 60.0, (0.05, 2.0))?;
    shown.push_str(&(serde_json::to_string_pretty(&c)? + "\n"));
    Ok(shown)
}

/// The options of `zpb weather FILE`.
struct WeatherArgs {
    file: PathBuf,
    lat: Option<f64>,
    lon: Option<f64>,
    time: Option<String>,
    format: TableFormat,
    units: WeatherUnits,
    ground_m: Option<f64>,
}

fn weather(a: WeatherArgs) -> Result<String> {
    let profile = weather::profile(&a.file.to_string_lossy(), a.lat, a.lon, a.time.as_deref(), a.ground_m)?;
    for n in &profile.notes {
        eprintln!("note: {n}");
    }
    let units = match a.units {
        WeatherUnits::Si => Units::Si,
        WeatherUnits::Operator => Units::Operator,
    };
    Ok(match a.format {
        TableFormat::Md => profile.markdown(units),
        TableFormat::Csv => profile.csv(units),
        TableFormat::Json => profile.json(units) + "\n",
    })
}

/// `zpb weather fetch`: downloads, then writes the GFS source block (and the scenario) into DIR.
fn weather_fetch(a: FetchArgs) -> Result<String> {
    use zpb::environment::weather::fetch::{self, FetchRequest, GeoBox, Resolution, GFS_LEVELS_HPA};
    let resolution = match a.grid {
        GfsGrid::Deg0p25 => Resolution::Deg0p25,
        GfsGrid::Deg0p50 => Resolution::Deg0p50,
        GfsGrid::Deg1p00 => Resolution::Deg1p00,
    };
    let area = match (&a.area, a.radius_km) {
        (Some(text), _) => {
            let v: Vec<f64> =
                text.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| {
                    anyhow::anyhow!("--box = {text}: give four numbers SOUTH,NORTH,WEST,EAST in degrees")
                })?;
            let [s, n, w, e] = v[..] else {
                anyhow::bail!("--box = {text}: give four numbers SOUTH,NORTH,WEST,EAST in degrees")
            };
            GeoBox { south_deg: s, north_deg: n, west_deg: w, east_deg: e }
        }
        (None, Some(r)) => {
            if !(r.is_finite() && r > 0.0 && r <= 20_000.0) {
                anyhow::bail!("--radius-km = {r}: must be in (0, 20000] km");
            }
            GeoBox::around(a.lat, a.lon, r, resolution.step_deg())
        }
        (None, None) => anyhow::bail!("give --radius-km or --box"),
    };
    let levels_hpa = match &a.levels {
        Some(text) => text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| anyhow::anyhow!("--levels = {text}: give pressures in hPa separated by commas"))?,
        None => GFS_LEVELS_HPA.to_vec(),
    };
    let req = FetchRequest {
        base_url: a.base_url.clone(),
        resolution,
        run: fetch::parse_run(&a.run)?,
        hours: fetch::parse_hours(&a.hours)?,
        levels_hpa,
        area,
        launch_lat_deg: a.lat,
        launch_lon_deg: a.lon,
        out_dir: a.out.clone(),
        retries: a.retries,
        retry_wait_s: a.retry_wait_s,
        timeout_s: a.timeout_s,
    };
    req.check()?;
    // Read the scenario before the download, so that a wrong path fails at once.
    let scenario_text = match &a.scenario {
        Some(p) => Some(zpb::config::validate::read_file(&p.to_string_lossy())?),
        None => None,
    };
    // The folder's lock keeps a second fetch out; the two JSON files are staged and appear together
    // only when every download has succeeded (the GRIB2 files go straight in: each is complete).
    let staged = OutDir::open(&a.out)?;
    let files = fetch::fetch(&req, wanted(a.quiet))?;
    for f in &files {
        if let Some(why) = &f.replaced {
            eprintln!("note: {} was in {} but did not verify ({why}); downloaded again", f.name, a.out.display());
        }
    }
    let outside_time = match a.outside_time {
        OutsideTimeArg::Error => zpb::environment::weather::gfs::OutsideTime::Error,
        OutsideTimeArg::Hold => zpb::environment::weather::gfs::OutsideTime::Hold,
    };
    let source =
        zpb::config::scenario_file::GfsSource { paths: files.iter().map(|f| f.name.clone()).collect(), outside_time };
    let mut block = serde_json::to_value(&source)?;
    block.as_object_mut().expect("a struct is an object").insert("kind".into(), "gfs".into());
    let block_text = serde_json::to_string_pretty(&serde_json::json!({ "atmosphere": block, "wind": block }))?;
    write_file(staged.path(), "gfs-source.json", &(block_text.clone() + "\n"))?;
    let mut shown = String::new();
    let fetched = files.iter().filter(|f| !f.skipped).count();
    shown.push_str(&format!(
        "GFS run {} ({}° grid), box {} (S,N,W,E): {} file(s) downloaded, {} already in {} and verified\n",
        req.run,
        resolution.step_deg(),
        req.area,
        fetched,
        files.len() - fetched,
        a.out.display()
    ));
    for f in &files {
        shown.push_str(&format!("  {}  valid {}  {} bytes\n", f.name, f.valid_utc, f.bytes));
    }
    shown.push_str(&format!(
        "{} holds the scenario's `atmosphere` and `wind` for these files (paths relative to the scenario file, as written for a scenario saved in {}):\n{block_text}\n",
        a.out.join("gfs-source.json").display(),
        a.out.display()
    ));
    if let (Some(original), Some(text)) = (&a.scenario, scenario_text) {
        let mut value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("`{}` is not a valid JSON file: {e}", original.display()))?;
        let Some(object) = value.as_object_mut() else {
            anyhow::bail!("`{}` is not a scenario: the file is not one JSON object", original.display())
        };
        object.insert("atmosphere".into(), block.clone());
        object.insert("wind".into(), block);
        let written = serde_json::to_string_pretty(&value)? + "\n";
        let target = a.out.join("scenario.json");
        Scenario::from_json(&target.to_string_lossy(), &written).with_context(|| {
            format!(
                "the files are in {}, but {} with this forecast is not a valid scenario",
                a.out.display(),
                original.display()
            )
        })?;
        write_file(staged.path(), "scenario.json", &written)?;
        shown.push_str(&format!("wrote {}: fly it with `zpb simulate {}`\n", target.display(), target.display()));
    }
    staged.commit()?;
    Ok(shown)
}

/// The options of `zpb montecarlo`.
struct MonteCarloArgs {
    mission: PathBuf,
    runs: usize,
    seed: u64,
    strategy: Option<PathBuf>,
    replay: Option<u64>,
    json: bool,
    out: Option<PathBuf>,
    quiet: bool,
}

fn montecarlo(a: MonteCarloArgs) -> Result<String> {
    let mut shown = String::new();
    let mission = load_mission(&a.mission)?;
    if a.replay.is_none() && (a.runs == 0 || a.runs > 1_000_000) {
        anyhow::bail!("--runs = {}: must be in [1, 1000000]", a.runs);
    }
    let strategy = match &a.strategy {
        Some(p) => Strategy::from_path(&p.to_string_lossy())?,
        None if mission.file.robust.is_some() => robust::plan(&mission, wanted(a.quiet))?.plan.strategy,
        None => optimize::plan(&mission, wanted(a.quiet))?.strategy,
    };
    strategy.check_for(
        &a.strategy.as_ref().map_or(mission.path.clone(), |p| p.to_string_lossy().to_string()),
        &mission.scenario,
    )?;
    let d = mission.dispersions();
    if let Some(k) = a.replay {
        return replay(&mission, &strategy, &d, a.seed, k, a.json, a.out.as_deref());
    }
    let r = montecarlo::run(&mission, &strategy, &d, a.runs, a.seed, wanted(a.quiet))?;
    if let Some(target) = &a.out {
        let staged = OutDir::open(target)?;
        let dir = staged.path();
        write_montecarlo(dir, &r)?;
        let (flight, _) = zpb::fly(&mission.scenario, &strategy)?;
        let nominal = Series { label: "nominal plan".into(), scenario: &mission.scenario, flight: &flight };
        write_montecarlo_pictures(dir, &r, &nominal, Some(&mission.airspace))?;
        staged.commit()?;
    }
    if a.json {
        shown.push_str(&(serde_json::to_string(&r)? + "\n"));
    } else {
        shown.push_str(&text::readable_montecarlo(&r));
    }
    Ok(shown)
}

fn replay(
    mission: &Mission,
    strategy: &Strategy,
    d: &zpb::config::dispersions::Dispersions,
    seed: u64,
    k: u64,
    json: bool,
    out: Option<&std::path::Path>,
) -> Result<String> {
    let mut shown = String::new();
    let p = montecarlo::run_inputs(&mission.scenario, strategy, d, seed, k);
    let (sc, st) = (p.scenario, p.strategy);
    let (flight, summary) = zpb::fly(&sc, &st)?;
    if let Some(w) = text::landing_warning(&summary) {
        eprintln!("warning: {w}");
    }
    if let Some(target) = out {
        let staged = OutDir::open(target)?;
        let dir = staged.path();
        write_flight(dir, &sc, &flight, &summary)?;
        let series = [Series { label: format!("run {k}"), scenario: &sc, flight: &flight }];
        write_pictures(dir, &mission.file.name, &series, Some(&mission.airspace))?;
        staged.commit()?;
    }
    if json {
        shown.push_str(&(serde_json::to_string(&summary)? + "\n"));
    } else {
        match p.variant {
            Some(v) => {
                shown.push_str(&format!("replay of run {k}, seed {seed}, model variant {}\n", d.model_variants[v].name))
            }
            None => shown.push_str(&format!("replay of run {k}, seed {seed}\n")),
        }
        shown.push_str(&text::readable_summary(&sc, &summary));
    }
    Ok(shown)
}

fn table(kind: TableKind) -> Result<String> {
    let (table, cases, common) = match kind {
        TableKind::Ballast { drop_altitudes, float_min, common } => {
            let z = sweeps::parse_values(&drop_altitudes, "--drop-altitudes")?;
            let f = sweeps::parse_values(&float_min, "--float-min")?;
            if let Some(bad) = z.iter().chain(&f).find(|v| **v < 0.0) {
                anyhow::bail!("--drop-altitudes and --float-min must be >= 0 (got {bad})");
            }
            let sc = load_scenario(&common.scenario)?;
            (sweeps::ballast(&sc, &z, &f, wanted(common.quiet))?, Vec::new(), common)
        }
        TableKind::LaunchTime { times, strategy, common } => {
            let times: Vec<String> = times.split(',').map(|t| t.trim().to_string()).filter(|t| !t.is_empty()).collect();
            let sc = load_scenario(&common.scenario)?;
            let (t, c) = sweeps::launch_time(&sc, &times, &load_strategy_for(&strategy, &sc)?, wanted(common.quiet))?;
            (t, c, common)
        }
        TableKind::Helium { masses, strategy, common } => {
            let m = sweeps::parse_values(&masses, "--masses")?;
            let sc = load_scenario(&common.scenario)?;
            let (t, c) = sweeps::helium(&sc, &m, &load_strategy_for(&strategy, &sc)?, wanted(common.quiet))?;
            (t, c, common)
        }
    };
    if let Some(target) = &common.out {
        let staged = OutDir::open(target)?;
        let dir = staged.path();
        write_file(dir, "table.md", &table.markdown())?;
        write_file(dir, "table.csv", &table.csv())?;
        if cases.is_empty() {
            write_file(dir, "ballast_rate.svg", &zpb::output::plots::ballast_chart(&table)?)?;
        } else {
            let series: Vec<Series> = cases
                .iter()
                .map(|c| Series { label: c.label.clone(), scenario: &c.scenario, flight: &c.flight })
                .collect();
            write_pictures(dir, &table.title, &series, None)?;
        }
        staged.commit()?;
    }
    print_table(&table, common.format)
}

fn bench(runs: usize) -> Result<String> {
    let mut shown = String::new();
    let r = bench::time_baseline(runs)?;
    if cfg!(debug_assertions) {
        eprintln!("warning: debug build; time the release build with `cargo run --release -- bench`");
    }
    shown.push_str(&(format!(
        "baseline flight ({:.2} h simulated, {} steps, {} right-hand-side calls): median {:.3} ms, mean {:.3} ms, min {:.3} ms, max {:.3} ms over {} runs on one thread",
        r.flight_time_h, r.accepted_steps, r.rhs_evaluations, r.median_ms, r.mean_ms, r.min_ms, r.max_ms, r.runs
    ) + "\n"));
    Ok(shown)
}

fn reproduce(out: PathBuf, missions: PathBuf, quiet: bool) -> Result<String> {
    let mut shown = String::new();
    for w in zpb::reproduce::all(&out, &missions, wanted(quiet))? {
        shown.push_str(&(format!("wrote {}", w.display()) + "\n"));
    }
    Ok(shown)
}

fn run(cli: Cli) -> Result<String> {
    match cli.command {
        Command::Simulate { scenario, strategy, json, out } => simulate(scenario, strategy, json, out),
        Command::Plan { mission, json, out, quiet } => plan(mission, json, out, quiet),
        Command::BallastRate { drop_altitude, float_min, scenario, json } => {
            ballast_rate(drop_altitude, float_min, scenario, json)
        }
        Command::CalibrateValve { target_rate, drop_altitude, float_min, scenario } => {
            calibrate_valve(target_rate, drop_altitude, float_min, scenario)
        }
        Command::Weather { fetch: Some(WeatherCommand::Fetch(a)), .. } => weather_fetch(*a),
        Command::Weather { file, lat, lon, time, format, units, ground_m, .. } => {
            let file = file.context("give a weather FILE (or `zpb weather fetch`)")?;
            weather(WeatherArgs { file, lat, lon, time, format, units, ground_m })
        }
        Command::Montecarlo { mission, runs, seed, strategy, replay, json, out, quiet } => {
            montecarlo(MonteCarloArgs { mission, runs, seed, strategy, replay, json, out, quiet })
        }
        Command::Table { kind } => table(kind),
        Command::Bench { runs } => bench(runs),
        Command::Reproduce { out, missions, quiet } => reproduce(out, missions, quiet),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(shown) => emit(&shown),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Writes a command's output to stdout once. A reader that closed the pipe early (`| head`) is not an
/// error (as for other Unix tools); any other write failure (a full disk) is, with exit status 1. (A
/// stdout closed by the shell, `>&-`, is reopened on /dev/null by the Rust runtime before `main`, so
/// it cannot be told from `> /dev/null`.)
fn emit(shown: &str) -> ExitCode {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(shown.as_bytes()).and_then(|_| stdout.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write the output to stdout: {e}");
            ExitCode::FAILURE
        }
    }
}
