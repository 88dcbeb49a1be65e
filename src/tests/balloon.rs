//! Balloon physics against analytic results and the continuity the repairs claim.

use crate::balloon::dynamics::{drag_coefficient, DragModel, VerticalForces};
use crate::balloon::flows;
use crate::balloon::gas::{GasBubble, GAMMA_HE, R_HE_J_KG_K};
use crate::balloon::geometry::{self, Size};
use crate::balloon::heat::{self, FilmOptics};
use crate::environment::atmosphere::Ussa1976;
use crate::sim::model::{evaluate, Modes};
use crate::Scenario;

#[test]
fn gas_volume_obeys_the_ideal_gas_law() {
    // Table 1 at launch: 626.5 kg helium at 286.95 K under 101 325 Pa. Ideal gas: V = m R T / P, and
    // the small superpressure (eq 39) shrinks it by ΔP/P.
    let air = Ussa1976::default().at(0.0);
    let b = GasBubble::solve(626.5, 286.95, air.pressure_pa, air.density_kg_m3, 9.80, 44_930.5);
    let ideal = 626.5 * R_HE_J_KG_K * 286.95 / 101_325.0;
    let dp = b.superpressure_pa;
    assert!(dp > 50.0 && dp < 120.0, "ΔP = {dp}");
    assert!((b.volume_m3 - ideal * 101_325.0 / (101_325.0 + dp)).abs() / ideal < 1e-6);
    // The fixed point is consistent: V (P + ΔP(V)) = m R T.
    assert!((b.volume_m3 * (air.pressure_pa + dp) / (626.5 * R_HE_J_KG_K * 286.95) - 1.0).abs() < 1e-6);
    // At float the same gas overfills the envelope, which caps it.
    let air = Ussa1976::default().at(20_000.0);
    let b = GasBubble::solve(626.5, 216.65, air.pressure_pa, air.density_kg_m3, 9.74, 44_930.5);
    assert_eq!(b.volume_m3, 44_930.5);
    assert!(b.free_volume_m3 > 44_930.5);
}

#[test]
fn full_balloon_crenellated_area_equals_its_surface() {
    // The [repair] of eq 37: a full balloon has A_surf1 = A_surf, so A_eff = A_surf.
    let design = Size::of(44_930.5);
    assert!((design.crenellated_area_m2(&design) - design.surface_area_m2()).abs() < 1e-9);
    assert!((design.effective_area_m2(&design) - design.surface_area_m2()).abs() < 1e-9);
    // A nearly empty balloon exposes almost no crenellated gore.
    assert!(Size::of(1e-6 * 44_930.5).crenellated_area_m2(&design) < 1e-3 * design.surface_area_m2());
    // Sun overhead (sin h = 1) lights the whole top view; on the horizon 0.825 of it; at h = 30°
    // 0.9125 + 0.0875 cos 120° = 0.86875 of it (eq 35 by hand).
    let top = design.top_area_m2();
    assert!((geometry::projected_area_m2(top, 1.0) - top).abs() < 1e-9);
    assert!((geometry::projected_area_m2(top, 0.0) / top - 0.825).abs() < 1e-12);
    assert!((geometry::projected_area_m2(top, 0.5) / top - 0.86875).abs() < 1e-12);
}

#[test]
fn drag_branches_join_and_stokes_limit_holds() {
    let cd = |re| drag_coefficient(DragModel::Reynolds {}, re);
    // [repair] of eq 44: with 1.5 multiplying C_d the branches meet at 2.7e5 and 3.7e5 (within 0.5 %).
    for re in [2.7e5, 3.7e5] {
        let (lo, hi) = (cd(re * (1.0 - 1e-9)), cd(re * (1.0 + 1e-9)));
        assert!((lo / hi - 1.0).abs() < 5e-3, "jump at {re}: {lo} → {hi}");
    }
    // Creeping flow: C_d → 1.5 · 24/Re (Stokes drag with the correlation's factor 1.5).
    assert!((cd(1e-4) * 1e-4 / 36.0 - 1.0).abs() < 1e-3);
    // At rest no division by zero.
    assert!(cd(0.0).is_finite());
    assert_eq!(cd(2e6), 0.3);
    // [numerics]: the jump at 1e6 (0.180 → 0.3) is spread over ±1 % in log10 Re and is continuous;
    // outside the band eq 44 stands as printed. By hand at Re = 0.97e6: x = log10(0.97e6/3.7e5) =
    // 0.41857, exp(−38.533 x^5.306) = 0.6844, C_d = 1.5 · 10^(−0.699 − 0.347 · 0.6844) = 0.1736.
    let edge = |k: f64| 10f64.powf(6.0 + k * crate::balloon::dynamics::DRAG_JUMP_HALF_WIDTH_LOG10);
    assert!((cd(edge(-1.0) * (1.0 - 1e-12)) - cd(edge(-1.0) * (1.0 + 1e-12))).abs() < 1e-9);
    assert!((cd(edge(1.0) * (1.0 - 1e-12)) - cd(edge(1.0) * (1.0 + 1e-12))).abs() < 1e-9);
    assert!((cd(1e6) - 0.5 * (cd(edge(-1.0)) + 0.3)).abs() < 1e-9);
    assert!((cd(0.97e6) - 0.1736).abs() < 2e-4, "{}", cd(0.97e6));
    assert_eq!(drag_coefficient(DragModel::Constant { cd: 0.45 }, 123.0), 0.45);
}

