//! A Monte Carlo over an ensemble: the footprint's spread follows the members' spread. The members
//! are GRIB2 files written here (`grib2::write`, simple packing): one horizontally uniform
//! atmosphere (USSA-1976 heights and temperatures on 26 isobaric levels) and one uniform wind of
//! 10 m/s east, 5 m/s north, the perturbed members shifting it by ±(4 east, 3 north) m/s. A balloon
//! moves with the wind, so a member's landing lies its shift times the flight time from the
//! control's (an analytic result independent of the flight model, to the curvature of the Earth over
//! ~100 km), and with no other dispersion the runs of one member land together: the footprint is a
//! segment along the shift's azimuth (53.13° = atan2(4, 3)) whose 1σ half-length is the standard
//! deviation of the members' offsets over the runs that drew them.

use crate::analysis::montecarlo::run::{run, run_one};
use crate::analysis::montecarlo::Report;
use crate::config::dispersions::{Dispersions, WindDispersion};
use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
use crate::environment::atmosphere::Ussa1976;
use crate::environment::earth::geodesic_inverse;
use crate::environment::time::UtcInstant;
use crate::environment::weather::grib2::write::{file, OutField, OutHeader};
use crate::environment::weather::grib2::LatLonGrid;
use crate::progress::Quiet;
use std::path::{Path, PathBuf};

const LEVELS_HPA: [f64; 26] = [
    1000.0, 975.0, 950.0, 925.0, 900.0, 850.0, 800.0, 750.0, 700.0, 650.0, 600.0, 550.0, 500.0, 450.0, 400.0, 350.0,
    300.0, 250.0, 200.0, 150.0, 100.0, 70.0, 50.0, 30.0, 20.0, 10.0,
];
const WIND: (f64, f64) = (10.0, 5.0);
/// (number, shift east, shift north), m/s.
const MEMBERS: [(u8, f64, f64); 3] = [(0, 0.0, 0.0), (1, 4.0, 3.0), (2, -4.0, -3.0)];

/// The geometric altitude where USSA-1976 has pressure `pa` (bisection).
fn altitude_of(pa: f64) -> f64 {
    let air = Ussa1976::default();
    let (mut lo, mut hi) = (-500.0, 80_000.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if air.at(mid).pressure_pa > pa {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A member file: 30–50 N, 95–125 E at 1°, valid at the launch (run 6 h before).
fn member_bytes(shift_east: f64, shift_north: f64, number: u8) -> Vec<u8> {
    let grid = LatLonGrid { ni: 31, nj: 21, lat0_deg: 50.0, lon0_deg: 95.0, dlat_deg: -1.0, dlon_deg: 1.0 };
    let launch = UtcInstant::parse("2011-01-15T12:00:00Z").unwrap().unix_seconds() as i64;
    let header = OutHeader { grid, reference_unix_s: launch - 6 * 3600, forecast_hour: 6, member: Some((number, 3)) };
    let air = Ussa1976::default();
    let n = grid.ni * grid.nj;
    let mut fields = Vec::new();
    for hpa in LEVELS_HPA {
        let h = altitude_of(hpa * 100.0);
        let uniform = |category, number, v: f64| OutField {
            category,
            number,
            surface_type: 100,
            surface_value: (hpa * 100.0) as u32,
            values: vec![v as f32; n],
        };
        fields.push(uniform(3, 5, Ussa1976::geopotential_m(h)));
        fields.push(uniform(0, 0, air.at(h).temperature_k));
        fields.push(uniform(2, 2, WIND.0 + shift_east));
        fields.push(uniform(2, 3, WIND.1 + shift_north));
    }
    file(&header, &fields)
}

struct Scratch(PathBuf);
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The example scenario's balloon at 40 N 110 E through the written members, and a mission on it.
fn mission(dir: &Path) -> Mission {
    let members: Vec<_> =
        MEMBERS.iter().map(|(k, _, _)| serde_json::json!({"number": k, "paths": [format!("m{k}.grib2")]})).collect();
    mission_with(dir, serde_json::json!({"kind": "ensemble", "members": members, "outside_time": "hold"}))
}

/// As [`mission`], the weather `src` (an `atmosphere` and `wind` block).
fn mission_with(dir: &Path, src: serde_json::Value) -> Mission {
    std::fs::create_dir_all(dir).unwrap();
    for (number, e, n) in MEMBERS {
        std::fs::write(dir.join(format!("m{number}.grib2")), member_bytes(e, n, number)).unwrap();
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("scenarios/gfs-2011-01-15.json")).unwrap()).unwrap();
    s["atmosphere"] = src.clone();
    s["wind"] = src;
    s["launch"]["longitude_deg"] = 110.0.into();
    s["time_limit_s"] = 21_600.0.into();
    std::fs::write(dir.join("scenario.json"), s.to_string()).unwrap();
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("strategies/mission-a.json")).unwrap()).unwrap();
    m["scenario"] = "scenario.json".into();
    m["requirements"]["airspace"] =
        serde_json::json!({"kind": "circle", "center_lat_deg": 40.0, "center_lon_deg": 110.0, "radius_km": 1000.0});
    m.as_object_mut().unwrap().remove("paper_mission");
    let path = dir.join("mission.json");
    std::fs::write(&path, m.to_string()).unwrap();
    Mission::from_path(&path).unwrap()
}

