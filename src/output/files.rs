//! Files written by `--out DIR`: flight files (`summary.json`, `trajectory.csv`, `trajectory.geojson`),
//! plans, Monte Carlo reports, and the pictures and maps beside them. Every file is written atomically.

use crate::analysis::montecarlo::Report;
use crate::analysis::sweeps::Table;
use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::environment::airspace::Airspace;
use crate::error::ZpbError;
use crate::output::csv_text::CsvText;
use crate::output::{maps, plots, web, Series};
use crate::planner::optimize::PlanResult;
use crate::sim::flight::Flight;
use crate::sim::summary::Summary;
use std::path::{Path, PathBuf};

/// Column names of `trajectory.csv`, with units.
pub const TRAJECTORY_COLUMNS: [&str; 19] = [
    "time_s",
    "time_utc",
    "altitude_m",
    "vertical_speed_m_s",
    "latitude_deg",
    "longitude_deg",
    "film_temperature_K",
    "gas_temperature_K",
    "air_temperature_K",
    "helium_mass_kg",
    "ballast_mass_kg",
    "volume_m3",
    "duct_flow_kg_s",
    "valve_flow_kg_s",
    "ballast_flow_kg_s",
    "helium_valved_kg",
    "solar_elevation_deg",
    "drag_coefficient",
    "valve_open",
];

/// The trajectory as CSV, one row per sample (every `sample_interval_s`) plus the final point.
pub fn trajectory_csv(scenario: &Scenario, flight: &Flight) -> String {
    let mut out = CsvText::new(TRAJECTORY_COLUMNS);
    let launch = scenario.setup.environment.launch_time;
    let decimals = utc_decimals(flight);
    for r in crate::sim::trajectory::rows(&scenario.setup, flight) {
        out.record([
            format!("{:.1}", r.time_s),
            launch.plus_seconds(r.time_s).format(decimals),
            format!("{:.2}", r.altitude_m),
            format!("{:.4}", r.vertical_speed_m_s),
            format!("{:.6}", r.latitude_deg),
            format!("{:.6}", r.longitude_deg),
            format!("{:.3}", r.film_temperature_k),
            format!("{:.3}", r.gas_temperature_k),
            format!("{:.3}", r.air_temperature_k),
            format!("{:.4}", r.helium_mass_kg),
            format!("{:.3}", r.ballast_mass_kg),
            format!("{:.1}", r.volume_m3),
            format!("{:.6}", r.duct_flow_kg_s),
            format!("{:.6}", r.valve_flow_kg_s),
            format!("{:.4}", r.ballast_flow_kg_s),
            format!("{:.4}", r.helium_valved_kg),
            format!("{:.3}", r.solar_elevation_deg),
            r.drag_coefficient.map_or(String::new(), |cd| format!("{cd:.4}")),
            u8::from(r.valve_open).to_string(),
        ]);
    }
    out.finish()
}

/// Decimals of the second for the `time_utc` column: whole seconds unless the samples are less than
/// a second apart (then enough decimals to tell them apart, at most 3).
fn utc_decimals(flight: &Flight) -> usize {
    match flight.samples.as_slice() {
        [a, b, ..] if b.t_s - a.t_s < 1.0 => (-(b.t_s - a.t_s).log10()).ceil().clamp(1.0, 3.0) as usize,
        _ => 0,
    }
}

/// `v` rounded to `digits` decimals.
pub fn round(v: f64, digits: i32) -> f64 {
    let p = 10f64.powi(digits);
    (v * p).round() / p
}

/// Writes `text` to `dir/name`, creating `dir`: into a temporary file beside it first, renamed over
/// the target only when complete, so a failed write never leaves a truncated file.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), ZpbError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(&tmp, text))
        .and_then(|_| std::fs::rename(&tmp, &path));
    result.map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        ZpbError::Write { path, source }
    })
}

