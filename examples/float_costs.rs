//! What a simulated hour costs the integrator, flight by flight: the benchmark table's baseline and
//! long floats (`benches/data/`), counted in right-hand-side calls and rejected steps (deterministic,
//! unlike wall time), with the landing point's move under 100× tighter tolerances (the flight's
//! convergence resolution). The closed-loop long float is flown again with the drag crisis taken
//! out (a constant C_d, and the natural-shape law), which tells the cost of eq 44's kinks from the
//! cost of the law's oscillation itself. A second table splits the closed-loop float into 4-hour
//! windows (each flown to its end with the scenario's time limit there, so the counts up to it are the
//! whole flight's, to within its last step, clipped at the window's end): what each window costs per
//! hour against the baseline, its mean accepted step, the commands and full ↔ slack changes in it,
//! the range of the vertical speed and the ballast left at its end. Run: `cargo run
//! --release --example float_costs`; strategy files given as arguments are flown on the long-float
//! scenario too.

use std::error::Error;
use zpb::{fly_with, geodesic, EventKind, Scenario, SimOptions, Strategy, ZpbError};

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
            closed.clone(),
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
    let window_s = 4.0 * 3600.0;
    let (whole, _) = fly_with(&long_float(|_| ())?, &closed, &SimOptions::default())?;
    println!();
    println!("The closed-loop long float by window:");
    println!();
    println!("| hours | rhs calls | per hour over the baseline's | accepted steps | mean accepted step (s) | rejected | commands | full ↔ slack | vertical speed (m/s) | ballast left (kg) |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---|---:|");
    let (mut t0, mut before) = (0.0, (0, 0, 0));
    while t0 < whole.final_time_s {
        let t1 = (t0 + window_s).min(whole.final_time_s);
        let upto = if t1 < whole.final_time_s {
            let (f, _) = fly_with(&long_float(|v| v["time_limit_s"] = t1.into())?, &closed, &SimOptions::default())?;
            (f.rhs_evaluations, f.accepted_steps, f.rejected_steps)
        } else {
            (whole.rhs_evaluations, whole.accepted_steps, whole.rejected_steps)
        };
        let (rhs, accepted, rejected) = (upto.0 - before.0, upto.1 - before.1, upto.2 - before.2);
        let inside = |t: f64| t >= t0 && t < t1;
        let commands = whole.events.iter().filter(|e| inside(e.t_s) && matches!(e.kind, EventKind::Control(_))).count();
        let modes = whole
            .events
            .iter()
            .filter(|e| inside(e.t_s) && matches!(e.kind, EventKind::BecameFull | EventKind::BecameSlack))
            .count();
        let speeds = whole.samples.iter().filter(|s| inside(s.t_s)).map(|s| s.state.vertical_speed_m_s);
        let ballast_kg = whole.samples.iter().rev().find(|s| s.t_s <= t1).map_or(f64::NAN, |s| s.state.ballast_mass_kg);
        let (lo, hi) = speeds.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let hours = (t1 - t0) / 3600.0;
        println!(
            "| {:.0}–{:.0} | {rhs} | {:.2}× | {accepted} | {:.1} | {rejected} | {commands} | {modes} | {lo:.1} to {hi:.1} | {ballast_kg:.0} |",
            t0 / 3600.0,
            t1 / 3600.0,
            rhs as f64 / hours / baseline_per_hour.unwrap_or(f64::NAN),
            (t1 - t0) / accepted.max(1) as f64
        );
        (t0, before) = (t1, upto);
    }
    Ok(())
}
