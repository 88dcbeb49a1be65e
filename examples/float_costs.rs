//! What a simulated hour costs the integrator, flight by flight: the benchmark table's baseline and
//! long floats (`benches/data/`), counted in right-hand-side calls and rejected steps (deterministic,
//! unlike wall time), with the landing point's move under 100× tighter tolerances (the flight's
//! convergence resolution). The closed-loop long float is flown again with the drag crisis taken
//! out (a constant C_d, and the natural-shape law), which tells the cost of eq 44's kinks from the
//! cost of the law's oscillation itself. Run: `cargo run --release --example float_costs`; strategy
//! files given as arguments are flown on the long-float scenario too.

use std::error::Error;
use zpb::{fly_with, geodesic, Scenario, SimOptions, Strategy, ZpbError};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The long-float scenario with `change` applied to its JSON.
fn long_float(change: impl FnOnce(&mut serde_json::Value)) -> Result<Scenario, Box<dyn Error>> {
    let text = std::fs::read_to_string(format!("{ROOT}/benches/data/long-float-scenario.json"))?;
    let mut value: serde_json::Value = serde_json::from_str(&text)?;
    change(&mut value);
    Ok(Scenario::from_value(value)?)
}

fn strategy(name: &str) -> Result<Strategy, ZpbError> {
    Strategy::from_path(format!("{ROOT}/benches/data/{name}.json"))
}

fn main() -> Result<(), Box<dyn Error>> {
    let closed = strategy("long-float-closed-loop")?;
    let mut flights: Vec<(String, Scenario, Strategy)> = vec![
        ("baseline flight".into(), Scenario::embedded_default(), Strategy::none()),
        ("long float, open loop".into(), long_float(|_| ())?, strategy("long-float-timed")?),
        ("long float, closed loop".into(), long_float(|_| ())?, closed.clone()),
        (
            "long float, closed loop, constant C_d 0.45".into(),
            long_float(|v| v["drag"] = serde_json::json!({ "kind": "constant", "cd": 0.45 }))?,
            closed.clone(),
        ),
        (
            "long float, closed loop, natural-shape drag".into(),
            long_float(|v| v["model"] = serde_json::json!({ "drag_law": "natural_shape" }))?,
            closed,
        ),
    ];
    for path in std::env::args().skip(1) {
        flights.push((path.clone(), long_float(|_| ())?, Strategy::from_path(&path)?));
    }
    println!("| flight | outcome | hours | accepted steps | rejected | rhs calls | rhs calls per hour | over the baseline's | landing moved at 0.01× tolerances (m) |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    let mut baseline_per_hour = None;
    for (what, scenario, strategy) in &flights {
        let (f, s) = fly_with(scenario, strategy, &SimOptions::default())?;
        let (_, tight) = fly_with(scenario, strategy, &SimOptions::default().tolerances_scaled(0.01))?;
        let hours = f.final_time_s / 3600.0;
        let per_hour = f.rhs_evaluations as f64 / hours;
        let base = *baseline_per_hour.get_or_insert(per_hour);
        let moved = geodesic(s.final_lat_deg, s.final_lon_deg, tight.final_lat_deg, tight.final_lon_deg).0;
        println!(
            "| {what} | {} | {hours:.2} | {} | {} | {} | {per_hour:.0} | {:.2}× | {moved:.0} |",
            f.outcome.as_str(),
            f.accepted_steps,
            f.rejected_steps,
            f.rhs_evaluations,
            per_hour / base
        );
    }
    Ok(())
}
