//! Maps: KML for Google Earth and GeoJSON (RFC 7946) of flights, airspace and landing footprints.

use crate::analysis::montecarlo::{ClusterKind, Ellipse, Footprint, Report, RunResult};
use crate::analysis::sweeps::SweepLanding;
use crate::config::scenario::Scenario;
use crate::environment::airspace::{Airspace, LocalPlane};
use crate::output::files::round;
use crate::output::localtime::LocalZone;
use crate::output::palette::{self, Colour};
use crate::output::{Series, TrackKind};
use crate::sim::flight::Flight;
use crate::sim::state::FlightState;
use crate::sim::summary::Summary;
use std::fmt::Write as _;

fn coords(points: impl Iterator<Item = (f64, f64, f64)>) -> String {
    points.map(|(la, lo, z)| format!("{lo:.6},{la:.6},{z:.1}")).collect::<Vec<_>>().join(" ")
}

/// One point of a flight as the maps show it: every sample, then the final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    pub t_s: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub altitude_m: f64,
    pub vertical_speed_m_s: f64,
}

/// The points of a flight: its samples and its final state.
pub fn track_points(f: &Flight) -> Vec<TrackPoint> {
    let point = |t_s: f64, st: &FlightState| TrackPoint {
        t_s,
        lat_deg: st.latitude_deg(),
        lon_deg: st.longitude_deg(),
        altitude_m: st.altitude_m,
        vertical_speed_m_s: st.vertical_speed_m_s,
    };
    let last = f.samples.last().is_none_or(|s| f.final_time_s > s.t_s).then(|| point(f.final_time_s, &f.final_state));
    f.samples.iter().map(|s| point(s.t_s, &s.state)).chain(last).collect()
}

/// The UTC instant `t_s` after the scenario's launch, to the second (RFC 3339, `…Z`).
pub fn utc_after_launch(scenario: &Scenario, t_s: f64) -> String {
    // Display rounds to the whole second before splitting into fields (no ":60Z").
    scenario.setup.environment.launch_time.plus_seconds(t_s).to_string()
}

/// The time zone of the scenario's launch site.
pub fn launch_zone(scenario: &Scenario) -> LocalZone {
    let (la, lo) = scenario.launch_deg();
    LocalZone::at(la, lo)
}

/// A position with hemispheres: `39.12345° N, 104.98765° E` (5 decimals, about 1 m).
pub fn position_text(lat_deg: f64, lon_deg: f64) -> String {
    let lon = crate::environment::earth::lon_difference_deg(lon_deg, 0.0);
    format!(
        "{:.5}° {}, {:.5}° {}",
        lat_deg.abs(),
        if lat_deg < 0.0 { 'S' } else { 'N' },
        lon.abs(),
        if lon < 0.0 { 'W' } else { 'E' }
    )
}

/// A UTC time (RFC 3339) with the local time of `zone` beside it: `2019-08-08T16:00:00Z (00:00 CST, +1d)`.
pub fn utc_and_local(utc: &str, zone: &LocalZone) -> String {
    match crate::environment::time::UtcInstant::parse(utc) {
        Ok(t) => format!("{utc} ({} local)", zone.format_short(t)),
        Err(_) => utc.to_string(),
    }
}

/// What a placemark or a popup says of a moment of a flight.
#[derive(Debug, Clone, PartialEq)]
pub struct PointInfo {
    pub time_utc: String,
    /// The same moment in the launch site's local time.
    pub time_local: String,
    pub t_s: f64,
    pub altitude_m: f64,
    /// Vertical speed, positive up, m/s.
    pub vertical_speed_m_s: f64,
    /// Horizontal speed over the ground (the wind the balloon drifts with, docs/MODEL.md eqs 45–48), m/s.
    pub ground_speed_m_s: f64,
}

impl PointInfo {
    /// The flight at its launch.
    pub fn launch(scenario: &Scenario, f: &Flight) -> Self {
        Self::at(scenario, 0.0, &f.initial)
    }

    /// The flight at its end (touchdown when it landed).
    pub fn end(scenario: &Scenario, f: &Flight) -> Self {
        Self::at(scenario, f.final_time_s, &f.final_state)
    }

    fn at(scenario: &Scenario, t: f64, st: &FlightState) -> Self {
        let (_, wind) = scenario.setup.environment.air_and_wind(t, st.latitude_rad, st.longitude_rad, st.altitude_m);
        let instant = scenario.setup.environment.launch_time.plus_seconds(t);
        Self {
            time_utc: utc_after_launch(scenario, t),
            time_local: launch_zone(scenario).format(instant),
            t_s: t,
            altitude_m: st.altitude_m,
            vertical_speed_m_s: st.vertical_speed_m_s,
            ground_speed_m_s: wind.speed_m_s(),
        }
    }

    /// One line for people: time (UTC and local), altitude, speeds.
    pub fn describe(&self) -> String {
        format!(
            "{} (local {}; T+{:.2} h), altitude {:.0} m, vertical speed {:.2} m/s, ground speed {:.1} m/s",
            self.time_utc,
            self.time_local,
            self.t_s / 3600.0,
            self.altitude_m,
            self.vertical_speed_m_s,
            self.ground_speed_m_s
        )
    }
}

