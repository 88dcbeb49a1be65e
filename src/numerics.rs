//! Numerical helpers shared by the layers: powers with a fixed exponent, sine and cosine, a cube
//! root and cubic Hermite tables, which the right-hand side evaluates many times per call (issue 11).

use std::sync::LazyLock;

/// Mantissa intervals of [`FixedPower`]'s table on [1, 2) (2⁸; the index is read from the top eight
/// mantissa bits).
const POWER_MANTISSA_BITS: u32 = 8;
/// Binary exponents covered by [`FixedPower`]'s scale table (2⁻⁸⁰ to 2⁸⁰ ≈ 8e-25 to 1e24: Rayleigh
/// numbers reach ~1e17, step errors ~1e-20); other arguments go to `powf`.
const POWER_EXPONENT_RANGE: i64 = 80;

/// x^a for one fixed exponent a, from x = m 2^e (m in [1, 2)): m^a by cubic Hermite interpolation on
/// 256 intervals, times (2^e)^a from a table. The Hermite bound (1/256)⁴/384 · |a(a−1)(a−2)(a−3)|
/// is below 1.1e-12 relative for every a in [−0.2, 1], which holds every exponent used (0.34, 0.8,
/// −0.2, 0.66, 0.7, 0.9; the largest factor, 1.7, is at −0.2; it grows to 24 at a = −1), against
/// ~1e-16 for `powf` at about a quarter of its instructions. Zero, negative, subnormal and non-finite arguments
/// and those outside the scale table go to `powf`.
pub struct FixedPower {
    exponent: f64,
    /// The Hermite cubic of m^a on each interval [1 + k/256, 1 + (k+1)/256] (see [`hermite_cubic`]).
    mantissa: Vec<[f64; 4]>,
    /// (2^e)^a for e = −80..=80.
    scale: Vec<f64>,
}

impl FixedPower {
    pub fn new(exponent: f64) -> Self {
        let n = 1usize << POWER_MANTISSA_BITS;
        let node = |k: usize| {
            let m = 1.0 + k as f64 / n as f64;
            let f = m.powf(exponent);
            [f, exponent * f / m]
        };
        let mantissa = (0..n)
            .map(|k| {
                let ([f0, d0], [f1, d1]) = (node(k), node(k + 1));
                hermite_cubic(f0, d0, f1, d1, 1.0 / n as f64)
            })
            .collect();
        let scale =
            (-POWER_EXPONENT_RANGE..=POWER_EXPONENT_RANGE).map(|e| 2f64.powi(e as i32).powf(exponent)).collect();
        Self { exponent, mantissa, scale }
    }

    /// x^a (see the type's accuracy).
    #[inline]
    pub fn at(&self, x: f64) -> f64 {
        let bits = x.to_bits();
        // Biased exponent; the sign bit makes negative numbers fail the range test below.
        let e = (bits >> 52) as i64 - 1023;
        if !(-POWER_EXPONENT_RANGE..=POWER_EXPONENT_RANGE).contains(&e) {
            return x.powf(self.exponent);
        }
        const FRACTION: u32 = 52 - POWER_MANTISSA_BITS;
        let k = ((bits >> FRACTION) & ((1 << POWER_MANTISSA_BITS) - 1)) as usize;
        // The low mantissa bits as the position t in [0, 1) within interval k (exact: < 2⁴⁴).
        let t = ((bits & ((1 << FRACTION) - 1)) as i64) as f64 * (1.0 / (1u64 << FRACTION) as f64);
        cubic(&self.mantissa[k], t) * self.scale[(e + POWER_EXPONENT_RANGE) as usize]
    }
}

/// A fixed power, built on first use.
pub type LazyFixedPower = LazyLock<FixedPower>;

/// c (T/T_ref)^a, a transport property's power law in temperature.
pub struct PowerLaw {
    /// c and T_ref, kept for [`Self::exact`] (the tests' reference).
    #[cfg_attr(not(test), expect(dead_code, reason = "read by the tests' exact law"))]
    coefficient: f64,
    #[cfg_attr(not(test), expect(dead_code, reason = "read by the tests' exact law"))]
    reference_k: f64,
    /// c T_ref^(−a), so that the law is this times T^a.
    scaled: f64,
    power: FixedPower,
}

