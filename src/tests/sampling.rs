//! Monte Carlo sampling: over many draws of `perturbed` (perturbation only, no flights), the sample
//! mean and standard deviation of each dispersed input match the configured one-sigma values.
//!
//! Tolerances are 4 standard errors of the statistic (sampling theory for n independent draws):
//! SE(mean) = σ/√n; SE(sd) ≈ σ/√(2n) for a normal variable. For the launch delay |N(0, s)| (a
//! half-normal): mean s√(2/π) = 0.797885 s, sd s√(1 − 2/π) = 0.602810 s, and from its moments
//! (E|X|³ = 2√(2/π) s³, E X⁴ = 3 s⁴) the central fourth moment is (3 − 2c² − 3c⁴) s⁴ = 0.510907 s⁴
//! with c = √(2/π), so Var(S²) ≈ (0.510907 − 0.363380²) s⁴/n = 0.378863 s⁴/n and SE(S) ≈
//! √(0.378863/n) s/(2 × 0.602810) = 0.51059 s/√n.
//! The draws are seeded (ChaCha8), so each run of the test sees the same numbers: the test is
//! deterministic, and a 4-SE band makes a false alarm on a correct sampler a 1-in-16 000 event per
//! check at the chosen seed.

use crate::analysis::montecarlo::sample::perturbed;
use crate::config::dispersions::Dispersions;
use crate::{Scenario, Strategy};

const N: usize = 4000;
const SEED: u64 = 2026;

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

/// Checks mean and sd against a normal variable's (μ, σ) within 4 standard errors.
fn check_normal(name: &str, x: &[f64], mu: f64, sigma: f64) {
    let n = x.len() as f64;
    let (m, s) = mean_sd(x);
    let se_m = sigma / n.sqrt();
    let se_s = sigma / (2.0 * n).sqrt();
    assert!((m - mu).abs() < 4.0 * se_m, "{name}: mean {m} vs {mu} (4 SE = {})", 4.0 * se_m);
    assert!((s - sigma).abs() < 4.0 * se_s, "{name}: sd {s} vs {sigma} (4 SE = {})", 4.0 * se_s);
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, sa) = mean_sd(a);
    let (mb, sb) = mean_sd(b);
    a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum::<f64>() / ((a.len() as f64 - 1.0) * sa * sb)
}

/// The Table 1 scenario with a film whose absorptivity can move freely: α = 0.30, τ = 0.50 (the bound
/// α ≤ 1 − τ = 0.5 is 10 σ away).
fn scenario() -> Scenario {
    let mut f = Scenario::embedded_default().to_file();
    f.balloon.optics.solar_absorptivity = 0.30;
    f.balloon.optics.solar_transmissivity = 0.50;
    crate::tests::scenario_from_file("<sampling test>", f).unwrap()
}

struct Draws {
    helium: Vec<f64>,
    delay: Vec<f64>,
    speed: Vec<f64>,
    rotation_deg: Vec<f64>,
    band_speed: Vec<f64>,
    band_rotation_deg: Vec<f64>,
    drag: Vec<f64>,
    absorptivity: Vec<f64>,
    transmissivity: Vec<f64>,
    emissivity: Vec<f64>,
    valve_ratio: Vec<f64>,
    ballast_ratio: Vec<f64>,
}

