//! `zpb weather fetch` against an HTTP server on 127.0.0.1 started by each test (a std TcpListener in a
//! thread) that answers the NOMADS GRIB filter's URL layout with the shipped real GFS file
//! (`scenarios/data/gfs-2p5deg-2011011012-f120.grib2`), cut down as the filter does: only the GRIB2
//! messages of the variables and levels asked for, re-stamped with the run of `dir=` and the forecast
//! hour of `file=` (its grid is global, so it covers any box). Failures are scripted per request.

mod common;
use common::{zpb, Scratch};

use std::collections::HashMap;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::sync::{Arc, Mutex};
use zpb::fetch::{
    self, DownloadFailure, FetchError, FetchRequest, GeoBox, NotGrib, Refusal, Resolution, TransferError, VerifyError,
};
use zpb::Quiet;

const GRIB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/data/gfs-2p5deg-2011011012-f120.grib2");

/// The 26 isobaric levels of the shipped file, hPa (scenarios/data/README.md: 1000–10 hPa).
const FILE_LEVELS_HPA: [f64; 26] = [
    1000.0, 975.0, 950.0, 925.0, 900.0, 850.0, 800.0, 750.0, 700.0, 650.0, 600.0, 550.0, 500.0, 450.0, 400.0, 350.0,
    300.0, 250.0, 200.0, 150.0, 100.0, 70.0, 50.0, 30.0, 20.0, 10.0,
];

fn be(b: &[u8]) -> u64 {
    b.iter().fold(0, |a, x| (a << 8) | u64::from(*x))
}

/// The filter's answer: the messages of the shipped file with a wanted (discipline 0) field, each
/// section 1 stamped with the run and each section 4 (template 4.0, hours) with the forecast hour.
fn filtered(file: &[u8], query: &HashMap<String, String>) -> Vec<u8> {
    let dir = &query["dir"]; // %2Fgfs.YYYYMMDD%2FHH%2Fatmos
    let day = &dir[7..15];
    let run_hour: u8 = dir[18..20].parse().unwrap();
    let hour: u32 = query["file"].rsplit(".f").next().unwrap().parse().unwrap();
    let vars: Vec<(u8, u8)> = [("HGT", (3, 5)), ("TMP", (0, 0)), ("UGRD", (2, 2)), ("VGRD", (2, 3))]
        .into_iter()
        .filter(|(n, _)| query.contains_key(&format!("var_{n}")))
        .map(|(_, c)| c)
        .collect();
    let wanted_level = |st: u8, pa: f64| {
        (st == 100 && query.contains_key(&format!("lev_{}_mb", pa / 100.0)))
            || (st == 1 && query.contains_key("lev_surface"))
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < file.len() {
        assert_eq!(&file[i..i + 4], b"GRIB");
        let len = be(&file[i + 8..i + 16]) as usize;
        let mut msg = file[i..i + len].to_vec();
        let sections = |msg: &[u8]| {
            let (mut j, mut at) = (16, Vec::new());
            while j < len - 4 {
                at.push((j, msg[j + 4]));
                j += be(&msg[j..j + 4]) as usize;
            }
            at
        };
        let keep = sections(&msg).iter().filter(|s| s.1 == 4).any(|&(j, _)| {
            let (cat, num, st, scale) = (msg[j + 9], msg[j + 10], msg[j + 22], msg[j + 23]);
            let pa = be(&msg[j + 24..j + 28]) as f64 / 10f64.powi(i32::from(scale));
            msg[6] == 0 && vars.contains(&(cat, num)) && wanted_level(st, pa)
        });
        for (j, n) in sections(&msg) {
            if !keep {
                break;
            }
            if n == 1 {
                let y: u16 = day[0..4].parse().unwrap();
                msg[j + 12..j + 14].copy_from_slice(&y.to_be_bytes());
                msg[j + 14] = day[4..6].parse().unwrap();
                msg[j + 15] = day[6..8].parse().unwrap();
                msg[j + 16] = run_hour;
            } else if n == 4 {
                assert_eq!((be(&msg[j + 7..j + 9]), msg[j + 17]), (0, 1), "template 4.0 in hours");
                msg[j + 18..j + 22].copy_from_slice(&hour.to_be_bytes());
            }
        }
        if keep {
            out.extend_from_slice(&msg);
        }
        i += len;
    }
    out
}

/// What the server does with one request (`n` = how many requests for that file came before).
#[derive(Clone, Copy, Debug)]
enum Reply {
    Grib,
    /// Sends the header with the full length, then half the body, then closes the connection.
    DropMidway,
    /// A complete answer (with its length) whose GRIB2 data stops halfway.
    Truncated,
    Status(u16),
    /// NOMADS' page for a run that is not there, with status 200.
    NotPresentPage,
    /// Accepts and never answers.
    Hang,
    /// The header with the full length, then one byte every 0.5 s (every read well within any
    /// per-read timeout, the file after hours).
    Trickle,
}

struct Server {
    base_url: String,
    /// Requests seen, in order: (file= value, the request target).
    seen: Arc<Mutex<Vec<(String, String)>>>,
}

fn serve(script: impl Fn(&str, usize) -> Reply + Send + Sync + 'static) -> Server {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let base_url = format!("http://{}/cgi-bin", listener.local_addr().unwrap());
    let seen: Arc<Mutex<Vec<(String, String)>>> = Arc::default();
    let file = Arc::new(std::fs::read(GRIB).unwrap());
    let script = Arc::new(script);
    let log = seen.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(stream) = stream else { continue };
            let (file, script, log) = (file.clone(), script.clone(), log.clone());
            std::thread::spawn(move || answer(stream, &file, &*script, &log));
        }
    });
    Server { base_url, seen }
}

