//! Model variants (docs/MODEL.md §9.1): each option changes exactly the term it names, by the factor a
//! hand computation gives at stated conditions; the defaults are docs/MODEL.md as specified; the scenario
//! field is read and rejected like every other; the float statics against a hand computation.

use crate::balloon::form::{AlbedoArea, ConvectionArea, DragArea, DragLaw, ModelForm, SkyConstant, WallGain};
use crate::balloon::geometry::Size;
use crate::balloon::heat::HeatFlows;
use crate::balloon::statics::FloatStatics;
use crate::environment::atmosphere::AirState;
use crate::sim::model::{evaluate, Evaluation, Modes};
use crate::sim::state::FlightState;
use crate::Scenario;
use std::f64::consts::PI;

const SLACK: Modes = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };

/// The paper's Table 1 balloon under `form`, evaluated at time `t_s` in state `s`.
fn eval(form: ModelForm, t_s: f64, s: &FlightState) -> Evaluation {
    let mut sc = Scenario::embedded_default();
    sc.setup.system.form = form;
    evaluate(&sc.setup, t_s, s, &SLACK)
}

/// 13 h after the 16:00 UTC launch = 05:00 UTC at 105° E, local solar noon within minutes; 20 km,
/// at rest, film 260 K, gas 280 K, 443.4 kg helium (full: m R T/P ≈ 46 600 m³ ≥ V_d).
fn noon_float() -> (f64, FlightState) {
    let mut s = Scenario::embedded_default().setup.initial;
    s.altitude_m = 20_000.0;
    s.film_temperature_k = 260.0;
    s.gas_temperature_k = 280.0;
    s.helium_mass_kg = 443.4;
    (13.0 * 3600.0, s)
}

fn terms(q: &HeatFlows) -> [f64; 8] {
    [
        q.direct_w,
        q.albedo_w,
        q.diffuse_w,
        q.earth_ir_w,
        q.sky_ir_w,
        q.emission_w,
        q.external_convection_w,
        q.internal_convection_w,
    ]
}

/// Asserts that `variant` differs from `default` only in the terms listed (index into `terms`), each
/// by the factor given (variant / default), to 1e-11 relative; every other term bit for bit.
fn only_changed(default: &HeatFlows, variant: &HeatFlows, changed: &[(usize, f64)]) {
    let (d, v) = (terms(default), terms(variant));
    for k in 0..8 {
        match changed.iter().find(|c| c.0 == k) {
            Some(&(_, ratio)) => {
                assert!(d[k].abs() > 1.0, "term {k} is {} W at the test state: not a test", d[k]);
                assert!((v[k] / d[k] - ratio).abs() < 1e-11 * ratio, "term {k}: {} / {} ≠ {ratio}", v[k], d[k]);
            }
            None => assert_eq!(v[k], d[k], "term {k} changed"),
        }
    }
}

#[test]
fn sphere_drag_area_is_the_equal_volume_sphere_cross_section() {
    // A sphere of radius r has volume 4/3 π r³ and cross-section π r² (π/4 (6V/π)^(2/3) written out).
    for r in [1.0, 10.0, 23.75] {
        let size = Size::of(4.0 / 3.0 * PI * r * r * r);
        assert!((size.equal_volume_sphere_area_m2() - PI * r * r).abs() < 1e-12 * PI * r * r);
    }
    // Against A_top = π (1.383 V^(1/3))²/4: (6/π)^(2/3) / 1.383² = 1.539339 / 1.912689 = 0.804804
    // (docs/MODEL.md §9.1: 0.805 × A_top).
    let size = Size::of(44_930.5);
    let sphere = ModelForm { drag_area: DragArea::Sphere, ..ModelForm::default() };
    assert!((sphere.drag_area_m2(&size) / size.top_area_m2() - 0.804_803_565).abs() < 1e-9);
    assert_eq!(ModelForm::default().drag_area_m2(&size), size.top_area_m2());
}

