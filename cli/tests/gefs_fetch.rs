//! `zpb weather fetch --model gefs --members LIST` against an HTTP server on 127.0.0.1 started by
//! each test (a std TcpListener in a thread) that answers the NOMADS GEFS filter's URL layout
//! (`filter_gefs_atmos_0p50a.pl?dir=%2Fgefs.YYYYMMDD%2FHH%2Fatmos%2Fpgrb2ap5&file=gepNN.tHHz.pgrb2a.0p50.fFFF&…`)
//! with member files made from the shipped real GFS file (`zpb`'s GRIB2 writer: the asked box, one
//! grid step wider, as template 4.1 with the member's perturbation number, member k's winds shifted
//! by k m/s towards the east), so that the members are told apart by their files and their flights.

mod common;
use common::{zpb, Scratch};

use std::collections::HashMap;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use zpb::ensemble::{member_file, MemberRecipe};

const GRIB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/data/gfs-2p5deg-2011011012-f120.grib2");

struct Server {
    base_url: String,
    /// Request targets, in order.
    seen: Arc<Mutex<Vec<String>>>,
}

/// `number_for(k)`: the perturbation number the server writes into member k's file (k when honest).
fn serve(number_for: fn(u8) -> u8) -> Server {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let base_url = format!("http://{}/cgi-bin", listener.local_addr().unwrap());
    let seen: Arc<Mutex<Vec<String>>> = Arc::default();
    let file = Arc::new(std::fs::read(GRIB).unwrap());
    let log = seen.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(stream) = stream else { continue };
            let (file, log) = (file.clone(), log.clone());
            std::thread::spawn(move || answer(stream, &file, number_for, &log));
        }
    });
    Server { base_url, seen }
}

fn answer(mut s: TcpStream, file: &[u8], number_for: fn(u8) -> u8, log: &Mutex<Vec<String>>) {
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        if s.read(&mut byte).unwrap_or(0) == 0 {
            return;
        }
        head.push(byte[0]);
    }
    let head = String::from_utf8(head).unwrap();
    let target = head.split_whitespace().nth(1).unwrap().to_string();
    log.lock().unwrap().push(target.clone());
    let query: HashMap<String, String> = target
        .split_once('?')
        .map_or("", |q| q.1)
        .split('&')
        .map(|kv| kv.split_once('=').map_or((kv.to_string(), String::new()), |(k, v)| (k.into(), v.into())))
        .collect();
    let send = |s: &mut TcpStream, status: &str, body: &[u8]| {
        let h = format!("HTTP/1.1 {status}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n", body.len());
        let _ = s.write_all(h.as_bytes()).and_then(|_| s.write_all(body));
    };
    let name = query.get("file").cloned().unwrap_or_default();
    let member = match name.get(..5) {
        Some("gec00") => Some(0),
        Some(p) if p.starts_with("gep") => p[3..].parse::<u8>().ok(),
        _ => None,
    };
    let (true, Some(k)) = (target.starts_with("/cgi-bin/filter_gefs_atmos_0p50a.pl?"), member) else {
        return send(&mut s, "404 Not Found", b"<html>not found</html>");
    };
    let edge = |key: &str| query[key].parse::<f64>().unwrap();
    let recipe = MemberRecipe {
        number: number_for(k),
        members: 31,
        south_deg: edge("bottomlat") - 2.5,
        north_deg: edge("toplat") + 2.5,
        west_deg: edge("leftlon") - 2.5,
        east_deg: edge("rightlon") + 2.5,
        shift_east_m_s: f64::from(k),
        shift_north_m_s: 0.0,
    };
    send(&mut s, "200 OK", &member_file("shipped", file, &recipe).unwrap());
}

fn temp_dir(name: &str) -> Scratch {
    Scratch::new("gefs", name)
}

fn args<'a>(server: &'a Server, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["weather", "fetch", "--model", "gefs", "--base-url", &server.base_url];
    a.extend(["--run", "2011-01-10T12Z", "--hours", "120", "--lat", "40", "--lon", "105"]);
    a.extend(["--radius-km", "2000", "--out", out, "--retries", "0"]);
    a.extend(extra);
    a
}

