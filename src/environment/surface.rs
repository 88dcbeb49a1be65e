//! Land or water under a point: Natural Earth's 1:50m land polygons (public domain), vendored as
//! TopoJSON from the npm package world-atlas 2.0.2 (`data/natural-earth/`, see its README), decoded
//! once on first use.
//!
//! The land file does not carve lakes: a point on a lake (Lake Geneva, the Great Lakes) is land; the
//! Caspian Sea is water (a hole in Eurasia's polygon). Point in polygon is the crossing-number test
//! in the plane of (longitude, latitude) on rings made continuous in longitude (a ring that crosses
//! the antimeridian, as Eurasia does at Chukotka, spans past 180° and is tested at lon and lon ± 360);
//! Antarctica's ring runs along its cut at ±180° and −89.999°, which closes it in the plane.

use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Natural Earth 1:50m land (world-atlas 2.0.2 `land-50m.json`), TopoJSON.
const LAND_50M_TOPOJSON: &str = include_str!("../../data/natural-earth/land-50m.json");

/// What is under a point: land or water (sea, or a hole in the land polygons).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    Land,
    Water,
}

impl Surface {
    pub fn as_str(self) -> &'static str {
        match self {
            Surface::Land => "land",
            Surface::Water => "water",
        }
    }
}

/// A ring of (longitude, latitude) degrees, closed (first point repeated at the end), with its box.
#[derive(Debug, Clone, PartialEq)]
struct Ring {
    points: Vec<(f64, f64)>,
    lon_min: f64,
    lon_max: f64,
    lat_min: f64,
    lat_max: f64,
}

impl Ring {
    fn new(points: Vec<(f64, f64)>) -> Self {
        let (mut lon_min, mut lon_max, mut lat_min, mut lat_max) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in &points {
            lon_min = lon_min.min(x);
            lon_max = lon_max.max(x);
            lat_min = lat_min.min(y);
            lat_max = lat_max.max(y);
        }
        Self { points, lon_min, lon_max, lat_min, lat_max }
    }

    /// Whether the point, or its copy 360° east or west, is inside (rings may reach past ±180°).
    fn contains(&self, lon: f64, lat: f64) -> bool {
        [lon, lon + 360.0, lon - 360.0].into_iter().any(|x| self.contains_planar(x, lat))
    }

    /// Crossing-number test in the plane (a horizontal ray toward +longitude).
    fn contains_planar(&self, lon: f64, lat: f64) -> bool {
        if lat < self.lat_min || lat > self.lat_max || lon < self.lon_min || lon > self.lon_max {
            return false;
        }
        let mut inside = false;
        for w in self.points.windows(2) {
            let ((x1, y1), (x2, y2)) = (w[0], w[1]);
            if (y1 > lat) != (y2 > lat) && lon < x1 + (lat - y1) * (x2 - x1) / (y2 - y1) {
                inside = !inside;
            }
        }
        inside
    }
}

/// A polygon: its outer ring and holes.
#[derive(Debug, Clone, PartialEq)]
struct Polygon {
    rings: Vec<Ring>,
}

impl Polygon {
    /// Even–odd over all rings: inside the outer ring and outside every hole.
    fn contains(&self, lon: f64, lat: f64) -> bool {
        self.rings.iter().filter(|r| r.contains(lon, lat)).count() % 2 == 1
    }
}

/// Land polygons.
#[derive(Debug, Clone, PartialEq)]
pub struct LandPolygons {
    polygons: Vec<Polygon>,
}

/// A TopoJSON topology (the parts this reader uses; see the TopoJSON specification §2).
#[derive(Deserialize)]
struct Topology {
    transform: Transform,
    /// Quantized, delta-encoded positions per arc.
    arcs: Vec<Vec<[i64; 2]>>,
    objects: std::collections::BTreeMap<String, Geometry>,
}

#[derive(Deserialize)]
struct Transform {
    scale: [f64; 2],
    translate: [f64; 2],
}