/// The KML header: the namespaces (KML 2.2 and Google's gx extensions) and the document's name.
fn kml_head(name: &str, gx: bool) -> String {
    let ns = if gx { " xmlns:gx=\"http://www.google.com/kml/ext/2.2\"" } else { "" };
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\"{ns}>\n<Document>\n<name>{}</name>\n",
        xml_escape(name)
    )
}

/// A line-and-area style (`<Style id>` with a LineStyle and an unfilled or lightly filled PolyStyle).
fn kml_line_style(id: &str, colour: Colour, width: f64, fill_alpha: u8) -> String {
    let fill = if fill_alpha == 0 {
        "<fill>0</fill>".to_string()
    } else {
        format!("<color>{}</color>", colour.kml(fill_alpha))
    };
    format!(
        "<Style id=\"{id}\"><LineStyle><color>{}</color><width>{width}</width></LineStyle><PolyStyle>{fill}</PolyStyle></Style>\n",
        colour.kml(0xff)
    )
}

/// A point style: Google Earth's round placemark icon tinted with `colour`, at `scale`.
fn kml_point_style(id: &str, colour: Colour, scale: f64) -> String {
    format!(
        "<Style id=\"{id}\"><IconStyle><color>{}</color><scale>{scale}</scale><Icon><href>http://maps.google.com/mapfiles/kml/shapes/placemark_circle.png</href></Icon></IconStyle></Style>\n",
        colour.kml(0xff)
    )
}

/// A Placemark in the element order of the KML 2.2 schema (OGC 07-147r2, `kml:AbstractFeatureGroup`:
/// name, visibility, description, TimePrimitive, styleUrl, then the geometry).
fn placemark(
    name: &str,
    visible: bool,
    description: Option<&str>,
    when: Option<&str>,
    style: &str,
    geometry: &str,
) -> String {
    let mut o = format!("<Placemark><name>{}</name>", xml_escape(name));
    if !visible {
        o.push_str("<visibility>0</visibility>");
    }
    if let Some(d) = description {
        let _ = write!(o, "<description>{}</description>", xml_escape(d));
    }
    if let Some(w) = when {
        let _ = write!(o, "<TimeStamp><when>{w}</when></TimeStamp>");
    }
    if !style.is_empty() {
        let _ = write!(o, "<styleUrl>#{style}</styleUrl>");
    }
    o.push_str(geometry);
    o.push_str("</Placemark>\n");
    o
}

fn kml_point(lat_deg: f64, lon_deg: f64) -> String {
    format!("<Point><coordinates>{lon_deg:.6},{lat_deg:.6},0</coordinates></Point>")
}

/// The colour and width of a track of each kind: the plan bold (Tol blue), the uncontrolled
/// flight (Tol rose), ensemble members thin grey, a cluster's track medium; a sweep's cases take
/// their colours from [`palette::case_colours`].
fn track_style(kind: TrackKind) -> (Colour, f64) {
    match kind {
        TrackKind::Planned => (Colour(0x44, 0x77, 0xaa), 4.0),
        TrackKind::Uncontrolled => (Colour(0xcc, 0x66, 0x77), 2.5),
        TrackKind::Member => (Colour(0x99, 0x99, 0x99), 1.0),
        TrackKind::Cluster => (Colour(0x33, 0x22, 0x88), 2.0),
        TrackKind::Case => (palette::GREY, 2.5),
    }
}

