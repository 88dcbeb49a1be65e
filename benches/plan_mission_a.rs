//! `cargo bench --bench plan_mission_a`: times `zpb plan strategies/mission-a.json` (target < 30 s on
//! this 2-core machine).

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mission = match zpb::Mission::from_path(path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let runs = if quick { 1 } else { 5 };
    let (median_s, p) = match zpb::bench::median_time(runs, || zpb::plan(&mission, &zpb::Quiet)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "plan mission-a: median {:.3} s over {} runs ({} flights simulated, feasible {}) (target < 30 s)",
        median_s, runs, p.evaluations, p.feasible
    );
}
