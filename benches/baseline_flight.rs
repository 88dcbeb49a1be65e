//! `cargo bench`: times the full baseline flight (the paper's Table 1, uncontrolled, ~17 h simulated)
//! on one thread. Target: under 5 ms per flight in release mode. Same code as `zpb bench`.

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs this too, so keep it short there.
    let quick = !std::env::args().any(|a| a == "--bench");
    let runs = if quick { 3 } else { 300 };
    match zpb::bench::time_baseline(runs) {
        Ok(r) => println!(
            "baseline flight ({:.2} h simulated, {} steps, {} rhs calls): median {:.3} ms, mean {:.3} ms, min {:.3} ms, max {:.3} ms over {} runs (target < 5 ms)",
            r.flight_time_h, r.accepted_steps, r.rhs_evaluations, r.median_ms, r.mean_ms, r.min_ms, r.max_ms, r.runs
        ),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