impl PowerLaw {
    fn new(coefficient: f64, reference_k: f64, exponent: f64) -> Self {
        let scaled = coefficient / reference_k.powf(exponent);
        Self { coefficient, reference_k, scaled, power: FixedPower::new(exponent) }
    }

    #[cfg(test)]
    /// The law computed directly.
    pub fn exact(&self, temperature_k: f64) -> f64 {
        self.coefficient * (temperature_k / self.reference_k).powf(self.power.exponent)
    }

    /// The law at `temperature_k` (within 1e-12 relative of [`Self::exact`]).
    #[inline]
    pub fn at(&self, temperature_k: f64) -> f64 {
        self.scaled * self.power.at(temperature_k)
    }
}

/// A power law, built on first use.
pub type LazyPowerLaw = LazyLock<PowerLaw>;

/// Builds c (T/T_ref)^a (for a `static` [`LazyPowerLaw`]).
pub fn power_law(coefficient: f64, reference_k: f64, exponent: f64) -> PowerLaw {
    PowerLaw::new(coefficient, reference_k, exponent)
}

/// Largest |x| that [`sin_cos`] reduces itself; beyond it the library's routine is used.
const SIN_COS_REDUCED_MAX: f64 = 1e5;

/// Sine and cosine of `x` rad: x − k π/2 by Cody–Waite reduction with fdlibm's two-part π/2 (k has
/// at most 17 bits below 1e5, so k · PIO2_1 is exact and the reduced argument errs by < 1e-21), then
/// fdlibm's `__kernel_sin`/`__kernel_cos` minimax polynomials on [−π/4, π/4] (error < 2⁻⁵⁸). Within
/// two ulp of `f64::sin_cos`, or 1e-16 absolute next to the zeros (tested), at about a third of its
/// instructions; the flight needs the latitude's and the solar hour angle's at every evaluation.
/// |x| > 1e5 and non-finite x go to the library.
// fdlibm's constants as it prints them (they round to the intended doubles).
#[allow(clippy::excessive_precision)]
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // fdlibm e_rem_pio2.c: the first 33 bits of π/2 and π/2 minus them.
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    // Adding and subtracting 1.5 · 2⁵² rounds to the nearest integer (ties to even) without a libm call.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    if !x.is_finite() || x.abs() > SIN_COS_REDUCED_MAX {
        return x.sin_cos();
    }
    let k = (x * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// fdlibm k_sin.c on [−π/4, π/4] (no tail).
#[allow(clippy::excessive_precision)]
#[inline]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + x * z * (S1 + z * r)
}

/// fdlibm k_cos.c on [−π/4, π/4] (no tail): 1 − z/2 + z² C(z), with 1 − z/2 summed in two parts.
#[allow(clippy::excessive_precision)]
#[inline]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// The cubic c₀ + c₁t + c₂t² + c₃t³ on t ∈ [0, 1] with values `f0`, `f1` and slopes `d0`, `d1` (per
/// unit of x) at the ends of an interval `step` wide: the cubic Hermite interpolant in monomial form,
/// so that a lookup is three multiply–adds.
pub fn hermite_cubic(f0: f64, d0: f64, f1: f64, d1: f64, step: f64) -> [f64; 4] {
    let (m0, m1) = (step * d0, step * d1);
    [f0, m0, 3.0 * (f1 - f0) - 2.0 * m0 - m1, 2.0 * (f0 - f1) + m0 + m1]
}

/// A [`hermite_cubic`] at t (Horner).
#[inline]
pub fn cubic(c: &[f64; 4], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * c[3]))
}

/// Index and position within a uniform table's interval: (k, t) with u = k + t, for u in
/// [0, 2³²) (callers test the range first). `u as u32` saturates in fewer instructions than
/// `as usize`.
#[inline]
pub fn interval(u: f64) -> (usize, f64) {
    let k = u as u32;
    (k as usize, u - f64::from(k))
}

/// A smooth function of one variable tabulated with its derivative on a uniform grid and read back
/// by cubic Hermite interpolation: the error is at most Δ⁴/384 · max|f⁗| on each interval; outside
/// [x0, x1] the function is computed directly.
pub struct HermiteTable {
    x0: f64,
    step: f64,
    /// The number of intervals, as the upper end of u = (x − x0)/step.
    u_max: f64,
    /// One [`hermite_cubic`] per interval.
    cubics: Vec<[f64; 4]>,
    direct: fn(f64) -> f64,
}

