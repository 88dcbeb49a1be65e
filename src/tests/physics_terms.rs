//! Single physics terms against hand computations at stated round conditions: each radiative and
//! convective heat term of `balloon::heat` (docs/MODEL.md §4, eqs 4–24), the direct and infrared
//! transmittances and the air mass (§2.4), and GFS air interpolated in time.
//!
//! Every expected number below was evaluated by hand (calculator) from docs/MODEL.md's formulas; the
//! arithmetic is written out in the comments so that it can be checked without the code.

use crate::balloon::geometry::Size;
use crate::balloon::heat::{self, FilmOptics, HeatFlows};
use crate::environment::radiation::{self, RadiativeEnvironment};
use crate::environment::weather::gfs::GfsField;
use crate::sim::model::{evaluate, Modes};
use crate::Scenario;

/// The radiative terms as docs/MODEL.md specifies them (the default model form): the albedo term on
/// A_surf, both inner-wall gains, and eq 19's printed sky constant 0.052.
fn radiation(env: &RadiativeEnvironment, surface_m2: f64, projected_m2: f64, film_k: f64) -> HeatFlows {
    let o = optics();
    let areas = heat::RadiationAreas { surface_m2, projected_m2, albedo_m2: surface_m2 };
    heat::radiation_w(&o, env, areas, (o.solar_factor(), o.ir_factor()), 0.052, film_k)
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!((got - want).abs() <= rel * want.abs(), "{what}: got {got}, hand value {want}");
}

/// Round film optics. Solar: α = 0.5, τ = 0.25, so r = 0.25, r_eff = 0.25/0.75 = 1/3 and
/// F = 1 + 0.25 (1 + 1/3) = 4/3. Infrared: α_IR = 0.6, τ_IR = 0.2, so r = 0.2, r_eff,IR = 0.2/0.8 = 0.25
/// and F_IR = 1 + 0.2 × 1.25 = 1.25. Emissivity ε = 0.8. (Different solar and IR factors, so that
/// swapping them is seen.)
fn optics() -> FilmOptics {
    FilmOptics {
        solar_absorptivity: 0.5,
        solar_transmissivity: 0.25,
        ir_absorptivity: 0.6,
        ir_transmissivity: 0.2,
        ir_emissivity: 0.8,
    }
}

/// Round radiative conditions: I_sun = 1000 W/m², h = 30° (sin h = 0.5), AM = 2, τ_atm = 0.8 (set
/// directly, not from AM, so that each enters visibly), τ_IR = 0.9, VF = 0.4, ground albedo 0.3, ground
/// IR emissivity 0.9, T_earth = 300 K, T_air = 225 K.
fn conditions() -> RadiativeEnvironment {
    RadiativeEnvironment {
        irradiance_w_m2: 1000.0,
        sun_visible: true,
        sin_solar_elevation: 0.5,
        air_mass: 2.0,
        direct_transmittance: 0.8,
        ir_transmittance: 0.9,
        view_factor: 0.4,
        ground_albedo: 0.3,
        ground_ir_emissivity: 0.9,
        ground_temperature_k: 300.0,
        air_temperature_k: 225.0,
    }
}

/// A_surf = 100 m², A_proj = 50 m², film at 250 K.
fn flows() -> HeatFlows {
    radiation(&conditions(), 100.0, 50.0, 250.0)
}

#[test]
fn inner_surface_factors_by_hand() {
    close(optics().solar_factor(), 4.0 / 3.0, 1e-14, "F");
    close(optics().ir_factor(), 1.25, 1e-14, "F_IR");
    close(optics().ir_effective_reflectivity(), 0.25, 1e-14, "r_eff,IR");
}

#[test]
fn direct_solar_term_by_hand() {
    // Eq 4: Q_dir = α A_proj I τ_atm F = 0.5 × 50 × 1000 × 0.8 × 4/3 = 20 000 × 4/3 = 26 666.667 W.
    close(flows().direct_w, 80_000.0 / 3.0, 1e-12, "Q_dir");
}

#[test]
fn albedo_term_by_hand() {
    // Eq 15: Q_alb = α ρ_earth A_surf I sin h VF F = 0.5 × 0.3 × 100 × 1000 × 0.5 × 0.4 × 4/3
    //      = 15 000 × 0.5 = 7 500; × 0.4 = 3 000; × 4/3 = 4 000 W.
    close(flows().albedo_w, 4000.0, 1e-12, "Q_alb");
}

#[test]
fn diffuse_sky_term_by_hand() {
    // Eq 16: Q_sca = 0.5 α A_surf I sin h VF · AM (1 − τ)/(AM − 1.4 ln τ) · F.
    // 0.5 × 0.5 × 100 × 1000 × 0.5 × 0.4 = 5 000 W; ln 0.8 = −0.2231436, so
    // AM − 1.4 ln τ = 2 + 0.3124010 = 2.3124010 and AM (1 − τ) = 2 × 0.2 = 0.4; 0.4/2.3124010 = 0.1729804;
    // 5 000 × 0.1729804 = 864.902; × 4/3 = 1 153.203 W.
    close(flows().diffuse_w, 1153.2025, 1e-6, "Q_sca");
}

