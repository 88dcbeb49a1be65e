//! The `zpb` command line: a thin layer over the library.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use zpb::lists::{self, NumberRule};
use zpb::output::{
    text, wanted, write_file, write_flight, write_montecarlo, write_montecarlo_pictures, write_pictures, write_plan,
    write_sweep_landings, Series, Units,
};
use zpb::{Mission, Scenario, Strategy};

mod interrupt;

#[derive(Parser)]
#[command(name = "zpb", version, about = "Flight prediction and recovery planning for zero-pressure balloons")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Flies a scenario (default: the embedded `scenarios/paper-table1.json`) under a strategy (default:
    /// uncontrolled) and prints a readable summary, or with `--json` exactly one JSON object on stdout.
    ///
    /// `--out DIR` writes `summary.json`, `trajectory.csv`, `trajectory.geojson`, the plots
    /// `altitude.svg`, `vertical_speed.svg`, `temperatures.svg`, `helium_vented.svg`, `ground_track.svg`,
    /// and the maps `trajectory.kml`, `map.geojson` and `map.html` (an interactive page).
    Simulate {
        /// Scenario file (JSON); the embedded paper-table1 scenario when left out.
        scenario: Option<PathBuf>,
        /// Strategy file (JSON); uncontrolled flight when left out.
        #[arg(long, value_name = "FILE")]
        strategy: Option<PathBuf>,
        /// Print exactly one JSON object (the summary) on stdout.
        #[arg(long)]
        json: bool,
        /// Also write the summary, the trajectory (CSV, GeoJSON), five SVG plots, trajectory.kml,
        /// map.geojson and map.html into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// For a scenario whose weather is an ensemble: fly member N (0 the control) instead of the
        /// scenario's `member` (by default the control).
        #[arg(long, value_name = "N")]
        member: Option<u32>,
    },
    /// Plans a mission file: chooses valve timing, ballast drop altitude and ballast rates within the
    /// mission's limits, and prints the strategy (in words), the simulated outcome, every requirement
    /// with its margin, and the optimiser's iterations and evaluations.
    ///
    /// `--json` prints one object with `strategy`, `summary` (the `simulate --json` object),
    /// `requirements` (`name, limit, value, margin, satisfied`), `feasible`, `binding`, `objective`,
    /// `iterations`, `evaluations`. `--out DIR` writes `strategy.json`, `scenario.json` (the
    /// mission's scenario with its ballast), `plan.json`, `summary.json`, the trajectory and the
    /// plots and maps of `simulate --out` (planned and uncontrolled flights); `zpb simulate
    /// DIR/scenario.json --strategy DIR/strategy.json` reproduces the plan exactly. For a mission with
    /// a `robust` block the robust planner chooses the closed-loop controller's gains and reference
    /// (and optionally the valve opening) over the mission's N dispersed samples (Nelder–Mead, then
    /// scenario-approach convex steps), then validates the plan on a fresh Monte Carlo: `--json` adds
    /// `in_sample_success_probability`, `convex_steps` and `validation`,
    /// `feasible` is the validation's verdict, and `zpb montecarlo MISSION --strategy
    /// DIR/strategy.json --runs N --seed S` with the validation's runs and seed reproduces its numbers.
    Plan {
        /// Mission file (JSON), e.g. strategies/mission-a.json.
        mission: PathBuf,
        /// Print one JSON object: strategy, summary, requirements, feasible, binding, objective, iterations, evaluations, termination, rate_search (the re-ascent threshold, window and difference step; open-loop missions) or validation (robust missions).
        #[arg(long)]
        json: bool,
        /// Also write strategy.json, scenario.json, plan.json, summary.json, the trajectory, plots and maps into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// No progress on stderr (there is none when stderr is not a terminal either).
        #[arg(long)]
        quiet: bool,
    },
    /// Fits the model to a flight's telemetry so far and predicts the rest of it: the helium fill, a
    /// drag scale and the film's solar absorptivity from the altitude (least squares, with
    /// uncertainties from the Jacobian; a parameter the data cannot see yet stays at its prior and a
    /// note says so), and per altitude band the wind's correction (east, north) from the drift; then
    /// the flight from the last telemetry point with the fitted model and the observed winds
    /// (used again on the descent through the same heights, fading into the forecast over 6 h), and
    /// a seeded Monte Carlo footprint over the fitted uncertainties. With `--mission`, the mission's
    /// decisions still to come (valve timing, drop altitude, rates) are re-planned from the last
    /// telemetry point on the fitted model (those that have passed stay as flown); the prediction
    /// keeps flying the strategy as given.
    ///
    /// Telemetry: CSV with `time_utc, latitude_deg, longitude_deg, altitude_m` (optional
    /// `pressure_hpa, air_temperature_c, gas_temperature_c, vertical_speed_m_s`) or a SondeHub-Amateur
    /// JSON export (docs/telemetry.md); bad rows are reported (line, reason) and not used. `--json`
    /// prints one object with `fit`, `prediction`, `footprint`, `plan` and `warnings`; `--out DIR`
    /// writes `track.json`, the predicted flight's files and plots as `simulate --out` does, with the
    /// telemetry drawn beside the prediction.
    Track {
        /// Scenario file of the flight (its launch time and site are the flight's).
        scenario: PathBuf,
        /// Telemetry file: CSV or SondeHub-Amateur JSON.
        #[arg(long, value_name = "FILE")]
        telemetry: PathBuf,
        /// Strategy the balloon flies (uncontrolled when left out).
        #[arg(long, value_name = "FILE")]
        strategy: Option<PathBuf>,
        /// Mission file for this flight: its dispersions are the fit's priors, and its open decisions are re-planned from the last point on the fitted model (`plan`; `--out` writes replanned-strategy.json).
        #[arg(long, value_name = "FILE")]
        mission: Option<PathBuf>,
        /// Monte Carlo runs of the footprint, 0 to 100 000.
        #[arg(long, value_name = "N", default_value_t = 200)]
        runs: usize,
        /// Seed of the footprint (run k draws from stream k of this seed).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print one JSON object: fit, prediction, footprint, plan, warnings.
        #[arg(long)]
        json: bool,
        /// Also write track.json, the prediction's summary, trajectory, plots and maps (with the telemetry) into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// No progress on stderr (there is none when stderr is not a terminal either).
        #[arg(long)]
        quiet: bool,
    },
    /// "Which ballast rate for a drop at M metres?": with the paper's strategy (float MIN minutes,
    /// valve open until descending through M, then ballast), the rate with the softest landing, and
    /// its landing speed, ballast used, range, flight time, outcome, and the rate from which the
    /// balloon would climb back.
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
    /// Finds the valve diameter (count and coefficient fixed) for which `ballast-rate` gives K (default:
    /// the paper's Mission A, 1.023 kg/s at 10 km after 30 min). Used once for
    /// `scenarios/paper-table1.json`; prints the answer as JSON.
    CalibrateValve {
        /// The softest-landing rate to reach, kg/s (default: the paper's Mission A).
        #[arg(long, value_name = "K", default_value_t = zpb::CALIBRATION_MISSION.row().rate_kg_s)]
        target_rate: f64,
        /// Ballast drop altitude of the reference mission, m.
        #[arg(long, value_name = "M", default_value_t = zpb::CALIBRATION_MISSION.row().drop_altitude_m)]
        drop_altitude: f64,
        /// Float time of the reference mission, minutes.
        #[arg(long, value_name = "MIN", default_value_t = zpb::CALIBRATION_MISSION.row().float_min)]
        float_min: f64,
        /// Scenario file; the embedded paper-table1 scenario when left out.
        scenario: Option<PathBuf>,
    },
    /// DEM tiles for a flight's region: `zpb terrain fetch` downloads them.
    Terrain {
        #[command(subcommand)]
        command: TerrainCommand,
    },
    /// The weather profile the simulator will use (altitude, pressure, temperature, u, v, speed,
    /// direction from), so that the data can be checked before a flight.
    ///
    /// For a sounding at each level, with the count of missing values skipped on stderr (`--time`
    /// picks one sounding of an IGRA2 file); for a GFS GRIB2 file at each isobaric level of the column
    /// at `--lat`/`--lon` (required) and `--time`.
    ///
    /// `zpb weather fetch` downloads a GFS forecast.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Weather {
        #[command(subcommand)]
        fetch: Option<WeatherCommand>,
        /// University of Wyoming CSV (.csv), IGRA2 (starts with `#`) or GRIB2 (starts with `GRIB`).
        #[arg(required = true)]
        file: Option<PathBuf>,
        /// GRIB2: latitude of the column, degrees north.
        #[arg(long, value_name = "D", allow_hyphen_values = true)]
        lat: Option<f64>,
        /// GRIB2: longitude of the column, degrees east.
        #[arg(long, value_name = "D", allow_hyphen_values = true)]
        lon: Option<f64>,
        /// IGRA2: the nominal time of the sounding to show; GRIB2: the valid time (RFC 3339).
        #[arg(long, value_name = "T")]
        time: Option<String>,
        /// Output layout: Markdown table, CSV or one JSON object.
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
    /// Disperses the mission's plan (or `--strategy`): landing footprint (mean point, 1σ/2σ covariance
    /// ellipses, 95 % radius), probability that the whole trajectory stays inside the airspace and
    /// that every requirement is met, `probability_water_landing` (judged against
    /// `requirements.max_water_probability` as `water_landing` when the mission sets one),
    /// landing-speed, flight-time and ballast-left percentiles (5/50/95, nearest rank), outcome counts, the outcome `clusters` (`direct_landing`, `reascent` —
    /// climbed back after the drop or never landed —, `terminated`), each with its probability and its
    /// own footprint, for a robust mission the `chance` report (as in `validation`), and the five worst
    /// runs.
    ///
    /// `--replay RUN` flies one run alone (same seed); with `--out DIR` it also writes the run's
    /// dispersed `scenario.json` and `strategy.json`, which `zpb simulate DIR/scenario.json --strategy
    /// DIR/strategy.json` flies as exactly that run. `--out` writes `montecarlo.json`,
    /// `landings.csv` (per run: launch and landing UTC, landing point and speed, …), `landings.geojson`,
    /// `landing_scatter.svg`, `footprint.kml`, `footprint.geojson` and `map.html`. With
    /// `dispersions.model_variants` each run also draws a model variant and the report gives
    /// per-variant statistics (`by_variant`). For a scenario whose weather is an ensemble each run
    /// draws a member (equal weights) and the report gives per-member statistics and landings
    /// (`by_member`); the generic wind dispersions are then off unless `dispersions.wind` says
    /// otherwise.
    Montecarlo {
        /// Mission file; its `dispersions` (or the defaults) set the uncertainties.
        mission: PathBuf,
        /// Number of dispersed runs, 1 to 1 000 000.
        #[arg(long, value_name = "N", default_value_t = 1000)]
        runs: usize,
        /// Seed of the dispersions (run k draws from stream k of this seed).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Strategy to disperse; without it the mission is planned first.
        #[arg(long, value_name = "FILE")]
        strategy: Option<PathBuf>,
        /// Fly run RUN of seed SEED alone and print its summary (replays a worst run).
        #[arg(long, value_name = "RUN")]
        replay: Option<u64>,
        /// Print one JSON object (the report, or with --replay the run's summary).
        #[arg(long)]
        json: bool,
        /// Write montecarlo.json, landings.csv, landings.geojson, landing_scatter.svg, the footprint
        /// maps and map.html (or, with --replay, the run's flight files and its scenario.json and
        /// strategy.json) into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// No progress on stderr (there is none when stderr is not a terminal either).
        #[arg(long)]
        quiet: bool,
    },
    /// The crew's briefing of a mission: one printable page (`briefing.html`, A4 or Letter) and
    /// `briefing.json` with the same numbers.
    ///
    /// The plan in words, every requirement with its margin, go/no-go by launch time (the launch
    /// window, each time planned afresh), the Monte Carlo risk (P(success), P(inside the airspace),
    /// P(water), landing p5/p50/p95 per outcome cluster), the map (a static picture for print, the
    /// interactive map on screen), altitude and vertical speed on clock time, the weather source with
    /// its model run and age, every warning, zpb's version and the inputs' SHA-256 hashes; times in
    /// UTC with the launch site's local time beside them.
    Brief {
        /// Mission file (JSON), e.g. strategies/mission-a.json.
        mission: PathBuf,
        /// Launch times of the window: T1,T2,… or START:END:STEP; default: the mission's launch time and
        /// every hour for the next 6 h.
        #[arg(long, value_name = "TIMES")]
        times: Option<String>,
        /// Monte Carlo runs, 1 to 1 000 000.
        #[arg(long, value_name = "N", default_value_t = 200)]
        runs: usize,
        /// Seed of the Monte Carlo dispersions.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Folder for briefing.html and briefing.json.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// No progress on stderr (there is none when stderr is not a terminal either).
        #[arg(long)]
        quiet: bool,
    },
    /// Briefing tables: ballast rate by drop altitude and float time; launch-time and helium studies;
    /// a mission's launch window.
    Table {
        #[command(subcommand)]
        kind: TableKind,
    },
    /// Times the full baseline flight on one thread (use the release build: `cargo run --release -- bench`).
    Bench {
        /// Number of timed flights.
        #[arg(long, value_name = "N", default_value_t = 200)]
        runs: usize,
    },
    /// Regenerates results/ (baseline, model variants, missions, sweeps, Monte Carlo, robust
    /// recovery, with their plots and maps, and results/README.md). Run from the repository root
    /// (about 1 min on 2 cores).
    Reproduce {
        /// Output folder.
        #[arg(long, value_name = "DIR", default_value = "results")]
        out: PathBuf,
        /// Folder with the mission files (mission-a … mission-d, mission-free, the robust missions).
        #[arg(long, value_name = "DIR", default_value = "strategies")]
        missions: PathBuf,
        /// Regenerate only this part of the folder, leaving the rest as it is.
        #[arg(long, value_name = "PART")]
        only: Option<ReproducePart>,
        /// No progress on stderr (there is none when stderr is not a terminal either).
        #[arg(long)]
        quiet: bool,
    },
    /// A local prediction server: the tawhiri API v1 (`GET /api/v1/`, for chase software), zpb's own
    /// `POST /api/zpb/v1/simulate|plan|montecarlo` (the objects of those commands' `--json`) and a
    /// planning page at `/`.
    ///
    /// Listens on 127.0.0.1 (this machine only) unless `--bind` says otherwise, answers with a bounded
    /// pool of workers, refuses oversized or out-of-range requests with tawhiri's error object (HTTP
    /// 4xx), cuts a request at `--time-limit-s` (503), and on SIGINT or SIGTERM finishes the requests
    /// in flight and exits. docs/serve.md says how to point chase software at it.
    Serve {
        /// Address to listen on: 127.0.0.1 (this machine), or 0.0.0.0 (every interface).
        #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
        /// Port; 0 picks a free one (the address is printed on stderr).
        #[arg(long, value_name = "P", default_value_t = 8000)]
        port: u16,
        /// The tawhiri API's weather: a scenario file, or a folder with scenario.json (as `zpb weather
        /// fetch --scenario` writes); the embedded paper-table1 scenario when left out.
        #[arg(long, value_name = "DIR|SCENARIO")]
        weather: Option<PathBuf>,
        /// Folder of the mission and strategy files that requests name.
        #[arg(long, value_name = "DIR", default_value = "strategies")]
        missions: PathBuf,
        /// Folder of the scenario files that requests name.
        #[arg(long, value_name = "DIR", default_value = "scenarios")]
        scenarios: PathBuf,
        /// Requests answered at once, 1 to 64 (default: the number of cores).
        #[arg(long, value_name = "N")]
        workers: Option<usize>,
        /// Longest time a request may compute before it is answered 503, s (at most 3600).
        #[arg(long, value_name = "S", default_value_t = 120.0, allow_hyphen_values = true)]
        time_limit_s: f64,
        /// No request log on stderr.
        #[arg(long)]
        quiet: bool,
    },
    /// Prints the command and option tables of docs/cli.md, generated from these definitions (a test
    /// keeps docs/cli.md equal to it).
    #[command(hide = true)]
    HelpMarkdown,
}

