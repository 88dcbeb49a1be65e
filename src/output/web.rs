//! Interactive map pages (`map.html`): one self-contained HTML file each, with Leaflet 1.9.4
//! (`vendor/leaflet/`, embedded), the data as one JSON object and a small script
//! (`src/output/map_page.js`) that draws it. Nothing else is loaded but OpenStreetMap tiles, and
//! only when the browser is online; offline (or when the tiles fail) the page shows its offline
//! layer instead: the land polygons it was given, filled, and a graticule.
//!
//! Three kinds of page, each with an optional set of land polygons ([`LandRing`]) for that layer:
//! [`flight_page`] (tracks coloured by altitude, launch and end popups, airspace),
//! [`montecarlo_page`] (the nominal track, landings coloured by outcome or by landing speed, the 1σ
//! and 2σ ellipses) and [`sweep_page`] (labelled landing points coloured by their order, e.g. launch
//! time).

use crate::analysis::montecarlo::{ClusterKind, Report};
use crate::analysis::sweeps::SweepLanding;
use crate::environment::airspace::Airspace;
use crate::output::files::round;
use crate::output::localtime::LocalZone;
use crate::output::maps::{
    cluster_colour, cluster_name, ellipse_ring, ellipse_text, launch_zone, member_colours, position_text, run_lines,
    sweep_colours, sweep_lines, track_points, LonFrame, PointInfo,
};
use crate::output::palette::{self, Legend, Mark};
use crate::output::Series;
use serde_json::{json, Value};

const LEAFLET_JS: &str = include_str!("../../vendor/leaflet/leaflet.js");
const LEAFLET_CSS: &str = include_str!("../../vendor/leaflet/leaflet.css");
/// Leaflet's BSD 2-Clause licence, which its redistribution in every page must reproduce.
const LEAFLET_LICENSE: &str = include_str!("../../vendor/leaflet/LICENSE");
const PAGE_JS: &str = include_str!("map_page.js");
const PAGE_CSS: &str = include_str!("map_page.css");

/// A land polygon for the offline layer: a closed ring of (lon°, lat°) points (the order of
/// GeoJSON and Natural Earth). The page embeds every ring it is given: pass the ones near the flight.
pub type LandRing = Vec<(f64, f64)>;

/// Landings of a sweep closer than this are drawn as one marker with their count, km (a map at the
/// scale of a flight cannot show them apart).
pub const COINCIDENT_KM: f64 = 0.5;

/// A group of a sweep's landings at one point: the indices of its cases (in the table's order).
#[derive(Debug, Clone, PartialEq)]
pub struct LandingGroup {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub members: Vec<usize>,
}

/// The landed cases of a sweep grouped by place: each landing joins the first group whose first
/// landing is within [`COINCIDENT_KM`] (geodesic), else starts a group; groups keep the table's order.
pub fn group_landings(landings: &[SweepLanding]) -> Vec<LandingGroup> {
    let mut groups: Vec<LandingGroup> = Vec::new();
    for (i, l) in landings.iter().enumerate() {
        let (Some(la), Some(lo)) = (l.lat_deg, l.lon_deg) else { continue };
        let near = groups.iter_mut().find(|g| {
            crate::environment::earth::geodesic_inverse(g.lat_deg, g.lon_deg, la, lo).0 / 1000.0 < COINCIDENT_KM
        });
        match near {
            Some(g) => g.members.push(i),
            None => groups.push(LandingGroup { lat_deg: la, lon_deg: lo, members: vec![i] }),
        }
    }
    groups
}

/// (lat, lon) rounded to 6 decimals (0.1 m), as Leaflet takes them, the longitude in the page's
/// continuous frame (a page around 179° W draws 165° E as −195°, beside it, not across the world;
/// Leaflet takes longitudes beyond ±180 as they are).
fn latlon(f: LonFrame, lat_deg: f64, lon_deg: f64) -> Value {
    json!([round(lat_deg, 6), round(f.lon(lon_deg), 6)])
}

