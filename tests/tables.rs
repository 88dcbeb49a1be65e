//! Briefing tables: the paper's Table 2 rows, the trends of its §4.2.1–4.2.2, formats, and the same
//! numbers with one thread and with many.

use zpb::{Cell, Scenario, Strategy, Table};

/// Launch times given as a list (the list parser, `zpb::lists`, has its own tests).
fn times(list: &str) -> Vec<zpb::UtcInstant> {
    list.split(',').map(|t| zpb::UtcInstant::parse(t).unwrap()).collect()
}

fn col(t: &Table, name: &str) -> Vec<f64> {
    let i = t.columns.iter().position(|c| c.0 == name).unwrap_or_else(|| panic!("no column {name}"));
    t.rows.iter().map(|r| if let Cell::Number(v) = r[i] { v } else { f64::NAN }).collect()
}

#[test]
fn ballast_table_holds_the_papers_table2_rows() {
    let sc = Scenario::embedded_default();
    let t = zpb::ballast_table(&sc, &[8000.0, 10_000.0], &[30.0, 60.0], &zpb::Quiet).unwrap();
    assert_eq!(t.rows.len(), 4);
    let rate = col(&t, "rate_kg_s");
    let paper = col(&t, "paper_rate_kg_s");
    // Rows: (30, 8 km) B, (30, 10 km) A, (60, 8 km) D, (60, 10 km) C; paper Table 2.
    assert_eq!(paper, vec![1.671, 1.023, 1.672, 1.024]);
    // The rate depends mainly on the drop altitude (paper: C ≈ A, D ≈ B, B/A ≈ 1.63).
    assert!((rate[3] / rate[1] - 1.0).abs() < 0.01 && (rate[2] / rate[0] - 1.0).abs() < 0.01);
    assert!((rate[0] / rate[1] - 1.633).abs() < 0.1);
    // Within 3 % of the paper (A by calibration, B–D predictions).
    for (r, p) in rate.iter().zip(&paper) {
        assert!((r / p - 1.0).abs() < 0.03, "{r} vs {p}");
    }
    assert!(col(&t, "landing_speed_m_s").iter().all(|v| *v < 1.0));
    assert!(col(&t, "flight_time_h").iter().all(|v| *v < 3.0));
}

#[test]
fn launch_time_trends_follow_the_paper() {
    // Paper §4.2.1: earlier launch → more helium vented, slower ascent, longer flight and distance,
    // all under 24 h, the same float altitude and landing speed.
    let sc = Scenario::embedded_default();
    let times = times("2019-08-08T16:00Z,2019-08-08T22:00Z,2019-08-09T04:00Z");
    let (t, cases) = zpb::launch_time_table(&sc, &times, &Strategy::None {}, &zpb::Quiet).unwrap();
    assert_eq!(cases.len(), 3);
    let (vented, ascent, hours, range) =
        (col(&t, "helium_vented_kg"), col(&t, "max_ascent_speed_m_s"), col(&t, "flight_time_h"), col(&t, "range_km"));
    // zpb reproduces the venting trend only weakly (0.08 kg over the three launches; the paper's
    // Fig. 11a shows a clear spread): the total is set by the noon heating all three flights see.
    assert!(vented[0] > vented[2], "{vented:?}");
    assert!(ascent[0] < ascent[1] && ascent[1] < ascent[2], "{ascent:?}");
    assert!(hours[0] > hours[1] && hours[1] > hours[2] && hours[0] < 24.0, "{hours:?}");
    assert!(range[0] > range[1] && range[1] > range[2], "{range:?}");
    let float = col(&t, "max_altitude_m");
    assert!(float.iter().all(|z| (z / float[0] - 1.0).abs() < 0.01));
    let land = col(&t, "landing_speed_m_s");
    assert!(land.iter().all(|v| (v - land[0]).abs() < 0.1));
}

#[test]
fn helium_trends_follow_the_paper() {
    // Paper §4.2.2: more helium → faster ascent and more vented, the same helium at landing, the same
    // float altitude.
    let sc = Scenario::embedded_default();
    let (t, _) = zpb::helium_table(&sc, &[626.0, 676.0, 726.0], &Strategy::None {}, &zpb::Quiet).unwrap();
    let (vented, fin, ascent, top) = (
        col(&t, "helium_vented_kg"),
        col(&t, "helium_final_kg"),
        col(&t, "max_ascent_speed_m_s"),
        col(&t, "max_altitude_m"),
    );
    assert!(ascent[0] < ascent[1] && ascent[1] < ascent[2]);
    // The extra 50 kg is vented (conservation with the same helium at landing).
    for k in 1..3 {
        assert!((vented[k] - vented[k - 1] - 50.0).abs() < 1.0, "{vented:?}");
        assert!((fin[k] - fin[0]).abs() < 1.0, "{fin:?}");
        assert!((top[k] - top[0]).abs() < 50.0, "{top:?}");
    }
}

