//! `zpb track` against synthetic truths (issue 22, item 3): a truth flight with hidden parameters
//! (helium fill, drag scale) and a wind error with east and north components, sampled at 1 Hz with
//! GPS-like noise; the fit must find the hidden parameters within its stated uncertainty, and by float
//! its landing prediction must be at least three times better than the pre-flight one. The truth's
//! parameters are independent of the fit: they are chosen here, and the truth is zpb's own flight of
//! them (what is tested is the inversion, not the physics).

use crate::analysis::track::synthetic::{miss_km, telemetry, truth, DRAG_SCALE, HELIUM_OFFSET_KG, WIND_ERROR_M_S};
use crate::analysis::track::{track, TrackOptions};

#[test]
fn at_float_the_fit_finds_the_hidden_truth_and_the_landing_error_shrinks_threefold() {
    let t = truth().unwrap();
    let float_s = t.flight.float_reached_s.expect("the truth floats");
    let tel = telemetry(&t, float_s + 60.0);
    let opts = TrackOptions { runs: 20, ..TrackOptions::default() };
    let r = track(&t.scenario, &t.strategy, &tel, &opts).unwrap();
    let rep = &r.report;
    let helium = &rep.fit.parameters[0];
    let truth_helium = t.scenario.helium_mass_kg() + HELIUM_OFFSET_KG;
    assert!(
        (helium.value - truth_helium).abs() <= 2.0 * helium.sd,
        "helium {} ± {} against the truth {truth_helium}",
        helium.value,
        helium.sd
    );
    let drag = &rep.fit.parameters[1];
    assert!((drag.value - DRAG_SCALE).abs() <= 2.0 * drag.sd, "drag {} ± {} against {DRAG_SCALE}", drag.value, drag.sd);
    // Every observed band's wind correction within 2σ of the truth's error, both components.
    let observed: Vec<_> = rep.fit.wind_bands.iter().filter(|b| b.observed).collect();
    assert!(observed.len() >= 8, "{} bands observed", observed.len());
    for b in &observed {
        assert!((b.east_m_s - WIND_ERROR_M_S.0).abs() <= 2.0 * b.east_sd_m_s + 0.2, "{b:?}");
        assert!((b.north_m_s - WIND_ERROR_M_S.1).abs() <= 2.0 * b.north_sd_m_s + 0.2, "{b:?}");
    }
    let p = &rep.prediction;
    let pre = miss_km(p.preflight_landing_lat_deg, p.preflight_landing_lon_deg, &t.flight).unwrap();
    let now = miss_km(p.landing_lat_deg, p.landing_lon_deg, &t.flight).unwrap();
    eprintln!("landing error: pre-flight {pre:.2} km, at float {now:.2} km");
    assert!(now <= pre / 3.0, "at float {now:.2} km, pre-flight {pre:.2} km");
}

#[test]
fn the_footprint_is_the_same_with_one_thread_and_many_and_the_fit_says_what_it_cannot_see() {
    let t = truth().unwrap();
    // Twenty minutes of ascent only.
    let tel = telemetry(&t, 1200.0);
    let opts = TrackOptions { runs: 16, seed: 7, ..TrackOptions::default() };
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let a = one.install(|| track(&t.scenario, &t.strategy, &tel, &opts)).unwrap();
    let b = track(&t.scenario, &t.strategy, &tel, &opts).unwrap();
    assert_eq!(a.report.footprint, b.report.footprint);
    assert!(a.report.footprint.landed > 0);
    // The film's absorptivity is not seen by 20 minutes of ascent: held at its prior, with its σ, and
    // a note says so.
    let alpha = &a.report.fit.parameters[2];
    assert!(!alpha.identified);
    assert_eq!((alpha.value, alpha.sd), (alpha.prior, alpha.prior_sd));
    assert!(a
        .report
        .warnings
        .iter()
        .any(|w| w.code == crate::warning::WarningCode::ParameterAtPrior && w.message.contains("solar_absorptivity")));
    // Bands above the telemetry's top are not observed.
    let top = a.report.fit.wind_bands.last().unwrap();
    assert!(a.report.fit.wind_bands.iter().any(|b| b.observed) && top.top_m <= 8000.0, "{top:?}");
}
