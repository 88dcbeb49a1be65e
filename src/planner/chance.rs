//! Probabilistic requirements: whether one dispersed run succeeds (every requirement of the mission
//! and every margin of its `robust.chance` block), and the chance report over many runs with the
//! Wilson interval of the success probability.

use crate::config::mission::{ChanceRequirements, Mission};
use crate::environment::surface::Surface;
use crate::planner::assess::{climbs_back, Assessment, RequirementKind, REASCENT_TOLERANCE_M};
use crate::sim::flight::Flight;
use serde::{Deserialize, Serialize};

/// What the chance requirements need from one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunJudgement {
    /// Every requirement and every margin met.
    pub success: bool,
    /// Climbed back after the ballast drop, or never landed (the one re-ascent definition,
    /// [`climbs_back`]).
    pub reascent: bool,
    pub touchdown_ok: bool,
    pub airspace_ok: bool,
    pub reserve_ok: bool,
    pub time_ok: bool,
    /// Landed in water (sea or lake).
    #[serde(default)]
    pub water: bool,
}

/// Judges a run: with `chance` the margins are added to the mission's requirements, without it
/// success is the mission's own feasibility.
pub fn judge(mission: &Mission, flight: &Flight, a: &Assessment) -> RunJudgement {
    let reascent = climbs_back(flight);
    let r = &mission.requirements;
    let clearance = a.requirement(RequirementKind::AirspaceClearanceKm).value;
    let landed = a.requirement(RequirementKind::Landed).satisfied;
    let ballast_left = r.ballast_kg - a.ballast_used_kg;
    let water = a.summary.landing_surface == Some(Surface::Water);
    match mission.robust.as_ref().map(|rb| rb.chance) {
        None => RunJudgement {
            success: a.feasible,
            reascent,
            touchdown_ok: a.requirement(RequirementKind::MaxLandingSpeedMS).satisfied,
            airspace_ok: clearance >= 0.0,
            reserve_ok: a.requirement(RequirementKind::BallastLeftUntilTouchdownS).satisfied,
            time_ok: a.requirement(RequirementKind::MaxFlightTimeS).satisfied,
            water,
        },
        Some(c) => {
            let touchdown_ok = landed && a.landing_speed_m_s <= c.touchdown_speed_m_s.value;
            let airspace_ok = clearance >= c.airspace_margin_km.value;
            let reserve_ok = ballast_left >= c.ballast_reserve_kg.value;
            let time_ok = flight.final_time_s <= r.max_flight_time_s - c.flight_time_margin_s.value;
            RunJudgement {
                success: a.feasible && touchdown_ok && airspace_ok && reserve_ok && time_ok,
                reascent,
                touchdown_ok,
                airspace_ok,
                reserve_ok,
                time_ok,
                water,
            }
        }
    }
}

/// One probabilistic requirement over the runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ChanceResult {
    pub name: String,
    /// The limit or margin it is judged at.
    pub value: f64,
    /// Fraction of runs in which it held (for `reascent`: in which the balloon climbed back).
    pub probability: f64,
    /// The fraction required (for `reascent`: the largest allowed).
    pub required: f64,
    pub satisfied: bool,
}

impl ChanceResult {
    /// Whether `required` is the largest probability allowed (re-ascent, water landing) rather than
    /// the smallest.
    pub fn is_upper_bound(&self) -> bool {
        matches!(self.name.as_str(), "reascent" | "water_landing")
    }
}

/// Wilson score interval of a binomial proportion at 95 % (z = 1.959964).
pub fn wilson95(successes: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_964;
    let (nf, p) = (n as f64, successes as f64 / n as f64);
    let denom = 1.0 + z * z / nf;
    let centre = (p + z * z / (2.0 * nf)) / denom;
    let half = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// The standard normal quantile Φ⁻¹(p) for 0 < p < 1: P. J. Acklam's rational approximation
/// (relative error below 1.15e-9), used for the tolerance factors below.
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] =
        [7.784_695_709_041_462e-3, 3.224_671_290_700_398e-1, 2.445_134_137_142_996, 3.754_408_661_907_416];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The one-sided normal tolerance factor k for `n` samples: with confidence `confidence`, at least
