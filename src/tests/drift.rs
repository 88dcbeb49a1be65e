//! Horizontal drift in constant winds against the WGS-84 meridian arc and the loxodrome, computed
//! here from the ellipsoid's constants alone (no library geometry in the expected values).
//!
//! With constant wind components (u, v) the balloon holds a constant heading over the ground, so its
//! track is a loxodrome (rhumb line) on the ellipsoid:
//! - the distance gained along the meridian is ∫ v R_M/(R_M + z) dt (docs/MODEL.md §2.5: dφ/dt = v/(R_M + z),
//!   and a meridian arc element is R_M dφ), so the landing latitude is where the meridian arc length
//!   from the launch latitude equals that integral;
//! - on a loxodrome dλ = tan α dψ with ψ the isometric latitude, so the longitude gained is
//!   (u/v) (ψ(φ1) − ψ(φ0)) (the small altitude factors (R+z)/R differ between the two components by
//!   z (R_N − R_M)/R² ≈ 1e-5 of the displacement, about 5 m here).
//!
//! The altitude history z(t) is taken from the simulated samples: only the horizontal kinematics are
//! under test. A north wind that drifts the balloon south (a sign error), R_M and R_N swapped in either
//! rate, or a missing altitude term each move the landing by kilometres; the tolerances are metres to
//! tens of metres.

use crate::config::scenario_file::WindFile;
use crate::sim::flight::{simulate, SimOptions};
use crate::{FlightOutcome, Scenario, Strategy, Summary};

/// WGS-84 defining constants (NIMA TR8350.2 Table 3.1): a, 1/f; e² = f (2 − f).
const A: f64 = 6_378_137.0;
const INV_F: f64 = 298.257_223_563;

fn e2() -> f64 {
    let f = 1.0 / INV_F;
    f * (2.0 - f)
}

/// Meridian radius of curvature, written out by hand: R_M = a (1 − e²)/(1 − e² sin²φ)^(3/2).
fn r_m(phi: f64) -> f64 {
    let w = 1.0 - e2() * phi.sin().powi(2);
    A * (1.0 - e2()) / w.powf(1.5)
}

/// Meridian arc length from the equator, m: the classical series (e.g. Snyder, Map Projections — A
/// Working Manual, USGS 1987, eq 3-21), truncated after e⁸; the neglected terms are below 1 mm.
fn meridian_arc(phi: f64) -> f64 {
    let e2 = e2();
    let (e4, e6, e8) = (e2 * e2, e2 * e2 * e2, e2 * e2 * e2 * e2);
    let c0 = 1.0 - e2 / 4.0 - 3.0 * e4 / 64.0 - 5.0 * e6 / 256.0 - 175.0 * e8 / 16384.0;
    let c2 = 3.0 * e2 / 8.0 + 3.0 * e4 / 32.0 + 45.0 * e6 / 1024.0 + 105.0 * e8 / 4096.0;
    let c4 = 15.0 * e4 / 256.0 + 45.0 * e6 / 1024.0 + 525.0 * e8 / 16384.0;
    let c6 = 35.0 * e6 / 3072.0 + 175.0 * e8 / 12288.0;
    let c8 = 315.0 * e8 / 131072.0;
    A * (c0 * phi - c2 * (2.0 * phi).sin() + c4 * (4.0 * phi).sin() - c6 * (6.0 * phi).sin() + c8 * (8.0 * phi).sin())
}

/// The latitude whose meridian arc is `s` (Newton on meridian_arc, derivative R_M).
fn latitude_of_arc(s: f64, guess: f64) -> f64 {
    let mut phi = guess;
    for _ in 0..20 {
        phi -= (meridian_arc(phi) - s) / r_m(phi);
    }
    phi
}

/// Isometric latitude ψ = atanh(sin φ) − e atanh(e sin φ) (Snyder eq 3-7 in logarithmic form).
fn isometric(phi: f64) -> f64 {
    let e = e2().sqrt();
    phi.sin().atanh() - e * (e * phi.sin()).atanh()
}

struct Drift {
    summary: Summary,
    /// ∫ v R_M/(R_M + z) dt over the flight for v = 1 m/s: the meridian distance per m/s of north wind.
    ground_seconds: f64,
}

