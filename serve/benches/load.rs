//! `cargo bench -p zpb-serve --bench load [-- --out DIR]`: a bounded load test of `zpb serve` on
//! 127.0.0.1. A server with the GFS scenario as its weather (scenarios/gfs-2011-01-15.json, decoded
//! once) and one worker per core answers 200 tawhiri standard-profile requests (launches spread over
//! the forecast's grid, bursts 20–32 km), 8 clients at a time, each request on a connection of its
//! own. Any answer but 200 fails the run. Prints the p50/p95/max latency and the throughput as rows of
//! results/bench/README.md's table; `--out DIR` also writes `DIR/serve-load.md` and
//! `DIR/serve-load.json` for the lead to add to results/bench (the table generator's own rows are
//! left alone). Without `--bench` (a quick check) it sends 24 requests.

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

const CLIENTS: usize = 8;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = !args.iter().any(|a| a == "--bench");
    // cargo runs a bench in its package's folder (serve/): a relative --out is taken from the
    // workspace root, where results/ is.
    let out = args
        .iter()
        .position(|a| a == "--out")
        .and_then(|k| args.get(k + 1))
        .map(|d| Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(d));
    let total = if quick { 24 } else { 200 };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let server = match zpb_serve::start(zpb_serve::Config {
        port: 0,
        weather: Some(root.join("scenarios/gfs-2011-01-15.json")),
        missions: root.join("strategies"),
        scenarios: root.join("scenarios"),
        workers,
        quiet: true,
        ..zpb_serve::Config::default()
    }) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let addr = server.addr();
    // Request k: a launch on a 5 x 4 pattern around 40 N 105 E, bursts from 20 to 32 km.
    let target = |k: usize| {
        let lat = format!("{:.2}", 37.0 + (k % 5) as f64 * 1.5);
        let lon = format!("{:.2}", 100.0 + (k / 5 % 4) as f64 * 3.0);
        let burst = format!("{}", 20_000 + (k % 7) * 2000);
        let q = common::query(&[
            ("launch_latitude", &lat),
            ("launch_longitude", &lon),
            ("launch_datetime", "2011-01-15T12:00:00Z"),
            ("ascent_rate", "5"),
            ("burst_altitude", &burst),
            ("descent_rate", "6"),
        ]);
        format!("/api/v1/?{q}")
    };
    let next = AtomicUsize::new(0);
    let started = Instant::now();
    let mut latencies: Vec<(Duration, u16)> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..CLIENTS)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= total {
                            return mine;
                        }
                        let t = Instant::now();
                        let r = common::get(addr, &target(k));
                        mine.push((t.elapsed(), r.status));
                    }
                })
            })
            .collect();
        hs.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let wall = started.elapsed();
    server.stop();
    let failed = latencies.iter().filter(|(_, s)| *s != 200).count();
    latencies.sort();
    let rank = |p: f64| latencies[((p * latencies.len() as f64).ceil() as usize).clamp(1, latencies.len()) - 1].0;
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let (p50, p95, max) = (ms(rank(0.50)), ms(rank(0.95)), ms(rank(1.0)));
    let rps = total as f64 / wall.as_secs_f64();
    let what = format!(
        "`zpb serve` tawhiri API under load: {total} standard-profile requests through GFS, {CLIENTS} at a time, {workers} workers, 127.0.0.1"
    );
    let rows = format!(
        "| {what}: latency p50 | {p50:.2} ms | — | n/a | — |\n| {what}: latency p95 | {p95:.2} ms | — | n/a | — |\n| {what}: latency max | {max:.2} ms | — | n/a | — |\n| {what}: throughput | {rps:.0} requests/s | — | n/a | — |\n"
    );
    print!("{rows}");
    println!("errors: {failed} of {total}");
    if let Some(dir) = out {
        let json = serde_json::json!({
            "requests": total, "clients": CLIENTS, "workers": workers, "errors": failed,
            "p50_ms": p50, "p95_ms": p95, "max_ms": max, "requests_per_s": rps,
        });
        let written =
            std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(dir.join("serve-load.md"), &rows)).and_then(
                |_| std::fs::write(dir.join("serve-load.json"), serde_json::to_string_pretty(&json).unwrap() + "\n"),
            );
        if let Err(e) = written {
            eprintln!("error: cannot write into {}: {e}", dir.display());
            std::process::exit(1);
        }
    }
    if failed > 0 {
        eprintln!("error: {failed} of {total} requests were not answered 200");
        std::process::exit(1);
    }
}
