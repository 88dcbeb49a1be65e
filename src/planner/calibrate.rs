//! One-time calibration of the apex valve on Mission A (docs/MODEL.md §9): the paper gives two valves but no
//! size; with c = 0.6 fixed, find the diameter for which the softest-landing ballast rate of Mission A
//! (30 min float, drop at 10 km) is the paper's 1.023 kg/s. Missions B–D are then predictions.

use crate::config::scenario::Scenario;
use crate::error::ZpbError;
use crate::paper::PaperMission;
use crate::planner::ballast_rate::softest_rate;
use serde::{Deserialize, Serialize};

/// The case the valve is calibrated on: the paper's Mission A.
pub const CALIBRATION_MISSION: PaperMission = PaperMission::A;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ValveCalibration {
    pub valve_count: u32,
    pub discharge_coefficient: f64,
    pub diameter_m: f64,
    /// The softest-landing rate with that diameter, kg/s.
    pub rate_kg_s: f64,
    pub target_rate_kg_s: f64,
    pub bisection_steps: usize,
}

fn with_diameter(scenario: &Scenario, diameter_m: f64) -> Result<Scenario, ZpbError> {
    scenario.with_valve_diameter(diameter_m)
}

/// Bisects the valve diameter in [lo_m, hi_m] (the softest rate grows with the diameter: a larger
/// valve lets out more helium, so the balloon falls faster at the drop altitude) until the rate is
/// within 2e-4 kg/s of the target or the diameter within 1e-5 m.
///
/// ```
/// // The calibration of the embedded scenario (MODEL.md §9), in a narrow bracket around its answer.
/// let c = zpb::calibrate_valve(&zpb::Scenario::embedded_default(), 1.023, 10_000.0, 1800.0, (0.3365, 0.3385))?;
/// assert!((c.rate_kg_s - 1.023).abs() < 2e-4 && (c.diameter_m - 0.3374).abs() < 1e-3);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn valve_diameter_for_rate(
    scenario: &Scenario,
    target_rate_kg_s: f64,
    drop_altitude_m: f64,
    float_s: f64,
    (mut lo_m, mut hi_m): (f64, f64),
) -> Result<ValveCalibration, ZpbError> {
    let rate_at = |d: f64| -> Result<f64, ZpbError> {
        Ok(softest_rate(&with_diameter(scenario, d)?, drop_altitude_m, float_s)?.rate_kg_s)
    };
    let r_lo = rate_at(lo_m)?;
    // A valve too large empties the balloon before the drop altitude (no drop at all): shrink the upper
    // end of the bracket toward the lower until the drop happens.
    let mut r_hi = rate_at(hi_m);
    let mut shrinks = 0;
    while let Err(ZpbError::Invalid { .. }) = r_hi {
        if shrinks == 30 {
            break;
        }
        hi_m = lo_m + 0.5 * (hi_m - lo_m);
        r_hi = rate_at(hi_m);
        shrinks += 1;
    }
    let r_hi = r_hi?;
    if !(r_lo <= target_rate_kg_s && target_rate_kg_s <= r_hi) {
        return Err(ZpbError::Invalid {
            path: "valve calibration".into(),
            field: "target_rate_kg_s".into(),
            value: format!("{target_rate_kg_s}"),
            rule: format!("not reachable with valve diameters {lo_m}–{hi_m} m (rates {r_lo:.4}–{r_hi:.4} kg/s)"),
        });
    }
    let mut steps = 0;
    let (mut d, mut r) = (0.5 * (lo_m + hi_m), f64::NAN);
    while steps < 60 {
        d = 0.5 * (lo_m + hi_m);
        r = rate_at(d)?;
        steps += 1;
        if (r - target_rate_kg_s).abs() < 2e-4 || hi_m - lo_m < 1e-5 {
            break;
        }
        if r < target_rate_kg_s {
            lo_m = d;
        } else {
            hi_m = d;
        }
    }
    Ok(ValveCalibration {
        valve_count: scenario.setup.system.valve_count,
        discharge_coefficient: scenario.setup.system.valve_coefficient,
        diameter_m: d,
        rate_kg_s: r,
        target_rate_kg_s,
        bisection_steps: steps,
    })
}