#[test]
fn earth_infrared_term_by_hand() {
    // Eq 17: Q_IRe = α_IR ε_earth σ T_earth⁴ A_surf VF τ_IR F_IR. 300⁴ = 8.1e9, σ T⁴ = 5.670374e-8 × 8.1e9
    // = 459.3003 W/m²; 0.6 × 0.9 × 459.3003 = 248.0222; × 100 × 0.4 = 9 920.886; × 0.9 = 8 928.798;
    // × 1.25 = 11 160.998 W.
    close(flows().earth_ir_w, 11_160.998, 1e-6, "Q_IRe");
}

#[test]
fn sky_infrared_term_by_hand_with_one_minus_view_factor() {
    // Eqs 18–19: T_sky = 0.052 T_air^1.5 = 0.052 × 225^1.5 = 0.052 × 3 375 = 175.5 K;
    // 175.5⁴ = 9.486554e8, σ T_sky⁴ = 53.79231 W/m²;
    // Q_IRs = α_IR σ T_sky⁴ A_surf (1 − VF) F_IR = 0.6 × 53.79231 × 100 × 0.6 × 1.25 = 53.79231 × 45
    //       = 2 420.654 W.
    // (With VF in place of 1 − VF it would be 53.79231 × 30 = 1 613.769 W: the balloon sees the sky
    // over the part of its view that is not Earth.)
    let q = flows().sky_ir_w;
    close(q, 2420.654, 1e-6, "Q_IRs");
    assert!((q - 1613.769).abs() > 500.0);
}

#[test]
fn film_emission_by_hand() {
    // Eq 20: Q_IRf = ε σ 2 A_surf T_f⁴ − σ ε α_IR A_surf T_f⁴ (1 + r_eff,IR). 250⁴ = 3.90625e9,
    // σ T_f⁴ = 221.4990 W/m²; first part 0.8 × 221.4990 × 200 = 35 439.840; second
    // 221.4990 × 0.8 × 0.6 × 100 × 1.25 = 13 289.940; difference 22 149.900 W.
    close(flows().emission_w, 22_149.900, 1e-6, "Q_IRf");
}

#[test]
fn solar_terms_follow_the_sun() {
    // Below the dipped horizon: no direct, albedo or diffuse heating; the infrared terms unchanged.
    let mut env = conditions();
    env.sun_visible = false;
    let dark = radiation(&env, 100.0, 50.0, 250.0);
    assert_eq!((dark.direct_w, dark.albedo_w, dark.diffuse_w), (0.0, 0.0, 0.0));
    close(dark.earth_ir_w, 11_160.998, 1e-6, "Q_IRe at night");
    close(dark.sky_ir_w, 2420.654, 1e-6, "Q_IRs at night");
    // Visible but below the horizontal (h = −2°): the terms in sin h use max(sin h, 0) = 0 (docs/MODEL.md
    // §2.3); the direct beam still arrives: 0.5 × 50 × 1000 × 0.8 × 4/3 = 26 666.667 W.
    env.sun_visible = true;
    env.sin_solar_elevation = (-2f64).to_radians().sin();
    let low = radiation(&env, 100.0, 50.0, 250.0);
    assert_eq!((low.albedo_w, low.diffuse_w), (0.0, 0.0));
    close(low.direct_w, 80_000.0 / 3.0, 1e-12, "Q_dir at h = −2°");
}

#[test]
fn film_net_heat_adds_the_terms_with_eq_24_signs() {
    // Eq 24: gains Q_dir + Q_alb + Q_sca + Q_IRe + Q_IRs + Q_ext, losses Q_int + Q_IRf. With Q_ext = 1 000
    // and Q_int = 300 W: 26 666.667 + 4 000 + 1 153.203 + 11 160.998 + 2 420.654 + 1 000 − 300
    // − 22 149.900 = 23 951.621 W.
    let mut q = flows();
    q.external_convection_w = 1000.0;
    q.internal_convection_w = 300.0;
    close(q.film_net_w(), 23_951.621, 1e-6, "film net");
}

