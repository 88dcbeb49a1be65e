//! Issue 9's silent wrong answers, each with a test that failed before the fix: an over-filled launch,
//! flights towards a pole and across the antimeridian, relative paths of derived scenarios, the valve
//! calibration's own defaults, ballast-rate without ballast, sounding values, GRIB2 grid templates.

use crate::config::scenario_file::ScenarioFile;
use crate::environment::airspace::{Airspace, AirspaceFile};
use crate::environment::weather::gfs::{GfsField, GribProblem};
use crate::environment::weather::sounding::{Place, Sounding, SoundingFormat, SoundingProblem};
use crate::error::InputError;
use crate::tests::invalid;
use crate::{fly, FlightOutcome, Scenario, Strategy, ZpbError};

fn baseline_file() -> ScenarioFile {
    Scenario::embedded_default().to_file()
}

fn scenario(f: ScenarioFile) -> Result<Scenario, crate::ZpbError> {
    crate::tests::scenario_from_file("<test>", f)
}

#[test]
fn an_over_filled_launch_is_refused_with_the_envelopes_capacity() {
    // The design volume at the launch (ground 1 400 m? no: the scenario's ground, USSA-1976 pressure
    // there) holds m = P V_d/(R_He T_g) of helium (ideal gas; the superpressure adds < 0.5 %). For the
    // paper's 44 930.5 m³ at the scenario's ground pressure and 286.95 K gas this is about 7 650 kg.
    let f = baseline_file();
    let sc = scenario(f.clone()).unwrap();
    let air = sc.setup.environment.air(
        0.0,
        sc.setup.initial.latitude_rad,
        sc.setup.initial.longitude_rad,
        f.ground.elevation_m,
    );
    let ideal_kg =
        air.pressure_pa * f.balloon.design_volume_m3 / (crate::balloon::gas::R_HE_J_KG_K * f.initial.gas_temperature_k);
    for m in [7700.0, 20_000.0, 1e5] {
        let mut g = f.clone();
        g.initial.helium_mass_kg = m;
        let e = scenario(g).unwrap_err();
        let ZpbError::Input { field, source, .. } = &e else { panic!("{e}") };
        let InputError::OverFilled { capacity_kg: named } = **source else { panic!("{e}") };
        assert_eq!(field, "initial.helium_mass_kg");
        // The capacity it names is the ideal-gas capacity within the superpressure's 0.5 %.
        assert!((named / ideal_kg - 1.0).abs() < 5e-3, "named {named} kg, ideal {ideal_kg} kg");
    }
    // Just below the capacity the balloon launches full and vents on the way up (duct flow).
    let mut g = f.clone();
    g.initial.helium_mass_kg = 0.99 * ideal_kg;
    let (_, s) = fly(&scenario(g).unwrap(), &Strategy::None {}).unwrap();
    assert!(s.helium_vented_kg > 0.5 * ideal_kg, "vented only {} kg", s.helium_vented_kg);
}

/// A scenario with a constant wind (u east, v north) at every altitude.
fn with_wind(lat_deg: f64, lon_deg: f64, u: f64, v: f64) -> ScenarioFile {
    let mut f = baseline_file();
    f.launch.latitude_deg = lat_deg;
    f.launch.longitude_deg = lon_deg;
    f.wind = crate::config::scenario_file::WindFile::Table { rows: vec![[0.0, u, v], [40_000.0, u, v]] };
    f
}

#[test]
fn a_flight_towards_the_pole_ends_with_a_named_outcome_at_the_latitude_limit() {
    // 20 m/s northward from 84.5° N: it reaches 85° N (55 km, under an hour) and stops there.
    let (_, s) = fly(&scenario(with_wind(84.5, 105.0, 0.0, 20.0)).unwrap(), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::PolarLimit, "{}", s.message);
    assert!((s.final_lat_deg - 85.0).abs() < 1e-6, "stopped at {}°", s.final_lat_deg);
    assert!(s.range_km.is_finite() && s.message.contains("85"));
    // A launch beyond the limit is refused, naming the range.
    let e = scenario(with_wind(89.0, 0.0, 0.0, 0.0)).unwrap_err();
    assert_eq!(invalid(&e), Some(("<test>", "launch.latitude_deg", "89")), "{e}");
}

