//! Maps: KML for Google Earth and GeoJSON (RFC 7946) of flights, airspace and landing footprints.

use crate::analysis::montecarlo::Footprint;
use crate::analysis::sweeps::SweepLanding;
use crate::config::scenario::Scenario;
use crate::environment::airspace::{Airspace, LocalPlane};
use crate::output::files::round;
use crate::output::Series;
use crate::sim::flight::Flight;
use crate::sim::summary::Summary;
use std::fmt::Write as _;

fn coords(points: impl Iterator<Item = (f64, f64, f64)>) -> String {
    points.map(|(la, lo, z)| format!("{lo:.6},{la:.6},{z:.1}")).collect::<Vec<_>>().join(" ")
}

/// KML for Google Earth: each flight as a 3-D track (absolute altitude), launch and landing
/// placemarks, the airspace polygon and the 2σ landing ellipse when given.
pub fn kml(name: &str, series: &[Series<'_>], airspace: Option<&Airspace>, footprint: Option<&Footprint>) -> String {
    let mut o = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n",
    );
    let _ = writeln!(o, "<name>{}</name>", xml_escape(name));
    for (style, colour) in [("track", "ffb4771f"), ("airspace", "ff808080"), ("footprint", "ff2ca02c")] {
        let _ = writeln!(o, "<Style id=\"{style}\"><LineStyle><color>{colour}</color><width>3</width></LineStyle><PolyStyle><fill>0</fill></PolyStyle></Style>");
    }
    for s in series {
        let f = s.flight;
        let pts = f
            .samples
            .iter()
            .map(|p| p.state)
            .chain(std::iter::once(f.final_state))
            .map(|st| (st.latitude_deg(), st.longitude_deg(), st.altitude_m));
        let _ = writeln!(o, "<Placemark><name>{} track</name><styleUrl>#track</styleUrl><LineString><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></LineString></Placemark>", xml_escape(&s.label), coords(pts));
        let (la, lo) = s.scenario.launch_deg();
        let _ = writeln!(
            o,
            "<Placemark><name>launch</name><Point><coordinates>{lo:.6},{la:.6},0</coordinates></Point></Placemark>"
        );
        let end = f.final_state;
        let _ = writeln!(
            o,
            "<Placemark><name>{} {}</name><Point><coordinates>{:.6},{:.6},0</coordinates></Point></Placemark>",
            xml_escape(&s.label),
            f.outcome.as_str(),
            end.longitude_deg(),
            end.latitude_deg()
        );
    }
    let ring = |pts: Vec<(f64, f64)>| coords(pts.into_iter().map(|(la, lo)| (la, lo, 0.0)));
    if let Some(a) = airspace {
        let _ = writeln!(o, "<Placemark><name>airspace</name><styleUrl>#airspace</styleUrl><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>", ring(a.boundary()));
    }
    if let Some(fp) = footprint {
        let plane = LocalPlane::new(fp.mean_lat_deg, fp.mean_lon_deg);
        let pts: Vec<(f64, f64)> = fp.sigma2.points(120).into_iter().map(|(e, n)| plane.unproject(e, n)).collect();
        let _ = writeln!(o, "<Placemark><name>2σ landing ellipse</name><styleUrl>#footprint</styleUrl><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>", ring(pts));
        let _ = writeln!(o, "<Placemark><name>mean landing point</name><Point><coordinates>{:.6},{:.6},0</coordinates></Point></Placemark>", fp.mean_lon_deg, fp.mean_lat_deg);
    }
    o.push_str("</Document>\n</kml>\n");
    o
}