/// the fraction `coverage` of the population lies above mean − k·sd of the samples. The
/// approximation of Natrella (1963) as given in the NIST/SEMATECH e-Handbook of Statistical Methods
/// §7.2.6.3: k = (z_p + √(z_p² − a b))/a with a = 1 − z_γ²/(2(n − 1)), b = z_p² − z_γ²/n. It is what
/// a margin seen on n samples must be worth, in sample standard deviations, before it may be
/// trusted on the population: the fewer the samples, the larger k.
pub fn tolerance_factor(n: usize, coverage: f64, confidence: f64) -> f64 {
    let nf = (n.max(3)) as f64;
    let (zp, zg) = (normal_quantile(coverage), normal_quantile(confidence));
    let a = 1.0 - zg * zg / (2.0 * (nf - 1.0));
    let b = zp * zp - zg * zg / nf;
    (zp + (zp * zp - a * b).max(0.0).sqrt()) / a
}

/// The zero-failure (success-run) sample count: the fewest runs n with (1 − ε)ⁿ ≤ 1 − confidence,
/// so that a plan meeting a requirement on all n runs misses it in more than the fraction ε of
/// the population with probability at most 1 − confidence. Fewer samples cannot see a miss of ε.
pub fn zero_failure_samples(allowed_miss: f64, confidence: f64) -> usize {
    let eps = allowed_miss.clamp(1e-9, 1.0 - 1e-9);
    ((1.0 - confidence).ln() / (1.0 - eps).ln()).ceil() as usize
}

/// The chance requirements over judged runs: success probability with its Wilson interval, and each
/// entry against its own probability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ChanceReport {
    pub runs: usize,
    pub success_probability: f64,
    pub ci95: [f64; 2],
    pub required_success_probability: f64,
    pub p_reascent: f64,
    pub requirements: Vec<ChanceResult>,
    /// Success and every entry met.
    pub satisfied: bool,
}

/// `requirements.max_water_probability` over judged runs: the fraction that landed in water against
/// the largest allowed.
pub fn water_result(max_water_probability: f64, runs: &[RunJudgement]) -> ChanceResult {
    let p = runs.iter().filter(|r| r.water).count() as f64 / runs.len().max(1) as f64;
    ChanceResult {
        name: "water_landing".into(),
        value: max_water_probability,
        probability: p,
        required: max_water_probability,
        satisfied: p <= max_water_probability,
    }
}

