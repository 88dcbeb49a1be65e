//! The kinematic profiles against analytic cases: a constant wind with north and east components
//! (the track is a rhumb line of the WGS-84 ellipsoid, its meridian arc the north wind × time), the
//! descent law at USSA-1976's published densities, the descent time by quadrature of the standard's
//! own formulas, exact stage ends, the step-size convergence, and the checks of the request.

use super::*;
use crate::config::scenario_file::WindFile;
use crate::environment::earth::{geodesic_inverse, E2};

/// The paper's scenario with a wind table and the ground at `ground_m`.
fn with_wind(rows: Vec<[f64; 3]>, ground_m: f64) -> Scenario {
    Scenario::embedded_default()
        .derive("test wind", |f| {
            f.wind = WindFile::Table { rows };
            f.ground.elevation_m = ground_m;
        })
        .unwrap()
}

fn t(text: &str) -> UtcInstant {
    UtcInstant::parse(text).unwrap()
}

fn launch(lat: f64, lon: f64, alt: Option<f64>) -> Launch {
    Launch { time: t("2019-08-08T16:00:00Z"), latitude_deg: lat, longitude_deg: lon, altitude_m: alt }
}

fn last(p: &Prediction) -> TrackPoint {
    *p.stages.last().unwrap().points.last().unwrap()
}

/// Isometric latitude of the WGS-84 ellipsoid: ψ = atanh(sin φ) − e atanh(e sin φ) (Snyder, *Map
/// Projections — A Working Manual*, USGS PP 1395, eq 3-7 in logarithmic form). Along a rhumb line
/// Δλ = tan(azimuth) Δψ.
fn isometric(lat_deg: f64) -> f64 {
    let (s, e) = (lat_deg.to_radians().sin(), E2.sqrt());
    s.atanh() - e * (e * s).atanh()
}