/// Flies the Table 1 balloon uncontrolled in a constant wind (u, v) and integrates R_M/(R_M + z) over
/// the samples (trapezoid, 10 s samples plus the final point).
fn fly_in_wind(u: f64, v: f64) -> Drift {
    let mut f = Scenario::embedded_default().to_file();
    f.wind = WindFile::Table { rows: vec![[0.0, u, v], [40_000.0, u, v]] };
    let sc = crate::tests::scenario_from_file("<drift test>", f).unwrap();
    let fl = simulate(&sc.setup, &Strategy::None {}, &SimOptions::default()).unwrap();
    let summary = Summary::new(&sc.setup, &fl).unwrap();
    assert_eq!(summary.outcome, FlightOutcome::Landed);
    let mut pts: Vec<(f64, f64, f64)> =
        fl.samples.iter().map(|s| (s.t_s, s.state.altitude_m, s.state.latitude_rad)).collect();
    pts.push((fl.final_time_s, fl.final_state.altitude_m, fl.final_state.latitude_rad));
    let g = |&(_, z, phi): &(f64, f64, f64)| r_m(phi) / (r_m(phi) + z);
    let ground_seconds = pts.windows(2).map(|w| 0.5 * (g(&w[0]) + g(&w[1])) * (w[1].0 - w[0].0)).sum();
    Drift { summary, ground_seconds }
}

#[test]
fn north_wind_lands_north_along_the_meridian_arc() {
    // v = 10 m/s from the south at all heights; the flight lasts ≈ 16.7 h, so ≈ 600 km north.
    let v = 10.0;
    let d = fly_in_wind(0.0, v);
    let phi0 = 39f64.to_radians();
    let s = meridian_arc(phi0) + v * d.ground_seconds;
    let phi1 = latitude_of_arc(s, phi0).to_degrees();
    let (lat, lon) = (d.summary.landing_lat_deg.unwrap(), d.summary.landing_lon_deg.unwrap());
    // 2e-5° of latitude is 2.2 m; R_M ↔ R_N in the latitude rate moves the landing by 0.37 % of 600 km
    // = 2.2 km, and a sign error by 1200 km.
    assert!(phi1 > 44.0 && phi1 < 45.0, "expected latitude {phi1}");
    assert!((lat - phi1).abs() < 2e-5, "landing latitude {lat}° vs meridian arc {phi1}°");
    // No east wind: the longitude does not move at all.
    assert!((lon - 105.0).abs() < 1e-9, "landing longitude {lon}");
    // Due north: geodesic azimuth 0 and range = meridian arc (on a meridian the geodesic is the arc).
    assert!(d.summary.azimuth_deg.min(360.0 - d.summary.azimuth_deg) < 1e-6, "azimuth {}", d.summary.azimuth_deg);
    assert!((d.summary.range_km * 1000.0 - v * d.ground_seconds).abs() < 1.0, "range {} km", d.summary.range_km);
}

#[test]
fn south_wind_lands_south() {
    // The mirror case, v = −10 m/s: the same arc length (the flight's altitude history differs only
    // through the Sun's position along the track), now southward.
    let v = -10.0;
    let d = fly_in_wind(0.0, v);
    let phi0 = 39f64.to_radians();
    let phi1 = latitude_of_arc(meridian_arc(phi0) + v * d.ground_seconds, phi0).to_degrees();
    assert!(phi1 > 33.0 && phi1 < 34.0, "expected latitude {phi1}");
    let lat = d.summary.landing_lat_deg.unwrap();
    assert!((lat - phi1).abs() < 2e-5, "landing latitude {lat}° vs meridian arc {phi1}°");
    assert!((d.summary.azimuth_deg - 180.0).abs() < 1e-6, "azimuth {}", d.summary.azimuth_deg);
}

