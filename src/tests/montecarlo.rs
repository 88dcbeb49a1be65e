//! Monte Carlo: reproducibility across thread counts, replay, the zero-dispersion limit, and the
//! footprint statistics against hand computations.

use crate::analysis::montecarlo;
use crate::config::dispersions::Dispersions;
use crate::config::mission::Mission;
use crate::tests::invalid;
use crate::Strategy;
use std::sync::Arc;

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
    let run = || montecarlo::run(&m, &paper_a(), &d, 24, 42, &crate::progress::Quiet).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(run);
    let many = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap().install(run);
    assert_eq!(one.results, many.results);
    assert_eq!(serde_json::to_string(&one).unwrap(), serde_json::to_string(&many).unwrap());
    let other = montecarlo::run(&m, &paper_a(), &d, 24, 43, &crate::progress::Quiet).unwrap();
    assert_ne!(other.results, one.results);
    // Any run replays alone.
    let (r7, _) = montecarlo::run::run_one(&m, &paper_a(), &d, 42, 7).unwrap();
    assert_eq!(r7, one.results[7]);
}

#[test]
fn without_dispersion_every_run_is_the_nominal_flight() {
    let m = mission_a();
    let r = montecarlo::run(&m, &paper_a(), &Dispersions::none(), 5, 1, &crate::progress::Quiet).unwrap();
    let (_, nominal) = crate::fly(&m.scenario, &paper_a()).unwrap();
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
    let k = crate::environment::earth::MEAN_RADIUS_M / 1000.0;
    let (lat0, lon0) = (39.0f64, 105.0f64);
    let dlat = |km: f64| (km / k).to_degrees();
    let dlon = |km: f64| (km / (k * lat0.to_radians().cos())).to_degrees();
    let pts = [(lat0, lon0 + dlon(3.0)), (lat0, lon0 - dlon(3.0)), (lat0 + dlat(1.0), lon0), (lat0 - dlat(1.0), lon0)];
    let f = montecarlo::stats::footprint(&pts).unwrap();
    assert!((f.sigma1.semi_major_km - 6f64.sqrt()).abs() < 1e-3, "{f:?}");
    assert!((f.sigma1.semi_minor_km - (2.0f64 / 3.0).sqrt()).abs() < 1e-3);
    assert!((f.sigma1.major_axis_azimuth_deg - 90.0).abs() < 0.1);
    assert!((f.sigma2.semi_major_km - 2.0 * 6f64.sqrt()).abs() < 2e-3);
    assert!((f.radius95_km - 3.0).abs() < 1e-3);
    assert!((f.mean_lat_deg - lat0).abs() < 1e-9 && (f.mean_lon_deg - lon0).abs() < 1e-9);
}

#[test]
fn nearest_rank_percentiles() {
    let p = montecarlo::stats::percentiles((1..=100).map(f64::from)).unwrap();
    assert_eq!((p.p5, p.p50, p.p95), (5.0, 50.0, 95.0));
    assert!(montecarlo::stats::percentiles(std::iter::empty()).is_none());
}

#[test]
fn dispersions_are_validated() {
    let d = Dispersions { wind_speed_scale_sd: -0.1, ..Dispersions::default() };
    assert_eq!(
        invalid(&d.validate("m.json").unwrap_err()),
        Some(("m.json", "dispersions.wind_speed_scale_sd", "-0.1"))
    );
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["dispersions"] = serde_json::json!({"helium_mass_sd_kg": 5.0, "gusts": 1});
    assert!(serde_json::from_value::<crate::config::mission::MissionFile>(v)
        .unwrap_err()
        .to_string()
        .contains("unknown field `gusts`"));
}

/// Dispersions with model-form uncertainty: the named variants `as-specified` and `sphere-drag`, and
/// an inline combination.
fn with_variants(d: Dispersions) -> Dispersions {
    let v: serde_json::Value = serde_json::json!([
        {"name": "as-specified", "probability": 0.5},
        {"name": "sphere-drag", "probability": 0.25},
        {"name": "paper-like", "probability": 0.25, "model": {"wall_gain": "ir_only", "convection_area": "surface"}}
    ]);
    Dispersions { model_variants: serde_json::from_value(v).unwrap(), ..d }
}

