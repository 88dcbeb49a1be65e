//! The crew's briefing (`zpb brief`): one self-contained page (`briefing.html`, printable on A4 and
//! Letter) and the same numbers as one JSON object (`briefing.json`): the plan in words, every
//! requirement with its margin, go/no-go by launch time (the launch window), the Monte Carlo risk
//! (P(success), P(inside the airspace), P(water), landing p5/p50/p95 per outcome cluster), the map
//! (a static SVG for print, the interactive map on screen), altitude and vertical speed against
//! clock time, the weather source with its model run and age, every warning, zpb's version and the
//! inputs' SHA-256 hashes. Times are UTC with the launch site's local time beside them.
//!
//! [`run`] computes (it calls the planner, the launch-window sweep and the Monte Carlo; nothing
//! here computes physics of its own), [`Briefing::new`] gathers the numbers, [`Briefing::html`]
//! lays them out.

use crate::analysis::montecarlo::stats::percentiles;
use crate::analysis::montecarlo::{self, ClusterKind, Percentiles, Report};
use crate::analysis::robust::{self, RobustPlan};
use crate::analysis::sweeps::{self, Table};
use crate::config::mission::Mission;
use crate::environment::surface::Surface;
use crate::environment::time::UtcInstant;
use crate::error::ZpbError;
use crate::output::localtime::{self, LocalZone};
use crate::output::maps::{cluster_colour, cluster_name, launch_zone, position_text, utc_and_local};
use crate::output::palette;
use crate::output::text::{duration_words, strategy_words};
use crate::output::{plots, web, Series, TrackKind};
use crate::planner::assess::Requirement;
use crate::planner::optimize::{self, PlanResult};
use crate::progress::Observer;
use crate::sim::flight::Flight;
use crate::sim::summary::Summary;
use serde::Serialize;
use std::fmt::Write as _;

/// Format version of `briefing.json`.
pub const BRIEFING_SCHEMA_VERSION: u32 = 1;

/// What a briefing is computed from.
pub struct BriefRun<'a> {
    pub mission: &'a Mission,
    pub plan: PlanResult,
    /// The robust plan's validation, for a robust mission.
    pub robust: Option<RobustPlan>,
    pub planned: Flight,
    pub uncontrolled: Flight,
    pub window: Table,
    pub montecarlo: Report,
}

/// Plans the mission (robustly when it has a `robust` block), flies the plan and the uncontrolled
/// balloon, re-plans it at each of `times` (the launch window, open loop) and disperses the plan
/// over `runs` Monte Carlo runs of seed `seed`.
pub fn run<'a>(
    mission: &'a Mission,
    times: &[UtcInstant],
    runs: usize,
    seed: u64,
    progress: &dyn Observer,
) -> Result<BriefRun<'a>, ZpbError> {
    let (plan, robust) = if mission.robust.is_some() {
        let r = robust::plan(mission, progress)?;
        (r.plan.clone(), Some(r))
    } else {
        (optimize::plan(mission, progress)?, None)
    };
    let (planned, _) = crate::fly(&mission.scenario, &plan.strategy)?;
    let (uncontrolled, _) = crate::fly(&mission.scenario, &crate::Strategy::None {})?;
    let window = sweeps::launch_window(mission, times, progress)?;
    let mc = montecarlo::run(mission, &plan.strategy, mission.dispersions(), runs, seed, progress)?;
    Ok(BriefRun { mission, plan, robust, planned, uncontrolled, window, montecarlo: mc })
}

/// A warning of the briefing: a stable code, a sentence, how often (runs, launch times).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BriefWarning {
    pub code: String,
    pub message: String,
    pub count: u32,
}

/// An input file and its SHA-256.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputHash {
    pub role: String,
    pub path: String,
    pub bytes: u64,
    pub sha256: String,
}

/// A time as UTC (machine-readable) and as local time at the launch site (for people).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Time {
    pub utc: String,
    pub local: String,
}

impl Time {
    fn of(zone: &LocalZone, utc: &str) -> Self {
        Self { utc: utc.to_string(), local: zone.format_text(utc) }
    }
}

