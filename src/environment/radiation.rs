//! Atmospheric optics between the Sun, the Earth and a body at altitude: air mass, direct and
//! infrared transmittance, and the view factor to the Earth (docs/MODEL.md §2.4).

use crate::environment::earth::MEAN_RADIUS_M;
use crate::numerics::{HermiteTable, LazyHermite};

#[cfg(test)]
/// Relative optical air mass at solar elevation `elevation_deg`, scaled by `pressure_ratio` = P/P0.
///
/// **[repair]** the paper's eqs 6–7 are garbled in print; their constants are Gueymard's Rayleigh air
/// mass (Gueymard 2001, SMARTS2), m = 1/(sin h + 0.45665 (90 − h)^0.07 (6.4836 + h)^−1.697), used here
/// in degrees of elevation. Below the horizontal the value at h = 0 is kept.
pub fn air_mass(elevation_deg: f64, pressure_ratio: f64) -> f64 {
    air_mass_from_sine(elevation_deg.to_radians().sin(), pressure_ratio)
}

/// [`air_mass`] from the sine of the elevation (the Sun's position gives it; no arcsine is taken
/// below 85°).
pub fn air_mass_from_sine(sin_elevation: f64, pressure_ratio: f64) -> f64 {
    if sin_elevation <= 0.0 {
        // The Sun at or below the horizon: the h = 0 value (the same number, computed once).
        return pressure_ratio / *HORIZON_DENOMINATOR;
    }
    pressure_ratio / (sin_elevation + AIR_MASS_TERM.at(sin_elevation))
}

/// Gueymard's correction term 0.45665 (90 − h)^0.07 (6.4836 + h)^−1.697, h in degrees.
fn air_mass_term(h: f64) -> f64 {
    0.45665 * (90.0 - h).powf(0.07) * (6.4836 + h).powf(-1.697)
}

/// [`air_mass_term`] as a function of s = sin h.
fn air_mass_term_of_sine(s: f64) -> f64 {
    air_mass_term(s.asin().to_degrees())
}

/// Largest sine of the elevation in the air-mass table (sin 85°: in s the term's derivatives grow
/// without bound toward the zenith, so the last five degrees are computed directly).
const AIR_MASS_TABLE_SINE: f64 = 0.996_194_698_091_745_5;

/// [`air_mass_term_of_sine`] tabulated every 0.0005 in s from 0 to sin 85° (with the slope
/// g′(h) (180/π)/cos h): the denominator within 1e-10 of the direct one (8e-11 at the horizon,
/// 3e-11 at 80–85°, below 1e-12 between; tested below).
static AIR_MASS_TERM: LazyHermite = LazyHermite::new(|| {
    HermiteTable::new(
        0.0,
        AIR_MASS_TABLE_SINE,
        0.000_5,
        |s| {
            let h = s.asin().to_degrees();
            let g = air_mass_term(h);
            let dg_dh = g * (-0.07 / (90.0 - h) - 1.697 / (6.4836 + h));
            [g, dg_dh * 180.0 / std::f64::consts::PI / (1.0 - s * s).sqrt()]
        },
        air_mass_term_of_sine,
    )
});

/// The air-mass denominator at the horizon.
static HORIZON_DENOMINATOR: std::sync::LazyLock<f64> = std::sync::LazyLock::new(|| air_mass_term(0.0));

/// Direct-beam transmittance, τ = 0.5 [exp(−0.65 AM) + exp(−0.095 AM)].
///
/// **[repair]** the paper's eq 5 prints 0.95, a misprint carried from Farley (2005), whose own code
/// uses 0.095.
pub fn direct_transmittance(air_mass: f64) -> f64 {
    TWO_EXPONENTIALS.at(air_mass)
}

/// 0.5 [exp(−0.65 x) + exp(−0.095 x)]: the direct-beam transmittance at air mass x, and the
/// infrared one's variable part at pressure ratio x.
fn two_exponentials(x: f64) -> f64 {
    0.5 * ((-0.65 * x).exp() + (-0.095 * x).exp())
}

/// [`two_exponentials`] tabulated every 0.02 from 0 to 50 (air masses reach 38 × P/P0): the Hermite
/// bound Δ⁴/384 · 0.5 (0.65⁴ + 0.095⁴) is 3.7e-11.
static TWO_EXPONENTIALS: LazyHermite = LazyHermite::new(|| {
    HermiteTable::new(
        0.0,
        50.0,
        0.02,
        |x| {
            let (a, b) = ((-0.65 * x).exp(), (-0.095 * x).exp());
            [0.5 * (a + b), -0.5 * (0.65 * a + 0.095 * b)]
        },
        two_exponentials,
    )
});

/// Infrared transmittance of the air below the balloon (Farley 2005; not given in the paper):
/// τ_IR = 1.716 − 0.5 [exp(−0.65 P/P0) + exp(−0.095 P/P0)].
pub fn ir_transmittance(pressure_ratio: f64) -> f64 {
    1.716 - TWO_EXPONENTIALS.at(pressure_ratio)
}

/// View factor from a sphere at altitude z to the Earth, VF = 0.5 (1 − √(1 − (R_e/(R_e+z))²)).
pub fn earth_view_factor(altitude_m: f64) -> f64 {
    let r = MEAN_RADIUS_M / (MEAN_RADIUS_M + altitude_m.max(0.0));
    0.5 * (1.0 - (1.0 - r * r).max(0.0).sqrt())
}

/// The radiative environment at the balloon, already reduced to the numbers the film sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadiativeEnvironment {
    /// Extraterrestrial irradiance, W/m².
    pub irradiance_w_m2: f64,
    /// True when the Sun is above the dipped horizon.
    pub sun_visible: bool,
    /// Sine of the solar elevation (the flux terms, air mass and horizon test need only the sine).
    pub sin_solar_elevation: f64,
    /// Air mass along the beam (pressure-scaled).
    pub air_mass: f64,
    /// Direct-beam transmittance.
    pub direct_transmittance: f64,
    /// Infrared transmittance of the air below.
    pub ir_transmittance: f64,
    /// View factor to the Earth.
    pub view_factor: f64,
    pub ground_albedo: f64,
    pub ground_ir_emissivity: f64,
    pub ground_temperature_k: f64,
    pub air_temperature_k: f64,
}

impl RadiativeEnvironment {
    /// Solar elevation, rad.
    pub fn solar_elevation_rad(&self) -> f64 {
        self.sin_solar_elevation.asin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_equal_the_formulas() {
        // Off-grid sweeps against the formulas computed directly, within the stated bounds.
        let mut x: f64 = 0.0;
        while x < 60.0 {
            assert!((TWO_EXPONENTIALS.at(x) - two_exponentials(x)).abs() < 1e-10, "at {x}");
            x += 0.003_7;
        }
        let mut h: f64 = 0.0;
        while h <= 90.0 {
            let s = h.to_radians().sin();
            let direct = s + air_mass_term(h);
            assert!(((s + AIR_MASS_TERM.at(s)) / direct - 1.0).abs() < 1e-10, "at {h}°");
            h += 0.013;
        }
    }
}
