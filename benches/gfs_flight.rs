//! `cargo bench --bench gfs_flight`: loading the 3.8 MB GFS GRIB2 file (target < 1 s) and a flight
//! through the GFS field against the paper-fit baseline flight (target: at most 3× its cost per
//! right-hand-side call).

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let runs = if quick { 3 } else { 100 };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gfs-2011-01-15.json");
    let t0 = std::time::Instant::now();
    let gfs = match zpb::Scenario::from_path(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let load_s = t0.elapsed().as_secs_f64();
    let (g, p) = match (zpb::bench::time_scenario(&gfs, runs), zpb::bench::time_baseline(runs)) {
        (Ok(g), Ok(p)) => (g, p),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let per_call = |r: &zpb::bench::BenchReport| r.median_ms / r.rhs_evaluations as f64 * 1e6;
    println!("GFS scenario load (GRIB2 decode included): {:.3} s (target < 1 s)", load_s);
    println!(
        "GFS flight {:.2} h: median {:.3} ms, {} rhs calls ({:.0} ns each); paper-fit flight {:.2} h: median {:.3} ms, {} rhs calls ({:.0} ns each); cost per call {:.2}x (target <= 3x)",
        g.flight_time_h, g.median_ms, g.rhs_evaluations, per_call(&g), p.flight_time_h, p.median_ms, p.rhs_evaluations, per_call(&p), per_call(&g) / per_call(&p)
    );
}
