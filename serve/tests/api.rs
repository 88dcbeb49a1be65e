//! The server on 127.0.0.1: the tawhiri API v1 in tawhiri's format (against its docs/api.rst and
//! the library's own prediction), its errors (4xx for every bad input, never 500), zpb's endpoints,
//! the request limits, the time limit, the busy answer, concurrent answers equal to sequential ones,
//! and a stop that lets the request in flight finish.

mod common;

use common::{get, post_json, query, raw, Reply};
use serde_json::{json, Value};
use std::io::Write;
use std::net::TcpStream;
use std::path::Path;
use std::time::{Duration, Instant};
use zpb_serve::{Config, Running};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn server(change: impl FnOnce(&mut Config)) -> Running {
    let root = Path::new(ROOT);
    let mut c = Config {
        port: 0,
        missions: root.join("strategies"),
        scenarios: root.join("scenarios"),
        quiet: true,
        ..Config::default()
    };
    change(&mut c);
    zpb_serve::start(c).expect("the test server starts")
}

const STANDARD: [(&str, &str); 6] = [
    ("launch_latitude", "39.0"),
    ("launch_longitude", "105.0"),
    ("launch_datetime", "2019-08-08T16:00:00Z"),
    ("ascent_rate", "5"),
    ("burst_altitude", "30000"),
    ("descent_rate", "6"),
];

fn tawhiri(s: &Running, pairs: &[(&str, &str)]) -> Reply {
    get(s.addr(), &format!("/api/v1/?{}", query(pairs)))
}

/// The pairs with `name` replaced (or added).
fn with(
    pairs: &[(&'static str, &'static str)],
    name: &'static str,
    value: &'static str,
) -> Vec<(&'static str, &'static str)> {
    let mut v: Vec<_> = pairs.iter().copied().filter(|(n, _)| *n != name).collect();
    v.push((name, value));
    v
}

fn keys(v: &Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

#[test]
fn the_standard_profile_answers_in_tawhiris_format_with_the_librarys_prediction() {
    let s = server(|_| {});
    let r = tawhiri(&s, &STANDARD);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("application/json"));
    assert_eq!(r.header("access-control-allow-origin"), Some("*"));
    let v = r.json();
    // docs/api.rst: request, prediction, metadata (and tawhiri/api.py's warnings).
    assert_eq!(keys(&v), ["metadata", "prediction", "request", "warnings"]);
    assert_eq!(keys(&v["metadata"]), ["complete_datetime", "start_datetime"]);
    let req = &v["request"];
    assert_eq!(
        keys(req),
        [
            "ascent_rate",
            "burst_altitude",
            "dataset",
            "descent_rate",
            "format",
            "launch_altitude",
            "launch_datetime",
            "launch_latitude",
            "launch_longitude",
            "profile",
            "version"
        ]
    );
    assert_eq!(req["version"], 1);
    assert_eq!(req["profile"], "standard_profile");
    // The embedded scenario: its launch time is the dataset's, its ground (0 m) the launch altitude.
    assert_eq!(req["dataset"], "2019-08-08T16:00:00Z");
    assert_eq!(req["launch_altitude"], 0.0);
    let stages = v["prediction"].as_array().unwrap();
    assert_eq!(stages.iter().map(|x| x["stage"].as_str().unwrap()).collect::<Vec<_>>(), ["ascent", "descent"]);
    for st in stages {
        assert_eq!(keys(st), ["stage", "trajectory"]);
        for p in st["trajectory"].as_array().unwrap() {
            assert_eq!(keys(p), ["altitude", "datetime", "latitude", "longitude"]);
        }
    }
    // The points are the library's prediction, every one.
    let lib = zpb::predict_profile(
        &zpb::Scenario::embedded_default(),
        &zpb::ProfileRequest {
            launch: zpb::Launch {
                time: zpb::UtcInstant::parse("2019-08-08T16:00:00Z").unwrap(),
                latitude_deg: 39.0,
                longitude_deg: 105.0,
                altitude_m: None,
            },
            profile: zpb::KinematicProfile::Standard {
                ascent_rate_m_s: 5.0,
                burst_altitude_m: 30_000.0,
                descent_rate_m_s: 6.0,
            },
        },
    )
    .unwrap();
    for (st, ls) in stages.iter().zip(&lib.stages) {
        let pts = st["trajectory"].as_array().unwrap();
        assert_eq!(pts.len(), ls.points.len());
        for (p, q) in pts.iter().zip(&ls.points) {
            assert_eq!(p["latitude"].as_f64().unwrap(), q.latitude_deg);
            assert_eq!(p["longitude"].as_f64().unwrap(), q.longitude_deg);
            assert_eq!(p["altitude"].as_f64().unwrap(), q.altitude_m);
        }
    }
    let first = &stages[0]["trajectory"][0];
    assert_eq!(
        (first["datetime"].as_str().unwrap(), first["altitude"].as_f64().unwrap()),
        ("2019-08-08T16:00:00Z", 0.0)
    );
    let ascent_end = stages[0]["trajectory"].as_array().unwrap().last().unwrap();
    assert_eq!(ascent_end, &stages[1]["trajectory"][0], "the descent starts where the ascent ended");
    assert_eq!(ascent_end["datetime"], "2019-08-08T17:40:00Z", "30 km at 5 m/s is 6000 s");
    s.stop();
}

