//! Tables as Markdown, CSV and JSON.

use crate::analysis::sweeps::{Cell, Table};
use crate::output::csv_text::CsvText;
use serde_json::{Map, Value};
use std::fmt::Write as _;

impl Table {
    fn cell_text(&self, c: &Cell, col: usize) -> String {
        match c {
            Cell::Number(v) => format!("{:.*}", self.columns[col].1, v),
            Cell::Text(t) => t.clone(),
            Cell::Flag(b) => if *b { "yes" } else { "no" }.to_string(),
            Cell::Empty => String::new(),
        }
    }

    /// The table as Markdown: every `…_utc` time with the launch site's local time beside it.
    pub fn markdown(&self) -> String {
        let zone = crate::output::localtime::LocalZone::at(self.launch_deg.0, self.launch_deg.1);
        let with_local = |c: &Cell, col: usize| -> String {
            let text = self.cell_text(c, col);
            match (c, self.columns[col].0.ends_with("_utc")) {
                (Cell::Text(t), true) => crate::output::maps::utc_and_local(t, &zone),
                _ => text,
            }
        };
        let mut o = format!(
            "# {}\n\n| {} |\n|{}\n",
            self.title,
            self.columns.iter().map(|c| c.0).collect::<Vec<_>>().join(" | "),
            "---:|".repeat(self.columns.len())
        );
        for r in &self.rows {
            let cells: Vec<String> = r.iter().enumerate().map(|(i, c)| with_local(c, i)).collect();
            let _ = writeln!(o, "| {} |", cells.join(" | "));
        }
        for n in &self.notes {
            let _ = writeln!(o, "\n{n}");
        }
        let _ =
            writeln!(o, "\nTimes are UTC, with the local time of the launch site ({}) in brackets.", zone.describe());
        o
    }

    pub fn csv(&self) -> String {
        let mut o = CsvText::new(self.columns.iter().map(|c| c.0));
        for r in &self.rows {
            o.record(r.iter().enumerate().map(|(i, c)| self.cell_text(c, i)));
        }
        o.finish()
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
                            Cell::Flag(b) => Value::from(*b),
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
