//! Statistics of Monte Carlo runs: percentiles and the landing footprint.

use crate::environment::airspace::LocalPlane;
use nalgebra::{Matrix2, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// 5th, 50th and 95th percentiles (nearest rank).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Percentiles {
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
}

fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    let k = ((p / 100.0 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

/// Percentiles of the finite values (None when there are none).
pub fn percentiles(values: impl Iterator<Item = f64>) -> Option<Percentiles> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(Percentiles { p5: nearest_rank(&v, 5.0), p50: nearest_rank(&v, 50.0), p95: nearest_rank(&v, 95.0) })
}

/// A covariance ellipse on the ground: semi-axes (km) and the azimuth of the major axis (° from north).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Ellipse {
    pub semi_major_km: f64,
    pub semi_minor_km: f64,
    pub major_axis_azimuth_deg: f64,
}

impl Ellipse {
    /// `n` + 1 points around the ellipse (closed: the last equals the first), km east/north of its
    /// centre.
    pub fn points(&self, n: usize) -> Vec<(f64, f64)> {
        let th = self.major_axis_azimuth_deg.to_radians();
        // Major axis direction (east, north) = (sin az, cos az).
        let (ux, uy) = (th.sin(), th.cos());
        (0..=n)
            .map(|k| (k as f64 * 2.0 * std::f64::consts::PI / n as f64).sin_cos())
            .map(|(s, c)| {
                (
                    self.semi_major_km * c * ux - self.semi_minor_km * s * uy,
                    self.semi_major_km * c * uy + self.semi_minor_km * s * ux,
                )
            })
            .collect()
    }
}

/// The landing footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Footprint {
    pub landed_runs: usize,
    pub mean_lat_deg: f64,
    pub mean_lon_deg: f64,
    /// Covariance of the landing points, km² (east-east, east-north, north-north).
    pub covariance_km2: [f64; 3],
    pub sigma1: Ellipse,
    pub sigma2: Ellipse,
    /// Radius around the mean landing point holding 95 % of the landings, km.
    pub radius95_km: f64,
}

/// The footprint of landing points (lat, lon in degrees); None with fewer than two points.
pub fn footprint(points: &[(f64, f64)]) -> Option<Footprint> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mean_lat = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_lon = points.iter().map(|p| p.1).sum::<f64>() / n;
    let plane = LocalPlane::new(mean_lat, mean_lon);
    let xy: Vec<[f64; 2]> = points.iter().map(|p| plane.project(p.0, p.1)).collect();
    let (mx, my) = (xy.iter().map(|p| p[0]).sum::<f64>() / n, xy.iter().map(|p| p[1]).sum::<f64>() / n);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in &xy {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let (sxx, sxy, syy) = (sxx / (n - 1.0), sxy / (n - 1.0), syy / (n - 1.0));
    let eig = SymmetricEigen::new(Matrix2::new(sxx, sxy, sxy, syy));
    let (imax, imin) = if eig.eigenvalues[0] >= eig.eigenvalues[1] { (0, 1) } else { (1, 0) };
    let axis = eig.eigenvectors.column(imax);
    let azimuth = axis[0].atan2(axis[1]).to_degrees().rem_euclid(180.0);
    let ellipse = |k: f64| Ellipse {
        semi_major_km: k * eig.eigenvalues[imax].max(0.0).sqrt(),
        semi_minor_km: k * eig.eigenvalues[imin].max(0.0).sqrt(),
        major_axis_azimuth_deg: azimuth,
    };
    let mut r: Vec<f64> = xy.iter().map(|p| ((p[0] - mx).powi(2) + (p[1] - my).powi(2)).sqrt()).collect();
    r.sort_by(f64::total_cmp);
    Some(Footprint {
        landed_runs: points.len(),
        mean_lat_deg: mean_lat,
        mean_lon_deg: mean_lon,
        covariance_km2: [sxx, sxy, syy],
        sigma1: ellipse(1.0),
        sigma2: ellipse(2.0),
        radius95_km: nearest_rank(&r, 95.0),
    })
}
