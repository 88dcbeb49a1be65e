//! The lifting gas: helium properties, superpressure and the balloon's volume (eqs 39–41).

use crate::balloon::geometry::Size;
use crate::numerics::{power_law, LazyPowerLaw};

/// Specific gas constant of helium, J/(kg K) (docs/MODEL.md §3).
pub const R_HE_J_KG_K: f64 = 2077.1;
/// Specific heat of helium at constant pressure, J/(kg K).
pub const CP_HE_J_KG_K: f64 = 5193.0;
/// Heat-capacity ratio of helium.
pub const GAMMA_HE: f64 = 5.0 / 3.0;
/// Prandtl number of helium (docs/MODEL.md §3).
pub const PRANDTL_HE: f64 = 0.68;

/// Viscosity of helium, Pa s: 1.865e-5 (T/273.15)^0.66 (tabulated, `numerics`).
pub static HELIUM_VISCOSITY: LazyPowerLaw = LazyPowerLaw::new(|| power_law(1.865e-5, 273.15, 0.66));
/// Thermal conductivity of helium, W/(m K): 0.1417 (T/273.15)^0.7 (tabulated, `numerics`).
pub static HELIUM_CONDUCTIVITY: LazyPowerLaw = LazyPowerLaw::new(|| power_law(0.1417, 273.15, 0.7));

/// Viscosity of helium, Pa s: 1.865e-5 (T/273.15)^0.66.
pub fn helium_viscosity_pa_s(temperature_k: f64) -> f64 {
    HELIUM_VISCOSITY.at(temperature_k)
}

/// Thermal conductivity of helium, W/(m K): 0.1417 (T/273.15)^0.7.
pub fn helium_conductivity_w_m_k(temperature_k: f64) -> f64 {
    HELIUM_CONDUCTIVITY.at(temperature_k)
}

#[cfg_attr(not(feature = "reproduce"), allow(dead_code, reason = "read by `reproduce` (results/) and the tests"))]
/// Mean pressure excess of the gas over the air, Pa: ΔP = 0.517 g (ρ_air − ρ_g) V^(1/3) (eq 39).
pub fn superpressure_pa(gravity_m_s2: f64, air_density: f64, gas_density: f64, volume_m3: f64) -> f64 {
    superpressure_from_size_pa(gravity_m_s2, air_density, gas_density, crate::numerics::cbrt(volume_m3))
}

fn superpressure_from_size_pa(gravity_m_s2: f64, air_density: f64, gas_density: f64, cbrt_volume_m: f64) -> f64 {
    0.517 * gravity_m_s2 * (air_density - gas_density) * cbrt_volume_m
}

/// The gas bubble at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasBubble {
    /// Volume the gas would take at ambient pressure + ΔP, unconstrained by the envelope, m³.
    pub free_volume_m3: f64,
    /// Actual volume, capped at the design volume, m³.
    pub volume_m3: f64,
    pub density_kg_m3: f64,
    pub superpressure_pa: f64,
    /// V^(1/3) of the actual volume, m.
    pub cbrt_volume_m: f64,
}

impl GasBubble {
    #[cfg(test)]
    /// Solves V = m R T/(P_air + ΔP(V)) by two fixed-point passes from V = m R T/P_air (ΔP/P is below
    /// 0.5 %, so two passes leave an error of order (ΔP/P)³), then caps V at the design volume.
    pub fn solve(
        helium_mass_kg: f64,
        gas_temperature_k: f64,
        air_pressure_pa: f64,
        air_density: f64,
        gravity_m_s2: f64,
        design_volume_m3: f64,
    ) -> Self {
        let design = Size::of(design_volume_m3);
        Self::solve_in(helium_mass_kg, gas_temperature_k, air_pressure_pa, air_density, gravity_m_s2, &design)
    }

    /// [`GasBubble::solve`] for an envelope whose design size (V_d and V_d^(1/3)) is known: one cube
    /// root per solve. Each fixed-point pass changes V by a factor 1 + O(ΔP/P), so V^(1/3) follows
    /// by two Newton steps c ← (2c + V/c²)/3 from the previous root (relative error (ΔP/3P)⁴ ≈ 1e-12).
    pub fn solve_in(
        helium_mass_kg: f64,
        gas_temperature_k: f64,
        air_pressure_pa: f64,
        air_density: f64,
        gravity_m_s2: f64,
        design: &Size,
    ) -> Self {
        let design_volume_m3 = design.volume_m3;
        let mrt = helium_mass_kg * R_HE_J_KG_K * gas_temperature_k;
        let mut v = mrt / air_pressure_pa;
        let mut cbrt_v = crate::numerics::cbrt(v);
        for _ in 0..2 {
            let dp = superpressure_from_size_pa(gravity_m_s2, air_density, helium_mass_kg / v, cbrt_v);
            v = mrt / (air_pressure_pa + dp);
            for _ in 0..2 {
                cbrt_v = (2.0 * cbrt_v + v / (cbrt_v * cbrt_v)) / 3.0;
            }
        }
        let free_volume_m3 = v;
        if v > design_volume_m3 {
            v = design_volume_m3;
            cbrt_v = design.cbrt_volume_m;
        }
        let density_kg_m3 = helium_mass_kg / v;
        Self {
            free_volume_m3,
            volume_m3: v,
            density_kg_m3,
            superpressure_pa: superpressure_from_size_pa(gravity_m_s2, air_density, density_kg_m3, cbrt_v),
            cbrt_volume_m: cbrt_v,
        }
    }
}