impl ChanceReport {
    /// With `max_water_probability` (the mission's `requirements`), its entry joins the others.
    pub(crate) fn new(c: &ChanceRequirements, max_water_probability: Option<f64>, runs: &[RunJudgement]) -> Self {
        let n = runs.len();
        let frac = |f: &dyn Fn(&RunJudgement) -> bool| runs.iter().filter(|r| f(r)).count() as f64 / n.max(1) as f64;
        let wins = runs.iter().filter(|r| r.success).count();
        let p_success = wins as f64 / n.max(1) as f64;
        let p_reascent = frac(&|r| r.reascent);
        let at_least = |name: &str, value: f64, p: f64, required: f64| ChanceResult {
            name: name.to_string(),
            value,
            probability: p,
            required,
            satisfied: p >= required,
        };
        let mut requirements = vec![
            at_least(
                "touchdown_speed_m_s",
                c.touchdown_speed_m_s.value,
                frac(&|r| r.touchdown_ok),
                c.touchdown_speed_m_s.probability,
            ),
            ChanceResult {
                name: "reascent".into(),
                // The climb after the drop that counts as re-ascent, m.
                value: REASCENT_TOLERANCE_M,
                probability: p_reascent,
                required: c.max_reascent_probability,
                satisfied: p_reascent <= c.max_reascent_probability,
            },
            at_least(
                "airspace_margin_km",
                c.airspace_margin_km.value,
                frac(&|r| r.airspace_ok),
                c.airspace_margin_km.probability,
            ),
            at_least(
                "ballast_reserve_kg",
                c.ballast_reserve_kg.value,
                frac(&|r| r.reserve_ok),
                c.ballast_reserve_kg.probability,
            ),
            at_least(
                "flight_time_margin_s",
                c.flight_time_margin_s.value,
                frac(&|r| r.time_ok),
                c.flight_time_margin_s.probability,
            ),
        ];
        requirements.extend(max_water_probability.map(|m| water_result(m, runs)));
        let satisfied = p_success >= c.success_probability && requirements.iter().all(|r| r.satisfied);
        Self {
            runs: n,
            success_probability: p_success,
            ci95: wilson95(wins, n),
            required_success_probability: c.success_probability,
            p_reascent,
            requirements,
            satisfied,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{normal_quantile, tolerance_factor, water_result, wilson95, zero_failure_samples, RunJudgement};

    #[test]
    fn wilson_interval_matches_a_hand_computation() {
        // 95 of 100, z = 1.96: centre (0.95 + 1.9208/100)/1.038416 = 0.93335; half-width
        // 1.96 sqrt(0.0475/100 + 3.8416/40000)/1.038416 = 0.04512 → [0.8882, 0.9785].
        let [lo, hi] = wilson95(95, 100);
        assert!((lo - 0.8882).abs() < 2e-4 && (hi - 0.9785).abs() < 2e-4, "[{lo}, {hi}]");
        // All successes: the upper end is 1, the lower n/(n + z²) = 1000/1003.84 = 0.99617.
        let [lo, hi] = wilson95(1000, 1000);
        assert!((lo - 0.99617).abs() < 1e-4 && hi == 1.0);
    }

    #[test]
    fn the_water_share_is_counted_against_its_limit() {
        // 3 of 10 runs in water: 0.3, within a limit of 0.3 (at most), missed at 0.29.
        let run = |water| RunJudgement {
            success: true,
            reascent: false,
            touchdown_ok: true,
            airspace_ok: true,
            reserve_ok: true,
            time_ok: true,
            water,
        };
        let runs: Vec<RunJudgement> = (0..10).map(|k| run(k % 4 == 1)).collect();
        let ok = water_result(0.3, &runs);
        assert!(ok.satisfied && ok.is_upper_bound() && (ok.probability - 0.3).abs() < 1e-12);
        assert!(!water_result(0.29, &runs).satisfied);
    }

    #[test]
    fn normal_quantiles_match_the_tables() {
        // Abramowitz & Stegun Table 26.5 / any normal table: z(0.975) = 1.959964, z(0.95) = 1.644854,
        // z(0.99) = 2.326348, z(0.999) = 3.090232, and z(1 − p) = −z(p).
        for (p, z) in [(0.975, 1.959_964), (0.95, 1.644_854), (0.99, 2.326_348), (0.999, 3.090_232), (0.5, 0.0)] {
            assert!((normal_quantile(p) - z).abs() < 1e-6, "z({p}) = {}", normal_quantile(p));
            assert!((normal_quantile(1.0 - p) + z).abs() < 1e-6);
        }
    }

    #[test]
    fn tolerance_factors_match_the_published_tables() {
        // Exact one-sided normal tolerance factors (noncentral t; Natrella 1963 Table A-7, Odeh &
        // Owen 1980): n = 10, p = 0.90, γ = 0.95: 2.355; n = 20, p = 0.95, γ = 0.95: 2.396;
        // n = 30, p = 0.99, γ = 0.95: 3.064. The approximation is within 1.5 % of them, and tends to
        // the normal quantile as n grows (z(0.99) = 2.326).
        for (n, p, k) in [(10, 0.90, 2.355), (20, 0.95, 2.396), (30, 0.99, 3.064)] {
            let got = tolerance_factor(n, p, 0.95);
            assert!((got / k - 1.0).abs() < 0.015, "k({n}, {p}) = {got}, table {k}");
        }
        assert!((tolerance_factor(1_000_000, 0.99, 0.95) - 2.326).abs() < 0.01);
        assert!(tolerance_factor(32, 0.99, 0.95) > tolerance_factor(256, 0.99, 0.95));
    }

    #[test]
    fn zero_failure_counts_match_the_success_run_theorem() {
        // The success-run theorem's tables (e.g. 299 runs without a failure demonstrate 99 %
        // reliability at 95 % confidence, 59 runs 95 % at 95 %; the "rule of three" n ≈ 3/ε).
        assert_eq!(zero_failure_samples(0.01, 0.95), 299);
        assert_eq!(zero_failure_samples(0.05, 0.95), 59);
        assert_eq!(zero_failure_samples(0.10, 0.90), 22);
    }
}
