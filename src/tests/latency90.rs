//! The failure issue 21 reports, and its cure: at 90 s latency (noise 0.5 m/s, 20 s samples, 5 %
//! dropouts) the PI law of the 30 s robust missions collapses (an independent 1000-run measurement
//! in the issue: P(success) 0.22–0.25), while the predictive law of `mission-a-latency90.json`, as
//! written, holds.

use crate::analysis::montecarlo;
use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
use crate::progress::Quiet;

/// Runs and seed of this check: a seed neither the planner's samples (1000) nor the validation (11)
/// use.
const RUNS: usize = 40;
const SEED: u64 = 7;

fn success(m: &Mission, s: &Strategy) -> f64 {
    let r = montecarlo::run(m, s, m.dispersions(), RUNS, SEED, &Quiet).unwrap();
    r.chance.expect("a robust mission's Monte Carlo judges its chance requirements").success_probability
}

#[test]
fn the_pi_law_fails_at_90_s_latency_where_the_predictive_law_holds() {
    let m = Mission::from_path("strategies/mission-a-latency90.json").unwrap();
    let new = m.robust.as_ref().unwrap().controller.clone();
    let old = Mission::from_path("strategies/mission-a-robust.json").unwrap();
    let mut pi = old.robust.as_ref().unwrap().controller.clone();
    assert!(pi.law.predictive.is_none() && new.law.predictive.is_some());
    // The PI law on the latency-90 telemetry, its own low-pass filter kept.
    let t = new.sensing;
    pi.sensing.sample_period_s = t.sample_period_s;
    pi.sensing.altitude_noise_m = t.altitude_noise_m;
    pi.sensing.vertical_speed_noise_m_s = t.vertical_speed_noise_m_s;
    pi.sensing.latency_s = t.latency_s;
    pi.sensing.dropout_probability = t.dropout_probability;
    assert_eq!((t.latency_s, t.vertical_speed_noise_m_s, t.dropout_probability), (90.0, 0.5, 0.05));

    let p_old = success(&m, &Strategy::ClosedLoop(pi));
    let p_new = success(&m, &Strategy::ClosedLoop(new));
    assert!(p_old <= 0.6, "the PI law should collapse at 90 s latency: P(success) {p_old}");
    assert!(p_new >= 0.95, "the predictive law should hold at 90 s latency: P(success) {p_new}");
}