fn answer(mut s: TcpStream, file: &[u8], script: &dyn Fn(&str, usize) -> Reply, log: &Mutex<Vec<(String, String)>>) {
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        if s.read(&mut byte).unwrap_or(0) == 0 {
            return;
        }
        if head.is_empty() && byte[0] == 0x16 {
            // A TLS ClientHello: answer in plain HTTP, as a plain server would.
            let _ = s.write_all(b"HTTP/1.1 400 Bad Request\r\nConnection: close\r\n\r\n");
            return;
        }
        head.push(byte[0]);
    }
    let head = String::from_utf8(head).unwrap();
    let target = head.split_whitespace().nth(1).unwrap().to_string();
    let query: HashMap<String, String> = target
        .split_once('?')
        .map_or("", |q| q.1)
        .split('&')
        .map(|kv| kv.split_once('=').map_or((kv.to_string(), String::new()), |(k, v)| (k.into(), v.into())))
        .collect();
    let name = query.get("file").cloned().unwrap_or_default();
    let n = {
        let mut l = log.lock().unwrap();
        let n = l.iter().filter(|(f, _)| *f == name).count();
        l.push((name.clone(), target.clone()));
        n
    };
    let send = |s: &mut TcpStream, status: &str, body: &[u8], sent: usize| {
        let h = format!("HTTP/1.1 {status}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n", body.len());
        let _ = s.write_all(h.as_bytes()).and_then(|_| s.write_all(&body[..sent]));
    };
    let reply = if target.starts_with("/cgi-bin/filter_gfs_0p25.pl?") { script(&name, n) } else { Reply::Status(404) };
    match reply {
        Reply::Grib => {
            let body = filtered(file, &query);
            send(&mut s, "200 OK", &body, body.len());
        }
        Reply::DropMidway => {
            let body = filtered(file, &query);
            send(&mut s, "200 OK", &body, body.len() / 2);
        }
        Reply::Truncated => {
            let body = filtered(file, &query);
            let half = &body[..body.len() / 2];
            send(&mut s, "200 OK", half, half.len());
        }
        Reply::Status(code) => {
            let text = format!("<html><body>status {code}</body></html>");
            send(&mut s, &format!("{code} Error"), text.as_bytes(), text.len());
        }
        Reply::NotPresentPage => {
            let page = "<!DOCTYPE html><html><head><title>data file is not present: /common/data/model/com/gfs/prod/gfs.20110110/12/atmos/gfs.t12z.pgrb2.0p25.f120</title></head><body><p>Data file is not present</p></body></html>";
            send(&mut s, "200 OK", page.as_bytes(), page.len());
        }
        Reply::Hang => std::thread::sleep(std::time::Duration::from_secs(5)),
        Reply::Trickle => {
            let body = filtered(file, &query);
            send(&mut s, "200 OK", &body, 0);
            for b in &body[..body.len().min(120)] {
                std::thread::sleep(std::time::Duration::from_millis(500));
                if s.write_all(std::slice::from_ref(b)).and_then(|_| s.flush()).is_err() {
                    return;
                }
            }
        }
    }
}

