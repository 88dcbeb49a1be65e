//! Planning inside a non-convex polygon airspace (the convex hull the linearised step uses, against
//! lines derived by hand; the planned trajectory inside the polygon by an independent point-in-polygon
//! test), and reproducibility of the planner and the Monte Carlo across rayon thread counts.

use crate::analysis::montecarlo;
use crate::config::dispersions::Dispersions;
use crate::config::mission::{Mission, MissionFile};
use crate::environment::airspace::{ConvexAirspace, LocalPlane};
use crate::planner::optimize::{plan, PlanResult};
use crate::sim::flight::{simulate, SimOptions};

/// The polygon, [lat, lon] counter-clockwise, closed: a pentagon around the launch (39 N, 105 E) with
/// a notch cut into its north-east side at (39.1, 105.3) — a reflex vertex, so the polygon is not
/// convex. Mission A drifts south-east to about (38.74, 105.41), clear of the notch.
const POLYGON: [[f64; 2]; 7] = [
    [38.4, 104.6], // SW
    [38.4, 105.8], // SE
    [39.2, 105.8], // NE
    [39.1, 105.3], // notch (reflex)
    [39.4, 104.9], // apex
    [39.2, 104.6], // W
    [38.4, 104.6], // SW again (closed)
];

/// Mission A (fixed timing: valve 30 min after float, closed and ballast from 10 km) with the polygon
/// airspace and two free ballast bands (10 km → 5 km, 5 km → ground), so that the planner's
/// finite differences run in parallel.
fn polygon_mission() -> Mission {
    mission_with(&POLYGON)
}

fn mission_with(polygon: &[[f64; 2]]) -> Mission {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["requirements"]["airspace"] = serde_json::json!({"kind": "polygon", "vertices": polygon});
    v["decisions"]["ballast_rate"] = serde_json::json!(
        {"bands": {"lower_edges_m": [5000], "rates_kg_s": [{"free": [0, 5]}, {"free": [0, 5]}]}}
    );
    let file: MissionFile = serde_json::from_value(v).unwrap();
    Mission::from_file(
        "polygon-mission.json",
        file,
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies")),
    )
    .unwrap()
}

/// Point in polygon by the crossing number in (lon, lat) degrees. The planner's local plane is
/// equirectangular (x ∝ Δlon, y ∝ Δlat), an affine map of degrees, so insideness is the same in both.
fn inside(lat: f64, lon: f64) -> bool {
    inside_of(&POLYGON, lat, lon)
}

fn inside_of(polygon: &[[f64; 2]], lat: f64, lon: f64) -> bool {
    let mut crossings = 0;
    for w in polygon.windows(2) {
        let ([y1, x1], [y2, x2]) = (w[0], w[1]);
        if (y1 > lat) != (y2 > lat) {
            let x_at = x1 + (lat - y1) / (y2 - y1) * (x2 - x1);
            if lon < x_at {
                crossings += 1;
            }
        }
    }
    crossings % 2 == 1
}