#[derive(Subcommand)]
enum WeatherCommand {
    /// Download a GFS forecast, or GEFS ensemble members, for a flight from the NOMADS GRIB filter.
    ///
    /// The fields zpb flies through (HGT, TMP, UGRD, VGRD on isobaric levels, and the surface height)
    /// for a box around the launch, one model run and its forecast hours. Resumable: files already in DIR and verified are kept; each new file is
    /// verified (GRIB2, the fields and levels asked for, valid at run + hour, covering the launch and
    /// the box, and for a GEFS member its perturbation number) before it takes its name. Writes
    /// DIR/gfs-source.json (or, with `--model gefs --members LIST`, DIR/gefs-source.json, an
    /// `ensemble` block) and, with --scenario, DIR/scenario.json ready for `zpb simulate`.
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

/// The forecast `zpb weather fetch` downloads.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ModelArg {
    /// NCEP GFS (deterministic), filter_gfs_*.pl
    Gfs,
    /// NCEP GEFS members (0.5° pressure levels, filter_gefs_atmos_0p50a.pl)
    Gefs,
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
    /// The forecast: the GFS, or members of the GEFS ensemble (`--members`).
    #[arg(long, value_enum, default_value_t = ModelArg::Gfs)]
    model: ModelArg,
    /// GEFS members to fetch: 0 is the control, 1–30 the perturbed members; a list (0,1,2) or a
    /// range (0:30:1). Required with `--model gefs`.
    #[arg(long, value_name = "LIST")]
    members: Option<String>,
    /// Grid spacing of the forecast (default 0p25 for the GFS; the GEFS files are 0p50).
    #[arg(long, value_enum)]
    grid: Option<GfsGrid>,
    /// Isobaric levels, hPa, comma-separated; the default is the 31 GFS levels 1000–1 hPa, or for
    /// the GEFS the 11 levels of its pgrb2a files (1000, 925, 850, 700, 500, 300, 250, 200, 100, 50, 10).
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
    #[arg(long, value_name = "URL", default_value = zpb::fetch::NOMADS_FILTER_BASE)]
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
    /// Overall deadline of one attempt at one file, s (a server that sends too slowly fails here).
    #[arg(long, value_name = "S", default_value_t = zpb::fetch::DEFAULT_DEADLINE_S)]
    deadline_s: f64,
    /// No progress on stderr.
    #[arg(long)]
    quiet: bool,
}

