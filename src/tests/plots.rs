//! Pictures and maps: the SVG plots carry their axis labels, units and legends; KML lists
//! coordinates as lon,lat,alt with the airspace and footprint, replays in Google Earth's time slider
//! (gx:Track) and is in folders; every polygon zpb writes (GeoJSON and KML) turns counterclockwise;
//! map.html embeds its data safely.

use crate::config::mission::Mission;
use crate::output::files as plots;
use crate::output::Series;
use crate::{fly, Strategy};

#[test]
fn flight_plots_have_labelled_axes_and_legends() {
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let (planned, _) = fly(&m.scenario, &s).unwrap();
    let (free, _) = fly(&m.scenario, &Strategy::None {}).unwrap();
    let series = [
        Series {
            label: "planned".into(),
            scenario: &m.scenario,
            flight: &planned,
            kind: crate::output::TrackKind::Planned,
        },
        Series {
            label: "uncontrolled".into(),
            scenario: &m.scenario,
            flight: &free,
            kind: crate::output::TrackKind::Uncontrolled,
        },
    ];
    let dir = std::env::temp_dir().join(format!("zpb-plots-{}", std::process::id()));
    let files = plots::write_pictures(&dir, "mission-a", &series, Some(m.airspace())).unwrap();
    assert_eq!(files.len(), 8);
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    let map: serde_json::Value = serde_json::from_str(&read("map.geojson")).unwrap();
    let kinds: Vec<&str> =
        map["features"].as_array().unwrap().iter().map(|f| f["geometry"]["type"].as_str().unwrap()).collect();
    assert_eq!(kinds.iter().filter(|k| **k == "LineString").count(), 2);
    assert!(kinds.contains(&"Polygon"));
    for (name, labels) in [
        // Clock time (UTC) on the main x axis, time since launch on the secondary one (issue 24).
        ("altitude.svg", vec!["altitude (km)", "time (UTC", "time since launch (h)", "planned", "uncontrolled"]),
        ("vertical_speed.svg", vec!["vertical speed (m/s, up positive)"]),
        ("temperatures.svg", vec!["temperature (K)", "film", "helium", "air"]),
        ("helium_vented.svg", vec!["helium vented (kg)"]),
        // Longitudes and latitudes with their hemispheres (105°E, 39°N), not signed degrees.
        ("ground_track.svg", vec!["longitude", "latitude", "°E", "°N", "airspace", "launch", "landing / end"]),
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
            && kml.contains("<kml xmlns=\"http://www.opengis.net/kml/2.2\"")
            && kml.trim_end().ends_with("</kml>")
    );
    // Launch placemark: lon,lat order.
    assert!(kml.contains("<coordinates>105.000000,39.000000,0</coordinates>"));
    assert!(kml.contains("<altitudeMode>absolute</altitudeMode>") && kml.contains("<name>airspace</name>"));
    // Google Earth's time slider: one gx:Track per flight, a <when> per point (every sample and the
    // final state; one of the last two when both fall in the same second), from the scenario's
    // launch time (2019-08-08T16:00:00Z in paper-table1.json) onwards, and as many gx:coord.
    assert!(kml.contains("xmlns:gx=\"http://www.google.com/kml/ext/2.2\""));
    assert_eq!(kml.matches("<gx:Track>").count(), 2);
    let first = kml.split("<gx:Track>").nth(1).unwrap().split("</gx:Track>").next().unwrap();
    let whens: Vec<&str> = first.split("<when>").skip(1).map(|w| w.split("</when>").next().unwrap()).collect();
    assert!((planned.samples.len()..=planned.samples.len() + 1).contains(&whens.len()));
    assert_eq!(first.matches("<gx:coord>").count(), whens.len());
    assert_eq!(whens[0], "2019-08-08T16:00:00Z");
    for w in whens.windows(2) {
        assert!(w[0] < w[1], "time stamps increase: {w:?}");
    }
    // The last stamp is the launch plus the flight time, to the second (hand arithmetic on the
    // flight's own duration: 16:00:00 + t).
    let t = planned.final_time_s.round() as i64;
    let (h, mi, sec) = (16 + t / 3600, (t % 3600) / 60, t % 60);
    assert!(h < 24, "the flight ends the same day");
    assert_eq!(*whens.last().unwrap(), format!("2019-08-08T{h:02}:{mi:02}:{sec:02}Z"));
    for folder in ["tracks", "tracks without time", "points", "airspace"] {
        assert!(kml.contains(&format!("<Folder><name>{folder}</name>")), "folder {folder}");
    }
    // Launch and end placemarks are described (UTC and local time, altitude, speeds) and stamped, in
    // the element order of the KML 2.2 schema (name, description, TimeStamp, styleUrl, geometry).
    assert!(kml.contains(
        "<Placemark><name>launch</name><description>launch 2019-08-08T16:00:00Z (local 2019-08-09 00:00 CST"
    ));
    assert!(kml.contains(
        "</description><TimeStamp><when>2019-08-08T16:00:00Z</when></TimeStamp><styleUrl>#launch</styleUrl><Point>"
    ));
    // Planned and uncontrolled tracks look different (issue 24): a style of their own each.
    assert!(
        kml.contains("<styleUrl>#track-planned</styleUrl>") && kml.contains("<styleUrl>#track-uncontrolled</styleUrl>")
    );
    assert_eq!(kml.matches("<description>").count(), 2 + 2 * 2);
    assert!(kml.contains("vertical speed") && kml.contains("ground speed") && kml.contains("altitude"));
    // Every ring counterclockwise (RFC 7946 §3.1.6; KML's outer boundary likewise).
    check_orientation(&map, "map.geojson");
    check_kml_rings(&kml, "trajectory.kml");
    // The page: Leaflet and the data inside, nothing to fetch but tiles.
    let html = read("map.html");
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("Leaflet 1.9.4") && html.contains("id=\"zpb-data\""));
    assert!(!html.contains("<script src") && !html.contains("<link "));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Twice the signed area of a (lon, lat) ring by the shoelace formula, longitudes taken relative to
