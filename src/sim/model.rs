//! The flight's right-hand side: the balloon's physics applied to the ambient conditions, for given
//! discrete modes (full/slack, valve, ballast gate). A pure function; no decisions are made here.

use crate::balloon::dynamics::{VerticalForces, VIRTUAL_MASS_COEFFICIENT};
use crate::balloon::flows;
use crate::balloon::gas::{GasBubble, CP_HE_J_KG_K, GAMMA_HE};
use crate::balloon::geometry::{self, Size};
use crate::balloon::heat::{self, HeatFlows};
use crate::environment::atmosphere::air_viscosity_pa_s;
use crate::environment::earth;
use crate::environment::Ambient;
use crate::sim::setup::FlightSetup;
use crate::sim::state::FlightState;

/// Discrete state, changed only at events.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Modes {
    /// The envelope is at its design volume and the ducts vent (else slack).
    pub full: bool,
    pub valve_open: bool,
    /// Ballast gate open (ballast flows at `ballast_rate_kg_s` while any remains).
    pub ballast_gate_open: bool,
    pub ballast_rate_kg_s: f64,
}

/// Everything computed on the way to the derivatives, for events, outputs and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    pub ambient: Ambient,
    pub gas: GasBubble,
    /// Reynolds number of the vertical motion (air density × |speed| × diameter / viscosity).
    pub reynolds_number: f64,
    pub drag_coefficient: f64,
    pub heat: HeatFlows,
    /// Pressure change seen by the moving balloon, Pa/s.
    pub pressure_rate_pa_s: f64,
    /// What a full balloon's ducts would have to pass to hold its volume (positive: it goes slack).
    pub duct_demand_kg_s: f64,
    pub duct_flow_kg_s: f64,
    pub valve_flow_kg_s: f64,
    pub ballast_flow_kg_s: f64,
    /// Buoyancy minus weight, N.
    pub free_lift_n: f64,
}

/// Derivatives and diagnostics at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    pub rates: FlightState,
    pub diagnostics: Diagnostics,
}