/// The style id of each series' track: `track-<kind>`, or `case-<i>` for sweep cases (a colour each).
fn track_style_ids(series: &[Series<'_>]) -> (Vec<String>, String) {
    let cases: Vec<usize> = (0..series.len()).filter(|&i| series[i].kind == TrackKind::Case).collect();
    let colours = palette::case_colours(cases.len());
    let mut styles = String::new();
    for k in TrackKind::ALL.iter().filter(|&&k| k != TrackKind::Case) {
        let (c, w) = track_style(*k);
        styles.push_str(&kml_line_style(&format!("track-{}", k.as_str()), c, w, 0));
    }
    for (j, c) in colours.iter().enumerate() {
        styles.push_str(&kml_line_style(&format!("case-{j}"), *c, 2.5, 0));
    }
    let ids = series
        .iter()
        .enumerate()
        .map(|(i, s)| match cases.iter().position(|&c| c == i) {
            Some(j) => format!("case-{j}"),
            None => format!("track-{}", s.kind.as_str()),
        })
        .collect();
    (ids, styles)
}

/// KML for Google Earth, in folders: `tracks` (each flight as a `gx:Track` with a `<when>` per point,
/// so the time slider replays it, absolute altitude, styled by its kind: planned, uncontrolled,
/// member, cluster, or a colour per sweep case), `tracks without time` (the same, a point a minute,
/// as plain LineStrings for viewers without the gx extension; hidden), `points` (launch and end
/// placemarks with their time stamp and a description: UTC and local time, altitude, speeds),
/// `airspace` and, for a Monte Carlo report, a folder per outcome cluster (its own 1σ and 2σ
/// landing ellipses and mean point, in the cluster's colour) and `landings` (every run's landing,
/// by cluster, with its run, UTC and local time, position, surface, speed and the requirements it
/// missed). Element order follows the KML 2.2 schema (tests validate it with `xmllint --schema`).
pub fn kml(name: &str, series: &[Series<'_>], airspace: Option<&Airspace>, mc: Option<&Report>) -> String {
    let mut o = kml_head(name, true);
    let (ids, styles) = track_style_ids(series);
    o.push_str(&styles);
    o.push_str(&kml_line_style("airspace", Colour(0x80, 0x80, 0x80), 3.0, 0));
    o.push_str(&kml_point_style("launch", Colour(0xff, 0xff, 0xff), 1.1));
    o.push_str(&kml_point_style("end", Colour(0x00, 0x00, 0x00), 1.1));
    o.push_str(&kml_point_style("nominal-landing", Colour(0x00, 0x00, 0x00), 1.4));
    if mc.is_some() {
        for k in ClusterKind::ALL {
            o.push_str(&kml_line_style(&format!("cluster-{}", k.as_str()), cluster_colour(k), 2.5, 0x30));
            o.push_str(&kml_point_style(&format!("landing-{}", k.as_str()), cluster_colour(k), 0.6));
        }
    }
    if let Some(r) = mc {
        for (m, c) in r.by_member.iter().zip(member_colours(r)) {
            o.push_str(&kml_point_style(&format!("member-{}", m.member), c, 0.6));
        }
    }
    let tracks: Vec<Vec<TrackPoint>> = series.iter().map(|s| track_points(s.flight)).collect();
    o.push_str("<Folder><name>tracks</name>\n");
    for ((s, pts), style) in series.iter().zip(&tracks).zip(&ids) {
        // Across the antimeridian the track is a gx:MultiTrack of the parts on either side (the
        // crossing point, its time interpolated, ends one and starts the next).
        let line: Vec<[f64; 4]> = pts.iter().map(|p| [p.lon_deg, p.lat_deg, p.altitude_m, p.t_s]).collect();
        let parts = cut_line(&line);
        let mut g = String::new();
        if parts.len() > 1 {
            g.push_str("<gx:MultiTrack><altitudeMode>absolute</altitudeMode><gx:interpolate>0</gx:interpolate>");
        }
        for part in &parts {
            g.push_str("<gx:Track><altitudeMode>absolute</altitudeMode>");
            // Time stamps are to the second: of points within the same second (the final state just
            // after the last sample) the later is kept, so that the stamps strictly increase.
            let mut stamped: Vec<(String, &[f64; 4])> = Vec::with_capacity(part.len());
            for p in part {
                let when = utc_after_launch(s.scenario, p[3]);
                if stamped.last().is_some_and(|(w, _)| *w == when) {
                    stamped.pop();
                }
                stamped.push((when, p));
            }
            for (when, _) in &stamped {
                let _ = write!(g, "<when>{when}</when>");
            }
            for (_, p) in &stamped {
                let _ = write!(g, "<gx:coord>{:.6} {:.6} {:.1}</gx:coord>", p[0], p[1], p[2]);
            }
            g.push_str("</gx:Track>");
        }
        if parts.len() > 1 {
            g.push_str("</gx:MultiTrack>");
        }
        let desc = format!("{} ({}): {}", s.flight.outcome.as_str(), s.kind.as_str(), s.flight.message);
        o.push_str(&placemark(&format!("{} track", s.label), true, Some(&desc), None, style, &g));
    }
    o.push_str("</Folder>\n<Folder><name>tracks without time</name><visibility>0</visibility>\n");
    for ((s, pts), style) in series.iter().zip(&tracks).zip(&ids) {
        // Every sixth point (a minute at the default sampling) and the last, as trajectory.geojson.
        let n = pts.len();
        let kept = pts.iter().enumerate().filter(|(i, _)| i % 6 == 0 || i + 1 == n).map(|(_, p)| p);
        let line: Vec<[f64; 3]> = kept.map(|p| [p.lon_deg, p.lat_deg, p.altitude_m]).collect();
        o.push_str(&placemark(&format!("{} track", s.label), false, None, None, style, &kml_line(&line)));
    }
    o.push_str("</Folder>\n<Folder><name>points</name>\n");
    for s in series {
        let f = s.flight;
        let (la, lo) = s.scenario.launch_deg();
        let launch = PointInfo::launch(s.scenario, f);
        let desc = format!("launch {}", launch.describe());
        o.push_str(&placemark("launch", true, Some(&desc), Some(&launch.time_utc), "launch", &kml_point(la, lo)));
        let end = f.final_state;
        let info = PointInfo::end(s.scenario, f);
        let desc = format!(
            "{}: {}, {}",
            f.outcome.as_str(),
            position_text(end.latitude_deg(), end.longitude_deg()),
            info.describe()
        );
        let style = if mc.is_some() { "nominal-landing" } else { "end" };
        let name = format!("{} {}", s.label, f.outcome.as_str());
        o.push_str(&placemark(
            &name,
            true,
            Some(&desc),
            Some(&info.time_utc),
            style,
            &kml_point(end.latitude_deg(), end.longitude_deg()),
        ));
    }
    o.push_str("</Folder>\n");
    if let Some(a) = airspace {
        o.push_str("<Folder><name>airspace</name>\n");
        o.push_str(&placemark("airspace", true, None, None, "airspace", &kml_polygon(&a.boundary())));
        o.push_str("</Folder>\n");
    }
    if let Some(r) = mc {
        let zone = series.first().map_or_else(|| LocalZone::at(f64::NAN, f64::NAN), |s| launch_zone(s.scenario));
        for c in r.clusters.iter().filter(|c| c.runs > 0) {
            let k = c.kind.as_str();
            let _ =
                writeln!(o, "<Folder><name>{} ({:.1} % of runs)</name>", cluster_name(c.kind), 100.0 * c.probability);
            if let Some(fp) = &c.footprint {
                for (label, e) in [("1σ", &fp.sigma1), ("2σ", &fp.sigma2)] {
                    let name = format!("{} {label} landing ellipse", cluster_name(c.kind));
                    o.push_str(&placemark(
                        &name,
                        true,
                        Some(&ellipse_text(e)),
                        None,
                        &format!("cluster-{k}"),
                        &kml_polygon(&ellipse_ring(fp, e)),
                    ));
                }
                let desc = format!("{} landings; 95 % within {:.1} km", fp.landed_runs, fp.radius95_km);
                let name = format!("{} mean landing point", cluster_name(c.kind));
                o.push_str(&placemark(
                    &name,
                    true,
                    Some(&desc),
                    None,
                    &format!("landing-{k}"),
                    &kml_point(fp.mean_lat_deg, fp.mean_lon_deg),
                ));
            }
            o.push_str("</Folder>\n");
        }
        // An ensemble's landings are shown by member (as the map page starts); by cluster hidden.
        let by_member = !r.by_member.is_empty();
        o.push_str(if by_member {
            "<Folder><name>landings</name><visibility>0</visibility>\n"
        } else {
            "<Folder><name>landings</name>\n"
        });
        for kind in ClusterKind::ALL {
            let runs: Vec<&RunResult> =
                r.results.iter().filter(|x| ClusterKind::of(x) == kind && x.landing_lat_deg.is_some()).collect();
            if runs.is_empty() {
                continue;
            }
            let _ = writeln!(o, "<Folder><name>{} landings</name>", cluster_name(kind));
            for x in runs {
                let (Some(la), Some(lo)) = (x.landing_lat_deg, x.landing_lon_deg) else { continue };
                let desc = run_lines(x, &zone).join("; ");
                o.push_str(&placemark(
                    &format!("run {}", x.run),
                    true,
                    Some(&desc),
                    x.landing_utc.as_deref(),
                    &format!("landing-{}", kind.as_str()),
                    &kml_point(la, lo),
                ));
            }
            o.push_str("</Folder>\n");
        }
        o.push_str("</Folder>\n");
        if by_member {
            o.push_str("<Folder><name>landings by ensemble member</name>\n");
            for m in &r.by_member {
                let _ = writeln!(o, "<Folder><name>member {} ({} runs)</name>", m.member, m.runs);
                for x in r.results.iter().filter(|x| x.member == Some(m.member)) {
                    let (Some(la), Some(lo)) = (x.landing_lat_deg, x.landing_lon_deg) else { continue };
                    o.push_str(&placemark(
                        &format!("run {}", x.run),
                        true,
                        Some(&run_lines(x, &zone).join("; ")),
                        x.landing_utc.as_deref(),
                        &format!("member-{}", m.member),
                        &kml_point(la, lo),
                    ));
                }
                o.push_str("</Folder>\n");
            }
            o.push_str("</Folder>\n");
        }
    }
    o.push_str("</Document>\n</kml>\n");
    o
}

/// A cluster's name for people: `direct landing`, `re-ascent`, `cut-down`.
pub fn cluster_name(k: ClusterKind) -> &'static str {
    match k {
        ClusterKind::DirectLanding => "direct landing",
        ClusterKind::Reascent => "re-ascent",
        ClusterKind::Terminated => "cut-down",
    }
}

/// Monte Carlo cluster colours, the same in every picture: direct landings Tol blue, re-ascents
/// Tol rose, cut-downs Tol green (Tol's 4-colour qualitative scheme, `palette`).
pub fn cluster_colour(k: ClusterKind) -> Colour {
    match k {
        ClusterKind::DirectLanding => Colour(0x44, 0x77, 0xaa),
        ClusterKind::Reascent => Colour(0xcc, 0x66, 0x77),
        ClusterKind::Terminated => Colour(0x11, 0x77, 0x33),
    }
}

/// The colours of an ensemble's members in a Monte Carlo report (one per entry of `by_member`, in
/// its order, [`palette::case_colours`]), the same on the map page, in the KML and the GeoJSON.
pub fn member_colours(r: &Report) -> Vec<Colour> {
    palette::case_colours(r.by_member.len())
}

/// The colour of ensemble member `member` in a Monte Carlo report ([`member_colours`]).
pub fn member_colour(r: &Report, member: u32) -> Option<Colour> {
    let k = r.by_member.iter().position(|m| m.member == member)?;
    member_colours(r).get(k).copied()
}

/// What a Monte Carlo run's popup and placemark say: the run, landing UTC and local time,
/// position, surface, speed, outcome (cluster), and the requirements it missed.
pub fn run_lines(x: &RunResult, zone: &LocalZone) -> Vec<String> {
    let mut lines = vec![format!("run {}", x.run)];
    if let Some(m) = x.member {
        lines.push(format!("ensemble member {m}"));
    }
    lines.push(format!("landing {}", x.landing_utc.as_deref().map_or("–".into(), |t| utc_and_local(t, zone))));
    if let (Some(la), Some(lo)) = (x.landing_lat_deg, x.landing_lon_deg) {
        lines.push(position_text(la, lo));
    }
    lines.push(format!("surface {}", x.landing_surface.map_or("–", |s| s.as_str())));
    lines.push(format!("landing speed {}", x.landing_speed_m_s.map_or("–".into(), |v| format!("{v:.2} m/s"))));
    lines.push(format!("outcome {} ({})", x.outcome.as_str(), cluster_name(ClusterKind::of(x))));
    lines.push(if x.success {
        "every requirement met".into()
    } else if x.missed.is_empty() {
        "a requirement missed".into()
    } else {
        format!("missed: {}", x.missed.join(", "))
    });
    lines
}

/// A landing ellipse of a footprint as a closed ring of (lat°, lon°) points around its mean point,
/// counterclockwise as [`Ellipse::points`] turns (RFC 7946 §3.1.6 exterior ring).
pub fn ellipse_ring(fp: &Footprint, e: &Ellipse) -> Vec<(f64, f64)> {
    let plane = LocalPlane::new(fp.mean_lat_deg, fp.mean_lon_deg);
    e.points(120).into_iter().map(|(east, north)| plane.unproject(east, north)).collect()
}

/// The size of an ellipse in words.
pub fn ellipse_text(e: &Ellipse) -> String {
    format!(
        "semi-axes {:.1} km × {:.1} km, major axis toward {:.0}°",
        e.semi_major_km, e.semi_minor_km, e.major_axis_azimuth_deg
    )
}

/// The same content as [`kml`] as a GeoJSON FeatureCollection: tracks (LineString with altitude,
/// `kind`), launch and end points, the airspace and, for a Monte Carlo report, each outcome
/// cluster's 2σ landing ellipse (Polygon) and mean point with its `cluster` and `probability`.
pub fn geojson(series: &[Series<'_>], airspace: Option<&Airspace>, mc: Option<&Report>) -> String {
    use serde_json::json;
    let r6 = |v: f64| (v * 1e6).round() / 1e6;
    let mut features = Vec::new();
    for s in series {
        let f = s.flight;
        let line: Vec<[f64; 3]> = f
            .samples
            .iter()
            .map(|p| p.state)
            .chain(std::iter::once(f.final_state))
            .map(|st| [r6(st.longitude_deg()), r6(st.latitude_deg()), (st.altitude_m * 10.0).round() / 10.0])
            .collect();
        features.push(json!({"type": "Feature", "properties": {"name": format!("{} track", s.label), "kind": s.kind.as_str()}, "geometry": line_geometry(&line)}));
        let (la, lo) = s.scenario.launch_deg();
        features.push(json!({"type": "Feature", "properties": {"name": "launch"}, "geometry": {"type": "Point", "coordinates": [lo, la]}}));
        let e = f.final_state;
        features.push(json!({"type": "Feature", "properties": {"name": format!("{} {}", s.label, f.outcome.as_str())}, "geometry": {"type": "Point", "coordinates": [r6(e.longitude_deg()), r6(e.latitude_deg())]}}));
    }
    if let Some(a) = airspace {
        features.push(
            json!({"type": "Feature", "properties": {"name": "airspace"}, "geometry": polygon_geometry(&a.boundary())}),
        );
    }
    for c in mc.iter().flat_map(|r| &r.clusters) {
        let Some(fp) = &c.footprint else { continue };
        let (k, p) = (c.kind.as_str(), c.probability);
        features.push(json!({"type": "Feature", "properties": {"name": format!("{} 2σ landing ellipse", cluster_name(c.kind)), "cluster": k, "probability": p}, "geometry": polygon_geometry(&ellipse_ring(fp, &fp.sigma2))}));
        features.push(json!({"type": "Feature", "properties": {"name": format!("{} mean landing point", cluster_name(c.kind)), "cluster": k, "probability": p, "radius95_km": fp.radius95_km}, "geometry": {"type": "Point", "coordinates": [r6(fp.mean_lon_deg), r6(fp.mean_lat_deg)]}}));
    }
    serde_json::to_string_pretty(&json!({"type": "FeatureCollection", "features": features})).unwrap_or_default() + "\n"
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The ground track as GeoJSON: a LineString with altitude plus launch and end points.
pub fn trajectory_geojson(scenario: &Scenario, flight: &Flight, summary: &Summary) -> String {
    let coords: Vec<[f64; 3]> = flight
        .samples
        .iter()
        .step_by(6)
        .map(|s| s.state)
        .chain(std::iter::once(flight.final_state))
        .map(|s| [round(s.longitude_deg(), 6), round(s.latitude_deg(), 6), round(s.altitude_m, 1)])
        .collect();
    let (lat0, lon0) = scenario.launch_deg();
    let end_name = if summary.landing_lat_deg.is_some() { "landing" } else { "end of simulation" };
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "features": [
            { "type": "Feature", "properties": { "name": "trajectory", "outcome": summary.outcome },
              "geometry": line_geometry(&coords) },
            { "type": "Feature", "properties": { "name": "launch", "time_utc": scenario.launch_time().to_string() },
              "geometry": { "type": "Point", "coordinates": [lon0, lat0] } },
            { "type": "Feature", "properties": { "name": end_name, "flight_time_s": round(summary.flight_time_s, 1),
                "range_km": round(summary.range_km, 3), "landing_speed_m_s": summary.landing_speed_m_s.map(|v| round(v, 3)) },
              "geometry": { "type": "Point", "coordinates": [round(summary.final_lon_deg, 6), round(summary.final_lat_deg, 6)] } }
        ]
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

/// The colour of each sweep landing: go/no-go when the sweep was judged against a mission, else
/// one colour per case ([`palette::case_colours`], in the table's order).
pub fn sweep_colours(landings: &[SweepLanding]) -> Vec<Colour> {
    if landings.iter().any(|l| l.go.is_some()) {
        landings.iter().map(|l| l.go.map_or(palette::GREY, palette::go_colour)).collect()
    } else {
        palette::case_colours(landings.len())
    }
}

/// What a sweep landing's popup and placemark say: landing UTC and local time, position, surface,
/// speed, outcome, and go/no-go when judged.
pub fn sweep_lines(l: &SweepLanding, zone: &LocalZone) -> Vec<String> {
    let mut lines = Vec::new();
    if let Some(go) = l.go {
        lines.push(if go { "GO: every requirement met".into() } else { "NO-GO: a requirement missed".to_string() });
    }
    lines.push(format!("landing {}", l.landing_utc.as_deref().map_or("–".into(), |t| utc_and_local(t, zone))));
    if let (Some(la), Some(lo)) = (l.lat_deg, l.lon_deg) {
        lines.push(position_text(la, lo));
    }
    lines.push(format!("surface {}", l.landing_surface.as_deref().unwrap_or("–")));
    lines.push(format!("landing speed {}", l.landing_speed_m_s.map_or("–".into(), |v| format!("{v:.2} m/s"))));
    lines.push(format!("outcome {}", l.outcome));
    lines
}

/// KML of a sweep's landing points (`landings.kml`): one placemark per case that landed, named by
/// its case (launch time, mass, drop altitude…), with its landing UTC and local time, position,
/// surface, speed, outcome (and go/no-go) in its description, stamped with its touchdown time
/// (Google Earth's time slider) and styled with its colour (go/no-go, or one per case as on the
/// map page); plus the launch point and, when given, the airspace.
pub fn sweep_landings_kml(
    title: &str,
    launch_deg: (f64, f64),
    landings: &[SweepLanding],
    airspace: Option<&Airspace>,
) -> String {
    let mut o = kml_head(&format!("{title} — landings"), false);
    let colours = sweep_colours(landings);
    let judged = landings.iter().any(|l| l.go.is_some());
    o.push_str(&kml_point_style("launch", Colour(0xff, 0xff, 0xff), 1.1));
    o.push_str(&kml_line_style("airspace", Colour(0x80, 0x80, 0x80), 3.0, 0));
    if judged {
        o.push_str(&kml_point_style("go", palette::GO, 1.0));
        o.push_str(&kml_point_style("no-go", palette::NO_GO, 1.0));
    } else {
        for (i, c) in colours.iter().enumerate() {
            o.push_str(&kml_point_style(&format!("case-{i}"), *c, 1.0));
        }
    }
    let (la, lo) = launch_deg;
    let zone = LocalZone::at(la, lo);
    o.push_str(&placemark(
        "launch",
        true,
        Some(&format!("launch site; local time zone {}", zone.describe())),
        None,
        "launch",
        &kml_point(la, lo),
    ));
    if let Some(a) = airspace {
        o.push_str(&placemark("airspace", true, None, None, "airspace", &kml_polygon(&a.boundary())));
    }
    for (i, l) in landings.iter().enumerate() {
        let (Some(la), Some(lo)) = (l.lat_deg, l.lon_deg) else { continue };
        let style = match l.go {
            Some(true) => "go".to_string(),
            Some(false) => "no-go".to_string(),
            None if judged => String::new(),
            None => format!("case-{i}"),
        };
        let desc = sweep_lines(l, &zone).join("; ");
        o.push_str(&placemark(&l.label, true, Some(&desc), l.landing_utc.as_deref(), &style, &kml_point(la, lo)));
    }
    o.push_str("</Document>\n</kml>\n");
    o
}

/// The same landing points as GeoJSON (`landings.geojson`): a Point per landed case with its `case`,
/// `landing_utc`, `landing_speed_m_s`, `landing_surface`, `outcome` (and `go` when judged), and the
/// launch point.
pub fn sweep_landings_geojson(launch_deg: (f64, f64), landings: &[SweepLanding]) -> String {
    use serde_json::json;
    let point = |la: f64, lo: f64| json!({"type": "Point", "coordinates": [round(lo, 6), round(la, 6)]});
    let mut features = vec![
        json!({"type": "Feature", "properties": {"name": "launch"}, "geometry": point(launch_deg.0, launch_deg.1)}),
    ];
    for l in landings {
        let (Some(la), Some(lo)) = (l.lat_deg, l.lon_deg) else { continue };
        let mut properties = json!({"case": l.label, "landing_utc": l.landing_utc, "landing_speed_m_s": l.landing_speed_m_s.map(|v| round(v, 3)), "landing_surface": l.landing_surface, "outcome": l.outcome});
        if let Some(go) = l.go {
            properties["go"] = json!(go);
        }
        features.push(json!({"type": "Feature", "properties": properties, "geometry": point(la, lo)}));
    }
    serde_json::to_string_pretty(&json!({"type": "FeatureCollection", "features": features})).unwrap_or_default() + "\n"
}

/// Longitudes unwrapped to within 180° of a centre: a continuous frame for plots (170° … 190° for a
/// flight across the antimeridian, where [−180, 180) jumps by 360°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonFrame {
    centre_deg: f64,
}

impl LonFrame {
    pub fn around(centre_deg: f64) -> Self {
        Self { centre_deg }
    }
    /// `lon_deg` in this frame: within [centre − 180, centre + 180).
    pub fn lon(&self, lon_deg: f64) -> f64 {
        self.centre_deg + crate::environment::earth::lon_difference_deg(lon_deg, self.centre_deg)
    }
}

/// A line of `[lon°, lat°, …]` points cut where it crosses the antimeridian (RFC 7946 §3.1.9): each
/// crossing ends one part at ±180° and starts the next at ∓180°, the crossing point interpolated
/// linearly in every component (latitude, altitude, time) between the two samples in the continuous
/// longitude frame. A segment crosses when its longitudes differ by more than 180° (the flight
/// takes the short way: its samples are seconds apart).
pub fn cut_line<const N: usize>(points: &[[f64; N]]) -> Vec<Vec<[f64; N]>> {
    let mut parts: Vec<Vec<[f64; N]>> = vec![Vec::new()];
    for (k, &b) in points.iter().enumerate() {
        if k > 0 {
            let a = points[k - 1];
            let d = b[0] - a[0];
            if d.abs() > 180.0 {
                let (meridian, b_lon) = if d < 0.0 { (180.0, b[0] + 360.0) } else { (-180.0, b[0] - 360.0) };
                let f = (meridian - a[0]) / (b_lon - a[0]);
                let mut c = a;
                for i in 1..N {
                    c[i] = a[i] + f * (b[i] - a[i]);
                }
                c[0] = meridian;
                let last = parts.last_mut().expect("a part");
                if last.last() != Some(&c) {
                    last.push(c);
                }
                c[0] = -meridian;
                parts.push(vec![c]);
                if f >= 1.0 {
                    continue;
                }
            }
        }
        parts.last_mut().expect("a part").push(b);
    }
    if parts.len() > 1 {
        parts.retain(|p| p.len() >= 2);
    }
    parts
}

/// A closed ring of (lat°, lon°) points as rings of `[lon°, lat°]` none of which crosses the
/// antimeridian (RFC 7946 §3.1.9): a ring that does is unwrapped into a continuous longitude frame
/// and clipped on both sides of the meridian it crosses (Sutherland–Hodgman on one half-plane each;
/// the orientation is kept), the far piece shifted by 360°. A ring that does not cross, or one
/// around a pole (it does not close in the continuous frame), comes back whole.
pub fn cut_ring(ring: &[(f64, f64)]) -> Vec<Vec<[f64; 2]>> {
    let plain: Vec<[f64; 2]> = ring.iter().map(|&(la, lo)| [lo, la]).collect();
    let mut u = plain.clone();
    for k in 1..u.len() {
        u[k][0] = u[k - 1][0] + crate::environment::earth::lon_difference_deg(plain[k][0], plain[k - 1][0]);
    }
    let closes = u.first().zip(u.last()).is_some_and(|(a, b)| (a[0] - b[0]).abs() < 1e-9);
    let (lo, hi) = u.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[0]), h.max(p[0])));
    if !closes || (lo >= -180.0 && hi <= 180.0) {
        return vec![plain];
    }
    let m = if hi > 180.0 { 180.0 } else { -180.0 };
    let clip = |keep_west: bool| -> Vec<[f64; 2]> {
        let inside = |p: &[f64; 2]| if keep_west { p[0] <= m } else { p[0] >= m };
        let mut out: Vec<[f64; 2]> = Vec::new();
        for w in u.windows(2) {
            let (a, b) = (w[0], w[1]);
            let cross = || {
                let f = (m - a[0]) / (b[0] - a[0]);
                [m, a[1] + f * (b[1] - a[1])]
            };
            match (inside(&a), inside(&b)) {
                (true, true) => out.push(b),
                (true, false) => out.push(cross()),
                (false, true) => {
                    out.push(cross());
                    out.push(b);
                }
                (false, false) => {}
            }
        }
        if let Some(&first) = out.first() {
            out.push(first);
        }
        out
    };
    let shift = |mut r: Vec<[f64; 2]>, by: f64| {
        r.iter_mut().for_each(|p| p[0] += by);
        r
    };
    let (west, east) = (clip(true), clip(false));
    let (west, east) = if m > 0.0 { (west, shift(east, -360.0)) } else { (shift(west, 360.0), east) };
    [west, east].into_iter().filter(|r| r.len() >= 4).collect()
}