#[test]
fn hull_half_planes_match_hand_derived_lines() {
    // Local plane at the launch (39 N, 105 E), mean radius 6371 km: k = 6371 π/180 = 111.194927 km per
    // degree of latitude and k cos 39° = 111.194927 × 0.777146 = 86.414688 km per degree of longitude.
    // Vertices (x, y) km: SW (−0.4 kx, −0.6 k), SE (0.8 kx, −0.6 k), NE (0.8 kx, 0.2 k),
    // notch (0.3 kx, 0.1 k), apex (−0.1 kx, 0.4 k), W (−0.4 kx, 0.2 k).
    // The notch lies left of NE → apex (cross product (−0.9 kx)(−0.1 k) − (0.2 k)(−0.5 kx) = 0.19 k kx
    // > 0), inside the hull, which is SW, SE, NE, apex, W. Its edges, outward normal n and n·x ≤ c:
    //   south  SW → SE: n = (0, −1), c = 0.6 k = 66.716956
    //   east   SE → NE: n = (1, 0),  c = 0.8 kx = 69.131751
    //   NE → apex, d = (−0.9 kx, 0.2 k) = (−77.773219, 22.238985): n = (0.2 k, 0.9 kx)/80.890334
    //          = (0.274928, 0.961465), c = n·NE = 0.34 k kx/80.890334 = 40.388231
    //   apex → W, d = (−0.3 kx, −0.2 k) = (−25.924406, −22.238985): n = (−0.2 k, 0.3 kx)/34.156219
    //          = (−0.651096, 0.758995), c = n·apex = 0.14 k kx/34.156219 = 39.384994
    //   west   W → SW: n = (−1, 0), c = 0.4 kx = 34.565875
    let expected: [([f64; 2], f64); 5] = [
        ([0.0, -1.0], 66.716_956),
        ([1.0, 0.0], 69.131_751),
        ([0.274_928, 0.961_465], 40.388_231),
        ([-0.651_096, 0.758_995], 39.384_994),
        ([-1.0, 0.0], 34.565_875),
    ];
    let m = polygon_mission();
    let plane = LocalPlane::new(39.0, 105.0);
    let ConvexAirspace::HalfPlanes(hp) = m.airspace().convex_form(&plane) else {
        panic!("a polygon gives half-planes")
    };
    assert_eq!(hp.len(), 5, "the reflex vertex is not a hull vertex: {hp:?}");
    for (n, c) in expected {
        let found = hp
            .iter()
            .any(|(hn, hc)| (hn[0] - n[0]).abs() < 2e-6 && (hn[1] - n[1]).abs() < 2e-6 && (hc - c).abs() < 2e-5);
        assert!(found, "no half-plane n = {n:?}, c = {c} in {hp:?}");
    }
    // The notch vertex is strictly inside the hull (0.19 k kx/80.890334 = 22.57 km inside NE → apex).
    let notch = plane.project(39.1, 105.3);
    let slack = hp.iter().map(|(n, c)| c - (n[0] * notch[0] + n[1] * notch[1])).fold(f64::INFINITY, f64::min);
    assert!((slack - 0.19 * 111.194_927 * 86.414_688 / 80.890_334).abs() < 1e-3, "notch slack {slack}");
}

#[test]
fn the_notch_is_outside_the_airspace_though_inside_its_hull() {
    // (39.2 N, 105.3 E): above the notch vertex (39.1) but below the hull edge NE → apex, which at
    // 105.3 E is at 39.2 + 0.2 × 0.5/0.9 = 39.311 N. Outside the polygon: negative clearance.
    let m = polygon_mission();
    assert!(!inside(39.2, 105.3));
    assert!(m.airspace().clearance_km(39.2, 105.3) < 0.0);
    // The launch is inside. The polygon's clearance is measured in its own plane at the vertices'
    // centroid (38.95 N, 105.16667 E), where k cos 38.95° = 111.194927 × 0.777695 = 86.475722 km/°.
    // The nearest edge is notch → apex (the others are 28.2 km or more away): direction
    // d = (−0.4 kx, 0.3 k) = (−34.590289, 33.358478), |d| = 48.054928; from the notch to the launch
    // w = (−0.3 kx, −0.1 k) = (−25.942717, −11.119493); distance |d × w|/|d|
    // = |(−34.590289)(−11.119493) − (33.358478)(−25.942717)|/48.054928 = (384.6265 + 865.4095)/48.054928
    // = 26.0126 km (the foot of the perpendicular falls on the edge, 23 % along it).
    assert!(inside(39.0, 105.0));
    let c = m.airspace().clearance_km(39.0, 105.0);
    assert!((c - 26.0126).abs() < 1e-3, "launch clearance {c} km");
}

