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

#[cfg(test)]
mod tests {
    use super::*;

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