#[test]
fn external_convection_coefficient_by_hand() {
    // Eq 22, air at T_air = 225 K: T^1.5 = 3 375, μ = 1.458e-6 × 3 375/(225 + 110.4) = 4.92075e-3/335.4
    // = 1.467129e-5 Pa s; k = 0.0241 × (225/273.15)^0.9 = 0.0241 × 0.823723^0.9 = 0.0241 × 0.839853
    // = 0.0202405 W/(m K); Pr = 0.71, Pr^(1/3) = 0.892112.
    //
    // Case 1, D = 10 m, |v| = 5 m/s, T_f = 235 K, ρ = 0.1 kg/m³, g = 9.8:
    // Ra = 9.8 × 10 × 10³ × 0.1² × 0.71/(225 × (1.467129e-5)²) = 695.8/4.843051e-8 = 1.436698e10 ≥ 1.5e8,
    // so Nu_free = 0.1 Ra^0.34 = 0.1 × 2 841.216 = 284.1216.
    // Re = 0.1 × 5 × 10/1.467129e-5 = 340 801.7 < 5e5, so Nu_forced = 2 + 0.47 √Re Pr^(1/3)
    // = 2 + 0.47 × 583.7822 × 0.892112 = 2 + 244.7756 = 246.7756.
    // Nu = (284.1216³ + 246.7756³)^(1/3) = 336.0911; H = k Nu/D = 0.0202405 × 336.0911/10 = 0.680264.
    let h1 = heat::external_coefficient_w_m2_k(10.0, 5.0, 235.0, 225.0, 0.1, 9.8);
    close(h1, 0.680_264, 1e-5, "H_ext case 1");
    // The speed enters as |v|: falling at 5 m/s gives the same coefficient.
    close(heat::external_coefficient_w_m2_k(10.0, -5.0, 235.0, 225.0, 0.1, 9.8), h1, 1e-14, "H_ext falling");
    // The temperature difference enters as |ΔT|: a film 10 K colder than the air, the same.
    close(heat::external_coefficient_w_m2_k(10.0, 5.0, 215.0, 225.0, 0.1, 9.8), h1, 1e-14, "H_ext colder film");
    //
    // Case 2, D = 0.1 m, |v| = 0.5 m/s (laminar free-convection branch): Ra scales with D³, so
    // Ra = 1.436698e10 × 1e-6 = 14 366.98 < 1.5e8, Nu_free = 2 + 0.6 Ra^0.25 = 2 + 0.6 × 10.948166
    // = 8.568899; Re = 0.1 × 0.5 × 0.1/1.467129e-5 = 340.8017, Nu_forced = 2 + 0.47 × 18.460817 × 0.892112
    // = 9.740485; Nu = (8.568899³ + 9.740485³)^(1/3) = 11.581224; H = 0.0202405 × 11.581224/0.1 = 2.344092.
    close(heat::external_coefficient_w_m2_k(0.1, 0.5, 235.0, 225.0, 0.1, 9.8), 2.344_092, 1e-5, "H_ext case 2");
    //
    // Case 3, turbulent forced branch: D = 20 m, |v| = 60 m/s, T_air = 250 K, T_f = 300 K, ρ = 1.0:
    // μ = 1.458e-6 × 3 952.847/360.4 = 1.599126e-5, k = 0.0241 × (250/273.15)^0.9 = 0.0241 × 0.923389
    // = 0.0222537; Re = 1.0 × 60 × 20/1.599126e-5 = 7.504098e7 ≥ 5e5, Re^0.8 = 1 996 359.7,
    // Nu_forced = (0.0262 × 1 996 359.7 − 615) × 0.892112 = (52 304.62 − 615) × 0.892112 = 46 112.94;
    // Ra = 9.8 × 50 × 8 000 × 1 × 0.71/(250 × (1.599126e-5)²) = 2 783 200/6.393012e-8 = 4.353503e13,
    // Nu_free = 0.1 × Ra^0.34 = 0.1 × 43 371.58 = 4 337.158; Nu = (4 337.158³ + 46 112.94³)^(1/3)
    // = 46 125.73; H = 0.0222537 × 46 125.73/20 = 51.3234.
    close(heat::external_coefficient_w_m2_k(20.0, 60.0, 300.0, 250.0, 1.0, 9.8), 51.3234, 1e-5, "H_ext case 3");
}

#[test]
fn internal_convection_coefficient_by_hand() {
    // Eq 23, helium at T_g = 225 K: T/273.15 = 0.823723; μ_He = 1.865e-5 × 0.823723^0.66
    // = 1.865e-5 × 0.879864 = 1.640947e-5 Pa s; k_He = 0.1417 × 0.823723^0.7 = 0.1417 × 0.873066
    // = 0.1237134 W/(m K); Pr_He = 0.68.
    //
    // Case 1, D = 10 m, T_f = 235 K, ρ_g = 0.02 kg/m³, g = 9.8:
    // Ra_g = 9.8 × 10 × 10³ × 0.02² × 0.68/(225 × (1.640947e-5)²) = 26.656/6.058589e-8 = 4.399704e8
    // ≥ 1.35e8, so Nu = 0.325 Ra^(1/3) = 0.325 × 760.5734 = 247.1864; H = 247.1864 × 0.1237134/10 = 3.058027.
    close(heat::internal_coefficient_w_m2_k(10.0, 235.0, 225.0, 0.02, 9.8), 3.058_027, 1e-5, "H_int case 1");
    // Case 2, D = 0.2 m: Ra_g = 4.399704e8 × 0.008/1000 = 3 519.763 < 1.35e8,
    // Nu = 2.5 (2 + 0.6 Ra^0.25) = 2.5 (2 + 0.6 × 7.702441) = 16.553661; H = 16.553661 × 0.1237134/0.2
    // = 10.239549.
    close(heat::internal_coefficient_w_m2_k(0.2, 235.0, 225.0, 0.02, 9.8), 10.239_549, 1e-5, "H_int case 2");
}

