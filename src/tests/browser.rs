//! The map pages (`map.html`) in a real browser: headless Chromium (Debian's `/usr/bin/chromium`, or
//! `$CHROMIUM`) loads each kind of page zpb writes and the test fails on any console error, uncaught
//! exception or failed request, checks that the page drew what its data holds (the counts the page
//! leaves in `document.body.dataset.ready`, and the SVG paths Leaflet drew inside the window), and
//! saves a screenshot of each under `target/tmp/browser/` (look at them).
//!
//! Driven through the DevTools protocol over its WebSocket (a minimal client in `tests/cdp/`, std only), so
//! the test needs no npm package and no crate. Tiles: the pages load OpenStreetMap tiles only when
//! the browser says it is online. Each page is loaded twice: offline (network emulated offline: no
//! tile is requested, the offline layer is shown, and any failed request is an error), and online with
//! the tile host blocked (the only failed requests allowed are those to tile.openstreetmap.org, and
//! the page must fall back to its offline layer).
//!
//! Needs Chromium, so it is ignored by a plain `cargo test`; `.ci/run` runs it with
//! `cargo test -p zpb --lib tests::browser -- --ignored` after installing Chromium when it is missing.

#[path = "../../tests/cdp/mod.rs"]
mod cdp;

use crate::analysis::sweeps::SweepLanding;
use crate::config::mission::Mission;
use crate::output::web;
use crate::output::Series;
use crate::{fly, Strategy};
use cdp::{base64_decode, Browser, Cdp, TempDir};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Clone, Copy, PartialEq)]
enum Network {
    /// Emulated offline: nothing may fail.
    Offline,
    /// Online with the tile host blocked: only tile requests may fail, and the page falls back.
    TilesBlocked,
}

const TILE_HOST: &str = "tile.openstreetmap.org";

/// What a loaded page reported.
struct Loaded {
    counts: Value,
    /// SVG paths of the data (tracks, markers, airspace, ellipses, landings) drawn inside the window.
    visible_paths: u64,
    /// SVG paths of land polygons drawn inside the window.
    visible_land: u64,
    note: String,
    /// The map's view: [west, east, south, north] degrees.
    view: [f64; 4],
}