/// A GeoJSON line geometry of `[lon, lat, …]` points: a LineString, or a MultiLineString when it
/// crosses the antimeridian ([`cut_line`]).
fn line_geometry(points: &[[f64; 3]]) -> serde_json::Value {
    let parts = cut_line(points);
    match parts.as_slice() {
        [one] => serde_json::json!({"type": "LineString", "coordinates": one}),
        _ => serde_json::json!({"type": "MultiLineString", "coordinates": parts}),
    }
}

/// A GeoJSON polygon geometry of a closed (lat, lon) ring: a Polygon, or a MultiPolygon when it
/// crosses the antimeridian ([`cut_ring`]); coordinates rounded to 6 decimals.
fn polygon_geometry(ring: &[(f64, f64)]) -> serde_json::Value {
    let pieces: Vec<Vec<[f64; 2]>> =
        cut_ring(ring).into_iter().map(|r| r.into_iter().map(|p| [round(p[0], 6), round(p[1], 6)]).collect()).collect();
    match pieces.as_slice() {
        [one] => serde_json::json!({"type": "Polygon", "coordinates": [one]}),
        _ => {
            serde_json::json!({"type": "MultiPolygon", "coordinates": pieces.iter().map(|p| vec![p]).collect::<Vec<_>>()})
        }
    }
}