fn temp_dir(name: &str) -> Scratch {
    Scratch::new("fetch", name)
}

fn request(server: &Server, hours: Vec<u32>, out: &Path) -> FetchRequest {
    FetchRequest {
        base_url: server.base_url.clone(),
        resolution: Resolution::Deg0p25,
        run: fetch::parse_run("2011-01-10T12Z").unwrap(),
        hours,
        levels_hpa: FILE_LEVELS_HPA.to_vec(),
        area: GeoBox::around(40.0, 105.0, 300.0, 0.25),
        launch_lat_deg: 40.0,
        launch_lon_deg: 105.0,
        out_dir: out.to_path_buf(),
        ensemble_member: None,
        retries: 1,
        retry_wait_s: 0.01,
        timeout_s: 10.0,
        deadline_s: 60.0,
    }
}

fn requests_for(server: &Server, file: &str) -> usize {
    server.seen.lock().unwrap().iter().filter(|(f, _)| f == file).count()
}

#[test]
fn a_full_fetch_writes_verified_files_with_the_real_values_and_a_second_run_skips_them() {
    let server = serve(|_, _| Reply::Grib);
    let out = temp_dir("full");
    let req = request(&server, vec![120, 123, 126], &out);
    let files = fetch::fetch(&req, &Quiet).unwrap();
    assert_eq!(files.len(), 3);
    assert!(files.iter().all(|f| !f.skipped));
    // The request target of the NOMADS filter, written out by hand from its documented scheme
    // (filter_gfs_0p25.pl?dir=%2Fgfs.YYYYMMDD%2FHH%2Fatmos&file=gfs.tHHz.pgrb2.0p25.fFFF&var_…&lev_…&subregion=…).
    let first = server.seen.lock().unwrap()[0].1.clone();
    let levels: String = FILE_LEVELS_HPA.iter().map(|l| format!("&lev_{l}_mb=on")).collect();
    let b = GeoBox::around(40.0, 105.0, 300.0, 0.25);
    assert_eq!(
        first,
        format!(
            "/cgi-bin/filter_gfs_0p25.pl?dir=%2Fgfs.20110110%2F12%2Fatmos&file=gfs.t12z.pgrb2.0p25.f120&var_HGT=on&var_TMP=on&var_UGRD=on&var_VGRD=on{levels}&lev_surface=on&subregion=&toplat={}&leftlon={}&rightlon={}&bottomlat={}",
            b.north_deg, b.west_deg, b.east_deg, b.south_deg
        )
    );
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(
        names,
        ["gfs.20110110.t12z.0p25.f120.grib2", "gfs.20110110.t12z.0p25.f123.grib2", "gfs.20110110.t12z.0p25.f126.grib2"]
    );
    // Each file decodes, valid at run + 120, 123, 126 h, and carries the shipped file's values:
    // ecCodes 2.50 at 40 N 105 E, 500 hPa 5465.04 gpm, 242.8 K (scenarios/data/README.md); the
    // geopotential of the geometric height by USSA-1976's H = r0 z/(r0 + z), r0 = 6 356 766 m.
    for (name, valid) in names.iter().zip(["2011-01-15T12:00:00Z", "2011-01-15T15:00:00Z", "2011-01-15T18:00:00Z"]) {
        let path = out.join(name).to_string_lossy().to_string();
        let p = zpb::weather_profile(&path, Some(40.0), Some(105.0), None, None).unwrap();
        assert_eq!(p.time_utc.as_deref(), Some(valid), "{name}");
        let l500 = p.rows.iter().find(|r| r.pressure_pa == Some(50_000.0)).unwrap();
        let gpm = 6_356_766.0 * l500.altitude_m / (6_356_766.0 + l500.altitude_m);
        let t = l500.temperature_k.unwrap();
        assert!((gpm - 5465.04).abs() < 0.01 && (t - 242.8).abs() < 1e-3, "{gpm} {t}");
        // The surface geopotential came along (lev_surface), so the ground is known.
        assert!(p.ground_m.is_some(), "{name}");
    }

    let again = fetch::fetch(&req, &Quiet).unwrap();
    assert!(again.iter().all(|f| f.skipped));
    assert_eq!(server.seen.lock().unwrap().len(), 3, "nothing downloaded twice");
}