/// Loads `page` in a new tab, waits for it to be drawn, fails on any error, saves `shot` and
/// returns the page's counts; `then` is evaluated after loading (and a second screenshot taken as
/// `shot` with `-after` when given).
fn load(b: &mut Browser, page: &Path, net: Network, shot: &Path, then: Option<&str>) -> Loaded {
    let cdp = &mut b.cdp;
    let target = cdp.call(None, "Target.createTarget", json!({"url": "about:blank"}));
    let attached = cdp.call(None, "Target.attachToTarget", json!({"targetId": target["targetId"], "flatten": true}));
    let session = attached["sessionId"].as_str().unwrap().to_string();
    let s = Some(session.as_str());
    for m in ["Runtime.enable", "Log.enable", "Page.enable", "Network.enable"] {
        cdp.call(s, m, json!({}));
    }
    cdp.call(
        s,
        "Emulation.setDeviceMetricsOverride",
        json!({"width": 1200, "height": 800, "deviceScaleFactor": 1, "mobile": false}),
    );
    match net {
        Network::Offline => {
            // Every request fails. navigator.onLine is made false by a script run before the page's
            // own (the DevTools network overrides do not reach it across the navigation to a file).
            let offline = json!({"offline": true, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1});
            cdp.call(s, "Network.emulateNetworkConditions", offline);
            cdp.call(
                s,
                "Page.addScriptToEvaluateOnNewDocument",
                json!({"source": "Object.defineProperty(Navigator.prototype, 'onLine', {get: () => false});"}),
            );
        }
        Network::TilesBlocked => {
            cdp.call(s, "Network.setBlockedURLs", json!({"urls": [format!("*{TILE_HOST}*")]}));
        }
    }
    let url = format!("file://{}", page.display());
    let nav = cdp.call(s, "Page.navigate", json!({"url": url}));
    assert!(nav.get("errorText").is_none(), "{url}: {}", nav["errorText"]);
    let eval = |cdp: &mut Cdp, expr: &str| -> Value {
        let r = cdp.call(s, "Runtime.evaluate", json!({"expression": expr, "returnByValue": true}));
        assert!(r.get("exceptionDetails").is_none(), "{expr}: {}", r["exceptionDetails"]);
        r["result"]["value"].clone()
    };
    let start = Instant::now();
    let ready = loop {
        let v = eval(cdp, "document.body ? (document.body.dataset.ready || '') : ''");
        if v.as_str().is_some_and(|t| !t.is_empty()) {
            break v.as_str().unwrap().to_string();
        }
        if start.elapsed() > Duration::from_secs(15) || !errors(cdp, &session, net).is_empty() {
            panic!("{}: not drawn; errors: {:?}", page.display(), errors(cdp, &session, net));
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    if net == Network::TilesBlocked {
        // The first failed tile switches the page to its offline layer.
        let start = Instant::now();
        while !eval(cdp, "document.querySelector('.zpb-note').textContent").as_str().unwrap().contains("unavailable") {
            assert!(start.elapsed() < Duration::from_secs(10), "{}: no fallback to the offline layer", page.display());
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    let shoot = |cdp: &mut Cdp, path: &Path| {
        std::thread::sleep(Duration::from_millis(300));
        let png = cdp.call(s, "Page.captureScreenshot", json!({"format": "png"}));
        let bytes = base64_decode(png["data"].as_str().unwrap());
        assert!(bytes.starts_with(b"\x89PNG"), "screenshot is a PNG");
        std::fs::write(path, bytes).unwrap();
    };
    shoot(cdp, shot);
    if let Some(expr) = then {
        eval(cdp, expr);
        shoot(cdp, &shot.with_file_name(format!("{}-after.png", shot.file_stem().unwrap().to_string_lossy())));
    }
    let visible = |cdp: &mut Cdp, class: &str| {
        eval(cdp, &format!("Array.from(document.querySelectorAll('path.{class}')).filter(p => {{ const r = p.getBoundingClientRect(); return (p.getAttribute('d') || '').length > 8 && r.right > 0 && r.bottom > 0 && r.left < innerWidth && r.top < innerHeight; }}).length"))
            .as_u64()
            .unwrap()
    };
    let (visible_paths, visible_land) = (visible(cdp, "zpb-data"), visible(cdp, "zpb-land-poly"));
    let note = eval(cdp, "document.querySelector('.zpb-note').textContent").as_str().unwrap().to_string();
    let bounds = eval(
        cdp,
        "(() => { const b = window.zpbMap.map.getBounds(); return [b.getWest(), b.getEast(), b.getSouth(), b.getNorth()]; })()",
    );
    let view: [f64; 4] = serde_json::from_value(bounds).unwrap();
    let errs = errors(cdp, &session, net);
    assert!(
        errs.is_empty(),
        "{} ({}): {errs:#?}",
        page.display(),
        if net == Network::Offline { "offline" } else { "tiles blocked" }
    );
    cdp.call(None, "Target.closeTarget", json!({"targetId": target["targetId"]}));
    cdp.events.clear();
    Loaded { counts: serde_json::from_str(&ready).unwrap(), visible_paths, visible_land, note, view }
}

/// The errors among the events of `session`: exceptions, console errors and assertions, and log
/// entries of level error (failed requests among them) except failed tile requests when tiles are
/// blocked.
fn errors(cdp: &Cdp, session: &str, net: Network) -> Vec<String> {
    let mut out = Vec::new();
    for e in cdp.events.iter().filter(|e| e["sessionId"] == json!(session)) {
        let p = &e["params"];
        match e["method"].as_str().unwrap_or("") {
            "Runtime.exceptionThrown" => out.push(format!("uncaught: {}", p["exceptionDetails"])),
            "Runtime.consoleAPICalled" if matches!(p["type"].as_str(), Some("error" | "assert")) => {
                out.push(format!("console.{}: {}", p["type"], p["args"]))
            }
            "Log.entryAdded" if p["entry"]["level"] == "error" => {
                let url = p["entry"]["url"].as_str().unwrap_or("");
                if !(net == Network::TilesBlocked && url.contains(TILE_HOST)) {
                    out.push(format!("log: {} {url}", p["entry"]["text"]));
                }
            }
            "Network.loadingFailed" => {
                let id = &p["requestId"];
                let url = cdp
                    .events
                    .iter()
                    .find(|r| r["method"] == "Network.requestWillBeSent" && r["params"]["requestId"] == *id)
                    .and_then(|r| r["params"]["request"]["url"].as_str())
                    .unwrap_or("");
                if !(net == Network::TilesBlocked && url.contains(TILE_HOST)) {
                    out.push(format!("request failed: {url} {}", p["errorText"]));
                }
            }
            _ => {}
        }
    }
    out
}

fn screenshots() -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/tmp/browser");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
#[ignore = "needs Chromium (/usr/bin/chromium); .ci/run runs it with --ignored"]
fn every_kind_of_map_page_loads_without_errors_and_draws_its_data() {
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
            label: "uncontrolled <b>&".into(),
            scenario: &m.scenario,
            flight: &free,
            kind: crate::output::TrackKind::Uncontrolled,
        },
    ];
    let dir = TempDir::new("pages");
    let shots = screenshots();
    let mut browser = Browser::start();

    // A flight page as `zpb plan --out` writes it (with the Natural Earth land around it).
    crate::output::files::write_pictures(&dir.0, "mission-a </script> plan", &series, Some(m.airspace())).unwrap();
    let flight_page = dir.0.join("map.html");
    for (net, name) in [(Network::Offline, "flight-offline.png"), (Network::TilesBlocked, "flight-tiles-blocked.png")] {
        let got = load(&mut browser, &flight_page, net, &shots.join(name), None);
        let c = &got.counts;
        // Two tracks, each with a launch and an end marker; the airspace; the land around the launch
        // (39 N 105 E, inland China: at least one land ring).
        assert_eq!((c["tracks"].as_u64(), c["markers"].as_u64(), c["airspace"].as_u64()), (Some(2), Some(4), Some(1)));
        assert!(c["land"].as_u64().unwrap() >= 1, "{c}");
        // Mission A climbs through several 2.5 km altitude classes: several coloured pieces per track.
        assert!(c["track_lines"].as_u64().unwrap() >= 2 * 4, "{c}");
        // Every track piece, the four markers and the airspace are drawn inside the window.
        assert_eq!(got.visible_paths, c["track_lines"].as_u64().unwrap() + 4 + 1, "{c}");
        if net == Network::Offline {
            assert!(got.note.contains("offline"), "{}", got.note);
        }
    }

    // The same flight with a synthetic land polygon (a triangle around the launch at 39 N 105 E),
    // rings given as (lon, lat).
    let land = vec![vec![(104.0, 38.5), (106.0, 38.5), (105.0, 40.0), (104.0, 38.5)]];
    let land_page = dir.0.join("land.html");
    std::fs::write(&land_page, web::flight_page("mission-a with land", &series[..1], Some(m.airspace()), &land))
        .unwrap();
    let got = load(&mut browser, &land_page, Network::Offline, &shots.join("flight-land-offline.png"), None);
    assert_eq!(got.counts["land"], json!(1));
    assert_eq!(got.visible_land, 1, "the land polygon is drawn");
    assert_eq!(got.visible_paths, got.counts["track_lines"].as_u64().unwrap() + 2 + 1);

    // A flight that never lifts off (300 kg of helium under the Table 1 load: outcome no_lift, as in
    // tests/cli.rs): one point, no track piece, but both markers and no error.
    let mut v: Value = serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap();
    v["initial"]["helium_mass_kg"] = json!(300.0);
    let heavy = crate::Scenario::from_json_at(&v.to_string(), std::path::Path::new("heavy.json")).unwrap();
    let (stuck, summary) = fly(&heavy, &Strategy::None {}).unwrap();
    assert_eq!(summary.outcome, crate::FlightOutcome::NoLift);
    let stuck_page = dir.0.join("no-lift.html");
    let one =
        [Series { label: "no lift".into(), scenario: &heavy, flight: &stuck, kind: crate::output::TrackKind::Planned }];
    std::fs::write(&stuck_page, web::flight_page("no lift", &one, None, &[])).unwrap();
    let got = load(&mut browser, &stuck_page, Network::Offline, &shots.join("flight-no-lift.png"), None);
    assert_eq!((got.counts["tracks"].as_u64(), got.counts["markers"].as_u64()), (Some(1), Some(2)));
    assert_eq!(got.visible_paths, got.counts["track_lines"].as_u64().unwrap() + 2);

    // A Monte Carlo page, as `zpb montecarlo --out` writes it; then coloured by landing speed.
    let r = crate::analysis::montecarlo::run(
        &m,
        &s,
        &crate::config::dispersions::Dispersions::default(),
        16,
        3,
        &crate::progress::Quiet,
    )
    .unwrap();
    let nominal = Series {
        label: "nominal".into(),
        scenario: &m.scenario,
        flight: &planned,
        kind: crate::output::TrackKind::Planned,
    };
    let mc_dir = dir.0.join("mc");
    crate::output::files::write_montecarlo_pictures(&mc_dir, &r, &nominal, Some(m.airspace())).unwrap();
    let landed = r.results.iter().filter(|x| x.landing_lat_deg.is_some()).count() as u64;
    assert!(landed >= 2, "the test needs landings");
    for (net, name) in
        [(Network::Offline, "montecarlo-offline.png"), (Network::TilesBlocked, "montecarlo-tiles-blocked.png")]
    {
        let got = load(
            &mut browser,
            &mc_dir.join("map.html"),
            net,
            &shots.join(name),
            Some("zpbMap.colourLandingsBy('speed')"),
        );
        let c = &got.counts;
        // One footprint per outcome cluster (issue 24): its 1σ and 2σ ellipses and its mean point.
        let footprints = r.clusters.iter().filter(|c| c.footprint.is_some()).count() as u64;
        assert!(footprints >= 1);
        assert_eq!(
            (c["tracks"].as_u64(), c["landings"].as_u64(), c["ellipses"].as_u64()),
            (Some(1), Some(landed), Some(2 * footprints))
        );
        // Track pieces, launch, end, each mean point, airspace, the ellipses, every landing.
        assert_eq!(
            got.visible_paths,
            c["track_lines"].as_u64().unwrap() + 2 + footprints + 1 + 2 * footprints + landed,
            "{c}"
        );
    }

    // A sweep page of a judged launch window (synthetic points east of the launch, in launch
    // order): go and no-go alternate, the last two cases land on one point (one marker, count 2).
    let landings: Vec<SweepLanding> = (0..5)
        .map(|k| {
            let at = k.min(3) as f64;
            SweepLanding {
                label: format!("2019-08-08T{:02}:00:00Z", 12 + k),
                lat_deg: Some(39.0 + 0.05 * at),
                lon_deg: Some(105.3 + 0.1 * at),
                landing_utc: Some(format!("2019-08-08T{:02}:30:00Z", 14 + k)),
                landing_speed_m_s: Some(1.0 + k as f64),
                landing_surface: Some("land".into()),
                outcome: "a </script> in a line".into(),
                go: Some(k % 2 == 0),
            }
        })
        .collect();
    let sweep_page = dir.0.join("sweep.html");
    std::fs::write(
        &sweep_page,
        web::sweep_page(
            "launch-time sweep",
            "landings by launch time (UTC)",
            &landings,
            Some((39.0, 105.0)),
            Some(m.airspace()),
            &land,
        ),
    )
    .unwrap();
    let got = load(&mut browser, &sweep_page, Network::Offline, &shots.join("sweep-offline.png"), None);
    assert_eq!((got.counts["sweep"].as_u64(), got.counts["markers"].as_u64()), (Some(4), Some(1)));
    // Four landing places (one of two cases), the launch, the airspace; the land triangle under them.
    assert_eq!((got.visible_paths, got.visible_land), (4 + 1 + 1, 1));

    // A flight across the antimeridian (issue 19): launched at 179° W, carried west by 30 m/s to about
    // 160° E. The page draws it in one longitude frame around the launch: the view spans tens of
    // degrees (it was the whole world, a band round the globe), and the track is inside it.
    let mut v: Value = serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap();
    v["launch"]["longitude_deg"] = json!(-179.0);
    v["wind"] = json!({"kind": "table", "rows": [[0.0, -30.0, 0.0], [40_000.0, -30.0, 0.0]]});
    let west = crate::Scenario::from_json_at(&v.to_string(), std::path::Path::new("west.json")).unwrap();
    let (across, _) = fly(&west, &Strategy::None {}).unwrap();
    assert!(across.final_state.longitude_deg() > 150.0, "it crosses the antimeridian");
    let date_dir = dir.0.join("date-line");
    let one = [Series {
        label: "across the date line".into(),
        scenario: &west,
        flight: &across,
        kind: crate::output::TrackKind::Planned,
    }];
    crate::output::files::write_pictures(&date_dir, "across the date line", &one, None).unwrap();
    let got =
        load(&mut browser, &date_dir.join("map.html"), Network::Offline, &shots.join("flight-date-line.png"), None);
    assert_eq!((got.counts["tracks"].as_u64(), got.counts["markers"].as_u64()), (Some(1), Some(2)));
    assert_eq!(got.visible_paths, got.counts["track_lines"].as_u64().unwrap() + 2);
    let [w, e, _, _] = got.view;
    assert!(e - w < 90.0 && w < -195.0 && e > -180.0, "view {:?}", got.view);
    eprintln!("screenshots in {}", shots.display());
}

/// The text of pages `first..=last` of a PDF (poppler's pdftotext, layout kept).
fn pdf_text(pdf: &Path, pages: Option<(u32, u32)>) -> String {
    let mut cmd = std::process::Command::new("pdftotext");
    cmd.arg("-layout");
    if let Some((f, l)) = pages {
        cmd.args(["-f", &f.to_string(), "-l", &l.to_string()]);
    }
    let out = cmd.arg(pdf).arg("-").output().expect("pdftotext (Debian's poppler-utils)");
    assert!(out.status.success(), "pdftotext {}: {}", pdf.display(), String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Page count and page size (points) of a PDF, from poppler's pdfinfo.
fn pdf_info(pdf: &Path) -> (u32, f64, f64) {
    let out = std::process::Command::new("pdfinfo").arg(pdf).output().expect("pdfinfo (Debian's poppler-utils)");
    let text = String::from_utf8(out.stdout).unwrap();
    let field = |name: &str| text.lines().find_map(|l| l.strip_prefix(name)).unwrap_or("").trim().to_string();
    let pages = field("Pages:").parse().unwrap();
    let size: Vec<f64> = field("Page size:").split_whitespace().filter_map(|w| w.parse().ok()).collect();
    (pages, size[0], size[1])
}

#[test]
#[ignore = "needs Chromium (/usr/bin/chromium) and poppler-utils (pdftotext, pdfinfo); .ci/run runs it with --ignored"]
fn the_briefing_prints_on_a4_and_letter_with_every_section() {
    use crate::environment::time::UtcInstant;
    use crate::output::brief::{self, Briefing};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let m = Mission::from_path(path).unwrap();
    let t0 = m.scenario().launch_time();
    let times: Vec<UtcInstant> = (0..3).map(|k| t0.plus_seconds(3600.0 * f64::from(k))).collect();
    let run = brief::run(&m, &times, 40, 1, &crate::progress::Quiet).unwrap();
    let b = Briefing::new(&run, UtcInstant::parse("2019-08-08T12:00:00Z").unwrap()).unwrap();
    let dir = TempDir::new("briefing");
    let page = dir.0.join("briefing.html");
    std::fs::write(&page, b.html(&run).unwrap()).unwrap();
    let mut browser = Browser::start();
    let cdp = &mut browser.cdp;
    let target = cdp.call(None, "Target.createTarget", json!({"url": "about:blank"}));
    let attached = cdp.call(None, "Target.attachToTarget", json!({"targetId": target["targetId"], "flatten": true}));
    let session = attached["sessionId"].as_str().unwrap().to_string();
    let s = Some(session.as_str());
    for method in ["Runtime.enable", "Log.enable", "Page.enable", "Network.enable"] {
        cdp.call(s, method, json!({}));
    }
    // Offline, as at a launch site: the page is self-contained, nothing may fail.
    let offline = json!({"offline": true, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1});
    cdp.call(s, "Network.emulateNetworkConditions", offline);
    let url = format!("file://{}", page.display());
    cdp.call(s, "Page.navigate", json!({"url": url}));
    let eval = |cdp: &mut Cdp, expr: &str| -> Value {
        let r = cdp.call(s, "Runtime.evaluate", json!({"expression": expr, "returnByValue": true}));
        r["result"]["value"].clone()
    };
    let start = Instant::now();
    while eval(cdp, "document.readyState").as_str() != Some("complete") {
        assert!(start.elapsed() < Duration::from_secs(20), "the briefing did not load");
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(500));
    // In print media at the narrower printable width (A4: 210 mm less 2 × 12 mm margins = 186 mm,
    // 703 CSS px), nothing is wider than the page: no table or figure is cut at the right edge.
    cdp.call(s, "Emulation.setEmulatedMedia", json!({"media": "print"}));
    cdp.call(
        s,
        "Emulation.setDeviceMetricsOverride",
        json!({"width": 703, "height": 1000, "deviceScaleFactor": 1, "mobile": false}),
    );
    let widths = eval(cdp, "[document.documentElement.scrollWidth, document.documentElement.clientWidth]");
    assert!(widths[0].as_u64() <= widths[1].as_u64(), "the printed page is wider than A4's text width: {widths}");
    cdp.call(s, "Emulation.clearDeviceMetricsOverride", json!({}));
    cdp.call(s, "Emulation.setEmulatedMedia", json!({"media": ""}));
    let sha = std::process::Command::new("sha256sum").arg(path).output().unwrap();
    let sha = String::from_utf8(sha.stdout).unwrap().split_whitespace().next().unwrap().to_string();
    let mut counts = Vec::new();
    // Paper sizes in inches (ISO 216 A4 210 × 297 mm; US Letter 8.5 × 11 in), in points for pdfinfo.
    for (paper, w_in, h_in) in [("A4", 210.0 / 25.4, 297.0 / 25.4), ("Letter", 8.5, 11.0)] {
        let pdf = cdp.call(
            s,
            "Page.printToPDF",
            json!({"paperWidth": w_in, "paperHeight": h_in, "printBackground": true, "preferCSSPageSize": false}),
        );
        let bytes = base64_decode(pdf["data"].as_str().unwrap_or_else(|| panic!("{paper}: no PDF: {pdf}")));
        let file = screenshots().join(format!("briefing-{paper}.pdf"));
        std::fs::write(&file, &bytes).unwrap();
        let (pages, w_pt, h_pt) = pdf_info(&file);
        assert!((w_pt - 72.0 * w_in).abs() < 1.0 && (h_pt - 72.0 * h_in).abs() < 1.0, "{paper}: {w_pt} × {h_pt} pt");
        // A briefing a crew carries: a few pages, not one crammed page nor dozens.
        assert!((2..=6).contains(&pages), "{paper}: {pages} pages");
        let text = pdf_text(&file, None);
        let flat: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
        for heading in [
            "1. The plan",
            "2. Requirements",
            "3. Launch window",
            "4. Monte Carlo risk",
            "5. Map",
            "6. Altitude and vertical speed",
            "7. Weather",
            "8. Warnings",
            "9. Version and inputs",
        ] {
            assert!(flat.contains(heading), "{paper}: no section {heading:?}");
        }
        // The paper's 16:00Z launch at 39° N 105° E is local midnight: China Standard Time, UTC+8
        // all year (no daylight saving since 1991; IANA tz database, Asia/Shanghai).
        assert!(flat.contains("2019-08-09 00:00 CST (UTC+08:00)"), "{paper}: no local launch time");
        // One verdict per launch time of the window, the same as briefing.json.
        let go = b.launch_window.iter().filter(|w| w.go).count();
        let window = &flat[flat.find("3. Launch window").unwrap()..flat.find("4. Monte Carlo risk").unwrap()];
        let word = |w: &str| window.split(' ').filter(|x| *x == w).count();
        assert_eq!((word("GO"), word("NO-GO")), (go, times.len() - go), "{paper}: {window}");
        // The numbers are briefing.json's: P(success) and P(water).
        for p in [b.montecarlo.probability_success, b.montecarlo.probability_water] {
            assert!(flat.contains(&format!("{:.1} %", 100.0 * p)), "{paper}: no {p}");
        }
        // The static map printed (its SVG text), not the interactive one (screen only).
        assert!(flat.contains("Tracks and landings") && !flat.contains("Interactive map"), "{paper}: map");
        // The mission file's SHA-256, as sha256sum computes it (may wrap inside the cell).
        let joined: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        assert!(joined.contains(&sha), "{paper}: no SHA-256 {sha}");
        // Every page carries text (no blank page from a forced break).
        for k in 1..=pages {
            assert!(pdf_text(&file, Some((k, k))).trim().len() > 40, "{paper}: page {k} is empty");
        }
        counts.push(pages);
    }
    let errs = errors(cdp, &session, Network::Offline);
    assert!(errs.is_empty(), "briefing.html: {errs:#?}");
    eprintln!("briefing printed: A4 {} pages, Letter {} pages ({})", counts[0], counts[1], dir.0.display());
}
