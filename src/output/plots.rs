//! SVG plots (plotters) of flights against time and of ground tracks, the Monte Carlo landing
//! scatter and the ballast-rate chart.

use crate::analysis::montecarlo::{ClusterKind, Ellipse, Report};
use crate::analysis::sweeps::{Cell, SweepLanding, Table};
use crate::environment::airspace::{Airspace, LocalPlane};
use crate::environment::earth;
use crate::environment::surface::{on_box_edge, LandPolygons};
use crate::environment::time::UtcInstant;
use crate::error::{DrawError, ZpbError};
use crate::output::files::write_file;
use crate::output::maps::{cluster_colour, cluster_name, ellipse_ring, series_colours, sweep_colours, LonFrame};
use crate::output::palette::{self, Colour, Legend, Mark};
use crate::output::web::group_landings;
use crate::output::Series;
use plotters::coord::CoordTranslate;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const COLOURS: [RGBColor; 4] =
    [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];
const SIZE: (u32, u32) = (900, 520);

/// Every chart here is drawn on plotters' SVG backend, whose errors are I/O errors.
trait Svg: DrawingBackend<ErrorType = std::io::Error> {}
impl<DB: DrawingBackend<ErrorType = std::io::Error>> Svg for DB {}

fn plot_error(source: impl Into<DrawError>, name: &str) -> ZpbError {
    ZpbError::Plot { path: name.into(), source: source.into() }
}

/// The points of an ellipse around (cx, cy), km east/north.
fn points_of(e: &Ellipse, cx: f64, cy: f64) -> Vec<(f64, f64)> {
    e.points(120).into_iter().map(|(x, y)| (cx + x, cy + y)).collect()
}

/// A chart on plain f64 axes.
type Chart2d<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A titled chart with labelled axes on `root`: the frame every chart here uses.
fn axes<'a, DB: Svg + 'a>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    desc: (&str, &str),
    y_label_area: u32,
) -> Result<Chart2d<'a, DB>, DrawError> {
    axes_with(root, title, x, y, desc, y_label_area, &|v| format!("{v}"), &|v| format!("{v}"))
}

/// [`axes`] with label formatters for x and y.
#[allow(clippy::too_many_arguments)]
fn axes_with<'a, DB: Svg + 'a>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    desc: (&str, &str),
    y_label_area: u32,
    x_label: &dyn Fn(&f64) -> String,
    y_label: &dyn Fn(&f64) -> String,
) -> Result<Chart2d<'a, DB>, DrawError> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(y_label_area)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    chart
        .configure_mesh()
        .x_desc(desc.0)
        .y_desc(desc.1)
        .x_label_formatter(x_label)
        .y_label_formatter(y_label)
        .label_style(("sans-serif", 14))
        .draw()?;
    Ok(chart)
}

/// The x axis of a chart against time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeAxis {
    /// Plain numbers (e.g. drop altitude) under the given description.
    Plain,
    /// Clock time UTC on the main axis (x in hours after `reference`, the first launch), time since
    /// that launch as a secondary axis on top.
    Clock { reference: UtcInstant },
}

/// `h` hours after `reference` as a clock label: `16:00`, with the day (`09 04:00`) when the chart
/// spans more than one UTC day.
fn clock_label(reference: UtcInstant, h: f64, with_day: bool) -> String {
    let t = reference.plus_seconds((h * 3600.0 / 60.0).round() * 60.0);
    let (_, _, d, sod) = t.civil();
    let m = (sod / 60.0).round() as i64;
    if with_day {
        format!("{d:02}d {:02}:{:02}", m / 60 % 24, m % 60)
    } else {
        format!("{:02}:{:02}", m / 60 % 24, m % 60)
    }
}

/// A longitude label with its hemisphere: `105.5°E`, `3.2°W` (wrapped into [−180, 180)).
pub fn lon_label(lon_deg: f64) -> String {
    let l = crate::environment::earth::lon_difference_deg(lon_deg, 0.0);
    let v = trim_number(l.abs());
    if v == "0" || (l.abs() - 180.0).abs() < 1e-9 {
        format!("{v}°")
    } else {
        format!("{v}°{}", if l < 0.0 { 'W' } else { 'E' })
    }
}

/// A latitude label with its hemisphere: `39.5°N`, `12°S`.
pub fn lat_label(lat_deg: f64) -> String {
    let v = trim_number(lat_deg.abs());
    if v == "0" {
        "0°".into()
    } else {
        format!("{v}°{}", if lat_deg < 0.0 { 'S' } else { 'N' })
    }
}

/// A tick value without trailing zeros (at most 3 decimals).
fn trim_number(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The legend box every chart uses.
fn draw_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>, position: SeriesLabelPosition) -> Result<(), DrawError>
where
    DB: Svg + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}