#[test]
fn longitudes_come_back_in_0_360_and_the_float_profile_stops_at_its_stop_time() {
    let s = server(|_| {});
    let west = tawhiri(&s, &with(&STANDARD, "launch_longitude", "-75"));
    let east = tawhiri(&s, &with(&STANDARD, "launch_longitude", "285"));
    let (w, e) = (west.json(), east.json());
    assert_eq!(w["prediction"], e["prediction"], "-75 and 285 are the same place");
    for st in e["prediction"].as_array().unwrap() {
        for p in st["trajectory"].as_array().unwrap() {
            let lon = p["longitude"].as_f64().unwrap();
            assert!((0.0..360.0).contains(&lon), "{lon}");
        }
    }
    let float = [
        ("profile", "float_profile"),
        ("launch_latitude", "39"),
        ("launch_longitude", "105"),
        ("launch_datetime", "2019-08-08T17:00:00+01:00"),
        ("ascent_rate", "4"),
        ("float_altitude", "20000"),
        ("stop_datetime", "2019-08-08T22:00:00Z"),
        ("burst_altitude", "30000"),
    ];
    let v = tawhiri(&s, &float).json();
    assert_eq!(v["request"]["launch_datetime"], "2019-08-08T16:00:00Z", "offsets are read and written as UTC");
    assert_eq!(v["request"]["stop_datetime"], "2019-08-08T22:00:00Z");
    let stages = v["prediction"].as_array().unwrap();
    assert_eq!(stages.iter().map(|x| x["stage"].as_str().unwrap()).collect::<Vec<_>>(), ["ascent", "float"]);
    let last = stages[1]["trajectory"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(
        (last["datetime"].as_str().unwrap(), last["altitude"].as_f64().unwrap()),
        ("2019-08-08T22:00:00Z", 20_000.0)
    );
    // burst_altitude does not apply to a float: ignored, and said so.
    assert!(v["warnings"]["ignored_parameters"]["description"].as_str().unwrap().contains("burst_altitude"));
    s.stop();
}

#[test]
fn csv_and_kml_are_sondehubs_files() {
    let s = server(|_| {});
    let json = tawhiri(&s, &STANDARD).json();
    let points: usize =
        json["prediction"].as_array().unwrap().iter().map(|st| st["trajectory"].as_array().unwrap().len()).sum();
    let csv = tawhiri(&s, &with(&STANDARD, "format", "csv"));
    assert_eq!(csv.status, 200);
    assert_eq!(csv.header("content-type"), Some("text/csv"));
    assert_eq!(
        csv.header("content-disposition"),
        Some("attachment; filename=\"20190808-160000Z_39.0000_105.0000_standard_profile_2019080816Z.csv\"")
    );
    let text = csv.text();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("datetime,latitude,longitude,altitude"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), points);
    assert_eq!(rows[0], "2019-08-08T16:00:00Z,39.00000,105.00000,0.0");
    let kml = tawhiri(&s, &with(&STANDARD, "format", "kml"));
    assert_eq!(kml.header("content-type"), Some("application/vnd.google-earth.kml+xml"));
    let k = kml.text();
    assert!(k.starts_with("<?xml") && k.trim_end().ends_with("</kml>"));
    for name in ["Balloon Launch", "Balloon Burst", "Balloon Landing", "<LineString>"] {
        assert!(k.contains(name), "{name}");
    }
    let coords = k.split("<coordinates>\n").nth(1).unwrap().split("</coordinates>").next().unwrap();
    assert_eq!(coords.lines().count(), points);
    s.stop();
}

