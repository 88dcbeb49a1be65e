//! Numerical helpers shared by the layers: tabulated power laws for the transport properties, which
//! the right-hand side evaluates several times per call.

use std::sync::LazyLock;

/// Temperatures covered by the tables, K (scenario temperatures are limited to 150–350 K; outside
/// the range the power law is computed directly).
const T_LO_K: f64 = 150.0;
const T_HI_K: f64 = 400.0;
/// Table spacing, K. Linear interpolation of T^a over a step Δ errs by at most a(1 − a)/8 (Δ/T)² of
/// the value: 1.3e-8 for a = 0.66 at 150 K, below the integration tolerance (1e-8 relative per
/// step, and these properties enter only the convection coefficients). 2 500 entries per law keep
/// the start-up cost at about 0.3 ms.
const T_STEP_K: f64 = 0.1;

/// c (T/T_ref)^a tabulated in T.
pub struct PowerLaw {
    coefficient: f64,
    reference_k: f64,
    exponent: f64,
    values: Vec<f64>,
}

impl PowerLaw {
    fn new(coefficient: f64, reference_k: f64, exponent: f64) -> Self {
        let n = ((T_HI_K - T_LO_K) / T_STEP_K).round() as usize + 1;
        let values =
            (0..n).map(|k| coefficient * ((T_LO_K + k as f64 * T_STEP_K) / reference_k).powf(exponent)).collect();
        Self { coefficient, reference_k, exponent, values }
    }

    /// The law computed directly.
    pub fn exact(&self, temperature_k: f64) -> f64 {
        self.coefficient * (temperature_k / self.reference_k).powf(self.exponent)
    }

    /// The law at `temperature_k`, interpolated in the table (directly outside it).
    pub fn at(&self, temperature_k: f64) -> f64 {
        let x = (temperature_k - T_LO_K) / T_STEP_K;
        if !(x >= 0.0 && x < (self.values.len() - 1) as f64) {
            return self.exact(temperature_k);
        }
        let k = x as usize;
        let w = x - k as f64;
        self.values[k] + w * (self.values[k + 1] - self.values[k])
    }
}

/// A power law, built on first use.
pub type LazyPowerLaw = LazyLock<PowerLaw>;

/// Builds the table of c (T/T_ref)^a (for a `static` [`LazyPowerLaw`]).
pub fn power_law(coefficient: f64, reference_k: f64, exponent: f64) -> PowerLaw {
    PowerLaw::new(coefficient, reference_k, exponent)
}

/// A smooth function of one variable tabulated with its derivative on a uniform grid and read back
/// by cubic Hermite interpolation: the error is at most Δ⁴/384 · max|f⁗| on each interval; outside
/// [x0, x1] the function is computed directly.
pub struct HermiteTable {
    x0: f64,
    step: f64,
    /// (f, f′) per node.
    nodes: Vec<[f64; 2]>,
    direct: fn(f64) -> f64,
}

impl HermiteTable {
    /// Tabulates `f` (value and derivative, `with_slope`) from `x0` to at least `x1` every `step`;
    /// `direct` is the same function's value alone, used outside the table.
    pub fn new(x0: f64, x1: f64, step: f64, with_slope: fn(f64) -> [f64; 2], direct: fn(f64) -> f64) -> Self {
        let n = ((x1 - x0) / step).ceil() as usize + 1;
        Self { x0, step, nodes: (0..n).map(|k| with_slope(x0 + k as f64 * step)).collect(), direct }
    }

    pub fn at(&self, x: f64) -> f64 {
        let u = (x - self.x0) / self.step;
        // `u as usize` is floor(u) for u ≥ 0; NaN fails the test and goes to `direct`.
        if !(u >= 0.0 && u < (self.nodes.len() - 1) as f64) {
            return (self.direct)(x);
        }
        let k = u as usize;
        let t = u - k as f64;
        let ([f0, d0], [f1, d1]) = (self.nodes[k], self.nodes[k + 1]);
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * f0
            + (t3 - 2.0 * t2 + t) * self.step * d0
            + (3.0 * t2 - 2.0 * t3) * f1
            + (t3 - t2) * self.step * d1
    }
}

