//! The pieces of a closed-loop strategy's discrete-time law: the reference, the PI ballast law with
//! dead band, clamp and anti-windup, the lift-bias filter of the predictive law, and the hopper that
//! drops ballast in pulses. Knows nothing of the simulator; `control::controller` runs them on the
//! estimates of `control::estimation`.

/// A command produced at a sample, to take effect after the latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    SetBallastRate(f64),
    OpenValve,
    CloseValve,
    Terminate,
}

/// Mixes a strategy's noise seed with a Monte Carlo (seed, run) pair (SplitMix64 finaliser on each
/// step; any change of an input changes the result).
pub fn mix_seed(strategy_seed: u64, seed: u64, run: u64) -> u64 {
    fn splitmix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    splitmix(splitmix(splitmix(strategy_seed) ^ seed) ^ run)
}

/// Target descent speed at `altitude_m` from rows [altitude, speed] (increasing altitude; linear,
/// ends held).
pub fn reference_speed_m_s(rows: &[[f64; 2]], altitude_m: f64) -> f64 {
    match rows {
        [] => 0.0,
        [only] => only[1],
        _ => {
            let k = rows.partition_point(|r| r[0] <= altitude_m);
            if k == 0 {
                rows[0][1]
            } else if k == rows.len() {
                rows[rows.len() - 1][1]
            } else {
                let (a, b) = (rows[k - 1], rows[k]);
                a[1] + (b[1] - a[1]) * (altitude_m - a[0]) / (b[0] - a[0])
            }
        }
    }
}

/// The error with the dead band taken out: 0 inside ±`band`, reduced by `band` outside (continuous).
pub fn dead_band(error: f64, band: f64) -> f64 {
    if error > band {
        error - band
    } else if error < -band {
        error + band
    } else {
        0.0
    }
}

/// The PI ballast law's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiLaw {
    pub kp: f64,
    pub ki: f64,
    pub dead_band: f64,
    pub max: f64,
    /// The integral term, kg/s (kept in [0, max]).
    pub integral: f64,
}

impl PiLaw {
    /// One update with speed error `error` (m/s, positive = descending too fast) over `dt_s`:
    /// the dead band is taken out, the integral grows by ki·e·dt unless the output is saturated and
    /// the error would push it further (conditional integration, the anti-windup), the integral is
    /// kept in [0, max], and the output kp·e + integral is clamped to [0, max].
    pub fn update(&mut self, error: f64, dt_s: f64) -> f64 {
        let e = dead_band(error, self.dead_band);
        let unclamped = self.kp * e + self.integral;
        let saturated_high = unclamped >= self.max && e > 0.0;
        let saturated_low = unclamped <= 0.0 && e < 0.0;
        if !(saturated_high || saturated_low) {
            self.integral = (self.integral + self.ki * e * dt_s).clamp(0.0, self.max);
        }
        (self.kp * e + self.integral).clamp(0.0, self.max)
    }
}

/// The lift bias of the predictive law: what the flight computer's model gets wrong about the
/// balloon's weight, kg (positive: the balloon is heavier than modelled), as a scalar Kalman filter
/// on a random walk. Each sample's measurement is the one-sample innovation ν = v̂ − v_model of the
/// vertical speed, which the bias moves by its sensitivity S (m/s per kg): ν = S·(b − b̂) + noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftBias {
    pub kg: f64,
    pub variance_kg2: f64,
    pub walk_variance_kg2: f64,
}

/// The innovation's noise floor, (m/s)²: what the model misses of one sample's motion besides the
/// bias (its unmodelled transients), (0.05 m/s)².
const MODEL_NOISE_M2_S2: f64 = 0.0025;

impl LiftBias {
    pub fn new(sd_kg: f64, walk_kg: f64) -> Self {
        Self { kg: 0.0, variance_kg2: sd_kg * sd_kg, walk_variance_kg2: walk_kg * walk_kg }
    }

    /// One update: innovation `nu_m_s` with sensitivity `s_m_s_per_kg` and the estimate's own
    /// speed variance (at both ends of the interval) `speed_variance`.
    pub fn update(&mut self, nu_m_s: f64, s_m_s_per_kg: f64, speed_variance: f64) {
        self.variance_kg2 += self.walk_variance_kg2;
        let r = 2.0 * speed_variance + MODEL_NOISE_M2_S2;
        let s = s_m_s_per_kg * s_m_s_per_kg * self.variance_kg2 + r;
        let k = self.variance_kg2 * s_m_s_per_kg / s;
        if k.is_finite() && nu_m_s.is_finite() {
            self.kg += k * nu_m_s;
            self.variance_kg2 *= 1.0 - k * s_m_s_per_kg;
        }
    }
}

/// The hopper: ballast in pulses of `quantum_kg` (0: a continuous flow). The rate asked for over a
/// sample period becomes the whole number of pulses it holds, the remainder carried to the next
/// period (so that over many periods the mass dropped is the mass asked for); a zero rate drops
/// the remainder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hopper {
    pub quantum_kg: f64,
    pub carry_kg: f64,
}