/// Where the legend goes: of the corners and edge middles of the plot area, the one whose legend box
/// would cover the fewest points of the curves (each segment cut into 1 %-of-the-axes steps, so a
/// line crossing the box counts even between its samples); ties go to the first in the list, upper
/// right first. `plot_px` is the plot area in pixels, `labels` the legend's entries. Returns the spot, the
/// number of curve points its box covers and the box height as a fraction of the plot height.
fn legend_spot(
    curves: &[&[(f64, f64)]],
    x: (f64, f64),
    y: (f64, f64),
    labels: &[&str],
    plot_px: (f64, f64),
) -> (SeriesLabelPosition, usize, f64) {
    use SeriesLabelPosition as P;
    // The legend box as drawn by plotters with a 14 px font: a 20 px marker, about 7.5 px per
    // character, 20 px per row, plus its padding and its 10 px distance from the frame.
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let (w, h) =
        (((chars * 7.5 + 55.0) / plot_px.0).min(1.0), ((labels.len() as f64 * 20.0 + 25.0) / plot_px.1).min(1.0));
    let norm = |p: (f64, f64)| ((p.0 - x.0) / (x.1 - x.0), (p.1 - y.0) / (y.1 - y.0));
    let mut points: Vec<(f64, f64)> = Vec::new();
    for c in curves {
        for pair in c.windows(2) {
            let (a, b) = (norm(pair[0]), norm(pair[1]));
            let steps = (((b.0 - a.0).abs().max((b.1 - a.1).abs())) / 0.01).ceil().clamp(1.0, 1000.0) as usize;
            points.extend((0..steps).map(|k| {
                let f = k as f64 / steps as f64;
                (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))
            }));
        }
        points.extend(c.last().map(|&p| norm(p)));
    }
    // (position, box left edge, box bottom edge) in plot fractions.
    let (left, mid_x, right) = (0.0, (1.0 - w) / 2.0, 1.0 - w);
    let (bottom, mid_y, top) = (0.0, (1.0 - h) / 2.0, 1.0 - h);
    let spots = [
        (P::UpperRight, right, top),
        (P::UpperLeft, left, top),
        (P::LowerRight, right, bottom),
        (P::LowerLeft, left, bottom),
        (P::UpperMiddle, mid_x, top),
        (P::LowerMiddle, mid_x, bottom),
        (P::MiddleRight, right, mid_y),
        (P::MiddleLeft, left, mid_y),
    ];
    let covered = |(x0, y0): (f64, f64)| {
        points.iter().filter(|p| p.0 >= x0 && p.0 <= x0 + w && p.1 >= y0 && p.1 <= y0 + h).count()
    };
    let mut best = (usize::MAX, P::UpperRight);
    for (pos, x0, y0) in spots {
        let n = covered((x0, y0));
        if n < best.0 {
            best = (n, pos);
        }
    }
    (best.1, best.0, h)
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad, hi + pad)
}

/// A line chart of several named (x, y) series, each in its colour.
fn line_chart(
    title: &str,
    time: TimeAxis,
    x_desc: &str,
    y_desc: &str,
    lines: &[(String, Vec<(f64, f64)>)],
    colours: &[Colour],
) -> Result<String, DrawError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let (x0, x1) = range(lines.iter().flat_map(|l| l.1.iter().map(|p| p.0)));
        let (y0, mut y1) = range(lines.iter().flat_map(|l| l.1.iter().map(|p| p.1)));
        let curves: Vec<&[(f64, f64)]> = lines.iter().map(|l| l.1.as_slice()).collect();
        let labels: Vec<&str> = lines.iter().map(|l| l.0.as_str()).collect();
        let top = if matches!(time, TimeAxis::Clock { .. }) { 40 } else { 0 };
        let px = plot_area_px(SIZE, 70, top);
        let (mut spot, covered, h) = legend_spot(&curves, (x0, x1), (y0, y1), &labels, px);
        if covered > 0 {
            // No free spot: raise the top of the y axis by the legend's height, so that the band
            // above the curves is free, and put the legend there.
            y1 += (y1 - y0) * h / (1.0 - h).max(0.2);
            spot = legend_spot(&curves, (x0, x1), (y0, y1), &labels, px).0;
        }
        let mut chart = match time {
            TimeAxis::Plain => axes(&root, title, (x0, x1), (y0, y1), (x_desc, y_desc), 70)?,
            TimeAxis::Clock { reference } => {
                let with_day = x1 - x0 > 20.0 || {
                    let (_, _, d0, _) = reference.plus_seconds(x0 * 3600.0).civil();
                    let (_, _, d1, _) = reference.plus_seconds(x1 * 3600.0).civil();
                    d0 != d1
                };
                let (yy, mm, dd, _) = reference.civil();
                let desc = if with_day {
                    format!("time (UTC; day of month and hour), launch {yy}-{mm:02}-{dd:02}")
                } else {
                    format!("time (UTC), {yy}-{mm:02}-{dd:02}")
                };
                let mut c = ChartBuilder::on(&root)
                    .caption(title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(45)
                    .top_x_label_area_size(top)
                    .y_label_area_size(70)
                    .build_cartesian_2d(x0..x1, y0..y1)?
                    .set_secondary_coord(x0..x1, y0..y1);
                c.configure_mesh()
                    .x_desc(desc)
                    .y_desc(y_desc)
                    .x_label_formatter(&|h| clock_label(reference, *h, with_day))
                    .label_style(("sans-serif", 14))
                    .draw()?;
                c.configure_secondary_axes()
                    .x_desc(x_desc)
                    .x_label_formatter(&|h| trim_number(*h))
                    .label_style(("sans-serif", 13))
                    .draw()?;
                draw_lines(&mut c, lines, colours, spot)?;
                root.present()?;
                drop(c);
                drop(root);
                return Ok(svg);
            }
        };
        draw_lines(&mut chart, lines, colours, spot)?;
        root.present()?;
    }
    Ok(svg)
}

