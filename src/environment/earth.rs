//! WGS-84 Earth: radii of curvature, normal gravity with height, and geodesics on the ellipsoid.

/// WGS-84 semi-major axis, m (NIMA TR8350.2).
pub const A_M: f64 = 6_378_137.0;
/// WGS-84 first eccentricity squared (NIMA TR8350.2).
pub const E2: f64 = 6.694_379_990_14e-3;
/// WGS-84 flattening (NIMA TR8350.2).
pub const F: f64 = 1.0 / 298.257_223_563;
/// Somigliana equatorial normal gravity, m/s² (NIMA TR8350.2 eq 4-1).
const GAMMA_E: f64 = 9.780_325_335_9;
/// Somigliana constant k (NIMA TR8350.2 eq 4-1).
const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// m = ω²a²b/GM (NIMA TR8350.2 Table 3.3).
const M_RATIO: f64 = 0.003_449_786_506_84;
/// Mean Earth radius used for view factors and the horizon dip, m (docs/MODEL.md §2.3–2.4).
pub const MEAN_RADIUS_M: f64 = 6_371_000.0;

/// Largest |latitude| the model flies at, degrees. The wind equations (eqs 45–48) divide by
/// cos(latitude); beyond this the longitude rate is more than 11× the eastward wind over the radius
/// and a track near the pole is better integrated in another form, so a flight that reaches it ends
/// with outcome `polar_limit` and a scenario may not launch beyond it.
pub const MAX_LATITUDE_DEG: f64 = 85.0;

/// A longitude in degrees brought into [−180, 180) (unchanged when it is already there).
pub fn normalize_lon_deg(lon_deg: f64) -> f64 {
    if (-180.0..180.0).contains(&lon_deg) {
        lon_deg
    } else {
        lon_difference_deg(lon_deg, 0.0)
    }
}

/// The longitude difference `lon_deg − from_deg` brought into [−180, 180), degrees.
pub fn lon_difference_deg(lon_deg: f64, from_deg: f64) -> f64 {
    (lon_deg - from_deg + 540.0).rem_euclid(360.0) - 180.0
}

/// A latitude with its sine and cosine, computed once for everything at one point (gravity, radii
/// of curvature, the Sun's elevation, the longitude rate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latitude {
    pub rad: f64,
    pub sin: f64,
    pub cos: f64,
}

impl Latitude {
    pub fn new(rad: f64) -> Self {
        let (sin, cos) = crate::numerics::sin_cos(rad);
        Self { rad, sin, cos }
    }
}

#[cfg(test)]
/// Meridian radius of curvature R_M, m (paper eq 26).
pub fn meridian_radius_m(latitude_rad: f64) -> f64 {
    meridian_radius_at(&Latitude::new(latitude_rad))
}

/// [`meridian_radius_m`] at a latitude whose sine is known.
pub fn meridian_radius_at(latitude: &Latitude) -> f64 {
    let s = latitude.sin;
    let w = 1.0 - E2 * s * s;
    A_M * (1.0 - E2) / (w * w.sqrt())
}

#[cfg_attr(not(feature = "output"), allow(dead_code, reason = "read by `output` (maps and plots) and the tests"))]
/// Normal (prime-vertical) radius of curvature R_N, m (paper eq 27).
pub fn normal_radius_m(latitude_rad: f64) -> f64 {
    normal_radius_at(&Latitude::new(latitude_rad))
}

/// [`normal_radius_m`] at a latitude whose sine is known.
pub fn normal_radius_at(latitude: &Latitude) -> f64 {
    let s = latitude.sin;
    A_M / (1.0 - E2 * s * s).sqrt()
}

/// WGS-84 normal gravity at latitude and height above the ellipsoid, m/s².
///
/// **[repair]** the paper's eq 29 is the surface value only; at 20 km that is 0.6 % too high. The
/// height correction is NIMA TR8350.2 eq 4-3.
pub fn gravity_m_s2(latitude_rad: f64, altitude_m: f64) -> f64 {
    gravity_at(&Latitude::new(latitude_rad), altitude_m)
}

/// [`gravity_m_s2`] at a latitude whose sine is known.
pub fn gravity_at(latitude: &Latitude, altitude_m: f64) -> f64 {
    let s2 = latitude.sin * latitude.sin;
    let surface = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt();
    let h = altitude_m / A_M;
    surface * (1.0 - 2.0 * h * (1.0 + F + M_RATIO - 2.0 * F * s2) + 3.0 * h * h)
}

/// Geodesic distance (m) and forward azimuth (degrees from north, 0–360) from point 1 to point 2 on
/// the WGS-84 ellipsoid (Karney's algorithm via geographiclib-rs).
/// The WGS-84 ellipsoid's geodesic coefficients, computed once (not at every distance).
static WGS84: std::sync::LazyLock<geographiclib_rs::Geodesic> =
    std::sync::LazyLock::new(geographiclib_rs::Geodesic::wgs84);

/// Largest relative difference between a geodesic on the WGS-84 ellipsoid and the great circle of
/// the mean-radius sphere between the same points (about 0.56 % for meridians near the poles or the
/// equator; doubled for margin), used to bound a distance before computing it exactly.
pub const SPHERE_DISTANCE_TOLERANCE: f64 = 0.012;

pub fn geodesic_inverse(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> (f64, f64) {
    use geographiclib_rs::InverseGeodesic;
    let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) = WGS84.inverse(lat1_deg, lon1_deg, lat2_deg, lon2_deg);
    (s12, azi1.rem_euclid(360.0))
}

/// Great-circle distance on the mean sphere (haversine), m.
pub fn haversine_m(lat1_rad: f64, lon1_rad: f64, lat2_rad: f64, lon2_rad: f64) -> f64 {
    let dlat = lat2_rad - lat1_rad;
    let dlon = lon2_rad - lon1_rad;
    let a = (dlat / 2.0).sin().powi(2) + lat1_rad.cos() * lat2_rad.cos() * (dlon / 2.0).sin().powi(2);
    2.0 * MEAN_RADIUS_M * a.sqrt().min(1.0).asin()
}

/// The unit vector from the Earth's centre through a point of the sphere: the farthest of many
/// points from one is the one whose vector has the smallest dot product with that point's (the
/// central angle grows as the dot product falls), which needs no arcsine per point.
#[inline]
pub fn unit_vector(lat_rad: f64, lon_rad: f64) -> [f64; 3] {
    let ((sl, cl), (so, co)) = (crate::numerics::sin_cos(lat_rad), crate::numerics::sin_cos(lon_rad));
    [cl * co, cl * so, sl]
}