#[test]
fn north_east_wind_lands_on_the_loxodrome() {
    // u = 8 m/s east, v = 6 m/s north (10 m/s toward azimuth atan2(8, 6) = 53.13°).
    let (u, v) = (8.0, 6.0);
    let d = fly_in_wind(u, v);
    let phi0 = 39f64.to_radians();
    // Latitude: the north component alone fixes the meridian arc gained.
    let phi1 = latitude_of_arc(meridian_arc(phi0) + v * d.ground_seconds, phi0);
    // Longitude: along the loxodrome Δλ = tan α Δψ with tan α = u/v (ground heading of the wind).
    let lon1 = 105.0 + (u / v * (isometric(phi1) - isometric(phi0))).to_degrees();
    let lat1 = phi1.to_degrees();
    let (lat, lon) = (d.summary.landing_lat_deg.unwrap(), d.summary.landing_lon_deg.unwrap());
    // Expected: about 360 km north and 480 km east, i.e. Δλ ≈ 5.5°. R_N → R_M in the longitude rate
    // changes Δλ by (R_N − R_M)/R ≈ 0.3 % (≈ 0.017°, 1.4 km); tolerances 2e-5° in latitude (2 m) and
    // 2e-4° in longitude (17 m: the altitude factors of the two components differ by ≈ 5 m here).
    assert!(lat1 > 42.0 && lat1 < 43.0 && lon1 > 110.0 && lon1 < 111.0, "expected {lat1}, {lon1}");
    assert!((lat - lat1).abs() < 2e-5, "landing latitude {lat}° vs meridian arc {lat1}°");
    assert!((lon - lon1).abs() < 2e-4, "landing longitude {lon}° vs loxodrome {lon1}°");
    // The same in metres, measured by the geodesic between the two points.
    let (miss_m, _) = crate::environment::earth::geodesic_inverse(lat, lon, lat1, lon1);
    assert!(miss_m < 30.0, "landing {miss_m} m from the loxodrome's end");
    // The geodesic from the launch to the loxodrome's end starts a little north of the loxodrome's
    // constant heading 53.13° (a geodesic bows poleward of a rhumb line; here by ≈ 1.8°), and is
    // shorter than the loxodrome's length √(1 + (u/v)²) × meridian arc gained.
    let heading = u.atan2(v).to_degrees();
    let az = d.summary.azimuth_deg;
    assert!(az < heading && az > heading - 3.0, "geodesic azimuth {az}° vs loxodrome heading {heading}°");
    let rhumb_km = (1.0 + (u / v).powi(2)).sqrt() * v * d.ground_seconds / 1000.0;
    assert!(
        d.summary.range_km < rhumb_km && d.summary.range_km > rhumb_km - 2.0,
        "{} vs {rhumb_km}",
        d.summary.range_km
    );
}

#[test]
fn wind_perturbation_veers_clockwise_and_picks_its_band() {
    // The dispersion model (environment::WindPerturbation doc): a positive rotation turns the direction
    // the wind blows toward clockwise seen from above. A 10 m/s wind toward the north (v = 10) turned by
    // +90° blows toward the east: (u, v) = (10, 0); by +30°: (10 sin 30°, 10 cos 30°) = (5, 8.660254).
    // Bands of 2 000 m: 5 000 m is in band 2 ([4 000, 6 000) m), whose extra factors apply there only.
    use crate::environment::WindPerturbation;
    let mut f = Scenario::embedded_default().to_file();
    f.wind = WindFile::Table { rows: vec![[0.0, 0.0, 10.0], [40_000.0, 0.0, 10.0]] };
    let mut sc = crate::tests::scenario_from_file("<perturbation test>", f).unwrap();
    let mut bands = vec![(1.0, 0.0); 20];
    bands[2] = (2.0, 60.0);
    sc.setup.environment.wind_perturbation = Some(WindPerturbation::new(1.5, 30.0, 2000.0, bands));
    let env = &sc.setup.environment;
    let w = |z: f64| env.air_and_wind(0.0, 0.68, 1.83, z).1;
    // Band 0 (1 000 m): 1.5 × 10 m/s turned 30°: (7.5, 12.990381).
    let a = w(1000.0);
    assert!((a.east_m_s - 7.5).abs() < 1e-9 && (a.north_m_s - 12.990_381).abs() < 1e-6, "{a:?}");
    // Band 2 (5 000 m): 1.5 × 2 × 10 = 30 m/s turned 30° + 60° = 90°: (30, 0).
    let b = w(5000.0);
    assert!((b.east_m_s - 30.0).abs() < 1e-9 && b.north_m_s.abs() < 1e-9, "{b:?}");
    // Just below band 2 (3 999 m) band 1 applies again.
    let c = w(3999.0);
    assert!((c.east_m_s - 7.5).abs() < 1e-9, "{c:?}");
}