#[test]
fn natural_shape_drag_is_the_subcritical_sphere_law_at_every_reynolds_number() {
    // White (1991, eq 3-225) × 1.5, by hand: Re = 1e6: 1.5 (24e-6 + 6/1001 + 0.4) = 0.609027009;
    // Re = 1e4: 1.5 (0.0024 + 6/101 + 0.4) = 0.692708911. Eq 44 at 1e6 sits in its crisis/floor
    // band (0.18–0.30), so the law must differ there; below 2.7e5 the two laws are the same branch.
    let ns = ModelForm { drag_law: DragLaw::NaturalShape, ..ModelForm::default() };
    let reynolds = crate::balloon::dynamics::DragModel::Reynolds {};
    assert!((ns.drag_coefficient(reynolds, 1e6) - 0.609_027_009).abs() < 1e-9);
    assert!((ns.drag_coefficient(reynolds, 1e4) - 0.692_708_911).abs() < 1e-9);
    assert!(ModelForm::default().drag_coefficient(reynolds, 1e6) <= 0.3);
    for re in [10.0, 1e3, 2e5, 2.7e5] {
        assert_eq!(ns.drag_coefficient(reynolds, re), ModelForm::default().drag_coefficient(reynolds, re));
    }
    // A constant C_d is used as given under either law.
    let constant = crate::balloon::dynamics::DragModel::Constant { cd: 0.45 };
    assert_eq!(ns.drag_coefficient(constant, 1e6), 0.45);
    // At rest the law stays finite (Re evaluated at 1e-6, as eq 44).
    assert!(ns.drag_coefficient(reynolds, 0.0).is_finite());
}

#[test]
fn natural_shape_drag_enters_the_equation_of_motion_at_a_stated_state() {
    // Paper balloon 1 km up climbing at 5 m/s (launch state otherwise). By hand from the state's own
    // air: Re = ρ v D / μ with D = 1.383 V^(1/3) and Sutherland's μ = 1.458e-6 T^1.5/(T + 110.4);
    // C_d = 1.5 (24/Re + 6/(1 + √Re) + 0.4); drag D = ½ C_d ρ A_top v², and
    // m_virt dv/dt = L − D with m_virt = m_gross + m_g + 0.5 ρ V (eq 43). Heat terms untouched.
    let mut s = Scenario::embedded_default().setup.initial;
    s.altitude_m = 1000.0;
    s.vertical_speed_m_s = 5.0;
    let ns = eval(ModelForm { drag_law: DragLaw::NaturalShape, ..ModelForm::default() }, 0.0, &s);
    let d = &ns.diagnostics;
    let (rho, t) = (d.ambient.air.density_kg_m3, d.ambient.air.temperature_k);
    let v = d.gas.volume_m3;
    let dia = 1.383 * v.cbrt();
    let mu = 1.458e-6 * t.powf(1.5) / (t + 110.4);
    let re = rho * 5.0 * dia / mu;
    assert!(re > 2.7e5, "Re {re}: the state must lie where eq 44 and the natural-shape law differ");
    let cd = 1.5 * (24.0 / re + 6.0 / (1.0 + re.sqrt()) + 0.4);
    assert!((d.drag_coefficient - cd).abs() < 1e-12, "{} vs {cd}", d.drag_coefficient);
    let sys = Scenario::embedded_default().setup.system;
    let m_virt = sys.film_mass_kg + sys.payload_mass_kg + s.ballast_mass_kg + s.helium_mass_kg + 0.5 * rho * v;
    let drag = 0.5 * cd * rho * PI * dia * dia / 4.0 * 25.0;
    assert!((ns.rates.vertical_speed_m_s - (d.free_lift_n - drag) / m_virt).abs() < 1e-9);
    let eq44 = eval(ModelForm::default(), 0.0, &s);
    assert!((eq44.diagnostics.drag_coefficient - cd).abs() > 0.1, "eq 44 is in its crisis here");
    only_changed(&eq44.diagnostics.heat, &ns.diagnostics.heat, &[]);
}