#[test]
fn an_interrupted_download_leaves_no_file_and_the_next_run_resumes_where_it_stopped() {
    // f123: the connection drops midway on the first two requests (both attempts of the first run).
    let server = serve(|file, n| if file.ends_with("f123") && n < 2 { Reply::DropMidway } else { Reply::Grib });
    let out = temp_dir("resume");
    let req = request(&server, vec![120, 123, 126], &out);
    let e = fetch::fetch(&req, &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Http { url, failure, .. }
            if url.contains("file=gfs.t12z.pgrb2.0p25.f123") && matches!(**failure, DownloadFailure::Transfer { attempts: 2, .. })),
        "{e}"
    );
    assert!(out.join(req.file_name(120)).exists());
    assert!(!out.join(req.file_name(123)).exists() && !out.join(format!("{}.part", req.file_name(123))).exists());
    // A damaged file under a final name is not kept: the next run fetches it again.
    std::fs::write(out.join(req.file_name(126)), b"GRIB and then nothing").unwrap();

    let files = fetch::fetch(&req, &Quiet).unwrap();
    let skipped: Vec<bool> = files.iter().map(|f| f.skipped).collect();
    assert_eq!(skipped, [true, false, false]);
    assert!(files[2].replaced.is_some() && files[0].replaced.is_none() && files[1].replaced.is_none());
    assert_eq!(requests_for(&server, "gfs.t12z.pgrb2.0p25.f120"), 1);
    assert_eq!(requests_for(&server, "gfs.t12z.pgrb2.0p25.f123"), 3);
    for h in [120, 123, 126] {
        assert!(req.verify(&std::fs::read(out.join(req.file_name(h))).unwrap(), h).is_ok());
    }
}

#[test]
fn a_404_names_the_url_and_is_not_retried() {
    let server = serve(|_, _| Reply::Status(404));
    let out = temp_dir("404");
    let e = fetch::fetch(&request(&server, vec![120], &out), &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Http { url, failure, .. }
            if url.contains("filter_gfs_0p25.pl?dir=") && matches!(**failure, DownloadFailure::Refused(Refusal::NotFound { hour: 120, .. }))),
        "{e}"
    );
    assert_eq!(server.seen.lock().unwrap().len(), 1);
}

#[test]
fn nomads_not_present_page_is_refused_with_its_reason() {
    let server = serve(|_, _| Reply::NotPresentPage);
    let out = temp_dir("absent");
    let e = fetch::fetch(&request(&server, vec![120], &out), &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Http { url, failure, .. }
            if url.contains("gfs.t12z.pgrb2.0p25.f120")
                && matches!(**failure, DownloadFailure::Refused(Refusal::NotPresent(NotGrib::NotPresent { .. })))),
        "{e}"
    );
    assert_eq!(server.seen.lock().unwrap().len(), 1, "not retried: asking again will not publish it");
}

#[test]
fn a_corrupt_file_is_refused_naming_the_url_and_the_file_and_is_not_kept() {
    let server = serve(|_, _| Reply::Truncated);
    let out = temp_dir("corrupt");
    let req = request(&server, vec![120], &out);
    let e = fetch::fetch(&req, &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Verify { what, path, url, .. }
            if what.ends_with("+120 h") && path.ends_with(&req.file_name(120)) && url.contains("f120")),
        "{e}"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "nothing left behind");
}

