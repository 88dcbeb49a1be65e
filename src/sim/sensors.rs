//! The sensor model: what a closed-loop strategy's flight computer receives from the true state at
//! its sample instants (`control::measurement`). Altitude with white noise, a bias and a drift rate
//! (each drawn once per flight), vertical speed with white noise, the GPS position, and dropouts
//! (a lost sample delivers nothing). Seeded: a flight replays exactly.

use crate::control::measurement::{Measurement, Reading};
use crate::control::strategy::Sensing;
use crate::sim::state::FlightState;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The sensors of one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorModel {
    spec: Sensing,
    rng: ChaCha8Rng,
    bias_m: f64,
    drift_m_s: f64,
}

impl SensorModel {
    /// The sensors of `spec` on the noise stream `seed`: the bias and the drift rate are the stream's
    /// first two normal deviates.
    pub fn new(spec: &Sensing, seed: u64) -> Self {
        let mut m = Self { spec: *spec, rng: ChaCha8Rng::seed_from_u64(seed), bias_m: 0.0, drift_m_s: 0.0 };
        m.bias_m = spec.altitude_bias_sd_m * m.normal();
        m.drift_m_s = spec.altitude_drift_sd_m_per_h / 3600.0 * m.normal();
        m
    }

    /// The altitude sensor's bias on this flight, m (the value drawn from `altitude_bias_sd_m`).
    #[cfg(test)]
    pub fn altitude_bias_m(&self) -> f64 {
        self.bias_m
    }

    /// A normal deviate (Box–Muller).
    fn normal(&mut self) -> f64 {
        crate::numerics::standard_normal(&mut self.rng)
    }

    /// The measurement at `t_s` of the true state `s`. Every deviate is drawn at every sample, in a
    /// fixed order (altitude, speed, dropout), so that a replay is exact whatever is lost.
    /// `ground` is the flight computer's terrain model: the ground (m) under a position (degrees).
    pub fn measure(&mut self, t_s: f64, s: &FlightState, ground: impl Fn(f64, f64) -> f64) -> Measurement {
        let (nz, nv) = (self.normal(), self.normal());
        let lost = self.rng.random::<f64>() < self.spec.dropout_probability;
        let reading = (!lost).then(|| Reading {
            altitude_m: s.altitude_m + self.bias_m + self.drift_m_s * t_s + self.spec.altitude_noise_m * nz,
            vertical_speed_m_s: s.vertical_speed_m_s + self.spec.vertical_speed_noise_m_s * nv,
            latitude_deg: s.latitude_deg(),
            longitude_deg: s.longitude_deg(),
            ground_m: ground(s.latitude_deg(), s.longitude_deg()),
        });
        Measurement { t_s, reading }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensing(dropout: f64) -> Sensing {
        Sensing {
            sample_period_s: 20.0,
            altitude_noise_m: 10.0,
            vertical_speed_noise_m_s: 0.5,
            latency_s: 0.0,
            filter_time_constant_s: Some(0.0),
            estimator: None,
            dropout_probability: dropout,
            altitude_bias_sd_m: 30.0,
            altitude_drift_sd_m_per_h: 20.0,
        }
    }

    #[test]
    fn noise_bias_drift_and_dropouts_have_their_stated_statistics() {
        // Over many flights (seeds), at t = 3600 s: altitude error = bias + drift·1 h + noise, whose
        // variance is 30² + 20² + 10² = 1400 m²; speed error variance 0.25; 5 % of samples lost. The
        // sample statistics of N = 4000 draws lie within 4 standard errors of these.
        let truth = FlightState { altitude_m: 5000.0, vertical_speed_m_s: -3.0, ..FlightState::default() };
        let n = 4000;
        let (mut sz, mut sv, mut lost, mut got) = (0.0, 0.0, 0, 0);
        for seed in 0..n {
            let mut m = SensorModel::new(&sensing(0.05), seed);
            match m.measure(3600.0, &truth, |_, _| 0.0).reading {
                Some(r) => {
                    sz += (r.altitude_m - 5000.0).powi(2);
                    sv += (r.vertical_speed_m_s + 3.0).powi(2);
                    got += 1;
                }
                None => lost += 1,
            }
        }
        let (vz, vv) = (sz / got as f64, sv / got as f64);
        let se = (2.0 / got as f64).sqrt();
        assert!((vz / 1400.0 - 1.0).abs() < 4.0 * se, "altitude variance {vz}");
        assert!((vv / 0.25 - 1.0).abs() < 4.0 * se, "speed variance {vv}");
        let p = lost as f64 / n as f64;
        assert!((p - 0.05).abs() < 4.0 * (0.05 * 0.95 / n as f64).sqrt(), "dropouts {p}");
    }

    #[test]
    fn the_bias_and_drift_are_one_per_flight() {
        // On one flight the altitude error's mean over many samples is bias + drift·t, not zero: two
        // samples an hour apart differ by the drift (less the noise).
        let truth = FlightState { altitude_m: 1000.0, ..FlightState::default() };
        let mut spec = sensing(0.0);
        spec.altitude_noise_m = 0.0;
        let mut m = SensorModel::new(&spec, 3);
        let a = m.measure(0.0, &truth, |_, _| 0.0).reading.unwrap().altitude_m;
        let b = m.measure(3600.0, &truth, |_, _| 0.0).reading.unwrap().altitude_m;
        let c = m.measure(7200.0, &truth, |_, _| 0.0).reading.unwrap().altitude_m;
        assert!((a - 1000.0).abs() > 0.0 && ((b - a) - (c - b)).abs() < 1e-9, "{a} {b} {c}");
    }
}