/// Writes `summary.json`, `trajectory.csv` and `trajectory.geojson` into `dir`.
pub fn write_flight(dir: &Path, scenario: &Scenario, flight: &Flight, summary: &Summary) -> Result<(), ZpbError> {
    write_file(dir, "summary.json", &pretty(summary))?;
    write_file(dir, "trajectory.csv", &trajectory_csv(scenario, flight))?;
    write_file(dir, "trajectory.geojson", &(maps::trajectory_geojson(scenario, flight, summary) + "\n"))
}

fn pretty<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).unwrap_or_default() + "\n"
}

/// Writes a plan into `dir`: the flight files of its planned `flight` (`summary.json`,
/// `trajectory.csv`, `trajectory.geojson`), `strategy.json`, `scenario.json` (the mission's scenario,
/// ballast included, so that `zpb simulate DIR/scenario.json --strategy DIR/strategy.json` reproduces
/// the plan) and `plan.json`.
pub fn write_plan(dir: &Path, mission: &Mission, plan: &PlanResult, flight: &Flight) -> Result<(), ZpbError> {
    let mut summary = plan.summary.clone();
    summary.inputs.get_or_insert_with(|| mission.inputs_echo(&plan.strategy, None));
    write_flight(dir, &mission.scenario, flight, &summary)?;
    write_file(dir, "strategy.json", &pretty(&plan.strategy))?;
    write_file(dir, "scenario.json", &mission.scenario.to_json_pretty())?;
    write_file(dir, "plan.json", &pretty(plan))
}

/// Writes a Monte Carlo report: `montecarlo.json`, `landings.csv` (one row per run) and
/// `landings.geojson` (landing points and the mean point).
pub fn write_montecarlo(dir: &Path, r: &Report) -> Result<(), ZpbError> {
    write_file(dir, "montecarlo.json", &pretty(r))?;
    write_file(dir, "landings.csv", &landings_csv(r))?;
    write_file(dir, "landings.geojson", &maps::montecarlo_landings_geojson(r))
}

/// `landings.csv` of a Monte Carlo report: one row per run (outcome, launch and landing UTC, landing
/// point and speed, flight time, ballast left, airspace clearance, feasibility, landing surface, and
/// the model variant when the runs drew variants, the ensemble member when the weather is an
/// ensemble).
pub fn landings_csv(r: &Report) -> String {
    // The variant column only when the runs drew model variants (the file is unchanged otherwise).
    let with_variant = !r.by_variant.is_empty();
    let with_member = !r.by_member.is_empty();
    let mut header = vec![
        "run",
        "outcome",
        "launch_utc",
        "landing_utc",
        "landing_lat_deg",
        "landing_lon_deg",
        "landing_speed_m_s",
        "flight_time_s",
        "ballast_left_kg",
        "airspace_clearance_km",
        "feasible",
        "landing_surface",
    ];
    if with_variant {
        header.push("variant");
    }
    if with_member {
        header.push("member");
    }
    let mut csv = CsvText::new(header);
    let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6}"));
    for x in &r.results {
        let mut row = vec![
            x.run.to_string(),
            x.outcome.as_str().to_string(),
            x.launch_utc.clone(),
            x.landing_utc.clone().unwrap_or_default(),
            o(x.landing_lat_deg),
            o(x.landing_lon_deg),
            o(x.landing_speed_m_s),
            format!("{:.1}", x.flight_time_s),
            format!("{:.3}", x.ballast_left_kg),
            format!("{:.3}", x.airspace_clearance_km),
            x.feasible.to_string(),
            x.landing_surface.map_or("", |s| s.as_str()).to_string(),
        ];
        if with_variant {
            row.push(x.variant.clone().unwrap_or_default());
        }
        if with_member {
            row.push(x.member.map_or(String::new(), |m| m.to_string()));
        }
        csv.record(row);
    }
    csv.finish()
}