fn none() -> Dispersions {
    Dispersions {
        helium_mass_sd_kg: 0.0,
        launch_delay_sd_s: 0.0,
        wind_speed_scale_sd: 0.0,
        wind_direction_sd_deg: 0.0,
        wind_band_speed_sd: 0.0,
        wind_band_direction_sd_deg: 0.0,
        drag_scale_sd: 0.0,
        solar_absorptivity_sd: 0.0,
        ir_emissivity_sd: 0.0,
        valve_coefficient_sd: 0.0,
        ballast_rate_sd: 0.0,
        ..Dispersions::default()
    }
}

const PAPER: Strategy =
    Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 0.5 };

fn montecarlo(m: &Mission, d: &Dispersions, runs: usize) -> Report {
    run(m, &PAPER, d, runs, 7, &Quiet).unwrap()
}

#[test]
fn members_whose_winds_differ_by_a_known_shift_land_the_shift_times_the_flight_time_apart() {
    let dir = std::env::temp_dir().join(format!("zpb-ensemble-spread-{}", std::process::id()));
    let _scratch = Scratch(dir.clone());
    let m = mission(&dir);
    let r = montecarlo(&m, &none(), 60);
    assert_eq!(r.dispersions.wind, Some(WindDispersion::None), "an ensemble's generic wind dispersion is off");
    assert_eq!(r.by_member.iter().map(|b| b.member).collect::<Vec<_>>(), vec![0, 1, 2]);
    assert_eq!(r.by_member.iter().map(|b| b.runs).sum::<usize>(), 60);
    // Equal weights: each member drawn 20 ± 3σ of a binomial(60, 1/3) times.
    for b in &r.by_member {
        assert!((9..=31).contains(&b.runs), "member {} drew {} of 60 runs", b.member, b.runs);
    }
    // Every run landed, all with the same flight time (the members share the atmosphere).
    assert!(r.results.iter().all(|x| x.landing_lat_deg.is_some()), "{:?}", r.outcomes);
    let t = r.results[0].flight_time_s;
    assert!(r.results.iter().all(|x| (x.flight_time_s - t).abs() < 1.0), "flight times differ");
    let landing = |k: usize| {
        let f = r.by_member[k].footprint.as_ref().unwrap();
        // The runs of one member land on one point.
        assert!(f.sigma1.semi_major_km < 0.01, "member {k}: {:?}", f.sigma1);
        (f.mean_lat_deg, f.mean_lon_deg)
    };
    let control = landing(0);
    for k in [1, 2] {
        let (_, e, n) = MEMBERS[k];
        let p = landing(k);
        let (s, azimuth) = geodesic_inverse(control.0, control.1, p.0, p.1);
        let expected = (e * e + n * n).sqrt() * t;
        assert!((s / expected - 1.0).abs() < 0.01, "member {k}: {s:.0} m from the control, expected {expected:.0} m");
        let towards = e.atan2(n).to_degrees().rem_euclid(360.0);
        assert!((azimuth - towards).abs() < 1.0, "member {k}: azimuth {azimuth:.2}°, expected {towards:.2}°");
    }
    // The whole footprint: a segment along 53.13° whose 1σ half-length is the sample standard
    // deviation of the offsets (−d, 0, +d) over the runs (n − 1 in the denominator, as the report's).
    let d_km = 5.0 * t / 1000.0;
    let counts: Vec<f64> = r.by_member.iter().map(|b| b.runs as f64).collect();
    let offsets = [0.0, d_km, -d_km];
    let total: f64 = counts.iter().sum();
    let mean = counts.iter().zip(offsets).map(|(c, x)| c * x).sum::<f64>() / total;
    let var = counts.iter().zip(offsets).map(|(c, x)| c * (x - mean).powi(2)).sum::<f64>() / (total - 1.0);
    let f = r.footprint.as_ref().unwrap();
    assert!((f.sigma1.semi_major_km / var.sqrt() - 1.0).abs() < 0.01, "{:?} vs {:.2} km", f.sigma1, var.sqrt());
    assert!(f.sigma1.semi_minor_km < 0.01 * f.sigma1.semi_major_km, "{:?}", f.sigma1);
    assert!((f.sigma1.major_axis_azimuth_deg - 53.13).abs() < 1.0, "{:?}", f.sigma1);
    // A run's member comes from its own stream: one run replayed alone flies the same member.
    let again = montecarlo(&m, &none(), 60);
    assert_eq!(again.results, r.results);
    let one = run_one(&m, &PAPER, &none(), 7, 13).unwrap().0;
    assert_eq!(one.member, r.results[13].member);
    // The generic wind dispersion chosen on top of the members spreads each member's landings and
    // says that it counts the uncertainty twice.
    let fixed = Dispersions { wind: Some(WindDispersion::Fixed), wind_speed_scale_sd: 0.1, ..none() };
    let r2 = montecarlo(&m, &fixed, 30);
    assert!(r2.by_member.iter().all(|b| b.footprint.as_ref().is_none_or(|f| f.sigma1.semi_major_km > 1.0)));
    assert!(
        r2.warnings.iter().any(|w| w.code == crate::warning::WarningCode::EnsembleWindDispersion),
        "{:?}",
        r2.warnings
    );
}