fn draw(sc: &Scenario, d: &Dispersions) -> Draws {
    // The paper strategy: the strategy is not perturbed; the hopper's flow factor is the plant's.
    let strategy =
        Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let t0 = sc.setup.environment.launch_time.unix_seconds();
    let c0 = sc.setup.system.valve_coefficient;
    let mut out = Draws {
        helium: vec![],
        delay: vec![],
        speed: vec![],
        rotation_deg: vec![],
        band_speed: vec![],
        band_rotation_deg: vec![],
        drag: vec![],
        absorptivity: vec![],
        transmissivity: vec![],
        emissivity: vec![],
        valve_ratio: vec![],
        ballast_ratio: vec![],
    };
    for k in 0..N as u64 {
        let (p, st) = perturbed(sc, &strategy, d, SEED, k);
        let s = &p.setup;
        out.helium.push(s.initial.helium_mass_kg);
        out.delay.push(s.environment.launch_time.unix_seconds() - t0);
        let w = s.environment.wind_perturbation.as_ref().expect("Monte Carlo sets the wind perturbation");
        out.speed.push(w.speed_scale());
        out.rotation_deg.push(w.rotation_deg());
        assert_eq!(w.bands_deg().count(), 20, "40 km in 2 km bands");
        assert_eq!(w.band_m(), d.wind_band_m);
        for (bs, br) in w.bands_deg() {
            out.band_speed.push(bs);
            out.band_rotation_deg.push(br);
        }
        out.drag.push(s.scales.drag);
        out.absorptivity.push(s.system.optics.solar_absorptivity);
        out.transmissivity.push(s.system.optics.solar_transmissivity);
        out.emissivity.push(s.system.optics.ir_emissivity);
        out.valve_ratio.push(s.system.valve_coefficient / c0);
        assert_eq!(st, strategy, "the strategy is flown as written");
        out.ballast_ratio.push(s.ballast_flow_factor);
        // Nothing else moves: the sun table follows the delayed launch, the rest is the nominal setup
        // but for the transmissivity, which keeps its share of what the film does not absorb
        // (τ/(1 − α) as the nominal film's: the reflectivity moves in proportion).
        assert_eq!(s.initial.ballast_mass_kg, sc.setup.initial.ballast_mass_kg);
        let (o, o0) = (&s.system.optics, &sc.setup.system.optics);
        let share = |a: f64, t: f64| t / (1.0 - a);
        assert!(
            o.solar_absorptivity >= 1.0
                || (share(o.solar_absorptivity, o.solar_transmissivity)
                    - share(o0.solar_absorptivity, o0.solar_transmissivity))
                .abs()
                    < 1e-12
        );
        assert_eq!((o.ir_absorptivity, o.ir_transmissivity), (o0.ir_absorptivity, o0.ir_transmissivity));
    }
    out
}

#[test]
fn every_dispersion_has_its_configured_mean_and_sigma() {
    let sc = scenario();
    let d = Dispersions::default();
    let x = draw(&sc, &d);
    let m0 = sc.setup.initial.helium_mass_kg;
    // Configured values (README "Monte Carlo dispersions", the defaults of `Dispersions`).
    check_normal("helium mass", &x.helium, m0, 3.0);
    check_normal("wind speed scale", &x.speed, 1.0, 0.10);
    check_normal("wind direction, °", &x.rotation_deg, 0.0, 10.0);
    check_normal("band wind speed scale", &x.band_speed, 1.0, 0.05);
    check_normal("band wind direction, °", &x.band_rotation_deg, 0.0, 5.0);
    check_normal("drag scale", &x.drag, 1.0, 0.05);
    check_normal("solar absorptivity", &x.absorptivity, 0.30, 0.02);
    check_normal("IR emissivity", &x.emissivity, sc.setup.system.optics.ir_emissivity, 0.02);
    check_normal("valve coefficient / nominal", &x.valve_ratio, 1.0, 0.05);
    check_normal("ballast-rate factor", &x.ballast_ratio, 1.0, 0.02);
    // Launch delay |N(0, 600 s)|: half-normal mean 600 × 0.797885 = 478.73 s (4 SE = 4 × 361.69/√4000
    // = 22.9 s) and sd 600 × 0.602810 = 361.69 s (4 SE = 4 × 0.51059 × 600/√4000 = 19.4 s); never early.
    assert!(x.delay.iter().all(|&t| t >= 0.0));
    let (m, s) = mean_sd(&x.delay);
    let n = N as f64;
    assert!((m - 478.73).abs() < 4.0 * 361.69 / n.sqrt(), "delay mean {m}");
    assert!((s - 361.69).abs() < 4.0 * 0.51059 * 600.0 / n.sqrt(), "delay sd {s}");
    // The run-level deviates are drawn independently: no pair is correlated beyond 4/√n = 0.063 (the
    // standard error of a correlation coefficient of independent variables is 1/√n).
    let cols: [(&str, &Vec<f64>); 10] = [
        ("helium", &x.helium),
        ("delay", &x.delay),
        ("speed", &x.speed),
        ("rotation", &x.rotation_deg),
        ("drag", &x.drag),
        ("absorptivity", &x.absorptivity),
        ("emissivity", &x.emissivity),
        ("valve", &x.valve_ratio),
        ("ballast", &x.ballast_ratio),
        ("band 0 speed", &x.band_speed.iter().step_by(20).copied().collect()),
    ];
    for i in 0..cols.len() {
        for j in i + 1..cols.len() {
            let r = correlation(cols[i].1, cols[j].1);
            assert!(r.abs() < 4.0 / n.sqrt(), "{} and {} correlated: r = {r}", cols[i].0, cols[j].0);
        }
    }
}

