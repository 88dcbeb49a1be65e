//! On-board state estimation from measurements only: a discrete Kalman filter on altitude, vertical
//! speed and vertical acceleration, or the first-order low-pass filter of the earlier controllers,
//! and the horizontal velocity from successive GPS fixes. Every trigger of a closed-loop strategy
//! (valve close, ballast start, float detection, termination) acts on the [`Estimate`].

use crate::control::measurement::Measurement;
use crate::environment::earth::{lon_difference_deg, MEAN_RADIUS_M};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

/// The estimated state at a sample instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub t_s: f64,
    pub altitude_m: f64,
    /// Positive up, m/s.
    pub vertical_speed_m_s: f64,
    pub vertical_acceleration_m_s2: f64,
    /// Variance of the vertical-speed estimate, (m/s)² (0 for the low-pass filter, which keeps none).
    pub vertical_speed_variance: f64,
    /// The last GPS fix, degrees (None before the first).
    pub position_deg: Option<(f64, f64)>,
    /// Horizontal velocity from successive fixes (east, north), m/s.
    pub horizontal_velocity_m_s: (f64, f64),
    /// The sample delivered a reading (false: a dropout, the estimate is predicted).
    pub measured: bool,
}

impl Estimate {
    /// The position predicted `dt_s` ahead along the horizontal velocity, degrees.
    pub fn position_ahead_deg(&self, dt_s: f64) -> Option<(f64, f64)> {
        let (lat, lon) = self.position_deg?;
        let (east, north) = self.horizontal_velocity_m_s;
        let dlat = (north * dt_s / MEAN_RADIUS_M).to_degrees();
        let dlon = (east * dt_s / (MEAN_RADIUS_M * lat.to_radians().cos().max(1e-6))).to_degrees();
        Some((lat + dlat, lon + dlon))
    }
}

/// Initial one-sigma uncertainty of the acceleration state, m/s² (a balloon at rest on the pad
/// accelerates by at most a few tenths of g·(free lift / mass); 0.5 m/s² covers it).
const INITIAL_ACCELERATION_SD_M_S2: f64 = 0.5;

/// The discrete Kalman filter: state x = (altitude, vertical speed, vertical acceleration), constant
/// acceleration between samples with a piecewise-constant white jerk of one-sigma `jerk_sd` over each
/// interval (F = [[1, T, T²/2], [0, 1, T], [0, 0, 1]], Q = G Gᵀ σ_j² with G = (T³/6, T²/2, T)), and
/// measurements of altitude and vertical speed (H = [[1, 0, 0], [0, 1, 0]], R = diag(σ_z², σ_v²)).
/// The update is in Joseph form, which keeps P symmetric and positive.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    /// The state, None before the first reading.
    x: Option<Vector3<f64>>,
    p: Matrix3<f64>,
    t_s: f64,
    jerk_var: f64,
    r: Matrix2<f64>,
}

/// A variance floor for the measurement noise, so that a noiseless sensor still gives an invertible
/// innovation covariance ((1 µm)², far below any sensor).
const MIN_VARIANCE: f64 = 1e-12;

impl Kalman {
    pub fn new(jerk_sd_m_s3: f64, altitude_noise_m: f64, vertical_speed_noise_m_s: f64) -> Self {
        Self {
            x: None,
            p: Matrix3::zeros(),
            t_s: 0.0,
            jerk_var: jerk_sd_m_s3 * jerk_sd_m_s3,
            r: Matrix2::new(
                (altitude_noise_m * altitude_noise_m).max(MIN_VARIANCE),
                0.0,
                0.0,
                (vertical_speed_noise_m_s * vertical_speed_noise_m_s).max(MIN_VARIANCE),
            ),
        }
    }

    /// The transition F and process noise Q over `dt_s`.
    pub fn transition(&self, dt_s: f64) -> (Matrix3<f64>, Matrix3<f64>) {
        let t = dt_s;
        let f = Matrix3::new(1.0, t, 0.5 * t * t, 0.0, 1.0, t, 0.0, 0.0, 1.0);
        let g = Vector3::new(t * t * t / 6.0, 0.5 * t * t, t);
        (f, g * g.transpose() * self.jerk_var)
    }

    /// Time update to `t_s`.
    pub fn predict(&mut self, t_s: f64) {
        let dt = t_s - self.t_s;
        if let (Some(x), true) = (self.x, dt > 0.0) {
            let (f, q) = self.transition(dt);
            self.x = Some(f * x);
            self.p = f * self.p * f.transpose() + q;
        }
        self.t_s = t_s;
    }

    /// Measurement update with an altitude and a vertical speed taken at the filter's time.
    pub fn update(&mut self, altitude_m: f64, vertical_speed_m_s: f64) {
        let y = Vector2::new(altitude_m, vertical_speed_m_s);
        let Some(x) = self.x else {
            // The first reading: the measurement itself, with its noise as the uncertainty.
            self.x = Some(Vector3::new(altitude_m, vertical_speed_m_s, 0.0));
            self.p = Matrix3::from_diagonal(&Vector3::new(
                self.r[(0, 0)],
                self.r[(1, 1)],
                INITIAL_ACCELERATION_SD_M_S2 * INITIAL_ACCELERATION_SD_M_S2,
            ));
            return;
        };
        let h = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let s = h * self.p * h.transpose() + self.r;
        let Some(s_inv) = s.try_inverse() else { return };
        let k = self.p * h.transpose() * s_inv;
        self.x = Some(x + k * (y - h * x));
        let i_kh = Matrix3::identity() - k * h;
        self.p = i_kh * self.p * i_kh.transpose() + k * self.r * k.transpose();
    }