/// The landings' standard deviations east and north, km (about their mean, n − 1).
fn spread_km(r: &Report) -> (f64, f64) {
    let f = r.footprint.as_ref().unwrap();
    (f.covariance_km2[0].sqrt(), f.covariance_km2[2].sqrt())
}

#[test]
fn the_lead_time_wind_error_spreads_landings_by_its_integral_over_the_flight() {
    use crate::config::dispersions::LeadError;
    let dir = std::env::temp_dir().join(format!("zpb-lead-time-{}", std::process::id()));
    let _scratch = Scratch(dir.clone());
    // The control member alone, as a GFS forecast (run 6 h before the launch, in its GRIB2 header).
    let m = mission_with(&dir, serde_json::json!({"kind": "gfs", "paths": ["m0.grib2"], "outside_time": "hold"}));
    let t = montecarlo(&m, &none(), 2).results[0].flight_time_s;
    // One band over the whole flight (100 km): each run's error is one vector n·σ(lead), n standard
    // normal per component, so the landing moves by n·∫σ dt; with the rows below σ per component
    // grows linearly from 0 at the launch (lead 6 h) to 4/√2 m/s at lead 8 h, then holds:
    // ∫σ dt = 4/√2 · (3600 + (T − 7200)) m.
    let rows = vec![LeadError { lead_h: 6.0, rms_m_s: 0.0 }, LeadError { lead_h: 8.0, rms_m_s: 4.0 }];
    let d = Dispersions {
        wind: Some(WindDispersion::LeadTime),
        wind_band_m: 100_000.0,
        wind_error_by_lead: rows,
        ..none()
    };
    let runs = 400;
    let r = montecarlo(&m, &d, runs);
    assert!(t > 7200.0 && r.results.iter().all(|x| x.landing_lat_deg.is_some()), "{t} s, {:?}", r.outcomes);
    let expected_km = 4.0 / 2f64.sqrt() * (3600.0 + (t - 7200.0)) / 1000.0;
    // The sample standard deviation of 400 normal draws: within 3 × 1/√(2·400) = 10.6 % of the
    // true one (the flight times differ by the winds' effect on the sun and nothing else).
    let (east, north) = spread_km(&r);
    for (axis, sd) in [("east", east), ("north", north)] {
        assert!((sd / expected_km - 1.0).abs() < 0.106, "{axis}: {sd:.2} km, expected {expected_km:.2} km");
    }
    // The same error held at its launch value (0) moves nothing: the growth is what spreads them.
    let flat = Dispersions { wind_error_by_lead: vec![LeadError { lead_h: 6.0, rms_m_s: 0.0 }], ..d.clone() };
    let (e0, n0) = spread_km(&montecarlo(&m, &flat, 20));
    assert!(e0 < 1e-3 && n0 < 1e-3, "{e0} {n0}");
}

