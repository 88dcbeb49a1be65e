//! Briefing tables: ballast rate by drop altitude and float time, and the paper's launch-time and
//! helium-mass studies (§4.2.1–4.2.2). Cases run in parallel (rayon) and in order.

use crate::error::ZpbError;
use crate::planner::ballast_rate::softest_rate;
use crate::scenario::Scenario;
use crate::strategy::Strategy;
use crate::time::UtcInstant;
use rayon::prelude::*;
use serde_json::{Map, Value};
use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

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

impl Table {
    fn cell_text(&self, c: &Cell, col: usize) -> String {
        match c {
            Cell::Number(v) => format!("{:.*}", self.columns[col].1, v),
            Cell::Text(t) => t.clone(),
            Cell::Empty => String::new(),
        }
    }

    pub fn markdown(&self) -> String {
        let mut o = format!(
            "# {}\n\n| {} |\n|{}\n",
            self.title,
            self.columns.iter().map(|c| c.0).collect::<Vec<_>>().join(" | "),
            "---:|".repeat(self.columns.len())
        );
        for r in &self.rows {
            let cells: Vec<String> = r.iter().enumerate().map(|(i, c)| self.cell_text(c, i)).collect();
            let _ = writeln!(o, "| {} |", cells.join(" | "));
        }
        for n in &self.notes {
            let _ = writeln!(o, "\n{n}");
        }
        o
    }

    pub fn csv(&self) -> String {
        let mut o = self.columns.iter().map(|c| c.0).collect::<Vec<_>>().join(",") + "\n";
        for r in &self.rows {
            let cells: Vec<String> = r.iter().enumerate().map(|(i, c)| self.cell_text(c, i)).collect();
            o += &(cells.join(",") + "\n");
        }
        o
    }

    pub fn json(&self) -> Value {
        let rows: Vec<Value> = self
            .rows
            .iter()
            .map(|r| {
                let mut m = Map::new();
                for (c, cell) in self.columns.iter().zip(r) {
                    m.insert(
                        c.0.to_string(),
                        match cell {
                            Cell::Number(v) if v.is_finite() => Value::from(*v),
                            Cell::Text(t) => Value::from(t.clone()),
                            _ => Value::Null,
                        },
                    );
                }
                Value::Object(m)
            })
            .collect();
        serde_json::json!({ "title": self.title, "rows": rows, "notes": self.notes })
    }
}

/// Progress of a sweep on stderr, when wanted.
struct Progress {
    enabled: bool,
    done: AtomicUsize,
    total: usize,
    what: &'static str,
}

impl Progress {
    fn tick(&self) {
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if self.enabled {
            eprint!("\r{}: {n}/{} cases   ", self.what, self.total);
            if n == self.total {
                eprintln!();
            }
        }
    }
}

/// The paper's Table 2: (float min, drop altitude m) → rate kg/s.
const PAPER_TABLE2: [(f64, f64, f64); 4] =
    [(30.0, 10_000.0, 1.023), (30.0, 8_000.0, 1.671), (60.0, 10_000.0, 1.024), (60.0, 8_000.0, 1.672)];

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
    progress: bool,
) -> Result<Table, ZpbError> {
    let cases: Vec<(f64, f64)> =
        float_mins.iter().flat_map(|&f| drop_altitudes_m.iter().map(move |&z| (f, z))).collect();
    let p = Progress { enabled: progress, done: AtomicUsize::new(0), total: cases.len(), what: "ballast table" };
    let rows: Vec<Vec<Cell>> = cases
        .par_iter()
        .map(|&(fm, z)| {
            let r = softest_rate(scenario, z, fm * 60.0);
            p.tick();
            let paper = PAPER_TABLE2.iter().find(|c| c.0 == fm && c.1 == z).map(|c| c.2);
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
    pub flight: crate::flight::Flight,
}

fn flight_row(
    lead: Cell,
    scenario: &Scenario,
    strategy: &Strategy,
) -> Result<(Vec<Cell>, crate::flight::Flight), ZpbError> {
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
    progress: bool,
) -> Result<(Table, Vec<SweepCase>), ZpbError> {
    let p =
        Progress { enabled: progress, done: AtomicUsize::new(0), total: times_utc.len(), what: "launch-time table" };
    let rows = times_utc
        .par_iter()
        .map(|t| {
            let parsed = UtcInstant::parse(t).map_err(|e| ZpbError::Invalid {
                path: "--times".into(),
                field: "time".into(),
                value: t.clone(),
                rule: e.reason,
            })?;
            let mut f = scenario.file.clone();
            f.launch.time_utc = parsed.to_string();
            let sc = Scenario::from_file(&format!("<launch at {parsed}>"), f)?;
            let (row, flight) = flight_row(Cell::Text(parsed.to_string()), &sc, strategy)?;
            p.tick();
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
    progress: bool,
) -> Result<(Table, Vec<SweepCase>), ZpbError> {
    let p = Progress { enabled: progress, done: AtomicUsize::new(0), total: masses_kg.len(), what: "helium table" };
    let rows = masses_kg
        .par_iter()
        .map(|&m| {
            let sc = scenario.with_helium_mass(m)?;
            let (row, flight) = flight_row(num(m), &sc, strategy)?;
            p.tick();
            Ok((row, SweepCase { label: format!("helium {m:.0} kg"), scenario: sc, flight }))
        })
        .collect::<Result<Vec<_>, ZpbError>>()?;
    let mut columns = vec![("helium_initial_kg", 1)];
    columns.extend(FLIGHT_COLUMNS);
    let (rows, cases) = rows.into_iter().unzip();
    Ok((Table { title: format!("Initial helium mass — {}", scenario.file.name), columns, rows, notes: vec![] }, cases))
}

/// The ballast table's rate against drop altitude, one line per float time, as SVG.
pub fn ballast_chart(t: &Table) -> Result<String, ZpbError> {
    let col = |name: &str| t.columns.iter().position(|c| c.0 == name);
    let (Some(fi), Some(zi), Some(ri)) = (col("float_min"), col("drop_altitude_m"), col("rate_kg_s")) else {
        return Err(ZpbError::Invalid {
            path: "table".into(),
            field: "columns".into(),
            value: "…".into(),
            rule: "not a ballast table".into(),
        });
    };
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in &t.rows {
        if let (Cell::Number(f), Cell::Number(z), Cell::Number(k)) = (&r[fi], &r[zi], &r[ri]) {
            let label = format!("float {f:.0} min");
            match lines.iter_mut().find(|l| l.0 == label) {
                Some(l) => l.1.push((z / 1000.0, *k)),
                None => lines.push((label, vec![(z / 1000.0, *k)])),
            }
        }
    }
    crate::plots::chart(
        "Softest-landing ballast rate",
        "ballast drop altitude (km)",
        "ballast flow rate (kg/s)",
        &lines,
    )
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