#[derive(Deserialize)]
#[serde(tag = "type")]
#[allow(clippy::enum_variant_names)] // the names are TopoJSON's `type` values
enum Geometry {
    GeometryCollection { geometries: Vec<Geometry> },
    Polygon { arcs: Vec<Vec<i64>> },
    MultiPolygon { arcs: Vec<Vec<Vec<i64>>> },
}

/// Problems decoding a TopoJSON file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TopoJsonError {
    #[error("not TopoJSON: {0}")]
    Json(String),
    #[error("arc index {0} is out of range")]
    ArcIndex(i64),
    #[error("object `{0}` is missing")]
    NoObject(String),
}

impl LandPolygons {
    /// Decodes the polygons of object `object` of a quantized TopoJSON topology: arcs are
    /// delta-decoded (each position adds to the previous one) and mapped through the transform; a
    /// ring joins its arcs (a negative index ~i is arc i reversed), dropping the point each arc
    /// shares with the previous one.
    pub fn from_topojson(text: &str, object: &str) -> Result<Self, TopoJsonError> {
        let topo: Topology = serde_json::from_str(text).map_err(|e| TopoJsonError::Json(e.to_string()))?;
        let [sx, sy] = topo.transform.scale;
        let [tx, ty] = topo.transform.translate;
        let arcs: Vec<Vec<(f64, f64)>> = topo
            .arcs
            .iter()
            .map(|arc| {
                let (mut x, mut y) = (0i64, 0i64);
                arc.iter()
                    .map(|d| {
                        x += d[0];
                        y += d[1];
                        (x as f64 * sx + tx, y as f64 * sy + ty)
                    })
                    .collect()
            })
            .collect();
        let ring = |indices: &[i64]| -> Result<Ring, TopoJsonError> {
            let mut pts: Vec<(f64, f64)> = Vec::new();
            for &i in indices {
                let k = if i < 0 { !i } else { i };
                let arc = arcs.get(k as usize).ok_or(TopoJsonError::ArcIndex(i))?;
                let skip = usize::from(!pts.is_empty());
                if i < 0 {
                    pts.extend(arc.iter().rev().skip(skip));
                } else {
                    pts.extend(arc.iter().skip(skip));
                }
            }
            if pts.first() != pts.last() {
                if let Some(&p) = pts.first() {
                    pts.push(p);
                }
            }
            Ok(Ring::new(unwrap_longitudes(pts)))
        };
        let mut polygons = Vec::new();
        fn walk(
            g: &Geometry,
            ring: &dyn Fn(&[i64]) -> Result<Ring, TopoJsonError>,
            out: &mut Vec<Polygon>,
        ) -> Result<(), TopoJsonError> {
            let polygon = |rings: &[Vec<i64>]| -> Result<Polygon, TopoJsonError> {
                Ok(Polygon { rings: rings.iter().map(|r| ring(r)).collect::<Result<_, _>>()? })
            };
            match g {
                Geometry::GeometryCollection { geometries } => {
                    for g in geometries {
                        walk(g, ring, out)?;
                    }
                }
                Geometry::Polygon { arcs } => out.push(polygon(arcs)?),
                Geometry::MultiPolygon { arcs } => {
                    for p in arcs {
                        out.push(polygon(p)?);
                    }
                }
            }
            Ok(())
        }
        let g = topo.objects.get(object).ok_or_else(|| TopoJsonError::NoObject(object.to_string()))?;
        walk(g, &ring, &mut polygons)?;
        Ok(Self { polygons })
    }