/// Writes a sweep's landing points (`landings.kml`, `landings.geojson`, `landings.html`,
/// `landings.svg`) into `dir`, with the launch point at `launch_deg` (latitude, longitude) and the
/// airspace when the sweep has one (a mission's launch window).
pub fn write_sweep_landings(
    dir: &Path,
    table: &Table,
    launch_deg: (f64, f64),
    airspace: Option<&Airspace>,
) -> Result<Vec<PathBuf>, ZpbError> {
    write_file(dir, "landings.kml", &maps::sweep_landings_kml(&table.title, launch_deg, &table.landings, airspace))?;
    write_file(dir, "landings.geojson", &maps::sweep_landings_geojson(launch_deg, &table.landings))?;
    // The same points on a map page and a picture, in the table's order (for a launch-time sweep: by
    // launch time).
    let mut near: Vec<(f64, f64)> = table.landings.iter().filter_map(|l| Some((l.lat_deg?, l.lon_deg?))).collect();
    near.push(launch_deg);
    near.extend(airspace.map(|a| a.boundary()).unwrap_or_default());
    let page = web::sweep_page(
        &table.title,
        "landings by case",
        &table.landings,
        Some(launch_deg),
        airspace,
        &web::land_near(&near),
    );
    write_file(dir, "landings.html", &page)?;
    write_file(dir, "landings.svg", &plots::sweep_landings_svg(&table.title, launch_deg, &table.landings, airspace)?)?;
    Ok(["landings.kml", "landings.geojson", "landings.html", "landings.svg"].iter().map(|n| dir.join(n)).collect())
}