/// The plan as flown.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanBrief {
    /// The strategy in words.
    pub words: String,
    pub feasible: bool,
    /// Requirements missed, worst first.
    pub missed: Vec<String>,
    pub outcome: String,
    pub launch: Time,
    pub landing: Option<Time>,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    pub landing_surface: Option<String>,
    pub landing_speed_m_s: Option<f64>,
    pub flight_time_s: f64,
    pub float_altitude_m: Option<f64>,
    pub max_altitude_m: f64,
    pub range_km: f64,
    pub azimuth_deg: f64,
    pub ballast_used_kg: f64,
    pub uncontrolled_outcome: String,
    pub uncontrolled_range_km: f64,
    pub uncontrolled_landing: Option<Time>,
    /// A robust plan's out-of-sample validation: success probability and its runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub validation_success_probability: Option<f64>,
}

/// One launch time of the window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowRow {
    pub launch: Time,
    pub go: bool,
    pub range_km: Option<f64>,
    pub landing_speed_m_s: Option<f64>,
    pub landing: Option<Time>,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    pub landing_surface: Option<String>,
    pub missed: String,
}

/// One outcome cluster of the Monte Carlo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClusterBrief {
    pub cluster: ClusterKind,
    pub runs: usize,
    pub probability: f64,
    /// Of its runs that landed: in water.
    pub probability_water: f64,
    /// Landing distance from the launch, km (p5/p50/p95, nearest rank).
    pub landing_range_km: Option<Percentiles>,
    pub landing_speed_m_s: Option<Percentiles>,
    pub flight_time_s: Option<Percentiles>,
    /// Landing time p5/p50/p95, UTC and local.
    pub landing_time: Option<[Time; 3]>,
    pub mean_landing_lat_deg: Option<f64>,
    pub mean_landing_lon_deg: Option<f64>,
    pub radius95_km: Option<f64>,
}

/// The Monte Carlo risk.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RiskBrief {
    pub runs: usize,
    pub seed: u64,
    pub probability_success: f64,
    pub probability_inside_airspace: f64,
    pub probability_water: f64,
    pub clusters: Vec<ClusterBrief>,
}

/// Where the weather comes from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeatherBrief {
    pub atmosphere: String,
    pub wind: String,
    pub files: Vec<String>,
    /// A forecast's model run (GRIB2 reference time); none for soundings and fits.
    pub model_run: Option<Time>,
    /// Launch time minus the model run, h (the forecast's lead at launch).
    pub lead_at_launch_h: Option<f64>,
    /// Briefing time minus the model run, h.
    pub age_h: Option<f64>,
    pub text: String,
}

/// Everything the briefing shows, as `briefing.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Briefing {
    pub schema_version: u32,
    pub zpb_version: String,
    pub generated: Time,
    pub mission: String,
    pub mission_path: String,
    pub description: String,
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    pub time_zone: LocalZone,
    pub time_zone_data: String,
    pub plan: PlanBrief,
    pub requirements: Vec<Requirement>,
    pub launch_window: Vec<WindowRow>,
    pub montecarlo: RiskBrief,
    pub weather: WeatherBrief,
    pub warnings: Vec<BriefWarning>,
    pub inputs: Vec<InputHash>,
}

/// SHA-256 of a file, hex.
fn sha256_file(path: &str) -> Result<(u64, String), ZpbError> {
    use sha2::Digest;
    let bytes = std::fs::read(path).map_err(|cause| ZpbError::Write { path: path.into(), source: cause })?;
    let digest = sha2::Sha256::digest(&bytes);
    Ok((bytes.len() as u64, digest.iter().map(|b| format!("{b:02x}")).collect()))
}

fn column(t: &Table, name: &str) -> Option<usize> {
    t.columns.iter().position(|c| c.0 == name)
}

