//! Monte Carlo: reproducibility across thread counts, replay, the zero-dispersion limit, and the
//! footprint statistics against hand computations.

use zpb::analysis::montecarlo;
use zpb::config::dispersions::Dispersions;
use zpb::config::mission::Mission;
use zpb::Strategy;

fn mission_a() -> Mission {
    Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap()
}

fn paper_a() -> Strategy {
    Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 }
}

#[test]
fn same_seed_same_numbers_with_one_thread_and_many() {
    let m = mission_a();
    let d = Dispersions::default();
    let run = || montecarlo::run(&m, &paper_a(), &d, 24, 42, &zpb::progress::Quiet).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(run);
    let many = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap().install(run);
    assert_eq!(one.results, many.results);
    assert_eq!(serde_json::to_string(&one).unwrap(), serde_json::to_string(&many).unwrap());
    let other = montecarlo::run(&m, &paper_a(), &d, 24, 43, &zpb::progress::Quiet).unwrap();
    assert_ne!(other.results, one.results);
    // Any run replays alone.
    let (r7, _) = montecarlo::run_one(&m, &paper_a(), &d, 42, 7).unwrap();
    assert_eq!(r7, one.results[7]);
}

#[test]
fn without_dispersion_every_run_is_the_nominal_flight() {
    let m = mission_a();
    let r = montecarlo::run(&m, &paper_a(), &Dispersions::none(), 5, 1, &zpb::progress::Quiet).unwrap();
    let (_, nominal) = zpb::fly(&m.scenario, &paper_a()).unwrap();
    for x in &r.results {
        assert_eq!(x.landing_lat_deg, nominal.landing_lat_deg);
        assert_eq!(x.landing_speed_m_s, nominal.landing_speed_m_s);
    }
    let f = r.footprint.unwrap();
    assert!(f.sigma1.semi_major_km < 1e-9 && f.radius95_km < 1e-9);
}

#[test]
fn footprint_matches_a_hand_computation() {
    // Four landings 3 km east/west and 1 km north/south of a centre: sample covariance
    // (n − 1 = 3) is diag(2·3²/3, 2·1²/3) = diag(6, 2/3) km², so the 1σ ellipse is √6 × √(2/3) km with its
    // major axis east–west (90°), the 2σ ellipse twice that, and every point lies within 3 km.
    let k = zpb::environment::earth::MEAN_RADIUS_M / 1000.0;
    let (lat0, lon0) = (39.0f64, 105.0f64);
    let dlat = |km: f64| (km / k).to_degrees();
    let dlon = |km: f64| (km / (k * lat0.to_radians().cos())).to_degrees();
    let pts = [(lat0, lon0 + dlon(3.0)), (lat0, lon0 - dlon(3.0)), (lat0 + dlat(1.0), lon0), (lat0 - dlat(1.0), lon0)];
    let f = montecarlo::footprint(&pts).unwrap();
    assert!((f.sigma1.semi_major_km - 6f64.sqrt()).abs() < 1e-3, "{f:?}");
    assert!((f.sigma1.semi_minor_km - (2.0f64 / 3.0).sqrt()).abs() < 1e-3);
    assert!((f.sigma1.major_axis_azimuth_deg - 90.0).abs() < 0.1);
    assert!((f.sigma2.semi_major_km - 2.0 * 6f64.sqrt()).abs() < 2e-3);
    assert!((f.radius95_km - 3.0).abs() < 1e-3);
    assert!((f.mean_lat_deg - lat0).abs() < 1e-9 && (f.mean_lon_deg - lon0).abs() < 1e-9);
}

#[test]
fn nearest_rank_percentiles() {
    let p = montecarlo::percentiles((1..=100).map(f64::from)).unwrap();
    assert_eq!((p.p5, p.p50, p.p95), (5.0, 50.0, 95.0));
    assert!(montecarlo::percentiles(std::iter::empty()).is_none());
}

#[test]
fn dispersions_are_validated() {
    let d = Dispersions { wind_speed_scale_sd: -0.1, ..Dispersions::default() };
    assert!(d.validate("m.json").unwrap_err().to_string().contains("dispersions.wind_speed_scale_sd"));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["dispersions"] = serde_json::json!({"helium_mass_sd_kg": 5.0, "gusts": 1});
    assert!(serde_json::from_value::<zpb::config::mission::MissionFile>(v)
        .unwrap_err()
        .to_string()
        .contains("unknown field `gusts`"));
}

#[test]
fn outcome_clusters_partition_the_runs_and_the_map_carries_them() {
    // Mission A's paper strategy at 1.05 kg/s (2.6 % above the 1.023 threshold): under dispersion some
    // runs climb back, some land directly. Every run belongs to exactly one cluster, and a cluster's
    // members are exactly the runs with its flags (re-ascent ⇔ `reascent`).
    let m = mission_a();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.05 };
    let r = montecarlo::run(&m, &s, &Dispersions::default(), 40, 3, &zpb::progress::Quiet).unwrap();
    let total: usize = r.clusters.iter().map(|c| c.runs).sum();
    assert_eq!(total, 40);
    let p: f64 = r.clusters.iter().map(|c| c.probability).sum();
    assert!((p - 1.0).abs() < 1e-12);
    let count = |k: montecarlo::ClusterKind| r.clusters.iter().find(|c| c.kind == k).unwrap().runs;
    let climbed = r.results.iter().filter(|x| x.reascent).count();
    assert_eq!(count(montecarlo::ClusterKind::Reascent), climbed);
    assert!(climbed > 0 && climbed < 40, "{climbed} of 40 climbed back: not a mixed case");
    let dir = std::env::temp_dir().join(format!("zpb-clusters-{}", std::process::id()));
    zpb::output::files::write_montecarlo(&dir, &r).unwrap();
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("landings.geojson")).unwrap()).unwrap();
    let first = &g["features"][0]["properties"];
    for key in ["outcome", "cluster", "feasible", "success", "flight_time_s"] {
        assert!(!first[key].is_null(), "landings.geojson lacks {key}: {first}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
