//! `cargo bench --bench montecarlo`: 1000 dispersed runs of Mission A (its planned strategy) on all
//! cores. Target: under 60 s on this 2-core machine.

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let runs = if quick { 20 } else { 1000 };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json");
    let result = zpb::Mission::from_path(path).and_then(|m| {
        let strategy = zpb::plan(&m, &zpb::Quiet)?.strategy;
        let t0 = std::time::Instant::now();
        let r = zpb::monte_carlo(&m, &strategy, m.dispersions(), runs, 1, &zpb::Quiet)?;
        Ok((t0.elapsed().as_secs_f64(), r))
    });
    match result {
        Ok((s, r)) => println!(
            "montecarlo mission-a: {runs} runs in {s:.2} s ({} landed) (target 1000 runs < 60 s)",
            r.outcomes.get("landed").copied().unwrap_or(0)
        ),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
