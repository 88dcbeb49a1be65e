//! The published numbers of Tang et al. (2022), *Aerospace* 9, 622, each written once with where it
//! is printed. The reproduction tables, the briefing sweeps, the valve calibration, mission files
//! (by naming their Table 2 mission) and the tests cite them from here.

use serde::{Deserialize, Serialize};

#[cfg_attr(not(feature = "reproduce"), allow(dead_code, reason = "read by `reproduce` (results/) and the tests"))]
/// The uncontrolled baseline flight of the paper's Table 1 balloon (§4.1, Figs 6–14; docs/MODEL.md §9).
pub mod baseline {
    /// Maximum altitude, m.
    pub const MAX_ALTITUDE_M: f64 = 20_200.9;
    /// Peak ascent speed, m/s (W-shaped ascent).
    pub const PEAK_ASCENT_SPEED_M_S: f64 = 9.285;
    /// Coldest gas minus air on ascent (supercooling), K.
    pub const SUPERCOOLING_K: f64 = -17.2;
    /// Warmest gas minus air at noon (superheat), K.
    pub const SUPERHEAT_K: f64 = 54.55;
    /// Helium vented over the whole flight, kg.
    pub const HELIUM_VENTED_KG: f64 = 183.1;
    /// Flight time, h ("about 18 h").
    pub const FLIGHT_TIME_H: f64 = 18.0;
    /// Landing speed, m/s.
    pub const LANDING_SPEED_M_S: f64 = 8.331;
    /// Descent time minus ascent time, min ("ascent about 75 min shorter than descent").
    pub const DESCENT_MINUS_ASCENT_MIN: f64 = 75.0;
    /// Distance launch → landing, km.
    pub const RANGE_KM: f64 = 438.405;
    /// Azimuth launch → landing, degrees from north.
    pub const AZIMUTH_DEG: f64 = 245.6;
}

/// A mission of the paper's Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaperMission {
    A,
    B,
    C,
    D,
}

/// One row of the paper's Table 2 with the results §4.3 reports for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table2Row {
    pub mission: PaperMission,
    /// Floating time before the valve opens, min (Table 2).
    pub float_min: f64,
    /// Ballast drop altitude, m (Table 2).
    pub drop_altitude_m: f64,
    /// Ballast flow rate, kg/s (Table 2).
    pub rate_kg_s: f64,
    /// Straight-line distance launch → landing, km (§5, conclusion 1).
    pub range_km: f64,
    /// "For all the flight missions, the flight time was less than 3 h" (§5), h.
    pub max_flight_time_h: f64,
}

/// The paper's Table 2 (with §5's ranges).
pub const TABLE2: [Table2Row; 4] = [
    Table2Row {
        mission: PaperMission::A,
        float_min: 30.0,
        drop_altitude_m: 10_000.0,
        rate_kg_s: 1.023,
        range_km: 63.17,
        max_flight_time_h: 3.0,
    },
    Table2Row {
        mission: PaperMission::B,
        float_min: 30.0,
        drop_altitude_m: 8_000.0,
        rate_kg_s: 1.671,
        range_km: 62.28,
        max_flight_time_h: 3.0,
    },
    Table2Row {
        mission: PaperMission::C,
        float_min: 60.0,
        drop_altitude_m: 10_000.0,
        rate_kg_s: 1.024,
        range_km: 70.46,
        max_flight_time_h: 3.0,
    },
    Table2Row {
        mission: PaperMission::D,
        float_min: 60.0,
        drop_altitude_m: 8_000.0,
        rate_kg_s: 1.672,
        range_km: 69.61,
        max_flight_time_h: 3.0,
    },
];

impl PaperMission {
    /// This mission's row of Table 2.
    pub fn row(self) -> &'static Table2Row {
        TABLE2.iter().find(|r| r.mission == self).expect("every mission has a row")
    }
}

/// The Table 2 row for a float time (min) and drop altitude (m), if the case is one of the paper's.
pub fn table2_row(float_min: f64, drop_altitude_m: f64) -> Option<&'static Table2Row> {
    TABLE2.iter().find(|r| r.float_min == float_min && r.drop_altitude_m == drop_altitude_m)
}

#[cfg_attr(not(feature = "reproduce"), allow(dead_code, reason = "read by `reproduce` (results/) and the tests"))]
/// The launch times of the paper's launch-time study (§4.2.1), UTC.
pub const LAUNCH_TIMES_UTC: [&str; 3] = ["2019-08-08T16:00Z", "2019-08-08T22:00Z", "2019-08-09T04:00Z"];

#[cfg_attr(not(feature = "reproduce"), allow(dead_code, reason = "read by `reproduce` (results/) and the tests"))]
/// The initial helium masses of the paper's helium study (§4.2.2), kg.
pub const HELIUM_MASSES_KG: [f64; 3] = [626.0, 676.0, 726.0];