impl Briefing {
    /// The briefing of a computed run, generated at `now`.
    pub fn new(b: &BriefRun<'_>, now: UtcInstant) -> Result<Self, ZpbError> {
        let m = b.mission;
        let sc = &m.scenario;
        let zone = launch_zone(sc);
        let (lat0, lon0) = sc.launch_deg();
        let s: &Summary = &b.plan.summary;
        let (_, free) = (&b.uncontrolled, Summary::new(&sc.setup, &b.uncontrolled)?);
        let t = |u: &str| Time::of(&zone, u);
        let plan = PlanBrief {
            words: strategy_words(&b.plan.strategy),
            feasible: b.robust.as_ref().map_or(b.plan.feasible, |r| r.plan.feasible),
            missed: b.plan.binding.clone(),
            outcome: s.outcome.as_str().into(),
            launch: t(&s.launch_utc),
            landing: s.landing_utc.as_deref().map(t),
            landing_lat_deg: s.landing_lat_deg,
            landing_lon_deg: s.landing_lon_deg,
            landing_surface: s.landing_surface.map(|x| x.as_str().into()),
            landing_speed_m_s: s.landing_speed_m_s,
            flight_time_s: s.flight_time_s,
            float_altitude_m: s.float_altitude_m,
            max_altitude_m: s.max_altitude_m,
            range_km: s.range_km,
            azimuth_deg: s.azimuth_deg,
            ballast_used_kg: s.ballast_dropped_kg,
            uncontrolled_outcome: free.outcome.as_str().into(),
            uncontrolled_range_km: free.range_km,
            uncontrolled_landing: free.landing_utc.as_deref().map(t),
            validation_success_probability: b.robust.as_ref().map(|r| r.validation.success_probability),
        };
        // The launch window, by column name.
        let w = &b.window;
        let text = |row: &[sweeps::Cell], name: &str| match column(w, name).map(|i| &row[i]) {
            Some(sweeps::Cell::Text(x)) => Some(x.clone()),
            _ => None,
        };
        let number = |row: &[sweeps::Cell], name: &str| match column(w, name).map(|i| &row[i]) {
            Some(sweeps::Cell::Number(x)) => Some(*x),
            _ => None,
        };
        let launch_window: Vec<WindowRow> = w
            .rows
            .iter()
            .map(|row| WindowRow {
                launch: t(&text(row, "launch_utc").unwrap_or_default()),
                go: matches!(column(w, "feasible").map(|i| &row[i]), Some(sweeps::Cell::Flag(true))),
                range_km: number(row, "range_km"),
                landing_speed_m_s: number(row, "landing_speed_m_s"),
                landing: text(row, "landing_utc").as_deref().map(t),
                landing_lat_deg: number(row, "landing_lat_deg"),
                landing_lon_deg: number(row, "landing_lon_deg"),
                landing_surface: text(row, "landing_surface"),
                missed: text(row, "missed").unwrap_or_default(),
            })
            .collect();
        let r = &b.montecarlo;
        let clusters = r
            .clusters
            .iter()
            .map(|c| {
                let runs: Vec<&montecarlo::RunResult> =
                    r.results.iter().filter(|x| ClusterKind::of(x) == c.kind).collect();
                let landed: Vec<&&montecarlo::RunResult> =
                    runs.iter().filter(|x| x.landing_lat_deg.is_some()).collect();
                let ranges = landed.iter().filter_map(|x| {
                    let (la, lo) = (x.landing_lat_deg?, x.landing_lon_deg?);
                    Some(crate::environment::earth::geodesic_inverse(lat0, lon0, la, lo).0 / 1000.0)
                });
                let times: Vec<f64> = landed
                    .iter()
                    .filter_map(|x| UtcInstant::parse(x.landing_utc.as_deref()?).ok())
                    .map(|u| u.unix_seconds())
                    .collect();
                let landing_time = percentiles(times.into_iter()).map(|p| {
                    [p.p5, p.p50, p.p95].map(|v| {
                        let u = UtcInstant::from_unix_seconds(v).to_string();
                        t(&u)
                    })
                });
                let water = landed.iter().filter(|x| x.landing_surface == Some(Surface::Water)).count();
                ClusterBrief {
                    cluster: c.kind,
                    runs: c.runs,
                    probability: c.probability,
                    probability_water: water as f64 / landed.len().max(1) as f64,
                    landing_range_km: percentiles(ranges),
                    landing_speed_m_s: percentiles(landed.iter().filter_map(|x| x.landing_speed_m_s)),
                    flight_time_s: percentiles(runs.iter().map(|x| x.flight_time_s)),
                    landing_time,
                    mean_landing_lat_deg: c.footprint.as_ref().map(|f| f.mean_lat_deg),
                    mean_landing_lon_deg: c.footprint.as_ref().map(|f| f.mean_lon_deg),
                    radius95_km: c.footprint.as_ref().map(|f| f.radius95_km),
                }
            })
            .collect();
        let montecarlo = RiskBrief {
            runs: r.runs,
            seed: r.seed,
            probability_success: r.probability_feasible,
            probability_inside_airspace: r.probability_inside_airspace,
            probability_water: r.probability_water_landing,
            clusters,
        };
        let inputs_echo = m.inputs_echo(&b.plan.strategy, None);
        let run = match (&inputs_echo.atmosphere[..], &inputs_echo.wind[..]) {
            ("gfs", _) | (_, "gfs") => Some(crate::analysis::kinematic::dataset_time(sc)),
            _ => None,
        };
        let launch_time = sc.setup.environment.launch_time;
        let weather = WeatherBrief {
            atmosphere: inputs_echo.atmosphere.clone(),
            wind: inputs_echo.wind.clone(),
            files: inputs_echo.weather_files.clone(),
            model_run: run.map(|u| t(&u.to_string())),
            lead_at_launch_h: run.map(|u| (launch_time.unix_seconds() - u.unix_seconds()) / 3600.0),
            age_h: run.map(|u| (now.unix_seconds() - u.unix_seconds()) / 3600.0),
            text: weather_words(&inputs_echo.atmosphere, &inputs_echo.wind),
        };
        let mut inputs = Vec::new();
        let mut add = |role: &str, path: &str| -> Result<(), ZpbError> {
            if path.is_empty() || inputs.iter().any(|i: &InputHash| i.path == path) {
                return Ok(());
            }
            let (bytes, sha256) = sha256_file(path)?;
            inputs.push(InputHash { role: role.into(), path: path.into(), bytes, sha256 });
            Ok(())
        };
        add("mission", &m.path)?;
        if std::path::Path::new(sc.source()).is_file() {
            add("scenario", sc.source())?;
        }
        for f in &inputs_echo.weather_files {
            add("weather", f)?;
        }
        let warnings = collect_warnings(b, &launch_window);
        Ok(Self {
            schema_version: BRIEFING_SCHEMA_VERSION,
            zpb_version: crate::sim::summary::ZPB_VERSION.into(),
            generated: t(&now.to_string()),
            mission: m.name().to_string(),
            mission_path: m.path.clone(),
            description: m.description().unwrap_or_default().to_string(),
            launch_lat_deg: lat0,
            launch_lon_deg: lon0,
            time_zone: zone.clone(),
            time_zone_data: format!("tzf-rs boundaries {}, IANA tz via chrono-tz", localtime::boundary_data_version()),
            plan,
            requirements: b.plan.requirements.clone(),
            launch_window,
            montecarlo,
            weather,
            warnings,
            inputs,
        })
    }