#[test]
fn bad_requests_get_tawhiris_error_object_with_a_4xx_never_a_500() {
    let s = server(|_| {});
    // (query, status, error type, part of the description)
    type Case = (Vec<(&'static str, &'static str)>, u16, &'static str, &'static str);
    let cases: Vec<Case> = vec![
        (
            vec![("launch_latitude", "50.0"), ("launch_longitude", "0.01")],
            400,
            "RequestException",
            "Parameter 'launch_datetime' not provided in request.",
        ),
        (
            with(&STANDARD, "ascent_rate", "fast"),
            400,
            "RequestException",
            "Unable to parse parameter 'ascent_rate': fast",
        ),
        (with(&STANDARD, "ascent_rate", "0"), 400, "RequestException", "ascent_rate = 0: must be in [0.1, 50] m/s"),
        (with(&STANDARD, "ascent_rate", "NaN"), 400, "RequestException", "Unable to parse parameter 'ascent_rate'"),
        (with(&STANDARD, "burst_altitude", "1e300"), 400, "RequestException", "burst_altitude = 1e300"),
        (
            with(&STANDARD, "launch_latitude", "91"),
            400,
            "RequestException",
            "launch_latitude = 91: must be in [-85, 85]",
        ),
        (with(&STANDARD, "launch_longitude", "360"), 400, "RequestException", "launch_longitude = 360"),
        (
            with(&STANDARD, "launch_datetime", "tomorrow"),
            400,
            "RequestException",
            "Unable to parse parameter 'launch_datetime': tomorrow",
        ),
        (
            with(&STANDARD, "profile", "sideways_profile"),
            400,
            "RequestException",
            "Unknown profile 'sideways_profile'.",
        ),
        (with(&STANDARD, "profile", "reverse_profile"), 501, "NotYetImplementedException", "reverse profile"),
        (with(&STANDARD, "format", "gpx"), 400, "RequestException", "Invalid value for parameter 'format': gpx"),
        (
            with(&STANDARD, "dataset", "2020-01-01T00:00:00Z"),
            404,
            "InvalidDatasetException",
            "No matching dataset found",
        ),
        (with(&STANDARD, "colour", "red"), 400, "RequestException", "Unknown parameter 'colour'"),
        (with(&STANDARD, "launch_altitude", "-1000"), 400, "RequestException", "launch_altitude = -1000"),
        (
            vec![
                ("profile", "float_profile"),
                ("launch_latitude", "39"),
                ("launch_longitude", "105"),
                ("launch_datetime", "2019-08-08T16:00:00Z"),
                ("ascent_rate", "5"),
                ("float_altitude", "20000"),
                ("stop_datetime", "2019-08-08T15:00:00Z"),
            ],
            400,
            "RequestException",
            "stop_datetime = 2019-08-08T15:00:00Z: must be after the launch",
        ),
    ];
    for (pairs, status, kind, text) in cases {
        let r = tawhiri(&s, &pairs);
        let v = r.json();
        assert_eq!(r.status, status, "{pairs:?}: {v}");
        assert_eq!(v["error"]["type"], kind, "{pairs:?}");
        let d = v["error"]["description"].as_str().unwrap();
        assert!(d.contains(text), "{pairs:?}: `{d}` lacks `{text}`");
        assert_eq!(keys(&v), ["error", "metadata"], "docs/api.rst: error and metadata only");
    }
    // A repeated parameter, a query that is not UTF-8, odd encodings: 400s too.
    let r = get(s.addr(), &format!("/api/v1/?{}&ascent_rate=5", query(&STANDARD)));
    assert_eq!(
        (r.status, r.json()["error"]["description"].as_str().unwrap()),
        (400, "Parameter 'ascent_rate' given more than once.")
    );
    for target in ["/api/v1/?%FF%FE=1", "/api/v1/?launch_latitude=%2B%2B", "/api/v1/?&&&=", "/api/v1/?launch_latitude"]
    {
        let r = get(s.addr(), target);
        assert!((400..500).contains(&r.status), "{target}: {}", r.status);
    }
    s.stop();
}