/// the first vertex (so a ring across ±180° is measured whole): positive when counterclockwise.
fn signed_area2(ring: &[(f64, f64)]) -> f64 {
    let lon0 = ring[0].0;
    let unwrap = |lon: f64| (lon - lon0 + 540.0).rem_euclid(360.0) - 180.0;
    ring.windows(2).map(|w| unwrap(w[0].0) * w[1].1 - unwrap(w[1].0) * w[0].1).sum()
}

/// Every Polygon of a GeoJSON FeatureCollection: closed, exterior ring counterclockwise, holes
/// clockwise (RFC 7946 §3.1.6); returns how many polygons were checked.
fn check_orientation(doc: &serde_json::Value, what: &str) -> usize {
    let mut n = 0;
    for f in doc["features"].as_array().unwrap() {
        if f["geometry"]["type"] != "Polygon" {
            continue;
        }
        for (k, ring) in f["geometry"]["coordinates"].as_array().unwrap().iter().enumerate() {
            let pts: Vec<(f64, f64)> =
                ring.as_array().unwrap().iter().map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap())).collect();
            assert_eq!(pts.first(), pts.last(), "{what}: ring not closed");
            let a = signed_area2(&pts);
            assert!(
                if k == 0 { a > 0.0 } else { a < 0.0 },
                "{what}: {} ring {k} has signed area {a}",
                f["properties"]["name"]
            );
        }
        n += 1;
    }
    assert!(n > 0, "{what} has polygons");
    n
}

/// Every KML LinearRing counterclockwise (OGC KML 2.2 §10.8: outer boundaries counterclockwise).
fn check_kml_rings(kml: &str, what: &str) {
    let rings: Vec<&str> =
        kml.split("<LinearRing><coordinates>").skip(1).map(|r| r.split('<').next().unwrap()).collect();
    assert!(!rings.is_empty(), "{what} has rings");
    for r in rings {
        let pts: Vec<(f64, f64)> = r
            .split_whitespace()
            .map(|c| {
                let v: Vec<f64> = c.split(',').map(|x| x.parse().unwrap()).collect();
                (v[0], v[1])
            })
            .collect();
        assert!(signed_area2(&pts) > 0.0, "{what}: a clockwise ring");
    }
}

#[test]
fn a_clockwise_polygon_airspace_is_written_counterclockwise() {
    use crate::environment::airspace::{Airspace, AirspaceFile};
    // A square given clockwise seen from above: north-west, north-east, south-east, south-west.
    let cw = vec![[39.5, 104.5], [39.5, 105.5], [38.5, 105.5], [38.5, 104.5], [39.5, 104.5]];
    let ring: Vec<(f64, f64)> = cw.iter().map(|v| (v[1], v[0])).collect();
    assert!(signed_area2(&ring) < 0.0, "the input is clockwise");
    let a = Airspace::new(&AirspaceFile::Polygon { vertices: cw }).unwrap();
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let (f, _) = fly(&m.scenario, &Strategy::None {}).unwrap();
    let series =
        [Series { label: "free".into(), scenario: &m.scenario, flight: &f, kind: crate::output::TrackKind::Planned }];
    let doc: serde_json::Value = serde_json::from_str(&crate::output::maps::geojson(&series, Some(&a), None)).unwrap();
    assert_eq!(check_orientation(&doc, "polygon airspace"), 1);
    check_kml_rings(&crate::output::maps::kml("free", &series, Some(&a), None), "polygon airspace KML");
}