/// The same content as [`kml`] as a GeoJSON FeatureCollection: tracks (LineString with altitude),
/// launch and end points, the airspace and the 2σ landing ellipse (Polygons) and the mean point.
pub fn geojson(series: &[Series<'_>], airspace: Option<&Airspace>, footprint: Option<&Footprint>) -> String {
    use serde_json::json;
    let r6 = |v: f64| (v * 1e6).round() / 1e6;
    let mut features = Vec::new();
    for s in series {
        let f = s.flight;
        let line: Vec<serde_json::Value> = f
            .samples
            .iter()
            .map(|p| p.state)
            .chain(std::iter::once(f.final_state))
            .map(|st| json!([r6(st.longitude_deg()), r6(st.latitude_deg()), (st.altitude_m * 10.0).round() / 10.0]))
            .collect();
        features.push(json!({"type": "Feature", "properties": {"name": format!("{} track", s.label)}, "geometry": {"type": "LineString", "coordinates": line}}));
        let (la, lo) = s.scenario.launch_deg();
        features.push(json!({"type": "Feature", "properties": {"name": "launch"}, "geometry": {"type": "Point", "coordinates": [lo, la]}}));
        let e = f.final_state;
        features.push(json!({"type": "Feature", "properties": {"name": format!("{} {}", s.label, f.outcome.as_str())}, "geometry": {"type": "Point", "coordinates": [r6(e.longitude_deg()), r6(e.latitude_deg())]}}));
    }
    let ring = |pts: Vec<(f64, f64)>| pts.into_iter().map(|(la, lo)| json!([r6(lo), r6(la)])).collect::<Vec<_>>();
    if let Some(a) = airspace {
        features.push(json!({"type": "Feature", "properties": {"name": "airspace"}, "geometry": {"type": "Polygon", "coordinates": [ring(a.boundary())]}}));
    }
    if let Some(fp) = footprint {
        let plane = LocalPlane::new(fp.mean_lat_deg, fp.mean_lon_deg);
        let pts: Vec<(f64, f64)> = fp.sigma2.points(120).into_iter().map(|(e, n)| plane.unproject(e, n)).collect();
        features.push(json!({"type": "Feature", "properties": {"name": "2σ landing ellipse"}, "geometry": {"type": "Polygon", "coordinates": [ring(pts)]}}));
        features.push(json!({"type": "Feature", "properties": {"name": "mean landing point", "radius95_km": fp.radius95_km}, "geometry": {"type": "Point", "coordinates": [r6(fp.mean_lon_deg), r6(fp.mean_lat_deg)]}}));
    }
    serde_json::to_string_pretty(&json!({"type": "FeatureCollection", "features": features})).unwrap_or_default() + "\n"
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The ground track as GeoJSON: a LineString with altitude plus launch and end points.
pub fn trajectory_geojson(scenario: &Scenario, flight: &Flight, summary: &Summary) -> String {
    let coords: Vec<serde_json::Value> = flight
        .samples
        .iter()
        .step_by(6)
        .map(|s| s.state)
        .chain(std::iter::once(flight.final_state))
        .map(|s| serde_json::json!([round(s.longitude_deg(), 6), round(s.latitude_deg(), 6), round(s.altitude_m, 1)]))
        .collect();
    let (lat0, lon0) = scenario.launch_deg();
    let end_name = if summary.landing_lat_deg.is_some() { "landing" } else { "end of simulation" };
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "features": [
            { "type": "Feature", "properties": { "name": "trajectory", "outcome": summary.outcome },
              "geometry": { "type": "LineString", "coordinates": coords } },
            { "type": "Feature", "properties": { "name": "launch", "time_utc": scenario.file.launch.time_utc },
              "geometry": { "type": "Point", "coordinates": [lon0, lat0] } },
            { "type": "Feature", "properties": { "name": end_name, "flight_time_s": round(summary.flight_time_s, 1),
                "range_km": round(summary.range_km, 3), "landing_speed_m_s": summary.landing_speed_m_s.map(|v| round(v, 3)) },
              "geometry": { "type": "Point", "coordinates": [round(summary.final_lon_deg, 6), round(summary.final_lat_deg, 6)] } }
        ]
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

/// KML of a sweep's landing points (`landings.kml`): one placemark per case that landed, named by
/// its case (launch time, mass, drop altitude…), stamped with its touchdown time (Google Earth's
/// time slider), with the landing UTC, speed and outcome in its description; plus the launch point.
pub fn sweep_landings_kml(title: &str, launch_deg: (f64, f64), landings: &[SweepLanding]) -> String {
    let mut o = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n",
    );
    let _ = writeln!(o, "<name>{} — landings</name>", xml_escape(title));
    let (la, lo) = launch_deg;
    let _ = writeln!(
        o,
        "<Placemark><name>launch</name><Point><coordinates>{lo:.6},{la:.6},0</coordinates></Point></Placemark>"
    );
    for l in landings {
        let (Some(la), Some(lo)) = (l.lat_deg, l.lon_deg) else { continue };
        let when =
            l.landing_utc.as_deref().map_or(String::new(), |t| format!("<TimeStamp><when>{t}</when></TimeStamp>"));
        let speed = l.landing_speed_m_s.map_or("—".into(), |v| format!("{v:.2} m/s"));
        let desc = format!("landing {} UTC, {speed}, {}", l.landing_utc.as_deref().unwrap_or("—"), l.outcome);
        let _ = writeln!(
            o,
            "<Placemark><name>{}</name>{when}<description>{}</description><Point><coordinates>{lo:.6},{la:.6},0</coordinates></Point></Placemark>",
            xml_escape(&l.label),
            xml_escape(&desc)
        );
    }
    o.push_str("</Document>\n</kml>\n");
    o
}

/// The same landing points as GeoJSON (`landings.geojson`): a Point per landed case with its `case`,
/// `landing_utc`, `landing_speed_m_s` and `outcome`, and the launch point.
pub fn sweep_landings_geojson(launch_deg: (f64, f64), landings: &[SweepLanding]) -> String {
    use serde_json::json;
    let point = |la: f64, lo: f64| json!({"type": "Point", "coordinates": [round(lo, 6), round(la, 6)]});
    let mut features = vec![
        json!({"type": "Feature", "properties": {"name": "launch"}, "geometry": point(launch_deg.0, launch_deg.1)}),
    ];
    for l in landings {
        let (Some(la), Some(lo)) = (l.lat_deg, l.lon_deg) else { continue };
        features.push(json!({"type": "Feature", "properties": {"case": l.label, "landing_utc": l.landing_utc, "landing_speed_m_s": l.landing_speed_m_s.map(|v| round(v, 3)), "outcome": l.outcome}, "geometry": point(la, lo)}));
    }
    serde_json::to_string_pretty(&json!({"type": "FeatureCollection", "features": features})).unwrap_or_default() + "\n"
}
