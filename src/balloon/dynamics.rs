//! Vertical motion: drag coefficient (eq 44) and the equation of motion (eqs 42–43).

use serde::{Deserialize, Serialize};

/// Virtual (added) mass coefficient of air, C_vir ≈ 0.5 (paper eq 43).
pub const VIRTUAL_MASS_COEFFICIENT: f64 = 0.5;

/// How the drag coefficient is found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DragModel {
    /// The paper's eq 44 as a function of the Reynolds number.
    Reynolds,
    /// A constant C_d (the paper's validation runs use 0.45).
    Constant { cd: f64 },
}

/// Drag coefficient of the balloon at Reynolds number `re` (eq 44).
///
/// **[repair]** the printed eq 44 puts the factor 1.5 on log C_d; it multiplies C_d itself, so the
/// four branches join continuously (to within the correlation's rounding). At Re → 0 the first branch
/// diverges as 36/Re; it is evaluated with Re ≥ 1e-6 so that a balloon at rest never divides by zero
/// (the drag force C_d v² then still tends to zero).
pub fn drag_coefficient(model: DragModel, re: f64) -> f64 {
    match model {
        DragModel::Constant { cd } => cd,
        DragModel::Reynolds => {
            let re = re.max(1e-6);
            if re <= 2.7e5 {
                1.5 * (24.0 / re + 6.0 / (1.0 + re.sqrt()) + 0.4)
            } else if re <= 3.7e5 {
                1.5 * 10f64.powf(25.821 - 4.825 * re.log10())
            } else if re <= 1e6 {
                let x = (re / 3.7e5).log10();
                1.5 * 10f64.powf(-0.699 - 0.347 * (-38.533 * x.powf(5.306)).exp())
            } else {
                0.3
            }
        }
    }
}

/// Inputs of the vertical equation of motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalForces {
    pub air_density: f64,
    pub gas_density: f64,
    pub volume_m3: f64,
    pub gravity_m_s2: f64,
    /// Film + payload + ballast remaining (m_gross), kg.
    pub gross_mass_kg: f64,
    pub helium_mass_kg: f64,
    pub drag_coefficient: f64,
    pub top_area_m2: f64,
    pub vertical_speed_m_s: f64,
}

impl VerticalForces {
    /// Buoyancy minus weight, N.
    pub fn free_lift_n(&self) -> f64 {
        (self.air_density - self.gas_density) * self.volume_m3 * self.gravity_m_s2
            - self.gross_mass_kg * self.gravity_m_s2
    }

    /// dv/dt, m/s² (eq 42). **[repair]** drag acts against the motion: −½ C_d ρ A v|v|, not −v².
    pub fn acceleration_m_s2(&self) -> f64 {
        let v = self.vertical_speed_m_s;
        let drag = 0.5 * self.drag_coefficient * self.air_density * self.top_area_m2 * v * v.abs();
        let virtual_mass =
            self.gross_mass_kg + self.helium_mass_kg + VIRTUAL_MASS_COEFFICIENT * self.air_density * self.volume_m3;
        (self.free_lift_n() - drag) / virtual_mass
    }
}