/// Evaluates the model of `setup` at time `t_s` after launch.
pub fn evaluate(setup: &FlightSetup, t_s: f64, s: &FlightState, modes: &Modes) -> Evaluation {
    let (system, env, scales) = (&setup.system, &setup.environment, &setup.scales);
    let amb = env.ambient(t_s, s.latitude_rad, s.longitude_rad, s.altitude_m);
    let air = amb.air;
    let g = amb.gravity_m_s2;
    let gas = GasBubble::solve_in(
        s.helium_mass_kg,
        s.gas_temperature_k,
        air.pressure_pa,
        air.density_kg_m3,
        g,
        &system.design_size,
    );
    let v_m3 = gas.volume_m3;
    let size = Size { volume_m3: v_m3, cbrt_volume_m: gas.cbrt_volume_m };
    let d = size.diameter_m();
    let form = &system.form;
    let top = size.top_area_m2();
    let surf = size.surface_area_m2();
    // Convection area: A_eff (eq 38) as specified, or A_surf (eqs 21/23 as printed).
    let conv = form.convection_area_m2(&size, &system.design_size);
    let proj = geometry::projected_area_m2(top, amb.radiative.sin_solar_elevation);
    let speed = s.vertical_speed_m_s;

    // Heat balance (eqs 4–24), with the areas, inner-wall gains and sky constant of the model form.
    let areas =
        heat::RadiationAreas { surface_m2: surf, projected_m2: proj, albedo_m2: form.albedo_area_m2(surf, proj) };
    let mut q = heat::radiation_w(
        &system.optics,
        &amb.radiative,
        areas,
        form.wall_gains(&system.optics),
        form.sky_constant.coefficient(),
        s.film_temperature_k,
    );
    let h_ext =
        heat::external_coefficient_w_m2_k(d, speed, s.film_temperature_k, air.temperature_k, air.density_kg_m3, g);
    q.external_convection_w = scales.external_convection * h_ext * conv * (air.temperature_k - s.film_temperature_k);
    let h_int = heat::internal_coefficient_w_m2_k(d, s.film_temperature_k, s.gas_temperature_k, gas.density_kg_m3, g);
    q.internal_convection_w = scales.internal_convection * h_int * conv * (s.film_temperature_k - s.gas_temperature_k);
    let film_rate = q.film_net_w() / (system.film_mass_kg * system.film_specific_heat_j_kg_k);

    // Gas temperature, closed form of eq 25. [repair] eq 25 as printed is an algebraic loop (V̇
    // depends on Ṫ_g); substituting V̇/V = ṁ/m + Ṫ/T − Ṗ/P gives
    // dT_g/dt = Q_int/(c_p m_g) + ((γ−1)/γ) T_g Ṗ/P, valid slack or venting.
    // Ṗ is the atmosphere's own hydrostatic gradient times v (= −ρ g v with the atmosphere's g), and
    // the same air pressure stands in the denominator, so that with Q_int = 0 and closed ducts the
    // gas follows T P^(−(γ−1)/γ) = const exactly; ΔP/P < 0.5 % and its rate are neglected here.
    let p_rate = air.pressure_gradient_pa_m * speed;
    let p_ratio_rate = p_rate / air.pressure_pa;
    let gas_rate = q.internal_convection_w / (CP_HE_J_KG_K * s.helium_mass_kg)
        + (GAMMA_HE - 1.0) / GAMMA_HE * s.gas_temperature_k * p_ratio_rate;

    // Flows (eqs 49–51).
    let valve = flows::valve_flow_kg_s(
        modes.valve_open,
        system.valve_coefficient,
        system.valve_area_m2,
        gas.superpressure_pa,
        gas.density_kg_m3,
    );
    let demand = flows::duct_demand_kg_s(s.helium_mass_kg, p_ratio_rate, gas_rate / s.gas_temperature_k, valve);
    let duct = flows::duct_flow_kg_s(modes.full, demand);
    let ballast = flows::ballast_flow_kg_s(modes.ballast_rate_kg_s, s.ballast_mass_kg, modes.ballast_gate_open);

    // Vertical motion (eqs 42–44).
    let re = air.density_kg_m3 * speed.abs() * d / air_viscosity_pa_s(air.temperature_k);
    let cd = form.drag_coefficient(system.drag, re) * scales.drag;
    let forces = VerticalForces {
        air_density: air.density_kg_m3,
        gas_density: gas.density_kg_m3,
        volume_m3: v_m3,
        gravity_m_s2: g,
        gross_mass_kg: system.film_mass_kg + system.payload_mass_kg + s.ballast_mass_kg,
        helium_mass_kg: s.helium_mass_kg,
        drag_coefficient: cd,
        drag_area_m2: form.drag_area_m2(&size),
        vertical_speed_m_s: speed,
        virtual_mass_coefficient: scales.virtual_mass * VIRTUAL_MASS_COEFFICIENT,
    };

    // Horizontal motion with the wind (eqs 45–48).
    let lat = &amb.latitude;
    let lat_rate = amb.wind.north_m_s / (earth::meridian_radius_at(lat) + s.altitude_m);
    let lon_rate = amb.wind.east_m_s / ((earth::normal_radius_at(lat) + s.altitude_m) * lat.cos);

    Evaluation {
        rates: FlightState {
            altitude_m: speed,
            vertical_speed_m_s: forces.acceleration_m_s2(),
            film_temperature_k: film_rate,
            gas_temperature_k: gas_rate,
            helium_mass_kg: duct + valve,
            ballast_mass_kg: ballast,
            latitude_rad: lat_rate,
            longitude_rad: lon_rate,
            helium_valved_kg: -valve,
        },
        diagnostics: Diagnostics {
            ambient: amb,
            gas,
            reynolds_number: re,
            drag_coefficient: cd,
            heat: q,
            pressure_rate_pa_s: p_rate,
            duct_demand_kg_s: demand,
            duct_flow_kg_s: duct,
            valve_flow_kg_s: valve,
            ballast_flow_kg_s: ballast,
            free_lift_n: forces.free_lift_n(),
        },
    }
}

/// Free gas volume over the design volume, minus 1: zero when a slack balloon becomes full (the
/// slack → full event). Solves only the gas, not the whole right-hand side.
pub fn fullness(setup: &FlightSetup, t_s: f64, s: &FlightState) -> f64 {
    let air = setup.environment.air(t_s, s.latitude_rad, s.longitude_rad, s.altitude_m);
    let g = earth::gravity_m_s2(s.latitude_rad, s.altitude_m);
    let design = &setup.system.design_size;
    fullness_of(
        setup,
        &GasBubble::solve_in(s.helium_mass_kg, s.gas_temperature_k, air.pressure_pa, air.density_kg_m3, g, design),
    )
}

/// [`fullness`] of a gas bubble already solved (an evaluation's).
pub fn fullness_of(setup: &FlightSetup, gas: &GasBubble) -> f64 {
    gas.free_volume_m3 / setup.system.design_volume_m3 - 1.0
}
