//! Timing of the baseline flight, shared by `zpb bench` and `cargo bench`.

use crate::sim::flight::{simulate, SimOptions};
use crate::{Scenario, Strategy, ZpbError};
use std::time::Instant;

/// Result of timing repeated baseline flights.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct BenchReport {
    pub runs: usize,
    pub mean_ms: f64,
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    pub flight_time_h: f64,
    pub rhs_evaluations: usize,
    pub accepted_steps: usize,
}

/// Flies the embedded paper baseline `runs` times (after one warm-up) on this thread.
///
/// ```
/// let r = zpb::bench::time_baseline(1)?;
/// assert!(r.median_ms > 0.0 && r.accepted_steps > 100);
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn time_baseline(runs: usize) -> Result<BenchReport, ZpbError> {
    time_scenario(&Scenario::embedded_default(), runs)
}

/// Flies `scenario` uncontrolled `runs` times (after one warm-up) on this thread.
pub fn time_scenario(scenario: &Scenario, runs: usize) -> Result<BenchReport, ZpbError> {
    let strategy = Strategy::None {};
    let opts = SimOptions::default();
    let warm = simulate(&scenario.setup, &strategy, &opts)?;
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs.max(1) {
        let t0 = Instant::now();
        let f = simulate(&scenario.setup, &strategy, &opts)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(f);
    }
    let n = times.len() as f64;
    Ok(BenchReport {
        runs: times.len(),
        mean_ms: times.iter().sum::<f64>() / n,
        median_ms: median(&times),
        min_ms: times.iter().copied().fold(f64::MAX, f64::min),
        max_ms: times.iter().copied().fold(f64::MIN, f64::max),
        flight_time_h: warm.final_time_s / 3600.0,
        rhs_evaluations: warm.rhs_evaluations,
        accepted_steps: warm.accepted_steps,
    })
}

/// Runs `work` `runs` times (at least once) and returns the median wall time, s, and the last result;
/// the first error stops it.
pub fn median_time<T, E>(runs: usize, mut work: impl FnMut() -> Result<T, E>) -> Result<(f64, T), E> {
    let mut times: Vec<f64> = Vec::with_capacity(runs.max(1));
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t0 = Instant::now();
        last = Some(work()?);
        times.push(t0.elapsed().as_secs_f64());
    }
    Ok((median(&times), last.expect("at least one run")))
}

/// The middle value (the upper of the two middle ones for an even count); NaN for none.
pub fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN)
}