fn ring(f: LonFrame, points: &[(f64, f64)]) -> Value {
    Value::Array(points.iter().map(|&(la, lo)| latlon(f, la, lo)).collect())
}

/// Every sixth sample (a minute at the default 10 s sampling) and the last point, as
/// `[lat, lon, altitude_m, t_s]`.
fn track(s: &Series<'_>, frame: LonFrame) -> Value {
    let pts = track_points(s.flight);
    let n = pts.len();
    let kept = pts.iter().enumerate().filter(|(i, _)| i % 6 == 0 || *i + 1 == n).map(|(_, p)| {
        json!([round(p.lat_deg, 6), round(frame.lon(p.lon_deg), 6), round(p.altitude_m, 1), round(p.t_s, 1)])
    });
    let (la, lo) = s.scenario.launch_deg();
    let (start, end) = (PointInfo::launch(s.scenario, s.flight), PointInfo::end(s.scenario, s.flight));
    let lines = |i: &PointInfo, lat: f64, lon: f64| {
        vec![
            format!("{} UTC (T+{:.2} h)", i.time_utc, i.t_s / 3600.0),
            format!("local {}", i.time_local),
            position_text(lat, lon),
            format!("altitude {:.0} m", i.altitude_m),
            format!("vertical speed {:.2} m/s", i.vertical_speed_m_s),
            format!("ground speed {:.1} m/s", i.ground_speed_m_s),
        ]
    };
    let f = s.flight;
    let (el, eo) = (f.final_state.latitude_deg(), f.final_state.longitude_deg());
    let mut end_lines = lines(&end, el, eo);
    end_lines.insert(0, f.message.clone());
    json!({
        "label": s.label,
        "kind": s.kind.as_str(),
        "points": Value::Array(kept.collect()),
        "launch": {"lat": round(la, 6), "lon": round(frame.lon(lo), 6), "title": format!("{} launch", s.label), "lines": lines(&start, la, lo)},
        "end": {"lat": round(el, 6), "lon": round(frame.lon(eo), 6), "title": format!("{} {}", s.label, f.outcome.as_str()), "lines": end_lines},
    })
}

fn airspace_data(data: &mut Value, airspace: Option<&Airspace>, frame: LonFrame) {
    if let Some(a) = airspace {
        let text = match a {
            Airspace::Circle { radius_km, .. } => format!("circle of radius {radius_km} km"),
            Airspace::Polygon { vertices, .. } => format!("polygon of {} corners", vertices.len() - 1),
        };
        data["airspace"] = ring(frame, &a.boundary());
        data["airspace_lines"] = json!([text]);
    }
}

