//! The balloon system's fixed parameters: envelope, film, valves, payload and drag law.

use crate::balloon::dynamics::DragModel;
use crate::balloon::form::ModelForm;
use crate::balloon::geometry::Size;
use crate::balloon::heat::FilmOptics;

/// The balloon system's fixed parameters, validated by the scenario reader. Physical values only:
/// no switches for tests or studies (those are `sim::setup::TermScales`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalloonSystem {
    pub design_volume_m3: f64,
    /// The design volume's linear size (derived from `design_volume_m3` by [`BalloonSystem::new`]).
    pub design_size: Size,
    pub film_mass_kg: f64,
    pub film_specific_heat_j_kg_k: f64,
    pub optics: FilmOptics,
    /// Number of apex valves and the diameter of each, m.
    pub valve_count: u32,
    pub valve_diameter_m: f64,
    /// Total open area of all apex valves, m² (derived from count and diameter by
    /// [`BalloonSystem::new`]).
    pub valve_area_m2: f64,
    pub valve_coefficient: f64,
    /// Suspended mass without the ballast, kg.
    pub payload_mass_kg: f64,
    pub drag: DragModel,
    /// Which reading of the paper's ambiguous equations (docs/MODEL.md §9.1); the default is docs/MODEL.md.
    pub form: ModelForm,
}

/// The parameters [`BalloonSystem::new`] takes; the design size is derived from the design volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalloonParameters {
    pub design_volume_m3: f64,
    pub film_mass_kg: f64,
    pub film_specific_heat_j_kg_k: f64,
    pub optics: FilmOptics,
    pub valve_count: u32,
    pub valve_diameter_m: f64,
    pub valve_coefficient: f64,
    pub payload_mass_kg: f64,
    pub drag: DragModel,
    pub form: ModelForm,
}

impl BalloonSystem {
    /// The system from its parameters: the design size V_d^(1/3) once, the valves' total area
    /// n π d²/4.
    pub fn new(p: BalloonParameters) -> Self {
        Self {
            design_volume_m3: p.design_volume_m3,
            design_size: Size::of(p.design_volume_m3),
            film_mass_kg: p.film_mass_kg,
            film_specific_heat_j_kg_k: p.film_specific_heat_j_kg_k,
            optics: p.optics,
            valve_count: p.valve_count,
            valve_diameter_m: p.valve_diameter_m,
            valve_area_m2: f64::from(p.valve_count) * std::f64::consts::PI * p.valve_diameter_m.powi(2) / 4.0,
            valve_coefficient: p.valve_coefficient,
            payload_mass_kg: p.payload_mass_kg,
            drag: p.drag,
            form: p.form,
        }
    }
}