/// Draws each line in its colour and the legend at `spot`.
fn draw_lines<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    lines: &[(String, Vec<(f64, f64)>)],
    colours: &[Colour],
    spot: SeriesLabelPosition,
) -> Result<(), DrawError>
where
    DB: Svg + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate<From = (f64, f64)>,
{
    for (i, (label, pts)) in lines.iter().enumerate() {
        let c = colours.get(i).map_or(COLOURS[i % COLOURS.len()], |c| RGBColor(c.0, c.1, c.2));
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    draw_legend(chart, spot)
}

/// The plot area inside a chart of `size` pixels drawn by [`axes`] with a y-label area of
/// `y_label_area` pixels and a top label area of `top` (margins 15, caption about 30, x-label area 45).
fn plot_area_px(size: (u32, u32), y_label_area: u32, top: u32) -> (f64, f64) {
    (f64::from(size.0) - f64::from(y_label_area) - 30.0, f64::from(size.1) - 45.0 - 30.0 - 30.0 - f64::from(top))
}

/// A line chart of named (x, y) series with the legend where it covers the fewest curve points, as SVG.
pub fn chart(title: &str, x_desc: &str, y_desc: &str, lines: &[(String, Vec<(f64, f64)>)]) -> Result<String, ZpbError> {
    let colours = palette::case_colours(lines.len());
    line_chart(title, TimeAxis::Plain, x_desc, y_desc, lines, &colours).map_err(|e| plot_error(e, title))
}

/// Time series of the flights against clock time (UTC, with time since launch on a secondary axis):
/// altitude, vertical speed, film/gas/air temperature of the first flight, helium vented; and the
/// ground track with the airspace. Returns the files written.
pub fn flight_plots(dir: &Path, series: &[Series<'_>], airspace: Option<&Airspace>) -> Result<Vec<PathBuf>, ZpbError> {
    let time = clock_of(series);
    let reference = match time {
        TimeAxis::Clock { reference } => reference,
        TimeAxis::Plain => UtcInstant::from_unix_seconds(0.0),
    };
    // Hours after the first launch: each flight's own launch offset plus its time since launch.
    let hours = |s: &Series<'_>, t: f64| {
        (s.scenario.setup.environment.launch_time.unix_seconds() - reference.unix_seconds() + t) / 3600.0
    };
    let since = if series.len() > 1 && launch_spread_s(series) > 0.0 {
        "time since the first launch (h)"
    } else {
        "time since launch (h)"
    };
    let colours = series_colours(series);
    // One line per flight, a point per sample.
    let per_series =
        |f: &dyn Fn(&Series<'_>, &crate::sim::flight::Sample) -> (f64, f64)| -> Vec<(String, Vec<(f64, f64)>)> {
            series.iter().map(|s| (s.label.clone(), s.flight.samples.iter().map(|p| f(s, p)).collect())).collect()
        };
    let by = |f: &dyn Fn(&crate::sim::flight::Sample) -> f64| per_series(&|s, p| (hours(s, p.t_s), f(p)));
    let mut charts: Vec<(&str, Result<String, DrawError>)> = vec![
        (
            "altitude.svg",
            line_chart("Altitude", time, since, "altitude (km)", &by(&|p| p.state.altitude_m / 1000.0), &colours),
        ),
        (
            "vertical_speed.svg",
            line_chart(
                "Vertical speed",
                time,
                since,
                "vertical speed (m/s, up positive)",
                &by(&|p| p.state.vertical_speed_m_s),
                &colours,
            ),
        ),
    ];
    let helium = per_series(&|s, p| (hours(s, p.t_s), s.flight.initial.helium_mass_kg - p.state.helium_mass_kg));
    charts.push((
        "helium_vented.svg",
        line_chart("Helium vented (ducts and valve)", time, since, "helium vented (kg)", &helium, &colours),
    ));
    if let Some(s) = series.first() {
        let env = &s.scenario.setup.environment;
        let pick = |f: &dyn Fn(&crate::sim::flight::Sample) -> f64| {
            s.flight.samples.iter().map(|p| (hours(s, p.t_s), f(p))).collect::<Vec<_>>()
        };
        let temps = vec![
            ("film".to_string(), pick(&|p| p.state.film_temperature_k)),
            ("helium".to_string(), pick(&|p| p.state.gas_temperature_k)),
            (
                "air".to_string(),
                pick(&|p| {
                    env.air(p.t_s, p.state.latitude_rad, p.state.longitude_rad, p.state.altitude_m).temperature_k
                }),
            ),
        ];
        charts.push((
            "temperatures.svg",
            line_chart(
                &format!("Film, helium and air temperature — {}", s.label),
                time,
                since,
                "temperature (K)",
                &temps,
                &palette::case_colours(3),
            ),
        ));
    }
    charts.push(("ground_track.svg", ground_track(series, airspace).map(|p| p.svg)));
    let mut written = Vec::new();
    for (name, chart) in charts {
        let svg = chart.map_err(|e| plot_error(e, name))?;
        write_file(dir, name, &svg)?;
        written.push(dir.join(name));
    }
    Ok(written)
}

/// The clock axis of a set of flights: from the earliest launch.
fn clock_of(series: &[Series<'_>]) -> TimeAxis {
    series
        .iter()
        .map(|s| s.scenario.setup.environment.launch_time)
        .min_by(|a, b| a.unix_seconds().total_cmp(&b.unix_seconds()))
        .map_or(TimeAxis::Plain, |reference| TimeAxis::Clock { reference })
}

fn launch_spread_s(series: &[Series<'_>]) -> f64 {
    let t: Vec<f64> = series.iter().map(|s| s.scenario.setup.environment.launch_time.unix_seconds()).collect();
    t.iter().copied().fold(f64::NEG_INFINITY, f64::max) - t.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Altitude and vertical speed of flights against clock time, for a page that prints them (the
/// briefing): `(altitude.svg, vertical_speed.svg)`.
pub fn altitude_and_speed(series: &[Series<'_>]) -> Result<(String, String), ZpbError> {
    let time = clock_of(series);
    let reference = match time {
        TimeAxis::Clock { reference } => reference.unix_seconds(),
        TimeAxis::Plain => 0.0,
    };
    let colours = series_colours(series);
    let by = |f: &dyn Fn(&crate::sim::flight::Sample) -> f64| -> Vec<(String, Vec<(f64, f64)>)> {
        series
            .iter()
            .map(|s| {
                let offset = s.scenario.setup.environment.launch_time.unix_seconds() - reference;
                (s.label.clone(), s.flight.samples.iter().map(|p| ((offset + p.t_s) / 3600.0, f(p))).collect())
            })
            .collect()
    };
    let since = "time since launch (h)";
    let alt = line_chart("Altitude", time, since, "altitude (km)", &by(&|p| p.state.altitude_m / 1000.0), &colours)
        .map_err(|e| plot_error(e, "altitude"))?;
    let speed = line_chart(
        "Vertical speed",
        time,
        since,
        "vertical speed (m/s, up positive)",
        &by(&|p| p.state.vertical_speed_m_s),
        &colours,
    )
    .map_err(|e| plot_error(e, "vertical speed"))?;
    Ok((alt, speed))
}

/// A polyline or a closed ring of a map picture: its (lat°, lon°) points, colour and width (px).
pub type Stroke = (Vec<(f64, f64)>, Colour, u32);

/// A point on a map picture.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub colour: Colour,
    pub mark: Mark,
    /// Radius, px.
    pub size: u32,
    /// Text drawn on the point (a count of coincident landings).
    pub text: Option<String>,
}

/// What a map picture shows: lines (tracks), closed rings (airspace, ellipses), points (drawn in
/// order, the last on top), and the legends of its side panel. Coordinates (lat°, lon°).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MapPicture {
    pub title: String,
    pub lines: Vec<Stroke>,
    pub rings: Vec<Stroke>,
    pub points: Vec<MapPoint>,
    pub legends: Vec<Legend>,
    /// The longitude the picture's continuous frame is centred on (the launch).
    pub centre_lon_deg: f64,
}

/// A drawn map picture and where its parts went, in pixels of the SVG: the plot area and the
/// legend panel (beside it, never over it), and the scale bar's box.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnMap {
    pub svg: String,
    pub plot_px: [f64; 4],
    pub legend_px: [f64; 4],
    /// Every point and line vertex drawn, px (for tests: none inside the legend).
    pub data_px: Vec<(f64, f64)>,
}

/// Width of a map picture's legend panel, px.
const LEGEND_PANEL_PX: u32 = 270;

/// Draws a map picture: equal ground scale, longitudes and latitudes labelled °E/°W and °N/°S, the
/// land (Natural Earth 1:50m), a scale bar in the lower left corner, the rings, lines and points,
/// and the legends in a panel to the right of the plot, so that no legend covers data or the scale
/// bar.
pub fn map_picture(m: &MapPicture, size: (u32, u32)) -> Result<DrawnMap, DrawError> {
    let frame = LonFrame::around(m.centre_lon_deg);
    let all: Vec<(f64, f64)> = m
        .lines
        .iter()
        .flat_map(|l| l.0.iter())
        .chain(m.rings.iter().flat_map(|r| r.0.iter()))
        .copied()
        .chain(m.points.iter().map(|p| (p.lat_deg, p.lon_deg)))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|(la, lo)| (frame.lon(lo), la))
        .collect();
    let (mut x0, mut x1) = range(all.iter().map(|p| p.0));
    let (mut y0, mut y1) = range(all.iter().map(|p| p.1));
    let plot_w = f64::from(size.0 - LEGEND_PANEL_PX);
    // Room for the scale bar below the data: 8 % of the height.
    y0 -= 0.09 * (y1 - y0);
    let cos = ((y0 + y1) / 2.0).to_radians().cos().max(0.05);
    let aspect = (plot_w - 100.0) / (f64::from(size.1) - 80.0);
    let (w_km, h_km) = ((x1 - x0) * cos, y1 - y0);
    if w_km / h_km < aspect {
        let extra = (h_km * aspect / cos - (x1 - x0)) / 2.0;
        x0 -= extra;
        x1 += extra;
    } else {
        let extra = (w_km / aspect - h_km) / 2.0;
        y0 -= extra;
        y1 += extra;
    }
    let mut svg = String::new();
    let plot_px;
    let mut data_px = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(plot_w as u32);
        let mut chart =
            axes_with(&left, &m.title, (x0, x1), (y0, y1), ("longitude", "latitude"), 70, &|v| lon_label(*v), &|v| {
                lat_label(*v)
            })?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        plot_px = [f64::from(px.start), f64::from(py.start), f64::from(px.end), f64::from(py.end)];
        let coast = draw_land(&mut chart, (x0, x1), (y0, y1))?;
        draw_scale_bar(&mut chart, (x0, x1), (y0, y1))?;
        let rgb = |c: Colour| RGBColor(c.0, c.1, c.2);
        let to_xy = |p: &(f64, f64)| (frame.lon(p.1), p.0);
        for (ring, c, w) in &m.rings {
            let pts: Vec<(f64, f64)> = ring.iter().map(to_xy).collect();
            chart.draw_series(std::iter::once(Polygon::new(pts.clone(), rgb(*c).mix(0.08).filled())))?;
            chart.draw_series(LineSeries::new(pts, rgb(*c).stroke_width(*w)))?;
        }
        for (line, c, w) in &m.lines {
            let pts: Vec<(f64, f64)> = line.iter().map(to_xy).collect();
            data_px.extend(pts.iter().map(|&p| chart.backend_coord(&p)).map(|(a, b)| (f64::from(a), f64::from(b))));
            chart.draw_series(LineSeries::new(pts, rgb(*c).stroke_width(*w)))?;
        }
        for p in &m.points {
            let xy = to_xy(&(p.lat_deg, p.lon_deg));
            let (bx, by) = chart.backend_coord(&xy);
            data_px.push((f64::from(bx), f64::from(by)));
            let c = rgb(p.colour);
            let r = p.size as i32;
            match p.mark {
                Mark::Cross => {
                    chart.draw_series(std::iter::once(Cross::new(xy, r, c.stroke_width(3))))?;
                }
                Mark::Area | Mark::Line => {
                    chart.draw_series(std::iter::once(TriangleMarker::new(xy, r, c.filled())))?;
                }
                Mark::Dot => {
                    chart.draw_series([Circle::new(xy, r, c.filled()), Circle::new(xy, r, BLACK.stroke_width(1))])?;
                }
            }
            if let Some(t) = &p.text {
                let font = ("sans-serif", 13).into_font().color(&BLACK);
                left.draw(&Text::new(t.clone(), (bx + r + 2, by - 7), font))?;
            }
        }
        // The legend panel.
        let mut y = 50;
        let x = 10;
        let font = ("sans-serif", 13).into_font();
        let mut legends = m.legends.clone();
        if coast {
            legends.push(Legend::new("map").row(COAST, Mark::Line, "coastline (Natural Earth 1:50m)"));
        }
        for l in &legends {
            right.draw(&Text::new(l.heading.clone(), (x, y), ("sans-serif", 14).into_font().style(FontStyle::Bold)))?;
            y += 20;
            for row in &l.rows {
                let c = hex_rgb(&row.colour);
                let mid = (x + 10, y + 7);
                match row.mark {
                    Mark::Line => right.draw(&PathElement::new(vec![(x, mid.1), (x + 20, mid.1)], c.stroke_width(3))),
                    Mark::Area => right.draw(&Rectangle::new([(x, y + 1), (x + 20, y + 13)], c.stroke_width(2))),
                    Mark::Cross => right.draw(&Cross::new(mid, 5, c.stroke_width(3))),
                    Mark::Dot => right.draw(&Circle::new(mid, 5, c.filled())),
                }?;
                for (k, part) in wrap(&row.label, 30).into_iter().enumerate() {
                    right.draw(&Text::new(part, (x + 28, y + 16 * k as i32), font.clone()))?;
                    if k > 0 {
                        y += 16;
                    }
                }
                y += 19;
            }
            if let Some(bar) = &l.scale {
                let n = bar.stops.len().max(2);
                let w = 200 / (n as i32 - 1);
                for (i, pair) in bar.stops.windows(2).enumerate() {
                    let c = hex_rgb(&pair[0]);
                    let xa = x + i as i32 * w;
                    right.draw(&Rectangle::new([(xa, y), (xa + w, y + 12)], c.filled()))?;
                }
                y += 16;
                right.draw(&Text::new(bar.from.clone(), (x, y), font.clone()))?;
                y += 16;
                right.draw(&Text::new(format!("→ {}", bar.to), (x, y), font.clone()))?;
                y += 19;
            }
            y += 10;
        }
        root.present()?;
    }
    let legend_px = [plot_w, 0.0, f64::from(size.0), f64::from(size.1)];
    Ok(DrawnMap { svg, plot_px, legend_px, data_px })
}

fn hex_rgb(h: &str) -> RGBColor {
    let v = u32::from_str_radix(h.trim_start_matches('#'), 16).unwrap_or(0x777777);
    RGBColor((v >> 16) as u8, (v >> 8) as u8, v as u8)
}

/// Words of `text` in lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![String::new()];
    for w in text.split_whitespace() {
        let last = lines.last_mut().expect("a line");
        if !last.is_empty() && last.chars().count() + 1 + w.chars().count() > width {
            lines.push(w.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(w);
        }
    }
    lines
}

/// The launch of a flight as a map point: a black triangle (the ground track and the briefing map).
fn launch_point(s: &Series<'_>) -> MapPoint {
    let (lat_deg, lon_deg) = s.scenario.launch_deg();
    MapPoint { lat_deg, lon_deg, colour: Colour(0, 0, 0), mark: Mark::Line, size: 8, text: None }
}

/// The ground track picture of flights: each track in its colour, the launch (triangle) and each
/// end (cross), the airspace, the land, a scale bar, the legend beside the map.
pub fn ground_track(series: &[Series<'_>], airspace: Option<&Airspace>) -> Result<DrawnMap, DrawError> {
    let colours = series_colours(series);
    let mut m = MapPicture {
        title: "Ground track".into(),
        centre_lon_deg: series.first().map_or(0.0, |s| s.scenario.launch_deg().1),
        ..MapPicture::default()
    };
    let labels: Vec<String> = series.iter().map(|s| s.label.clone()).collect();
    let mut legend = if series.iter().all(|s| s.kind == crate::output::TrackKind::Case) {
        Legend::of_cases("tracks", &labels, Mark::Line)
    } else {
        let mut l = Legend::new("tracks");
        for (s, c) in series.iter().zip(&colours) {
            l = l.row(*c, Mark::Line, s.label.clone());
        }
        l
    };
    for (s, c) in series.iter().zip(&colours) {
        let pts: Vec<(f64, f64)> =
            s.flight.samples.iter().map(|p| (p.state.latitude_deg(), p.state.longitude_deg())).collect();
        m.lines.push((pts, *c, 2));
    }
    if let Some(a) = airspace {
        m.rings.push((a.boundary(), palette::GREY, 2));
        legend = legend.row(palette::GREY, Mark::Area, "airspace");
    }
    for (s, c) in series.iter().zip(&colours) {
        let e = s.flight.final_state;
        m.points.push(MapPoint {
            lat_deg: e.latitude_deg(),
            lon_deg: e.longitude_deg(),
            colour: *c,
            mark: Mark::Cross,
            size: 6,
            text: None,
        });
    }
    m.points.extend(series.first().map(launch_point));
    legend = legend.row(Colour(0, 0, 0), Mark::Line, "launch (triangle)").row(
        Colour(0, 0, 0),
        Mark::Cross,
        "landing / end (cross)",
    );
    m.legends.push(legend);
    map_picture(&m, SIZE)
}

/// The picture of a sweep's landings (`landings.svg`): the launch, the airspace when given, each
/// landing place coloured by go/no-go (crosses for no-go) or by case, coincident landings as one
/// marker with their count.
pub fn sweep_landings_svg(
    title: &str,
    launch_deg: (f64, f64),
    landings: &[SweepLanding],
    airspace: Option<&Airspace>,
) -> Result<String, ZpbError> {
    let colours = sweep_colours(landings);
    let judged = landings.iter().any(|l| l.go.is_some());
    let mut m =
        MapPicture { title: format!("Landings — {title}"), centre_lon_deg: launch_deg.1, ..MapPicture::default() };
    let mut legend = if judged {
        let go = landings.iter().filter(|l| l.go == Some(true)).count();
        Legend::go_no_go(go, landings.len() - go)
    } else {
        let labels: Vec<String> = landings.iter().map(|l| l.label.clone()).collect();
        Legend::of_cases("landings by case", &labels, Mark::Dot)
    };
    if let Some(a) = airspace {
        m.rings.push((a.boundary(), palette::GREY, 2));
        legend = legend.row(palette::GREY, Mark::Area, "airspace");
    }
    m.points.push(MapPoint {
        lat_deg: launch_deg.0,
        lon_deg: launch_deg.1,
        colour: Colour(0, 0, 0),
        mark: Mark::Line,
        size: 8,
        text: None,
    });
    legend = legend.row(Colour(0, 0, 0), Mark::Line, "launch (triangle)");
    let groups = group_landings(landings);
    for g in &groups {
        let members: Vec<&SweepLanding> = g.members.iter().map(|&i| &landings[i]).collect();
        let go = members.iter().all(|l| l.go == Some(true));
        let (colour, mark) = if judged {
            (palette::go_colour(go), if go { Mark::Dot } else { Mark::Cross })
        } else {
            (colours[g.members[0]], Mark::Dot)
        };
        let text = (members.len() > 1).then(|| format!("×{}", members.len()));
        m.points.push(MapPoint { lat_deg: g.lat_deg, lon_deg: g.lon_deg, colour, mark, size: 6, text });
    }
    if groups.iter().any(|g| g.members.len() > 1) {
        legend = legend.row(Colour(0, 0, 0), Mark::Dot, "×N: N cases landed at one point");
    }
    let unlanded = landings.iter().filter(|l| l.lat_deg.is_none()).count();
    if unlanded > 0 {
        legend = legend.row(palette::GREY, Mark::Cross, format!("{unlanded} case(s) did not land (not drawn)"));
    }
    m.legends.push(legend);
    map_picture(&m, SIZE).map(|d| d.svg).map_err(|e| plot_error(e, "landings.svg"))
}

/// The briefing's map for print: the planned and uncontrolled tracks, the airspace, every Monte
/// Carlo landing by outcome cluster, each cluster's 1σ and 2σ ellipses, and the nominal landing on
/// top of everything.
pub fn briefing_map(
    series: &[Series<'_>],
    airspace: Option<&Airspace>,
    r: Option<&Report>,
) -> Result<String, ZpbError> {
    let colours = series_colours(series);
    let mut m = MapPicture {
        title: "Tracks and landings".into(),
        centre_lon_deg: series.first().map_or(0.0, |s| s.scenario.launch_deg().1),
        ..MapPicture::default()
    };
    let mut tracks = Legend::new("tracks");
    for (s, c) in series.iter().zip(&colours) {
        let pts: Vec<(f64, f64)> =
            s.flight.samples.iter().map(|p| (p.state.latitude_deg(), p.state.longitude_deg())).collect();
        m.lines.push((pts, *c, if s.kind == crate::output::TrackKind::Planned { 3 } else { 2 }));
        tracks = tracks.row(*c, Mark::Line, s.label.clone());
    }
    if let Some(a) = airspace {
        m.rings.push((a.boundary(), palette::GREY, 2));
        tracks = tracks.row(palette::GREY, Mark::Area, "airspace");
    }
    if let Some(s) = series.first() {
        m.points.push(launch_point(s));
        tracks = tracks.row(Colour(0, 0, 0), Mark::Line, "launch (triangle)");
    }
    if let Some(r) = r {
        let mut clusters = Legend::new(format!("Monte Carlo landings ({} runs)", r.runs));
        for c in r.clusters.iter().filter(|c| c.runs > 0) {
            let col = cluster_colour(c.kind);
            for x in r.results.iter().filter(|x| ClusterKind::of(x) == c.kind) {
                if let (Some(la), Some(lo)) = (x.landing_lat_deg, x.landing_lon_deg) {
                    m.points.push(MapPoint {
                        lat_deg: la,
                        lon_deg: lo,
                        colour: col,
                        mark: Mark::Dot,
                        size: 2,
                        text: None,
                    });
                }
            }
            if let Some(fp) = &c.footprint {
                m.rings.push((ellipse_ring(fp, &fp.sigma1), col, 1));
                m.rings.push((ellipse_ring(fp, &fp.sigma2), col, 2));
            }
            clusters = clusters.row(
                col,
                Mark::Dot,
                format!("{} {:.1} % (1σ, 2σ ellipses)", cluster_name(c.kind), 100.0 * c.probability),
            );
        }
        clusters = clusters.row(
            Colour(0x1d, 0x5f, 0xa8),
            Mark::Area,
            format!("P(water) {:.1} %", 100.0 * r.probability_water_landing),
        );
        m.legends.push(clusters);
    }
    // The nominal landing last: on top.
    if let Some(s) = series.first() {
        let e = s.flight.final_state;
        m.points.push(MapPoint {
            lat_deg: e.latitude_deg(),
            lon_deg: e.longitude_deg(),
            colour: Colour(0, 0, 0),
            mark: Mark::Cross,
            size: 9,
            text: None,
        });
        tracks = tracks.row(Colour(0, 0, 0), Mark::Cross, format!("{} landing (on top)", s.label));
    }
    m.legends.insert(0, tracks);
    map_picture(&m, (900, 620)).map(|d| d.svg).map_err(|e| plot_error(e, "briefing map"))
}

/// Land inside the plot's box filled, and its coastline (Natural Earth 1:50m), under the tracks;
/// whether any coast was drawn (for the legend).
fn draw_land<'a, DB: Svg + 'a>(
    chart: &mut Chart2d<'a, DB>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<bool, DrawError> {
    let rings = LandPolygons::natural_earth_50m().rings_in_box(y0, y1, x0, x1);
    let (fill, coast) = (RGBColor(236, 229, 206), RGBColor(COAST.0, COAST.1, COAST.2));
    chart.draw_series(rings.iter().map(|r| Polygon::new(r.clone(), fill.mix(0.75).filled())))?;
    // The coast: each ring's edges, less those the clipping laid along the box.
    let mut paths: Vec<Vec<(f64, f64)>> = Vec::new();
    for r in &rings {
        let mut run: Vec<(f64, f64)> = Vec::new();
        for w in r.windows(2) {
            if on_box_edge(w[0], w[1], y0, y1, x0, x1) {
                if run.len() > 1 {
                    paths.push(std::mem::take(&mut run));
                }
                run.clear();
            } else {
                if run.is_empty() {
                    run.push(w[0]);
                }
                run.push(w[1]);
            }
        }
        if run.len() > 1 {
            paths.push(run);
        }
    }
    if paths.is_empty() {
        return Ok(false);
    }
    chart.draw_series(paths.into_iter().map(|p| PathElement::new(p, coast.stroke_width(1))))?;
    Ok(true)
}

/// The coastline's colour.
const COAST: Colour = Colour(70, 110, 160);

/// The largest 1, 2 or 5 × 10^k not above `x` (x > 0).
fn nice_below(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * p).find(|&v| v <= x).unwrap_or(p)
}

/// A scale bar in the lower left corner: a round length near a fifth of the plot's width, in km at
/// the plot's middle latitude (WGS-84 prime-vertical radius).
fn draw_scale_bar<'a, DB: Svg + 'a>(
    chart: &mut Chart2d<'a, DB>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let lat = (0.5 * (y0 + y1)).to_radians();
    let km_per_deg = earth::normal_radius_m(lat) * lat.cos() * std::f64::consts::PI / 180.0 / 1000.0;
    let width_km = (x1 - x0) * km_per_deg;
    if !(width_km.is_finite() && width_km > 0.0) {
        return Ok(());
    }
    let bar_km = nice_below(width_km / 5.0);
    let (xa, y) = (x0 + 0.04 * (x1 - x0), y0 + 0.05 * (y1 - y0));
    let xb = xa + bar_km / km_per_deg;
    let tick = 0.015 * (y1 - y0);
    let label = if bar_km >= 1.0 { format!("{bar_km:.0} km") } else { format!("{:.0} m", bar_km * 1000.0) };
    let black = BLACK.stroke_width(2);
    chart.draw_series([
        PathElement::new(vec![(xa, y), (xb, y)], black),
        PathElement::new(vec![(xa, y - tick), (xa, y + tick)], black),
        PathElement::new(vec![(xb, y - tick), (xb, y + tick)], black),
    ])?;
    chart
        // The text hangs below its anchor: lift it by its height (14 px of the ~400 px plot) over the bar.
        .draw_series(std::iter::once(Text::new(
            label,
            (xa, y + tick + 0.045 * (y1 - y0)),
            ("sans-serif", 14).into_font(),
        )))?;
    Ok(())
}

/// The Monte Carlo landing scatter (km east/north of the mean landing point), coloured by outcome
/// cluster (direct landing, re-ascent, cut-down), with the 1σ and 2σ ellipses of all landings, each
/// cluster's own 2σ ellipse, and the airspace boundary.
pub fn landing_scatter(dir: &Path, r: &Report, airspace: Option<&Airspace>) -> Result<PathBuf, ZpbError> {
    let name = "landing_scatter.svg";
    let Some(f) = &r.footprint else {
        return Err(plot_error(DrawError::NothingToDraw("fewer than two landings"), name));
    };
    let plane = LocalPlane::new(f.mean_lat_deg, f.mean_lon_deg);
    let pts_of = |kind: ClusterKind| -> Vec<(f64, f64)> {
        r.results
            .iter()
            .filter(|x| ClusterKind::of(x) == kind)
            .filter_map(|x| Some(plane.project(x.landing_lat_deg?, x.landing_lon_deg?)))
            .map(|p| (p[0], p[1]))
            .collect()
    };
    let clusters: Vec<(ClusterKind, Vec<(f64, f64)>)> = ClusterKind::ALL.iter().map(|&k| (k, pts_of(k))).collect();
    let boundary: Vec<(f64, f64)> = airspace
        .map(|a| a.boundary().into_iter().map(|(la, lo)| plane.project(la, lo)).map(|p| (p[0], p[1])).collect())
        .unwrap_or_default();
    // Each cluster's own 1σ and 2σ ellipses (never one ellipse over two clusters).
    type Ring = Vec<(f64, f64)>;
    let ellipses: Vec<(ClusterKind, Ring, Ring)> = r
        .clusters
        .iter()
        .filter_map(|c| {
            let fp = c.footprint.as_ref()?;
            let o = plane.project(fp.mean_lat_deg, fp.mean_lon_deg);
            Some((c.kind, points_of(&fp.sigma1, o[0], o[1]), points_of(&fp.sigma2, o[0], o[1])))
        })
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (700, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(e, name))?;
        let half = clusters
            .iter()
            .flat_map(|c| c.1.iter())
            .chain(ellipses.iter().flat_map(|e| e.2.iter()))
            .chain(&boundary)
            .map(|p| p.0.abs().max(p.1.abs()))
            .fold(1.0, f64::max)
            * 1.08;
        let title = format!(
            "Landing scatter — {} runs, seed {}, P(water) {:.1} %",
            r.runs,
            r.seed,
            100.0 * r.probability_water_landing
        );
        let mut chart = axes(
            &root,
            &title,
            (-half, half),
            (-half, half),
            ("east of mean landing point (km)", "north of mean landing point (km)"),
            60,
        )
        .map_err(|e| plot_error(e, name))?;
        if !boundary.is_empty() {
            let grey = RGBColor(120, 120, 120);
            chart
                .draw_series(LineSeries::new(boundary.clone(), grey.stroke_width(2)))
                .map_err(|e| plot_error(e, name))?
                .label("airspace")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(2)));
        }
        let mut labels: Vec<String> = Vec::new();
        for (kind, pts) in clusters.iter().filter(|c| !c.1.is_empty()) {
            let k = cluster_colour(*kind);
            let c = RGBColor(k.0, k.1, k.2);
            let share = r.clusters.iter().find(|x| x.kind == *kind).map_or(0.0, |x| x.probability);
            let label = format!("{} ({:.1} %; 1σ, 2σ ellipses)", cluster_name(*kind), 100.0 * share);
            labels.push(label.clone());
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 2, c.mix(0.6).filled())))
                .map_err(|e| plot_error(e, name))?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
            for (_, e1, e2) in ellipses.iter().filter(|e| e.0 == *kind) {
                chart.draw_series(LineSeries::new(e1.clone(), c.stroke_width(1))).map_err(|e| plot_error(e, name))?;
                chart.draw_series(LineSeries::new(e2.clone(), c.stroke_width(2))).map_err(|e| plot_error(e, name))?;
            }
        }
        let mut curves: Vec<&[(f64, f64)]> = vec![&boundary];
        curves.extend(ellipses.iter().flat_map(|e| [e.1.as_slice(), e.2.as_slice()]));
        curves.extend(clusters.iter().flat_map(|c| c.1.chunks(1)));
        if !boundary.is_empty() {
            labels.push("airspace".into());
        }
        let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
        let spot = legend_spot(&curves, (-half, half), (-half, half), &labels, plot_area_px((700, 700), 60, 0)).0;
        draw_legend(&mut chart, spot).map_err(|e| plot_error(e, name))?;
        root.present().map_err(|e| plot_error(e, name))?;
    }
    write_file(dir, name, &svg)?;
    Ok(dir.join(name))
}