#[test]
fn a_level_the_server_does_not_have_is_an_error_naming_it() {
    let server = serve(|_, _| Reply::Grib);
    let out = temp_dir("level");
    let mut req = request(&server, vec![120], &out);
    req.levels_hpa.push(1.0);
    let e = fetch::fetch(&req, &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Verify { failure, .. } if matches!(&**failure, VerifyError::MissingLevels { missing, .. } if missing == &[1.0])),
        "{e}"
    );
}

#[test]
fn server_errors_are_retried_with_backoff() {
    let server = serve(|_, n| if n == 0 { Reply::Status(503) } else { Reply::Grib });
    let out = temp_dir("503");
    let files = fetch::fetch(&request(&server, vec![120], &out), &Quiet).unwrap();
    assert_eq!(files.len(), 1);
    assert_eq!(server.seen.lock().unwrap().len(), 2);
    let server = serve(|_, _| Reply::Status(503));
    let e = fetch::fetch(&request(&server, vec![120], &temp_dir("503b")), &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Http { failure, .. }
            if matches!(**failure, DownloadFailure::Transfer { error: TransferError::ServerError(503), attempts: 2 })),
        "{e}"
    );
}

#[test]
fn a_server_that_never_answers_times_out() {
    let server = serve(|_, _| Reply::Hang);
    let dir = temp_dir("hang");
    let mut req = request(&server, vec![120], &dir);
    req.timeout_s = 0.3;
    req.retries = 0;
    let e = fetch::fetch(&req, &Quiet).unwrap_err();
    assert!(
        matches!(&e, FetchError::Http { failure, .. }
            if matches!(**failure, DownloadFailure::Transfer { error: TransferError::Timeout { after_s: 0.3, .. }, .. })),
        "{e}"
    );
}

#[test]
fn runs_hours_and_boxes_are_checked() {
    // The hours' parser (zpb::lists) has its own tests; the request refuses hours an
    // embedder sets by hand past 384 or out of order.
    let server = serve(|_, _| Reply::Hang);
    assert!(request(&server, vec![0, 3, 384], Path::new("unused")).check().is_ok());
    for bad in [vec![], vec![0, 400], vec![3, 0], vec![3, 3]] {
        let req = request(&server, bad.clone(), Path::new("unused"));
        assert!(matches!(req.check(), Err(FetchError::Invalid { option: "--hours", .. })), "{bad:?}");
    }
    assert_eq!(fetch::parse_run("2026-12-13T06Z").unwrap(), zpb::UtcInstant::parse("2026-12-13T06:00:00Z").unwrap());
    assert!(matches!(fetch::parse_run("2026-12-13T03Z"), Err(FetchError::Invalid { option: "--run", .. })));
    assert!(matches!(fetch::parse_run("13/12/2026"), Err(FetchError::Run { .. })));
    // Hand computation: 1° of latitude = 6371 km × π/180 = 111.195 km, so 111 km is 0.998°; snapped
    // outward to 0.25°: 39–41 N. At 41 N (cos 0.7547) the longitude half-width is 1.3227°: 103.5–106.5 E.
    let b = GeoBox::around(40.0, 105.0, 111.0, 0.25);
    assert_eq!((b.south_deg, b.north_deg, b.west_deg, b.east_deg), (39.0, 41.0, 103.5, 106.5));
    // Boxes across 0° E (given in 0–360) and across 180° (given in ±180) change convention. At the
    // equator 111 km is 0.998° of longitude (cos 1° at the box's edge: 0.9985°): 358.5–360.5 → −1.5–0.5,
    // and −180.5 to −178.5 → 179.5–181.5.
    let b = GeoBox::around(0.0, 359.5, 111.0, 0.25);
    assert_eq!((b.west_deg, b.east_deg), (-1.5, 0.5));
    let b = GeoBox::around(0.0, -179.5, 111.0, 0.25);
    assert_eq!((b.west_deg, b.east_deg), (179.5, 181.5));
    assert!(b.check("--box").is_ok());
    // A box reaching the pole spans every longitude: 500 km = 4.497°, so 83.5–90 N on a 0.5° grid.
    let p = GeoBox::around(88.0, 10.0, 500.0, 0.5);
    assert_eq!((p.south_deg, p.north_deg, p.west_deg, p.east_deg), (83.5, 90.0, 0.0, 360.0));
    assert!(p.check("--box").is_ok());
}