    /// Natural Earth 1:50m land, decoded once.
    pub fn natural_earth_50m() -> &'static LandPolygons {
        static LAND: OnceLock<LandPolygons> = OnceLock::new();
        LAND.get_or_init(|| {
            LandPolygons::from_topojson(LAND_50M_TOPOJSON, "land").expect("the vendored land-50m.json decodes (tested)")
        })
    }

    /// Land or water at a point (degrees; any longitude, brought into [−180, 180)).
    pub fn surface_at(&self, lat_deg: f64, lon_deg: f64) -> Surface {
        let lon = crate::environment::earth::normalize_lon_deg(lon_deg);
        if self.polygons.iter().any(|p| p.contains(lon, lat_deg)) {
            Surface::Land
        } else {
            Surface::Water
        }
    }

    /// Number of rings (outer rings and holes).
    pub fn ring_count(&self) -> usize {
        self.polygons.iter().map(|p| p.rings.len()).sum()
    }

    /// The land rings clipped to a latitude/longitude box, as closed rings of (longitude, latitude)
    /// degrees in the box's own longitude frame: `lon_min < lon_max` may reach beyond ±180 (a box
    /// across the antimeridian, e.g. 170..190), and the rings are shifted by ±360° to meet it. Each
    /// ring is clipped to the box (Sutherland–Hodgman), so filling them fills the land inside the box;
    /// the clipped edges that run along the box's sides are not coastline (see [`on_box_edge`]).
    pub fn rings_in_box(&self, lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> Vec<Vec<(f64, f64)>> {
        let mut out = Vec::new();
        for ring in self.polygons.iter().flat_map(|p| p.rings.iter()) {
            for shift in [-360.0, 0.0, 360.0] {
                if ring.lon_max + shift < lon_min
                    || ring.lon_min + shift > lon_max
                    || ring.lat_max < lat_min
                    || ring.lat_min > lat_max
                {
                    continue;
                }
                let pts: Vec<(f64, f64)> = ring.points.iter().map(|&(x, y)| (x + shift, y)).collect();
                let clipped = clip_to_box(&pts, lat_min, lat_max, lon_min, lon_max);
                if clipped.len() >= 4 {
                    out.push(clipped);
                }
            }
        }
        out
    }
}

/// Makes a ring continuous in longitude. TopoJSON treats −180° and +180° as one meridian, so a ring
/// may cross it (Eurasia joined with the east end of Chukotka): each point is moved by ±360° to lie
/// within 180° of the previous one, and the ring then spans, e.g., −10…190°. A ring around a pole
/// (Antarctica) then ends 360° from where it started: it is closed through the pole (down its last
/// meridian to ±90°, along the pole's line, and up to its start), which makes it a plain polygon of
/// the plane 360° wide.
fn unwrap_longitudes(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    for k in 1..pts.len() {
        let prev = pts[k - 1].0;
        let mut x = pts[k].0;
        while x - prev > 180.0 {
            x -= 360.0;
        }
        while x - prev < -180.0 {
            x += 360.0;
        }
        pts[k].0 = x;
    }
    if let (Some(&a), Some(&b)) = (pts.first(), pts.last()) {
        if (a.0 - b.0).abs() > 1e-6 {
            let mean_lat = pts.iter().map(|p| p.1).sum::<f64>() / pts.len() as f64;
            let pole = if mean_lat < 0.0 { -90.0 } else { 90.0 };
            pts.extend([(b.0, pole), (a.0, pole), a]);
        }
    }
    pts
}