#[test]
fn convection_in_the_model_uses_the_effective_area_and_the_right_signs() {
    // Eqs 21 and 23 as assembled by the model: Q_ext = H_ext A_eff (T_air − T_f) and
    // Q_int = H_int A_eff (T_f − T_g), with A_eff = 0.65 A_surf + 0.35 A_surf1 (eq 38 with the repaired
    // eq 37). A slack balloon at 1 km, where A_eff differs from A_surf. The coefficients are the
    // functions checked by hand above; the areas are computed here from docs/MODEL.md §3:
    // A_surf = 4.94 V^(2/3), A_surf1 = 4.94 V_d^(2/3) (1 − cos(π L))/2, L = (V/V_d)^(1/3).
    let sc = Scenario::embedded_default();
    let mut s = sc.setup.initial;
    s.altitude_m = 1000.0;
    s.vertical_speed_m_s = 4.0;
    s.film_temperature_k = 270.0;
    s.gas_temperature_k = 285.0;
    let modes = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let ev = evaluate(&sc.setup, 0.0, &s, &modes);
    let d = ev.diagnostics;
    let v = d.gas.volume_m3;
    let vd = sc.setup.system.design_volume_m3;
    assert!(v < 0.2 * vd, "slack: V = {v}");
    let a_surf = 4.94 * v.powf(2.0 / 3.0);
    let l = (v / vd).powf(1.0 / 3.0);
    let a_surf1 = 4.94 * vd.powf(2.0 / 3.0) * (1.0 - (std::f64::consts::PI * l).cos()) / 2.0;
    let a_eff = 0.65 * a_surf + 0.35 * a_surf1;
    assert!((a_eff / a_surf - 1.0).abs() > 0.05, "the test needs A_eff ≠ A_surf");
    let diam = 1.383 * v.cbrt();
    let air = d.ambient.air;
    let g = d.ambient.gravity_m_s2;
    let h_ext = heat::external_coefficient_w_m2_k(diam, 4.0, 270.0, air.temperature_k, air.density_kg_m3, g);
    let h_int = heat::internal_coefficient_w_m2_k(diam, 270.0, 285.0, d.gas.density_kg_m3, g);
    // Air at 1 km (281.65 K) is warmer than the 270 K film: Q_ext > 0, heat flows onto the film.
    close(d.heat.external_convection_w, h_ext * a_eff * (air.temperature_k - 270.0), 1e-9, "Q_ext");
    assert!(d.heat.external_convection_w > 0.0);
    // The 285 K gas is warmer than the film: Q_int < 0 (film-to-gas heat is negative, the gas cools).
    close(d.heat.internal_convection_w, h_int * a_eff * (270.0 - 285.0), 1e-9, "Q_int");
    assert!(d.heat.internal_convection_w < 0.0);
    // Eq 24 and the gas's eq 25 receive them with opposite signs: the film's rate times m c equals the
    // sum of the terms, and the gas's conductive part is Q_int/(c_p m_g) (c_p = 5193 J/(kg K)).
    let q = d.heat;
    let net = q.direct_w + q.albedo_w + q.diffuse_w + q.earth_ir_w + q.sky_ir_w + q.external_convection_w
        - q.internal_convection_w
        - q.emission_w;
    let m_c = sc.setup.system.film_mass_kg * sc.setup.system.film_specific_heat_j_kg_k;
    close(ev.rates.film_temperature_k * m_c, net, 1e-9, "eq 24");
    // Eq 25 in closed form: dT_g/dt = Q_int/(c_p m_g) + ((γ − 1)/γ) T_g Ṗ/P with (γ − 1)/γ = (2/3)/(5/3)
    // = 0.4 and Ṗ = v dP/dz, dP/dz from a central difference of the ambient pressure (±0.5 m).
    let env = &sc.setup.environment;
    let p_at = |z: f64| env.air(0.0, s.latitude_rad, s.longitude_rad, z).pressure_pa;
    let p_dot = 4.0 * (p_at(1000.5) - p_at(999.5));
    let gas_rate = q.internal_convection_w / (5193.0 * s.helium_mass_kg) + 0.4 * 285.0 * p_dot / air.pressure_pa;
    close(ev.rates.gas_temperature_k, gas_rate, 1e-6, "eq 25");
    // Size helper agrees with the hand areas (same formulas, independent evaluation).
    let size = Size::of(v);
    close(size.effective_area_m2(&sc.setup.system.design_size), a_eff, 1e-6, "A_eff");
}

#[test]
fn direct_transmittance_by_hand_at_four_air_masses() {
    // τ = 0.5 [exp(−0.65 AM) + exp(−0.095 AM)]:
    // AM 0.5: exp(−0.325) = 0.7225274, exp(−0.0475) = 0.9536105 → 0.8380689
    // AM 1:   exp(−0.65)  = 0.5220458, exp(−0.095)  = 0.9093729 → 0.7157094
    // AM 2:   exp(−1.3)   = 0.2725318, exp(−0.19)   = 0.8269591 → 0.5497455
    // AM 5:   exp(−3.25)  = 0.0387742, exp(−0.475)  = 0.6218851 → 0.3303296
    // (The paper's misprinted 0.95 would give 0.6722, 0.4544, 0.2111, 0.0237.)
    for (am, want) in [(0.5, 0.838_068_9), (1.0, 0.715_709_4), (2.0, 0.549_745_5), (5.0, 0.330_329_6)] {
        close(radiation::direct_transmittance(am), want, 2e-7, &format!("τ at AM {am}"));
    }
}

#[test]
fn infrared_transmittance_by_hand() {
    // τ_IR = 1.716 − 0.5 [exp(−0.65 x) + exp(−0.095 x)], x = P/P0:
    // x = 0:    1.716 − 0.5 × 2 = 0.716
    // x = 0.05: exp(−0.0325) = 0.9680224, exp(−0.00475) = 0.9952613 → 1.716 − 0.9816419 = 0.7343581
    // x = 0.5:  1.716 − 0.8380689 = 0.8779311
    // x = 1:    1.716 − 0.7157094 = 1.0002906
    for (x, want) in [(0.0, 0.716), (0.05, 0.734_358_1), (0.5, 0.877_931_1), (1.0, 1.000_290_6)] {
        close(radiation::ir_transmittance(x), want, 2e-7, &format!("τ_IR at P/P0 = {x}"));
    }
}