#[test]
fn the_cli_fetches_writes_a_scenario_that_flies_and_refuses_bad_options() {
    let server = serve(|_, _| Reply::Grib);
    let out = temp_dir("cli");
    let levels: Vec<String> = FILE_LEVELS_HPA.iter().map(|l| l.to_string()).collect();
    let (out_s, levels) = (out.to_string_lossy().to_string(), levels.join(","));
    let mut args = vec!["weather", "fetch", "--base-url", &server.base_url, "--run", "2011-01-10T12Z"];
    args.extend(["--hours", "120:126:6", "--lat", "40", "--lon", "105", "--radius-km", "400"]);
    args.extend(["--levels", &levels, "--out", &out_s, "--scenario", "scenarios/gfs-2011-01-15.json"]);
    args.extend(["--outside-time", "hold", "--retry-wait-s", "0"]);
    let r = zpb(&args);
    let (stdout, stderr) = (String::from_utf8_lossy(&r.stdout), String::from_utf8_lossy(&r.stderr));
    assert!(r.status.success(), "{stderr}");
    assert!(stderr.is_empty(), "no progress when stderr is piped: {stderr}");
    assert!(stdout.contains("2 file(s) downloaded") && stdout.contains("zpb simulate"), "{stdout}");
    let source: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("gfs-source.json")).unwrap()).unwrap();
    assert_eq!(source["wind"]["paths"][1], "gfs.20110110.t12z.0p25.f126.grib2");
    assert_eq!(source["atmosphere"]["kind"], "gfs");
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(
        names,
        ["gfs-source.json", "gfs.20110110.t12z.0p25.f120.grib2", "gfs.20110110.t12z.0p25.f126.grib2", "scenario.json"],
        "no lock, staging folder or .part left"
    );
    // The written scenario flies through the downloaded forecast.
    let scenario = out.join("scenario.json");
    let sim = zpb(&["simulate", &scenario.to_string_lossy(), "--json"]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&sim.stdout).unwrap();
    assert_eq!(summary["outcome"], "landed");
    // Run again: everything is already there.
    let again = zpb(&args);
    assert!(String::from_utf8_lossy(&again.stdout).contains("0 file(s) downloaded, 2 already in"));

    // Bad options: a clear message naming the option, exit status 1, nothing on stdout.
    for (bad, words) in [
        (vec!["--lat", "95", "--lon", "105", "--radius-km", "100"], "--lat"),
        (vec!["--lat", "40", "--lon", "105", "--radius-km", "-3"], "--radius-km"),
        (vec!["--lat", "40", "--lon", "105", "--box", "30,50,110,120"], "contain the launch"),
    ] {
        let mut a = vec!["weather", "fetch", "--base-url", &server.base_url, "--run", "2011-01-10T12Z"];
        a.extend(["--hours", "120", "--out", &out_s]);
        a.extend(bad.iter().copied());
        let r = zpb(&a);
        assert_eq!(r.status.code(), Some(1));
        assert!(r.stdout.is_empty() && String::from_utf8_lossy(&r.stderr).contains(words), "{words}");
    }
    // Neither --radius-km nor --box: a usage error (clap, status 2).
    let r = zpb(&[
        "weather",
        "fetch",
        "--run",
        "2011-01-10T12Z",
        "--hours",
        "0",
        "--lat",
        "1",
        "--lon",
        "1",
        "--out",
        &out_s,
    ]);
    assert_eq!(r.status.code(), Some(2));
    // `zpb weather FILE` still shows a file.
    assert!(zpb(&["weather", "scenarios/data/sounding-boise-2010120911.csv"]).status.success());
}