#[test]
fn requests_beyond_the_limits_are_refused_with_their_status() {
    let s = server(|c| {
        c.limits.body_bytes = 1000;
        c.limits.io_timeout = Duration::from_millis(300);
    });
    let a = s.addr();
    let big = json!({"mission": "x".repeat(2000)});
    let r = post_json(a, "/api/zpb/v1/plan", &big);
    assert_eq!(r.status, 413, "{}", r.text());
    assert!(r.json()["error"]["description"].as_str().unwrap().contains("at most 1000 bytes"));
    let r = raw(
        a,
        format!("GET /api/v1/?{} HTTP/1.1\r\nX-Pad: {}\r\n\r\n", query(&STANDARD), "a".repeat(20_000)).as_bytes(),
    );
    assert_eq!(r.status, 431);
    let r = raw(a, b"POST /api/zpb/v1/plan HTTP/1.1\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n5\r\n{\"a\":\r\n0\r\n\r\n");
    assert_eq!(r.status, 411);
    let r = raw(a, b"POST /api/zpb/v1/plan HTTP/1.1\r\nContent-Length: 2\r\n\r\n{}");
    assert_eq!(r.status, 415);
    let r = raw(a, b"this is not http\r\n\r\n");
    assert_eq!(r.status, 400);
    let r = get(a, "/nothing/here");
    assert_eq!((r.status, r.json()["error"]["type"].as_str().unwrap()), (404, "NotFoundException"));
    let r = raw(a, b"DELETE /api/v1/ HTTP/1.1\r\n\r\n");
    assert_eq!((r.status, r.header("allow")), (405, Some("GET")));
    let r = raw(a, b"GET /api/zpb/v1/plan HTTP/1.1\r\n\r\n");
    assert_eq!((r.status, r.header("allow")), (405, Some("POST")));
    // A request that stops arriving is answered 408 after the timeout.
    let mut slow = TcpStream::connect(a).unwrap();
    slow.write_all(b"GET /api/v1/?launch_lat").unwrap();
    let t = Instant::now();
    let r = common::read_reply(&mut slow);
    assert_eq!(r.status, 408);
    assert!(t.elapsed() >= Duration::from_millis(250));
    // And the server still answers.
    assert_eq!(tawhiri(&s, &STANDARD).status, 200);
    s.stop();
}

#[test]
fn a_computation_past_the_time_limit_is_answered_503_and_the_server_goes_on() {
    let s = server(|c| {
        c.time_limit_s = 0.2;
        c.workers = 1;
    });
    let r = post_json(
        s.addr(),
        "/api/zpb/v1/montecarlo",
        &json!({"mission": "mission-a", "strategy": "paper-mission-a", "runs": 2000}),
    );
    assert_eq!(r.status, 503, "{}", r.text());
    assert_eq!(r.json()["error"]["type"], "TimeLimitException");
    assert!(r.json()["error"]["description"].as_str().unwrap().contains("0.2 s"));
    // The worker waits for its computation, then answers again.
    let t = Instant::now();
    while tawhiri(&s, &STANDARD).status != 200 {
        assert!(t.elapsed() < Duration::from_secs(120));
    }
    s.stop();
}

#[test]
fn a_full_queue_is_answered_busy_at_once() {
    let s = server(|c| c.workers = 1);
    let a = s.addr();
    // The one worker computes (a Monte Carlo of a few seconds)…
    let busy = std::thread::spawn(move || {
        post_json(
            a,
            "/api/zpb/v1/montecarlo",
            &json!({"mission": "mission-a", "strategy": "paper-mission-a", "runs": 300}),
        )
    });
    std::thread::sleep(Duration::from_millis(300));
    // …the queue (8 per worker) fills with connections that have sent nothing yet…
    let queued: Vec<TcpStream> = (0..zpb_serve::QUEUE_PER_WORKER).map(|_| TcpStream::connect(a).unwrap()).collect();
    std::thread::sleep(Duration::from_millis(200));
    // …and the next is told at once.
    let t = Instant::now();
    let r = get(a, "/api/zpb/v1/status");
    assert_eq!((r.status, r.json()["error"]["type"].as_str().unwrap()), (503, "BusyException"));
    assert_eq!(r.header("retry-after"), Some("1"));
    assert!(t.elapsed() < Duration::from_secs(2));
    drop(queued);
    assert_eq!(busy.join().unwrap().status, 200);
    s.stop();
}