#[test]
fn air_mass_by_hand_and_against_kasten_young() {
    // Gueymard's Rayleigh air mass by hand (docs/MODEL.md §2.4):
    // h = 30°: 60^0.07 = 1.3318968, 36.4836^−1.697 = 0.00223419, × 0.45665 → 0.00135886;
    //          1/(0.5 + 0.00135886) = 1.9945793.
    // h = 10°: 80^0.07 = 1.3589901, 16.4836^−1.697 = 0.00860325, × 0.45665 → 0.00533903;
    //          sin 10° = 0.17364818; 1/0.17898721 = 5.5869914.
    close(radiation::air_mass(30.0, 1.0), 1.994_579_3, 1e-7, "AM(30°)");
    close(radiation::air_mass(10.0, 1.0), 5.586_991_4, 1e-7, "AM(10°)");
    // Scaled by pressure: at P/P0 = 0.055 (about 20 km) exactly 0.055 × AM.
    close(radiation::air_mass(10.0, 0.055), 0.055 * 5.586_991_4, 1e-7, "AM(10°) at 20 km");
    // An independent fit of the same quantity, Kasten & Young (1989):
    // AM = 1/(sin h + 0.50572 (h + 6.07995)^−1.6364): 1.15399 (60°), 1.99429 (30°), 2.90315 (20°),
    // 5.58604 (10°), 10.30579 (5°), 19.43325 (2°). Gueymard's agrees within 0.03 % down to 5° and
    // 0.07 % at 2°.
    for (h, ky, tol) in [
        (60.0, 1.153_992, 3e-4),
        (30.0, 1.994_293, 3e-4),
        (20.0, 2.903_147, 3e-4),
        (10.0, 5.586_036, 3e-4),
        (5.0, 10.305_791, 3e-4),
        (2.0, 19.433_245, 8e-4),
    ] {
        close(radiation::air_mass(h, 1.0), ky, tol, &format!("AM({h}°) vs Kasten–Young"));
    }
}

/// A GFS-like field on three isobaric levels (1000, 500, 100 hPa), uniform in latitude and longitude,
/// whose level heights rise by 200 m and whose temperatures rise by 6 K from the first forecast time
/// to the second, 6 h later: at time index i, z = (0, 5000, 16000) + 200 i m and
/// T = (290, 255, 215) + 6 i K.
fn warming_field() -> GfsField {
    GfsField::from_fn(
        vec![100_000.0, 50_000.0, 10_000.0],
        (30.0, 2.5, 5),
        (100.0, 2.5, 5),
        vec![0.0, 21_600.0],
        |ti, k, _lat, _lon| {
            let dz = 200.0 * ti as f64;
            let dt = 6.0 * ti as f64;
            [[0.0, 5000.0, 16_000.0][k] + dz, [290.0, 255.0, 215.0][k] + dt, 5.0, 0.0]
        },
    )
}

#[test]
fn gfs_air_is_interpolated_in_time() {
    let f = warming_field();
    // At 2 500 m, a quarter of the way from the first forecast to the second (t = 5 400 s).
    // First forecast: 2 500 m is half-way up the 0–5 000 m layer: T = 290 + 0.5 (255 − 290) = 272.5 K,
    // ln P linear: P = 1e5 × (5e4/1e5)^0.5 = 1e5 × 0.5^0.5 = 70 710.68 Pa.
    // Second: the layer is 200–5 200 m, fraction (2 500 − 200)/5 000 = 0.46: T = 296 + 0.46 (261 − 296)
    // = 279.9 K, P = 1e5 × 0.5^0.46 = 72 698.63 Pa.
    // A quarter of the way (linear in time, ln P linear as in altitude): T = 272.5 + 0.25 × 7.4
    // = 274.35 K; exponent 0.5 + 0.25 (0.46 − 0.5) = 0.49, P = 1e5 × 0.5^0.49 = 71 202.51 Pa.
    // (A P-linear mix would give 70 710.68 + 0.25 × 1 987.95 = 71 207.67 Pa; the tolerance 0.5 Pa
    // separates them.)
    let (air, wind) = f.at(5400.0, 35.0, 105.0, 2500.0);
    assert!((air.temperature_k - 274.35).abs() < 1e-3, "T = {}", air.temperature_k);
    assert!((air.pressure_pa - 71_202.51).abs() < 0.5, "P = {}", air.pressure_pa);
    // Ideal gas: ρ = P/(R T) = 71 202.51/(287.05307 × 274.35) = 0.904 12 kg/m³.
    assert!((air.density_kg_m3 - 0.904_12).abs() < 1e-4, "ρ = {}", air.density_kg_m3);
    assert!((wind.east_m_s - 5.0).abs() < 1e-6);
    // Upper layer at 10 000 m, half-way in time (t = 10 800 s).
    // First: layer 5 000–16 000 m, fraction 5 000/11 000 = 0.454545: T = 255 − 0.454545 × 40 = 236.8182 K,
    // ln P = ln 5e4 + 0.454545 ln(0.2) → P = 5e4 × 0.2^0.454545 = 24 057.83 Pa.
    // Second: layer 5 200–16 200 m, fraction 4 800/11 000 = 0.436364: T = 261 − 0.436364 × 40 = 243.5455 K,
    // P = 5e4 × 0.2^0.436364 = 24 772.22 Pa.
    // Half-way: T = (236.8182 + 243.5455)/2 = 240.1818 K; exponent 0.445455, P = 5e4 × 0.2^0.445455
    // = 24 412.41 Pa.
    let (air, _) = f.at(10_800.0, 35.0, 105.0, 10_000.0);
    assert!((air.temperature_k - 240.1818).abs() < 1e-3, "T = {}", air.temperature_k);
    assert!((air.pressure_pa - 24_412.41).abs() < 0.5, "P = {}", air.pressure_pa);
    // The pressure gradient at the intermediate instant is the derivative of the interpolated pressure
    // (central difference over ±0.5 m), in both layers.
    for (t, z) in [(5400.0, 2500.0), (10_800.0, 10_000.0)] {
        let fd = (f.at(t, 35.0, 105.0, z + 0.5).0.pressure_pa - f.at(t, 35.0, 105.0, z - 0.5).0.pressure_pa) / 1.0;
        let g = f.at(t, 35.0, 105.0, z).0.pressure_gradient_pa_m;
        assert!((fd / g - 1.0).abs() < 1e-6, "dP/dz at {t} s, {z} m: {g} vs finite difference {fd}");
    }
    // At the forecast times themselves the two slices are returned as they are.
    let (a0, _) = f.at(0.0, 35.0, 105.0, 2500.0);
    assert!((a0.temperature_k - 272.5).abs() < 1e-4 && (a0.pressure_pa - 70_710.68).abs() < 0.05);
    let (a1, _) = f.at(21_600.0, 35.0, 105.0, 2500.0);
    assert!((a1.temperature_k - 279.9).abs() < 1e-4 && (a1.pressure_pa - 72_698.63).abs() < 0.05);
}

