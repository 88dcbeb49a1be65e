//! Horizontal wind: the paper's sum-of-sines fit (eqs 30–32) and tabulated profiles.

use crate::numerics::{cubic, hermite_cubic, interval};

/// Eastward (u, "latitudinal", from the west positive) and northward (v, "longitudinal", from the
/// south positive) wind components, m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindVector {
    pub east_m_s: f64,
    pub north_m_s: f64,
}

impl WindVector {
    #[cfg_attr(not(feature = "output"), allow(dead_code, reason = "read by `output` (maps) and `reproduce`"))]
    /// Speed, m/s.
    pub fn speed_m_s(&self) -> f64 {
        self.east_m_s.hypot(self.north_m_s)
    }

    #[cfg_attr(
        not(feature = "reproduce"),
        allow(dead_code, reason = "read by `reproduce` (results/ texts) and the tests")
    )]
    /// The direction the wind blows toward, degrees from north, clockwise (0–360).
    pub fn toward_deg(&self) -> f64 {
        self.east_m_s.atan2(self.north_m_s).to_degrees().rem_euclid(360.0)
    }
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
/// Altitude range of the paper's fit, m; the end values are held outside it (docs/MODEL.md §2.5).
pub const PAPER_FIT_RANGE_M: (f64, f64) = (0.0, 32_000.0);

#[cfg(test)]
fn sum_of_sines(coeffs: &[(f64, f64, f64); 8], z: f64) -> f64 {
    coeffs.iter().map(|&(a, b, c)| a * (b * z + c).sin()).sum()
}

/// Node spacing of the tabulated paper fit, m (20 m: building the table is part of every process's
/// start-up, issue 11).
const PAPER_TABLE_STEP_M: f64 = 20.0;

/// The paper's fit evaluated once on a 20 m grid with its analytic slopes, and read back by cubic
/// Hermite interpolation: the error bound h⁴/384 · max|f⁗| = 20⁴/384 · Σ a b⁴ ≈ 3e-8 m/s (the fit
/// itself misses its sounding by metres per second), while a lookup costs a few multiplications
/// instead of sixteen sines.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperFitTable {
    /// Per interval: the Hermite cubics (`numerics::hermite_cubic`) of u and of v.
    cubics: Vec<[[f64; 4]; 2]>,
}

impl Default for PaperFitTable {
    fn default() -> Self {
        let n = ((PAPER_FIT_RANGE_M.1 - PAPER_FIT_RANGE_M.0) / PAPER_TABLE_STEP_M).round() as usize + 1;
        // Each term a sin(b z + c) steps from node to node by the rotation through b h (angle
        // addition), so the table costs two sines per term instead of two per term and node; the
        // rounding of 1 600 rotations (~1e-13 relative) is far below the interpolation error.
        // Per term: [a, b, sin(b z + c), cos(b z + c), sin(b h), cos(b h)].
        let terms = |coeffs: &[(f64, f64, f64); 8]| -> Vec<[f64; 6]> {
            coeffs
                .iter()
                .map(|&(a, b, c)| {
                    let (s, co) = (b * PAPER_FIT_RANGE_M.0 + c).sin_cos();
                    let (sh, ch) = (b * PAPER_TABLE_STEP_M).sin_cos();
                    [a, b, s, co, sh, ch]
                })
                .collect()
        };
        let (mut u, mut v) = (terms(&PAPER_U), terms(&PAPER_V));
        // Value and slope, then one step up.
        let next = |t: &mut [[f64; 6]]| -> (f64, f64) {
            let mut out = (0.0, 0.0);
            for x in t.iter_mut() {
                let [a, b, s, c, sh, ch] = *x;
                out = (out.0 + a * s, out.1 + a * b * c);
                (x[2], x[3]) = (s * ch + c * sh, c * ch - s * sh);
            }
            out
        };
        let nodes: Vec<[(f64, f64); 2]> = (0..n).map(|_| [next(&mut u), next(&mut v)]).collect();
        let h = PAPER_TABLE_STEP_M;
        let cubics = nodes
            .windows(2)
            .map(|w| std::array::from_fn(|c| hermite_cubic(w[0][c].0, w[0][c].1, w[1][c].0, w[1][c].1, h)))
            .collect();
        Self { cubics }
    }
}

impl PaperFitTable {
    fn at(&self, altitude_m: f64) -> WindVector {
        let z = altitude_m.clamp(PAPER_FIT_RANGE_M.0, PAPER_FIT_RANGE_M.1);
        // u ≥ 0 (z is clamped to the fit's range); the top of the range is the last interval's end.
        let (k, t) = interval((z - PAPER_FIT_RANGE_M.0) / PAPER_TABLE_STEP_M);
        let (k, t) = if k < self.cubics.len() { (k, t) } else { (self.cubics.len() - 1, 1.0) };
        let [u, v] = &self.cubics[k];
        WindVector { east_m_s: cubic(u, t), north_m_s: cubic(v, t) }
    }
}

#[cfg(test)]
/// The paper's fit evaluated term by term (eqs 31–32), end values held outside 0–32 km.
pub fn paper_fit_exact(altitude_m: f64) -> WindVector {
    let z = altitude_m.clamp(PAPER_FIT_RANGE_M.0, PAPER_FIT_RANGE_M.1);
    WindVector { east_m_s: sum_of_sines(&PAPER_U, z), north_m_s: sum_of_sines(&PAPER_V, z) }
}

/// A wind profile w(z) that depends on altitude only.
#[derive(Debug, Clone, PartialEq)]
pub enum WindProfile {
    /// The paper's fit to its 8 August 2019 sounding (tabulated, see [`PaperFitTable`]).
    PaperFit(PaperFitTable),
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

    /// The rows (altitude m, u m/s, v m/s), as given.
    pub fn rows(&self) -> Vec<[f64; 3]> {
        (0..self.altitude_m.len()).map(|k| [self.altitude_m[k], self.east_m_s[k], self.north_m_s[k]]).collect()
    }

    /// The highest altitude of the table, m (above it the top row is held).
    pub fn top_m(&self) -> f64 {
        self.altitude_m.last().copied().unwrap_or(0.0)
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
            WindProfile::PaperFit(t) => t.at(altitude_m),
            WindProfile::Table(t) => t.at(altitude_m),
        }
    }
}