#[test]
fn ground_track_draws_the_coastline_and_a_scale_bar() {
    // The GFS example flies from 40 N 105 E to the Yellow Sea (issue 13): its box holds the coasts
    // of Shandong and the Bohai. Its width, ~1600 km, gives a bar of 200 km (a fifth, rounded down
    // to 1, 2 or 5 × 10^k).
    let sc = crate::Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json")).unwrap();
    let (f, s) = fly(&sc, &Strategy::None {}).unwrap();
    assert_eq!(s.landing_surface, Some(crate::environment::surface::Surface::Water));
    let series = [Series { label: "gfs".into(), scenario: &sc, flight: &f, kind: crate::output::TrackKind::Planned }];
    let dir = std::env::temp_dir().join(format!("zpb-coast-{}", std::process::id()));
    plots::write_pictures(&dir, "gfs", &series, None).unwrap();
    let svg = std::fs::read_to_string(dir.join("ground_track.svg")).unwrap();
    assert!(svg.contains("coastline (Natural Earth"), "no coastline legend");
    assert!(svg.lines().any(|l| l.trim() == "200 km"), "no 200 km scale bar");
    assert!(svg.matches("<polygon").count() >= 2, "land not filled");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn montecarlo_scatter_and_footprint_kml() {
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let r = crate::analysis::montecarlo::run(
        &m,
        &s,
        &crate::config::dispersions::Dispersions::default(),
        12,
        5,
        &crate::progress::Quiet,
    )
    .unwrap();
    let (f, _) = fly(&m.scenario, &s).unwrap();
    let nominal =
        Series { label: "nominal".into(), scenario: &m.scenario, flight: &f, kind: crate::output::TrackKind::Planned };
    let dir = std::env::temp_dir().join(format!("zpb-mcplots-{}", std::process::id()));
    plots::write_montecarlo_pictures(&dir, &r, &nominal, Some(m.airspace())).unwrap();
    let svg = std::fs::read_to_string(dir.join("landing_scatter.svg")).unwrap();
    // One pair of ellipses per outcome cluster, never one over two clusters (issue 24); P(water) shown.
    for l in ["east of mean landing point (km)", "north of mean landing point (km)", "1σ, 2σ ellipses", "P(water)"] {
        assert!(svg.contains(l), "scatter lacks `{l}`");
    }
    assert!(!svg.contains("ellipse (all"), "an ellipse over every run");
    let with_footprint: Vec<_> = r.clusters.iter().filter(|c| c.footprint.is_some()).collect();
    assert!(!with_footprint.is_empty());
    let kml = std::fs::read_to_string(dir.join("footprint.kml")).unwrap();
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("footprint.geojson")).unwrap()).unwrap();
    let features = gj["features"].as_array().unwrap();
    for c in &with_footprint {
        let k = c.kind.as_str();
        assert!(kml.contains(&format!("<styleUrl>#cluster-{k}</styleUrl>")), "no {k} ellipse in the KML");
        let e = features.iter().find(|f| f["properties"]["cluster"] == k && f["geometry"]["type"] == "Polygon");
        assert_eq!(e.unwrap()["properties"]["probability"], c.probability, "{k}");
    }
    // The airspace circle and each cluster's 2σ ellipse, all counterclockwise; in the KML also the 1σ.
    assert_eq!(check_orientation(&gj, "footprint.geojson"), 1 + with_footprint.len());
    check_kml_rings(&kml, "footprint.kml");
    // Every landed run is a placemark, in its cluster's style.
    let landed = r.results.iter().filter(|x| x.landing_lat_deg.is_some()).count();
    assert_eq!(kml.matches("<styleUrl>#landing-").count(), landed + with_footprint.len());
    let html = std::fs::read_to_string(dir.join("map.html")).unwrap();
    assert!(html.contains("\"landings\":[") && html.contains("\"ellipses\":["));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_ground_track_keeps_its_legend_off_the_data_and_colours_each_case() {
    // The launch-time sweep of issue 24: 9 launch times, one colour each (they repeated after 4), and
    // a legend that covered a landing and the scale bar. The legend now sits in a panel beside the
    // plot: no track point or landing is drawn inside it, and every one lies inside the plot area
    // (the scale bar is in the plot's lower left corner, so the legend cannot cover it either).
    let sc = crate::Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-table1.json")).unwrap();
    let t0 = sc.launch_time();
    let times: Vec<_> = (0..9).map(|k| t0.plus_seconds(3.0 * 3600.0 * f64::from(k))).collect();
    let (_, cases) =
        crate::analysis::sweeps::launch_time(&sc, &times, &Strategy::None {}, &crate::progress::Quiet).unwrap();
    let series: Vec<Series> = cases.iter().map(Series::case).collect();
    let colours = crate::output::maps::series_colours(&series);
    let mut distinct = colours.clone();
    distinct.sort_by_key(|c| (c.0, c.1, c.2));
    distinct.dedup();
    assert_eq!(distinct.len(), 9, "9 cases, {} colours", distinct.len());
    let drawn = crate::output::plots::ground_track(&series, None).unwrap();
    let [px0, py0, px1, py1] = drawn.plot_px;
    let legend_x0 = drawn.legend_px[0];
    assert!(px1 <= legend_x0, "plot {:?} overlaps the legend {:?}", drawn.plot_px, drawn.legend_px);
    assert!(drawn.data_px.len() > 9 * 10);
    for &(x, y) in &drawn.data_px {
        assert!(x < legend_x0, "a point at ({x}, {y}) px under the legend panel from {legend_x0} px");
        assert!(x >= px0 - 1.0 && x <= px1 + 1.0 && y >= py0 - 1.0 && y <= py1 + 1.0, "({x}, {y}) outside the plot");
    }
    // Every case in the legend, by its label.
    for s in &series {
        assert!(drawn.svg.contains(&s.label), "legend lacks {}", s.label);
    }
}
