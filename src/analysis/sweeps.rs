//! Briefing tables: ballast rate by drop altitude and float time, and the paper's launch-time and
//! helium-mass studies (§4.2.1–4.2.2). Cases run in parallel (rayon) and in order.

use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::environment::time::UtcInstant;
use crate::error::ZpbError;
use crate::paper;
use crate::planner::ballast_rate::softest_rate;
use crate::progress::{Counter, Observer};
use crate::sim::flight::Flight;
use rayon::prelude::*;

/// A table: named columns (units in the names), one value per cell (`None` = not applicable).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub title: String,
    pub columns: Vec<(&'static str, usize)>,
    pub rows: Vec<Vec<Cell>>,
    pub notes: Vec<String>,
}

/// A table cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Number(f64),
    Text(String),
    Empty,
}

fn num(v: f64) -> Cell {
    Cell::Number(v)
}

fn opt(v: Option<f64>) -> Cell {
    v.map_or(Cell::Empty, Cell::Number)
}

/// "Which ballast rate for a drop at z after a float of m minutes?" for every pair.
pub fn ballast(
    scenario: &Scenario,
    drop_altitudes_m: &[f64],
    float_mins: &[f64],
    progress: &dyn Observer,
) -> Result<Table, ZpbError> {
    let cases: Vec<(f64, f64)> =
        float_mins.iter().flat_map(|&f| drop_altitudes_m.iter().map(move |&z| (f, z))).collect();
    let p = Counter::new(progress, "ballast table cases", Some(cases.len()), 1);
    let rows: Vec<Vec<Cell>> = cases
        .par_iter()
        .map(|&(fm, z)| {
            let r = softest_rate(scenario, z, fm * 60.0);
            p.tick(String::new);
            let paper = paper::table2_row(fm, z).map(|row| row.rate_kg_s);
            match r {
                Ok(a) => {
                    let max_distance = crate::fly(scenario, &a.strategy).map(|(_, s)| s.max_distance_km)?;
                    Ok(vec![
                        num(fm),
                        num(z),
                        num(a.rate_kg_s),
                        opt(paper),
                        num(a.ballast_used_kg),
                        opt(a.landing_speed_m_s),
                        num(a.range_km),
                        num(max_distance),
                        num(a.flight_time_s / 3600.0),
                        Cell::Text(a.outcome.as_str().into()),
                    ])
                }
                Err(ZpbError::Invalid { rule, .. }) => Ok(vec![
                    num(fm),
                    num(z),
                    Cell::Empty,
                    opt(paper),
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Text(format!("no drop: {rule}")),
                ]),
                Err(e) => Err(e),
            }
        })
        .collect::<Result<_, ZpbError>>()?;
    Ok(Table {
        title: format!("Ballast rate for the paper's strategy — {}", scenario.file.name),
        columns: vec![("float_min", 0), ("drop_altitude_m", 0), ("rate_kg_s", 4), ("paper_rate_kg_s", 3), ("ballast_used_kg", 1), ("landing_speed_m_s", 3), ("range_km", 2), ("max_distance_km", 2), ("flight_time_h", 2), ("outcome", 0)],
        rows,
        notes: vec!["Rate: the softest-landing rate (largest rate that does not make the balloon climb back after the drop starts). Paper rate: Tang et al. 2022, Table 2, where the case is one of its missions.".into()],
    })
}

/// One case of a sweep with its flight, for plots.
pub struct SweepCase {
    pub label: String,
    pub scenario: Scenario,
    pub flight: Flight,
}

fn flight_row(lead: Cell, scenario: &Scenario, strategy: &Strategy) -> Result<(Vec<Cell>, Flight), ZpbError> {
    let (flight, s) = crate::fly(scenario, strategy)?;
    let row = vec![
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
        Cell::Text(s.outcome.as_str().into()),
    ];
    Ok((row, flight))
}

const FLIGHT_COLUMNS: [(&str, usize); 10] = [
    ("helium_vented_kg", 1),
    ("helium_final_kg", 1),
    ("max_ascent_speed_m_s", 3),
    ("float_altitude_m", 0),
    ("max_altitude_m", 0),
    ("flight_time_h", 2),
    ("range_km", 1),
    ("azimuth_deg", 1),
    ("landing_speed_m_s", 3),
    ("outcome", 0),
];

/// The launch-time study: one flight per launch time.
pub fn launch_time(
    scenario: &Scenario,
    times_utc: &[String],
    strategy: &Strategy,
    progress: &dyn Observer,
) -> Result<(Table, Vec<SweepCase>), ZpbError> {
    let p = Counter::new(progress, "launch-time table cases", Some(times_utc.len()), 1);
    let rows = times_utc
        .par_iter()
        .map(|t| {
            let parsed = UtcInstant::parse(t).map_err(|e| ZpbError::Invalid {
                path: "--times".into(),
                field: "time".into(),
                value: t.clone(),
                rule: e.reason,
            })?;
            let sc = scenario.derive(&format!("launch at {parsed}"), |f| f.launch.time_utc = parsed.to_string())?;
            let (row, flight) = flight_row(Cell::Text(parsed.to_string()), &sc, strategy)?;
            p.tick(String::new);
            Ok((row, SweepCase { label: format!("launch {parsed}"), scenario: sc, flight }))
        })
        .collect::<Result<Vec<_>, ZpbError>>()?;
    let mut columns = vec![("launch_utc", 0)];
    columns.extend(FLIGHT_COLUMNS);
    let (rows, cases) = rows.into_iter().unzip();
    Ok((Table { title: format!("Launch time — {}", scenario.file.name), columns, rows, notes: vec![] }, cases))
}

/// The helium-mass study: one flight per initial helium mass (the table and each case's flight).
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
            let (row, flight) = flight_row(num(m), &sc, strategy)?;
            p.tick(String::new);
            Ok((row, SweepCase { label: format!("helium {m:.0} kg"), scenario: sc, flight }))
        })
        .collect::<Result<Vec<_>, ZpbError>>()?;
    let mut columns = vec![("helium_initial_kg", 1)];
    columns.extend(FLIGHT_COLUMNS);
    let (rows, cases) = rows.into_iter().unzip();
    Ok((Table { title: format!("Initial helium mass — {}", scenario.file.name), columns, rows, notes: vec![] }, cases))
}

/// Parses `a:b:step` (inclusive) or `a,b,c` into numbers; `what` names the option in errors.
pub fn parse_values(text: &str, what: &str) -> Result<Vec<f64>, ZpbError> {
    let bad = |rule: &str| ZpbError::Invalid {
        path: "command line".into(),
        field: what.into(),
        value: text.into(),
        rule: rule.into(),
    };
    let nums: Vec<f64> = text
        .split([',', ':'])
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad("write numbers as a,b,c or from:to:step"))?;
    if nums.iter().any(|v| !v.is_finite()) {
        return Err(bad("values must be finite"));
    }
    let values = if text.contains(':') {
        let [a, b, step] = nums[..] else { return Err(bad("a range is from:to:step")) };
        if step <= 0.0 || b < a {
            return Err(bad("a range needs from <= to and step > 0"));
        }
        let n = ((b - a) / step + 1e-9).floor() as usize + 1;
        (0..n).map(|k| a + k as f64 * step).collect()
    } else {
        nums
    };
    if values.is_empty() || values.len() > 500 {
        return Err(bad("give 1 to 500 values"));
    }
    Ok(values)
}