#[test]
fn longitudes_stay_in_range_across_the_antimeridian() {
    // 10 m/s eastward from 179.5° E for ~11 h (≈ 400 km, ≈ 4.6° of longitude at 39° N): it lands
    // east of the antimeridian, which the summary writes as a west longitude.
    let (flight, s) = fly(&scenario(with_wind(39.0, 179.5, 10.0, 0.0)).unwrap(), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    let lon = s.landing_lon_deg.unwrap();
    assert!((-180.0..-170.0).contains(&lon), "landing longitude {lon}");
    // Every recorded point, as the outputs write it, is in [−180, 180).
    assert!(flight.samples.iter().all(|p| (-180.0..180.0).contains(&p.state.longitude_deg())));
    // Range: east along the parallel, about 10 m/s × flight time (within the 0.5 % of the drift test).
    assert!((s.range_km * 1000.0 / (10.0 * s.flight_time_s) - 1.0).abs() < 5e-3, "range {} km", s.range_km);
}

#[test]
fn a_polygon_across_the_antimeridian_keeps_its_inside() {
    // A 20° × 20° box from 170° E to 170° W: 180° is inside, 105° E (the far side) is not.
    let a = Airspace::new(&AirspaceFile::Polygon {
        vertices: vec![[10.0, 170.0], [10.0, -170.0], [-10.0, -170.0], [-10.0, 170.0], [10.0, 170.0]],
    })
    .unwrap();
    assert!(a.clearance_km(0.0, 180.0) > 1000.0, "centre: {}", a.clearance_km(0.0, 180.0));
    assert!(a.clearance_km(0.0, -179.0) > 0.0);
    assert!(a.clearance_km(0.0, 105.0) < -5000.0, "far side: {}", a.clearance_km(0.0, 105.0));
    // The clearance at the centre is the distance to the nearest edge: 10° of latitude ≈ 1112 km
    // (mean-radius arc, 6 371 km × 10° in rad), and 10° of longitude at the equator the same.
    assert!((a.clearance_km(0.0, 180.0) - 6371.0 * 10f64.to_radians()).abs() < 5.0);
}

#[test]
fn derived_scenarios_keep_their_base_folder() {
    // A sounding scenario read from scenarios/ names `data/...` relative to its own folder; a
    // launch-time or helium variant of it must still find the file (it failed with
    // "cannot read ./data/..." when rebuilt from the working directory).
    let sc = Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/boise-sounding.json")).unwrap();
    let later = sc.derive("launch later", |f| f.launch.time_utc = "2010-12-09T12:00:00Z".into()).unwrap();
    assert_eq!(later.base_dir(), sc.base_dir());
    sc.with_helium_mass(sc.helium_mass_kg() + 10.0).unwrap();
    let (t, _) =
        crate::analysis::sweeps::helium(&sc, &[sc.helium_mass_kg()], &Strategy::None {}, &crate::progress::Quiet)
            .unwrap();
    assert_eq!(t.rows.len(), 1);
    // The portable copy names the data by absolute paths that exist.
    let portable = sc.to_json();
    let path = portable["wind"]["path"].as_str().expect("a sounding wind names its file");
    assert!(std::path::Path::new(path).is_absolute() && std::path::Path::new(path).exists(), "{path}");
}

#[test]
fn ballast_rate_without_ballast_is_an_error_not_the_search_bound() {
    let mut f = baseline_file();
    f.payload.ballast_kg = 0.0;
    let e = crate::planner::ballast_rate::softest_rate(&scenario(f).unwrap(), 10_000.0, 1800.0).unwrap_err();
    assert_eq!(invalid(&e), Some(("<test>", "payload.ballast_kg", "0")), "{e}");
}

#[test]
fn a_mirror_film_and_a_weightless_film_are_refused() {
    let mut f = baseline_file();
    f.balloon.optics.ir_absorptivity = 0.0;
    f.balloon.optics.ir_transmissivity = 0.0;
    let e = scenario(f).unwrap_err();
    assert_eq!(invalid(&e), Some(("<test>", "balloon.optics.ir_absorptivity + ir_transmissivity", "0")), "{e}");
    let mut f = baseline_file();
    f.balloon.film_mass_kg = 1e-3;
    let e = scenario(f).unwrap_err();
    assert_eq!(invalid(&e), Some(("<test>", "balloon.film_mass_kg", "0.001")), "{e}");
}

fn wyoming(rows: &[&str]) -> String {
    let header = "time,longitude,latitude,pressure_hPa,geopotential height_m,temperature_C,dew point temperature_C,ice point temperature_C,relative humidity_%,humidity wrt ice_%,mixing ratio_g/kg,wind direction_degree,wind speed_m/s";
    std::iter::once(header.to_string()).chain(rows.iter().map(|r| r.to_string())).collect::<Vec<_>>().join("\n")
}

#[test]
fn sounding_values_are_range_checked_and_missing_codes_skipped() {
    let ok = "2010-12-09 11:06:00,-116.2100,43.5600, 919.0,  874, -0.1, -0.2, -0.2, 99, 99, 4.10,240, 1.5";
    let top = "2010-12-09 11:06:00,-116.2100,43.5600, 100.0, 16000, -60.0, -70, -70, 5, 5, 0.1,250, 30.0";
    // −9999 speed: missing (skipped and counted), not 9999 m/s from the opposite direction.
    let missing = "2010-12-09 11:06:00,-116.2100,43.5600, 850.0, 1500, 2.0, 1, 1, 90, 90, 4,230, -9999";
    let s = Sounding::parse(&wyoming(&[ok, missing, top]), SoundingFormat::WyomingCsv, "t.csv", None).unwrap();
    assert_eq!(s.skipped.wind, 1);
    assert!(s.levels[1].wind_m_s.is_none());
    for (bad, col) in [
        ("2010-12-09 11:06:00,-116.2100,43.5600, 850.0, 1500, NaN, 1, 1, 90, 90, 4,230, 5", "temperature"),
        ("2010-12-09 11:06:00,-116.2100,43.5600, 850.0, 1500, 2.0, 1, 1, 90, 90, 4,230, 1e6", "wind speed"),
        ("2010-12-09 11:06:00,-116.2100,43.5600, 850.0, 1500, -300, 1, 1, 90, 90, 4,230, 5", "temperature"),
        ("2010-12-09 11:06:00,-116.2100,43.5600, 0.0, 1500, 2.0, 1, 1, 90, 90, 4,230, 5", "pressure"),
        ("2010-12-09 11:06:00,-116.2100,43.5600, 850.0, 1500, 2.0, 1, 1, 90, 90, 4,inf, 5", "wind direction"),
    ] {
        let e = Sounding::parse(&wyoming(&[ok, bad, top]), SoundingFormat::WyomingCsv, "t.csv", None).unwrap_err();
        let at = match &e.problem {
            SoundingProblem::NotANumber { at, .. } | SoundingProblem::OutOfRange { at, .. } => *at,
            _ => panic!("{col}: {e}"),
        };
        assert_eq!((e.source_name.as_str(), at), ("t.csv", Place::Row { row: 3, column: col }), "{e}");
    }
}

#[test]
fn a_grid_other_than_latitude_longitude_is_refused() {
    // The shipped GFS file with the grid definition template number of its first message (octets
    // 13–14 of section 3) changed from 0 to 30 (Lambert conformal, as NAM 211 uses): read as a
    // lat/lon grid it would give the column of a point far away, so it must be refused.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/data/gfs-2p5deg-2011011012-f120.grib2");
    let mut bytes = std::fs::read(path).unwrap();
    // Section 0 is 16 octets; then sections with a 4-octet length and a 1-octet number.
    let mut at = 16;
    while bytes[at + 4] != 3 {
        at += u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    }
    assert_eq!(u16::from_be_bytes([bytes[at + 12], bytes[at + 13]]), 0, "the file's grid is 3.0");
    bytes[at + 12..at + 14].copy_from_slice(&30u16.to_be_bytes());
    let e = GfsField::from_files(vec![("lambert.grib2".into(), bytes)]).unwrap_err();
    assert!(
        e.source_name == "lambert.grib2"
            && matches!(e.problem, GribProblem::GridTemplate { template: 30, .. } | GribProblem::Unreadable(_)),
        "{e}"
    );
}

#[test]
fn a_launch_on_the_latitude_limit_ends_with_the_named_outcome() {
    // Issue 19 item 12: at exactly ±85° with a poleward wind the flight went on to the pole and
    // the summary failed with "internal error: `range_km` came out non-finite (NaN)".
    for (lat, v) in [(85.0, 20.0), (-85.0, -20.0)] {
        let (_, s) = fly(&scenario(with_wind(lat, 105.0, 0.0, v)).unwrap(), &Strategy::None {}).unwrap();
        assert_eq!(s.outcome, FlightOutcome::PolarLimit, "{lat}: {}", s.message);
        assert!((s.final_lat_deg - lat).abs() < 1e-6 && s.range_km.is_finite(), "{lat}: {}", s.final_lat_deg);
    }
    // Calm at the ground, poleward aloft: it leaves the ground and stops on the limit.
    let mut f = with_wind(85.0, 105.0, 0.0, 0.0);
    f.wind = crate::config::scenario_file::WindFile::Table { rows: vec![[0.0, 0.0, 0.0], [1000.0, 0.0, 10.0]] };
    let (_, s) = fly(&scenario(f).unwrap(), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::PolarLimit, "{}", s.message);
    assert!(s.final_altitude_m > 0.0 && (s.final_lat_deg - 85.0).abs() < 1e-6);
    // Equatorward from the limit it flies on and lands.
    let (_, s) = fly(&scenario(with_wind(85.0, 105.0, 0.0, -5.0)).unwrap(), &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed, "{}", s.message);
    assert!(s.final_lat_deg < 85.0);
}

#[test]
fn a_limit_is_printed_at_the_precision_it_is_checked_at() {
    // Item 19: "at most 7652.6 kg" (rounded up) refused 7652.59 kg. The limit named must be
    // accepted, and anything above it refused.
    let f = baseline_file();
    let mut g = f.clone();
    g.initial.helium_mass_kg = 7700.0;
    let e = scenario(g).unwrap_err();
    let crate::ZpbError::Input { source, .. } = &e else { panic!("{e:?}") };
    let crate::error::InputError::OverFilled { capacity_kg } = **source else { panic!("{e:?}") };
    // The limit as the message prints it (the user reads it there).
    let printed = source.to_string();
    let named: f64 = printed.split("at most ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert_eq!(named, capacity_kg, "{printed}");
    let mut at = f.clone();
    at.initial.helium_mass_kg = named;
    assert!(scenario(at).is_ok(), "the named limit {named} kg is refused");
    let mut above = f.clone();
    above.initial.helium_mass_kg = named * (1.0 + 1e-9);
    assert!(scenario(above).is_err(), "{} kg above the limit is accepted", named * 1e-9);
    // The same for the film's lower bound.
    let mut g = f.clone();
    g.balloon.film_mass_kg = 0.07;
    let e = scenario(g).unwrap_err().to_string();
    let named: f64 = e.split("at least ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let mut at = f.clone();
    at.balloon.film_mass_kg = named;
    assert!(scenario(at).is_ok(), "the named film mass {named} kg is refused");
}

#[test]
fn a_film_too_light_to_integrate_is_refused_before_the_flight() {
    // Item 14: 0.0063 and 0.07 kg passed validation and failed after seconds with "more than
    // 2000000 steps". The bound follows the flight's time limit; at it, the flight integrates.
    for m in [0.0063, 0.07, 0.5] {
        let mut g = baseline_file();
        g.balloon.film_mass_kg = m;
        let e = scenario(g).unwrap_err().to_string();
        assert!(e.contains("balloon.film_mass_kg") && e.contains("too light to integrate"), "{m}: {e}");
        assert!(e.contains("time_limit_s 172800"), "{e}");
    }
    let mut g = baseline_file();
    g.balloon.film_mass_kg = 0.07;
    let e = scenario(g.clone()).unwrap_err().to_string();
    let min_kg: f64 = e.split("at least ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    g.balloon.film_mass_kg = min_kg;
    let (_, s) = fly(&scenario(g.clone()).unwrap(), &Strategy::None {}).expect("the lightest film accepted flies");
    assert_eq!(s.outcome, FlightOutcome::Landed);
    // A shorter time limit admits a lighter film (half the limit, half the bound).
    g.balloon.film_mass_kg = 0.6 * min_kg;
    g.time_limit_s = 86_400.0;
    assert!(scenario(g).is_ok());
}

#[test]
fn a_balloon_that_vents_itself_to_zero_volume_ends_with_a_named_outcome() {
    // Issue 19 item 23 (reported against another flight-dynamics library's balloon model, whose
    // flight failed once the envelope emptied): the apex valve opened and never closed, on the
    // ground and at float, with 16 valves of 1 m. The helium, the volume and the drag area go to zero;
    // the flight must end with an outcome that says so, a finite summary and no error.
    use crate::control::strategy::{Trigger, ValveAction};
    for open in [Trigger::Time(0.0), Trigger::AfterFloat(60.0)] {
        let mut f = baseline_file();
        f.balloon.valves.count = 16;
        f.balloon.valves.diameter_m = 1.0;
        let strategy =
            Strategy::Timed { valve: vec![ValveAction { open, close: None, duration_s: Some(1e6) }], ballast: vec![] };
        let (_, s) = fly(&scenario(f).unwrap(), &strategy).unwrap_or_else(|e| panic!("{open:?}: {e}"));
        assert!(
            matches!(s.outcome, FlightOutcome::GasExhausted | FlightOutcome::Landed),
            "{open:?}: {:?} {}",
            s.outcome,
            s.message
        );
        // Opened on the ground it vents until the balloon sinks back (215 kg of 626); opened at float,
        // most of the helium goes out through the valve.
        let share = if matches!(open, Trigger::Time(_)) { 0.2 } else { 0.5 };
        assert!(s.helium_valved_kg > share * s.helium_initial_kg, "{open:?}: valved {} kg", s.helium_valved_kg);
        assert!(s.range_km.is_finite() && s.final_altitude_m.is_finite());
    }
}

/// The 1200 km flight of issue 19 item 1: launched at 179° W with a 30 m/s westward wind, it lands
/// near 165.7° E, across the antimeridian.
fn date_line_flight() -> (Scenario, crate::Flight) {
    let sc = scenario(with_wind(39.0, -179.0, -30.0, 0.0)).unwrap();
    let (flight, _) = fly(&sc, &Strategy::None {}).unwrap();
    (sc, flight)
}

#[test]
fn tracks_and_airspaces_across_the_date_line_are_cut_there() {
    use crate::output::maps::{cut_line, cut_ring};
    let (sc, flight) = date_line_flight();
    let series = [crate::output::Series {
        label: "west".into(),
        scenario: &sc,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    }];
    let end = flight.final_state.longitude_deg();
    assert!(end > 150.0 && end < 175.0, "lands at {end}° E");
    // RFC 7946 §3.1.9: a MultiLineString cut at ±180°, no segment longer than a few degrees.
    let doc: serde_json::Value = serde_json::from_str(&crate::output::maps::geojson(&series, None, None)).unwrap();
    let g = &doc["features"][0]["geometry"];
    assert_eq!(g["type"], "MultiLineString");
    let parts = g["coordinates"].as_array().unwrap();
    assert_eq!(parts.len(), 2);
    for part in parts {
        for w in part.as_array().unwrap().windows(2) {
            let d = (w[1][0].as_f64().unwrap() - w[0][0].as_f64().unwrap()).abs();
            assert!(d < 3.0, "a segment of {d}° of longitude");
        }
    }
    // The crossing: the first part ends at −180°, the second starts at +180°, at one latitude.
    let (a, b) = (parts[0].as_array().unwrap().last().unwrap(), &parts[1][0]);
    assert_eq!((a[0].as_f64(), b[0].as_f64()), (Some(-180.0), Some(180.0)));
    assert_eq!(a[1], b[1]);
    // The interpolated latitude: on a line between (−179.9, 1) and (179.9, 3) the crossing is midway.
    let cut = cut_line(&[[-179.9, 1.0], [179.9, 3.0]]);
    assert_eq!(cut, vec![vec![[-179.9, 1.0], [-180.0, 2.0]], vec![[180.0, 2.0], [179.9, 3.0]]]);
    // A 2°-wide polygon airspace at 179° E–179° W: two pieces of 1° each, not a 358° band.
    let ring = [(38.0, 179.0), (38.0, -179.0), (40.0, -179.0), (40.0, 179.0), (38.0, 179.0)];
    let pieces = cut_ring(&ring);
    assert_eq!(pieces.len(), 2);
    for p in &pieces {
        let (lo, hi) = p.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| (l.min(q[0]), h.max(q[0])));
        assert!((hi - lo - 1.0).abs() < 1e-9 && lo >= -180.0 && hi <= 180.0, "{p:?}");
    }
    let a =
        Airspace::new(&AirspaceFile::Polygon { vertices: ring.iter().map(|&(la, lo)| [la, lo]).collect() }).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&crate::output::maps::geojson(&series, Some(&a), None)).unwrap();
    let air = doc["features"].as_array().unwrap().iter().find(|f| f["properties"]["name"] == "airspace").unwrap();
    assert_eq!(air["geometry"]["type"], "MultiPolygon");
    // KML: the track as a MultiGeometry of two LineStrings, the airspace as two Polygons.
    let kml = crate::output::maps::kml("west", &series, Some(&a), None);
    assert!(kml.contains("<MultiGeometry><LineString>") && kml.contains("<MultiGeometry><Polygon>"));
    // The timed track: a gx:MultiTrack of two gx:Tracks, the crossing stamped in both.
    assert!(kml.contains("<gx:MultiTrack>") && kml.matches("<gx:Track>").count() == 2, "{}", &kml[..2000]);
    // A ring that does not cross stays one Polygon.
    assert_eq!(cut_ring(&[(0.0, 10.0), (0.0, 11.0), (1.0, 11.0), (0.0, 10.0)]).len(), 1);
}

#[test]
fn the_ground_track_plot_across_the_date_line_has_sane_axes() {
    let (sc, flight) = date_line_flight();
    let series = [crate::output::Series {
        label: "west".into(),
        scenario: &sc,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    }];
    let dir = std::env::temp_dir().join(format!("zpb-h19-track-{}", std::process::id()));
    crate::output::plots::flight_plots(&dir, &series, None).unwrap();
    let svg = std::fs::read_to_string(dir.join("ground_track.svg")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    // The tick labels, with their hemispheres (issue 24): latitudes within a few degrees of 39° N
    // (was an axis to 120° N), longitudes in the narrow band around 179° W on both sides of the
    // antimeridian (about 155° E … 175° W; a world-wide axis would label 0°, 90° E, 90° W).
    let labels: Vec<(f64, char)> = svg
        .split('>')
        .filter_map(|t| t.split('<').next())
        .filter_map(|t| {
            let (v, h) = t.trim().split_once('°')?;
            Some((v.parse::<f64>().ok()?, h.chars().next()?))
        })
        .collect();
    let of = |h: char| labels.iter().filter(move |l| l.1 == h).map(|l| l.0);
    assert!(of('N').count() >= 2 && of('E').count() + of('W').count() >= 2, "tick labels {labels:?}");
    assert!(of('N').all(|v| v > 20.0 && v < 60.0) && of('S').count() == 0, "latitudes {labels:?}");
    assert!(of('E').all(|v| v > 140.0) && of('W').all(|v| v > 165.0), "longitudes {labels:?}");
}