impl Hopper {
    /// The rate the hopper delivers over `period_s` when `rate_kg_s` is asked for.
    pub fn deliver(&mut self, rate_kg_s: f64, period_s: f64) -> f64 {
        if self.quantum_kg <= 0.0 {
            return rate_kg_s;
        }
        if rate_kg_s <= 0.0 {
            self.carry_kg = 0.0;
            return 0.0;
        }
        let mass = rate_kg_s * period_s + self.carry_kg;
        let pulses = (mass / self.quantum_kg + 1e-9).floor();
        self.carry_kg = mass - pulses * self.quantum_kg;
        pulses * self.quantum_kg / period_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_is_piecewise_linear_with_ends_held() {
        let rows = [[0.0, 1.5], [1000.0, 2.5], [10_000.0, 4.0]];
        // Hand: at 500 m halfway between 1.5 and 2.5 = 2.0; at 5500 m halfway between 2.5 and 4.0 = 3.25.
        assert_eq!(reference_speed_m_s(&rows, 500.0), 2.0);
        assert_eq!(reference_speed_m_s(&rows, 5500.0), 3.25);
        assert_eq!(reference_speed_m_s(&rows, -10.0), 1.5);
        assert_eq!(reference_speed_m_s(&rows, 20_000.0), 4.0);
    }

    #[test]
    fn pi_step_dead_band_clamp_and_anti_windup() {
        let mut law = PiLaw { kp: 0.5, ki: 0.01, dead_band: 0.2, max: 2.0, integral: 0.0 };
        // Error 1.2 m/s, band 0.2 → e = 1.0; integral 0 + 0.01·1.0·20 = 0.2; output 0.5·1.0 + 0.2 = 0.7.
        assert!((law.update(1.2, 20.0) - 0.7).abs() < 1e-12);
        // Same error again: integral 0.4, output 0.9.
        assert!((law.update(1.2, 20.0) - 0.9).abs() < 1e-12);
        // Inside the band: e = 0, integral held at 0.4, output 0.4.
        assert!((law.update(0.15, 20.0) - 0.4).abs() < 1e-12);
        // Large error 10.2 → e = 10: kp·e + I = 5.4 ≥ max with e > 0: saturated, integral not grown
        // (anti-windup), output clamped to 2.0.
        assert_eq!(law.update(10.2, 20.0), 2.0);
        assert!((law.integral - 0.4).abs() < 1e-12);
        // Negative error −3.2 → e = −3: 0.5·(−3) + 0.4 = −1.1 ≤ 0 with e < 0: saturated low, integral
        // held, output clamped to 0.
        assert_eq!(law.update(-3.2, 20.0), 0.0);
        assert!((law.integral - 0.4).abs() < 1e-12);
        // Small negative error −0.4 → e = −0.2: −0.1 + 0.4 = 0.3 unsaturated; integral 0.4 − 0.04 = 0.36,
        // output −0.1 + 0.36 = 0.26.
        assert!((law.update(-0.4, 20.0) - 0.26).abs() < 1e-12);
    }

    #[test]
    fn the_hopper_delivers_whole_pulses_and_carries_the_rest() {
        // 0.3 kg/s over 20 s = 6 kg in 2.5 kg pulses: 2 pulses (5 kg, 0.25 kg/s), 1 kg carried; then
        // 6 + 1 = 7 kg: 2 pulses, 2 kg carried; then 8 kg: 3 pulses (0.375 kg/s), 0.5 kg carried.
        let mut h = Hopper { quantum_kg: 2.5, carry_kg: 0.0 };
        assert!((h.deliver(0.3, 20.0) - 0.25).abs() < 1e-12);
        assert!((h.deliver(0.3, 20.0) - 0.25).abs() < 1e-12);
        assert!((h.deliver(0.3, 20.0) - 0.375).abs() < 1e-12 && (h.carry_kg - 0.5).abs() < 1e-12);
        assert_eq!(h.deliver(0.0, 20.0), 0.0);
        assert_eq!(h.carry_kg, 0.0);
        // Continuous: the rate itself.
        assert_eq!(Hopper { quantum_kg: 0.0, carry_kg: 0.0 }.deliver(0.3, 20.0), 0.3);
    }

    #[test]
    fn the_lift_bias_filter_converges_to_a_constant_bias() {
        // Noiseless innovations of a 40 kg bias with sensitivity −0.02 (m/s)/kg (about −g·20 s over
        // the 8500 kg of a descending balloon with its virtual mass): ν = S (40 − b̂). A
        // scalar filter on a random walk drives b̂ to 40 geometrically.
        let mut b = LiftBias::new(50.0, 1.0);
        for _ in 0..200 {
            let nu = -0.02 * (40.0 - b.kg);
            b.update(nu, -0.02, 0.0);
        }
        assert!((b.kg - 40.0).abs() < 0.01, "{}", b.kg);
    }

    #[test]
    fn seeds_mix_every_input() {
        let a = mix_seed(1, 2, 3);
        assert_eq!(a, mix_seed(1, 2, 3));
        assert_ne!(a, mix_seed(1, 2, 4));
        assert_ne!(a, mix_seed(1, 3, 3));
        assert_ne!(a, mix_seed(2, 2, 3));
    }
}
