//! The Kalman filter against analytic cases. Independent of the filter's code: the expected values
//! come from the truth written here in closed form, and from the discrete algebraic Riccati equation
//! of the same model solved by a fixed-point iteration written below with plain arrays.

use super::*;
use crate::control::measurement::Reading;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

fn transpose(a: &M3) -> M3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

fn reading(z: f64, v: f64) -> Option<Reading> {
    Some(Reading { altitude_m: z, vertical_speed_m_s: v, latitude_deg: 39.0, longitude_deg: 105.0, ground_m: 0.0 })
}

#[test]
fn constant_acceleration_truth_is_recovered_exactly() {
    // Truth z(t) = 100 + 5 t + ½ (−0.02) t², v(t) = 5 − 0.02 t: the filter's own motion model (constant
    // acceleration) holds exactly, so on noiseless samples its error obeys e' = (I − K H) F e and
    // decays to zero whatever the gains; the acceleration, never measured, is recovered too.
    let a = -0.02;
    let truth = |t: f64| (100.0 + 5.0 * t + 0.5 * a * t * t, 5.0 + a * t);
    let mut f = StateEstimator::kalman(0.001, 10.0, 0.5);
    let mut last = None;
    for k in 0..=300 {
        let t = 20.0 * k as f64;
        let (z, v) = truth(t);
        last = Some(f.step(&Measurement { t_s: t, reading: reading(z, v) }));
    }
    let e = last.unwrap();
    let (z, v) = truth(6000.0);
    assert!((e.altitude_m - z).abs() < 1e-6, "{} vs {z}", e.altitude_m);
    assert!((e.vertical_speed_m_s - v).abs() < 1e-8, "{} vs {v}", e.vertical_speed_m_s);
    assert!((e.vertical_acceleration_m_s2 - a).abs() < 1e-9, "{}", e.vertical_acceleration_m_s2);
    // Through a dropout the estimate is the constant-acceleration extrapolation.
    let d = f.step(&Measurement { t_s: 6020.0, reading: None });
    let (z, v) = truth(6020.0);
    assert!(!d.measured && (d.altitude_m - z).abs() < 1e-6 && (d.vertical_speed_m_s - v).abs() < 1e-8);
}