#[test]
fn gefs_members_are_fetched_verified_and_written_as_an_ensemble_scenario_that_flies_each_member() {
    let server = serve(|k| k);
    let out = temp_dir("members");
    let out_s = out.to_string_lossy().to_string();
    let a = args(&server, &out_s, &["--members", "0:2:1", "--scenario", "scenarios/gfs-2011-01-15.json"]);
    let a = [a, vec!["--outside-time", "hold"]].concat();
    let r = zpb(&a);
    let (stdout, stderr) = (String::from_utf8_lossy(&r.stdout), String::from_utf8_lossy(&r.stderr));
    assert!(r.status.success(), "{stderr}");
    assert!(
        stdout.contains("GEFS run 2011-01-10T12:00:00Z members 0:2:1") && stdout.contains("3 file(s) downloaded"),
        "{stdout}"
    );
    // The filter's URL layout: the GEFS 0.5° pgrb2a files, one per member, with its 11 levels.
    let seen = server.seen.lock().unwrap().clone();
    assert_eq!(seen.len(), 3);
    for (target, file) in seen.iter().zip(["gec00", "gep01", "gep02"]) {
        assert!(
            target.starts_with("/cgi-bin/filter_gefs_atmos_0p50a.pl?dir=%2Fgefs.20110110%2F12%2Fatmos%2Fpgrb2ap5&"),
            "{target}"
        );
        assert!(target.contains(&format!("&file={file}.t12z.pgrb2a.0p50.f120&")), "{target}");
        for level in ["1000", "925", "850", "700", "500", "300", "250", "200", "100", "50", "10"] {
            assert!(target.contains(&format!("&lev_{level}_mb=on")), "{level} hPa: {target}");
        }
        assert!(!target.contains("lev_400_mb") && target.contains("&var_UGRD=on"), "{target}");
    }
    // The ensemble block, in gefs-source.json and in the scenario.
    let source: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("gefs-source.json")).unwrap()).unwrap();
    let wind = &source["wind"];
    assert_eq!(wind["kind"], "ensemble");
    assert_eq!(wind["outside_time"], "hold");
    let numbers: Vec<u64> = wind["members"].as_array().unwrap().iter().map(|m| m["number"].as_u64().unwrap()).collect();
    assert_eq!(numbers, [0, 1, 2]);
    assert_eq!(wind["members"][1]["paths"][0], "gefs.20110110.t12z.gep01.0p50.f120.grib2");
    assert_eq!(source["atmosphere"], source["wind"]);
    // Each member flies; member 2's winds are 2 m/s more easterly everywhere, so it lands east of
    // the control by about 2 m/s times the flight time (not exactly: it samples other winds).
    let scenario = out.join("scenario.json").to_string_lossy().to_string();
    let fly = |member: &str| {
        let sim = zpb(&["simulate", &scenario, "--member", member, "--json"]);
        assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
        serde_json::from_slice::<serde_json::Value>(&sim.stdout).unwrap()
    };
    let (c, p) = (fly("0"), fly("2"));
    assert_eq!((c["outcome"].as_str(), p["outcome"].as_str()), (Some("landed"), Some("landed")));
    assert_eq!(p["inputs"]["ensemble_member"], 2);
    assert!(p["inputs"]["weather_files"][0].as_str().unwrap().ends_with("gep02.0p50.f120.grib2"), "{}", p["inputs"]);
    let east_km = |s: &serde_json::Value| {
        s["final_lon_deg"].as_f64().unwrap() * 111.32 * s["final_lat_deg"].as_f64().unwrap().to_radians().cos()
    };
    let expected_km = 2.0 * c["flight_time_s"].as_f64().unwrap() / 1000.0;
    let moved = east_km(&p) - east_km(&c);
    assert!(
        (0.5 * expected_km..1.5 * expected_km).contains(&moved),
        "{moved:.0} km east, expected about {expected_km:.0}"
    );
    // Run again: every member's file is already there and verified.
    let again = zpb(&a);
    assert!(String::from_utf8_lossy(&again.stdout).contains("0 file(s) downloaded, 3 already in"));
    assert_eq!(server.seen.lock().unwrap().len(), 3, "nothing fetched again");
}

#[test]
fn a_file_of_another_member_is_refused_and_bad_member_options_are_errors() {
    // The server sends the control's file whatever member is asked for.
    let server = serve(|_| 0);
    let out = temp_dir("wrong");
    let out_s = out.to_string_lossy().to_string();
    let r = zpb(&args(&server, &out_s, &["--members", "0,1"]));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("GEFS run 2011-01-10T12:00:00Z member 1 +120 h is refused"), "{stderr}");
    assert!(stderr.contains("is ensemble member 0, not member 1"), "{stderr}");
    let names: Vec<String> =
        std::fs::read_dir(&*out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names, ["gefs.20110110.t12z.gec00.0p50.f120.grib2"], "member 1's file not kept, no source block");
    for (extra, words) in [
        (vec![], "--model gefs needs --members"),
        (vec!["--members", "0,31"], "--members"),
        (vec!["--members", "2,1"], "--members"),
        (vec!["--members", "0", "--grid", "0p25"], "0.5°"),
    ] {
        let r = zpb(&args(&server, &out_s, &extra));
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{extra:?}: {stderr}");
        assert!(stderr.contains(words), "{extra:?}: {stderr}");
    }
    let mut gfs = args(&server, &out_s, &["--members", "0"]);
    gfs[3] = "gfs";
    let r = zpb(&gfs);
    assert!(String::from_utf8_lossy(&r.stderr).contains("members are fetched with --model gefs"));
}
