//! Briefing tables: ballast rate by drop altitude and float time, and the paper's launch-time and
//! helium-mass studies (§4.2.1–4.2.2), and the launch window of a mission (re-planned per launch
//! time). Cases run in parallel (rayon) and in order.

use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::environment::time::UtcInstant;
use crate::error::ZpbError;
use crate::paper;
use crate::planner::ballast_rate::softest_rate;
use crate::planner::optimize;
use crate::progress::{Counter, Observer, Quiet};
use crate::sim::flight::Flight;
use crate::sim::summary::Summary;
use rayon::prelude::*;

/// A table: named columns (units in the names), one value per cell (`None` = not applicable).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Table {
    pub title: String,
    pub columns: Vec<(&'static str, usize)>,
    pub rows: Vec<Vec<Cell>>,
    pub notes: Vec<String>,
    /// Each case's landing point (in row order), for the sweep's map of landings.
    pub landings: Vec<SweepLanding>,
    /// The launch site (lat°, lon°): its time zone gives the local times the text tables show
    /// beside UTC.
    pub launch_deg: (f64, f64),
}

/// Where one case of a sweep came down.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SweepLanding {
    /// The case in words: launch time, helium mass, float time and drop altitude…
    pub label: String,
    /// Touchdown (none unless the flight landed, or was cut down and its payload landed).
    pub lat_deg: Option<f64>,
    pub lon_deg: Option<f64>,
    pub landing_utc: Option<String>,
    pub landing_speed_m_s: Option<f64>,
    /// `land` or `water` at the touchdown point (none unless landed).
    pub landing_surface: Option<String>,
    pub outcome: String,
    /// Go (every requirement met) or no-go, for a sweep judged against a mission (the launch
    /// window); none for sweeps without requirements.
    pub go: Option<bool>,
}

impl SweepLanding {
    fn of(label: String, s: &Summary) -> Self {
        Self {
            label,
            lat_deg: s.landing_lat_deg,
            lon_deg: s.landing_lon_deg,
            landing_utc: s.landing_utc.clone(),
            landing_speed_m_s: s.landing_speed_m_s,
            landing_surface: s.landing_surface.map(|x| x.as_str().to_string()),
            outcome: s.outcome.as_str().into(),
            go: None,
        }
    }

    /// A case that did not fly (no drop possible, a launch the inputs cannot fly).
    fn none(label: String, outcome: &str) -> Self {
        Self {
            label,
            lat_deg: None,
            lon_deg: None,
            landing_utc: None,
            landing_speed_m_s: None,
            landing_surface: None,
            outcome: outcome.into(),
            go: None,
        }
    }
}

/// The landing columns every table carries (UTC, latitude, longitude, land or water; empty unless
/// landed).
const LANDING_COLUMNS: [(&str, usize); 4] =
    [("landing_utc", 0), ("landing_lat_deg", 4), ("landing_lon_deg", 4), ("landing_surface", 0)];

fn landing_cells(s: &Summary) -> [Cell; 4] {
    [
        s.landing_utc.clone().map_or(Cell::Empty, Cell::Text),
        opt(s.landing_lat_deg),
        opt(s.landing_lon_deg),
        s.landing_surface.map_or(Cell::Empty, |x| Cell::Text(x.as_str().into())),
    ]
}

/// A table cell.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Cell {
    Number(f64),
    Text(String),
    /// Yes or no (`yes`/`no` in Markdown and CSV, a boolean in JSON).
    Flag(bool),
    Empty,
}

fn num(v: f64) -> Cell {
    Cell::Number(v)
}

fn opt(v: Option<f64>) -> Cell {
    v.map_or(Cell::Empty, Cell::Number)
}