/// The same rotation with a wind that has both components, (east, north) = (3, 4) m/s, so that each
/// product of the rotation is seen: turned 30° clockwise and scaled 1.5,
/// (1.5 (3 cos 30° + 4 sin 30°), 1.5 (4 cos 30° − 3 sin 30°)) = (6.897114, 2.946152) (by hand). And
/// the lead-time wind error adds σ times its band's draw, the band being ⌊z / band⌋ and σ linear in
/// the lead between its rows: at 1 500 m with 1 000 m bands, 1 h after the run (σ 1 m/s at 0 h, 3 m/s
/// at 2 h: 2 m/s), band 1's (1.5, 0.25) times 2 m/s, (3.0, 0.5).
#[test]
fn wind_perturbation_and_lead_time_error_act_on_east_and_north() {
    use crate::environment::{LeadTimeWindError, WindPerturbation};
    let mut f = Scenario::embedded_default().to_file();
    f.wind = WindFile::Table { rows: vec![[0.0, 3.0, 4.0], [40_000.0, 3.0, 4.0]] };
    let sc = crate::tests::scenario_from_file("<perturbation test>", f).unwrap();
    let mut turned = sc.setup.environment.clone();
    turned.wind_perturbation = Some(WindPerturbation::new(1.5, 30.0, 2000.0, vec![(1.0, 0.0)]));
    let a = turned.air_and_wind(0.0, 0.68, 1.83, 1000.0).1;
    assert!((a.east_m_s - 6.897_114).abs() < 1e-6 && (a.north_m_s - 2.946_152).abs() < 1e-6, "{a:?}");
    let mut erred = sc.setup.environment.clone();
    erred.wind_error = Some(LeadTimeWindError {
        run_unix_s: erred.launch_time.unix_seconds() - 3600.0,
        sd_by_lead: vec![(0.0, 1.0), (7200.0, 3.0)],
        band_m: 1000.0,
        bands: vec![(0.5, -1.0), (1.5, 0.25), (-2.0, 3.0)],
    });
    let b = erred.air_and_wind(0.0, 0.68, 1.83, 1500.0).1;
    assert!((b.east_m_s - 6.0).abs() < 1e-12 && (b.north_m_s - 4.5).abs() < 1e-12, "{b:?}");
    // An observed-wind correction is added to the forecast: at its observation (band 0, t = 100 s)
    // all of it, (2, −1): (3 + 2, 4 − 1) = (5, 3).
    let mut corrected = sc.setup.environment.clone();
    corrected.wind_correction = Some(std::sync::Arc::new(crate::environment::ambient::WindCorrection {
        band_m: 1000.0,
        bands: vec![Some((2.0, -1.0, 100.0))],
        memory_s: 1000.0,
        background: Vec::new(),
    }));
    let c = corrected.air_and_wind(100.0, 0.68, 1.83, 500.0).1;
    assert!((c.east_m_s - 5.0).abs() < 1e-12 && (c.north_m_s - 3.0).abs() < 1e-12, "{c:?}");
}

/// The GFS fields a flight reads, once each: the atmosphere and the wind on the same files share one
/// field (one entry); a scenario whose wind is not from GFS has the atmosphere's only.
#[test]
fn gfs_fields_lists_a_shared_field_once() {
    let sc = Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap();
    assert_eq!(sc.setup.environment.gfs_fields().len(), 1);
    let mut f = sc.to_file();
    f.wind = WindFile::Table { rows: vec![[0.0, 3.0, 4.0], [40_000.0, 3.0, 4.0]] };
    let own = Scenario::from_file_in(
        "<gfs atmosphere only>",
        f,
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios")),
    )
    .unwrap();
    assert_eq!(own.setup.environment.gfs_fields().len(), 1);
}
