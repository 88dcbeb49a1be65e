//! Airspace limits: a circle or a simple polygon on the ground, and the local plane used to linearise
//! landing points.

use crate::environment::earth::{self, MEAN_RADIUS_M};
use serde::{Deserialize, Serialize};

/// An airspace as written in a mission file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum AirspaceFile {
    Circle {
        center_lat_deg: f64,
        center_lon_deg: f64,
        radius_km: f64,
    },
    /// A closed ring of [lat_deg, lon_deg] vertices (the last equal to the first), not self-crossing.
    Polygon {
        vertices: Vec<[f64; 2]>,
    },
}

/// A local east/north plane (km) around an origin: equirectangular, accurate to ~0.1 % within 200 km.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPlane {
    lat0_deg: f64,
    lon0_deg: f64,
    cos_lat0: f64,
}

impl LocalPlane {
    pub fn new(lat0_deg: f64, lon0_deg: f64) -> Self {
        Self { lat0_deg, lon0_deg, cos_lat0: lat0_deg.to_radians().cos() }
    }
    /// The point (lat°, lon°) at (east km, north km): the inverse of [`LocalPlane::project`].
    pub fn unproject(&self, east_km: f64, north_km: f64) -> (f64, f64) {
        let k = MEAN_RADIUS_M / 1000.0;
        let lon = self.lon0_deg + (east_km / (k * self.cos_lat0)).to_degrees();
        (self.lat0_deg + (north_km / k).to_degrees(), earth::normalize_lon_deg(lon))
    }

    /// (east km, north km) of a point.
    pub fn project(&self, lat_deg: f64, lon_deg: f64) -> [f64; 2] {
        let k = MEAN_RADIUS_M / 1000.0;
        let dlon = earth::lon_difference_deg(lon_deg, self.lon0_deg);
        [dlon.to_radians() * self.cos_lat0 * k, (lat_deg - self.lat0_deg).to_radians() * k]
    }
}

/// A validated airspace.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Airspace {
    #[non_exhaustive]
    Circle { center_lat_deg: f64, center_lon_deg: f64, radius_km: f64 },
    #[non_exhaustive]
    Polygon {
        vertices: Vec<[f64; 2]>,
        plane: LocalPlane,
        /// Vertices in the plane (open ring).
        local: Vec<[f64; 2]>,
    },
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn segments_cross(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let d1 = cross(q1, q2, p1);
    let d2 = cross(q1, q2, p2);
    let d3 = cross(p1, p2, q1);
    let d4 = cross(p1, p2, q2);
    (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0) && d1 != 0.0 && d2 != 0.0 && d3 != 0.0 && d4 != 0.0
}

/// Distance (km) from a point to a segment in the plane.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 { (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let c = [a[0] + t * ab[0] - p[0], a[1] + t * ab[1] - p[1]];
    (c[0] * c[0] + c[1] * c[1]).sqrt()
}

/// Why an airspace is not valid; the message names the field and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AirspaceError {
    #[error("airspace.center_lat_deg = {0}: must be in [-89, 89]")]
    CenterLatitude(f64),
    #[error("airspace.center_lon_deg = {0}: must be in [-180, 360)")]
    CenterLongitude(f64),
    #[error("airspace.radius_km = {0}: must be in (0, 5000]")]
    Radius(f64),
    #[error("airspace.vertices has {0} points: a closed polygon needs at least 4 (3 corners and the first repeated)")]
    TooFewVertices(usize),
    #[error(
        "airspace.vertices[{index}] = [{lat_deg}, {lon_deg}]: latitude must be in [-89, 89], longitude in [-180, 360)"
    )]
    Vertex { index: usize, lat_deg: f64, lon_deg: f64 },
    #[error("airspace.vertices: the polygon is not closed (the last vertex must repeat the first)")]
    NotClosed,
    #[error("airspace.vertices: edges {0} and {1} cross; the polygon must be simple")]
    EdgesCross(usize, usize),
    #[error("airspace.vertices: the polygon has no area")]
    NoArea,
}

