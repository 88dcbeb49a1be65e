//! `cargo bench --bench plan_robust`: times `zpb plan strategies/mission-a-robust.json` including its
//! 1000-run validation (target ≤ 120 s on this 2-core machine).

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a-robust.json");
    let mission = match zpb::config::mission::Mission::from_path(path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let runs = if quick { 1 } else { 3 };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t0 = std::time::Instant::now();
        match zpb::analysis::robust::plan(&mission, &zpb::progress::Quiet) {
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
        "plan mission-a-robust: median {:.2} s over {} runs ({} planner flights, {} validation runs, validated P(success) {:.4}, feasible {}) (target <= 120 s)",
        times[times.len() / 2],
        runs,
        p.plan.evaluations,
        p.validation.runs,
        p.validation.success_probability,
        p.plan.feasible
    );
}
