//! `cargo bench --bench plan_mission_a`: times `zpb plan strategies/mission-a.json` (target < 30 s on
//! this 2-core machine).

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let mission = match zpb::config::mission::Mission::from_path(path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let runs = if quick { 1 } else { 5 };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t0 = std::time::Instant::now();
        match zpb::planner::optimize::plan(&mission, &zpb::progress::Quiet) {
            Ok(p) => last = Some(p),
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let p = last.expect("at least one run");
    println!(
        "plan mission-a: median {:.3} s over {} runs ({} flights simulated, feasible {}) (target < 30 s)",
        times[times.len() / 2],
        runs,
        p.evaluations,
        p.feasible
    );
}
