//! Atmospheric optics between the Sun, the Earth and a body at altitude: air mass, direct and
//! infrared transmittance, and the view factor to the Earth (MODEL.md §2.4).

use crate::environment::earth::MEAN_RADIUS_M;

/// Relative optical air mass at solar elevation `elevation_deg`, scaled by `pressure_ratio` = P/P0.
///
/// **[repair]** the paper's eqs 6–7 are garbled in print; their constants are Gueymard's Rayleigh air
/// mass (Gueymard 2001, SMARTS2), m = 1/(sin h + 0.45665 (90 − h)^0.07 (6.4836 + h)^−1.697), used here
/// in degrees of elevation. Below the horizontal the value at h = 0 is kept.
pub fn air_mass(elevation_deg: f64, pressure_ratio: f64) -> f64 {
    air_mass_with_sine(elevation_deg, elevation_deg.to_radians().sin(), pressure_ratio)
}

/// [`air_mass`] with the sine of the elevation already known (the Sun's position gives it).
pub fn air_mass_with_sine(elevation_deg: f64, sin_elevation: f64, pressure_ratio: f64) -> f64 {
    if elevation_deg <= 0.0 {
        // The Sun at or below the horizon: the h = 0 value (the same number, computed once).
        return pressure_ratio / *HORIZON_DENOMINATOR;
    }
    pressure_ratio / air_mass_denominator(elevation_deg, sin_elevation)
}

/// The denominator of Gueymard's air mass at elevation `h` degrees (sine `sin_h`).
fn air_mass_denominator(h: f64, sin_h: f64) -> f64 {
    sin_h + 0.45665 * (90.0 - h).powf(0.07) * (6.4836 + h).powf(-1.697)
}

/// [`air_mass_denominator`] at the horizon.
static HORIZON_DENOMINATOR: std::sync::LazyLock<f64> = std::sync::LazyLock::new(|| air_mass_denominator(0.0, 0.0));

/// Direct-beam transmittance, τ = 0.5 [exp(−0.65 AM) + exp(−0.095 AM)].
///
/// **[repair]** the paper's eq 5 prints 0.95, a misprint carried from Farley (2005), whose own code
/// uses 0.095.
pub fn direct_transmittance(air_mass: f64) -> f64 {
    0.5 * ((-0.65 * air_mass).exp() + (-0.095 * air_mass).exp())
}

/// Infrared transmittance of the air below the balloon (Farley 2005; not given in the paper):
/// τ_IR = 1.716 − 0.5 [exp(−0.65 P/P0) + exp(−0.095 P/P0)].
pub fn ir_transmittance(pressure_ratio: f64) -> f64 {
    1.716 - 0.5 * ((-0.65 * pressure_ratio).exp() + (-0.095 * pressure_ratio).exp())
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
    /// Solar elevation, rad.
    pub solar_elevation_rad: f64,
    /// Its sine (the Sun's position gives it before the elevation itself; kept so that the flux
    /// terms need no trigonometry).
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