    /// The state (altitude, vertical speed, acceleration), None before the first reading.
    pub fn state(&self) -> Option<[f64; 3]> {
        self.x.map(|x| [x[0], x[1], x[2]])
    }

    /// The state covariance.
    pub fn covariance(&self) -> [[f64; 3]; 3] {
        let p = &self.p;
        [[p[(0, 0)], p[(0, 1)], p[(0, 2)]], [p[(1, 0)], p[(1, 1)], p[(1, 2)]], [p[(2, 0)], p[(2, 1)], p[(2, 2)]]]
    }
}

/// The vertical-state filter of a controller.
#[derive(Debug, Clone, PartialEq)]
enum Vertical {
    /// The altitude as measured, the vertical speed through a first-order low-pass filter of time
    /// constant `tau_s` (the controllers before the Kalman filter).
    LowPass {
        tau_s: f64,
        altitude_m: Option<f64>,
        speed_m_s: Option<f64>,
        t_s: f64,
    },
    Kalman(Kalman),
}

/// How the horizontal velocity from two fixes is smoothed: the new difference quotient weighs this
/// much (a first-order filter over about three samples; GPS fixes are accurate to metres, the wind
/// changes over minutes).
const HORIZONTAL_SMOOTHING: f64 = 0.3;

/// A controller's state estimator: the vertical filter and the horizontal velocity from the fixes.
#[derive(Debug, Clone, PartialEq)]
pub struct StateEstimator {
    vertical: Vertical,
    last_fix: Option<(f64, f64, f64)>,
    horizontal_m_s: (f64, f64),
}

impl StateEstimator {
    /// The low-pass filter with time constant `tau_s` (0: the vertical speed as measured).
    pub fn low_pass(tau_s: f64) -> Self {
        Self::with(Vertical::LowPass { tau_s, altitude_m: None, speed_m_s: None, t_s: 0.0 })
    }

    /// The Kalman filter (see [`Kalman`]).
    pub fn kalman(jerk_sd_m_s3: f64, altitude_noise_m: f64, vertical_speed_noise_m_s: f64) -> Self {
        Self::with(Vertical::Kalman(Kalman::new(jerk_sd_m_s3, altitude_noise_m, vertical_speed_noise_m_s)))
    }

    fn with(vertical: Vertical) -> Self {
        Self { vertical, last_fix: None, horizontal_m_s: (0.0, 0.0) }
    }

    /// Takes one sample (a reading or a dropout) and returns the estimate at its time. Before the
    /// first reading the estimate is the pad at rest (altitude 0, speed 0).
    pub fn step(&mut self, m: &Measurement) -> Estimate {
        let t = m.t_s;
        let (altitude_m, vertical_speed_m_s, vertical_acceleration_m_s2, vertical_speed_variance) = match &mut self
            .vertical
        {
            Vertical::LowPass { tau_s, altitude_m, speed_m_s, t_s } => {
                if let Some(r) = m.reading {
                    let dt = (t - *t_s).max(0.0);
                    *altitude_m = Some(r.altitude_m);
                    *speed_m_s = Some(match *speed_m_s {
                        None => r.vertical_speed_m_s,
                        Some(prev) => prev + dt / (*tau_s + dt).max(f64::MIN_POSITIVE) * (r.vertical_speed_m_s - prev),
                    });
                    *t_s = t;
                }
                (altitude_m.unwrap_or(0.0), speed_m_s.unwrap_or(0.0), 0.0, 0.0)
            }
            Vertical::Kalman(k) => {
                k.predict(t);
                if let Some(r) = m.reading {
                    k.update(r.altitude_m, r.vertical_speed_m_s);
                }
                let [z, v, a] = k.state().unwrap_or([0.0; 3]);
                (z, v, a, k.covariance()[1][1])
            }
        };
        if let Some(r) = m.reading {
            if let Some((t0, lat0, lon0)) = self.last_fix {
                let dt = t - t0;
                if dt > 0.0 {
                    let north = (r.latitude_deg - lat0).to_radians() * MEAN_RADIUS_M / dt;
                    let east = lon_difference_deg(r.longitude_deg, lon0).to_radians()
                        * MEAN_RADIUS_M
                        * r.latitude_deg.to_radians().cos()
                        / dt;
                    let w = HORIZONTAL_SMOOTHING;
                    let (e0, n0) = self.horizontal_m_s;
                    self.horizontal_m_s = (e0 + w * (east - e0), n0 + w * (north - n0));
                }
            }
            self.last_fix = Some((t, r.latitude_deg, r.longitude_deg));
        }
        Estimate {
            t_s: t,
            altitude_m,
            vertical_speed_m_s,
            vertical_acceleration_m_s2,
            vertical_speed_variance,
            position_deg: self.last_fix.map(|(_, a, b)| (a, b)),
            horizontal_velocity_m_s: self.horizontal_m_s,
            measured: m.reading.is_some(),
        }
    }
}

#[cfg(test)]
mod tests;