#[test]
fn study_multipliers_scale_only_their_own_term() {
    // TermScales of the ascent-physics study: external_convection multiplies Q_ext (eq 21) alone;
    // virtual_mass multiplies C_vir of eq 43, so with 0 the acceleration is (L − D)/(m_gross + m_g).
    let mut s = Scenario::embedded_default().setup.initial;
    s.altitude_m = 1000.0;
    s.vertical_speed_m_s = 5.0;
    s.film_temperature_k = 280.0;
    let with = |f: fn(&mut crate::sim::setup::TermScales)| {
        let mut sc = Scenario::embedded_default();
        f(&mut sc.setup.scales);
        evaluate(&sc.setup, 0.0, &s, &SLACK)
    };
    let base = with(|_| {});
    let ext = with(|k| k.external_convection = 2.0);
    assert!(base.diagnostics.heat.external_convection_w.abs() > 1.0);
    only_changed(&base.diagnostics.heat, &ext.diagnostics.heat, &[(6, 2.0)]);
    let no_vm = with(|k| k.virtual_mass = 0.0);
    let sys = Scenario::embedded_default().setup.system;
    let d = &base.diagnostics;
    let m = sys.film_mass_kg + sys.payload_mass_kg + s.ballast_mass_kg + s.helium_mass_kg;
    let m_virt = m + 0.5 * d.ambient.air.density_kg_m3 * d.gas.volume_m3;
    // Same net force L − D in both: m_virt a = m a_0.
    assert!((no_vm.rates.vertical_speed_m_s * m - base.rates.vertical_speed_m_s * m_virt).abs() < 1e-6);
    assert!(no_vm.rates.vertical_speed_m_s > base.rates.vertical_speed_m_s);
}

#[test]
fn the_bexus32_film_is_pe01_from_its_published_law() {
    // Balloon Learning Environment, env/balloon/thermal.py: PE01 reflectivity 0.0291, solar
    // absorptivity 0.01435, IR absorptivity 0.04587 + 0.000232 (T − 210 K). The scenario takes the IR
    // absorptivity at a 250 K Earth black body and the emissivity at a 220 K film; τ = 1 − α − r.
    let sc = Scenario::from_path("scenarios/bexus32.json").unwrap();
    let o = &sc.to_file().balloon.optics;
    let ir = |t: f64| 0.04587 + 0.000232 * (t - 210.0);
    assert!((o.solar_absorptivity - 0.01435).abs() < 1e-12);
    assert!((o.solar_transmissivity - (1.0 - 0.01435 - 0.0291)).abs() < 1e-12);
    assert!((o.ir_absorptivity - ir(250.0)).abs() < 1e-12);
    assert!((o.ir_transmissivity - (1.0 - ir(250.0) - 0.0291)).abs() < 1e-12);
    assert!((o.ir_emissivity - ir(220.0)).abs() < 1e-12);
    assert_eq!(sc.setup.system.form.drag_law, DragLaw::NaturalShape);
}

#[test]
fn sphere_drag_scales_only_the_drag_force() {
    // 1 km up, climbing at 5 m/s, launch state otherwise. The free lift L is the same in both forms,
    // and m_virt dv/dt = L − D, so D = L − m_virt a with m_virt = m_gross + m_g + 0.5 ρ_air V (eq 43).
    // D_sphere / D_top must be the area ratio 0.804804 (hand value above); the heat terms are
    // untouched.
    let mut s = Scenario::embedded_default().setup.initial;
    s.altitude_m = 1000.0;
    s.vertical_speed_m_s = 5.0;
    let top = eval(ModelForm::default(), 0.0, &s);
    let sph = eval(ModelForm { drag_area: DragArea::Sphere, ..ModelForm::default() }, 0.0, &s);
    let sys = Scenario::embedded_default().setup.system;
    let d = &top.diagnostics;
    let m_virt = sys.film_mass_kg
        + sys.payload_mass_kg
        + s.ballast_mass_kg
        + s.helium_mass_kg
        + 0.5 * d.ambient.air.density_kg_m3 * d.gas.volume_m3;
    let drag = |e: &Evaluation| e.diagnostics.free_lift_n - m_virt * e.rates.vertical_speed_m_s;
    assert_eq!(top.diagnostics.free_lift_n, sph.diagnostics.free_lift_n);
    assert!(drag(&top) > 1000.0);
    assert!((drag(&sph) / drag(&top) - 0.804_803_565).abs() < 1e-8, "{}", drag(&sph) / drag(&top));
    only_changed(&top.diagnostics.heat, &sph.diagnostics.heat, &[]);
}

