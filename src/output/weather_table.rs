//! The `zpb weather` profile as Markdown and CSV.

use crate::analysis::weather::{Profile, ProfileRow};
use std::fmt::Write as _;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |x| format!("{x:.digits$}"))
}

/// One row's cells: altitude, pressure, temperature, then u, v and speed with `wind_digits`
/// decimals, and the direction.
fn cells(r: &ProfileRow, wind_digits: usize) -> [String; 7] {
    [
        format!("{:.1}", r.altitude_m),
        opt(r.pressure_pa, 1),
        opt(r.temperature_k, 2),
        opt(r.u_m_s, wind_digits),
        opt(r.v_m_s, wind_digits),
        opt(r.speed_m_s, wind_digits),
        opt(r.direction_from_deg, 1),
    ]
}

impl Profile {
    pub fn markdown(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "# {} — station {} at {:.4}°, {:.4}°, {}\n",
            self.source,
            self.station,
            self.latitude_deg,
            self.longitude_deg,
            self.time_utc.as_deref().unwrap_or("time unknown")
        );
        let _ = writeln!(
            o,
            "| altitude (m) | pressure (Pa) | temperature (K) | u (m/s) | v (m/s) | speed (m/s) | from (°) |"
        );
        let _ = writeln!(o, "|---:|---:|---:|---:|---:|---:|---:|");
        for r in &self.rows {
            let _ = writeln!(o, "| {} |", cells(r, 2).join(" | "));
        }
        o
    }

    pub fn csv(&self) -> String {
        let mut o = String::from("altitude_m,pressure_Pa,temperature_K,u_m_s,v_m_s,speed_m_s,direction_from_deg\n");
        for r in &self.rows {
            let _ = writeln!(o, "{}", cells(r, 3).join(","));
        }
        o
    }
}