/// KML geometry of a line of `[lon, lat, alt]` points: a LineString, or a MultiGeometry of them when
/// it crosses the antimeridian.
fn kml_line(points: &[[f64; 3]]) -> String {
    let parts: Vec<String> = cut_line(points)
        .iter()
        .map(|p| {
            let c = coords(p.iter().map(|q| (q[1], q[0], q[2])));
            format!("<LineString><altitudeMode>absolute</altitudeMode><coordinates>{c}</coordinates></LineString>")
        })
        .collect();
    if parts.len() == 1 {
        parts.concat()
    } else {
        format!("<MultiGeometry>{}</MultiGeometry>", parts.concat())
    }
}

/// KML geometry of a closed (lat, lon) ring: a Polygon, or a MultiGeometry of them across the
/// antimeridian.
fn kml_polygon(ring: &[(f64, f64)]) -> String {
    let parts: Vec<String> = cut_ring(ring)
        .iter()
        .map(|r| {
            let c = coords(r.iter().map(|p| (p[1], p[0], 0.0)));
            format!("<Polygon><outerBoundaryIs><LinearRing><coordinates>{c}</coordinates></LinearRing></outerBoundaryIs></Polygon>")
        })
        .collect();
    if parts.len() == 1 {
        parts.concat()
    } else {
        format!("<MultiGeometry>{}</MultiGeometry>", parts.concat())
    }
}