impl Airspace {
    /// Validates an airspace; errors name the field and the rule.
    pub fn new(file: &AirspaceFile) -> Result<Self, AirspaceError> {
        match *file {
            AirspaceFile::Circle { center_lat_deg, center_lon_deg, radius_km } => {
                if !(center_lat_deg.is_finite() && center_lat_deg.abs() <= 89.0) {
                    return Err(AirspaceError::CenterLatitude(center_lat_deg));
                }
                if !(center_lon_deg.is_finite() && (-180.0..360.0).contains(&center_lon_deg)) {
                    return Err(AirspaceError::CenterLongitude(center_lon_deg));
                }
                if !(radius_km.is_finite() && radius_km > 0.0 && radius_km <= 5000.0) {
                    return Err(AirspaceError::Radius(radius_km));
                }
                Ok(Airspace::Circle { center_lat_deg, center_lon_deg, radius_km })
            }
            AirspaceFile::Polygon { ref vertices } => {
                if vertices.len() < 4 {
                    return Err(AirspaceError::TooFewVertices(vertices.len()));
                }
                for (index, v) in vertices.iter().enumerate() {
                    if !(v[0].is_finite() && v[0].abs() <= 89.0 && v[1].is_finite() && (-180.0..360.0).contains(&v[1]))
                    {
                        return Err(AirspaceError::Vertex { index, lat_deg: v[0], lon_deg: v[1] });
                    }
                }
                if vertices.first() != vertices.last() {
                    return Err(AirspaceError::NotClosed);
                }
                let ring = &vertices[..vertices.len() - 1];
                let n = ring.len();
                // The centre: longitudes taken relative to the first vertex, so that a polygon across the
                // antimeridian (170° E … 170° W) is centred on it, not on the far side of the Earth.
                let lon_ref = ring[0][1];
                let (clat, clon) = (
                    ring.iter().map(|v| v[0]).sum::<f64>() / n as f64,
                    lon_ref + ring.iter().map(|v| earth::lon_difference_deg(v[1], lon_ref)).sum::<f64>() / n as f64,
                );
                let plane = LocalPlane::new(clat, clon);
                let local: Vec<[f64; 2]> = ring.iter().map(|v| plane.project(v[0], v[1])).collect();
                for i in 0..n {
                    for j in i + 1..n {
                        let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                        if !adjacent && segments_cross(local[i], local[(i + 1) % n], local[j], local[(j + 1) % n]) {
                            return Err(AirspaceError::EdgesCross(i, j));
                        }
                    }
                }
                let area2: f64 = (0..n).map(|i| cross([0.0, 0.0], local[i], local[(i + 1) % n])).sum();
                if area2.abs() < 1e-9 {
                    return Err(AirspaceError::NoArea);
                }
                Ok(Airspace::Polygon { vertices: vertices.clone(), plane, local })
            }
        }
    }

    /// The boundary as a closed ring of (lat°, lon°) points (a circle as a 180-gon, from its north
    /// point), counterclockwise seen from above whatever the order of a polygon's vertices in the
    /// mission file: the exterior-ring orientation of RFC 7946 §3.1.6 and of KML's outer boundary.
    pub fn boundary(&self) -> Vec<(f64, f64)> {
        match self {
            Airspace::Circle { center_lat_deg, center_lon_deg, radius_km } => {
                let plane = LocalPlane::new(*center_lat_deg, *center_lon_deg);
                // North, then west: east = −r sin θ, north = r cos θ turns counterclockwise.
                (0..=180)
                    .map(|k| (k as f64 * 2.0 * std::f64::consts::PI / 180.0).sin_cos())
                    .map(|(s, c)| plane.unproject(-radius_km * s, radius_km * c))
                    .collect()
            }
            Airspace::Polygon { vertices, local, .. } => {
                let n = local.len();
                let area2: f64 = (0..n).map(|i| cross([0.0, 0.0], local[i], local[(i + 1) % n])).sum();
                let ring = vertices.iter().map(|v| (v[0], v[1]));
                if area2 > 0.0 {
                    ring.collect()
                } else {
                    ring.rev().collect()
                }
            }
        }
    }

