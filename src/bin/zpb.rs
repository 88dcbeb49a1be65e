//! The `zpb` command line: a thin layer over the library.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use zpb::{output, report, Scenario, Strategy};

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
        #[arg(long, default_value_t = zpb::planner::calibrate::MISSION_A_RATE_KG_S)]
        target_rate: f64,
        #[arg(long, default_value_t = zpb::planner::calibrate::MISSION_A_DROP_ALTITUDE_M)]
        drop_altitude: f64,
        #[arg(long, default_value_t = zpb::planner::calibrate::MISSION_A_FLOAT_S / 60.0)]
        float_min: f64,
        scenario: Option<PathBuf>,
    },
    /// Show the weather profile the simulator will use (altitude, pressure, temperature, u, v, speed,
    /// direction) from a sounding or a GFS GRIB2 file, so that the data can be checked before a flight.
    Weather {
        /// University of Wyoming CSV (.csv), IGRA2 (starts with `#`) or GRIB2 (starts with `GRIB`).
        file: PathBuf,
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

fn print_table(t: &zpb::tables::Table, format: TableFormat) -> Result<()> {
    match format {
        TableFormat::Md => print!("{}", t.markdown()),
        TableFormat::Csv => print!("{}", t.csv()),
        TableFormat::Json => println!("{}", serde_json::to_string(&t.json())?),
    }
    Ok(())
}

fn load_strategy(path: &Option<PathBuf>) -> Result<Strategy> {
    Ok(match path {
        Some(p) => Strategy::from_path(&p.to_string_lossy())?,
        None => Strategy::None {},
    })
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

/// Notes about the inputs (e.g. missing sounding values skipped) go to stderr.
fn print_notes(s: &Scenario) {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate { scenario, strategy, json, out } => {
            let scenario = load_scenario(&scenario)?;
            let strategy = load_strategy(&strategy)?;
            let (flight, summary) = zpb::fly(&scenario, &strategy)?;
            if let Some(dir) = &out {
                output::write_flight(dir, &scenario, &flight, &summary)
                    .with_context(|| format!("writing results into {}", dir.display()))?;
                let series =
                    [zpb::plots::Series { label: scenario.file.name.clone(), scenario: &scenario, flight: &flight }];
                zpb::plots::write_pictures(dir, &scenario.file.name, &series, None)?;
            }
            if json {
                println!("{}", serde_json::to_string(&summary)?);
            } else {
                print!("{}", report::readable_summary(&scenario, &summary));
                if let Some(dir) = &out {
                    println!("files written to {}", dir.display());
                }
            }
            Ok(())
        }
        Command::Plan { mission, json, out, quiet } => {
            let mission = zpb::planner::mission::Mission::from_path(&mission.to_string_lossy())?;
            print_notes(&mission.scenario);
            let result = zpb::planner::optimize::plan(&mission, zpb::planner::optimize::progress_wanted(quiet))?;
            if let Some(dir) = &out {
                let (flight, _) = output::write_plan(dir, &mission, &result)?;
                let (free, _) = zpb::fly(&mission.scenario, &Strategy::None {})?;
                let series = [
                    zpb::plots::Series { label: "planned".into(), scenario: &mission.scenario, flight: &flight },
                    zpb::plots::Series { label: "uncontrolled".into(), scenario: &mission.scenario, flight: &free },
                ];
                zpb::plots::write_pictures(dir, &mission.file.name, &series, Some(&mission.airspace))?;
            }
            if json {
                println!("{}", serde_json::to_string(&result)?);
            } else {
                print!("{}", report::readable_plan(&mission.scenario, &result));
            }
            Ok(())
        }
        Command::BallastRate { drop_altitude, float_min, scenario, json } => {
            let scenario = load_scenario(&scenario)?;
            if !(float_min.is_finite() && float_min >= 0.0) {
                anyhow::bail!("--float-min = {float_min}: must be a number of minutes >= 0");
            }
            let a = zpb::planner::ballast_rate::softest_rate(&scenario, drop_altitude, float_min * 60.0)?;
            if json {
                println!("{}", serde_json::to_string(&a)?);
            } else {
                print!("{}", report::readable_ballast_rate(&a));
            }
            Ok(())
        }
        Command::CalibrateValve { target_rate, drop_altitude, float_min, scenario } => {
            let scenario = load_scenario(&scenario)?;
            let c = zpb::planner::calibrate::valve_diameter_for_rate(
                &scenario,
                target_rate,
                drop_altitude,
                float_min * 60.0,
                (0.05, 2.0),
            )?;
            println!("{}", serde_json::to_string_pretty(&c)?);
            Ok(())
        }
        Command::Weather { file, lat, lon, time, format } => {
            let path = file.to_string_lossy().to_string();
            let profile = if zpb::weather::profile::is_grib(&path) {
                match (lat, lon) {
                    (Some(la), Some(lo)) => zpb::weather::profile::gfs_profile(&path, la, lo, time.as_deref())?,
                    _ => anyhow::bail!("{path} is a GRIB2 file: give the column with --lat and --lon (degrees)"),
                }
            } else {
                if lat.is_some() || lon.is_some() {
                    eprintln!("note: a sounding is one column; --lat/--lon are ignored");
                }
                zpb::weather::profile::sounding_profile(&path, time.as_deref())?
            };
            for n in &profile.notes {
                eprintln!("note: {n}");
            }
            let text = match format {
                TableFormat::Md => profile.markdown(),
                TableFormat::Csv => profile.csv(),
                TableFormat::Json => serde_json::to_string(&profile)? + "\n",
            };
            print!("{text}");
            Ok(())
        }
        Command::Montecarlo { mission, runs, seed, strategy, replay, json, out, quiet } => {
            use zpb::montecarlo;
            let mission = zpb::planner::mission::Mission::from_path(&mission.to_string_lossy())?;
            print_notes(&mission.scenario);
            let progress = zpb::planner::optimize::progress_wanted(quiet);
            let strategy = match &strategy {
                Some(p) => Strategy::from_path(&p.to_string_lossy())?,
                None => zpb::planner::optimize::plan(&mission, progress)?.strategy,
            };
            let d = mission.file.dispersions.clone().unwrap_or_default();
            if let Some(k) = replay {
                let (sc, st) = montecarlo::perturbed(&mission.scenario, &strategy, &d, seed, k);
                let (flight, summary) = zpb::fly(&sc, &st)?;
                if let Some(dir) = &out {
                    output::write_flight(dir, &sc, &flight, &summary)?;
                    let series = [zpb::plots::Series { label: format!("run {k}"), scenario: &sc, flight: &flight }];
                    zpb::plots::write_pictures(dir, &mission.file.name, &series, Some(&mission.airspace))?;
                }
                if json {
                    println!("{}", serde_json::to_string(&summary)?);
                } else {
                    println!("replay of run {k}, seed {seed}");
                    print!("{}", report::readable_summary(&sc, &summary));
                }
                return Ok(());
            }
            if runs == 0 || runs > 1_000_000 {
                anyhow::bail!("--runs = {runs}: must be in [1, 1000000]");
            }
            let r = montecarlo::run(&mission, &strategy, &d, runs, seed, progress)?;
            if let Some(dir) = &out {
                output::write_montecarlo(dir, &r)?;
                let (flight, _) = zpb::fly(&mission.scenario, &strategy)?;
                let nominal =
                    zpb::plots::Series { label: "nominal plan".into(), scenario: &mission.scenario, flight: &flight };
                zpb::plots::write_montecarlo_pictures(dir, &r, &nominal, Some(&mission.airspace))?;
            }
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                print!("{}", report::readable_montecarlo(&r));
            }
            Ok(())
        }
        Command::Table { kind } => {
            use zpb::planner::optimize::progress_wanted;
            use zpb::tables;
            let (table, cases, common) = match kind {
                TableKind::Ballast { drop_altitudes, float_min, common } => {
                    let z = tables::parse_values(&drop_altitudes, "--drop-altitudes")?;
                    let f = tables::parse_values(&float_min, "--float-min")?;
                    if let Some(bad) = z.iter().chain(&f).find(|v| **v < 0.0) {
                        anyhow::bail!("--drop-altitudes and --float-min must be >= 0 (got {bad})");
                    }
                    let sc = load_scenario(&common.scenario)?;
                    (tables::ballast(&sc, &z, &f, progress_wanted(common.quiet))?, Vec::new(), common)
                }
                TableKind::LaunchTime { times, strategy, common } => {
                    let times: Vec<String> =
                        times.split(',').map(|t| t.trim().to_string()).filter(|t| !t.is_empty()).collect();
                    let sc = load_scenario(&common.scenario)?;
                    let (t, c) =
                        tables::launch_time(&sc, &times, &load_strategy(&strategy)?, progress_wanted(common.quiet))?;
                    (t, c, common)
                }
                TableKind::Helium { masses, strategy, common } => {
                    let m = tables::parse_values(&masses, "--masses")?;
                    let sc = load_scenario(&common.scenario)?;
                    let (t, c) = tables::helium(&sc, &m, &load_strategy(&strategy)?, progress_wanted(common.quiet))?;
                    (t, c, common)
                }
            };
            if let Some(dir) = &common.out {
                output::write_file(dir, "table.md", &table.markdown())?;
                output::write_file(dir, "table.csv", &table.csv())?;
                if cases.is_empty() {
                    output::write_file(dir, "ballast_rate.svg", &tables::ballast_chart(&table)?)?;
                } else {
                    let series: Vec<zpb::plots::Series> = cases
                        .iter()
                        .map(|c| zpb::plots::Series {
                            label: c.label.clone(),
                            scenario: &c.scenario,
                            flight: &c.flight,
                        })
                        .collect();
                    zpb::plots::write_pictures(dir, &table.title, &series, None)?;
                }
            }
            print_table(&table, common.format)
        }
        Command::Bench { runs } => {
            let r = zpb::bench::time_baseline(runs)?;
            if cfg!(debug_assertions) {
                eprintln!("warning: debug build; time the release build with `cargo run --release -- bench`");
            }
            println!(
                "baseline flight ({:.2} h simulated, {} steps, {} right-hand-side calls): median {:.3} ms, mean {:.3} ms, min {:.3} ms, max {:.3} ms over {} runs on one thread",
                r.flight_time_h, r.accepted_steps, r.rhs_evaluations, r.median_ms, r.mean_ms, r.min_ms, r.max_ms, r.runs
            );
            Ok(())
        }
        Command::Reproduce { out, missions, quiet } => {
            let mut written = report::reproduce(&out)?;
            written.extend(report::reproduce_missions(
                &out,
                &missions,
                zpb::planner::optimize::progress_wanted(quiet),
            )?);
            written.extend(report::reproduce_sweeps(&out, zpb::planner::optimize::progress_wanted(quiet))?);
            written.extend(report::reproduce_montecarlo(
                &out,
                &missions,
                zpb::planner::optimize::progress_wanted(quiet),
            )?);
            written.push(report::reproduce_index(&out)?);
            for w in written {
                println!("wrote {}", w.display());
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