#[test]
fn https_is_set_up_and_a_tls_failure_is_an_error_not_a_panic() {
    // The test server speaks plain HTTP: an https:// base URL must fail in the TLS handshake with a
    // message (the client's TLS provider is configured; no panic for a missing one).
    let server = serve(|_, _| Reply::Grib);
    let dir = temp_dir("tls");
    let mut req = request(&server, vec![120], &dir);
    req.base_url = server.base_url.replace("http://", "https://");
    req.retries = 0;
    let e = fetch::fetch(&req, &Quiet).unwrap_err();
    let FetchError::Http { what, url, failure } = &e else { panic!("{e}") };
    assert_eq!(what, "GFS run 2011-01-10T12:00:00Z +120 h");
    assert!(url.starts_with("https://127.0.0.1:"), "{url}");
    let DownloadFailure::Transfer { error, attempts: 1 } = &**failure else { panic!("{e}") };
    assert!(!matches!(error, TransferError::Timeout { .. }), "the handshake fails at once: {e}");
}

#[test]
fn a_server_that_trickles_fails_at_the_deadline() {
    // Issue 19 item 10: one byte every 0.5 s never tripped the per-read timeout of 2 s, so the
    // download went on for hours. With a deadline of 3 s it fails in about 3 s, naming it.
    let server = serve(|_, _| Reply::Trickle);
    let dir = temp_dir("trickle");
    let mut req = request(&server, vec![120], &dir);
    req.timeout_s = 2.0;
    req.deadline_s = 3.0;
    req.retries = 0;
    let started = std::time::Instant::now();
    let e = fetch::fetch(&req, &Quiet).unwrap_err().to_string();
    let took = started.elapsed().as_secs_f64();
    assert!(e.contains("deadline of 3 s") && e.contains("--deadline-s"), "{e}");
    assert!((2.5..15.0).contains(&took), "failed after {took} s");
    assert!(!dir.join(format!("{}.part", req.file_name(120))).exists(), ".part left");
    // Through the binary: the option, and its range.
    let out_s = dir.to_string_lossy().to_string();
    let mut args = vec!["weather", "fetch", "--base-url", &server.base_url, "--run", "2011-01-10T12Z"];
    args.extend(["--hours", "120", "--lat", "40", "--lon", "105", "--radius-km", "100", "--out", &out_s]);
    args.extend(["--timeout-s", "2", "--deadline-s", "3", "--retries", "0"]);
    let started = std::time::Instant::now();
    let r = zpb(&args);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("deadline of 3 s"), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(started.elapsed().as_secs_f64() < 15.0);
    let at = args.iter().position(|a| *a == "--deadline-s").unwrap();
    args[at + 1] = "0";
    let r = zpb(&args);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--deadline-s = 0"), "{}", String::from_utf8_lossy(&r.stderr));
}

/// The `zpb weather fetch` arguments for one file (120 h) into `out` from `server`.
fn fetch_args(server: &Server, out: &str) -> Vec<String> {
    let levels: Vec<String> = FILE_LEVELS_HPA.iter().map(|l| l.to_string()).collect();
    let mut a: Vec<String> = ["weather", "fetch", "--base-url", &server.base_url, "--run", "2011-01-10T12Z"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for s in ["--hours", "120", "--lat", "40", "--lon", "105", "--radius-km", "300", "--levels"] {
        a.push(s.into());
    }
    a.push(levels.join(","));
    a.extend(["--out".to_string(), out.to_string(), "--retries".into(), "0".into()]);
    a
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.unwrap().file_name().into_string().unwrap()).collect())
        .unwrap_or_default();
    n.sort();
    n
}

#[cfg(unix)]
#[test]
fn an_interrupted_fetch_leaves_no_lock_staging_folder_or_part_file() {
    // Item 5: Ctrl-C (SIGINT) or SIGTERM during a download left `.zpb-lock`, the staging folder and
    // the `.part` file, and the rerun was refused until the lock was deleted by hand.
    use std::os::unix::process::ExitStatusExt;
    let server = serve(|_, n| if n % 2 == 0 { Reply::Trickle } else { Reply::Grib });
    for (signal, number) in [("INT", 2), ("TERM", 15)] {
        let out = temp_dir(&format!("signal-{signal}"));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("keep.txt"), "the user's file\n").unwrap();
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_zpb"))
            .args(fetch_args(&server, &out.to_string_lossy()))
            .current_dir(common::ROOT)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the download is under way (its .part file exists), then interrupt.
        let part = out.join("gfs.20110110.t12z.0p25.f120.grib2.part");
        let started = std::time::Instant::now();
        while !part.exists() {
            assert!(started.elapsed().as_secs() < 30, "no download started: {:?}", names_in(&out));
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(out.join(".zpb-lock").exists());
        let kill = std::process::Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status();
        assert!(kill.unwrap().success());
        let result = child.wait_with_output().unwrap();
        assert_eq!(result.status.signal(), Some(number), "ended by the signal: {:?}", result.status);
        let err = String::from_utf8_lossy(&result.stderr);
        assert!(err.contains(&format!("interrupted (SIG{signal})")) && !err.contains("panicked"), "{err}");
        assert_eq!(names_in(&out), ["keep.txt"], "nothing but the user's file is left");
        // The rerun is not refused: it downloads and completes.
        let again = zpb(&fetch_args(&server, &out.to_string_lossy()).iter().map(|s| s.as_str()).collect::<Vec<_>>());
        assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    }
}