#[test]
fn planned_flight_stays_inside_the_non_convex_polygon() {
    let m = polygon_mission();
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    assert!(p.feasible, "{:?}", p.binding);
    let (lat, lon) = (p.summary.landing_lat_deg.unwrap(), p.summary.landing_lon_deg.unwrap());
    assert!(inside(lat, lon), "landing ({lat}, {lon}) outside the polygon");
    // Every sample of the planned flight, re-flown from the written strategy, inside the polygon.
    let f = simulate(&m.scenario.setup, &p.strategy, &SimOptions::default()).unwrap();
    for s in &f.samples {
        let (la, lo) = (s.state.latitude_rad.to_degrees(), s.state.longitude_rad.to_degrees());
        assert!(inside(la, lo), "at {} s the flight is at ({la}, {lo}), outside the polygon", s.t_s);
    }
    assert!(p.summary.landing_speed_m_s.unwrap() <= 1.0);
}

#[test]
fn landing_in_a_notch_is_a_missed_airspace_requirement() {
    // A notch cut into the east side with its tip at (38.74, 105.3), between the edges
    // (38.4, 105.8) → tip → (39.0, 105.8). At 105.4073 E those edges are at 38.74 − 0.34 × 0.1073/0.5
    // = 38.667 N and 38.74 + 0.26 × 0.1073/0.5 = 38.796 N, so Mission A's landing near
    // (38.7356, 105.4073) lies in the notch: inside the convex hull (a rectangle 38.4–39.4 N,
    // 104.6–105.8 E) that the linearised step uses, outside the polygon. The ballast rates cannot
    // carry it out of the notch, so the plan must say the airspace requirement is missed.
    let notched: [[f64; 2]; 7] =
        [[38.4, 104.6], [38.4, 105.8], [38.74, 105.3], [39.0, 105.8], [39.4, 105.8], [39.4, 104.6], [38.4, 104.6]];
    let m = mission_with(&notched);
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    let (lat, lon) = (p.summary.landing_lat_deg.unwrap(), p.summary.landing_lon_deg.unwrap());
    assert!(!inside_of(&notched, lat, lon), "landing ({lat}, {lon}) expected in the notch");
    assert!((38.4..39.4).contains(&lat) && (104.6..105.8).contains(&lon), "and inside the hull");
    let plane = LocalPlane::new(39.0, 105.0);
    let ConvexAirspace::HalfPlanes(hp) = m.airspace().convex_form(&plane) else { panic!() };
    let x = plane.project(lat, lon);
    assert!(hp.iter().all(|(n, c)| n[0] * x[0] + n[1] * x[1] <= *c), "hull half-planes hold at the landing");
    assert!(!p.feasible);
    assert!(p.binding.iter().any(|b| b.starts_with("airspace_clearance_km")), "{:?}", p.binding);
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(f)
}

#[test]
fn planner_gives_identical_plans_with_one_and_two_threads() {
    let m = polygon_mission();
    let one: PlanResult = with_threads(1, || plan(&m, &crate::progress::Quiet).unwrap());
    let two: PlanResult = with_threads(2, || plan(&m, &crate::progress::Quiet).unwrap());
    assert_eq!(one, two);
    assert_eq!(serde_json::to_string(&one).unwrap(), serde_json::to_string(&two).unwrap());
    // Two free rates: the finite differences did run side by side.
    assert!(one.evaluations > 20, "{} flights", one.evaluations);
}

#[test]
fn montecarlo_of_the_polygon_plan_is_identical_with_one_and_two_threads() {
    // The planned multi-band timed strategy (ballast scaled per band) and the polygon clearance.
    let m = polygon_mission();
    let p = plan(&m, &crate::progress::Quiet).unwrap();
    let d = Dispersions::default();
    let run = || montecarlo::run(&m, &p.strategy, &d, 12, 7, &crate::progress::Quiet).unwrap();
    let one = with_threads(1, run);
    let two = with_threads(2, run);
    assert_eq!(one.results, two.results);
    assert_eq!(serde_json::to_string(&one).unwrap(), serde_json::to_string(&two).unwrap());
}