#[derive(Subcommand)]
enum TerrainCommand {
    /// Download the 1° DEM tiles of a box (SRTM-format open terrain tiles, the public "skadi" layout
    /// `N39/N39E105.hgt.gz`) into a folder a scenario names as `terrain.hgt_dir`.
    ///
    /// Each tile is unpacked and verified (1201² or 3601² big-endian int16 samples, heights in
    /// [−500, 9000] m or voids) before it takes its name (`N39E105.hgt`); tiles already in DIR that
    /// verify are kept. A tile the server does not have (the sea) is recorded as sea level in
    /// DIR/zpb-terrain.json and not asked for again.
    Fetch(Box<TerrainFetchArgs>),
}

#[derive(clap::Args)]
struct TerrainFetchArgs {
    /// The box: SOUTH,NORTH,WEST,EAST in degrees. Give it or --around.
    #[arg(long = "box", value_name = "S,N,W,E")]
    area: Option<String>,
    /// The box reaching --radius-km from this point: LAT,LON in degrees.
    #[arg(long, value_name = "LAT,LON", requires = "radius_km")]
    around: Option<String>,
    /// With --around: how far the box reaches in every direction, km.
    #[arg(long, value_name = "KM")]
    radius_km: Option<f64>,
    /// Folder for the tiles (created if needed).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Folder of the skadi tiles (a mirror, or a test server on 127.0.0.1).
    #[arg(long, value_name = "URL", default_value = zpb::fetch::SKADI_BASE)]
    base_url: String,
    /// Attempts after a failed one (timeouts, dropped connections, 5xx, bad tiles), per tile.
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

fn terrain_fetch(a: TerrainFetchArgs) -> Result<String> {
    use zpb::fetch::{fetch_tiles, GeoBox, TerrainRequest, TileStatus};
    let numbers = |text: &str, option: &str, n: usize| -> Result<Vec<f64>> {
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()
            .filter(|v: &Vec<f64>| v.len() == n)
            .ok_or_else(|| anyhow::anyhow!("{option} = {text}: give {n} numbers separated by commas, in degrees"))?;
        Ok(v)
    };
    let area = match (&a.area, &a.around, a.radius_km) {
        (Some(text), None, _) => {
            let v = numbers(text, "--box", 4)?;
            GeoBox { south_deg: v[0], north_deg: v[1], west_deg: v[2], east_deg: v[3] }
        }
        (None, Some(text), Some(r)) => {
            let v = numbers(text, "--around", 2)?;
            if !(v[0].abs() <= 90.0 && (-180.0..=360.0).contains(&v[1])) {
                anyhow::bail!("--around = {text}: latitude in [-90, 90], longitude in [-180, 360]");
            }
            if !(r.is_finite() && r > 0.0 && r <= 5000.0) {
                anyhow::bail!("--radius-km = {r}: must be in (0, 5000] km");
            }
            GeoBox::around(v[0], v[1], r, 1.0)
        }
        (Some(_), Some(_), _) => anyhow::bail!("give --box or --around, not both"),
        _ => anyhow::bail!("give --box S,N,W,E or --around LAT,LON with --radius-km KM"),
    };
    let req = TerrainRequest {
        base_url: a.base_url.clone(),
        area,
        out_dir: a.out.clone(),
        retries: a.retries,
        retry_wait_s: a.retry_wait_s,
        timeout_s: a.timeout_s,
        deadline_s: zpb::fetch::DEFAULT_DEADLINE_S,
    };
    req.check()?;
    let staged = interrupt::open(&a.out)?;
    let parts = interrupt::watch_parts(
        req.tiles().iter().map(|&(la, lo)| a.out.join(format!("{}.hgt.part", zpb::fetch::tile_name(la, lo)))).collect(),
    );
    let tiles = fetch_tiles(&req, wanted(a.quiet))?;
    drop(parts);
    staged.commit()?;
    let count = |s: TileStatus| tiles.iter().filter(|t| t.status == s).count();
    let mut shown = format!(
        "terrain tiles for the box {} (S,N,W,E) in {}: {} downloaded, {} already there and verified, {} sea (no tile on the server; sea level, recorded in zpb-terrain.json)\n",
        req.area,
        a.out.display(),
        count(TileStatus::Fetched),
        count(TileStatus::Kept),
        count(TileStatus::Sea)
    );
    for t in &tiles {
        let what = match t.status {
            TileStatus::Fetched => "downloaded",
            TileStatus::Kept => "kept",
            TileStatus::Sea => "sea",
        };
        shown.push_str(&format!("  {}  {what}  {} bytes\n", t.tile, t.bytes));
    }
    shown.push_str(&format!(
        "name it in a scenario as \"terrain\": {{\"hgt_dir\": \"{}\", \"outside\": \"fallback\"}} (relative to the scenario file)\n",
        a.out.display()
    ));
    Ok(shown)
}

#[derive(Subcommand)]
enum TableKind {
    /// The briefing table "which ballast rate for a drop at z after m minutes of float": per case the
    /// softest-landing rate (and the paper's Table 2 rate where the case is one of its missions),
    /// ballast used, landing speed, range, farthest distance, flight time, landing UTC, point and
    /// surface (land or water), outcome. A drop above the float altitude is a row that says so.
    /// `--out DIR` writes `table.md`, `table.csv`, `ballast_rate.svg` and the landings
    /// (`landings.kml`, `landings.geojson`, `landings.html`, `landings.svg`: one colour per case).
    Ballast {
        /// Drop altitudes, m: from:to:step or a,b,c.
        #[arg(long, value_name = "LIST", default_value = "6000:12000:1000")]
        drop_altitudes: String,
        /// Float times, minutes: from:to:step or a,b,c.
        #[arg(long, value_name = "LIST", default_value = "30,60")]
        float_min: String,
        #[command(flatten)]
        common: TableOptions,
    },
    /// One flight per launch time (UTC): helium vented and left, peak ascent speed, float and maximum
    /// altitude, flight time, range, azimuth, landing speed, landing UTC, point and surface (the
    /// paper's §4.2.1). `--out DIR` writes `table.md`, `table.csv`, the plots and maps of
    /// `simulate --out` with one colour per case (distinct up to 12 cases, a sequential scale
    /// beyond), and the landings (`landings.kml`, `landings.geojson`, `landings.html`,
    /// `landings.svg`; coincident landings grouped with their count).
    LaunchTime {
        /// Launch times: T1,T2,… or START:END:STEP, e.g. 2026-12-13T00:00Z:2026-12-14T00:00Z:3h
        /// (steps like 30m, 1h, 90m, 1h30m; END included; at most --max-cases times).
        #[arg(long, value_name = "TIMES", default_value = "2019-08-08T16:00Z,2019-08-08T22:00Z,2019-08-09T04:00Z")]
        times: String,
        /// Strategy file flown at every launch time; uncontrolled when left out.
        #[arg(long, value_name = "FILE")]
        strategy: Option<PathBuf>,
        #[command(flatten)]
        common: TableOptions,
    },
    /// One flight per initial helium mass (the paper's §4.2.2), with the columns of `launch-time`;
    /// `--out DIR` writes the same files.
    Helium {
        /// Initial helium masses, kg: from:to:step or a,b,c.
        #[arg(long, value_name = "LIST", default_value = "626,676,726")]
        masses: String,
        /// Strategy file flown for every mass; uncontrolled when left out.
        #[arg(long, value_name = "FILE")]
        strategy: Option<PathBuf>,
        #[command(flatten)]
        common: TableOptions,
    },
    /// The launch window of a mission: per launch time the mission is planned afresh (as `zpb plan`
    /// does, open loop), as a crew would re-plan for the hour it launches; the row says whether the
    /// plan meets every requirement (`go_no_go`, and which it misses), its range, landing UTC, point,
    /// surface and speed, ballast used and flight time. The times are planned in parallel. `--out
    /// DIR` writes `table.md`, `table.csv` and the landings (`landings.kml`, `landings.geojson`,
    /// `landings.html`, `landings.svg`) in go/no-go colours with the airspace.
    LaunchWindow {
        /// Mission file (JSON), e.g. strategies/mission-a.json.
        mission: PathBuf,
        /// Launch times: T1,T2,… or START:END:STEP (as for launch-time); default: the mission's launch
        /// time and every 3 h for the next 21 h.
        #[arg(long, value_name = "TIMES")]
        times: Option<String>,
        #[command(flatten)]
        output: TableOutput,
    },
}

/// Options every table of flights of a scenario takes.
#[derive(clap::Args)]
struct TableOptions {
    /// Scenario file; the embedded paper-table1 scenario when left out.
    scenario: Option<PathBuf>,
    #[command(flatten)]
    output: TableOutput,
}

/// Options every table takes: its layout, progress and files.
#[derive(clap::Args)]
struct TableOutput {
    /// Output layout: Markdown table, CSV or one JSON object.
    #[arg(long, value_enum, default_value_t = TableFormat::Md)]
    format: TableFormat,
    /// No progress on stderr (there is none when stderr is not a terminal either).
    #[arg(long)]
    quiet: bool,
    /// Also write table.md, table.csv and the landings (KML, GeoJSON, landings.html, landings.svg) into DIR, and for launch-time and
    /// helium the flights' plots and maps, for ballast ballast_rate.svg.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The most cases the table may hold: the values of each list and, for ballast, their product
    /// (a typo in a range step should not start hours of work); at most 1 000 000.
    #[arg(long, value_name = "N", default_value_t = lists::DEFAULT_MAX_CASES as u64,
          value_parser = clap::value_parser!(u64).range(1..=lists::MAX_CASES_LIMIT as u64))]
    max_cases: u64,
}