#[test]
fn a_lead_time_wind_error_given_beside_a_mission_without_a_forecast_run_is_an_error() {
    use crate::config::dispersions::LeadError;
    // Mission A flies the paper's wind fit: there is no forecast run to count the lead time from.
    let m = Mission::from_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies/mission-a.json")).unwrap();
    let d = Dispersions {
        wind: Some(WindDispersion::LeadTime),
        wind_error_by_lead: vec![LeadError { lead_h: 0.0, rms_m_s: 2.0 }],
        ..none()
    };
    let e = run(&m, &PAPER, &d, 2, 1, &Quiet).unwrap_err();
    assert_eq!(crate::tests::field(&e), "dispersions.wind", "{e}");
}

/// The atmosphere and the wind name one ensemble; where the wind's differs, the error names the key
/// that differs (it named `members` for every difference, though the members were the same).
#[test]
fn an_ensemble_named_twice_with_one_key_changed_names_that_key() {
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/ensemble-example.json")).unwrap(),
    )
    .unwrap();
    let at = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/")).join("changed.json");
    let other = |key: &str, value: serde_json::Value| {
        let mut v = v.clone();
        v["wind"][key] = value;
        crate::Scenario::from_json_at(&v.to_string(), &at).unwrap_err()
    };
    let here = v["wind"]["outside_time"].as_str().unwrap().to_string();
    let flipped = if here == "hold" { "error" } else { "hold" };
    for (key, value, shown) in [
        ("outside_time", serde_json::json!(flipped), flipped.to_string()),
        ("member", serde_json::json!(2), "2".to_string()),
        ("outside_box", serde_json::json!("error"), "error".to_string()),
        (
            "members",
            serde_json::json!([{ "number": 0, "paths": ["data/ensemble/member-00.grib2"] }]),
            "1 member".into(),
        ),
    ] {
        let e = other(key, value);
        let wanted = format!("wind.{key}");
        assert!(
            matches!(&e, crate::ZpbError::Invalid { field, value, .. } if *field == wanted && *value == shown),
            "{key}: {e}"
        );
    }
}
