//! `cargo bench --bench plan_robust`: times `zpb plan strategies/mission-a-robust.json` including its
//! 1000-run validation (target ≤ 120 s on this 2-core machine).

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a-robust.json");
    let mission = match zpb::Mission::from_path(path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let runs = if quick { 1 } else { 3 };
    let (median_s, p) = match zpb::bench::median_time(runs, || zpb::plan_robust(&mission, &zpb::Quiet)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "plan mission-a-robust: median {:.2} s over {} runs ({} planner flights, {} validation runs, validated P(success) {:.4}, feasible {}) (target <= 120 s)",
        median_s,
        runs,
        p.plan.evaluations,
        p.validation.runs,
        p.validation.success_probability,
        p.plan.feasible
    );
}