impl HermiteTable {
    /// Tabulates `f` (value and derivative, `with_slope`) from `x0` to at least `x1` every `step`;
    /// `direct` is the same function's value alone, used outside the table.
    pub fn new(x0: f64, x1: f64, step: f64, with_slope: fn(f64) -> [f64; 2], direct: fn(f64) -> f64) -> Self {
        let n = ((x1 - x0) / step).ceil() as usize + 1;
        let nodes: Vec<[f64; 2]> = (0..n).map(|k| with_slope(x0 + k as f64 * step)).collect();
        let cubics = nodes.windows(2).map(|w| hermite_cubic(w[0][0], w[0][1], w[1][0], w[1][1], step)).collect();
        Self { x0, step, u_max: (n - 1) as f64, cubics, direct }
    }

    #[inline]
    pub fn at(&self, x: f64) -> f64 {
        let u = (x - self.x0) / self.step;
        // NaN fails the test and goes to `direct`.
        if !(u >= 0.0 && u < self.u_max) {
            return (self.direct)(x);
        }
        let (k, t) = interval(u);
        cubic(&self.cubics[k], t)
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
    fn fixed_powers_are_within_their_bound_of_powf() {
        // Against `powf` (the library, an independent implementation), on a geometric sweep with
        // off-grid mantissas; the bound is the type's Hermite bound plus rounding.
        for a in [0.34, 0.8, -0.2, 0.66, 0.7, 0.9] {
            let p = FixedPower::new(a);
            let bound = (1.0f64 / 256.0).powi(4) / 384.0 * (a * (a - 1.0) * (a - 2.0) * (a - 3.0)).abs() + 4e-16;
            let mut x = 1e-23;
            while x < 1e23 {
                let rel = p.at(x) / x.powf(a) - 1.0;
                assert!(rel.abs() <= bound, "{x}^{a}: {rel:e} > {bound:e}");
                x *= 1.000_713_7;
            }
            // Outside the tables: the library.
            for x in [0.0, 1e-300, 1e300, f64::INFINITY] {
                assert_eq!(p.at(x).to_bits(), x.powf(a).to_bits(), "{x}^{a}");
            }
            assert!(p.at(-2.0).is_nan() && p.at(f64::NAN).is_nan());
        }
        let law = power_law(1.865e-5, 273.15, 0.66);
        for t in [150.0, 216.65, 288.15, 399.9] {
            assert!((law.at(t) / law.exact(t) - 1.0).abs() < 1e-12, "at {t} K");
        }
    }

    #[test]
    fn sine_and_cosine_are_within_two_ulp_of_the_library() {
        // Against the library's sin_cos (independent) on a sweep through many quadrants, and on the
        // multiples of π/2 where the reduction matters most.
        let close = |a: f64, b: f64| (a - b).abs() <= 2.0 * f64::EPSILON * b.abs().max(f64::EPSILON);
        let mut x = -1e5;
        while x <= 1e5 {
            let ((s, c), (s0, c0)) = (sin_cos(x), x.sin_cos());
            assert!(close(s, s0) || (s - s0).abs() < 1e-16, "sin {x}: {s} vs {s0}");
            assert!(close(c, c0) || (c - c0).abs() < 1e-16, "cos {x}: {c} vs {c0}");
            x += 0.377_123_9;
        }
        for k in -2000..2000 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            let ((s, c), (s0, c0)) = (sin_cos(x), x.sin_cos());
            assert!((s - s0).abs() < 1e-16 * (1.0 + x.abs() * 1e-3) && (c - c0).abs() < 1e-16 * (1.0 + x.abs() * 1e-3));
        }
        // Exact values, and the library beyond the reduced range.
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(2e5), 2e5f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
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

/// A standard normal deviate from two uniform draws of `rng` (the Box–Muller transform, cosine
/// branch; G. E. P. Box and M. E. Muller, Ann. Math. Statist. 29 (1958) 610). u1 is taken on (0, 1]
/// so that its logarithm is finite. The one place every seeded stream of the crate (Monte Carlo
/// runs, sensor noise, the track footprint) turns uniforms into normals, so that a replay draws the
/// same numbers.
pub fn standard_normal(rng: &mut impl rand::Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}