/// The page for a flight, or several drawn together (planned and uncontrolled, a sweep's cases):
/// each track coloured by altitude (the first solid, the others dashed), launch and end markers with
/// popups (UTC time, position, altitude, vertical and ground speed), the airspace when given.
pub fn flight_page(title: &str, series: &[Series<'_>], airspace: Option<&Airspace>, land: &[LandRing]) -> String {
    let frame = LonFrame::around(series.first().map_or(0.0, |s| s.scenario.launch_deg().1));
    let tracks: Vec<Value> = series.iter().map(|s| track(s, frame)).collect();
    let mut data = json!({"kind": "flight", "title": title, "tracks": tracks});
    airspace_data(&mut data, airspace, frame);
    page(title, data, land, frame)
}

/// The page for a Monte Carlo report: the nominal track, the airspace, every landing (coloured by
/// outcome cluster or by landing speed, a toggle; popups with the run, landing UTC and local time,
/// position, surface, speed, outcome and the requirements missed), each outcome cluster's own 1σ and
/// 2σ ellipses and mean point (never one ellipse over two clusters), the nominal landing drawn on
/// top of everything, and a legend with each cluster's share, P(success), P(inside the airspace)
/// and P(water).
pub fn montecarlo_page(r: &Report, nominal: &Series<'_>, airspace: Option<&Airspace>, land: &[LandRing]) -> String {
    let title = format!("{} Monte Carlo ({} runs, seed {})", r.mission, r.runs, r.seed);
    let frame = LonFrame::around(nominal.scenario.launch_deg().1);
    let zone = launch_zone(nominal.scenario);
    let landings: Vec<Value> = r
        .results
        .iter()
        .filter_map(|x| Some((x, x.landing_lat_deg?, x.landing_lon_deg?)))
        .map(|(x, la, lo)| {
            let mut l = json!({"run": x.run, "lat": round(la, 6), "lon": round(frame.lon(lo), 6),
                "cluster": ClusterKind::of(x).as_str(), "speed": x.landing_speed_m_s.map(|v| round(v, 3)),
                "water": x.landing_surface == Some(crate::environment::surface::Surface::Water),
                "success": x.success, "lines": run_lines(x, &zone)});
            if let Some(m) = x.member {
                l["member"] = json!(m);
            }
            l
        })
        .collect();
    let classes: Vec<Value> = r
        .clusters
        .iter()
        .map(|c| {
            let footprint = c.footprint.as_ref().map(|fp| {
                let ellipses: Vec<Value> = [("1σ", &fp.sigma1), ("2σ", &fp.sigma2)]
                    .into_iter()
                    .map(|(name, e)| json!({"title": format!("{} {name} landing ellipse", cluster_name(c.kind)), "lines": [ellipse_text(e)], "ring": ring(frame, &ellipse_ring(fp, e))}))
                    .collect();
                json!({
                    "mean": latlon(frame, fp.mean_lat_deg, fp.mean_lon_deg),
                    "lines": [format!("{} landings ({:.1} % of runs)", fp.landed_runs, 100.0 * c.probability), format!("95 % within {:.1} km of its mean point", fp.radius95_km), position_text(fp.mean_lat_deg, fp.mean_lon_deg)],
                    "ellipses": ellipses,
                })
            });
            json!({"key": c.kind.as_str(), "colour": cluster_colour(c.kind).hex(), "runs": c.runs,
                "label": format!("{} ({:.1} % of runs)", cluster_name(c.kind), 100.0 * c.probability),
                "footprint": footprint})
        })
        .collect();
    let risk = vec![
        format!("P(success) {:.1} %", 100.0 * r.probability_feasible),
        format!("P(inside airspace) {:.1} %", 100.0 * r.probability_inside_airspace),
        format!("P(water) {:.1} %", 100.0 * r.probability_water_landing),
    ];
    let mut data = json!({"kind": "montecarlo", "title": title, "tracks": [track(nominal, frame)], "landings": landings,
        "landing_classes": classes, "risk_lines": risk, "nominal_on_top": true});
    if !r.by_member.is_empty() {
        let colours = member_colours(r);
        let members: Vec<Value> = r
            .by_member
            .iter()
            .zip(colours)
            .map(|(m, c)| {
                json!({"member": m.member, "colour": c.hex(), "runs": m.runs,
                    "label": format!("member {} ({} runs)", m.member, m.runs)})
            })
            .collect();
        data["landing_members"] = json!(members);
    }
    airspace_data(&mut data, airspace, frame);
    page(&title, data, land, frame)
}

/// The page for a sweep's landings: one marker per landing place (landings within
/// [`COINCIDENT_KM`] of each other are one marker with their count), coloured by go/no-go when the
/// sweep was judged against a mission, else one colour per case ([`palette::case_colours`]: distinct
/// up to 12 cases, a sequential scale with a colour bar beyond); popups with each case's landing UTC
/// and local time, position, surface, speed and outcome; `heading` titles the legend (e.g.
/// "landings by launch time"); `launch` (lat°, lon°) draws the launch point when given, `airspace`
/// the airspace.
pub fn sweep_page(
    title: &str,
    heading: &str,
    landings: &[SweepLanding],
    launch: Option<(f64, f64)>,
    airspace: Option<&Airspace>,
    land: &[LandRing],
) -> String {
    let first = landings.iter().find_map(|l| l.lon_deg);
    let frame = LonFrame::around(launch.map(|l| l.1).or(first).unwrap_or(0.0));
    let zone = launch.map_or_else(|| LocalZone::at(f64::NAN, f64::NAN), |(la, lo)| LocalZone::at(la, lo));
    let colours = sweep_colours(landings);
    let judged = landings.iter().any(|l| l.go.is_some());
    let groups = group_landings(landings);
    let points: Vec<Value> = groups
        .iter()
        .map(|g| {
            let members: Vec<&SweepLanding> = g.members.iter().map(|&i| &landings[i]).collect();
            let colour = if judged {
                // A place where any case is no-go is no-go.
                palette::go_colour(members.iter().all(|l| l.go == Some(true)))
            } else {
                colours[g.members[0]]
            };
            let mut lines = Vec::new();
            for l in &members {
                if members.len() > 1 {
                    lines.push(format!("— {}", l.label));
                }
                lines.extend(sweep_lines(l, &zone));
            }
            let label = if members.len() > 1 {
                format!(
                    "{} landings here: {}",
                    members.len(),
                    members.iter().map(|l| l.label.as_str()).collect::<Vec<_>>().join(", ")
                )
            } else {
                members[0].label.clone()
            };
            json!({"label": label, "lat": round(g.lat_deg, 6), "lon": round(frame.lon(g.lon_deg), 6), "lines": lines,
                "colour": colour.hex(), "count": members.len(),
                "go": if judged { json!(members.iter().all(|l| l.go == Some(true))) } else { Value::Null }})
        })
        .collect();
    let legend = if judged {
        let go = landings.iter().filter(|l| l.go == Some(true)).count();
        Legend::go_no_go(go, landings.len() - go)
    } else {
        let labels: Vec<String> = landings.iter().map(|l| l.label.clone()).collect();
        Legend::of_cases(heading, &labels, Mark::Dot)
    };
    let mut data = json!({"kind": "sweep", "title": title, "sweep": points, "sweep_heading": heading,
        "sweep_legend": serde_json::to_value(&legend).unwrap_or(Value::Null),
        "sweep_unlanded": landings.iter().filter(|l| l.lat_deg.is_none()).map(|l| format!("{}: {}", l.label, l.outcome)).collect::<Vec<_>>()});
    if let Some((la, lo)) = launch {
        data["sweep_launch"] = latlon(frame, la, lo);
        data["sweep_launch_lines"] = json!([position_text(la, lo), format!("local time zone {}", zone.describe())]);
    }
    airspace_data(&mut data, airspace, frame);
    page(title, data, land, frame)
}

/// The JSON object as script text: every `<` escaped as `\u003c` (valid in JSON strings, the only
/// place it can occur), so no `</script>` or `<!--` in a label can end or confuse the script block.
fn embed_json(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_default().replace('<', "\\u003c")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn page(title: &str, mut data: Value, land: &[LandRing], frame: LonFrame) -> String {
    // Only finite points, and only rings that still enclose something (a NaN would reach Leaflet as null).
    let rings = land.iter().map(|r| r.iter().filter(|(lo, la)| lo.is_finite() && la.is_finite()).collect::<Vec<_>>());
    // A land ring moves as a whole (by whole turns) into the page's frame: it is continuous already
    // (`land_near`), and moving its points one by one would split it at the frame's edge.
    let whole_turns = |r: &[&(f64, f64)]| {
        let mean = r.iter().map(|p| p.0).sum::<f64>() / r.len() as f64;
        frame.lon(mean) - mean
    };
    data["land"] = Value::Array(
        rings
            .filter(|r| r.len() >= 3)
            .map(|r| {
                let shift = whole_turns(&r);
                Value::Array(r.iter().map(|&&(lo, la)| json!([round(la, 6), round(lo + shift, 6)])).collect())
            })
            .collect(),
    );
    // The source-map comment would point at a file that is not there.
    let leaflet = LEAFLET_JS.trim_end().trim_end_matches("//# sourceMappingURL=leaflet.js.map");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<!--\nThis page embeds Leaflet 1.9.4 (https://leafletjs.com), distributed under this licence:\n\n{LEAFLET_LICENSE}-->\n<style>\n{LEAFLET_CSS}\n</style>\n<style>\n{PAGE_CSS}</style>\n</head>\n<body>\n<div id=\"map\"></div>\n<script>\n{leaflet}\n</script>\n<script type=\"application/json\" id=\"zpb-data\">{}</script>\n<script>\n{PAGE_JS}</script>\n</body>\n</html>\n",
        html_escape(title),
        embed_json(&data)
    )
}

/// The Natural Earth land rings around `points` (lat°, lon°) for a page's offline layer: the
/// points' box widened each way by its larger span, at least 3° (the whole longitude circle when
/// the points spread over more than 180°), clipped to that box so the page embeds only what it shows.
pub fn land_near(points: &[(f64, f64)]) -> Vec<LandRing> {
    let mut finite: Vec<(f64, f64)> = points.iter().copied().filter(|(a, b)| a.is_finite() && b.is_finite()).collect();
    if finite.is_empty() {
        return Vec::new();
    }
    // In a continuous frame around the first point: points on both sides of the antimeridian make a
    // box a few degrees wide (e.g. 160…190), not the whole circle.
    let frame = LonFrame::around(finite[0].1);
    finite.iter_mut().for_each(|p| p.1 = frame.lon(p.1));
    let (mut lat0, mut lat1, mut lon0, mut lon1) = (90.0_f64, -90.0_f64, 180.0_f64, -180.0_f64);
    for &(la, lo) in &finite {
        (lat0, lat1, lon0, lon1) = (lat0.min(la), lat1.max(la), lon0.min(lo), lon1.max(lo));
    }
    // The view is wider than tall or taller than wide, whatever the data: pad both ways by the larger
    // span so that the box's cut edges stay outside the window.
    let pad = (lat1 - lat0).max(lon1 - lon0).max(3.0);
    let (pad_lat, pad_lon) = (pad, pad);
    let (lon0, lon1) = if lon1 - lon0 > 180.0 { (-180.0, 180.0) } else { (lon0 - pad_lon, lon1 + pad_lon) };
    crate::environment::surface::LandPolygons::natural_earth_50m().rings_in_box(
        (lat0 - pad_lat).max(-90.0),
        (lat1 + pad_lat).min(90.0),
        lon0,
        lon1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_text_cannot_close_its_element() {
        // The HTML parser ends a script or style element at the first `</script` or `</style`
        // (HTML Living Standard, script data state): none may occur inside the embedded files.
        for (name, text) in [("leaflet.js", LEAFLET_JS), ("map_page.js", PAGE_JS)] {
            assert!(!text.to_ascii_lowercase().contains("</script"), "{name}");
        }
        for (name, text) in [("leaflet.css", LEAFLET_CSS), ("map_page.css", PAGE_CSS)] {
            assert!(!text.to_ascii_lowercase().contains("</style"), "{name}");
        }
        // The licence sits in an HTML comment, which `--` would end early (HTML Living Standard,
        // comment state).
        assert!(!LEAFLET_LICENSE.contains("--") && LEAFLET_LICENSE.contains("BSD 2-Clause License"));
        let v = json!({"title": "a</script><script>alert(1)</script><!--"});
        let s = embed_json(&v);
        assert!(!s.contains('<'));
        assert_eq!(serde_json::from_str::<Value>(&s).unwrap(), v);
    }

    #[test]
    fn land_rings_become_lat_lon_pairs() {
        let html = page(
            "t",
            json!({}),
            &[vec![(10.0, 50.0), (11.0, 50.0), (11.0, 51.0), (10.0, 50.0)]],
            LonFrame::around(10.0),
        );
        assert!(html.contains("\"land\":[[[50.0,10.0],[50.0,11.0],[51.0,11.0],[50.0,10.0]]]"), "{html}");
        // A ring left with fewer than three finite points is dropped, NaN never reaches the page.
        let html = page("t", json!({}), &[vec![(10.0, 50.0), (f64::NAN, 50.0), (10.0, 50.0)]], LonFrame::around(10.0));
        assert!(html.contains("\"land\":[]"));
    }
}
