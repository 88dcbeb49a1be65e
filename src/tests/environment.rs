//! Environment models against published reference values (tests/data/reference, copied from
//! shared/reference; each file's first line names its source) and analytic limits.

use crate::environment::atmosphere::{air_viscosity_pa_s, Ussa1976};
use crate::environment::earth::{self, Latitude};
use crate::environment::radiation;
use crate::environment::sun::{self, SunModel};
use crate::environment::time::UtcInstant;
use crate::environment::wind::{self, WindProfile, WindTable};

fn rows(name: &str) -> Vec<Vec<String>> {
    let path = format!("{}/tests/data/reference/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|c| c.trim().to_string()).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn ussa1976_matches_published_tables() {
    // Source: NOAA/NASA/USAF 1976 tables (reference/ussa1976.csv), 0–70 km.
    let atm = Ussa1976::default();
    let table = rows("ussa1976.csv");
    assert_eq!(table.len(), 12);
    for r in table {
        let z = num(&r[0]);
        let a = atm.at(z);
        assert!((a.temperature_k - num(&r[1])).abs() < 2e-3, "T at {z} m: {} vs {}", a.temperature_k, r[1]);
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(rel(a.pressure_pa, num(&r[2])) < 2e-5, "P at {z} m: {} vs {}", a.pressure_pa, r[2]);
        assert!(rel(a.density_kg_m3, num(&r[3])) < 2e-5, "rho at {z} m: {} vs {}", a.density_kg_m3, r[3]);
        assert!(rel(Ussa1976::gravity_m_s2(z), num(&r[4])) < 1e-6, "g at {z} m");
        if let Some(mu) = r.get(5).filter(|s| !s.is_empty()) {
            assert!(rel(air_viscosity_pa_s(a.temperature_k), num(mu)) < 1e-4, "mu at {z} m");
        }
    }
}

/// USSA-1976 in its top layer (71–86 km geometric, lapse rate −2 K/km'), which the reference table
/// above (0–70 km) does not reach: U.S. Standard Atmosphere 1976, Table I (NOAA-S/T 76-1562), as
/// reproduced by the independent `ussa1976` Python implementation (version 0.3.4, `ussa1976.compute`)
/// to seven digits. Temperatures only up to 80 km, where the standard's kinetic and molecular-scale
/// temperatures are still equal (M/M0 = 1); above it pressure and density, which both forms share.
#[test]
fn ussa1976_top_layer_matches_the_published_table() {
    let atm = Ussa1976::default();
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    for (z, t, p, rho) in [
        (75_000.0, Some(208.3991), 2.388_121, 3.992_074e-5),
        (80_000.0, Some(198.6386), 1.052_463, 1.845_786e-5),
        (84_000.0, None, 0.531_039_3, 9.693_778e-6),
        (86_000.0, None, 0.373_376_4, 6.957_754e-6),
    ] {
        let a = atm.at(z);
        if let Some(t) = t {
            assert!((a.temperature_k - t).abs() < 2e-3, "T at {z} m: {} vs {t}", a.temperature_k);
        }
        assert!(rel(a.pressure_pa, p) < 2e-5, "P at {z} m: {} vs {p}", a.pressure_pa);
        assert!(rel(a.density_kg_m3, rho) < 2e-5, "rho at {z} m: {} vs {rho}", a.density_kg_m3);
    }
}

/// The standard atmosphere's temperature offset survives being written back as a scenario file
/// (`Scenario::to_file`, which writes a Monte Carlo draw or a `zpb track` fit as a scenario that
/// replays): the offset given, 7.5 K, is the one written (the embedded default has none).
#[test]
fn temperature_offset_is_written_back_into_the_scenario_file() {
    use crate::config::scenario_file::AtmosphereFile;
    let mut f = crate::Scenario::embedded_default().to_file();
    f.atmosphere = AtmosphereFile::Ussa1976 { temperature_offset_k: 7.5 };
    let sc = crate::tests::scenario_from_file("<temperature offset test>", f).unwrap();
    match sc.to_file().atmosphere {
        AtmosphereFile::Ussa1976 { temperature_offset_k } => assert_eq!(temperature_offset_k, 7.5),
        other => panic!("written back as {other:?}"),
    }
}

#[test]
fn ussa1976_pressure_gradient_is_hydrostatic() {
    // Finite difference of P(z) against the reported dP/dz.
    let atm = Ussa1976::default();
    for z in [500.0, 10_999.0, 15_000.0, 25_000.0, 40_000.0, 60_000.0, 80_000.0] {
        let dz = 0.5;
        let fd = (atm.at(z + dz).pressure_pa - atm.at(z - dz).pressure_pa) / (2.0 * dz);
        let an = atm.at(z).pressure_gradient_pa_m;
        assert!(((fd - an) / an).abs() < 1e-6, "dP/dz at {z}: fd {fd} vs {an}");
    }
}

#[test]
fn tabulated_pressure_equals_the_layer_formulas() {
    // The P table (50 m' Hermite) against the standard's layer formulas evaluated directly, off
    // the grid, from the floor to the ceiling, for a cold, standard and warm column; its stated bound
    // is ~6e-11 relative at the coldest.
    for offset in [-50.0, 0.0, 30.0] {
        let atm = Ussa1976::with_offset(offset);
        let mut worst: f64 = 0.0;
        let mut z = -5_000.0;
        while z <= 86_000.0 {
            let (t, p) = atm.direct(Ussa1976::geopotential_m(z));
            worst = worst.max((atm.at(z).pressure_pa / p - 1.0).abs());
            // T is linear within each interval (no interval straddles a layer base).
            assert!((atm.at(z).temperature_k - t).abs() < 1e-9, "T at {z} m, offset {offset} K");
            z += 37.3;
        }
        assert!(worst < 1e-10, "offset {offset} K: worst relative pressure error {worst}");
    }
}

#[test]
fn temperature_offset_keeps_sea_level_pressure_and_shifts_temperature() {
    let warm = Ussa1976::with_offset(10.0);
    let std = Ussa1976::default();
    assert!((warm.at(0.0).pressure_pa - 101_325.0).abs() < 1e-9);
    assert!((warm.at(15_000.0).temperature_k - std.at(15_000.0).temperature_k - 10.0).abs() < 1e-9);
    // A warmer column is less dense aloft at the same pressure scale height ratio: pressure aloft is higher.
    assert!(warm.at(20_000.0).pressure_pa > std.at(20_000.0).pressure_pa);
}

#[test]
fn wgs84_gravity_matches_tr8350() {
    // Source: NIMA TR8350.2 eq 4-1 and 4-3 values (reference/wgs84_gravity.csv).
    let heights = [0.0, 10_000.0, 20_000.0, 30_000.0, 40_000.0];
    for r in rows("wgs84_gravity.csv") {
        let lat = num(&r[0]).to_radians();
        for (k, h) in heights.iter().enumerate() {
            let g = earth::gravity_m_s2(lat, *h);
            assert!((g - num(&r[k + 1])).abs() < 2e-8, "g({}, {h}) = {g} vs {}", r[0], r[k + 1]);
        }
    }
}

#[test]
fn wgs84_radii_match_reference() {
    for r in rows("wgs84_radii.csv") {
        let lat = num(&r[0]).to_radians();
        assert!((earth::normal_radius_m(lat) - num(&r[1])).abs() < 1e-3);
        assert!((earth::meridian_radius_m(lat) - num(&r[2])).abs() < 1e-3);
    }
}

#[test]
fn geodesic_matches_published_value() {
    // GeographicLib documentation example (Karney 2013): Wellington (41.32 S, 174.81 E) to Salamanca
    // (40.96 N, 5.50 W) is 19 959 679.267 m on WGS-84 with initial azimuth 161.068°.
    let (s, az) = earth::geodesic_inverse(-41.32, 174.81, 40.96, -5.50);
    assert!((s - 19_959_679.267).abs() < 0.01, "s = {s}");
    assert!((az - 161.067_67).abs() < 1e-4, "az = {az}");
}

#[test]
fn noaa_sun_matches_nrel_spa() {
    // Source: NREL SPA (reference/solar_positions.csv). Within 0.1° where the Sun stands over 10° from
    // the horizon and 0.4° otherwise (apparent elevations include refraction, which zpb leaves out).
    for r in rows("solar_positions.csv") {
        let t = UtcInstant::parse(&r[0]).unwrap();
        let p = SunModel::Noaa.position(t, num(&r[1]).to_radians(), num(&r[2]).to_radians());
        let el = p.elevation_rad().to_degrees();
        let want = num(&r[3]);
        let tol = if want.abs() > 10.0 { 0.1 } else { 0.4 };
        assert!((el - want).abs() < tol, "{}: elevation {el} vs {want}", r[0]);
        if want > 10.0 {
            let az = p.azimuth_rad().to_degrees();
            assert!((az - num(&r[4])).abs() < 0.3, "{}: azimuth {az} vs {}", r[0], r[4]);
        }
    }
}

#[test]
fn paper_sun_is_about_a_degree_off_in_october() {
    // docs/MODEL.md §2.3: the paper's declination is ~1° off on the NREL SPA example (17 Oct 2003), so its
    // elevation there differs from SPA's true elevation by a clearly visible but bounded amount.
    let r = &rows("solar_positions.csv")[0];
    let t = UtcInstant::parse(&r[0]).unwrap();
    let el = SunModel::Paper.position(t, num(&r[1]).to_radians(), num(&r[2]).to_radians()).elevation_rad().to_degrees();
    let err = (el - num(&r[3])).abs();
    assert!(err > 0.3 && err < 1.5, "paper model error {err}°");
}

#[test]
fn tabulated_sun_equals_direct_computation() {
    // The 10-minute ephemeris table against the direct NOAA and paper formulas, off-grid.
    let start = UtcInstant::parse("2019-08-08T16:00:00Z").unwrap();
    for model in [SunModel::Noaa, SunModel::Paper] {
        let eph = sun::SunEphemeris::new(model, start, 2.0 * 86_400.0);
        for k in 0..500 {
            let t = k as f64 * 347.3;
            let (p, irr) = eph.at(t, &Latitude::new(0.68), 1.83);
            let q = model.position(start.plus_seconds(t), 0.68, 1.83);
            assert!((p.elevation_rad() - q.elevation_rad()).abs().to_degrees() < 1e-5, "{model:?} at {t}");
            assert!((irr - sun::irradiance_w_m2(start.plus_seconds(t))).abs() < 1e-3);
        }
        // Beyond the table it computes directly.
        let (p, _) = eph.at(5.0 * 86_400.0, &Latitude::new(0.68), 1.83);
        assert_eq!(p, model.position(start.plus_seconds(5.0 * 86_400.0), 0.68, 1.83));
    }
}

#[test]
fn irradiance_peaks_near_perihelion() {
    // Extraterrestrial irradiance is highest in early January (perihelion) and lowest in early July,
    // a ±3.3 % swing around 1367 W/m² (Duffie & Beckman, Solar Engineering, eq 1.4.1).
    let jan = sun::irradiance_w_m2(UtcInstant::parse("2019-01-01T00:00Z").unwrap());
    let jul = sun::irradiance_w_m2(UtcInstant::parse("2019-07-03T00:00Z").unwrap());
    assert!((jan / 1367.0 - 1.033).abs() < 1e-3 && (jul / 1367.0 - 0.967).abs() < 1e-3);
}

#[test]
fn horizon_dip_at_float_is_four_and_a_half_degrees() {
    // docs/MODEL.md §2.3: 4.5° at 20 km; analytic acos(R/(R+z)).
    let dip = sun::horizon_dip_rad(20_000.0).to_degrees();
    assert!((dip - 4.54).abs() < 0.02, "dip {dip}");
    assert_eq!(sun::horizon_dip_rad(0.0), 0.0);
}

#[test]
fn air_mass_limits() {
    // Zenith: exactly one atmosphere at sea level; 30° elevation: plane-parallel 1/sin h = 2 within
    // 0.3 %; horizon: Kasten & Young (1989) give 38.09, an independent fit, within 1 %.
    assert!((radiation::air_mass(90.0, 1.0) - 1.0).abs() < 1e-12);
    assert!((radiation::air_mass(30.0, 1.0) - 2.0).abs() < 6e-3);
    assert!((radiation::air_mass(0.0, 1.0) / 38.09 - 1.0).abs() < 0.01);
    assert_eq!(radiation::air_mass(-3.0, 1.0), radiation::air_mass(0.0, 1.0));
    assert!((radiation::air_mass(90.0, 0.05) - 0.05).abs() < 1e-12);
}

#[test]
fn transmittances_and_view_factor_limits() {
    // No air: the beam is not attenuated.
    assert!((radiation::direct_transmittance(0.0) - 1.0).abs() < 1e-15);
    // A small sphere resting on an infinite plane sees it over half of its sky (analytic).
    assert!((radiation::earth_view_factor(0.0) - 0.5).abs() < 1e-12);
    let vf = radiation::earth_view_factor(20_000.0);
    assert!(vf < 0.5 && vf > 0.45);
    // Far away the Earth subtends a cone of half-angle asin(R/d): VF → (R/d)²/4 (analytic).
    let z = 1.0e9;
    let r = earth::MEAN_RADIUS_M / (earth::MEAN_RADIUS_M + z);
    assert!((radiation::earth_view_factor(z) / (r * r / 4.0) - 1.0).abs() < 1e-3);
}

#[test]
fn paper_wind_at_float_blows_west() {
    // docs/MODEL.md §9: at 20 km the printed fit blows about 6 m/s toward the west.
    let w = wind::paper_fit_exact(20_000.0);
    assert!(w.east_m_s < -4.0 && w.east_m_s > -8.0, "u(20 km) = {}", w.east_m_s);
    // Outside 0–32 km the end values are held.
    let fit = WindProfile::PaperFit(Default::default());
    assert_eq!(fit.at(40_000.0), fit.at(32_000.0));
    assert_eq!(fit.at(-100.0), fit.at(0.0));
}

#[test]
fn tabulated_paper_fit_equals_the_sum_of_sines() {
    // The 20 m Hermite table against eqs 31–32 evaluated term by term, on an off-grid sweep (its
    // bound: 3e-8 m/s).
    let fit = WindProfile::PaperFit(Default::default());
    let mut worst: f64 = 0.0;
    let mut z = -50.0;
    while z < 32_100.0 {
        let (a, b) = (fit.at(z), wind::paper_fit_exact(z));
        worst = worst.max((a.east_m_s - b.east_m_s).abs()).max((a.north_m_s - b.north_m_s).abs());
        z += 3.7;
    }
    assert!(worst < 1e-7, "worst table error {worst} m/s");
}

#[test]
fn wind_table_interpolates_a_linear_field_exactly() {
    // u = 2 + 0.001 z, v = −1 − 0.0005 z tabulated at uneven altitudes is reproduced exactly between rows.
    let f = |z: f64| [z, 2.0 + 0.001 * z, -1.0 - 0.0005 * z];
    let table = WindProfile::Table(WindTable::new(&[f(0.0), f(1500.0), f(7000.0), f(20_000.0)]));
    for z in [0.0, 700.0, 1500.0, 3333.0, 19_999.0] {
        let w = table.at(z);
        assert!((w.east_m_s - f(z)[1]).abs() < 1e-12 && (w.north_m_s - f(z)[2]).abs() < 1e-12);
    }
    assert_eq!(table.at(30_000.0).east_m_s, f(20_000.0)[1]);
}

#[test]
fn great_circle_bounds_the_geodesic_and_the_bounded_minimum_is_exact() {
    // Karney's WGS-84 geodesic against the mean-radius great circle over a deterministic spread of
    // pairs (all latitudes, both hemispheres, 1–3000 km apart): the relative difference must stay
    // within the tolerance the airspace bounds rely on (the ellipsoid's flattening makes it ≤ 0.56 %).
    let mut worst: f64 = 0.0;
    for i in 0..400 {
        let lat1 = -84.0 + (i as f64 * 37.7) % 168.0;
        let lon1 = -180.0 + (i as f64 * 91.3) % 360.0;
        let (dlat, dlon) = (((i * 7) % 23) as f64 - 11.0, ((i * 11) % 31) as f64 - 15.0);
        let (lat2, lon2) = ((lat1 + dlat).clamp(-85.0, 85.0), lon1 + dlon);
        let g = earth::geodesic_inverse(lat1, lon1, lat2, lon2).0;
        let s = earth::haversine_m(lat1.to_radians(), lon1.to_radians(), lat2.to_radians(), lon2.to_radians());
        if g > 1000.0 {
            worst = worst.max((s / g - 1.0).abs());
        }
    }
    assert!(worst < 0.0057, "worst sphere/ellipsoid difference {worst}");
    const { assert!(0.0057 < earth::SPHERE_DISTANCE_TOLERANCE) };
    // The bounded minimum equals the brute-force minimum of geodesic clearances, on a track that
    // leaves a 150 km circle north-east and comes back (points with north and east offsets).
    let a = crate::environment::airspace::Airspace::new(&crate::environment::airspace::AirspaceFile::Circle {
        center_lat_deg: 39.0,
        center_lon_deg: 105.0,
        radius_km: 150.0,
    })
    .unwrap();
    let track: Vec<(f64, f64)> =
        (0..2000).map(|k| (39.0 + 1.5 * (k as f64 / 700.0).sin(), 105.0 + 1.9 * (k as f64 / 900.0).sin())).collect();
    let brute = track.iter().map(|&(la, lo)| a.clearance_km(la, lo)).fold(f64::INFINITY, f64::min);
    assert_eq!(a.min_clearance_km(&track), brute);
    assert!(brute < 0.0, "the test track leaves the circle ({brute} km)");
}

/// The 2001 equinoxes and solstices (U.S. Naval Observatory, "Earth's Seasons": 20 Mar 13:31, 21 Jun
/// 07:38, 22 Sep 23:04, 21 Dec 19:21 UT): the Sun's declination is 0 at an equinox and ±ε at a
/// solstice, with the obliquity of the ecliptic ε = 23.4393° in 2001 (IAU 1980: 23°26′21.448″ at J2000,
/// −46.8″ per century).
const SEASONS_2001: [(&str, f64); 4] = [
    ("2001-03-20T13:31:00Z", 0.0),
    ("2001-06-21T07:38:00Z", 23.4393),
    ("2001-09-22T23:04:00Z", 0.0),
    ("2001-12-21T19:21:00Z", -23.4393),
];

/// The equation of time (apparent minus mean solar time, minutes) in 2001 at 12:00 UT: its extremes,
/// −14 min 20 s near 12 February and +16 min 24 s near 4 November (Royal Greenwich Observatory
/// information sheet, as tabulated by geoastro.de for 2001), and its zeros near 15 April, 14 June,
/// 1 September and 25 December (Oxford Dictionary of Astronomy, "equation of time").
const EQUATION_OF_TIME_2001: [(&str, f64); 6] = [
    ("2001-02-12T12:00:00Z", -14.0 - 20.0 / 60.0),
    ("2001-04-15T12:00:00Z", 0.0),
    ("2001-06-14T12:00:00Z", 0.0),
    ("2001-09-01T12:00:00Z", 0.0),
    ("2001-11-04T12:00:00Z", 16.0 + 24.0 / 60.0),
    ("2001-12-25T12:00:00Z", 0.0),
];

#[test]
fn noaa_declination_and_equation_of_time_match_the_almanac() {
    // The NOAA algorithm is good to ~0.01° in declination (docs/MODEL.md §2.3) and to a few seconds in
    // the equation of time; the zero dates are given to the day, over which the equation of time moves by
    // up to 0.3 min.
    for (utc, want_deg) in SEASONS_2001 {
        let (decl, _) = SunModel::Noaa.time_terms(UtcInstant::parse(utc).unwrap());
        let got = decl.to_degrees();
        assert!((got - want_deg).abs() < 0.01, "{utc}: NOAA declination {got}° vs {want_deg}°");
    }
    for (utc, want_min) in EQUATION_OF_TIME_2001 {
        let (_, eot) = SunModel::Noaa.time_terms(UtcInstant::parse(utc).unwrap());
        let tol = if want_min == 0.0 { 0.35 } else { 0.1 };
        assert!((eot - want_min).abs() < tol, "{utc}: NOAA equation of time {eot} min vs {want_min} min");
    }
}

#[test]
fn paper_declination_and_time_difference_match_the_almanac() {
    // The paper's eqs 9, 12–13 (Cooper's declination and its ΔTH) against the same almanac values: at
    // the solstices Cooper's 23.45° amplitude is within 0.02° of ε, at the equinoxes it is up to 1° off
    // (docs/MODEL.md §2.3); ΔTH follows the equation of time within 0.5 min at its extremes and 1 min at
    // its zeros.
    for (utc, want_deg) in SEASONS_2001 {
        let (decl, _) = SunModel::Paper.time_terms(UtcInstant::parse(utc).unwrap());
        let got = decl.to_degrees();
        let tol = if want_deg == 0.0 { 1.1 } else { 0.02 };
        assert!((got - want_deg).abs() < tol, "{utc}: paper declination {got}° vs {want_deg}°");
    }
    for (utc, want_min) in EQUATION_OF_TIME_2001 {
        let (_, dth) = SunModel::Paper.time_terms(UtcInstant::parse(utc).unwrap());
        let tol = if want_min == 0.0 { 1.0 } else { 0.5 };
        assert!((dth - want_min).abs() < tol, "{utc}: paper ΔTH {dth} min vs {want_min} min");
    }
}

/// The lead-time wind error's standard deviation (`dispersions.wind: lead_time`, docs/scenario.md):
/// linear between the user's rows, the first row's value before it and the last row's after it.
/// Expected values by hand from the rows below.
#[test]
fn lead_time_wind_error_sd_interpolates_between_rows_and_holds_the_ends() {
    use crate::environment::ambient::LeadTimeWindError;
    let e = LeadTimeWindError {
        run_unix_s: 0.0,
        sd_by_lead: vec![(0.0, 1.0), (21_600.0, 2.5), (86_400.0, 4.0)],
        band_m: 1000.0,
        bands: vec![(0.0, 0.0)],
    };
    for (lead_s, sd) in [
        (-3600.0, 1.0),
        (0.0, 1.0),
        (10_800.0, 1.75),            // half-way between 1.0 and 2.5
        (21_600.0, 2.5),             // on a row
        (54_000.0, 2.5 + 0.5 * 1.5), // half-way between 2.5 and 4.0
        (1.0e6, 4.0),                // after the last row: held
    ] {
        assert!((e.sd_m_s(lead_s) - sd).abs() < 1e-12, "lead {lead_s} s: {} m/s, expected {sd}", e.sd_m_s(lead_s));
    }
}

/// The observed-wind correction of `zpb track` (docs/telemetry.md): per band the observed (east,
/// north) weighted exp(−|t − t_obs| / memory), the background (the forecast's own error) with the
/// complementary weight; a band not observed gives the background; above the top band the top
/// band's holds, below the ground the lowest's. Values by hand, with north and east of opposite
/// signs so that a swapped component shows.
#[test]
fn wind_correction_fades_observed_winds_into_the_background_by_band() {
    use crate::environment::ambient::WindCorrection;
    let w1 = (-1.0f64).exp(); // |Δt| = memory
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
    let mut c = WindCorrection {
        band_m: 1000.0,
        bands: vec![Some((2.0, -1.0, 100.0)), None, Some((-3.0, 4.0, 500.0))],
        memory_s: 1000.0,
        background: Vec::new(),
    };
    for (z, t, want) in [
        (500.0, 100.0, (2.0, -1.0)),      // at the observation: all of it
        (500.0, 1100.0, (2.0 * w1, -w1)), // one memory later
        (500.0, -900.0, (2.0 * w1, -w1)), // one memory earlier: the same weight
        (-10.0, 100.0, (2.0, -1.0)),      // below the ground: the lowest band
        (1500.0, 100.0, (0.0, 0.0)),      // not observed, no background: the forecast
        (2500.0, 500.0, (-3.0, 4.0)),     // the top band
        (10_000.0, 500.0, (-3.0, 4.0)),   // above it: held
    ] {
        assert!(close(c.at(z, t), want), "at {z} m, {t} s: {:?}, expected {want:?}", c.at(z, t));
    }
    // With a background shorter than the bands (its last row applies above it).
    c.background = vec![(0.5, 0.25), (1.0, -2.0)];
    for (z, t, want) in [
        (500.0, 1100.0, (2.0 * w1 + (1.0 - w1) * 0.5, -w1 + (1.0 - w1) * 0.25)),
        (1500.0, 100.0, (1.0, -2.0)),
        (2500.0, 1500.0, (-3.0 * w1 + (1.0 - w1) * 1.0, 4.0 * w1 + (1.0 - w1) * -2.0)),
    ] {
        assert!(close(c.at(z, t), want), "at {z} m, {t} s: {:?}, expected {want:?}", c.at(z, t));
    }
}

/// Longitudes brought into [−180, 180) and longitude differences, by hand: a longitude already in
/// the range is returned unchanged (bit for bit: 0.1 + 540 − 540 is not 0.1 in floating point), one
/// outside it is moved by whole turns, and the range is closed at −180 and open at +180.
#[test]
fn longitudes_are_normalised_by_whole_turns() {
    for lon in [0.1, -179.9, 179.9, -180.0, 45.123_456_789] {
        assert_eq!(earth::normalize_lon_deg(lon).to_bits(), lon.to_bits(), "{lon}° is already in range");
    }
    for (lon, want) in
        [(180.0, -180.0), (190.0, -170.0), (-190.0, 170.0), (550.0, -170.0), (-540.0, -180.0), (725.0, 5.0)]
    {
        let got = earth::normalize_lon_deg(lon);
        assert!((got - want).abs() < 1e-12, "normalize({lon}°) = {got}°, expected {want}°");
    }
    // lon − from, the short way round: east of `from` positive, west negative, across the antimeridian.
    for (lon, from, want) in [
        (10.0, 350.0, 20.0),
        (350.0, 10.0, -20.0),
        (-170.0, 170.0, 20.0),
        (170.0, -170.0, -20.0),
        (30.0, 10.0, 20.0),
        (10.0, 30.0, -20.0),
    ] {
        let got = earth::lon_difference_deg(lon, from);
        assert!((got - want).abs() < 1e-12, "{lon}° − {from}° = {got}°, expected {want}°");
    }
}

/// Great-circle distances on the mean sphere against the spherical law of cosines, cos c = sin φ₁ sin
/// φ₂ + cos φ₁ cos φ₂ cos Δλ, evaluated by hand: (0°, 0°) to (60° N, 90° E): cos c = 0, a quarter
/// circle, πR/2 = 10 007 543.398 m; (30° N, 0°) to (30° N, 90° E): cos c = ¼, c = acos ¼ =
/// 1.318 116 071 7 rad, 8 397 717.49 m; (30° S, 10° E) to (45° N, 20° W): cos c = −√2/4 + (¾)(√2/2) =
/// √2/8, c = 1.393 085 7 rad, 8 875 349.16 m (R = 6 371 000 m).
#[test]
fn haversine_matches_the_spherical_law_of_cosines() {
    let d = |la1: f64, lo1: f64, la2: f64, lo2: f64| {
        earth::haversine_m(la1.to_radians(), lo1.to_radians(), la2.to_radians(), lo2.to_radians())
    };
    let quarter = std::f64::consts::FRAC_PI_2 * earth::MEAN_RADIUS_M;
    for (got, want) in [
        (d(0.0, 0.0, 60.0, 90.0), quarter),
        (d(60.0, 90.0, 0.0, 0.0), quarter),
        (d(30.0, 0.0, 30.0, 90.0), 8_397_717.49),
        (d(-30.0, 10.0, 45.0, -20.0), 8_875_349.16),
        (d(45.0, -20.0, -30.0, 10.0), 8_875_349.16),
        (d(12.0, 34.0, 12.0, 34.0), 0.0),
    ] {
        assert!((got - want).abs() < 0.01, "{got} m, expected {want} m");
    }
}

/// The unit vector through a point of the sphere, (cos φ cos λ, cos φ sin λ, sin φ), at points where
/// it is known by hand: the equator at 0° and 90° E, the north pole, and (30° N, 60° E) = (√3/4, ¾, ½).
#[test]
fn unit_vector_points_through_the_point() {
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    for (lat, lon, want) in [
        (0.0, 0.0, [1.0, 0.0, 0.0]),
        (0.0, 90.0, [0.0, 1.0, 0.0]),
        (0.0, -90.0, [0.0, -1.0, 0.0]),
        (90.0, 0.0, [0.0, 0.0, 1.0]),
        (30.0, 60.0, [3f64.sqrt() / 4.0, 0.75, 0.5]),
        (-30.0, 60.0, [3f64.sqrt() / 4.0, 0.75, -0.5]),
    ] {
        let v = earth::unit_vector(f64::to_radians(lat), f64::to_radians(lon));
        assert!(close(v, want), "({lat}°, {lon}°): {v:?}, expected {want:?}");
    }
}

/// A wind perturbation gives back the parts it was built with (a Monte Carlo run's replay file is
/// written from them, `config::scenario::Scenario::to_file`): scale, rotation in degrees, band height
/// and the per-band pairs in order, none of them 0 or ±1 so that a constant cannot pass.
#[test]
fn wind_perturbation_gives_back_the_parts_it_was_built_with() {
    let p = crate::environment::WindPerturbation::new(1.3, -20.0, 1500.0, vec![(0.9, 5.0), (1.1, -7.5)]);
    assert_eq!(p.speed_scale(), 1.3);
    assert_eq!(p.rotation_deg(), -20.0);
    assert_eq!(p.band_m(), 1500.0);
    assert_eq!(p.bands_deg().collect::<Vec<_>>(), [(0.9, 5.0), (1.1, -7.5)]);
}