#[test]
fn wall_gain_options_remove_the_factor_from_exactly_their_terms() {
    // Table 1 optics, by hand: solar r = 1 − 0.33 − 0.65 = 0.02, r_eff = 0.02/0.98 = 0.0204082,
    // F = 1 + 0.65 · 1.0204082 = 1.6632653; IR r = 1 − 0.75 − 0.20 = 0.05, r_eff = 0.05/0.95 =
    // 0.0526316, F_IR = 1 + 0.20 · 1.0526316 = 1.2105263.
    let (f, f_ir) = (1.663_265_306_1, 1.210_526_315_8);
    let optics = Scenario::embedded_default().setup.system.optics;
    let gains = |w| ModelForm { wall_gain: w, ..ModelForm::default() }.wall_gains(&optics);
    let (a, b) = gains(WallGain::All);
    assert!((a - f).abs() < 1e-9 && (b - f_ir).abs() < 1e-9);
    assert_eq!(gains(WallGain::IrOnly).0, 1.0);
    assert!((gains(WallGain::IrOnly).1 - f_ir).abs() < 1e-9);
    assert_eq!(gains(WallGain::Off), (1.0, 1.0));

    // In the model at the noon float: `ir_only` divides the direct, albedo and diffuse terms by F,
    // `off` also the Earth and sky IR terms by F_IR; emission (its own bracket) and convection stay.
    let (t, s) = noon_float();
    let base = eval(ModelForm::default(), t, &s);
    assert!(base.diagnostics.ambient.radiative.sun_visible);
    let ir_only = eval(ModelForm { wall_gain: WallGain::IrOnly, ..ModelForm::default() }, t, &s);
    let off = eval(ModelForm { wall_gain: WallGain::Off, ..ModelForm::default() }, t, &s);
    let exact_f = optics.solar_factor();
    let exact_fir = optics.ir_factor();
    only_changed(
        &base.diagnostics.heat,
        &ir_only.diagnostics.heat,
        &[(0, 1.0 / exact_f), (1, 1.0 / exact_f), (2, 1.0 / exact_f)],
    );
    only_changed(
        &base.diagnostics.heat,
        &off.diagnostics.heat,
        &[(0, 1.0 / exact_f), (1, 1.0 / exact_f), (2, 1.0 / exact_f), (3, 1.0 / exact_fir), (4, 1.0 / exact_fir)],
    );
}

#[test]
fn albedo_on_the_projected_area() {
    // Eq 15 on A_proj instead of A_surf: for a full balloon (V = V_d), by eqs 33–36,
    // A_proj/A_surf = (π/4 · 1.383² / 4.94) (0.9125 + 0.0875 cos(π − 2h)) = 0.3040936 (…), h the
    // solar elevation at the test state. Only the albedo term changes.
    let (t, s) = noon_float();
    let base = eval(ModelForm::default(), t, &s);
    let proj = eval(ModelForm { albedo_area: AlbedoArea::Projected, ..ModelForm::default() }, t, &s);
    assert_eq!(base.diagnostics.gas.volume_m3, 44_930.5, "the test state must be full");
    let h = base.diagnostics.ambient.radiative.solar_elevation_rad();
    assert!(h.to_degrees() > 50.0, "noon sun at 39° N in August: h = {}°", h.to_degrees());
    let ratio = 0.304_093_608_856_376_9 * (0.9125 + 0.0875 * (PI - 2.0 * h).cos());
    only_changed(&base.diagnostics.heat, &proj.diagnostics.heat, &[(1, ratio)]);
}

