//! Horizontal wind: the paper's sum-of-sines fit (eqs 30–32) and tabulated profiles.

/// Eastward (u, "latitudinal", from the west positive) and northward (v, "longitudinal", from the
/// south positive) wind components, m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindVector {
    pub east_m_s: f64,
    pub north_m_s: f64,
}

/// Eq 31 coefficients (a, b, c) for the eastward component (paper §3.1).
const PAPER_U: [(f64, f64, f64); 8] = [
    (23.39, 7.183e-05, 0.4929),
    (30.97, 3.544e-05, 3.151),
    (7.256, 0.00031, 3.723),
    (35.02, 0.00099, 5.658),
    (1.212, 0.001989, -1.421),
    (1.159, 0.000675, -2.213),
    (34.26, 0.000992, 2.584),
    (0.9401, 0.00165, -2.243),
];
/// Eq 32 coefficients (a, b, c) for the northward component (paper §3.1).
const PAPER_V: [(f64, f64, f64); 8] = [
    (80.21, 8.839e-05, -0.7307),
    (3.932, 0.00036, 0.3148),
    (80.58, 9.238e-05, 2.454),
    (1.416, 0.0018, -2.866),
    (1.007, 0.00078, 1.572),
    (0.2995, 0.00123, -0.4936),
    (0.8878, 0.0029, -1.095),
    (1.157, 0.001476, 2.805),
];
/// Altitude range of the paper's fit, m; the end values are held outside it (MODEL.md §2.5).
pub const PAPER_FIT_RANGE_M: (f64, f64) = (0.0, 32_000.0);

fn sum_of_sines(coeffs: &[(f64, f64, f64); 8], z: f64) -> f64 {
    coeffs.iter().map(|&(a, b, c)| a * (b * z + c).sin()).sum()
}

/// A wind profile w(z) that depends on altitude only.
#[derive(Debug, Clone, PartialEq)]
pub enum WindProfile {
    /// The paper's fit to its 8 August 2019 sounding.
    PaperFit,
    /// Linear interpolation in a table; the end rows are held outside it.
    Table(WindTable),
}

/// A wind table with strictly increasing altitudes (validated at construction).
#[derive(Debug, Clone, PartialEq)]
pub struct WindTable {
    altitude_m: Vec<f64>,
    east_m_s: Vec<f64>,
    north_m_s: Vec<f64>,
}

impl WindTable {
    /// Builds a table from rows (altitude m, u m/s, v m/s); the caller has checked that there are at
    /// least two rows with strictly increasing, finite altitudes.
    pub fn new(rows: &[[f64; 3]]) -> Self {
        Self {
            altitude_m: rows.iter().map(|r| r[0]).collect(),
            east_m_s: rows.iter().map(|r| r[1]).collect(),
            north_m_s: rows.iter().map(|r| r[2]).collect(),
        }
    }

    fn at(&self, z: f64) -> WindVector {
        let n = self.altitude_m.len();
        let i = self.altitude_m.partition_point(|&a| a <= z);
        let (lo, hi) = match i {
            0 => (0, 0),
            _ if i >= n => (n - 1, n - 1),
            _ => (i - 1, i),
        };
        if lo == hi {
            return WindVector { east_m_s: self.east_m_s[lo], north_m_s: self.north_m_s[lo] };
        }
        let w = (z - self.altitude_m[lo]) / (self.altitude_m[hi] - self.altitude_m[lo]);
        WindVector {
            east_m_s: self.east_m_s[lo] + w * (self.east_m_s[hi] - self.east_m_s[lo]),
            north_m_s: self.north_m_s[lo] + w * (self.north_m_s[hi] - self.north_m_s[lo]),
        }
    }
}

impl WindProfile {
    /// The wind at geometric altitude `altitude_m`.
    pub fn at(&self, altitude_m: f64) -> WindVector {
        match self {
            WindProfile::PaperFit => {
                let z = altitude_m.clamp(PAPER_FIT_RANGE_M.0, PAPER_FIT_RANGE_M.1);
                WindVector { east_m_s: sum_of_sines(&PAPER_U, z), north_m_s: sum_of_sines(&PAPER_V, z) }
            }
            WindProfile::Table(t) => t.at(altitude_m),
        }
    }
}