/// The landings of a Monte Carlo report as GeoJSON (`landings.geojson`): a Point per landed run with
/// its run, landing speed, outcome, launch and landing UTC, cluster, feasibility, success, flight
/// time and landing surface, and the mean landing point.
pub fn montecarlo_landings_geojson(r: &Report) -> String {
    use serde_json::json;
    let mut features: Vec<serde_json::Value> = r
        .results
        .iter()
        .filter_map(|x| Some((x, x.landing_lat_deg?, x.landing_lon_deg?)))
        .map(|(x, la, lo)| {
            let mut f = json!({"type": "Feature", "properties": {"run": x.run, "landing_speed_m_s": x.landing_speed_m_s, "outcome": x.outcome.as_str(), "launch_utc": x.launch_utc, "landing_utc": x.landing_utc, "cluster": ClusterKind::of(x).as_str(), "feasible": x.feasible, "success": x.success, "flight_time_s": round(x.flight_time_s, 1), "landing_surface": x.landing_surface.map(|s| s.as_str())}, "geometry": {"type": "Point", "coordinates": [round(lo, 6), round(la, 6)]}});
            // An ensemble's runs: the member flown and its colour (as on the map page and in the KML).
            if let Some(m) = x.member {
                f["properties"]["member"] = json!(m);
                if let Some(c) = member_colour(r, m) {
                    f["properties"]["marker-color"] = json!(c.hex());
                }
            }
            f
        })
        .collect();
    if let Some(f) = &r.footprint {
        features.push(json!({"type": "Feature", "properties": {"name": "mean landing point", "radius95_km": f.radius95_km}, "geometry": {"type": "Point", "coordinates": [round(f.mean_lon_deg, 6), round(f.mean_lat_deg, 6)]}}));
    }
    serde_json::to_string_pretty(&json!({"type": "FeatureCollection", "features": features})).unwrap_or_default() + "\n"
}

/// The colour of each series' track, as in every picture: the plan, the uncontrolled flight, members
/// and clusters by their kind; sweep cases one each ([`palette::case_colours`]). When two series
/// would share a colour (two plans), every series gets a case colour instead.
pub fn series_colours(series: &[Series<'_>]) -> Vec<Colour> {
    let cases = palette::case_colours(series.iter().filter(|s| s.kind == TrackKind::Case).count());
    let mut next = cases.iter();
    let by_kind: Vec<Colour> = series
        .iter()
        .map(|s| match s.kind {
            TrackKind::Case => next.next().copied().unwrap_or(palette::GREY),
            k => track_style(k).0,
        })
        .collect();
    let mut seen = by_kind.clone();
    seen.sort_by_key(|c| (c.0, c.1, c.2));
    seen.dedup();
    if seen.len() < by_kind.len() && series.iter().all(|s| s.kind != TrackKind::Member) {
        palette::case_colours(series.len())
    } else {
        by_kind
    }
}
