//! Pictures and maps: the SVG plots carry their axis labels, units and legends; KML lists
//! coordinates as lon,lat,alt with the airspace and footprint.

use zpb::config::mission::Mission;
use zpb::output::files as plots;
use zpb::output::Series;
use zpb::{fly, Strategy};

#[test]
fn flight_plots_have_labelled_axes_and_legends() {
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let (planned, _) = fly(&m.scenario, &s).unwrap();
    let (free, _) = fly(&m.scenario, &Strategy::None {}).unwrap();
    let series = [
        Series { label: "planned".into(), scenario: &m.scenario, flight: &planned },
        Series { label: "uncontrolled".into(), scenario: &m.scenario, flight: &free },
    ];
    let dir = std::env::temp_dir().join(format!("zpb-plots-{}", std::process::id()));
    let files = plots::write_pictures(&dir, "mission-a", &series, Some(&m.airspace)).unwrap();
    assert_eq!(files.len(), 7);
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    let map: serde_json::Value = serde_json::from_str(&read("map.geojson")).unwrap();
    let kinds: Vec<&str> =
        map["features"].as_array().unwrap().iter().map(|f| f["geometry"]["type"].as_str().unwrap()).collect();
    assert_eq!(kinds.iter().filter(|k| **k == "LineString").count(), 2);
    assert!(kinds.contains(&"Polygon"));
    for (name, labels) in [
        ("altitude.svg", vec!["altitude (km)", "time since launch (h)", "planned", "uncontrolled"]),
        ("vertical_speed.svg", vec!["vertical speed (m/s, up positive)"]),
        ("temperatures.svg", vec!["temperature (K)", "film", "helium", "air"]),
        ("helium_vented.svg", vec!["helium vented (kg)"]),
        ("ground_track.svg", vec!["longitude (° E)", "latitude (° N)", "airspace", "launch", "landing / end"]),
    ] {
        let svg = read(name);
        assert!(svg.starts_with("<svg"), "{name}");
        for l in labels {
            assert!(svg.contains(l), "{name} lacks `{l}`");
        }
    }
    let kml = read("trajectory.kml");
    assert!(
        kml.starts_with("<?xml")
            && kml.contains("<kml xmlns=\"http://www.opengis.net/kml/2.2\">")
            && kml.trim_end().ends_with("</kml>")
    );
    // Launch placemark: lon,lat order.
    assert!(kml.contains("<coordinates>105.000000,39.000000,0</coordinates>"));
    assert!(kml.contains("<altitudeMode>absolute</altitudeMode>") && kml.contains("<name>airspace</name>"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ground_track_draws_the_coastline_and_a_scale_bar() {
    // The GFS example flies from 40 N 105 E to the Yellow Sea (issue 13): its box holds the coasts
    // of Shandong and the Bohai. Its width, ~1600 km, gives a bar of 200 km (a fifth, rounded down
    // to 1, 2 or 5 × 10^k).
    let sc = zpb::Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap();
    let (f, s) = fly(&sc, &Strategy::None {}).unwrap();
    assert_eq!(s.landing_surface, Some(zpb::environment::surface::Surface::Water));
    let series = [Series { label: "gfs".into(), scenario: &sc, flight: &f }];
    let dir = std::env::temp_dir().join(format!("zpb-coast-{}", std::process::id()));
    plots::write_pictures(&dir, "gfs", &series, None).unwrap();
    let svg = std::fs::read_to_string(dir.join("ground_track.svg")).unwrap();
    assert!(svg.contains("coastline (Natural Earth 1:50m)"), "no coastline legend");
    assert!(svg.lines().any(|l| l.trim() == "200 km"), "no 200 km scale bar");
    assert!(svg.matches("<polygon").count() >= 2, "land not filled");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn montecarlo_scatter_and_footprint_kml() {
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let r = zpb::analysis::montecarlo::run(
        &m,
        &s,
        &zpb::config::dispersions::Dispersions::default(),
        12,
        5,
        &zpb::progress::Quiet,
    )
    .unwrap();
    let (f, _) = fly(&m.scenario, &s).unwrap();
    let nominal = Series { label: "nominal".into(), scenario: &m.scenario, flight: &f };
    let dir = std::env::temp_dir().join(format!("zpb-mcplots-{}", std::process::id()));
    plots::write_montecarlo_pictures(&dir, &r, &nominal, Some(&m.airspace)).unwrap();
    let svg = std::fs::read_to_string(dir.join("landing_scatter.svg")).unwrap();
    for l in
        ["east of mean landing point (km)", "north of mean landing point (km)", "1σ ellipse", "2σ ellipse", "landing"]
    {
        assert!(svg.contains(l), "scatter lacks `{l}`");
    }
    let kml = std::fs::read_to_string(dir.join("footprint.kml")).unwrap();
    assert!(kml.contains("2σ landing ellipse") && kml.contains("mean landing point"));
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("footprint.geojson")).unwrap()).unwrap();
    assert!(gj["features"].as_array().unwrap().iter().any(|f| f["properties"]["name"] == "2σ landing ellipse"));
    let _ = std::fs::remove_dir_all(&dir);
}