/// Whether the segment a–b runs along one side of the box (an edge made by clipping, not a coast).
pub fn on_box_edge(a: (f64, f64), b: (f64, f64), lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> bool {
    let eps = 1e-9;
    let same = |u: f64, v: f64, w: f64| (u - w).abs() < eps && (v - w).abs() < eps;
    same(a.0, b.0, lon_min) || same(a.0, b.0, lon_max) || same(a.1, b.1, lat_min) || same(a.1, b.1, lat_max)
}

/// Sutherland–Hodgman clipping of a closed ring against an axis-aligned box; returns a closed ring
/// (empty when nothing is left).
fn clip_to_box(ring: &[(f64, f64)], lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> Vec<(f64, f64)> {
    // The ring without its closing point.
    let mut pts: Vec<(f64, f64)> = ring[..ring.len().saturating_sub(1)].to_vec();
    // Each side: (inside test, intersection of a segment with the side's line).
    type Side = (fn(f64, (f64, f64)) -> bool, fn(f64, (f64, f64), (f64, f64)) -> (f64, f64), f64);
    let at_x = |v: f64, a: (f64, f64), b: (f64, f64)| (v, a.1 + (b.1 - a.1) * (v - a.0) / (b.0 - a.0));
    let at_y = |v: f64, a: (f64, f64), b: (f64, f64)| (a.0 + (b.0 - a.0) * (v - a.1) / (b.1 - a.1), v);
    let sides: [Side; 4] = [
        (|v, p| p.0 >= v, at_x, lon_min),
        (|v, p| p.0 <= v, at_x, lon_max),
        (|v, p| p.1 >= v, at_y, lat_min),
        (|v, p| p.1 <= v, at_y, lat_max),
    ];
    for (inside, cut, v) in sides {
        if pts.is_empty() {
            break;
        }
        let mut next = Vec::with_capacity(pts.len() + 4);
        for k in 0..pts.len() {
            let (a, b) = (pts[(k + pts.len() - 1) % pts.len()], pts[k]);
            match (inside(v, a), inside(v, b)) {
                (true, true) => next.push(b),
                (true, false) => next.push(cut(v, a, b)),
                (false, true) => {
                    next.push(cut(v, a, b));
                    next.push(b);
                }
                (false, false) => {}
            }
        }
        pts = next;
    }
    if let Some(&p) = pts.first() {
        pts.push(p);
    }
    pts
}

/// Land or water at a point, on Natural Earth 1:50m land.
pub fn surface_at(lat_deg: f64, lon_deg: f64) -> Surface {
    LandPolygons::natural_earth_50m().surface_at(lat_deg, lon_deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit-square polygon with a square hole, written as quantized, delta-encoded TopoJSON.
    const SQUARE_WITH_HOLE: &str = r#"{"type":"Topology","transform":{"scale":[0.1,0.1],"translate":[-180,-90]},
        "objects":{"land":{"type":"GeometryCollection","geometries":[{"type":"Polygon","arcs":[[0,1],[-3]]}]}},
        "arcs":[[[0,0],[100,0],[0,100]],[[100,100],[-100,0],[0,-100]],[[20,20],[0,60],[60,0],[0,-60],[-60,0]]]}"#;

    #[test]
    fn decodes_delta_encoded_arcs_and_holes() {
        // Outer ring: arcs 0 and 1 from (−180, −90) by deltas of 10° (scale 0.1 × 100); the hole is
        // arc 2 reversed (~2 = −3). Hand-computed corners: outer (−180..−170, −90..−80), hole
        // (−178..−172, −88..−82).
        let land = LandPolygons::from_topojson(SQUARE_WITH_HOLE, "land").unwrap();
        assert_eq!(land.ring_count(), 2);
        assert_eq!(land.polygons[0].rings[0].points.len(), 5);
        assert_eq!(land.surface_at(-89.0, -179.0), Surface::Land);
        assert_eq!(land.surface_at(-85.0, -175.0), Surface::Water, "inside the hole");
        assert_eq!(land.surface_at(-85.0, -169.0), Surface::Water, "east of the square");
        // Longitude 541 is −179 + 720: brought into [−180, 180) first.
        assert_eq!(land.surface_at(-89.0, 541.0), Surface::Land);
        assert!(LandPolygons::from_topojson(SQUARE_WITH_HOLE, "countries").is_err());
    }

    #[test]
    fn clips_rings_to_a_box() {
        let land = LandPolygons::from_topojson(SQUARE_WITH_HOLE, "land").unwrap();
        // The box covers the square's west half: the outer ring clipped to −180..−175 (area 5° × 10°)
        // and the hole's west part.
        let rings = land.rings_in_box(-95.0, -75.0, -185.0, -175.0);
        assert_eq!(rings.len(), 2);
        let area = |r: &[(f64, f64)]| r.windows(2).map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1).sum::<f64>().abs() / 2.0;
        assert!((area(&rings[0]) - 50.0).abs() < 1e-9, "{}", area(&rings[0]));
        assert!((area(&rings[1]) - 18.0).abs() < 1e-9, "{}", area(&rings[1]));
        // Across the antimeridian: a box 175..185 meets the square shifted by +360 (180..190).
        let rings = land.rings_in_box(-95.0, -75.0, 175.0, 185.0);
        assert!(rings.iter().all(|r| r.iter().all(|p| p.0 >= 180.0 - 1e-9 && p.0 <= 185.0 + 1e-9)));
        assert!(!rings.is_empty());
    }
}