#[test]
fn ambient_radiation_at_float_is_built_from_pressure_altitude_and_elevation() {
    // The radiative environment the film sees at 20 km over the Table 1 launch site, at local noon
    // (13 h after the 16:00 UTC launch at 105 E) and at local midnight (launch time).
    // P(20 km) = 5 529.30 Pa (USSA-1976 table, tests/data/reference/ussa1976.csv), P/P0 = 0.0545699.
    // τ_IR = 1.716 − 0.5 [exp(−0.65 × 0.0545699) + exp(−0.095 × 0.0545699)]
    //      = 1.716 − 0.5 (0.9651512 + 0.9948293) = 0.7360097.
    // VF: R/(R + z) = 6371/6391 = 0.9968706, 1 − 0.9937521 = 0.0062490, √ = 0.0790507,
    //     VF = 0.5 (1 − 0.0790507) = 0.4604747.
    // Horizon dip acos(0.9968706) = 4.534°.
    let sc = Scenario::embedded_default();
    let env = &sc.setup.environment;
    let (lat, lon) = (39f64.to_radians(), 105f64.to_radians());
    let noon = env.ambient(13.0 * 3600.0, lat, lon, 20_000.0).radiative;
    close(noon.ir_transmittance, 0.736_009_7, 2e-6, "τ_IR at 20 km");
    close(noon.view_factor, 0.460_474_7, 1e-6, "VF at 20 km");
    assert!(noon.sun_visible);
    // Air mass: Gueymard's formula in degrees at the ambient's own elevation, times P/P0; then τ.
    let h = noon.solar_elevation_rad().to_degrees();
    assert!(h > 50.0 && h < 75.0, "noon elevation {h}°");
    let am = 0.054_569_9 / (h.to_radians().sin() + 0.45665 * (90.0 - h).powf(0.07) * (6.4836 + h).powf(-1.697));
    close(noon.air_mass, am, 2e-5, "AM at 20 km");
    close(noon.direct_transmittance, 0.5 * ((-0.65 * am).exp() + (-0.095 * am).exp()), 2e-6, "τ at 20 km");
    // At 20 km the beam is nearly unattenuated (AM ≈ 0.06, τ ≈ 0.975), and the air temperature reaches
    // the sky term: 216.65 K (USSA-1976 table).
    assert!(noon.direct_transmittance > 0.96 && noon.direct_transmittance < 0.99);
    close(noon.air_temperature_k, 216.65, 1e-5, "T_air at 20 km");
    // Local midnight: the Sun is far below the dipped horizon (−4.534°).
    let night = env.ambient(0.0, lat, lon, 20_000.0).radiative;
    assert!(night.solar_elevation_rad().to_degrees() < -4.534 && !night.sun_visible);
}

