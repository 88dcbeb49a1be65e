//! Atmospheric optics between the Sun, the Earth and a body at altitude: air mass, direct and
//! infrared transmittance, and the view factor to the Earth (MODEL.md §2.4).

use crate::earth::MEAN_RADIUS_M;

/// Relative optical air mass at solar elevation `elevation_deg`, scaled by `pressure_ratio` = P/P0.
///
/// **[repair]** the paper's eqs 6–7 are garbled in print; their constants are Gueymard's Rayleigh air
/// mass (Gueymard 2001, SMARTS2), m = 1/(sin h + 0.45665 (90 − h)^0.07 (6.4836 + h)^−1.697), used here
/// in degrees of elevation. Below the horizontal the value at h = 0 is kept.
pub fn air_mass(elevation_deg: f64, pressure_ratio: f64) -> f64 {
    let h = elevation_deg.max(0.0);
    let denom = h.to_radians().sin() + 0.45665 * (90.0 - h).powf(0.07) * (6.4836 + h).powf(-1.697);
    pressure_ratio / denom
}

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
