//! The real-flight validation (BEXUS 32, results/validation/bexus32) and the paper form kept as it
//! was: the numbers in results/ are what `zpb reproduce` computes now, never typed (moved from
//! tests/validation.rs when `reproduce::validation` became private).

use crate::reproduce::validation::{
    run_cases, scenario, TARGET_BAND_RMS_M_S, TARGET_FLOAT_ALTITUDE_M, TARGET_TIME_TO_FLOAT_REL,
};
use crate::{fly, Scenario, Strategy};

fn committed(path: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_paper_form_is_bit_for_bit_the_committed_baseline() {
    // results/baseline/summary.json was written by `zpb reproduce` before the natural-shape law and
    // the term multipliers existed; the paper's baseline must still give every number exactly.
    let (_, summary) = fly(&Scenario::embedded_default(), &Strategy::None {}).unwrap();
    let now = serde_json::to_value(&summary).unwrap();
    let then = committed("results/baseline/summary.json");
    for (key, value) in then.as_object().unwrap() {
        if key != "zpb_version" && key != "inputs" {
            assert_eq!(now.get(key), Some(value), "baseline summary field `{key}` changed");
        }
    }
}

#[test]
fn the_validated_model_meets_the_targets_and_the_committed_numbers_are_this_run() {
    let runs = run_cases(Some(&["validated", "issue_eq44_top"])).unwrap();
    let validated = runs.iter().find(|r| r.key == "validated").unwrap();
    let issue = runs.iter().find(|r| r.key == "issue_eq44_top").unwrap();
    // Issue 26's targets, with only the helium and the suspended mass fitted.
    assert!(validated.band_rms_m_s() <= TARGET_BAND_RMS_M_S, "{}", validated.band_rms_m_s());
    assert!(validated.time_to_float_error().unwrap().abs() <= TARGET_TIME_TO_FLOAT_REL);
    assert!(validated.float_error_m().unwrap().abs() <= TARGET_FLOAT_ALTITUDE_M);
    // The issue's run (paper form and film) climbs far too fast: 55–80 % above 10 km, 20–30 % early.
    assert!(issue.band_rms_m_s() > 2.0 && issue.time_to_float_error().unwrap() < -0.15);
    // The shipped scenario carries the fit.
    let shipped = scenario().unwrap();
    assert!((shipped.helium_mass_kg() - validated.fit.helium_kg).abs() < 0.01);
    assert!((shipped.suspended_mass_kg() - validated.fit.suspended_kg).abs() < 0.1);
    // results/validation/bexus32/validation.json holds this run's numbers.
    let json = committed("results/validation/bexus32/validation.json");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
    assert!(close(json["fitted"][0]["value"].as_f64().unwrap(), validated.fit.helium_kg));
    assert!(close(json["fitted"][1]["value"].as_f64().unwrap(), validated.fit.suspended_kg));
    assert!(close(json["band_rms_m_s"].as_f64().unwrap(), validated.band_rms_m_s()));
    for (i, p) in json["predicted"].as_array().unwrap().iter().take(10).enumerate() {
        assert!(close(p["predicted"].as_f64().unwrap(), validated.fit.observed.bands_m_s[i].unwrap()), "band {i}");
    }
    assert!(close(json["paper_form_with_paper_film"]["band_rms_m_s"].as_f64().unwrap(), issue.band_rms_m_s()));
}
