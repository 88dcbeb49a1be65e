//! What zpb writes: readable text, tables, flight and Monte Carlo files, SVG plots, KML/GeoJSON maps,
//! interactive map pages and progress lines. Output never computes physics of its own.
//!
//! The CLI's surface (and an embedder's who writes the same files): the writers of `--out DIR`
//! ([`OutDir`] and the `write_*` functions), the readable texts ([`text`]), the progress observer
//! for a terminal ([`wanted`]), the ballast-rate chart and the weather table's [`Units`]. Tables and
//! weather profiles print themselves (`Table::markdown`, `csv`, `json`; `Profile::markdown`, …).

pub mod brief;
pub(crate) mod csv_text;
pub(crate) mod files;
pub mod localtime;
pub(crate) mod maps;
pub(crate) mod palette;
pub(crate) mod plots;
pub(crate) mod progress;
pub(crate) mod table;
pub mod text;
pub(crate) mod weather_table;
pub(crate) mod web;

pub use files::{
    trajectory_csv, write_file, write_flight, write_montecarlo, write_montecarlo_pictures, write_pictures, write_plan,
    write_sweep_landings, OutDir, LOCK_FILE, TRAJECTORY_COLUMNS,
};
pub use plots::ballast_chart;
pub use progress::wanted;
pub use weather_table::Units;
pub use web::{land_near, LandRing};

use crate::analysis::sweeps::SweepCase;
use crate::config::scenario::Scenario;
use crate::sim::flight::Flight;

/// A flight to draw, with its label, scenario and kind.
pub struct Series<'a> {
    pub label: String,
    pub scenario: &'a Scenario,
    pub flight: &'a Flight,
    pub kind: TrackKind,
}

impl<'a> Series<'a> {
    /// One case of a sweep (a launch time, a helium mass), drawn as a case.
    pub fn case(c: &'a SweepCase) -> Self {
        Series { label: c.label.clone(), scenario: &c.scenario, flight: &c.flight, kind: TrackKind::Case }
    }
}

/// What a track is, for its style (KML styles, line widths): the plan, the same balloon
/// uncontrolled, a member of an ensemble, a Monte Carlo cluster's track, or one case of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackKind {
    Planned,
    Uncontrolled,
    Member,
    Cluster,
    Case,
}

impl TrackKind {
    pub const ALL: [TrackKind; 5] =
        [TrackKind::Planned, TrackKind::Uncontrolled, TrackKind::Member, TrackKind::Cluster, TrackKind::Case];
    pub fn as_str(self) -> &'static str {
        match self {
            TrackKind::Planned => "planned",
            TrackKind::Uncontrolled => "uncontrolled",
            TrackKind::Member => "member",
            TrackKind::Cluster => "cluster",
            TrackKind::Case => "case",
        }
    }
}

#[cfg(test)]
mod tests;