#[test]
fn forced_convection_branches_meet_at_5e5() {
    // [repair]: the laminar and turbulent sphere correlations meet at Re = 5e5; H is continuous there.
    let air = Ussa1976::default().at(0.0);
    let d = 20.0;
    let mu = crate::environment::atmosphere::air_viscosity_pa_s(air.temperature_k);
    let speed_at = |re: f64| re * mu / (air.density_kg_m3 * d);
    let h = |re: f64| {
        heat::external_coefficient_w_m2_k(d, speed_at(re), air.temperature_k, air.temperature_k, air.density_kg_m3, 9.8)
    };
    let (lo, hi) = (h(5e5 * (1.0 - 1e-9)), h(5e5 * (1.0 + 1e-9)));
    assert!((lo / hi - 1.0).abs() < 5e-3, "{lo} vs {hi}");
}

#[test]
fn effective_reflectivity_is_the_geometric_series() {
    // Eq 14: r_eff = r + r² + r³ + …, summed term by term here.
    let o = FilmOptics {
        solar_absorptivity: 0.33,
        solar_transmissivity: 0.2,
        ir_absorptivity: 0.75,
        ir_transmissivity: 0.2,
        ir_emissivity: 0.75,
    };
    let r: f64 = 1.0 - 0.33 - 0.2;
    let series: f64 = (1..200).map(|k| r.powi(k)).sum();
    assert!((o.solar_factor() - (1.0 + 0.2 * (1.0 + series))).abs() < 1e-12);
}

#[test]
fn terminal_speed_balances_drag_and_free_lift() {
    // With constant C_d, dv/dt = 0 exactly at v_t = √(2 F / (C_d ρ A)) (analytic terminal speed).
    let mut f = VerticalForces {
        air_density: 1.2,
        gas_density: 0.17,
        volume_m3: 4000.0,
        gravity_m_s2: 9.8,
        gross_mass_kg: 3400.0,
        helium_mass_kg: 680.0,
        drag_coefficient: 0.3,
        drag_area_m2: 400.0,
        vertical_speed_m_s: 0.0,
        virtual_mass_coefficient: crate::balloon::dynamics::VIRTUAL_MASS_COEFFICIENT,
    };
    let lift = f.free_lift_n();
    assert!(lift > 0.0);
    f.vertical_speed_m_s = (2.0 * lift / (0.3 * 1.2 * 400.0)).sqrt();
    assert!(f.acceleration_m_s2().abs() < 1e-12);
    // Drag opposes motion: falling at the same speed, drag adds to the lift.
    f.vertical_speed_m_s = -f.vertical_speed_m_s;
    assert!((f.acceleration_m_s2() - 2.0 * lift / (3400.0 + 680.0 + 0.5 * 1.2 * 4000.0)).abs() < 1e-9);
}

#[test]
fn valve_flow_is_orifice_flow() {
    // Eq 50 is Bernoulli orifice flow: ṁ = c A √(2 ΔP ρ). Zero when closed or without overpressure.
    let m = flows::valve_flow_kg_s(true, 0.6, 0.1, 20.0, 0.012);
    assert!((m + 0.6 * 0.1 * (2.0f64 * 20.0 * 0.012).sqrt()).abs() < 1e-15);
    assert_eq!(flows::valve_flow_kg_s(false, 0.6, 0.1, 20.0, 0.012), 0.0);
    assert_eq!(flows::valve_flow_kg_s(true, 0.6, 0.1, -1.0, 0.012), 0.0);
}

#[test]
fn adiabatic_gas_rate_is_the_isentropic_derivative() {
    // With Q_int = 0, dT/dt = ((γ−1)/γ) T Ṗ/P: compare with the derivative of the isentrope
    // T(z) = T0 (P(z)/P0)^((γ−1)/γ) by a finite difference in altitude, times v.
    let mut sc = Scenario::embedded_default();
    sc.setup.scales.internal_convection = 0.0;
    let mut s = sc.setup.initial;
    s.altitude_m = 5000.0;
    s.vertical_speed_m_s = 5.0;
    let modes = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let ev = evaluate(&sc.setup, 0.0, &s, &modes);
    let env = &sc.setup.environment;
    let k = (GAMMA_HE - 1.0) / GAMMA_HE;
    let p_at = |z: f64| env.air(0.0, s.latitude_rad, s.longitude_rad, z).pressure_pa;
    let t_of = |z: f64| s.gas_temperature_k * (p_at(z) / p_at(5000.0)).powf(k);
    let fd = (t_of(5000.5) - t_of(4999.5)) / 1.0 * 5.0;
    assert!((ev.rates.gas_temperature_k - fd).abs() < 1e-6 * fd.abs(), "{} vs {fd}", ev.rates.gas_temperature_k);
}