    /// Signed clearance (km) of a point: positive inside, by how far it is from the boundary; negative
    /// outside, by how far it lies beyond it.
    pub fn clearance_km(&self, lat_deg: f64, lon_deg: f64) -> f64 {
        match self {
            Airspace::Circle { center_lat_deg, center_lon_deg, radius_km } => {
                radius_km - earth::geodesic_inverse(*center_lat_deg, *center_lon_deg, lat_deg, lon_deg).0 / 1000.0
            }
            Airspace::Polygon { plane, local, .. } => {
                let p = plane.project(lat_deg, lon_deg);
                let n = local.len();
                let mut inside = false;
                let mut dist = f64::INFINITY;
                for i in 0..n {
                    let (a, b) = (local[i], local[(i + 1) % n]);
                    if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
                        inside = !inside;
                    }
                    dist = dist.min(segment_distance(p, a, b));
                }
                if inside {
                    dist
                } else {
                    -dist
                }
            }
        }
    }

    /// Lower and upper bounds on [`Self::clearance_km`] from the great-circle distance (a circle's
    /// geodesic is within `earth::SPHERE_DISTANCE_TOLERANCE` of it, plus 1 m); exact for polygons.
    pub fn clearance_bounds_km(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        match self {
            Airspace::Circle { center_lat_deg, center_lon_deg, radius_km } => {
                let d_km = earth::haversine_m(
                    center_lat_deg.to_radians(),
                    center_lon_deg.to_radians(),
                    lat_deg.to_radians(),
                    lon_deg.to_radians(),
                ) / 1000.0;
                let spread = earth::SPHERE_DISTANCE_TOLERANCE * d_km + 1e-3;
                (radius_km - d_km - spread, radius_km - d_km + spread)
            }
            Airspace::Polygon { .. } => {
                let c = self.clearance_km(lat_deg, lon_deg);
                (c, c)
            }
        }
    }

    /// The smallest [`Self::clearance_km`] over points (lat°, lon°), computing the geodesic only
    /// for the points whose bounds allow them to be the smallest: the same number as the minimum
    /// over every point, for a fraction of the cost (issue 11: the geodesics of every 10 s sample
    /// were 40 % of a Monte Carlo run).
    pub fn min_clearance_km(&self, points: &[(f64, f64)]) -> f64 {
        let bounds: Vec<(f64, f64)> = points.iter().map(|&(la, lo)| self.clearance_bounds_km(la, lo)).collect();
        let best_upper = bounds.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
        points
            .iter()
            .zip(&bounds)
            .filter(|(_, b)| b.0 <= best_upper)
            .map(|(&(la, lo), _)| self.clearance_km(la, lo))
            .fold(f64::INFINITY, f64::min)
    }

    /// The airspace as convex constraints in a local plane: for a circle its centre and radius; for a
    /// polygon the half-planes n·x ≤ c of its convex hull (a non-convex polygon is checked exactly on
    /// the simulated trajectory; only the linearised step uses the hull).
    pub(crate) fn convex_form(&self, plane: &LocalPlane) -> ConvexAirspace {
        match self {
            Airspace::Circle { center_lat_deg, center_lon_deg, radius_km } => {
                ConvexAirspace::Disc { center: plane.project(*center_lat_deg, *center_lon_deg), radius_km: *radius_km }
            }
            Airspace::Polygon { vertices, .. } => {
                let pts: Vec<[f64; 2]> =
                    vertices[..vertices.len() - 1].iter().map(|v| plane.project(v[0], v[1])).collect();
                let hull = convex_hull(&pts);
                let m = hull.len();
                let halfplanes = (0..m)
                    .map(|i| {
                        let (a, b) = (hull[i], hull[(i + 1) % m]);
                        // Counter-clockwise hull: the interior is on the left; outward normal (dy, −dx).
                        let nrm = [b[1] - a[1], -(b[0] - a[0])];
                        let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1]).sqrt();
                        let nrm = [nrm[0] / len, nrm[1] / len];
                        (nrm, nrm[0] * a[0] + nrm[1] * a[1])
                    })
                    .collect();
                ConvexAirspace::HalfPlanes(halfplanes)
            }
        }
    }
}

/// Convex constraints on a landing point x (km, local plane).
#[derive(Debug, Clone, PartialEq)]
pub enum ConvexAirspace {
    /// ‖x − center‖ ≤ radius.
    Disc { center: [f64; 2], radius_km: f64 },
    /// n·x ≤ c for each (n, c), n of unit length.
    HalfPlanes(Vec<([f64; 2], f64)>),
}

/// Andrew's monotone chain, counter-clockwise.
fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(
    AirspaceFile => "airspace",
);

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Airspace {
        Airspace::new(&AirspaceFile::Polygon {
            vertices: vec![[38.5, 104.5], [38.5, 105.5], [39.5, 105.5], [39.5, 104.5], [38.5, 104.5]],
        })
        .unwrap()
    }

    #[test]
    fn polygon_clearance_sign_and_size() {
        let sq = square();
        // The centre is ~0.5° of latitude (55.6 km on the mean sphere) from the north/south edges and
        // 0.5° of longitude × cos 39° (43.2 km) from the east/west edges: the nearer is 43.2 km.
        let c = sq.clearance_km(39.0, 105.0);
        assert!((c - 43.2).abs() < 0.3, "{c}");
        assert!(sq.clearance_km(40.0, 105.0) < 0.0);
    }

    #[test]
    fn invalid_polygons_are_rejected() {
        let open = AirspaceFile::Polygon { vertices: vec![[38.5, 104.5], [38.5, 105.5], [39.5, 105.5], [39.5, 104.5]] };
        assert_eq!(Airspace::new(&open), Err(AirspaceError::NotClosed));
        let bow = AirspaceFile::Polygon {
            vertices: vec![[38.5, 104.5], [39.5, 105.5], [38.5, 105.5], [39.5, 104.5], [38.5, 104.5]],
        };
        assert!(matches!(Airspace::new(&bow), Err(AirspaceError::EdgesCross(..))));
        let circle = AirspaceFile::Circle { center_lat_deg: 39.0, center_lon_deg: 105.0, radius_km: 0.0 };
        assert_eq!(Airspace::new(&circle), Err(AirspaceError::Radius(0.0)));
    }

    #[test]
    fn hull_halfplanes_contain_the_vertices() {
        let sq = square();
        let plane = LocalPlane::new(39.0, 105.0);
        if let ConvexAirspace::HalfPlanes(hp) = sq.convex_form(&plane) {
            assert_eq!(hp.len(), 4);
            let inside = plane.project(39.0, 105.0);
            for (n, c) in &hp {
                assert!(n[0] * inside[0] + n[1] * inside[1] < *c);
            }
        } else {
            panic!("polygon gives half-planes");
        }
    }
}
