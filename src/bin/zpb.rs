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
    /// Time the full baseline flight (release build: `cargo run --release -- bench`).
    Bench {
        /// Number of timed flights.
        #[arg(long, default_value_t = 200)]
        runs: usize,
    },
    /// Regenerate the tables and files under results/ (now: results/baseline).
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
}

fn load_scenario(path: &Option<PathBuf>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => Scenario::from_path(&p.to_string_lossy())?,
        None => Scenario::embedded_default(),
    })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate { scenario, strategy, json, out } => {
            let scenario = load_scenario(&scenario)?;
            let strategy = match &strategy {
                Some(p) => Strategy::from_path(&p.to_string_lossy())?,
                None => Strategy::None {},
            };
            let (flight, summary) = zpb::fly(&scenario, &strategy)?;
            if let Some(dir) = &out {
                output::write_flight(dir, &scenario, &flight, &summary)
                    .with_context(|| format!("writing results into {}", dir.display()))?;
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
        Command::Reproduce { out } => {
            let written = report::reproduce(&out)?;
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