#[test]
fn configured_sigmas_scale_the_draws() {
    // Doubling every σ doubles every sample sd (the same deviates, seeded): a configured value that is
    // ignored, or a hard-coded default, shows up as a ratio other than 2.
    let sc = scenario();
    let d1 = Dispersions::default();
    let d2 = d1.scaled(2.0);
    let (a, b) = (draw(&sc, &d1), draw(&sc, &d2));
    let ratio = |x: &[f64], y: &[f64]| mean_sd(y).1 / mean_sd(x).1;
    for (name, x, y) in [
        ("helium", &a.helium, &b.helium),
        ("delay", &a.delay, &b.delay),
        ("speed", &a.speed, &b.speed),
        ("rotation", &a.rotation_deg, &b.rotation_deg),
        ("band speed", &a.band_speed, &b.band_speed),
        ("band rotation", &a.band_rotation_deg, &b.band_rotation_deg),
        ("drag", &a.drag, &b.drag),
        ("absorptivity", &a.absorptivity, &b.absorptivity),
        ("emissivity", &a.emissivity, &b.emissivity),
        ("valve", &a.valve_ratio, &b.valve_ratio),
        ("ballast", &a.ballast_ratio, &b.ballast_ratio),
    ] {
        let r = ratio(x, y);
        assert!((r - 2.0).abs() < 1e-6, "{name}: sd ratio {r}");
    }
    // And zero dispersion gives the nominal values exactly.
    let z = draw(&sc, &Dispersions::none());
    assert!(z.helium.iter().all(|&m| m == sc.setup.initial.helium_mass_kg));
    assert!(z.delay.iter().all(|&t| t == 0.0));
    assert!(z.ballast_ratio.iter().all(|&k| k == 1.0) && z.drag.iter().all(|&c| c == 1.0));
}

#[test]
fn absorptivity_dispersion_reaches_its_sigma_on_the_paper_film() {
    // The missions' own film (scenarios/paper-table1.json, α = 0.33, τ = 0.65): the configured
    // one-sigma 0.02 is what the runs see (issue 19: the draw was clamped at α ≤ 1 − τ = 0.35, 1σ
    // above, and the realised σ was 0.0173). Now only α ∈ [0, 1] bounds it, 16σ away.
    let sc = Scenario::embedded_default();
    let x = draw(&sc, &Dispersions::default());
    let at_bound = x.absorptivity.iter().filter(|&&a| !(1e-12..=1.0 - 1e-12).contains(&a)).count();
    check_normal("solar absorptivity, Table 1 film", &x.absorptivity, 0.33, 0.02);
    assert_eq!(at_bound, 0, "{at_bound} of {N} draws clamped");
}

#[test]
fn dispersed_films_stay_physical() {
    // Whatever the draw, a film cannot absorb and transmit more than it receives: α, τ and the
    // reflectivity 1 − α − τ stay in [0, 1] (the validation rule of scenario files), on the Table 1
    // film (reflectivity 0.02) and on one with none (α + τ = 1: then τ = 1 − α exactly).
    for (a, t) in [(0.33, 0.65), (0.30, 0.70), (0.90, 0.0)] {
        let mut f = Scenario::embedded_default().to_file();
        f.balloon.optics.solar_absorptivity = a;
        f.balloon.optics.solar_transmissivity = t;
        let sc = crate::tests::scenario_from_file("<film>", f).unwrap();
        let x = draw(&sc, &Dispersions::default().scaled(5.0));
        for (&a1, &t1) in x.absorptivity.iter().zip(&x.transmissivity) {
            let r = 1.0 - a1 - t1;
            assert!((0.0..=1.0).contains(&a1) && t1 >= 0.0 && r >= -1e-12, "α {a1}, τ {t1}, ρ {r}");
            assert!(a1 + t1 >= crate::config::scenario::MIN_ABSORBED_OR_TRANSMITTED - 1e-12);
        }
        assert!(x.emissivity.iter().all(|&e| e > 0.0 && e <= 1.0));
    }
}