    /// `briefing.json`.
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// What the mission requires of the landing surface, in words.
fn water_rule(m: &Mission) -> String {
    let r = &m.requirements;
    let any = r.landing_surface == crate::config::mission::LandingSurfaceRule::Any;
    match (any, r.max_water_probability) {
        (false, _) => "landing on land is a requirement (landing_surface: land): a water landing is a no-go".into(),
        (true, Some(p)) => format!(
            "a flight may land in water, but the Monte Carlo's P(water) must stay at most {:.1} % (max_water_probability)",
            100.0 * p
        ),
        (true, None) => "water is not a requirement of the mission: a go plan may land in water, P(success) does not count it".into(),
    }
}

fn weather_words(atmosphere: &str, wind: &str) -> String {
    fn name(k: &str) -> &str {
        match k {
            "gfs" => "a GFS forecast",
            "sounding" => "a radiosonde sounding",
            "ussa1976" => "the US Standard Atmosphere 1976",
            "paper_fit" => "the paper's wind fit (Tang et al. 2022)",
            "table" => "a wind table of the scenario",
            other => other,
        }
    }
    format!("atmosphere from {}, winds from {}", name(atmosphere), name(wind))
}

/// Every warning the briefing's parts raised: the `zpb::Warning`s of the scenario, the planned
/// flight and the Monte Carlo (their codes), and the briefing's own verdicts (`plan_infeasible`,
/// `launch_window_no_go`).
fn collect_warnings(b: &BriefRun<'_>, window: &[WindowRow]) -> Vec<BriefWarning> {
    let mut out: Vec<BriefWarning> = Vec::new();
    let mut push =
        |code: &str, message: String, count: u32| match out.iter_mut().find(|w| w.code == code && w.message == message)
        {
            Some(w) => w.count += count,
            None => out.push(BriefWarning { code: code.into(), message, count }),
        };
    // The scenario's warnings once (the plan's summary and the Monte Carlo report both repeat
    // them), then the planned flight's own, then the Monte Carlo's (aggregated over its runs).
    let scenario = b.mission.scenario.warnings();
    for w in scenario {
        push(w.code.as_str(), w.message.clone(), w.count);
    }
    for w in b.plan.summary.warnings.iter().filter(|w| !scenario.contains(w)) {
        push(w.code.as_str(), format!("the planned flight: {}", w.message), w.count);
    }
    if !b.plan.feasible {
        push("plan_infeasible", format!("the plan misses: {}", b.plan.binding.join("; ")), 1);
    }
    for w in b.montecarlo.warnings.iter().filter(|w| !scenario.contains(w)) {
        let note = if w.code == crate::warning::WarningCode::WaterLanding {
            format!(" ({})", water_rule(b.mission))
        } else {
            String::new()
        };
        push(w.code.as_str(), format!("Monte Carlo: {}{note}", w.message), w.count);
    }
    let no_go: Vec<&WindowRow> = window.iter().filter(|w| !w.go).collect();
    if !no_go.is_empty() {
        let list: Vec<String> = no_go.iter().map(|w| w.launch.utc.clone()).collect();
        push(
            "launch_window_no_go",
            format!("no-go at {} of {} launch times: {}", no_go.len(), window.len(), list.join(", ")),
            no_go.len() as u32,
        );
    }
    out
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn pct(p: f64) -> String {
    format!("{:.1} %", 100.0 * p)
}

fn opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$} {unit}"))
}

