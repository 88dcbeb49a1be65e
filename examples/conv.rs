use zpb::*;
fn main() {
    let sc = Scenario::embedded_default();
    let base = SimOptions::default();
    let mut prev: Option<Summary> = None;
    for f in [10.0, 1.0, 0.1, 0.01, 0.001] {
        let o = SimOptions { tolerances: base.tolerances.scaled(f), ..base };
        let t = std::time::Instant::now();
        let fl = simulate(&sc, &Strategy::None {}, &o).unwrap();
        let el = t.elapsed().as_secs_f64() * 1e3;
        let s = Summary::new(&sc, &fl).unwrap();
        let d = prev
            .as_ref()
            .map(|p| earth::geodesic_inverse(p.final_lat_deg, p.final_lon_deg, s.final_lat_deg, s.final_lon_deg).0);
        println!(
            "scale {f}: {:.2} ms steps {} land {:.6},{:.6} v {:.4} T {:.1} moved {:?} dv {:?}",
            el,
            fl.accepted_steps,
            s.final_lat_deg,
            s.final_lon_deg,
            s.landing_speed_m_s.unwrap(),
            s.flight_time_s,
            d,
            prev.as_ref().map(|p| p.landing_speed_m_s.unwrap() - s.landing_speed_m_s.unwrap())
        );
        prev = Some(s);
    }
}