#[test]
fn a_constant_wind_with_north_and_east_components_drifts_wind_times_time() {
    // u = 10 m/s east, v = 5 m/s north for 6 h at (almost) ground level: the meridian arc is
    // v·T = 108 km exactly and the track is the rhumb line of azimuth atan2(u, v).
    let (u, v) = (10.0, 5.0);
    let sc = with_wind(vec![[-500.0, u, v], [86_000.0, u, v]], 0.0);
    let (lat0, lon0) = (45.0, 10.0);
    let hours = 6.0;
    let req = ProfileRequest {
        launch: launch(lat0, lon0, Some(0.0)),
        profile: Profile::Float {
            ascent_rate_m_s: 5.0,
            float_altitude_m: 1.0,
            stop: t("2019-08-08T16:00:00Z").plus_seconds(hours * 3600.0),
        },
    };
    let p = predict(&sc, &req).unwrap();
    let end = last(&p);
    assert_eq!(end.time, req.launch.time.plus_seconds(hours * 3600.0));
    // The latitude whose meridian arc from the launch is v·T (geographiclib, Karney's geodesics;
    // bisection).
    let north_m = v * hours * 3600.0;
    let (mut lo, mut hi) = (lat0, lat0 + 2.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if geodesic_inverse(lat0, lon0, mid, lon0).0 < north_m {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let lat1 = 0.5 * (lo + hi);
    let lon1 = lon0 + (u / v) * (isometric(lat1) - isometric(lat0)).to_degrees();
    // 1e-6° is 0.1 m north, 0.08 m east at 46° N (the float at 1 m changes the radii by 1.6e-7).
    assert!((end.latitude_deg - lat1).abs() < 1e-6, "lat {} vs {lat1}", end.latitude_deg);
    assert!((end.longitude_deg - lon1).abs() < 1e-6, "lon {} vs {lon1}", end.longitude_deg);
    // And the distance along the track is the wind speed × time: the rhumb line's length is the
    // meridian arc / cos(azimuth).
    let azimuth = u.atan2(v);
    assert!((north_m / azimuth.cos() - u.hypot(v) * hours * 3600.0).abs() < 1e-6);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
}

#[test]
fn the_descent_speed_at_altitude_is_the_sea_level_rate_scaled_by_the_density() {
    // USSA-1976 Table I densities at geometric altitudes (kg/m³), five significant digits.
    let table = [(0.0, 1.2250), (10_000.0, 4.1351e-1), (20_000.0, 8.8910e-2), (30_000.0, 1.8410e-2)];
    let sc = with_wind(vec![[0.0, 3.0, -4.0], [40_000.0, 3.0, -4.0]], 0.0);
    let env = &sc.setup.environment;
    let flyer = Flyer {
        env,
        epoch_unix_s: env.launch_time.unix_seconds(),
        step_s: STEP_S,
        gfs: None,
        profile_top_m: 40_000.0,
        counts: Counts::default(),
    };
    let v0 = 5.0;
    for (z, rho) in table {
        let p = Position { lat_rad: 0.7, lon_rad: 1.8, altitude_m: z };
        let [_, _, vz] = flyer.rates(env.launch_time.unix_seconds(), p, Vertical::Drag(v0));
        let by_hand = v0 * (1.2250_f64 / rho).sqrt();
        assert!((-vz / by_hand - 1.0).abs() < 1e-4, "at {z} m: {} vs {by_hand}", -vz);
        // The ascent's rate is the rate, whatever the air.
        assert_eq!(flyer.rates(0.0, p, Vertical::Rate(4.5))[2], 4.5);
    }
    assert_eq!(descent_speed_m_s(v0, SEA_LEVEL_DENSITY_KG_M3), v0);
}

/// The USSA-1976 density at geometric altitude `z` below 20 km, from the standard's own formulas
/// (NOAA-S/T 76-1562: geopotential H = r0 z/(r0 + z), r0 = 6 356 766 m; 0–11 km' T = 288.15 − 6.5 K/km',
/// P = 101 325 (T/288.15)^(g0/(R L)); 11–20 km' isothermal at 216.65 K from 22 632.06 Pa), written
/// here independently of `environment::atmosphere`.
fn ussa_density(z: f64) -> f64 {
    let (r0, g0, r) = (6_356_766.0, 9.806_65, 8_314.32 / 28.9644);
    let h = r0 * z / (r0 + z);
    let (t, p) = if h < 11_000.0 {
        let t = 288.15 - 0.0065 * h;
        (t, 101_325.0 * (t / 288.15_f64).powf(g0 / (r * 0.0065)))
    } else {
        (216.65, 22_632.06 * (-g0 * (h - 11_000.0) / (r * 216.65)).exp())
    };
    p / (r * t)
}

#[test]
fn the_descent_takes_the_time_the_density_law_gives() {
    // No wind, sea-level ground: descent from 20 km at v0 = 5 m/s. Expected time
    // ∫ dz / (v0 sqrt(ρ0/ρ(z))) by Simpson's rule on the standard's formulas.
    let sc = with_wind(vec![[0.0, 0.0, 0.0], [40_000.0, 0.0, 0.0]], 0.0);
    let v0 = 5.0;
    let req = ProfileRequest {
        launch: launch(39.0, 105.0, Some(0.0)),
        profile: Profile::Standard { ascent_rate_m_s: 4.0, burst_altitude_m: 20_000.0, descent_rate_m_s: v0 },
    };
    let p = predict(&sc, &req).unwrap();
    let (asc, des) = (&p.stages[0].points, &p.stages[1].points);
    let n = 20_000;
    let h = 20_000.0 / n as f64;
    let f = |z: f64| 1.0 / (v0 * (1.2250 / ussa_density(z)).sqrt());
    let simpson: f64 = (0..=n)
        .map(|k| {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * f(k as f64 * h)
        })
        .sum::<f64>()
        * h
        / 3.0;
    let took = des.last().unwrap().time.unix_seconds() - des[0].time.unix_seconds();
    assert!((took / simpson - 1.0).abs() < 1e-5, "descent {took} s vs {simpson} s");
    // The ascent is exact: 20 km at 4 m/s is 5000 s, ending at the burst altitude.
    let up = asc.last().unwrap();
    assert_eq!(up.altitude_m, 20_000.0);
    assert!((up.time.unix_seconds() - req.launch.time.unix_seconds() - 5000.0).abs() < 1e-6);
    // The descent starts where the ascent ended and ends on the ground; no drift without wind.
    assert_eq!(des[0], *up);
    let down = des.last().unwrap();
    assert!(down.altitude_m.abs() < 1e-9);
    assert!((down.latitude_deg - 39.0).abs() < 1e-12 && (down.longitude_deg - 105.0).abs() < 1e-12);
    // No step falls more than MAX_STEP_DROP_M, and none is longer than STEP_S.
    for w in des.windows(2) {
        assert!(w[0].altitude_m - w[1].altitude_m <= MAX_STEP_DROP_M + 1e-6);
        assert!(w[1].time.unix_seconds() - w[0].time.unix_seconds() <= STEP_S + 1e-9);
    }
}

#[test]
fn sixty_second_steps_land_where_five_second_steps_do() {
    // The paper's fitted winds (shear of several m/s per km): the landing converges with the step.
    let sc = Scenario::embedded_default();
    let req = ProfileRequest {
        launch: launch(39.0, 105.0, None),
        profile: Profile::Standard { ascent_rate_m_s: 5.0, burst_altitude_m: 30_000.0, descent_rate_m_s: 6.0 },
    };
    let coarse = last(&predict_with_step(&sc, &req, 60.0).unwrap());
    let fine = last(&predict_with_step(&sc, &req, 5.0).unwrap());
    let (d, _) = geodesic_inverse(coarse.latitude_deg, coarse.longitude_deg, fine.latitude_deg, fine.longitude_deg);
    assert!(d < 20.0, "60 s and 5 s steps land {d} m apart");
    // It drifted (the fit blows at tens of m/s) and landed on the scenario's ground.
    let (range, _) = geodesic_inverse(39.0, 105.0, fine.latitude_deg, fine.longitude_deg);
    assert!(range > 20_000.0, "{range}");
    assert_eq!(fine.altitude_m, sc.setup.environment.ground.elevation_m);
    // Above the fit's 32 km top the winds are held: a 35 km burst says so, as tawhiri does.
    let high = ProfileRequest {
        profile: Profile::Standard { ascent_rate_m_s: 5.0, burst_altitude_m: 35_000.0, descent_rate_m_s: 6.0 },
        ..req
    };
    let p = predict(&sc, &high).unwrap();
    let w = p.warnings.iter().find(|w| w.name == "altitude_too_high").expect("a warning");
    assert!(w.count > 0);
}

#[test]
fn longitudes_in_0_360_are_the_same_place() {
    let sc = Scenario::embedded_default();
    let prof = Profile::Standard { ascent_rate_m_s: 5.0, burst_altitude_m: 25_000.0, descent_rate_m_s: 5.0 };
    let west = predict(&sc, &ProfileRequest { launch: launch(39.0, -75.0, None), profile: prof }).unwrap();
    let east = predict(&sc, &ProfileRequest { launch: launch(39.0, 285.0, None), profile: prof }).unwrap();
    let (a, b) = (last(&west), last(&east));
    assert!((a.latitude_deg - b.latitude_deg).abs() < 1e-9);
    assert!((a.longitude_deg - b.longitude_deg).abs() < 1e-9);
    assert!((-180.0..180.0).contains(&b.longitude_deg));
}

#[test]
fn a_float_stops_at_the_stop_time_and_says_so_when_it_comes_first() {
    let sc = Scenario::embedded_default();
    let l = launch(39.0, 105.0, None);
    let req = |stop: &str| ProfileRequest {
        launch: l,
        profile: Profile::Float { ascent_rate_m_s: 5.0, float_altitude_m: 20_000.0, stop: t(stop) },
    };
    let p = predict(&sc, &req("2019-08-09T04:00:00Z")).unwrap();
    assert_eq!(p.stages.iter().map(|s| s.kind).collect::<Vec<_>>(), [StageKind::Ascent, StageKind::Float]);
    assert_eq!(last(&p).time, t("2019-08-09T04:00:00Z"));
    assert!(p.stages[1].points.iter().all(|q| q.altitude_m == 20_000.0));
    // Launch altitude left out: the scenario's ground.
    assert_eq!(p.launch_altitude_m, sc.setup.environment.ground.elevation_m);
    // A stop during the ascent: the float is one point, with a warning.
    let early = predict(&sc, &req("2019-08-08T16:10:00Z")).unwrap();
    assert_eq!(early.stages[1].points.len(), 1);
    assert!(early.warnings.iter().any(|w| w.name == "stopped_before_float"));
}

#[test]
fn out_of_range_requests_name_the_parameter_and_the_range() {
    let sc = Scenario::embedded_default();
    let std =
        |a: f64, b: f64, d: f64| Profile::Standard { ascent_rate_m_s: a, burst_altitude_m: b, descent_rate_m_s: d };
    let cases = [
        (launch(39.0, 105.0, None), std(0.0, 30_000.0, 5.0), "ascent_rate"),
        (launch(39.0, 105.0, None), std(f64::NAN, 30_000.0, 5.0), "ascent_rate"),
        (launch(39.0, 105.0, Some(2000.0)), std(5.0, 1000.0, 5.0), "burst_altitude"),
        (launch(39.0, 105.0, None), std(5.0, 70_000.0, 5.0), "burst_altitude"),
        (launch(39.0, 105.0, None), std(5.0, 30_000.0, -1.0), "descent_rate"),
        (launch(89.0, 105.0, None), std(5.0, 30_000.0, 5.0), "launch_latitude"),
        (launch(39.0, 360.0, None), std(5.0, 30_000.0, 5.0), "launch_longitude"),
        (launch(39.0, 105.0, Some(-600.0)), std(5.0, 30_000.0, 5.0), "launch_altitude"),
        (
            launch(39.0, 105.0, None),
            Profile::Float { ascent_rate_m_s: 5.0, float_altitude_m: 20_000.0, stop: t("2019-08-08T15:00:00Z") },
            "stop_datetime",
        ),
        (
            launch(39.0, 105.0, None),
            Profile::Float { ascent_rate_m_s: 5.0, float_altitude_m: 20_000.0, stop: t("2019-09-30T15:00:00Z") },
            "stop_datetime",
        ),
    ];
    for (l, prof, field) in cases {
        match predict(&sc, &ProfileRequest { launch: l, profile: prof }) {
            Err(e @ KinematicError::Invalid { .. }) => {
                let text = e.to_string();
                assert!(text.starts_with(field), "{field}: {text}");
                assert!(text.contains("must"), "{text}");
            }
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn the_dataset_of_a_gfs_scenario_is_its_model_run() {
    // scenarios/gfs-2011-01-15.json flies the GFS run of 2011-01-10 12 UTC, forecast hour 120 (the
    // file's name and scenarios/data/README.md say so).
    let sc = Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap();
    assert_eq!(dataset_time(&sc).to_string(), "2011-01-10T12:00:00Z");
    assert_eq!(dataset_time(&Scenario::embedded_default()).to_string(), "2019-08-08T16:00:00Z");
    let req = ProfileRequest {
        launch: Launch { time: t("2011-01-15T12:00:00Z"), latitude_deg: 40.0, longitude_deg: 105.0, altitude_m: None },
        profile: Profile::Standard { ascent_rate_m_s: 5.0, burst_altitude_m: 28_000.0, descent_rate_m_s: 5.0 },
    };
    let p = predict(&sc, &req).unwrap();
    let end = last(&p);
    // January jet over China: the landing is far east of the launch.
    assert!(end.longitude_deg > 106.0, "{end:?}");
    // Above the file's 10 hPa top (about 31 km) nothing was flown: no altitude warning.
    assert!(!p.warnings.iter().any(|w| w.name == "altitude_too_high"), "{:?}", p.warnings);
}