/// A Hermite table, built on first use.
pub type LazyHermite = LazyLock<HermiteTable>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_table_meets_its_error_bound_and_is_exact_on_cubics() {
        // A cubic is reproduced to rounding (f⁗ = 0); exp(x) on [0, 1] with Δ = 0.1 within
        // Δ⁴/384 · e = 7.1e-7 (the analytic bound).
        let cubic = HermiteTable::new(0.0, 2.0, 0.25, |x| [x * x * x - x, 3.0 * x * x - 1.0], |x| x * x * x - x);
        let e = HermiteTable::new(0.0, 1.0, 0.1, |x| [x.exp(), x.exp()], f64::exp);
        for k in 0..1000 {
            let x = k as f64 * 0.000_999_7;
            assert!((cubic.at(2.0 * x) - (8.0 * x * x * x - 2.0 * x)).abs() < 1e-13);
            assert!((e.at(x) - x.exp()).abs() <= 0.1_f64.powi(4) / 384.0 * 1f64.exp());
        }
        assert_eq!(e.at(3.0), 3f64.exp());
        assert!(e.at(f64::NAN).is_nan());
    }

    #[test]
    fn interpolation_error_is_within_the_stated_bound() {
        // The bound a(1 − a)/8 (Δ/T)² at the table's cold end, checked at mid-steps (the worst place).
        let law = power_law(1.0, 273.15, 0.66);
        let bound = 0.66 * 0.34 / 8.0 * (T_STEP_K / T_LO_K).powi(2);
        for k in 0..2500 {
            let t = T_LO_K + (k as f64 + 0.5) * T_STEP_K;
            let rel = law.at(t) / law.exact(t) - 1.0;
            assert!(rel.abs() <= bound * 1.01 + 1e-15, "at {t} K: {rel:e} > {bound:e}");
        }
        // Outside the table: the direct formula.
        assert_eq!(law.at(50.0), law.exact(50.0));
        assert_eq!(law.at(600.0), law.exact(600.0));
    }
}

/// Cube root by Halley's iteration from a bit-level first guess: within 1 ulp of the correctly
/// rounded root for normal numbers (tested against `f64::cbrt`), at about a third of the
/// instructions of the library's routine, which the right-hand side calls three or four times per
/// evaluation (issue 11). Zero, subnormals, infinities and NaN go to `f64::cbrt`.
#[inline]
pub fn cbrt(x: f64) -> f64 {
    let a = x.abs();
    if !(f64::MIN_POSITIVE..f64::INFINITY).contains(&a) {
        return x.cbrt();
    }
    // Dividing the biased exponent by 3 (Kahan's trick, with fdlibm's constant B1 = 715094163 in
    // the high word): a first guess within 3.5 %.
    let mut y = f64::from_bits(a.to_bits() / 3 + (715_094_163_u64 << 32));
    // Halley twice: the error cubes each time, 3.5e-2 → 1e-5 → 1e-15.
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + a + a) / (y3 + y3 + a);
    }
    // One Newton step as a small correction to y, so that its rounding errors scale with the
    // correction rather than with y.
    y += (a / (y * y) - y) * (1.0 / 3.0);
    y.copysign(x)
}

#[cfg(test)]
mod cbrt_tests {
    use super::cbrt;

    #[test]
    fn cube_root_is_within_one_ulp_of_the_library() {
        let mut worst = 0u64;
        let mut x = 1e-300_f64;
        while x < 1e300 {
            for v in [x, -x, x * 1.234_567, x * 7.654_321] {
                let (a, b) = (cbrt(v), v.cbrt());
                worst = worst.max(a.to_bits().abs_diff(b.to_bits()));
            }
            x *= 1.013;
        }
        assert!(worst <= 1, "worst difference {worst} ulp");
        // Exact cubes come back exactly (independent of the library).
        for k in [1.0_f64, 2.0, 3.0, 10.0, 125.0, 0.5] {
            assert_eq!(cbrt(k * k * k), k);
        }
        assert_eq!(cbrt(0.0), 0.0);
        assert!(cbrt(f64::NAN).is_nan());
        assert_eq!(cbrt(f64::NEG_INFINITY), f64::NEG_INFINITY);
    }
}