#[test]
fn variant_draws_are_the_same_with_one_thread_and_many_and_replay() {
    let m = mission_a();
    let d = with_variants(Dispersions::default());
    d.validate("test").unwrap();
    let run = || montecarlo::run(&m, &paper_a(), &d, 24, 42, &crate::progress::Quiet).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(run);
    let many = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(run);
    assert_eq!(one.results, many.results);
    assert_eq!(serde_json::to_string(&one).unwrap(), serde_json::to_string(&many).unwrap());
    // Every run says which variant it flew, and the run replays alone with the same variant.
    assert!(one.results.iter().all(|r| r.variant.is_some()));
    let (r5, _) = montecarlo::run::run_one(&m, &paper_a(), &d, 42, 5).unwrap();
    assert_eq!(r5, one.results[5]);
    // The per-variant statistics partition the runs: run counts add up to the total, and the
    // per-variant feasible fractions weighted by their runs give the overall fraction.
    assert_eq!(one.by_variant.len(), 3);
    assert_eq!(one.by_variant.iter().map(|v| v.runs).sum::<usize>(), 24);
    let feasible: f64 = one.by_variant.iter().map(|v| v.probability_feasible * v.runs as f64).sum();
    assert!((feasible / 24.0 - one.probability_feasible).abs() < 1e-12);
    let inside: f64 = one.by_variant.iter().map(|v| v.probability_inside_airspace * v.runs as f64).sum();
    assert!((inside / 24.0 - one.probability_inside_airspace).abs() < 1e-12);
}

#[test]
fn the_variant_is_drawn_after_every_other_deviate() {
    // One variant with probability 1 that is docs/MODEL.md as specified: the runs must be bit for bit the
    // runs without variants (the extra draw comes last), apart from the variant label.
    let m = mission_a();
    let d = Dispersions::default();
    let only: Vec<crate::config::dispersions::ModelVariant> =
        serde_json::from_value(serde_json::json!([{"name": "as-specified", "probability": 1.0}])).unwrap();
    let dv = Dispersions { model_variants: only, ..d.clone() };
    let plain = montecarlo::run(&m, &paper_a(), &d, 6, 3, &crate::progress::Quiet).unwrap();
    let labelled = montecarlo::run(&m, &paper_a(), &dv, 6, 3, &crate::progress::Quiet).unwrap();
    for (a, b) in plain.results.iter().zip(&labelled.results) {
        assert_eq!(b.variant.as_deref(), Some("as-specified"));
        assert_eq!(*a, montecarlo::RunResult { variant: None, ..b.clone() });
    }
    // Without variants the report and its runs carry no variant fields (files unchanged).
    let json = serde_json::to_string(&plain).unwrap();
    assert!(!json.contains("variant"), "{json}");
}

#[test]
fn variant_frequencies_follow_the_probabilities() {
    // 20 000 draws with p = 0.5 / 0.25 / 0.25: each share is binomial with σ = √(p(1 − p)/n) ≤ 0.0036,
    // so within 0.015 (more than 4σ). Draws only (no flights); no other dispersion.
    let m = mission_a();
    let d = with_variants(Dispersions::none());
    let n = 20_000;
    let mut counts = [0usize; 3];
    for k in 0..n {
        let p = montecarlo::sample::perturbed_run(&m.scenario, &paper_a(), &d, 9, k);
        let v = p.variant.unwrap();
        counts[v] += 1;
        assert_eq!(p.scenario.setup.system.form, d.model_variants[v].model);
    }
    for (c, p) in counts.iter().zip([0.5, 0.25, 0.25]) {
        assert!((*c as f64 / n as f64 - p).abs() < 0.015, "{counts:?}");
    }
    // Cumulative selection at its edges.
    assert_eq!(montecarlo::sample::select_variant([0.5, 0.25, 0.25].into_iter(), 0.0), 0);
    assert_eq!(montecarlo::sample::select_variant([0.5, 0.25, 0.25].into_iter(), 0.5), 1);
    assert_eq!(montecarlo::sample::select_variant([0.5, 0.25, 0.25].into_iter(), 0.999_999), 2);
    assert_eq!(montecarlo::sample::select_variant([0.0, 1.0].into_iter(), 0.0), 1);
}

