//! What a controller is given: measurements, never the state. The sensor model of the simulator
//! (`sim::sensors`) makes them from the true state (sampled, noisy, biased, drifting, with
//! dropouts); nothing in `control` can name the simulator's state, so a controller cannot read it.
//!
//! A controller is fed only these values: the estimators' `step` takes a [`Measurement`] (the test
//! below), and `control` has no path to `sim::state::FlightState` (the architecture test checks
//! that no module of `control` names `sim`).

/// One sample instant's delivery: a reading, or nothing (the sample was lost).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// When the sample was taken, s after launch.
    pub t_s: f64,
    /// `None`: a dropout.
    pub reading: Option<Reading>,
}

/// The sensors' values at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Measured altitude (GPS or pressure altitude, with its noise, bias and drift), m.
    pub altitude_m: f64,
    /// Measured vertical speed (GPS Doppler), positive up, m/s.
    pub vertical_speed_m_s: f64,
    /// GPS position, degrees.
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// The ground under the measured position by the flight computer's terrain model, m (heights
    /// above ground are altitudes minus this).
    pub ground_m: f64,
}

#[cfg(test)]
mod tests {
    use super::{Measurement, Reading};
    use crate::control::estimation::StateEstimator;

    #[test]
    fn an_estimator_runs_on_a_measurement_alone() {
        let m = Measurement {
            t_s: 20.0,
            reading: Some(Reading {
                altitude_m: 140.0,
                vertical_speed_m_s: 7.0,
                latitude_deg: 39.0,
                longitude_deg: 105.0,
                ground_m: 0.0,
            }),
        };
        let mut estimator = StateEstimator::kalman(0.01, 10.0, 0.5);
        let estimate = estimator.step(&m);
        assert!(estimate.altitude_m > 0.0);
    }
}