/// The steady-state prior covariance of the model, by iterating the Riccati recursion
/// P ← F (P − P Hᵀ (H P Hᵀ + R)⁻¹ H P) Fᵀ + Q to its fixed point (H picks altitude and speed, so
/// H P Hᵀ + R is the 2 × 2 upper-left block of P plus R, inverted by hand).
fn riccati_fixed_point(t: f64, jerk_sd: f64, sz: f64, sv: f64) -> M3 {
    let f = [[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]];
    let g = [t * t * t / 6.0, t * t / 2.0, t];
    let mut q = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            q[i][j] = g[i] * g[j] * jerk_sd * jerk_sd;
        }
    }
    let mut p = [[1e4, 0.0, 0.0], [0.0, 1e2, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..20_000 {
        let (s00, s01, s11) = (p[0][0] + sz * sz, p[0][1], p[1][1] + sv * sv);
        let det = s00 * s11 - s01 * s01;
        let si = [[s11 / det, -s01 / det], [-s01 / det, s00 / det]];
        // K = P Hᵀ S⁻¹ (3 × 2); posterior = P − K H P.
        let mut k = [[0.0; 2]; 3];
        for i in 0..3 {
            for j in 0..2 {
                k[i][j] = p[i][0] * si[0][j] + p[i][1] * si[1][j];
            }
        }
        let mut post = p;
        for i in 0..3 {
            for j in 0..3 {
                post[i][j] -= k[i][0] * p[0][j] + k[i][1] * p[1][j];
            }
        }
        let mut next = mul(&mul(&f, &post), &transpose(&f));
        for i in 0..3 {
            for j in 0..3 {
                next[i][j] += q[i][j];
            }
        }
        p = next;
    }
    p
}

#[test]
fn steady_state_covariance_solves_the_discrete_riccati_equation() {
    let (t, jerk, sz, sv) = (20.0, 0.002, 10.0, 0.5);
    let expected = riccati_fixed_point(t, jerk, sz, sv);
    let mut k = Kalman::new(jerk, sz, sv);
    for i in 0..2000 {
        let ti = t * i as f64;
        k.predict(ti);
        k.update(0.0, 0.0);
    }
    // The prior at the next sample is the Riccati solution.
    k.predict(t * 2000.0);
    let p = k.covariance();
    for i in 0..3 {
        for j in 0..3 {
            let rel = (p[i][j] - expected[i][j]).abs() / expected[i][i].sqrt() / expected[j][j].sqrt();
            assert!(rel < 1e-9, "P[{i}][{j}] = {} vs {}", p[i][j], expected[i][j]);
        }
    }
    // A check of scale: the prior speed variance exceeds the jerk's own contribution over one interval
    // ((σ_j T²/2)² = 0.16 (m/s)²), and the update brings it below one measurement's (0.25).
    assert!(expected[1][1] > (jerk * t * t / 2.0).powi(2));
    k.update(0.0, 0.0);
    assert!(k.covariance()[1][1] < sv * sv, "{}", k.covariance()[1][1]);
}

#[test]
fn the_covariance_is_the_error_covariance_when_the_noise_has_the_stated_variance() {
    // Known noise: truth with a piecewise-constant white jerk of the stated σ, altitude and speed
    // samples with the stated σ. Over many independent flights the spread of the estimation error
    // after 100 samples matches the filter's posterior variance (its claim about itself): the
    // sample variance of N = 2000 normal errors lies within ±3·sqrt(2/N) = ±9.5 % of the true one
    // with probability 0.997.
    let (t, jerk, sz, sv) = (20.0, 0.002, 10.0, 0.5);
    let n = 2000;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut normal = move || {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    };
    let (mut sum_z, mut sum_v) = (0.0, 0.0);
    let mut posterior = [[0.0; 3]; 3];
    for _ in 0..n {
        let mut k = Kalman::new(jerk, sz, sv);
        let (mut z, mut v, mut a) = (1000.0, 3.0, 0.0);
        for i in 0..=100 {
            if i > 0 {
                let j = jerk * normal();
                z += v * t + a * t * t / 2.0 + j * t * t * t / 6.0;
                v += a * t + j * t * t / 2.0;
                a += j * t;
            }
            k.predict(t * i as f64);
            k.update(z + sz * normal(), v + sv * normal());
        }
        let [ze, ve, _] = k.state().unwrap();
        sum_z += (ze - z).powi(2);
        sum_v += (ve - v).powi(2);
        posterior = k.covariance();
    }
    let (var_z, var_v) = (sum_z / n as f64, sum_v / n as f64);
    let tol = 3.0 * (2.0 / n as f64).sqrt();
    assert!((var_z / posterior[0][0] - 1.0).abs() < tol, "altitude {var_z} vs {}", posterior[0][0]);
    assert!((var_v / posterior[1][1] - 1.0).abs() < tol, "speed {var_v} vs {}", posterior[1][1]);
}

#[test]
fn the_low_pass_filter_is_the_first_order_recursion() {
    // α = T/(τ + T) = 20/80 = 0.25: 0 → 0.25·4 = 1 → 1 + 0.25·(4 − 1) = 1.75; a dropout holds it.
    let mut f = StateEstimator::low_pass(60.0);
    f.step(&Measurement { t_s: 0.0, reading: reading(0.0, 0.0) });
    assert_eq!(f.step(&Measurement { t_s: 20.0, reading: reading(10.0, 4.0) }).vertical_speed_m_s, 1.0);
    assert_eq!(f.step(&Measurement { t_s: 40.0, reading: reading(20.0, 4.0) }).vertical_speed_m_s, 1.75);
    let held = f.step(&Measurement { t_s: 60.0, reading: None });
    assert_eq!((held.vertical_speed_m_s, held.altitude_m), (1.75, 20.0));
}

#[test]
fn horizontal_velocity_from_fixes() {
    // 0.001° of latitude per 20 s north: 111.19 m / 20 s = 5.56 m/s (R = 6371 km); smoothed by the
    // first-order filter, it approaches it geometrically (1 − 0.7^k).
    let mut f = StateEstimator::low_pass(0.0);
    let mut e = None;
    for k in 0..40 {
        let r = Reading {
            altitude_m: 0.0,
            vertical_speed_m_s: 0.0,
            latitude_deg: 39.0 + 0.001 * k as f64,
            longitude_deg: 105.0,
            ground_m: 0.0,
        };
        e = Some(f.step(&Measurement { t_s: 20.0 * k as f64, reading: Some(r) }));
    }
    let (east, north) = e.unwrap().horizontal_velocity_m_s;
    let expected = 0.001f64.to_radians() * 6_371_000.0 / 20.0;
    // After 38 differences the filter is within 0.7^38 = 1.3e-6 of it.
    assert!(east.abs() < 1e-9 && (north - expected).abs() < 2e-6 * expected, "{east} {north} vs {expected}");
    let (lat, _) = e.unwrap().position_ahead_deg(200.0).unwrap();
    assert!((lat - (39.039 + 0.01)).abs() < 1e-6, "{lat}");
}
