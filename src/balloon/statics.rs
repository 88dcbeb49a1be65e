//! Float statics (docs/MODEL.md §9.1): a full balloon floating at rest has buoyancy equal to weight,
//! `ρ_air(z) V_d = m_gross + m_g`, and its gas fills the design volume, `P_g V_d = m_g R_He T_g` with
//! `P_g = P_air + ΔP` (eqs 39–41). Whatever the thermal model, any one of the float altitude, the
//! helium left and the gas temperature therefore fixes the other two. This is how a reader checks
//! which of a set of published float numbers can hold together.
#![cfg_attr(
    not(feature = "reproduce"),
    allow(dead_code, reason = "float statics are read by `reproduce` (results/baseline/variants.md) and the tests")
)]

use crate::balloon::gas::{superpressure_pa, R_HE_J_KG_K};
use crate::environment::atmosphere::AirState;

/// One float state implied by the statics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloatState {
    pub altitude_m: f64,
    pub helium_kg: f64,
    pub gas_temperature_k: f64,
    pub air_temperature_k: f64,
}

impl FloatState {
    /// Gas minus air temperature, K.
    pub fn superheat_k(&self) -> f64 {
        self.gas_temperature_k - self.air_temperature_k
    }
}

/// A full balloon of design volume `design_volume_m3` carrying `gross_mass_kg` (film, payload and
/// ballast, helium excluded) in an atmosphere given by `air(z)` → (air state, gravity m/s²).
pub struct FloatStatics<'a> {
    pub design_volume_m3: f64,
    pub gross_mass_kg: f64,
    pub air: &'a dyn Fn(f64) -> (AirState, f64),
}

/// Altitudes searched, m (the statics hold below the top of the standard atmosphere model).
const SEARCH_M: (f64, f64) = (0.0, 80_000.0);

impl FloatStatics<'_> {
    /// The float at altitude `altitude_m`: helium from buoyancy, gas temperature from the gas law.
    /// None where the air cannot carry the gross mass at all (no helium left).
    pub fn at_altitude(&self, altitude_m: f64) -> Option<FloatState> {
        let (air, g) = (self.air)(altitude_m);
        let v = self.design_volume_m3;
        let helium_kg = air.density_kg_m3 * v - self.gross_mass_kg;
        if helium_kg <= 0.0 {
            return None;
        }
        let p_gas = air.pressure_pa + superpressure_pa(g, air.density_kg_m3, helium_kg / v, v);
        Some(FloatState {
            altitude_m,
            helium_kg,
            gas_temperature_k: p_gas * v / (helium_kg * R_HE_J_KG_K),
            air_temperature_k: air.temperature_k,
        })
    }

    /// The float with `helium_kg` of helium left: the altitude where buoyancy carries it.
    pub fn with_helium(&self, helium_kg: f64) -> Option<FloatState> {
        // Helium carried, ρ_air(z) V_d − m_gross, falls with altitude.
        let carried = |z: f64| (self.air)(z).0.density_kg_m3 * self.design_volume_m3 - self.gross_mass_kg;
        let z = bisect(SEARCH_M, |z| helium_kg - carried(z))?;
        self.at_altitude(z)
    }

    /// The float whose gas is `superheat_k` warmer than the air.
    pub fn with_superheat(&self, superheat_k: f64) -> Option<FloatState> {
        // The superheat grows with altitude (less helium in the same volume at nearly the air's
        // pressure); above the ceiling (no helium) it is treated as infinite.
        let excess = |z: f64| self.at_altitude(z).map_or(f64::INFINITY, |s| s.superheat_k() - superheat_k);
        let z = bisect(SEARCH_M, excess)?;
        self.at_altitude(z)
    }
}

/// Root of an increasing `f` on `[lo, hi]` to 1 mm (None without a sign change).
fn bisect((mut lo, mut hi): (f64, f64), f: impl Fn(f64) -> f64) -> Option<f64> {
    let (flo, fhi) = (f(lo), f(hi));
    if !(flo <= 0.0 && fhi >= 0.0) {
        return None;
    }
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        if f(mid) <= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}