#[test]
fn swinbank_sky_constant_scales_only_the_sky_term() {
    // T_sky = c T_air^1.5 enters eq 18 as T_sky⁴: (0.0552/0.052)⁴ = 1.0615385⁴ = 1.2698223.
    assert_eq!(SkyConstant::Paper.coefficient(), 0.052);
    assert_eq!(SkyConstant::Swinbank.coefficient(), 0.0552);
    let (t, s) = noon_float();
    let base = eval(ModelForm::default(), t, &s);
    let sw = eval(ModelForm { sky_constant: SkyConstant::Swinbank, ..ModelForm::default() }, t, &s);
    only_changed(&base.diagnostics.heat, &sw.diagnostics.heat, &[(4, 1.269_822_261_125_310_7)]);
}

#[test]
fn surface_convection_uses_a_surf_for_both_convection_terms() {
    // At an eighth of the design volume, by eqs 36–38 (with the repair of eq 37): L/L_d = 1/2,
    // A_surf = 4.94 (V_d/8)^(2/3) = 4.94 V_d^(2/3)/4, A_surf1 = 4.94 V_d^(2/3)(1 − cos(π/2))/2
    // = 2 A_surf, so A_eff = 0.65 A_surf + 0.35 · 2 A_surf = 1.35 A_surf.
    let design = Size::of(44_930.5);
    let eighth = Size::of(44_930.5 / 8.0);
    let surface = ModelForm { convection_area: ConvectionArea::Surface, ..ModelForm::default() };
    let a_surf = eighth.surface_area_m2();
    assert!((ModelForm::default().convection_area_m2(&eighth, &design) / a_surf - 1.35).abs() < 1e-12);
    assert_eq!(surface.convection_area_m2(&eighth, &design), a_surf);

    // In the model on a slack descent (10 km, −5 m/s, 443.4 kg helium at 230 K: V ≈ 8 000 m³):
    // both convection terms grow by A_surf/A_eff = 1/(0.65 + 0.35 (V_d/V)^(2/3)(1 − cos(π (V/V_d)^(1/3)))/2),
    // the radiation terms stay.
    let mut s = Scenario::embedded_default().setup.initial;
    s.altitude_m = 10_000.0;
    s.vertical_speed_m_s = -5.0;
    s.film_temperature_k = 225.0;
    s.gas_temperature_k = 230.0;
    s.helium_mass_kg = 443.4;
    let base = eval(ModelForm::default(), 0.0, &s);
    let surf = eval(surface, 0.0, &s);
    let x = base.diagnostics.gas.volume_m3 / 44_930.5;
    assert!(x < 0.5, "slack test state: V/V_d = {x}");
    let ratio = 1.0 / (0.65 + 0.35 * x.powf(-2.0 / 3.0) * (1.0 - (PI * x.cbrt()).cos()) / 2.0);
    let changed = [(6, ratio), (7, ratio)];
    only_changed(&base.diagnostics.heat, &surf.diagnostics.heat, &changed);
}

#[test]
fn a_full_balloon_convects_on_a_surf_in_both_forms() {
    // A_eff = A_surf when full (the eq 37 repair), so the option cannot matter at float.
    let (t, s) = noon_float();
    let base = eval(ModelForm::default(), t, &s);
    let surf = eval(ModelForm { convection_area: ConvectionArea::Surface, ..ModelForm::default() }, t, &s);
    let (a, b) = (terms(&base.diagnostics.heat), terms(&surf.diagnostics.heat));
    for k in 6..8 {
        assert!((a[k] - b[k]).abs() <= 1e-9 * a[k].abs(), "{} vs {}", a[k], b[k]);
    }
}