/// Writes the flight plots, `trajectory.kml`, `map.geojson` and `map.html` for `series` into `dir`.
pub fn write_pictures(
    dir: &Path,
    name: &str,
    series: &[Series<'_>],
    airspace: Option<&Airspace>,
) -> Result<Vec<PathBuf>, ZpbError> {
    let mut files = plots::flight_plots(dir, series, airspace)?;
    write_file(dir, "trajectory.kml", &maps::kml(name, series, airspace, None))?;
    write_file(dir, "map.geojson", &maps::geojson(series, airspace, None))?;
    let mut near: Vec<(f64, f64)> =
        series.iter().flat_map(|s| maps::track_points(s.flight)).map(|p| (p.lat_deg, p.lon_deg)).collect();
    near.extend(airspace.map(|a| a.boundary()).unwrap_or_default());
    write_file(dir, "map.html", &web::flight_page(name, series, airspace, &web::land_near(&near)))?;
    files.push(dir.join("trajectory.kml"));
    files.push(dir.join("map.geojson"));
    files.push(dir.join("map.html"));
    Ok(files)
}

/// Writes the landing scatter, `footprint.kml`, `footprint.geojson` and `map.html` of a Monte Carlo
/// report into `dir`. Without a footprint (fewer than two runs landed: the report's warning says so)
/// the scatter plot is left out and the maps show what there is.
pub fn write_montecarlo_pictures(
    dir: &Path,
    r: &Report,
    nominal: &Series<'_>,
    airspace: Option<&Airspace>,
) -> Result<Vec<PathBuf>, ZpbError> {
    let mut files = Vec::new();
    if r.footprint.is_some() {
        files.push(plots::landing_scatter(dir, r, airspace)?);
    }
    write_file(
        dir,
        "footprint.kml",
        &maps::kml(&format!("{} Monte Carlo", r.mission), std::slice::from_ref(nominal), airspace, Some(r)),
    )?;
    write_file(dir, "footprint.geojson", &maps::geojson(std::slice::from_ref(nominal), airspace, Some(r)))?;
    let mut near: Vec<(f64, f64)> =
        r.results.iter().filter_map(|x| Some((x.landing_lat_deg?, x.landing_lon_deg?))).collect();
    near.extend(maps::track_points(nominal.flight).iter().map(|p| (p.lat_deg, p.lon_deg)));
    near.extend(airspace.map(|a| a.boundary()).unwrap_or_default());
    write_file(dir, "map.html", &web::montecarlo_page(r, nominal, airspace, &web::land_near(&near)))?;
    files.push(dir.join("footprint.kml"));
    files.push(dir.join("footprint.geojson"));
    files.push(dir.join("map.html"));
    Ok(files)
}

/// An output folder being written by one run: the files go into a staging folder inside it and are
/// moved into place together by [`OutDir::commit`], so an interrupted or failed run leaves the folder
/// as it was; a lock file keeps a second run from writing into the same folder at the same time.
pub struct OutDir {
    dir: PathBuf,
    staging: PathBuf,
    lock: PathBuf,
    committed: bool,
    /// The folder did not exist before: a failed run removes it again (if still empty).
    created: bool,
    /// What opening did beyond the ordinary (a stale lock taken over), for stderr.
    note: Option<String>,
}

/// Name of the lock file inside an output folder in use.
pub const LOCK_FILE: &str = ".zpb-lock";

impl OutDir {
    /// Opens `dir` for writing (creating it), taking its lock.
    pub fn open(dir: &Path) -> Result<Self, ZpbError> {
        let fail = |path: &Path, source| ZpbError::Write { path: path.to_path_buf(), source };
        if dir.exists() && !dir.is_dir() {
            return Err(ZpbError::NotAFolder(dir.to_path_buf()));
        }
        let created = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| fail(dir, e))?;
        let lock = dir.join(LOCK_FILE);
        let mut note = None;
        if let Err(e) = take_lock(&lock) {
            if e.kind() != std::io::ErrorKind::AlreadyExists {
                return Err(fail(&lock, e));
            }
            let owner = LockOwner::read(&lock);
            match owner.as_ref().filter(|o| o.is_gone()) {
                Some(gone) => {
                    take_over(dir, &lock, gone).map_err(|e| fail(&lock, e))?;
                    note = Some(format!(
                        "took over the lock {} of zpb process {}, which is no longer running (an interrupted run); its staging folder was removed",
                        lock.display(),
                        gone.pid
                    ));
                }
                None => {
                    let holder = owner.map(|o| format!("process {} on {}", o.pid, o.host));
                    return Err(ZpbError::Locked { dir: dir.to_path_buf(), lock, holder });
                }
            }
        }
        let staging = dir.join(format!(".zpb-staging-{}", std::process::id()));
        let out = Self { dir: dir.to_path_buf(), staging, lock, committed: false, created, note };
        std::fs::create_dir_all(&out.staging).map_err(|e| fail(&out.staging, e))?;
        Ok(out)
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The lock file this run holds.
    pub fn lock_path(&self) -> &Path {
        &self.lock
    }

    /// Whether the folder was created by this run (a failed run removes it again when empty).
    pub fn created(&self) -> bool {
        self.created
    }

    /// A note for stderr when opening took over the stale lock of a run that is gone.
    pub fn note(&self) -> Option<&str> {
        self.note.as_deref()
    }

    /// Moves every staged file into the folder (each by one rename, replacing an older file of the
    /// same name), then releases the lock.
    pub fn commit(mut self) -> Result<(), ZpbError> {
        // Every target name is checked before the first file moves: a folder where a file goes (or a
        // file where a folder goes) fails the run with the folder as it was.
        check_targets(&self.staging, &self.dir)?;
        move_into(&self.staging, &self.dir)?;
        self.committed = true;
        let _ = std::fs::remove_dir_all(&self.staging);
        let _ = std::fs::remove_file(&self.lock);
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
            let _ = std::fs::remove_file(&self.lock);
            if self.created {
                // Only an empty folder goes (`remove_dir` refuses any other).
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }
}

/// Creates the lock file (only if none exists) holding this process's id and host.
fn take_lock(lock: &Path) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(lock)?;
    let _ = write!(f, "{}\n{}\n", std::process::id(), host_name());
    Ok(())
}

/// This machine's name (Linux: /proc/sys/kernel/hostname), or `unknown`.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname").map_or_else(|_| "unknown".into(), |h| h.trim().to_string())
}