/// "Which ballast rate for a drop at z after a float of m minutes?" for every pair.
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let t = zpb::ballast_table(&scenario, &[10_000.0], &[30.0], &zpb::Quiet)?;
/// assert_eq!(t.rows.len(), 1);
/// // The paper's Table 2 rate of this case (Mission A) is in its column.
/// let paper = t.columns.iter().position(|c| c.0 == "paper_rate_kg_s").unwrap();
/// assert_eq!(t.rows[0][paper], zpb::Cell::Number(1.023));
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn ballast(
    scenario: &Scenario,
    drop_altitudes_m: &[f64],
    float_mins: &[f64],
    progress: &dyn Observer,
) -> Result<Table, ZpbError> {
    let cases: Vec<(f64, f64)> =
        float_mins.iter().flat_map(|&f| drop_altitudes_m.iter().map(move |&z| (f, z))).collect();
    let p = Counter::new(progress, "ballast table cases", Some(cases.len()), 1);
    let rows: Vec<(Vec<Cell>, SweepLanding)> = cases
        .par_iter()
        .map(|&(fm, z)| {
            let r = softest_rate(scenario, z, fm * 60.0);
            p.tick(String::new);
            let paper = paper::table2_row(fm, z).map(|row| row.rate_kg_s);
            let label = format!("float {fm:.0} min, drop at {z:.0} m");
            match r {
                Ok(a) => {
                    let (_, s) = crate::fly(scenario, &a.strategy)?;
                    let mut row = vec![
                        num(fm),
                        num(z),
                        num(a.rate_kg_s),
                        opt(paper),
                        num(a.ballast_used_kg),
                        opt(a.landing_speed_m_s),
                        num(a.range_km),
                        num(s.max_distance_km),
                        num(a.flight_time_s / 3600.0),
                    ];
                    row.extend(landing_cells(&s));
                    row.push(Cell::Text(a.outcome.as_str().into()));
                    Ok((row, SweepLanding::of(format!("{label}, {:.3} kg/s", a.rate_kg_s), &s)))
                }
                Err(ZpbError::Invalid { rule, .. }) => Ok((
                    vec![
                        num(fm),
                        num(z),
                        Cell::Empty,
                        opt(paper),
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Text(format!("no drop: {rule}")),
                    ],
                    SweepLanding::none(label, "no drop"),
                )),
                Err(e) => Err(e),
            }
        })
        .collect::<Result<_, ZpbError>>()?;
    let (rows, landings) = rows.into_iter().unzip();
    Ok(Table {
        title: format!("Ballast rate for the paper's strategy — {}", scenario.name()),
        columns: vec![("float_min", 0), ("drop_altitude_m", 0), ("rate_kg_s", 4), ("paper_rate_kg_s", 3), ("ballast_used_kg", 1), ("landing_speed_m_s", 3), ("range_km", 2), ("max_distance_km", 2), ("flight_time_h", 2), LANDING_COLUMNS[0], LANDING_COLUMNS[1], LANDING_COLUMNS[2], LANDING_COLUMNS[3], ("outcome", 0)],
        rows,
        launch_deg: scenario.launch_deg(),
        notes: vec!["Rate: the softest-landing rate (largest rate that does not make the balloon climb back after the drop starts). Paper rate: Tang et al. 2022, Table 2, where the case is one of its missions.".into()],
        landings,
    })
}

/// One case of a sweep with its flight, for plots.
#[non_exhaustive]
pub struct SweepCase {
    pub label: String,
    pub scenario: Scenario,
    pub flight: Flight,
}

fn flight_row(
    lead: Cell,
    label: &str,
    scenario: &Scenario,
    strategy: &Strategy,
) -> Result<(Vec<Cell>, Flight, SweepLanding), ZpbError> {
    let (flight, s) = crate::fly(scenario, strategy)?;
    let mut row = vec![
        lead,
        num(s.helium_vented_kg),
        num(s.helium_final_kg),
        num(s.max_ascent_speed_m_s),
        opt(s.float_altitude_m),
        num(s.max_altitude_m),
        num(s.flight_time_s / 3600.0),
        num(s.range_km),
        num(s.azimuth_deg),
        opt(s.landing_speed_m_s),
    ];
    row.extend(landing_cells(&s));
    row.push(Cell::Text(s.outcome.as_str().into()));
    Ok((row, flight, SweepLanding::of(label.to_string(), &s)))
}