#[test]
fn scenario_model_field_defaults_and_errors() {
    let base: serde_json::Value = serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap();
    let with = |model: serde_json::Value| {
        let mut v = base.clone();
        v["model"] = model;
        Scenario::from_json_at(&v.to_string(), std::path::Path::new("test.json"))
    };
    // Left out, empty, or every default written out: the same flight problem as today.
    let none = Scenario::embedded_default();
    assert_eq!(none.setup.system.form, ModelForm::default());
    assert_eq!(with(serde_json::json!({})).unwrap().setup, none.setup);
    let all_defaults = serde_json::json!({"drag_area": "top", "wall_gain": "all", "convection_area": "effective", "albedo_area": "surface", "sky_constant": "paper"});
    assert_eq!(with(all_defaults).unwrap().setup, none.setup);
    // A default form is not written back (plan's scenario.json stays as it was).
    assert!(serde_json::to_value(none.to_file()).unwrap().get("model").is_none());
    // Every option reaches the balloon system.
    let every = with(serde_json::json!({"drag_area": "sphere", "wall_gain": "off", "convection_area": "surface", "albedo_area": "projected", "sky_constant": "swinbank"})).unwrap();
    assert_eq!(
        every.setup.system.form,
        ModelForm {
            drag_area: DragArea::Sphere,
            wall_gain: WallGain::Off,
            convection_area: ConvectionArea::Surface,
            albedo_area: AlbedoArea::Projected,
            sky_constant: SkyConstant::Swinbank,
            drag_law: DragLaw::Eq44,
        }
    );
    assert_eq!(serde_json::to_value(every.to_file()).unwrap()["model"]["wall_gain"], "off");
    let ns = with(serde_json::json!({"drag_law": "natural_shape"})).unwrap();
    assert_eq!(ns.setup.system.form.drag_law, DragLaw::NaturalShape);
    let e = with(serde_json::json!({"drag_law": "sphere"})).unwrap_err();
    assert!(matches!(e, crate::ZpbError::Json { what: "scenario", .. }), "{e}");
    let e = e.chain();
    assert!(e.contains(r#"model.drag_law: "sphere" is not one of "eq44", "natural_shape""#), "{e}");
    // Bad input: unknown value (the message lists the allowed ones), unknown field, wrong type.
    // (serde's errors: a `Json` error whose cause is serde's message, in the words of the typed
    // `UnknownChoice`; serde keeps no variant to match.)
    let json_error = |model: serde_json::Value| {
        let e = with(model).unwrap_err();
        assert!(matches!(&e, crate::ZpbError::Json { path, what: "scenario", .. } if path == "test.json"), "{e}");
        e.chain()
    };
    let e = json_error(serde_json::json!({"drag_area": "cube"}));
    assert!(e.contains(r#"model.drag_area: "cube" is not one of "top", "sphere""#), "{e}");
    let e = json_error(serde_json::json!({"wall_gain": "solar_only"}));
    assert!(e.contains("model.wall_gain") && e.contains(r#""all", "ir_only", "off""#), "{e}");
    let e = json_error(serde_json::json!({"drag": "sphere"}));
    assert!(e.contains("unknown field `drag`"), "{e}");
    let e = json_error(serde_json::json!({"sky_constant": 0.0552}));
    assert!(e.contains("0.0552") && e.contains("expected a string"), "{e}");
}

#[test]
fn shipped_variant_files_are_the_baseline_with_one_choice_changed() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/variants");
    let base = Scenario::embedded_default();
    let strip = |sc: &Scenario| {
        let mut f = sc.to_file();
        f.name.clear();
        f.description = None;
        f.model = ModelForm::default();
        f
    };
    for (name, form) in ModelForm::single_changes() {
        let sc = Scenario::from_path(format!("{dir}/{name}.json")).unwrap();
        assert_eq!(sc.setup.system.form, form, "{name}");
        assert_eq!(strip(&sc), strip(&base), "{name} changes more than its model form");
    }
    let best = Scenario::from_path(format!("{dir}/best-match.json")).unwrap();
    assert_eq!(strip(&best), strip(&base));
    assert!(!best.setup.system.form.is_default());
}

#[test]
fn float_statics_match_a_hand_computation() {
    // USSA-1976 at 20 km (tests/data/reference/ussa1976.csv): T = 216.65 K, P = 5529.30 Pa,
    // ρ = 0.0889099 kg/m³, g = 9.74523 m/s². Table 1 balloon with its ballast: m_gross = 487 + 2930.87
    // = 3417.87 kg. By hand: m_g = ρ V_d − m_gross = 0.0889099 · 44 930.5 − 3417.87 = 576.896 kg;
    // ρ_g = 0.0128397; ΔP = 0.517 g (ρ − ρ_g) V_d^(1/3) = 0.517 · 9.74523 · 0.0760702 · 35.55061 =
    // 13.625 Pa; T_g = (P + ΔP) V_d / (m_g R_He) = 5542.93 · 44 930.5 / (576.896 · 2077.1) = 207.838 K.
    let air = |_z: f64| {
        (
            AirState {
                temperature_k: 216.65,
                pressure_pa: 5529.30,
                density_kg_m3: 0.0889099,
                pressure_gradient_pa_m: -0.0889099 * 9.74523,
            },
            9.74523,
        )
    };
    let st = FloatStatics { design_volume_m3: 44_930.5, gross_mass_kg: 3417.87, air: &air };
    let f = st.at_altitude(20_000.0).unwrap();
    assert!((f.helium_kg - 576.896).abs() < 1e-3, "{f:?}");
    assert!((f.gas_temperature_k - 207.838).abs() < 1e-3, "{f:?}");
    assert!((f.superheat_k() - (207.838 - 216.65)).abs() < 1e-3);
    // Too heavy for the air: no float state, not a NaN.
    assert!(FloatStatics { design_volume_m3: 44_930.5, gross_mass_kg: 5000.0, air: &air }.at_altitude(0.0).is_none());

    // In the real atmosphere the three entry points agree with one another (round trip).
    let sc = Scenario::embedded_default();
    let env = &sc.setup.environment;
    let real = |z: f64| (env.air(0.0, 0.68, 1.83, z), crate::environment::earth::gravity_m_s2(0.68, z));
    let st = FloatStatics { design_volume_m3: 44_930.5, gross_mass_kg: 3417.87, air: &real };
    let at = st.at_altitude(20_500.0).unwrap();
    let by_helium = st.with_helium(at.helium_kg).unwrap();
    let by_heat = st.with_superheat(at.superheat_k()).unwrap();
    assert!((by_helium.altitude_m - 20_500.0).abs() < 0.01 && (by_heat.altitude_m - 20_500.0).abs() < 0.01);
}

#[test]
fn mismatch_is_the_sum_of_squared_relative_differences() {
    // A summary holding exactly the paper's seven numbers scores 0; moving the maximum altitude 10 %
    // above the paper adds 0.1² = 0.01, and the landing speed 20 % below adds 0.2² = 0.04. Leaving
    // out the superheat ignores a superheat of twice the paper's (which alone adds 1.0).
    use crate::paper::baseline as p;
    use crate::reproduce::variants::mismatch;
    let (_, mut s) = crate::fly(&Scenario::embedded_default(), &crate::Strategy::None {}).unwrap();
    s.max_ascent_speed_m_s = p::PEAK_ASCENT_SPEED_M_S;
    s.max_altitude_m = p::MAX_ALTITUDE_M;
    s.min_gas_minus_air_k = p::SUPERCOOLING_K;
    s.max_gas_minus_air_k = p::SUPERHEAT_K;
    s.helium_vented_kg = p::HELIUM_VENTED_KG;
    s.flight_time_s = p::FLIGHT_TIME_H * 3600.0;
    s.landing_speed_m_s = Some(p::LANDING_SPEED_M_S);
    assert!(mismatch(&s, None).abs() < 1e-24);
    s.max_altitude_m = 1.1 * p::MAX_ALTITUDE_M;
    s.landing_speed_m_s = Some(0.8 * p::LANDING_SPEED_M_S);
    assert!((mismatch(&s, None) - 0.05).abs() < 1e-12);
    s.max_gas_minus_air_k = 2.0 * p::SUPERHEAT_K;
    assert!((mismatch(&s, None) - 1.05).abs() < 1e-12);
    assert!((mismatch(&s, Some("superheat")) - 0.05).abs() < 1e-12);
    // A flight that did not land cannot be the best match.
    s.landing_speed_m_s = None;
    assert_eq!(mismatch(&s, None), f64::INFINITY);
}

#[test]
fn shipped_best_match_is_the_best_combination_with_one_thread_and_two() {
    // The 48 combinations flown now (about 1 s): the same numbers with 1 and 2 threads, and the shipped
    // scenarios/variants/best-match.json holds the least-mismatch combination.
    use crate::reproduce::variants::{best_by, fly_all};
    let sc = Scenario::embedded_default();
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| fly_all(&sc)).unwrap();
    let two = pool(2).install(|| fly_all(&sc)).unwrap();
    assert_eq!(one.len(), 48);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!((a.form, &a.summary), (b.form, &b.summary));
    }
    let best = best_by(&one, |r| r.mismatch);
    let shipped =
        Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/variants/best-match.json")).unwrap();
    assert_eq!(shipped.setup.system.form, best.form, "update scenarios/variants/best-match.json");
    // The default form's run is today's baseline flight.
    let (_, default) = crate::fly(&sc, &crate::Strategy::None {}).unwrap();
    assert_eq!(one[0].summary, default);
}

/// `zpb simulate --json` of the embedded baseline at commit 5cd431f, before the model variants were
/// added (release build, saved before the change).
const BASELINE_BEFORE_VARIANTS: &str = r#"{"outcome":"landed","message":"landed after 16.70 h","launch_free_lift_kg":466.3956606600283,"flight_time_s":60106.016362842274,"float_reached_s":3296.5808750073475,"float_altitude_m":20059.396142575777,"max_altitude_m":20291.7263734823,"max_ascent_speed_m_s":8.141330517260943,"landing_speed_m_s":11.525337065295398,"helium_initial_kg":626.5,"helium_vented_kg":231.6838207219655,"helium_valved_kg":0.0,"helium_final_kg":394.8161792780345,"ballast_dropped_kg":0.0,"ballast_final_kg":1500.0,"min_gas_minus_air_K":-18.822767690878408,"max_gas_minus_air_K":73.32921595505556,"ascent_time_s":3296.5808750073475,"descent_time_s":5635.077940783878,"landing_lat_deg":38.91110089958541,"landing_lon_deg":102.4487759903926,"final_lat_deg":38.91110089958541,"final_lon_deg":102.4487759903926,"final_altitude_m":-3.299049922134145e-11,"range_km":221.354400083686,"azimuth_deg":268.24720375681176,"max_distance_km":267.5546173289368}"#;

#[test]
fn the_default_form_reproduces_the_baseline_from_before_the_variants() {
    // The model variants alone must never change the default flight. Since that line was saved, the
    // performance work of issue 11 changed the arithmetic on purpose (transport properties tabulated to
    // 1.3e-8, one cube root per gas solve with Newton updates to 1e-12), so the comparison is no longer
    // bit for bit but within a small fraction of the convergence study's resolution
    // (examples/convergence.rs: the landing moves 58 m when every tolerance is tightened tenfold).
    let (_, s) = crate::fly(&Scenario::embedded_default(), &crate::Strategy::None {}).unwrap();
    let then: serde_json::Value = serde_json::from_str(BASELINE_BEFORE_VARIANTS).unwrap();
    let now = serde_json::to_value(&s).unwrap();
    let close = |field: &str, tol: f64| {
        let (a, b) = (then[field].as_f64().unwrap(), now[field].as_f64().unwrap());
        assert!((a - b).abs() <= tol, "{field}: then {a}, now {b} (allowed {tol})");
    };
    assert_eq!(then["outcome"], now["outcome"]);
    // Allowed: 2 m on the ground (3 % of the 58 m), 1e-4 m/s, 1 g of helium, 1 cm, 1 mK, 1 s.
    close("range_km", 2e-3);
    close("landing_lat_deg", 2e-5);
    close("landing_lon_deg", 2e-5);
    close("landing_speed_m_s", 1e-4);
    close("helium_vented_kg", 1e-3);
    close("max_altitude_m", 0.01);
    close("max_gas_minus_air_K", 1e-3);
    close("flight_time_s", 1.0);
}

#[test]
fn every_model_form_round_trips_through_json() {
    // The names written (serde's snake_case) and the names read (the choice tables) must agree.
    for form in ModelForm::all() {
        let text = serde_json::to_string(&form).unwrap();
        assert_eq!(serde_json::from_str::<ModelForm>(&text).unwrap(), form, "{text}");
    }
    assert_eq!(ModelForm::all().len(), 2 * 3 * 2 * 2 * 2);
    assert_eq!(ModelForm::all()[0], ModelForm::default());
}