fn print_table(t: &zpb::Table, format: TableFormat) -> Result<String> {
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
        Some(p) => Strategy::from_path(p)?,
        None => Strategy::none(),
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

/// Reads a scenario (the embedded one without a path). Its warnings are printed by the caller:
/// from the summary they head for a flight, with [`print_warnings`] for the tables.
fn load_scenario(path: &Option<PathBuf>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => Scenario::from_path(p)?,
        None => Scenario::embedded_default(),
    })
}

fn load_mission(path: &std::path::Path) -> Result<Mission> {
    Ok(Mission::from_path(path)?)
}

/// Warnings go to stderr, one line each (`note:` or `warning:`), from the same list the JSON
/// outputs carry.
fn print_warnings(warnings: &[zpb::Warning]) {
    for w in warnings {
        diagnostic(&w.line());
    }
}

fn simulate(
    scenario: Option<PathBuf>,
    strategy: Option<PathBuf>,
    json: bool,
    out: Option<PathBuf>,
    member: Option<u32>,
) -> Result<String> {
    let mut shown = String::new();
    let mut scenario = load_scenario(&scenario)?;
    if let Some(n) = member {
        scenario = scenario.with_member(n)?;
    }
    let strategy_path = strategy.as_ref().map(|p| p.to_string_lossy().to_string());
    let strategy = load_strategy_for(&strategy, &scenario)?;
    let (flight, mut summary) = zpb::fly(&scenario, &strategy)?;
    summary.inputs = Some(scenario.inputs_echo(&strategy, strategy_path.as_deref()));
    print_warnings(&summary.warnings);
    if let Some(target) = &out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        write_flight(dir, &scenario, &flight, &summary)
            .with_context(|| format!("writing results into {}", target.display()))?;
        let series = [Series {
            label: scenario.name().to_string(),
            scenario: &scenario,
            flight: &flight,
            kind: zpb::output::TrackKind::Planned,
        }];
        write_pictures(dir, scenario.name(), &series, None)?;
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
    if mission.is_robust() {
        return robust_plan(&mission, json, out, quiet);
    }
    let mut result = zpb::plan(&mission, wanted(quiet))?;
    result.summary.inputs = Some(mission.inputs_echo(&result.strategy, None));
    print_warnings(&result.warnings);
    if let Some(target) = &out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        let (flight, _) = zpb::fly(mission.scenario(), &result.strategy)?;
        write_plan(dir, &mission, &result, &flight)?;
        let (free, _) = zpb::fly(mission.scenario(), &Strategy::none())?;
        let series = [
            Series {
                label: "planned".into(),
                scenario: mission.scenario(),
                flight: &flight,
                kind: zpb::output::TrackKind::Planned,
            },
            Series {
                label: "uncontrolled".into(),
                scenario: mission.scenario(),
                flight: &free,
                kind: zpb::output::TrackKind::Uncontrolled,
            },
        ];
        write_pictures(dir, mission.name(), &series, Some(mission.airspace()))?;
        staged.commit()?;
    }
    if json {
        shown.push_str(&(serde_json::to_string(&result)? + "\n"));
    } else {
        shown.push_str(&text::readable_plan(mission.scenario(), &result));
    }
    Ok(shown)
}