/// Who holds a lock: the process id and host written in it.
#[derive(Debug, Clone, PartialEq)]
struct LockOwner {
    pid: u32,
    host: String,
}

impl LockOwner {
    /// The lock's owner, if the file names one (a lock written before hosts were recorded names its
    /// process only: this host is assumed).
    fn read(lock: &Path) -> Option<Self> {
        let text = std::fs::read_to_string(lock).ok()?;
        let mut lines = text.lines();
        let pid = lines.next()?.trim().parse().ok()?;
        let host = lines.next().map_or_else(host_name, |h| h.trim().to_string());
        Some(Self { pid, host })
    }

    /// Whether the owner is known to be gone: on this host, where the process table can be read
    /// (/proc), and no process of that id runs. Anything else (another host, no /proc, the id in
    /// use, possibly by another program) counts as alive: the lock is refused, never broken.
    fn is_gone(&self) -> bool {
        let proc_fs = Path::new("/proc/self").exists();
        proc_fs
            && self.host == host_name()
            && self.pid != std::process::id()
            && !Path::new("/proc").join(self.pid.to_string()).exists()
    }
}

/// Takes over the lock of a run that is gone: the lock is moved aside (one rename, so that of two
/// runs taking over at once only one gets it), checked to be still the dead run's (not a fresh lock
/// another run took meanwhile: then it is put back and the lock refused), removed with the dead
/// run's staging folder, and taken anew.
fn take_over(dir: &Path, lock: &Path, gone: &LockOwner) -> std::io::Result<()> {
    let aside = dir.join(format!("{LOCK_FILE}.stale-{}", std::process::id()));
    std::fs::rename(lock, &aside)?;
    if LockOwner::read(&aside).as_ref() != Some(gone) {
        let _ = std::fs::hard_link(&aside, lock);
        let _ = std::fs::remove_file(&aside);
        return Err(std::io::Error::new(std::io::ErrorKind::AlreadyExists, "another zpb run took the lock meanwhile"));
    }
    std::fs::remove_file(&aside)?;
    let _ = std::fs::remove_dir_all(dir.join(format!(".zpb-staging-{}", gone.pid)));
    take_lock(lock)
}

/// Checks that every file of the tree `from` can replace its namesake in `to`: no folder (or other
/// non-file) stands where a file goes, no file where a folder goes.
fn check_targets(from: &Path, to: &Path) -> Result<(), ZpbError> {
    let fail = |path: &Path, source| ZpbError::Write { path: path.to_path_buf(), source };
    for entry in std::fs::read_dir(from).map_err(|e| fail(from, e))? {
        let entry = entry.map_err(|e| fail(from, e))?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        let Ok(meta) = std::fs::symlink_metadata(&dst) else { continue };
        if src.is_dir() {
            if !meta.is_dir() {
                let why = "it exists and is not a folder, and a folder of that name is to be written there";
                return Err(fail(&dst, std::io::Error::other(why)));
            }
            check_targets(&src, &dst)?;
        } else if !meta.is_file() {
            let why = "it exists and is not a file (a folder?), and a file of that name is to be written there; nothing in the folder was replaced";
            return Err(fail(&dst, std::io::Error::other(why)));
        }
    }
    Ok(())
}

/// Moves the tree `from` into `to`, file by file (folders merged).
fn move_into(from: &Path, to: &Path) -> Result<(), ZpbError> {
    let fail = |path: &Path, source| ZpbError::Write { path: path.to_path_buf(), source };
    for entry in std::fs::read_dir(from).map_err(|e| fail(from, e))? {
        let entry = entry.map_err(|e| fail(from, e))?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if src.is_dir() {
            std::fs::create_dir_all(&dst).map_err(|e| fail(&dst, e))?;
            move_into(&src, &dst)?;
        } else {
            std::fs::rename(&src, &dst).map_err(|e| fail(&dst, e))?;
        }
    }
    Ok(())
}