const FLIGHT_COLUMNS: [(&str, usize); 14] = [
    ("helium_vented_kg", 1),
    ("helium_final_kg", 1),
    ("max_ascent_speed_m_s", 3),
    ("float_altitude_m", 0),
    ("max_altitude_m", 0),
    ("flight_time_h", 2),
    ("range_km", 1),
    ("azimuth_deg", 1),
    ("landing_speed_m_s", 3),
    LANDING_COLUMNS[0],
    LANDING_COLUMNS[1],
    LANDING_COLUMNS[2],
    LANDING_COLUMNS[3],
    ("outcome", 0),
];

/// The launch-time study: one flight per launch time.
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let times = "2019-08-08T16:00Z,2019-08-08T22:00Z";
/// let times = zpb::lists::times(times, "--times", zpb::lists::DEFAULT_MAX_CASES, None)?;
/// let (t, cases) = zpb::launch_time_table(&scenario, &times, &zpb::Strategy::none(), &zpb::Quiet)?;
/// assert_eq!((t.rows.len(), cases.len()), (2, 2));
/// assert_eq!(t.rows[1][0], zpb::Cell::Text("2019-08-08T22:00:00Z".into()));
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn launch_time(
    scenario: &Scenario,
    times_utc: &[UtcInstant],
    strategy: &Strategy,
    progress: &dyn Observer,
) -> Result<(Table, Vec<SweepCase>), ZpbError> {
    let p = Counter::new(progress, "launch-time table cases", Some(times_utc.len()), 1);
    let rows = times_utc
        .par_iter()
        .map(|&t| {
            let sc = scenario.with_launch_time(t)?;
            let label = format!("launch {t}");
            let (row, flight, landing) = flight_row(Cell::Text(t.to_string()), &label, &sc, strategy)?;
            p.tick(String::new);
            Ok((row, landing, SweepCase { label, scenario: sc, flight }))
        })
        .collect::<Result<Vec<_>, ZpbError>>()?;
    let mut columns = vec![("launch_utc", 0)];
    columns.extend(FLIGHT_COLUMNS);
    let (rows, landings, cases) = unzip3(rows);
    let title = format!("Launch time — {}", scenario.name());
    Ok((Table { title, columns, rows, notes: vec![], landings, launch_deg: scenario.launch_deg() }, cases))
}

fn unzip3<A, B, C>(v: Vec<(A, B, C)>) -> (Vec<A>, Vec<B>, Vec<C>) {
    let (mut a, mut b, mut c) = (Vec::with_capacity(v.len()), Vec::with_capacity(v.len()), Vec::with_capacity(v.len()));
    for (x, y, z) in v {
        a.push(x);
        b.push(y);
        c.push(z);
    }
    (a, b, c)
}