fn robust_plan(mission: &Mission, json: bool, out: Option<PathBuf>, quiet: bool) -> Result<String> {
    let mut result = zpb::plan_robust(mission, wanted(quiet))?;
    result.plan.summary.inputs = Some(mission.inputs_echo(&result.plan.strategy, None));
    print_warnings(&result.plan.warnings);
    if let Some(target) = &out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        let (flight, _) = zpb::fly(mission.scenario(), &result.plan.strategy)?;
        write_plan(dir, mission, &result.plan, &flight)?;
        write_file(dir, "plan.json", &(serde_json::to_string_pretty(&result)? + "\n"))?;
        let series = [Series {
            label: "robust plan".into(),
            scenario: mission.scenario(),
            flight: &flight,
            kind: zpb::output::TrackKind::Planned,
        }];
        write_pictures(dir, mission.name(), &series, Some(mission.airspace()))?;
        staged.commit()?;
    }
    Ok(if json {
        serde_json::to_string(&result)? + "\n"
    } else {
        text::readable_robust_plan(mission.scenario(), &result)
    })
}

struct TrackArgs {
    scenario: PathBuf,
    telemetry: PathBuf,
    strategy: Option<PathBuf>,
    mission: Option<PathBuf>,
    runs: usize,
    seed: u64,
    json: bool,
    out: Option<PathBuf>,
}

fn track(a: TrackArgs) -> Result<String> {
    if a.runs > 100_000 {
        anyhow::bail!("--runs {} is more than 100000", a.runs);
    }
    let scenario = Scenario::from_path(&a.scenario)?;
    print_warnings(scenario.warnings());
    let strategy = load_strategy_for(&a.strategy, &scenario)?;
    let telemetry = zpb::Telemetry::from_path(&a.telemetry)?;
    let mut options = zpb::TrackOptions { runs: a.runs, seed: a.seed, ..Default::default() };
    if let Some(m) = &a.mission {
        let mission = load_mission(m)?;
        options.priors = mission.dispersions().clone();
        options.mission = Some(mission);
    }
    let tracked = zpb::track(&scenario, &strategy, &telemetry, &options)?;
    let report = &tracked.report;
    print_warnings(&report.warnings);
    if let Some(target) = &a.out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        let fitted = &tracked.fitted_scenario;
        write_file(dir, "track.json", &serde_json::to_string_pretty(report)?)?;
        if let Some(st) = &report.plan.strategy {
            write_file(dir, "replanned-strategy.json", &(serde_json::to_string_pretty(st)? + "\n"))?;
        }
        write_flight(dir, fitted, &tracked.predicted_flight, &report.prediction.summary)
            .with_context(|| format!("writing results into {}", target.display()))?;
        let observed = tracked.telemetry_flight();
        let series = [
            Series {
                label: "prediction from the last telemetry point".into(),
                scenario: fitted,
                flight: &tracked.predicted_flight,
                kind: zpb::output::TrackKind::Planned,
            },
            Series {
                label: "telemetry".into(),
                scenario: fitted,
                flight: &observed,
                kind: zpb::output::TrackKind::Uncontrolled,
            },
        ];
        write_pictures(dir, scenario.name(), &series, None)?;
        staged.commit()?;
    }
    Ok(if a.json {
        serde_json::to_string(report)? + "\n"
    } else {
        let mut shown = text::readable_track(report);
        if let Some(dir) = &a.out {
            shown.push_str(&format!("files written to {}\n", dir.display()));
        }
        shown
    })
}