#[test]
fn same_numbers_with_one_thread_and_many() {
    let sc = Scenario::embedded_default();
    let run = || zpb::helium_table(&sc, &[626.0, 700.0], &Strategy::None {}, &zpb::Quiet).unwrap().0.csv();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(run);
    let many = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap().install(run);
    assert_eq!(one, many);
}

#[test]
fn formats_and_a_drop_above_float() {
    let sc = Scenario::embedded_default();
    let t = zpb::ballast_table(&sc, &[25_000.0], &[30.0], &zpb::Quiet).unwrap();
    // A drop above the float altitude is a row that says so, not an error for the whole table.
    assert!(matches!(t.rows[0].last().unwrap(), Cell::Text(s) if s.starts_with("no drop")));
    let csv = t.csv();
    assert!(csv.starts_with("float_min,drop_altitude_m,rate_kg_s,"));
    let md = t.markdown();
    assert!(md.contains("|---:|") && !md.contains("||"));
    let json = t.json();
    assert!(json["rows"][0]["rate_kg_s"].is_null());
}

#[test]
fn tables_carry_the_landing_point_and_time() {
    let sc = Scenario::embedded_default();
    let (t, _) = zpb::helium_table(&sc, &[676.0], &Strategy::None {}, &zpb::Quiet).unwrap();
    let i = |name: &str| t.columns.iter().position(|c| c.0 == name).unwrap();
    let row = &t.rows[0];
    let Cell::Text(landing) = &row[i("landing_utc")] else { panic!("no landing time") };
    // Landing UTC = launch (2019-08-08T16:00:00Z, paper Table 1) + the flight time of the same row.
    let secs = |t: &str| zpb::UtcInstant::parse(t).unwrap().unix_seconds();
    let hours = col(&t, "flight_time_h")[0];
    assert!((secs(landing) - secs("2019-08-08T16:00:00Z") - hours * 3600.0).abs() < 0.01 * 3600.0);
    // The landing point lies range_km from the launch (haversine on a 6371 km sphere agrees with
    // the WGS-84 geodesic to 0.5 %).
    let (la, lo) = (col(&t, "landing_lat_deg")[0].to_radians(), col(&t, "landing_lon_deg")[0].to_radians());
    let (la0, lo0) = (39f64.to_radians(), 105f64.to_radians());
    let h = ((la - la0) / 2.0).sin().powi(2) + la.cos() * la0.cos() * ((lo - lo0) / 2.0).sin().powi(2);
    let d_km = 2.0 * 6371.0 * h.sqrt().asin();
    assert!((d_km / col(&t, "range_km")[0] - 1.0).abs() < 0.005, "{d_km}");
    assert_eq!(t.landings.len(), 1);
    assert_eq!(t.landings[0].label, "helium 676 kg");
}

#[test]
fn launch_window_at_the_missions_own_launch_is_its_plan() {
    // Two launch times keep the test short. The first is Mission A's own launch: its row must be
    // what `zpb plan` gives for the mission as written (an independent path through the planner).
    let m = zpb::Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let own = zpb::plan(&m, &zpb::Quiet).unwrap();
    let times = times("2019-08-08T16:00Z,2019-08-08T22:00Z");
    let t = zpb::launch_window(&m, &times, &zpb::Quiet).unwrap();
    assert_eq!(t.rows.len(), 2);
    let at = |name: &str| t.columns.iter().position(|c| c.0 == name).unwrap();
    assert_eq!(t.rows[0][at("feasible")], Cell::Flag(own.feasible));
    // The verdict in words beside it (issue 24), and on the landing of the map.
    assert_eq!(t.rows[0][at("go_no_go")], Cell::Text(if own.feasible { "go" } else { "no-go" }.into()));
    assert_eq!(t.landings[0].go, Some(own.feasible));
    assert_eq!(t.landings[0].landing_surface.as_deref(), own.summary.landing_surface.map(|s| s.as_str()));
    assert_eq!(t.json()["rows"][0]["feasible"], own.feasible);
    assert_eq!(col(&t, "landing_lat_deg")[0], own.summary.landing_lat_deg.unwrap());
    assert_eq!(col(&t, "range_km")[0], own.summary.range_km);
    assert_eq!(t.landings[1].label, "launch 2019-08-08T22:00:00Z");
    assert!(t.landings[1].landing_utc.is_some());
    // The same table with one thread.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let t1 = one.install(|| zpb::launch_window(&m, &times, &zpb::Quiet).unwrap());
    assert_eq!(t1.csv(), t.csv());
}
