//! Convergence study of the baseline flight: the landing point and speed as the integration
//! tolerances are scaled. Run: `cargo run --release --example convergence`.

use zpb::{fly_with, geodesic, Scenario, SimOptions, Strategy, Summary};

fn main() -> Result<(), zpb::ZpbError> {
    let sc = Scenario::embedded_default();
    let mut prev: Option<Summary> = None;
    println!(
        "| tolerance scale | steps | landing lat, lon (°) | landing speed (m/s) | flight (s) | moved vs previous (m) |"
    );
    println!("|---:|---:|---|---:|---:|---:|");
    for scale in [10.0, 1.0, 0.1, 0.01, 0.001] {
        let opts = SimOptions::default().tolerances_scaled(scale);
        let (fl, s) = fly_with(&sc, &Strategy::none(), &opts)?;
        let moved = prev.as_ref().map_or("—".to_string(), |p| {
            format!("{:.1}", geodesic(p.final_lat_deg, p.final_lon_deg, s.final_lat_deg, s.final_lon_deg).0)
        });
        println!(
            "| {scale} | {} | {:.6}, {:.6} | {:.4} | {:.1} | {moved} |",
            fl.accepted_steps,
            s.final_lat_deg,
            s.final_lon_deg,
            s.landing_speed_m_s.unwrap_or(f64::NAN),
            s.flight_time_s
        );
        prev = Some(s);
    }
    Ok(())
}