fn ballast_rate(drop_altitude: f64, float_min: f64, scenario: Option<PathBuf>, json: bool) -> Result<String> {
    let mut shown = String::new();
    // The arguments first: a wrong one is the only line printed.
    if !(float_min.is_finite() && float_min >= 0.0) {
        anyhow::bail!("--float-min = {float_min}: must be a number of minutes >= 0");
    }
    let scenario = load_scenario(&scenario)?;
    print_warnings(scenario.warnings());
    let a = zpb::ballast_rate(&scenario, drop_altitude, float_min * 60.0)?;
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
    print_warnings(scenario.warnings());
    let c = zpb::calibrate_valve(&scenario, target_rate, drop_altitude, float_min * 60.0, (0.05, 2.0))?;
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
    let profile = zpb::weather_profile(&a.file.to_string_lossy(), a.lat, a.lon, a.time.as_deref(), a.ground_m)?;
    for n in &profile.notes {
        diagnostic(&format!("note: {n}"));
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

/// The most isobaric levels `weather fetch --levels` takes (the GFS has 41).
const MAX_LEVELS: usize = 100;

/// `zpb weather fetch`: downloads, then writes the GFS source block (and the scenario) into DIR.
fn weather_fetch(a: FetchArgs) -> Result<String> {
    use zpb::fetch::{
        self, FetchRequest, GeoBox, OutsideTime, Resolution, GEFS_LEVELS_HPA, GEFS_MEMBERS, GFS_LEVELS_HPA,
    };
    let gefs = a.model == ModelArg::Gefs;
    let resolution = match a.grid {
        Some(GfsGrid::Deg0p25) => Resolution::Deg0p25,
        Some(GfsGrid::Deg0p50) => Resolution::Deg0p50,
        Some(GfsGrid::Deg1p00) => Resolution::Deg1p00,
        None if gefs => Resolution::Deg0p50,
        None => Resolution::Deg0p25,
    };
    // Which forecasts: the GFS, or the GEFS members asked for.
    let members: Vec<Option<u32>> = match (&a.members, gefs) {
        (Some(text), true) => NumberRule::new("--members", GEFS_MEMBERS as usize)
            .within(0.0, f64::from(GEFS_MEMBERS - 1))
            .whole()
            .increasing()
            .parse(text)?
            .into_iter()
            .map(|k| Some(k as u32))
            .collect(),
        (None, true) => {
            anyhow::bail!("--model gefs needs --members (e.g. 0:30:1 for the control and all 30 perturbed members)")
        }
        (Some(text), false) => anyhow::bail!("--members = {text}: members are fetched with --model gefs"),
        (None, false) => vec![None],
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
        Some(text) => NumberRule::new("--levels", MAX_LEVELS).within(0.0, 1100.0).parse(text)?,
        None if gefs => GEFS_LEVELS_HPA.to_vec(),
        None => GFS_LEVELS_HPA.to_vec(),
    };
    let template = FetchRequest {
        base_url: a.base_url.clone(),
        resolution,
        run: fetch::parse_run(&a.run)?,
        hours: lists::forecast_hours(&a.hours, fetch::MAX_FORECAST_HOUR)?,
        levels_hpa,
        area,
        launch_lat_deg: a.lat,
        launch_lon_deg: a.lon,
        out_dir: a.out.clone(),
        ensemble_member: members[0],
        retries: a.retries,
        retry_wait_s: a.retry_wait_s,
        timeout_s: a.timeout_s,
        deadline_s: a.deadline_s,
    };
    let requests: Vec<FetchRequest> =
        members.iter().map(|&m| FetchRequest { ensemble_member: m, ..template.clone() }).collect();
    for r in &requests {
        r.check()?;
    }
    let req = &requests[0];
    // Read the scenario before the download, so that a wrong path fails at once.
    let scenario_text = match &a.scenario {
        Some(p) => Some(fetch::read_json_text(p)?),
        None => None,
    };
    // The folder's lock keeps a second fetch out; the two JSON files are staged and appear together
    // only when every download has succeeded (the GRIB2 files go straight in: each is complete).
    let staged = interrupt::open(&a.out)?;
    let parts = interrupt::watch_parts(
        requests.iter().flat_map(|r| r.hours.iter().map(|&h| a.out.join(format!("{}.part", r.file_name(h))))).collect(),
    );
    let mut by_member = Vec::with_capacity(requests.len());
    for r in &requests {
        by_member.push((r.ensemble_member, fetch::fetch(r, wanted(a.quiet))?));
    }
    drop(parts);
    let files: Vec<&fetch::FetchedFile> = by_member.iter().flat_map(|(_, f)| f).collect();
    for f in &files {
        if let Some(why) = &f.replaced {
            diagnostic(&format!(
                "note: {} was in {} but did not verify ({why}); downloaded again",
                f.name,
                a.out.display()
            ));
        }
    }
    let outside_time = match a.outside_time {
        OutsideTimeArg::Error => OutsideTime::Error,
        OutsideTimeArg::Hold => OutsideTime::Hold,
    };
    let names = |f: &[fetch::FetchedFile]| f.iter().map(|f| f.name.clone()).collect::<Vec<_>>();
    let (block, source_name, model) = if gefs {
        let members = by_member.iter().map(|(k, f)| (k.unwrap_or(0), names(f))).collect();
        (fetch::ensemble_source(members, outside_time), "gefs-source.json", "GEFS")
    } else {
        (fetch::gfs_source(names(&by_member[0].1), outside_time), "gfs-source.json", "GFS")
    };
    let block_text = serde_json::to_string_pretty(&serde_json::json!({ "atmosphere": block, "wind": block }))?;
    write_file(staged.path(), source_name, &(block_text.clone() + "\n"))?;
    let mut shown = String::new();
    let fetched = files.iter().filter(|f| !f.skipped).count();
    let which = if gefs { format!(" members {}", a.members.as_deref().unwrap_or_default()) } else { String::new() };
    shown.push_str(&format!(
        "{model} run {}{which} ({}° grid), box {} (S,N,W,E): {} file(s) downloaded, {} already in {} and verified\n",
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
        a.out.join(source_name).display(),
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
        // The copy lives in DIR: a DEM folder named relative to the original scenario is named by
        // its absolute path, as `plan --out` writes its scenario (`Scenario::portable_file`).
        if let Some(dem) = object.get_mut("terrain").and_then(|t| t.get_mut("hgt_dir")) {
            if let Some(rel) = dem.as_str().filter(|p| std::path::Path::new(p).is_relative()) {
                let full = original.parent().unwrap_or(std::path::Path::new(".")).join(rel);
                *dem = full.canonicalize().unwrap_or(full).to_string_lossy().into();
            }
        }
        let written = serde_json::to_string_pretty(&value)? + "\n";
        let target = a.out.join("scenario.json");
        Scenario::from_json_at(&written, &target).with_context(|| {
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
        Some(p) => Strategy::from_path(p)?,
        None if mission.is_robust() => zpb::plan_robust(&mission, wanted(a.quiet))?.plan.strategy,
        None => zpb::plan(&mission, wanted(a.quiet))?.strategy,
    };
    strategy.check_for(
        &a.strategy.as_ref().map_or(mission.source().to_string(), |p| p.to_string_lossy().to_string()),
        mission.scenario(),
    )?;
    if let Some(k) = a.replay {
        return replay(&mission, &strategy, &a, k);
    }
    let r = zpb::monte_carlo(&mission, &strategy, mission.dispersions(), a.runs, a.seed, wanted(a.quiet))?;
    print_warnings(&r.warnings);
    if let Some(target) = &a.out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        write_montecarlo(dir, &r)?;
        let (flight, _) = zpb::fly(mission.scenario(), &strategy)?;
        let nominal = Series {
            label: "nominal plan".into(),
            scenario: mission.scenario(),
            flight: &flight,
            kind: zpb::output::TrackKind::Planned,
        };
        write_montecarlo_pictures(dir, &r, &nominal, Some(mission.airspace()))?;
        staged.commit()?;
    }
    if a.json {
        shown.push_str(&(serde_json::to_string(&r)? + "\n"));
    } else {
        shown.push_str(&text::readable_montecarlo(&r));
    }
    Ok(shown)
}

/// `zpb montecarlo --replay RUN`: flies run `k` alone; `--out DIR` also writes the run's dispersed
/// scenario and strategy (`scenario.json`, `strategy.json`), which `zpb simulate` flies as that run.
fn replay(mission: &Mission, strategy: &Strategy, a: &MonteCarloArgs, k: u64) -> Result<String> {
    let (seed, json, out) = (a.seed, a.json, a.out.as_deref());
    let d = mission.dispersions();
    let inputs = mission.inputs_echo(strategy, a.strategy.as_ref().map(|p| p.to_string_lossy()).as_deref());
    let mut shown = String::new();
    let p = zpb::dispersed_run(mission.scenario(), strategy, d, seed, k);
    let (sc, st) = (&p.scenario, &p.strategy);
    let (flight, mut summary) = zpb::fly(sc, st)?;
    summary.inputs = Some(inputs);
    print_warnings(&summary.warnings);
    if let Some(target) = out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        write_flight(dir, sc, &flight, &summary)?;
        write_file(dir, "scenario.json", &sc.to_json_pretty())?;
        write_file(dir, "strategy.json", &(serde_json::to_string_pretty(st)? + "\n"))?;
        let series = [Series {
            label: format!("run {k}"),
            scenario: sc,
            flight: &flight,
            kind: zpb::output::TrackKind::Planned,
        }];
        write_pictures(dir, mission.name(), &series, Some(mission.airspace()))?;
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
        shown.push_str(&text::readable_summary(sc, &summary));
    }
    Ok(shown)
}

fn table(kind: TableKind) -> Result<String> {
    let ballast_chart = matches!(kind, TableKind::Ballast { .. });
    let (table, cases, output, launch_deg, airspace) = match kind {
        TableKind::Ballast { drop_altitudes, float_min, common } => {
            let max = common.output.max_cases as usize;
            let list = |option| NumberRule::new(option, max).within(0.0, f64::INFINITY).raised_with("--max-cases");
            let z = list("--drop-altitudes").parse(&drop_altitudes)?;
            let f = list("--float-min").parse(&float_min)?;
            lists::check_cases(&[("--drop-altitudes", z.len()), ("--float-min", f.len())], max, "--max-cases")?;
            let sc = load_scenario(&common.scenario)?;
            print_warnings(sc.warnings());
            (
                zpb::ballast_table(&sc, &z, &f, wanted(common.output.quiet))?,
                Vec::new(),
                common.output,
                sc.launch_deg(),
                None,
            )
        }
        TableKind::LaunchTime { times, strategy, common } => {
            let times = lists::times(&times, "--times", common.output.max_cases as usize, Some("--max-cases"))?;
            let sc = load_scenario(&common.scenario)?;
            print_warnings(sc.warnings());
            let strategy = load_strategy_for(&strategy, &sc)?;
            let (t, c) = zpb::launch_time_table(&sc, &times, &strategy, wanted(common.output.quiet))?;
            (t, c, common.output, sc.launch_deg(), None)
        }
        TableKind::Helium { masses, strategy, common } => {
            let max = common.output.max_cases as usize;
            let m = NumberRule::new("--masses", max).raised_with("--max-cases").parse(&masses)?;
            let sc = load_scenario(&common.scenario)?;
            print_warnings(sc.warnings());
            let strategy = load_strategy_for(&strategy, &sc)?;
            let (t, c) = zpb::helium_table(&sc, &m, &strategy, wanted(common.output.quiet))?;
            (t, c, common.output, sc.launch_deg(), None)
        }
        TableKind::LaunchWindow { mission, times, output } => {
            let mission = load_mission(&mission)?;
            print_warnings(mission.scenario().warnings());
            let times = match times {
                Some(t) => lists::times(&t, "--times", output.max_cases as usize, Some("--max-cases"))?,
                None => {
                    let t0 = mission.scenario().launch_time();
                    (0..8).map(|k| t0.plus_seconds(k as f64 * 3.0 * 3600.0)).collect()
                }
            };
            let t = zpb::launch_window(&mission, &times, wanted(output.quiet))?;
            (t, Vec::new(), output, mission.scenario().launch_deg(), Some(mission.airspace().clone()))
        }
    };
    if let Some(target) = &output.out {
        let staged = interrupt::open(target)?;
        let dir = staged.path();
        write_file(dir, "table.md", &table.markdown())?;
        write_file(dir, "table.csv", &table.csv())?;
        write_sweep_landings(dir, &table, launch_deg, airspace.as_ref())?;
        if ballast_chart {
            write_file(dir, "ballast_rate.svg", &zpb::output::ballast_chart(&table)?)?;
        } else if !cases.is_empty() {
            let series: Vec<Series> = cases.iter().map(Series::case).collect();
            write_pictures(dir, &table.title, &series, airspace.as_ref())?;
        }
        staged.commit()?;
    }
    print_table(&table, output.format)
}

/// `zpb brief`: computes the briefing, writes briefing.html and briefing.json, prints where.
fn brief(mission: PathBuf, times: Option<String>, runs: usize, seed: u64, out: PathBuf, quiet: bool) -> Result<String> {
    let mission = load_mission(&mission)?;
    if runs == 0 || runs > 1_000_000 {
        anyhow::bail!("--runs = {runs}: must be in [1, 1000000]");
    }
    let times = match times {
        Some(t) => lists::times(&t, "--times", lists::DEFAULT_MAX_CASES, None)?,
        None => {
            let t0 = mission.scenario().launch_time();
            (0..7).map(|k| t0.plus_seconds(k as f64 * 3600.0)).collect()
        }
    };
    let run = zpb::output::brief::run(&mission, &times, runs, seed, wanted(quiet))?;
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs() as f64);
    let b = zpb::output::brief::Briefing::new(&run, zpb::UtcInstant::from_unix_seconds(now))?;
    for w in &b.warnings {
        diagnostic(&format!("warning: {} ({})", w.message, w.code));
    }
    let staged = interrupt::open(&out)?;
    write_file(staged.path(), "briefing.json", &b.json())?;
    write_file(staged.path(), "briefing.html", &b.html(&run)?)?;
    staged.commit()?;
    Ok(format!(
        "briefing of {}: plan {}, P(success) {:.1} %, P(water) {:.1} %; {} of {} launch times go\nwrote {} and {}\n",
        b.mission,
        if b.plan.feasible { "GO" } else { "NO-GO" },
        100.0 * b.montecarlo.probability_success,
        100.0 * b.montecarlo.probability_water,
        b.launch_window.iter().filter(|w| w.go).count(),
        b.launch_window.len(),
        out.join("briefing.html").display(),
        out.join("briefing.json").display()
    ))
}

fn bench(runs: usize) -> Result<String> {
    let mut shown = String::new();
    let r = zpb::bench::time_baseline(runs)?;
    if cfg!(debug_assertions) {
        diagnostic("warning: debug build; time the release build with `cargo run --release -- bench`");
    }
    shown.push_str(&(format!(
        "baseline flight ({:.2} h simulated, {} steps, {} right-hand-side calls): median {:.3} ms, mean {:.3} ms, min {:.3} ms, max {:.3} ms over {} runs on one thread",
        r.flight_time_h, r.accepted_steps, r.rhs_evaluations, r.median_ms, r.mean_ms, r.min_ms, r.max_ms, r.runs
    ) + "\n"));
    Ok(shown)
}

/// A part of results/ that `zpb reproduce --only` regenerates alone.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ReproducePart {
    /// results/robust: Missions A–D and West, open loop, closed loop as written and the robust plan.
    Robust,
    /// results/robust-latency90: Missions A–D at 90 s latency, the PI law against the predictive law.
    RobustLatency90,
    /// results/validation/track: `zpb track` against a synthetic truth as the telemetry accumulates.
    Track,
    /// results/validation/bexus32/track: `zpb track` on the real BEXUS 32 trace cut at several times.
    TrackBexus32,
}

fn reproduce(out: PathBuf, missions: PathBuf, only: Option<ReproducePart>, quiet: bool) -> Result<String> {
    let mut shown = String::new();
    let written = match only {
        None => zpb::reproduce::all(&out, &missions, wanted(quiet))?,
        Some(ReproducePart::Robust) => {
            zpb::reproduce::part(zpb::reproduce::Part::Robust, &out, &missions, wanted(quiet))?
        }
        Some(ReproducePart::RobustLatency90) => {
            zpb::reproduce::part(zpb::reproduce::Part::RobustLatency90, &out, &missions, wanted(quiet))?
        }
        Some(ReproducePart::Track) => {
            zpb::reproduce::part(zpb::reproduce::Part::Track, &out, &missions, wanted(quiet))?
        }
        Some(ReproducePart::TrackBexus32) => {
            zpb::reproduce::part(zpb::reproduce::Part::TrackBexus32, &out, &missions, wanted(quiet))?
        }
    };
    for w in written {
        shown.push_str(&(format!("wrote {}", w.display()) + "\n"));
    }
    Ok(shown)
}

/// `zpb serve`: runs until SIGINT/SIGTERM; the address and the end go to stderr.
fn serve(config: zpb_serve::Config) -> Result<String> {
    let served = zpb_serve::serve_until_signalled(config, |addr, weather| {
        diagnostic(&format!(
            "zpb serve: listening on http://{addr}/ (planning page; tawhiri API at http://{addr}/api/v1/); weather: {weather}"
        ))
    })?;
    diagnostic(&format!("zpb serve: stopped after {served} requests"));
    Ok(String::new())
}

/// Markers around the generated part of docs/cli.md.
const CLI_DOC_BEGIN: &str =
    "<!-- begin: generated by `zpb help-markdown` from cli/src/main.rs; edit the doc comments there -->\n";
const CLI_DOC_END: &str = "<!-- end: generated by `zpb help-markdown` -->\n";

/// The command table and per-command option tables of docs/cli.md, generated from the clap
/// definitions (the same text `--help` shows), between its markers.
fn help_markdown() -> String {
    use clap::CommandFactory;
    fn leaves(prefix: &str, c: &clap::Command, out: &mut Vec<(String, clap::Command)>) {
        for sub in c.get_subcommands().filter(|s| !s.is_hide_set() && s.get_name() != "help") {
            let path = format!("{prefix} {}", sub.get_name());
            if sub.has_subcommands() {
                leaves(&path, sub, out);
            } else {
                out.push((path, sub.clone()));
            }
        }
    }
    let cell = |text: String| text.split_whitespace().collect::<Vec<_>>().join(" ").replace('|', "\\|");
    let mut commands = Vec::new();
    leaves("zpb", &Cli::command(), &mut commands);
    let args = |c: &clap::Command| -> Vec<clap::Arg> {
        c.get_arguments().filter(|a| !matches!(a.get_id().as_str(), "help" | "version")).cloned().collect()
    };
    let synopsis = |a: &clap::Arg| -> String {
        let value = {
            let pv: Vec<String> = a.get_possible_values().iter().map(|v| v.get_name().to_string()).collect();
            if !pv.is_empty() {
                pv.join("|")
            } else {
                a.get_value_names()
                    .and_then(|v| v.first())
                    .map_or(a.get_id().as_str().to_uppercase(), |v| v.to_string())
            }
        };
        let text = match a.get_long() {
            None => value,
            Some(long) if matches!(a.get_action(), clap::ArgAction::SetTrue) => format!("--{long}"),
            Some(long) => format!("--{long} {value}"),
        };
        if a.is_required_set() {
            text
        } else {
            format!("[{text}]")
        }
    };
    let mut o = String::from(CLI_DOC_BEGIN);
    o.push_str("| command | what it does |\n|---|---|\n");
    for (path, c) in &commands {
        let usage: Vec<String> = std::iter::once(path.clone()).chain(args(c).iter().map(synopsis)).collect();
        let about = c.get_long_about().or(c.get_about()).map(|t| t.to_string()).unwrap_or_default();
        o.push_str(&format!("| `{}` | {} |\n", cell(usage.join(" ")), cell(about)));
    }
    o.push_str("\n### Options\n\n| command | option | meaning |\n|---|---|---|\n");
    for (path, c) in &commands {
        for a in args(c) {
            let help = a.get_long_help().or(a.get_help()).map(|t| t.to_string()).unwrap_or_default();
            let defaults: Vec<String> =
                a.get_default_values().iter().map(|v| v.to_string_lossy().to_string()).collect();
            let default = if defaults.is_empty() || matches!(a.get_action(), clap::ArgAction::SetTrue) {
                String::new()
            } else {
                format!(" (default: `{}`)", defaults.join(","))
            };
            let name = synopsis(&a).trim_start_matches('[').trim_end_matches(']').to_string();
            o.push_str(&format!("| `{path}` | `{}` | {}{default} |\n", cell(name), cell(help)));
        }
    }
    o.push_str(CLI_DOC_END);
    o
}

fn run(cli: Cli) -> Result<String> {
    match cli.command {
        Command::Simulate { scenario, strategy, json, out, member } => simulate(scenario, strategy, json, out, member),
        Command::Plan { mission, json, out, quiet } => plan(mission, json, out, quiet),
        Command::Track { scenario, telemetry, strategy, mission, runs, seed, json, out, quiet: _ } => {
            track(TrackArgs { scenario, telemetry, strategy, mission, runs, seed, json, out })
        }
        Command::BallastRate { drop_altitude, float_min, scenario, json } => {
            ballast_rate(drop_altitude, float_min, scenario, json)
        }
        Command::CalibrateValve { target_rate, drop_altitude, float_min, scenario } => {
            calibrate_valve(target_rate, drop_altitude, float_min, scenario)
        }
        Command::Terrain { command: TerrainCommand::Fetch(a) } => terrain_fetch(*a),
        Command::Weather { fetch: Some(WeatherCommand::Fetch(a)), .. } => weather_fetch(*a),
        Command::Weather { file, lat, lon, time, format, units, ground_m, .. } => {
            let file = file.context("give a weather FILE (or `zpb weather fetch`)")?;
            weather(WeatherArgs { file, lat, lon, time, format, units, ground_m })
        }
        Command::Montecarlo { mission, runs, seed, strategy, replay, json, out, quiet } => {
            montecarlo(MonteCarloArgs { mission, runs, seed, strategy, replay, json, out, quiet })
        }
        Command::Table { kind } => table(kind),
        Command::Brief { mission, times, runs, seed, out, quiet } => brief(mission, times, runs, seed, out, quiet),
        Command::Bench { runs } => bench(runs),
        Command::Reproduce { out, missions, only, quiet } => reproduce(out, missions, only, quiet),
        Command::Serve { bind, port, weather, missions, scenarios, workers, time_limit_s, quiet } => {
            let defaults = zpb_serve::Config::default();
            let config = zpb_serve::Config {
                bind,
                port,
                weather,
                missions,
                scenarios,
                workers: workers.unwrap_or(defaults.workers),
                time_limit_s,
                quiet,
                ..defaults
            };
            serve(config)
        }
        Command::HelpMarkdown => Ok(help_markdown()),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    // `zpb serve` has its own graceful SIGINT/SIGTERM (it finishes the requests in flight and writes no
    // output folder); every other command cleans up its folders and ends at once.
    if !matches!(cli.command, Command::Serve { .. }) {
        interrupt::install();
    }
    match run(cli) {
        Ok(shown) => emit(&shown),
        Err(e) => {
            diagnostic(&format!("error: {e:#}"));
            ExitCode::FAILURE
        }
    }
}

/// Writes one line to stderr. A diagnostic that cannot be written (`2>/dev/full`, a closed pipe) is
/// dropped: it must never end the run (`eprintln!` panics then), and the results on stdout still
/// come out.
fn diagnostic(line: &str) {
    use std::io::Write as _;
    let mut stderr = std::io::stderr().lock();
    let _ = writeln!(stderr, "{line}").and_then(|_| stderr.flush());
}

/// What clap's own printing would do (help and version to stdout with status 0, usage errors to
/// stderr with status 2), but a help or version text that cannot be written is exit status 1, as any
/// other lost output (clap's `exit` ignores the write error).
fn clap_exit(e: &clap::Error) -> ExitCode {
    use std::io::Write as _;
    let printed = e.print().and_then(|_| std::io::stdout().flush()).and_then(|_| std::io::stderr().flush());
    match printed {
        Err(w) if e.exit_code() == 0 && w.kind() != std::io::ErrorKind::BrokenPipe => {
            diagnostic(&format!("error: cannot write the text to stdout: {w}"));
            ExitCode::FAILURE
        }
        _ => ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2)),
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
            diagnostic(&format!("error: cannot write the output to stdout: {e}"));
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn every_command_and_option_has_help() {
        fn check(path: &str, c: &clap::Command) {
            assert!(c.get_about().is_some(), "{path} has no about text");
            for a in c.get_arguments().filter(|a| !matches!(a.get_id().as_str(), "help" | "version")) {
                assert!(a.get_help().is_some(), "{path}: option {} has no help text", a.get_id());
            }
            for sub in c.get_subcommands() {
                check(&format!("{path} {}", sub.get_name()), sub);
            }
        }
        Cli::command().debug_assert();
        check("zpb", &Cli::command());
    }

    #[test]
    fn cli_reference_is_the_generated_one() {
        // docs/cli.md's tables and `--help` come from the same doc comments: regenerate the part
        // between the markers with `cargo run -- help-markdown` when this fails.
        let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/cli.md")).unwrap();
        let start = doc.find(CLI_DOC_BEGIN).expect("docs/cli.md has the begin marker");
        let end = doc.find(CLI_DOC_END).expect("docs/cli.md has the end marker") + CLI_DOC_END.len();
        assert_eq!(doc[start..end], help_markdown(), "docs/cli.md's command tables are stale: run `zpb help-markdown`");
    }

    /// The `zpb …` command lines of a Markdown file's code blocks (after a `$ `, `cargo run --release --`
    /// or at the start of a line), each split into words.
    fn command_lines(markdown: &str) -> Vec<Vec<String>> {
        let mut lines = Vec::new();
        let mut in_code = false;
        for line in markdown.lines() {
            if line.trim_start().starts_with("```") {
                in_code = !in_code;
                continue;
            }
            let line = line.trim();
            let rest = line.strip_prefix("cargo run --release -- ").map(|r| format!("zpb {r}"));
            let line = rest.unwrap_or_else(|| line.to_string());
            if in_code && line.starts_with("zpb ") {
                let words = line.split('#').next().unwrap_or("").split_whitespace();
                lines.push(words.map(|w| w.trim_matches('\'').to_string()).collect());
            }
        }
        lines
    }

    #[test]
    fn the_readmes_commands_are_commands_zpb_takes() {
        // Every command line in the README's code blocks must parse as the CLI stands (names of
        // commands and options, required values), so that the tutorial cannot drift from the CLI.
        let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md")).unwrap();
        let lines = command_lines(&readme);
        assert!(lines.len() >= 8, "only {} zpb command lines found in README.md", lines.len());
        for words in lines {
            if let Err(e) = Cli::try_parse_from(&words) {
                panic!("README.md: `{}` is not a zpb command line: {e}", words.join(" "));
            }
        }
    }
}