#[cfg(unix)]
#[test]
fn a_lock_whose_process_is_gone_is_taken_over_with_a_note() {
    // A run killed outright (SIGKILL) leaves its lock and staging folder; the lock records the
    // process id, and a lock whose process no longer runs is taken over.
    let server = serve(|_, _| Reply::Grib);
    let out = temp_dir("stale-lock");
    std::fs::create_dir_all(&out).unwrap();
    let mut gone = std::process::Command::new("true").spawn().unwrap();
    let dead_pid = gone.id();
    gone.wait().unwrap();
    std::fs::write(out.join(".zpb-lock"), format!("{dead_pid}\n")).unwrap();
    std::fs::create_dir_all(out.join(format!(".zpb-staging-{dead_pid}"))).unwrap();
    std::fs::write(out.join(format!(".zpb-staging-{dead_pid}/gfs-source.json")), "{}").unwrap();
    let args = fetch_args(&server, &out.to_string_lossy());
    let r = zpb(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(err.contains("took over the lock") && err.contains(&dead_pid.to_string()), "{err}");
    assert_eq!(names_in(&out), ["gfs-source.json", "gfs.20110110.t12z.0p25.f120.grib2"]);
    // A lock whose process runs (this test's own) is refused, naming the process.
    std::fs::write(out.join(".zpb-lock"), format!("{}\n", std::process::id())).unwrap();
    let r = zpb(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1));
    assert!(err.contains("another zpb run") && err.contains(&format!("process {}", std::process::id())), "{err}");
    assert!(out.join(".zpb-lock").exists(), "a live lock is never broken");
}

#[test]
fn a_scenario_with_a_relative_dem_folder_is_rebased_into_the_fetch_folder() {
    // Item 18: `--scenario` with `terrain.hgt_dir` relative to the scenario downloaded everything
    // and then refused its own copy (the path was read relative to DIR).
    let server = serve(|_, _| Reply::Grib);
    let src = temp_dir("dem-src");
    std::fs::create_dir_all(src.join("dem")).unwrap();
    // A flat 30″ tile under the launch (40 N 105 E) at the scenario's ground, 1300 m.
    let tile: Vec<u8> = (0..121 * 121).flat_map(|_| 1300i16.to_be_bytes()).collect();
    std::fs::write(src.join("dem/N40E105.hgt"), tile).unwrap();
    let mut sc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{}/scenarios/gfs-2011-01-15.json", common::ROOT)).unwrap(),
    )
    .unwrap();
    sc["terrain"] = serde_json::json!({"hgt_dir": "dem", "outside": "sea_level"});
    std::fs::write(src.join("scenario.json"), sc.to_string()).unwrap();
    let out = temp_dir("dem-out");
    let mut args = fetch_args(&server, &out.to_string_lossy());
    args.extend([
        "--scenario".into(),
        src.join("scenario.json").to_string_lossy().into(),
        "--outside-time".into(),
        "hold".into(),
    ]);
    let r = zpb(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scenario.json")).unwrap()).unwrap();
    let dem = written["terrain"]["hgt_dir"].as_str().unwrap();
    assert!(Path::new(dem).is_absolute() && Path::new(dem).join("N40E105.hgt").exists(), "{dem}");
    let sim = zpb(&["simulate", &out.join("scenario.json").to_string_lossy(), "--json"]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
}