#[test]
fn radiation_in_the_model_uses_the_projected_and_surface_areas() {
    // The model's radiative terms at noon at 20 km for the Table 1 film (α = 0.33, τ = 0.65: r = 0.02,
    // r_eff = 0.02/0.98 = 0.0204082, F = 1 + 0.65 × 1.0204082 = 1.6632653; α_IR = 0.75, τ_IR = 0.20:
    // r = 0.05, r_eff = 0.0526316, F_IR = 1 + 0.2 × 1.0526316 = 1.2105263), with the areas from
    // docs/MODEL.md §3 computed here: D = 1.383 V^(1/3), A_top = π D²/4,
    // A_proj = A_top [0.9125 + 0.0875 cos(π − 2h)] (eq 35), A_surf = 4.94 V^(2/3).
    let sc = Scenario::embedded_default();
    let mut s = sc.setup.initial;
    s.altitude_m = 20_000.0;
    s.vertical_speed_m_s = 0.0;
    s.film_temperature_k = 250.0;
    s.gas_temperature_k = 260.0;
    s.helium_mass_kg = 500.0;
    let modes = Modes { full: true, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let d = evaluate(&sc.setup, 13.0 * 3600.0, &s, &modes).diagnostics;
    let r = d.ambient.radiative;
    assert!(r.sun_visible);
    let v = d.gas.volume_m3;
    let diam = 1.383 * v.cbrt();
    let a_top = std::f64::consts::PI * diam * diam / 4.0;
    let h = r.solar_elevation_rad();
    let a_proj = a_top * (0.9125 + 0.0875 * (std::f64::consts::PI - 2.0 * h).cos());
    let a_surf = 4.94 * v.powf(2.0 / 3.0);
    let (f, f_ir) = (1.0 + 0.65 * (1.0 + 0.02 / 0.98), 1.0 + 0.2 * (1.0 + 0.05 / 0.95));
    close(d.heat.direct_w, 0.33 * a_proj * r.irradiance_w_m2 * r.direct_transmittance * f, 1e-9, "Q_dir");
    close(
        d.heat.albedo_w,
        0.33 * 0.3 * a_surf * r.irradiance_w_m2 * h.sin() * r.view_factor * f,
        1e-9,
        "Q_alb (ground albedo 0.3)",
    );
    // Earth IR with ε_earth = 0.95 and T_earth = 288.15 K (Table 1): σ T⁴ = 5.670374e-8 × 288.15⁴
    // = 5.670374e-8 × 6.894051e9 = 390.9185 W/m².
    close(
        d.heat.earth_ir_w,
        0.75 * 0.95 * 390.9185 * a_surf * r.view_factor * r.ir_transmittance * f_ir,
        1e-6,
        "Q_IRe",
    );
}

#[test]
fn superpressure_of_a_full_envelope_by_hand() {
    // Eqs 39–41 at 20 km: P = 5 529.30 Pa, ρ_air = 0.0889099 kg/m³ (USSA-1976 table), g = 9.745,
    // helium at 216.65 K, Table 1 envelope V_d = 44 930.5 m³ (V_d^(1/3) = 35.550612 m).
    // 900 kg: the ideal-gas volume 900 × 2077.1 × 216.65/5 529.30 = 73 246 m³ exceeds V_d, so V = V_d,
    // ρ_g = 900/44 930.5 = 0.0200309, ΔP = 0.517 × 9.745 × (0.0889099 − 0.0200309) × 35.550612
    // = 0.517 × 9.745 × 0.0688790 × 35.550612 = 12.3369 Pa.
    let full = crate::balloon::gas::GasBubble::solve(900.0, 216.65, 5529.30, 0.088_909_9, 9.745, 44_930.5);
    assert_eq!(full.volume_m3, 44_930.5);
    close(full.superpressure_pa, 12.3369, 1e-5, "ΔP full");
    close(full.density_kg_m3, 900.0 / 44_930.5, 1e-12, "ρ_g full");
    // Its free volume solves V = m R T/(P + 0.517 g (ρ_air − m/V) V^(1/3)); iterating by hand from
    // 73 246 m³: ΔP = 16.152 → V = 73 033.42; ΔP = 16.1287 → V = 73 033.73 (converged to 0.01 m³).
    close(full.free_volume_m3, 73_033.73, 2e-6, "free volume");
}

#[test]
fn vertical_acceleration_by_hand() {
    // Eq 42 with round numbers: ρ_air = 1.2, ρ_g = 0.17, V = 4 000 m³, g = 9.8, m_gross = 3 400 kg,
    // m_g = 680 kg, C_d = 0.3, A_top = 400 m², v = +5 m/s.
    // Buoyancy (1.2 − 0.17) × 4 000 × 9.8 = 40 376 N; weight 3 400 × 9.8 = 33 320 N;
    // drag ½ × 0.3 × 1.2 × 400 × 5 × |5| = 1 800 N against the motion;
    // m_virt = 3 400 + 680 + 0.5 × 1.2 × 4 000 = 6 480 kg; dv/dt = (40 376 − 33 320 − 1 800)/6 480
    // = 5 256/6 480 = 0.811111 m/s². Falling at 5 m/s the drag pushes up: 8 856/6 480 = 1.366667.
    let mut f = crate::balloon::dynamics::VerticalForces {
        air_density: 1.2,
        gas_density: 0.17,
        volume_m3: 4000.0,
        gravity_m_s2: 9.8,
        gross_mass_kg: 3400.0,
        helium_mass_kg: 680.0,
        drag_coefficient: 0.3,
        drag_area_m2: 400.0,
        vertical_speed_m_s: 5.0,
        virtual_mass_coefficient: crate::balloon::dynamics::VIRTUAL_MASS_COEFFICIENT,
    };
    close(f.acceleration_m_s2(), 5256.0 / 6480.0, 1e-12, "dv/dt rising");
    close(f.free_lift_n(), 40_376.0 - 33_320.0, 1e-12, "free lift");
    f.vertical_speed_m_s = -5.0;
    close(f.acceleration_m_s2(), 8856.0 / 6480.0, 1e-12, "dv/dt falling");
}

#[test]
fn venting_and_valve_flows_in_the_model() {
    // Eqs 49–50 as assembled by the model for a full balloon rising at 4 m/s through 20 km with the
    // apex valve open. The valves here are the test's own (c = 0.6; 0.05 m² and 0.5 m² in total), not
    // the calibrated ones. Valve (eq 50): ṁ_valve = −c A √(2 ΔP ρ_g). Ducts (eq 49, rate form):
    // ṁ_auto = min(0, m_g (Ṗ/P − Ṫ_g/T_g) − ṁ_valve), Ṗ = v dP/dz with dP/dz by central difference.
    // Rising, the gas expands by about m_g Ṗ/P (1 − 0.4) = 600 × (−6.4e-4) × 0.6 ≈ −0.23 kg/s (less a
    // little film-to-gas heating): 0.05 m² of valve (0.018 kg/s) leaves most of it to the ducts, 0.5 m²
    // (0.18 kg/s) leaves ≈ 0.05 kg/s, and 1.5 m² (0.54 kg/s) takes more than the expansion: the ducts
    // shut (ṁ_auto = 0, the balloon goes slack).
    for area in [0.05, 0.5, 1.5] {
        let mut sc = Scenario::embedded_default();
        sc.setup.system.valve_area_m2 = area;
        sc.setup.system.valve_coefficient = 0.6;
        let mut s = sc.setup.initial;
        s.altitude_m = 20_000.0;
        s.vertical_speed_m_s = 4.0;
        s.film_temperature_k = 226.0;
        s.gas_temperature_k = 225.0;
        s.helium_mass_kg = 600.0;
        let modes = Modes { full: true, valve_open: true, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
        let ev = evaluate(&sc.setup, 0.0, &s, &modes);
        let d = ev.diagnostics;
        assert_eq!(d.gas.volume_m3, sc.setup.system.design_volume_m3, "full at 20 km");
        let valve = -0.6 * area * (2.0 * d.gas.superpressure_pa * d.gas.density_kg_m3).sqrt();
        close(d.valve_flow_kg_s, valve, 1e-12, "valve flow");
        let env = &sc.setup.environment;
        let p_at = |z: f64| env.air(0.0, s.latitude_rad, s.longitude_rad, z).pressure_pa;
        let p_dot = 4.0 * (p_at(20_000.5) - p_at(19_999.5));
        let demand = 600.0 * (p_dot / p_at(20_000.0) - ev.rates.gas_temperature_k / 225.0) - valve;
        let duct = demand.min(0.0);
        assert_eq!(demand < 0.0, area < 1.0, "area {area} m²: demand {demand} kg/s");
        assert!((d.duct_flow_kg_s - duct).abs() < 1e-6 * demand.abs(), "duct flow {} vs {duct}", d.duct_flow_kg_s);
        assert!((ev.rates.helium_mass_kg - (duct + valve)).abs() < 1e-6 * demand.abs(), "dm_g/dt");
        close(ev.rates.helium_valved_kg, -valve, 1e-12, "valved accumulator");
    }
}

#[test]
fn drag_in_the_model_uses_the_balloon_reynolds_number() {
    // Eq 44 in the model: Re = ρ_air |v| D/μ with D = 1.383 V^(1/3) and Sutherland's μ, then
    // C_d = 1.5 (24/Re + 6/(1 + √Re) + 0.4) for Re ≤ 2.7e5. At launch (sea level, 288.15 K,
    // ρ = 1.225 kg/m³; μ = 1.458e-6 × 288.15^1.5/398.55 = 1.7894e-5 Pa s), the Table 1 gas (≈ 3 680 m³,
    // D ≈ 21.4 m) moving at 0.1 m/s: Re ≈ 1.225 × 0.1 × 21.4/1.7894e-5 ≈ 1.46e5, C_d ≈ 1.5 (0.00016 +
    // 6/383.5 + 0.4) ≈ 0.624 — in the branch where C_d depends on Re.
    let mut sc = Scenario::embedded_default();
    let mut s = sc.setup.initial;
    s.vertical_speed_m_s = -0.1;
    let modes = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let d = evaluate(&sc.setup, 0.0, &s, &modes).diagnostics;
    let air = d.ambient.air;
    let t = air.temperature_k;
    let mu = 1.458e-6 * t.powf(1.5) / (t + 110.4);
    let diam = 1.383 * d.gas.volume_m3.cbrt();
    let re = air.density_kg_m3 * 0.1 * diam / mu;
    assert!(re > 1.0e5 && re < 2.7e5, "Re = {re}");
    let cd = 1.5 * (24.0 / re + 6.0 / (1.0 + re.sqrt()) + 0.4);
    close(d.drag_coefficient, cd, 1e-9, "C_d at 0.1 m/s");
    assert!((cd - 0.624).abs() < 0.005, "C_d = {cd}");
    // The Monte Carlo drag scale multiplies C_d (TermScales::drag): 1.3 × C_d.
    sc.setup.scales.drag = 1.3;
    let d = evaluate(&sc.setup, 0.0, &s, &modes).diagnostics;
    close(d.drag_coefficient, 1.3 * cd, 1e-9, "scaled C_d");
}