#[test]
fn concurrent_answers_equal_sequential_ones() {
    let s = server(|c| c.workers = 4);
    let a = s.addr();
    let requests: Vec<(String, Option<Value>)> = (0..12)
        .map(|k| match k % 3 {
            0 => (
                format!("/api/v1/?{}", query(&with(&STANDARD, "descent_rate", ["4", "5", "6", "7"][k % 4]))),
                None,
            ),
            1 => (
                format!("/api/v1/?{}", query(&with(&STANDARD, "launch_latitude", ["38", "39", "40", "41"][k % 4]))),
                None,
            ),
            _ => (
                "/api/zpb/v1/simulate".to_string(),
                Some(json!({"scenario": "paper-table1", "strategy": "paper-mission-a", "helium_mass_kg": 600.0 + k as f64})),
            ),
        })
        .collect();
    let ask = move |(target, body): &(String, Option<Value>)| -> Value {
        let r = match body {
            None => get(a, target),
            Some(b) => post_json(a, target, b),
        };
        assert_eq!(r.status, 200, "{}", r.text());
        let mut v = r.json();
        if let Some(o) = v.as_object_mut() {
            o.remove("metadata");
        }
        v
    };
    let sequential: Vec<Value> = requests.iter().map(ask).collect();
    let concurrent: Vec<Value> = std::thread::scope(|sc| {
        let hs: Vec<_> = requests.iter().map(|r| sc.spawn(move || ask(r))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, (x, y)) in sequential.iter().zip(&concurrent).enumerate() {
        assert!(x == y, "request {k} differs when answered concurrently");
    }
    s.stop();
}

#[test]
fn zpbs_endpoints_fly_named_and_inline_inputs_and_refuse_bad_bodies() {
    let s = server(|_| {});
    let a = s.addr();
    // A named scenario and strategy: the library's flight.
    let r = post_json(a, "/api/zpb/v1/simulate", &json!({"scenario": "paper-table1", "strategy": "paper-mission-a"}));
    assert_eq!(r.status, 200, "{}", r.text());
    let v = r.json();
    let sc = zpb::Scenario::from_path(format!("{ROOT}/scenarios/paper-table1.json")).unwrap();
    let st = zpb::Strategy::from_path(format!("{ROOT}/strategies/paper-mission-a.json")).unwrap();
    let (_, summary) = zpb::fly(&sc, &st).unwrap();
    assert_eq!(v["summary"]["landing_lat_deg"], json!(summary.landing_lat_deg));
    assert_eq!(v["summary"]["flight_time_s"], json!(summary.flight_time_s));
    let traj = v["trajectory"].as_array().unwrap();
    assert!(traj.len() > 100);
    assert_eq!(traj.last().unwrap()["time_s"], json!(summary.flight_time_s));
    // The warnings are the library's list (the scenario's, then the flight's), each once: the
    // paper's flat ground.
    assert_eq!(v["warnings"], json!(summary.warnings));
    assert_eq!(v["warnings"].as_array().unwrap().len(), 1, "{}", v["warnings"]);
    // The same flight from an inline strategy and a mission: its requirements with their margins.
    let inline = json!({"kind": "paper", "float_duration_s": 1800, "ballast_drop_altitude_m": 10000, "ballast_rate_kg_s": 1.023});
    let m = post_json(a, "/api/zpb/v1/simulate", &json!({"mission": "mission-a", "strategy": inline})).json();
    assert!(m["requirements"].as_array().unwrap().iter().any(|q| q["name"] == "max_landing_speed_m_s"));
    assert_eq!(m["feasible"], json!(m["requirements"].as_array().unwrap().iter().all(|q| q["satisfied"] == true)));
    // Launch changes: another hour, less helium.
    let later = post_json(
        a,
        "/api/zpb/v1/simulate",
        &json!({"mission": "mission-a", "strategy": inline, "launch_time_utc": "2019-08-08T20:00:00Z", "helium_mass_kg": 610.0}),
    )
    .json();
    assert_eq!(later["summary"]["launch_utc"], "2019-08-08T20:00:00Z");
    assert_eq!(later["summary"]["helium_initial_kg"], 610.0);
    let bad = |body: Value, text: &str| {
        let r = post_json(a, "/api/zpb/v1/simulate", &body);
        assert_eq!(r.status, 400, "{body}: {}", r.text());
        let d = r.json()["error"]["description"].as_str().unwrap().to_string();
        assert!(d.contains(text), "{body}: `{d}` lacks `{text}`");
    };
    bad(json!({"scenario": "paper-table1", "colour": 1}), "unknown field `colour`");
    bad(json!({"scenario": "no-such"}), "there is no");
    bad(json!({"scenario": "../Cargo"}), "a name is letters");
    bad(json!({"scenario": "paper-table1", "mission": "mission-a"}), "exactly one of");
    bad(json!({"scenario": 7}), "must be a name");
    bad(json!({"scenario": "paper-table1", "helium_mass_kg": 9000.0}), "initial.helium_mass_kg");
    bad(json!({"scenario": "paper-table1", "launch_time_utc": "soon"}), "launch.time_utc");
    bad(json!({"scenario": {"atmosphere": {"kind": "sounding", "path": "/etc/passwd"}}}), "names a file");
    bad(json!({"mission": {"scenario": "../scenarios/paper-table1.json"}}), "names a file");
    let r = post_json(a, "/api/zpb/v1/montecarlo", &json!({"mission": "mission-a", "runs": 0}));
    assert!(r.json()["error"]["description"].as_str().unwrap().contains("runs = 0"));
    // Missions for the page.
    let list = get(a, "/api/zpb/v1/missions").json();
    let names: Vec<&str> = list["missions"].as_array().unwrap().iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"mission-a") && !names.contains(&"paper-mission-a"), "{names:?}");
    let one = get(a, "/api/zpb/v1/missions/mission-a").json();
    assert_eq!(one["decisions"]["ballast_drop_altitude_m"], json!({"fixed": 10000.0}));
    assert_eq!(one["decisions"]["ballast_rate_kg_s"], json!({"free": [0.0, 5.0]}));
    assert!(!one["land"].as_array().unwrap().is_empty());
    assert_eq!(get(a, "/api/zpb/v1/missions/nope").status, 404);
    // The page, with Leaflet's licence word for word in its head (THIRD-PARTY.md), and its files.
    let page = get(a, "/");
    assert_eq!((page.status, page.header("content-type")), (200, Some("text/html; charset=utf-8")));
    let licence = std::fs::read_to_string(format!("{ROOT}/vendor/leaflet/LICENSE")).unwrap();
    let head = page.text();
    assert!(head.split("</head>").next().unwrap().contains(&licence));
    for asset in [
        "/plan.js",
        "/plan.css",
        "/vendor/leaflet/leaflet.js",
        "/vendor/leaflet/leaflet.css",
        "/vendor/leaflet/LICENSE",
    ] {
        assert_eq!(get(a, asset).status, 200, "{asset}");
    }
    let status = get(a, "/api/zpb/v1/status").json();
    assert_eq!(status["dataset"], "2019-08-08T16:00:00Z");
    assert!(status["missions"].as_array().unwrap().contains(&json!("mission-a")));
    assert!(status["strategies"].as_array().unwrap().contains(&json!("paper-mission-a")));
    assert!(!status["strategies"].as_array().unwrap().contains(&json!("mission-a")));
    s.stop();
}

#[test]
fn stopping_lets_the_request_in_flight_finish() {
    let s = server(|c| c.workers = 1);
    let a = s.addr();
    let flight = std::thread::spawn(move || {
        post_json(
            a,
            "/api/zpb/v1/montecarlo",
            &json!({"mission": "mission-a", "strategy": "paper-mission-a", "runs": 100}),
        )
    });
    std::thread::sleep(Duration::from_millis(300));
    let served = s.stop();
    let r = flight.join().unwrap();
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["runs"], 100);
    assert!(served >= 1);
    assert!(TcpStream::connect_timeout(&a, Duration::from_millis(500)).is_err(), "no longer listening");
}