/// The launch window of a mission: for each launch time the mission is planned afresh (its
/// `decisions`, open loop, as `zpb plan` does; a `robust` block is not re-planned), as a crew
/// would before a launch at that hour, since the float time, the sun and the weather the descent
/// meets all change with it. Per launch time: feasible or not (and the missed requirements), range,
/// landing point, UTC and speed, ballast used, flight time. The launch times are planned in
/// parallel (each plan is deterministic, so the table is the same with one thread and many).
///
/// ```
/// let mission = zpb::Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json"))?;
/// let times = "2019-08-08T16:00Z:2019-08-08T22:00Z:6h";
/// let times = zpb::lists::times(times, "--times", zpb::lists::DEFAULT_MAX_CASES, None)?;
/// let t = zpb::launch_window(&mission, &times, &zpb::Quiet)?;
/// assert_eq!(t.rows.len(), 2);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn launch_window(mission: &Mission, times_utc: &[UtcInstant], progress: &dyn Observer) -> Result<Table, ZpbError> {
    let p = Counter::new(progress, "launch-window plans", Some(times_utc.len()), 1);
    let rows = times_utc
        .par_iter()
        .map(|&t| {
            // A launch the inputs cannot fly (e.g. outside a forecast's valid times) is a row that
            // says why, not an error for the whole window.
            let m = match mission.launched_at(t) {
                Ok(m) => m,
                Err(ZpbError::Invalid { field, rule, .. }) => {
                    p.tick(String::new);
                    let mut row = vec![Cell::Text(t.to_string()), Cell::Text("no-go".into()), Cell::Flag(false)];
                    row.extend(std::iter::repeat_n(Cell::Empty, 9));
                    row.push(Cell::Text(format!("not planned: {field}: {rule}")));
                    let landing =
                        SweepLanding { go: Some(false), ..SweepLanding::none(format!("launch {t}"), "not planned") };
                    return Ok((row, landing));
                }
                Err(e) => return Err(e),
            };
            let plan = optimize::plan(&m, &Quiet)?;
            p.tick(String::new);
            let s = &plan.summary;
            let mut row = vec![
                Cell::Text(t.to_string()),
                Cell::Text(if plan.feasible { "go" } else { "no-go" }.into()),
                Cell::Flag(plan.feasible),
                num(s.range_km),
                opt(s.landing_speed_m_s),
            ];
            row.extend(landing_cells(s));
            row.extend([
                num(s.ballast_dropped_kg),
                num(s.flight_time_s / 3600.0),
                Cell::Text(s.outcome.as_str().into()),
                Cell::Text(plan.binding.join("; ")),
            ]);
            Ok((row, SweepLanding { go: Some(plan.feasible), ..SweepLanding::of(format!("launch {t}"), s) }))
        })
        .collect::<Result<Vec<_>, ZpbError>>()?;
    let (rows, landings) = rows.into_iter().unzip();
    let mut notes = vec![format!(
        "Each launch time is planned afresh (`zpb plan` of {} with the launch moved; open loop). go (feasible): every requirement met; no-go: a requirement missed; missed: the requirements the best plan misses, worst first. landing_surface: land or water at the touchdown (a requirement only when the mission sets requirements.landing_surface to land).",
        mission.path
    )];
    if mission.robust.is_some() {
        notes.push("The mission's robust block is not re-planned here: these are its open-loop plans.".into());
    }
    Ok(Table {
        title: format!("Launch window — {}", mission.name()),
        columns: vec![
            ("launch_utc", 0),
            ("go_no_go", 0),
            ("feasible", 0),
            ("range_km", 1),
            ("landing_speed_m_s", 2),
            LANDING_COLUMNS[0],
            LANDING_COLUMNS[1],
            LANDING_COLUMNS[2],
            LANDING_COLUMNS[3],
            ("ballast_used_kg", 1),
            ("flight_time_h", 2),
            ("outcome", 0),
            ("missed", 0),
        ],
        rows,
        notes,
        landings,
        launch_deg: mission.scenario.launch_deg(),
    })
}

/// The helium-mass study: one flight per initial helium mass (the table and each case's flight).
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let (t, cases) = zpb::helium_table(&scenario, &[626.0, 676.0], &zpb::Strategy::none(), &zpb::Quiet)?;
/// assert_eq!(t.rows.len(), 2);
/// // More helium climbs faster (the paper's §4.2.2).
/// let speed = t.columns.iter().position(|c| c.0 == "max_ascent_speed_m_s").unwrap();
/// let v = |row: usize| match t.rows[row][speed] { zpb::Cell::Number(v) => v, _ => f64::NAN };
/// assert!(v(1) > v(0));
/// # let _ = cases;
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn helium(
    scenario: &Scenario,
    masses_kg: &[f64],
    strategy: &Strategy,
    progress: &dyn Observer,
) -> Result<(Table, Vec<SweepCase>), ZpbError> {
    let p = Counter::new(progress, "helium table cases", Some(masses_kg.len()), 1);
    let rows = masses_kg
        .par_iter()
        .map(|&m| {
            let sc = scenario.with_helium_mass(m)?;
            let label = format!("helium {m:.0} kg");
            let (row, flight, landing) = flight_row(num(m), &label, &sc, strategy)?;
            p.tick(String::new);
            Ok((row, landing, SweepCase { label, scenario: sc, flight }))
        })
        .collect::<Result<Vec<_>, ZpbError>>()?;
    let mut columns = vec![("helium_initial_kg", 1)];
    columns.extend(FLIGHT_COLUMNS);
    let (rows, landings, cases) = unzip3(rows);
    let title = format!("Initial helium mass — {}", scenario.name());
    Ok((Table { title, columns, rows, notes: vec![], landings, launch_deg: scenario.launch_deg() }, cases))
}