#[test]
fn model_variants_are_validated() {
    let parse = |v: serde_json::Value| serde_json::from_value::<Vec<crate::config::dispersions::ModelVariant>>(v);
    let check = |v: serde_json::Value| {
        Dispersions { model_variants: parse(v).unwrap(), ..Dispersions::default() }.validate("m.json").map(|_| ())
    };
    let e = check(
        serde_json::json!([{"name": "as-specified", "probability": 0.5}, {"name": "sphere-drag", "probability": 0.4}]),
    )
    .unwrap_err();
    assert_eq!(invalid(&e).map(|i| (i.0, i.1)), Some(("m.json", "dispersions.model_variants[*].probability")), "{e}");
    let e = check(
        serde_json::json!([{"name": "as-specified", "probability": 1.5}, {"name": "sphere-drag", "probability": -0.5}]),
    )
    .unwrap_err();
    assert_eq!(invalid(&e), Some(("m.json", "dispersions.model_variants[0].probability", "1.5")), "{e}");
    let e = check(
        serde_json::json!([{"name": "sphere-drag", "probability": 0.5}, {"name": "sphere-drag", "probability": 0.5}]),
    )
    .unwrap_err();
    assert_eq!(invalid(&e), Some(("m.json", "dispersions.model_variants[1].name", "\"sphere-drag\"")), "{e}");
    assert!(check(serde_json::json!([{"name": "a", "probability": 0.3, "model": {}}, {"name": "no-wall-gain", "probability": 0.7}])).is_ok());
    // Unknown names (without a model object), unknown fields and bad model values fail to parse (serde's
    // errors, with the words of our typed `UnknownVariant` and `UnknownChoice`).
    let e = parse(serde_json::json!([{"name": "sphere", "probability": 1.0}])).unwrap_err().to_string();
    assert!(e.contains(r#"name "sphere" is not one of "as-specified", "sphere-drag""#), "{e}");
    let e = parse(serde_json::json!([{"name": "x", "probability": 1.0, "weight": 2}])).unwrap_err().to_string();
    assert!(e.contains("unknown field `weight`"), "{e}");
    let e = parse(serde_json::json!([{"name": "x", "probability": 1.0, "model": {"drag_area": "cube"}}]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("model.drag_area"), "{e}");
    // Through a mission file: the error names the file.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["dispersions"] = serde_json::json!({"model_variants": [{"name": "as-specified", "probability": 0.9}]});
    let file: crate::config::mission::MissionFile = serde_json::from_value(v).unwrap();
    let dir = std::path::Path::new(path).parent().unwrap();
    let e = Mission::from_file("mission-x.json", file, dir).unwrap_err();
    assert_eq!(
        invalid(&e).map(|i| (i.0, i.1)),
        Some(("mission-x.json", "dispersions.model_variants[*].probability")),
        "{e}"
    );
}

#[test]
fn outcome_clusters_partition_the_runs_and_the_map_carries_them() {
    // Mission A's paper strategy at 1.05 kg/s (2.6 % above the 1.023 threshold): under dispersion some
    // runs climb back, some land directly. Every run belongs to exactly one cluster, and a cluster's
    // members are exactly the runs with its flags (re-ascent ⇔ `reascent`).
    let m = mission_a();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.05 };
    let r = montecarlo::run(&m, &s, &Dispersions::default(), 40, 3, &crate::progress::Quiet).unwrap();
    let total: usize = r.clusters.iter().map(|c| c.runs).sum();
    assert_eq!(total, 40);
    let p: f64 = r.clusters.iter().map(|c| c.probability).sum();
    assert!((p - 1.0).abs() < 1e-12);
    let count = |k: montecarlo::ClusterKind| r.clusters.iter().find(|c| c.kind == k).unwrap().runs;
    let climbed = r.results.iter().filter(|x| x.reascent).count();
    assert_eq!(count(montecarlo::ClusterKind::Reascent), climbed);
    assert!(climbed > 0 && climbed < 40, "{climbed} of 40 climbed back: not a mixed case");
    let dir = std::env::temp_dir().join(format!("zpb-clusters-{}", std::process::id()));
    crate::output::files::write_montecarlo(&dir, &r).unwrap();
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("landings.geojson")).unwrap()).unwrap();
    let first = &g["features"][0]["properties"];
    for key in ["outcome", "cluster", "feasible", "success", "flight_time_s"] {
        assert!(!first[key].is_null(), "landings.geojson lacks {key}: {first}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn water_landings_are_counted() {
    // Mission A lands in Ningxia/Gansu, ~1000 km from any sea: no run lands in water. The GFS example
    // (issue 13) comes down in the Yellow Sea, ~100 km off Shandong.
    let m = mission_a();
    let r = montecarlo::run(&m, &paper_a(), &Dispersions::default(), 12, 3, &crate::progress::Quiet).unwrap();
    assert_eq!(r.probability_water_landing, 0.0);
    assert!(r.results.iter().all(|x| x.landing_surface.is_none() == x.landing_lat_deg.is_none()));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["scenario"] = "../scenarios/gfs-2011-01-15.json".into();
    v["requirements"]["airspace"] =
        serde_json::json!({"kind": "circle", "center_lat_deg": 40.0, "center_lon_deg": 105.0, "radius_km": 3000.0});
    v["requirements"]["max_flight_time_s"] = 200_000.0.into();
    v.as_object_mut().unwrap().remove("paper_mission");
    let file: crate::config::mission::MissionFile = serde_json::from_value(v).unwrap();
    let gfs = Mission::from_file("gfs-mission.json", file, std::path::Path::new(path).parent().unwrap()).unwrap();
    let d = Dispersions::none();
    let r = montecarlo::run(&gfs, &Strategy::None {}, &d, 3, 1, &crate::progress::Quiet).unwrap();
    // Without dispersion every run is the nominal flight, which lands at 35.95 N 122.06 E: water.
    assert_eq!(r.probability_water_landing, 1.0);
    let wet = r.results.iter().filter(|x| x.landing_surface == Some(crate::environment::surface::Surface::Water));
    assert_eq!(wet.count(), 3);
}

#[test]
fn a_dispersed_run_written_as_files_is_the_same_flight_problem_bit_for_bit() {
    // Every draw of a run (helium, launch delay, wind and its bands, drag, optics, valve, ballast
    // rate, the model variant, a closed-loop strategy's noise seed) survives the scenario and
    // strategy files: read back, the flight set-up is equal field for field and the flight the same.
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a-model-form.json")).unwrap();
    let closed: crate::Strategy =
        serde_json::from_str(include_str!("../../strategies/closed-loop-example.json")).unwrap();
    for (strategy, runs) in [(paper_a(), 0..6u64), (closed, 0..3u64)] {
        for k in runs {
            let run = crate::dispersed_run(&m.scenario, &strategy, m.dispersions(), 11, k);
            let scenario = crate::Scenario::from_value(run.scenario.to_json()).unwrap();
            let replayed = Strategy::from_value(run.strategy.to_json()).unwrap();
            assert_eq!(scenario.setup, run.scenario.setup, "run {k}");
            assert_eq!(replayed, run.strategy, "run {k}");
            let (_, direct) = crate::fly(&run.scenario, &run.strategy).unwrap();
            let (_, again) = crate::fly(&scenario, &replayed).unwrap();
            assert_eq!(again, direct, "run {k}");
        }
    }
}

#[test]
fn a_predictive_runs_flight_computer_model_survives_its_scenario_file() {
    // A closed-loop strategy whose law predicts (`mission-a-latency90.json`'s) flies a model of the
    // nominal balloon in the nominal forecast while the truth is the dispersed run: written as a
    // scenario file (`perturbation.flight_computer`) and read back, the model is the same, field for
    // field, and so is the flight. Through the example ensemble the run flies the member it drew
    // while the model keeps the nominal member (the control).
    let latency90 =
        Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a-latency90.json")).unwrap();
    let controller = Strategy::ClosedLoop(latency90.robust.as_ref().unwrap().controller.clone());
    let ensemble =
        Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-ensemble-example.json")).unwrap();
    let mut other_member = false;
    for m in [&latency90, &ensemble] {
        for k in 0..3u64 {
            let run = crate::dispersed_run(&m.scenario, &controller, m.dispersions(), 11, k);
            let model = run.scenario.setup.flight_computer_model.as_deref().expect("a predictive law's model");
            // The model is the nominal fill (an independent number: the scenario file's), launched
            // when the run launched; the run's own fill is dispersed.
            assert_eq!(model.initial.helium_mass_kg, m.scenario.helium_mass_kg(), "run {k}");
            assert_ne!(run.scenario.helium_mass_kg(), m.scenario.helium_mass_kg(), "run {k}");
            assert_eq!(model.environment.launch_time, run.scenario.launch_time(), "run {k}");
            let written = run.scenario.to_json();
            let scenario = crate::Scenario::from_json(&written.to_string()).unwrap();
            // (`assert!`, not `assert_eq!`: a set-up prints its whole forecast.)
            let same_model = scenario.setup.flight_computer_model == run.scenario.setup.flight_computer_model;
            assert!(same_model, "run {k}: the flight computer's model read back differs");
            assert!(scenario.setup == run.scenario.setup, "run {k}: the set-up read back differs");
            assert_eq!(scenario.to_json(), written, "run {k}");
            // The same flight (the warnings aside: the run's keep the nominal member's note).
            let ((direct, mut a), (again, mut b)) =
                (crate::fly(&run.scenario, &run.strategy).unwrap(), crate::fly(&scenario, &run.strategy).unwrap());
            assert!(again == direct, "run {k}: the flight read back differs");
            (a.warnings, b.warnings) = (Vec::new(), Vec::new());
            assert_eq!(a, b, "run {k}");
            if let Some(member) = run.member {
                let onboard = &written["perturbation"]["flight_computer"];
                assert_eq!(written["wind"]["member"], member, "run {k}");
                assert_eq!(onboard["wind"]["member"], m.scenario.ensemble_member().unwrap(), "run {k}");
                other_member |= member != m.scenario.ensemble_member().unwrap();
                // Read back, the model's member is the ensemble's own (read and unpacked once).
                let e = scenario.ensemble().unwrap();
                let nominal = e.members.field(e.members.index_of(m.scenario.ensemble_member().unwrap()).unwrap());
                let read = scenario.setup.flight_computer_model.as_deref().unwrap();
                assert!(matches!(&read.environment.wind, crate::environment::Wind::Gfs(g) if Arc::ptr_eq(g, &nominal)));
            }
        }
    }
    assert!(other_member, "no run drew another member than the model's");
}