/// The ballast table's rate against drop altitude, one line per float time, as SVG.
pub fn ballast_chart(t: &Table) -> Result<String, ZpbError> {
    let col = |name: &str| t.columns.iter().position(|c| c.0 == name);
    let (Some(fi), Some(zi), Some(ri)) = (col("float_min"), col("drop_altitude_m"), col("rate_kg_s")) else {
        return Err(plot_error(DrawError::NothingToDraw("not a ballast table"), "ballast_rate.svg"));
    };
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in &t.rows {
        if let (Cell::Number(f), Cell::Number(z), Cell::Number(k)) = (&r[fi], &r[zi], &r[ri]) {
            let label = format!("float {f:.0} min");
            match lines.iter_mut().find(|l| l.0 == label) {
                Some(l) => l.1.push((z / 1000.0, *k)),
                None => lines.push((label, vec![(z / 1000.0, *k)])),
            }
        }
    }
    chart("Softest-landing ballast rate", "ballast drop altitude (km)", "ballast flow rate (kg/s)", &lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_goes_where_no_curve_is() {
        let (x, y, px) = ((0.0, 10.0), (0.0, 10.0), (800.0, 400.0));
        let labels = ["a curve label"];
        // A line along the top of the plot covers both upper corners: the lower right is free.
        let top = [(0.0, 9.9), (10.0, 9.9)];
        assert_eq!(legend_spot(&[&top], x, y, &labels, px).0, SeriesLabelPosition::LowerRight);
        // A line down the right edge (two samples only: the segment between them counts): upper left.
        let right = [(9.9, 0.0), (9.9, 10.0)];
        assert_eq!(legend_spot(&[&right], x, y, &labels, px).0, SeriesLabelPosition::UpperLeft);
        // Nothing drawn: the first choice, upper right.
        assert_eq!(legend_spot(&[], x, y, &labels, px).0, SeriesLabelPosition::UpperRight);
    }
}
