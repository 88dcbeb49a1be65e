//! Real weather: radiosonde soundings (University of Wyoming CSV, IGRA2) and GFS GRIB2 forecasts, as
//! wind and atmosphere sources. Environment-side only: nothing here knows about the balloon.

pub mod ensemble;
#[cfg(feature = "fetch")]
pub mod fetch;
pub mod gfs;
pub(crate) mod grib2;
pub mod sounding;

use crate::environment::atmosphere::{AirState, Ussa1976, R_AIR_J_KG_K};

/// Height over which a profile's atmosphere blends into USSA-1976 above its top level, m.
pub const BLEND_DEPTH_M: f64 = 5000.0;

/// The air above the top (`top_m`, temperature `top_t_k`, ln pressure `top_ln_p`) of a measured or
/// forecast profile: the temperature offset and the log-pressure ratio to USSA-1976 at the top fade
/// linearly to zero over [`BLEND_DEPTH_M`], so the air is continuous at the top and standard from
/// 5 km above it. The gradient is the derivative of that blend.
pub fn blend_above_top(standard: &Ussa1976, top_m: f64, top_t_k: f64, top_ln_p: f64, altitude_m: f64) -> AirState {
    let s_top = standard.at(top_m);
    let s = standard.at(altitude_m);
    let (dt, dlnp) = (top_t_k - s_top.temperature_k, top_ln_p - s_top.pressure_pa.ln());
    let w = (1.0 - (altitude_m - top_m) / BLEND_DEPTH_M).clamp(0.0, 1.0);
    let dw = if w > 0.0 { -1.0 / BLEND_DEPTH_M } else { 0.0 };
    let t = s.temperature_k + w * dt;
    let p = (s.pressure_pa.ln() + w * dlnp).exp();
    AirState {
        temperature_k: t,
        pressure_pa: p,
        density_kg_m3: p / (R_AIR_J_KG_K * t),
        pressure_gradient_pa_m: p * (s.pressure_gradient_pa_m / s.pressure_pa + dw * dlnp),
    }
}
