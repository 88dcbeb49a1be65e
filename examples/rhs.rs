use zpb::model::{evaluate, Modes};
use zpb::*;
fn main() {
    let sc = Scenario::embedded_default();
    let mut s = sc.initial;
    s.altitude_m = 15000.0;
    s.vertical_speed_m_s = 4.0;
    let m = Modes { full: false, valve_open: false, ballast_gate_open: false, ballast_rate_kg_s: 0.0 };
    let n = 1_000_000;
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        s.altitude_m = 15000.0 + (i % 100) as f64;
        acc += evaluate(&sc.system, &sc.environment, i as f64 * 0.01, &s, &m).rates.vertical_speed_m_s;
    }
    println!("evaluate: {:.1} ns {}", t0.elapsed().as_secs_f64() * 1e9 / n as f64, acc);
    let t0 = std::time::Instant::now();
    for i in 0..n {
        acc += sc.environment.ambient(i as f64 * 0.01, 0.68, 1.83, 15000.0 + (i % 100) as f64).air.pressure_pa;
    }
    println!("ambient: {:.1} ns {}", t0.elapsed().as_secs_f64() * 1e9 / n as f64, acc);
    let t0 = std::time::Instant::now();
    for i in 0..n {
        acc += sun::SunModel::Noaa
            .position(sc.environment.launch_time.plus_seconds(i as f64 * 0.01), 0.68, 1.83)
            .elevation_rad;
    }
    println!("sun: {:.1} ns {}", t0.elapsed().as_secs_f64() * 1e9 / n as f64, acc);
    let t0 = std::time::Instant::now();
    for i in 0..n {
        acc += sc.environment.atmosphere.at(15000.0 + (i % 100) as f64).pressure_pa;
    }
    println!("atm: {:.1} ns {}", t0.elapsed().as_secs_f64() * 1e9 / n as f64, acc);
    let t0 = std::time::Instant::now();
    for i in 0..n {
        acc += sc.environment.launch_time.plus_seconds(i as f64).day_of_year();
    }
    println!("doy: {:.1} ns {}", t0.elapsed().as_secs_f64() * 1e9 / n as f64, acc);
}