fn triple(p: &Option<Percentiles>, scale: f64, digits: usize) -> String {
    p.as_ref().map_or("—".into(), |p| {
        format!("{:.d$} / {:.d$} / {:.d$}", p.p5 * scale, p.p50 * scale, p.p95 * scale, d = digits)
    })
}

/// An SVG as plotters writes it, made to scale with the page (its fixed size becomes the viewBox).
fn scalable(svg: &str) -> String {
    let Some(end) = svg.find('>') else { return svg.to_string() };
    let (head, rest) = svg.split_at(end);
    let attr = |name: &str| -> Option<String> {
        let k = head.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(head[k..].split('"').next()?.to_string())
    };
    let mut head = head.to_string();
    if let (Some(w), Some(h)) = (attr("width"), attr("height")) {
        head = head.replacen(&format!(" width=\"{w}\""), "", 1).replacen(&format!(" height=\"{h}\""), "", 1);
        if !head.contains("viewBox") {
            head = head.replacen("<svg", &format!("<svg viewBox=\"0 0 {w} {h}\""), 1);
        }
    }
    head + rest
}

const CSS: &str = r#"
:root { --go: #009e73; --nogo: #d55e00; }
body { font: 10.5pt/1.35 system-ui, "DejaVu Sans", sans-serif; margin: 0 auto; max-width: 190mm; padding: 6mm; color: #111; }
h1 { font-size: 17pt; margin: 0 0 2mm; }
h2 { font-size: 12.5pt; margin: 5mm 0 2mm; border-bottom: 1px solid #999; }
table { border-collapse: collapse; width: 100%; margin: 1mm 0 2mm; font-size: 9pt; }
th, td { border: 1px solid #bbb; padding: 1mm 1.5mm; text-align: left; vertical-align: top; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.go { background: var(--go); color: #fff; font-weight: 700; }
.nogo { background: var(--nogo); color: #fff; font-weight: 700; }
.verdict { display: inline-block; padding: 0.5mm 2mm; border-radius: 1mm; }
.lead { font-size: 11pt; }
.small { font-size: 8.5pt; color: #444; }
.fig svg { width: 100%; height: auto; display: block; }
.fig { break-inside: avoid; page-break-inside: avoid; margin: 2mm 0; }
section { break-inside: auto; }
table, tr, .keep { break-inside: avoid; page-break-inside: avoid; }
iframe.map { width: 100%; height: 140mm; border: 1px solid #999; }
.warn li { margin: 0.5mm 0; }
code { font-size: 8pt; word-break: break-all; }
code.hash { white-space: nowrap; word-break: normal; }
@media screen { .print-only { display: none; } }
@media print {
  @page { margin: 12mm; }
  body { padding: 0; max-width: none; }
  .screen-only { display: none; }
  .page-break { break-before: page; page-break-before: always; }
  a { color: inherit; text-decoration: none; }
  .go, .nogo { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
"#;

impl Briefing {
    /// `briefing.html`: one self-contained page (styles, SVG figures and the interactive map
    /// inside; nothing fetched but the interactive map's tiles when online), laid out to print on
    /// A4 and Letter (the interactive map is for the screen; print shows the static map).
    pub fn html(&self, b: &BriefRun<'_>) -> Result<String, ZpbError> {
        let m = b.mission;
        let sc = &m.scenario;
        let zone = &self.time_zone;
        let series = [
            Series { label: "planned".into(), scenario: sc, flight: &b.planned, kind: TrackKind::Planned },
            Series {
                label: "uncontrolled".into(),
                scenario: sc,
                flight: &b.uncontrolled,
                kind: TrackKind::Uncontrolled,
            },
        ];
        let map_svg = plots::briefing_map(&series, Some(m.airspace()), Some(&b.montecarlo))?;
        let (alt_svg, speed_svg) = plots::altitude_and_speed(&series)?;
        let mut near: Vec<(f64, f64)> =
            b.montecarlo.results.iter().filter_map(|x| Some((x.landing_lat_deg?, x.landing_lon_deg?))).collect();
        near.extend(crate::output::maps::track_points(&b.planned).iter().map(|p| (p.lat_deg, p.lon_deg)));
        near.extend(m.airspace().boundary());
        let interactive = web::montecarlo_page(&b.montecarlo, &series[0], Some(m.airspace()), &web::land_near(&near));
        let p = &self.plan;
        let mut o = String::new();
        let _ = write!(
            o,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>Briefing — {}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
            esc(&self.mission)
        );
        let verdict = |go: bool| {
            if go {
                "<span class=\"verdict go\">GO</span>"
            } else {
                "<span class=\"verdict nogo\">NO-GO</span>"
            }
        };
        let _ = write!(
            o,
            "<h1>Flight briefing — {}</h1>\n<p class=\"lead\">Launch <b>{}</b> UTC = <b>{}</b> local at {} (time zone {}). Plan: {} &nbsp; P(success) <b>{}</b>, P(water) <b>{}</b>.</p>\n<p class=\"small\">{}<br>Generated {} UTC ({} local) by zpb {}. Times are UTC with local time beside them; UTC is the machine-readable time (briefing.json).</p>\n",
            esc(&self.mission),
            esc(&p.launch.utc),
            esc(&p.launch.local),
            esc(&position_text(self.launch_lat_deg, self.launch_lon_deg)),
            esc(&zone.describe()),
            verdict(p.feasible),
            pct(self.montecarlo.probability_success),
            pct(self.montecarlo.probability_water),
            esc(&self.description),
            esc(&self.generated.utc),
            esc(&self.generated.local),
            esc(&self.zpb_version)
        );
        // 1. The plan in words.
        let _ = write!(o, "<section class=\"keep\"><h2>1. The plan</h2>\n<p>{}</p>\n<table>", esc(&p.words));
        let row = |o: &mut String, k: &str, v: String| {
            let _ = write!(o, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
        };
        row(&mut o, "launch", format!("{} UTC — {} local", p.launch.utc, p.launch.local));
        row(
            &mut o,
            "landing",
            p.landing.as_ref().map_or("did not land".into(), |l| format!("{} UTC — {} local", l.utc, l.local)),
        );
        row(
            &mut o,
            "landing point",
            match (p.landing_lat_deg, p.landing_lon_deg) {
                (Some(a), Some(b)) => format!(
                    "{} ({}), {:.1} km from the launch toward {:.0}°",
                    position_text(a, b),
                    p.landing_surface.as_deref().unwrap_or("—"),
                    p.range_km,
                    p.azimuth_deg
                ),
                _ => "—".into(),
            },
        );
        row(&mut o, "landing speed", opt(p.landing_speed_m_s, 2, "m/s"));
        row(&mut o, "flight time", duration_words(p.flight_time_s));
        row(
            &mut o,
            "float / maximum altitude",
            format!("{} / {:.0} m", opt(p.float_altitude_m, 0, "m"), p.max_altitude_m),
        );
        row(&mut o, "ballast dropped", format!("{:.0} kg", p.ballast_used_kg));
        row(
            &mut o,
            "uncontrolled, for comparison",
            format!(
                "{}, {:.1} km from the launch{}",
                p.uncontrolled_outcome,
                p.uncontrolled_range_km,
                p.uncontrolled_landing
                    .as_ref()
                    .map_or(String::new(), |l| format!(", landing {} UTC ({} local)", l.utc, l.local))
            ),
        );
        if let Some(v) = p.validation_success_probability {
            row(&mut o, "robust plan, validated out of sample", format!("P(success) {}", pct(v)));
        }
        o.push_str("</table></section>\n");
        // 2. Requirements with margins.
        o.push_str("<section class=\"keep\"><h2>2. Requirements</h2>\n<table><tr><th>requirement</th><th>limit</th><th>value</th><th>margin</th><th></th></tr>");
        for q in &self.requirements {
            let _ = write!(
                o,
                "<tr><td>{}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:+.3}</td><td>{}</td></tr>",
                esc(q.kind.as_str()),
                q.limit,
                q.value,
                q.margin,
                if q.satisfied { "met" } else { "<b>MISSED</b>" }
            );
        }
        o.push_str("</table></section>\n");
        // 3. Launch window.
        let _ = write!(
            o,
            "<section><h2>3. Launch window: go / no-go by launch time</h2>\n<p class=\"small\">Each launch time planned afresh (open loop). GO: every requirement met. {}.</p>\n<table><tr><th>launch UTC</th><th>local</th><th></th><th>range</th><th>landing UTC (local)</th><th>landing point</th><th>surface</th><th>speed</th><th>missed</th></tr>",
            esc(&water_rule(m))
        );
        for w in &self.launch_window {
            let _ = write!(
                o,
                "<tr><td>{}</td><td>{}</td><td class=\"{}\">{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                esc(&w.launch.utc),
                esc(&w.launch.local),
                if w.go { "go" } else { "nogo" },
                if w.go { "GO" } else { "NO-GO" },
                opt(w.range_km, 1, "km"),
                w.landing.as_ref().map_or("—".into(), |l| esc(&utc_and_local(&l.utc, zone))),
                match (w.landing_lat_deg, w.landing_lon_deg) {
                    (Some(a), Some(b)) => esc(&position_text(a, b)),
                    _ => "—".into(),
                },
                esc(w.landing_surface.as_deref().unwrap_or("—")),
                opt(w.landing_speed_m_s, 2, "m/s"),
                esc(&w.missed)
            );
        }
        o.push_str("</table></section>\n");
        // 4. Monte Carlo risk.
        let r = &self.montecarlo;
        let _ = write!(
            o,
            "<section class=\"keep\"><h2>4. Monte Carlo risk ({} runs, seed {})</h2>\n<table><tr><th>P(success: every requirement met)</th><td class=\"num\">{}</td><th>P(inside airspace)</th><td class=\"num\">{}</td><th>P(water)</th><td class=\"num\">{}</td></tr></table>\n<table><tr><th>cluster</th><th>share</th><th>in water</th><th>range from launch, km<br>p5 / p50 / p95</th><th>landing UTC (local)<br>p5 / p50 / p95</th><th>landing speed, m/s<br>p5 / p50 / p95</th><th>mean landing point, 95 % radius</th></tr>",
            r.runs,
            r.seed,
            pct(r.probability_success),
            pct(r.probability_inside_airspace),
            pct(r.probability_water)
        );
        for c in r.clusters.iter().filter(|c| c.runs > 0) {
            let times = c.landing_time.as_ref().map_or("—".into(), |ts| {
                ts.iter().map(|t| esc(&utc_and_local(&t.utc, zone))).collect::<Vec<_>>().join("<br>")
            });
            let _ = write!(
                o,
                "<tr><td><span style=\"color:{}\">●</span> {}</td><td class=\"num\">{} ({} runs)</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                cluster_colour(c.cluster).hex(),
                cluster_name(c.cluster),
                pct(c.probability),
                c.runs,
                pct(c.probability_water),
                triple(&c.landing_range_km, 1.0, 1),
                times,
                triple(&c.landing_speed_m_s, 1.0, 2),
                match (c.mean_landing_lat_deg, c.mean_landing_lon_deg, c.radius95_km) {
                    (Some(a), Some(b), Some(k)) => format!("{}, {k:.1} km", esc(&position_text(a, b))),
                    _ => "—".into(),
                }
            );
        }
        o.push_str("</table></section>\n");
        // 5. The map.
        let _ = write!(
            o,
            "<section class=\"page-break\"><h2>5. Map</h2>\n<div class=\"fig print-only\">{}</div>\n<div class=\"screen-only\"><p class=\"small\">Interactive map (OpenStreetMap tiles when online, an offline coastline layer otherwise); it prints as the picture above.</p><iframe class=\"map\" title=\"interactive map\" srcdoc=\"{}\"></iframe><div class=\"fig\">{}</div></div></section>\n",
            scalable(&map_svg),
            esc(&interactive),
            scalable(&map_svg)
        );
        // 6. Plots.
        let _ = write!(
            o,
            "<section><h2>6. Altitude and vertical speed</h2>\n<div class=\"fig\">{}</div>\n<div class=\"fig\">{}</div></section>\n",
            scalable(&alt_svg),
            scalable(&speed_svg)
        );
        // 7. Weather.
        let wx = &self.weather;
        let _ = write!(o, "<section class=\"keep\"><h2>7. Weather</h2>\n<p>{}.", esc(&wx.text));
        match &wx.model_run {
            Some(run) => {
                let _ = write!(
                    o,
                    " Model run <b>{} UTC</b> ({} local); lead at launch {:.0} h; age at this briefing {:.0} h.",
                    esc(&run.utc),
                    esc(&run.local),
                    wx.lead_at_launch_h.unwrap_or(f64::NAN),
                    wx.age_h.unwrap_or(f64::NAN)
                );
            }
            None => o.push_str(" No forecast run: the weather is not a forecast for this launch."),
        }
        o.push_str("</p>");
        if !wx.files.is_empty() {
            o.push_str("<p class=\"small\">Files: ");
            o.push_str(&wx.files.iter().map(|f| format!("<code>{}</code>", esc(f))).collect::<Vec<_>>().join(", "));
            o.push_str("</p>");
        }
        o.push_str("</section>\n");
        // 8. Warnings.
        o.push_str("<section class=\"keep\"><h2>8. Warnings</h2>\n");
        if self.warnings.is_empty() {
            o.push_str("<p>None.</p>");
        } else {
            o.push_str("<ul class=\"warn\">");
            for w in &self.warnings {
                let count = if w.count > 1 { format!(" (×{})", w.count) } else { String::new() };
                let _ = write!(o, "<li><code>{}</code>{count}: {}</li>", esc(&w.code), esc(&w.message));
            }
            o.push_str("</ul>");
        }
        o.push_str("</section>\n");
        // 9. Version and inputs.
        let _ = write!(
            o,
            "<section class=\"keep\"><h2>9. Version and inputs</h2>\n<p>zpb {}; time zones: {}.</p>\n<table><tr><th>input</th><th>file, bytes, SHA-256</th></tr>",
            esc(&self.zpb_version),
            esc(&self.time_zone_data)
        );
        for i in &self.inputs {
            let _ = write!(
                o,
                "<tr><td>{}</td><td><code>{}</code>, {} bytes<br><code class=\"hash\">{}</code></td></tr>",
                esc(&i.role),
                esc(&i.path),
                i.bytes,
                esc(&i.sha256)
            );
        }
        let _ = write!(
            o,
            "</table><p class=\"small\">Map data: Natural Earth; time-zone boundaries © OpenStreetMap contributors (timezone-boundary-builder, ODbL); the interactive map embeds Leaflet 1.9.4 (BSD 2-Clause). Go/no-go and cluster colours: {} go, {} no-go (Okabe–Ito).</p></section>\n</body>\n</html>\n",
            palette::GO.hex(),
            palette::NO_GO.hex()
        );
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svgs_scale_with_the_page() {
        let s = scalable("<svg width=\"900\" height=\"520\" xmlns=\"http://www.w3.org/2000/svg\"><rect/></svg>");
        assert!(s.starts_with("<svg viewBox=\"0 0 900 520\""), "{s}");
        assert!(!s.contains("width=\"900\""), "{s}");
        assert!(s.contains("xmlns=\"http://www.w3.org/2000/svg\"") && s.ends_with("<rect/></svg>"), "{s}");
    }
}
