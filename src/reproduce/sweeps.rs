//! results/sweeps: the ballast table and the paper's launch-time and helium studies.

use crate::analysis::sweeps;
use crate::config::lists::{self, DEFAULT_MAX_CASES};
use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::error::ZpbError;
use crate::output::files::{write_file, write_pictures, write_sweep_landings};
use crate::output::plots::ballast_chart;
use crate::output::Series;
use crate::paper;
use crate::progress::Observer;
use crate::sim::summary::Summary;
use std::path::{Path, PathBuf};

/// Writes results/sweeps: the ballast table (6–12 km, 30 and 60 min), the launch-time and the
/// helium-mass studies of the paper, as Markdown and CSV.
/// The launch-time and helium studies' flights (in launch order, in mass order) for the index.
pub struct SweepFigures {
    pub launch_time: Vec<Summary>,
    pub helium: Vec<Summary>,
}

/// The launch window written into results/sweeps: Mission A re-planned every 3 h for a day from its
/// own launch time.
pub const LAUNCH_WINDOW_TIMES: &str = "2019-08-08T16:00Z:2019-08-09T13:00Z:3h";

pub fn reproduce(
    out: &Path,
    missions_dir: &Path,
    progress: &dyn Observer,
) -> Result<(Vec<PathBuf>, SweepFigures), ZpbError> {
    let dir = out.join("sweeps");
    let sc = Scenario::embedded_default();
    let drops: Vec<f64> = (6..=12).map(|k| k as f64 * 1000.0).collect();
    let times = lists::times(&paper::LAUNCH_TIMES_UTC.join(","), "paper::LAUNCH_TIMES_UTC", DEFAULT_MAX_CASES, None)?;
    let ballast = sweeps::ballast(&sc, &drops, &[30.0, 60.0], progress)?;
    let (lt, lt_cases) = sweeps::launch_time(&sc, &times, &Strategy::None {}, progress)?;
    let (he, he_cases) = sweeps::helium(&sc, &paper::HELIUM_MASSES_KG, &Strategy::None {}, progress)?;
    let mission = Mission::from_path(missions_dir.join("mission-a.json"))?;
    let window = sweeps::launch_window(
        &mission,
        &lists::times(LAUNCH_WINDOW_TIMES, "launch window", DEFAULT_MAX_CASES, None)?,
        progress,
    )?;
    let mut written = write_sweep_landings(
        &dir.join("launch-window"),
        &window,
        mission.scenario.launch_deg(),
        Some(mission.airspace()),
    )?;
    for (name, t) in [("ballast", &ballast), ("launch-time", &lt), ("helium", &he), ("launch-window", &window)] {
        write_file(&dir, &format!("{name}.md"), &t.markdown())?;
        write_file(&dir, &format!("{name}.csv"), &t.csv())?;
        written.push(dir.join(format!("{name}.md")));
    }
    write_file(&dir, "ballast_rate.svg", &ballast_chart(&ballast)?)?;
    written.extend(write_sweep_landings(&dir.join("ballast"), &ballast, sc.launch_deg(), None)?);
    for (name, cases, title) in [("launch-time", &lt_cases, &lt.title), ("helium", &he_cases, &he.title)] {
        let series: Vec<Series> = cases.iter().map(Series::case).collect();
        written.extend(write_pictures(&dir.join(name), title, &series, None)?);
        let table = if name == "helium" { &he } else { &lt };
        written.extend(write_sweep_landings(&dir.join(name), table, sc.launch_deg(), None)?);
    }
    let summaries = |cases: &[sweeps::SweepCase]| {
        cases.iter().map(|c| Summary::new(&c.scenario.setup, &c.flight)).collect::<Result<Vec<_>, _>>()
    };
    Ok((written, SweepFigures { launch_time: summaries(&lt_cases)?, helium: summaries(&he_cases)? }))
}
