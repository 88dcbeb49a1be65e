//! results/validation/bexus32/track's input: the real BEXUS 32 trace converted to telemetry and cut.
//! Expected values are read by hand from `data/flights/bexus32/gps-10s.csv` (rows 2, 635, 814 and
//! 995 of the file: its first row, the first row after the 06:08 UTC launch, the rows at 06:37:50 and
//! 07:08 UTC) and
//! the 24 m geoid of its README.

use crate::environment::time::UtcInstant;
use crate::reproduce::bexus32_track::{cut, real_telemetry, telemetry_csv, TELEMETRY_HEADER};
use crate::reproduce::validation::TRACE_CSV;

#[test]
fn the_conversion_reads_the_real_trace_and_takes_the_geoid_off_the_height() {
    let csv = telemetry_csv(TRACE_CSV, 24.0).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(TELEMETRY_HEADER));
    // Row 2 of the file: 2023-09-24T04:21:27.7Z,67.889017,21.082750,373.5,6.
    assert_eq!(lines.next(), Some("2023-09-24T04:21:27.7Z,67.889017,21.082750,349.500"));
    let t = real_telemetry().unwrap();
    // 1640 lines in the file (wc -l), one of them the header; none rejected.
    assert_eq!(t.points().len(), 1639);
    assert!(t.rejected().is_empty());
    let p = t.points()[0];
    assert_eq!(p.time, UtcInstant::parse("2023-09-24T04:21:27.7Z").unwrap());
    assert_eq!((p.latitude_deg, p.longitude_deg), (67.889017, 21.082750));
    assert!((p.altitude_m - 349.5).abs() < 1e-9, "{}", p.altitude_m);
}

#[test]
fn a_cut_holds_the_telemetry_from_the_launch_to_its_time() {
    let t = real_telemetry().unwrap();
    let c = cut(&t, 3600.0);
    // Rows 635 (06:08:00.1Z, the first after the launch) to 995 (07:08:00.0Z, height 19651.0 m).
    assert_eq!(c.points().len(), 995 - 635 + 1);
    let (first, last) = (c.points()[0], *c.points().last().unwrap());
    assert_eq!(first.time, UtcInstant::parse("2023-09-24T06:08:00.1Z").unwrap());
    assert_eq!(last.time, UtcInstant::parse("2023-09-24T07:08:00.0Z").unwrap());
    assert!((last.altitude_m - 19627.0).abs() < 1e-9, "{}", last.altitude_m);
    // 30 min: the row at 06:38:00.1Z (row 815) is 0.1 s past the cut and is left out; row 814 ends it.
    let c = cut(&t, 1800.0);
    assert_eq!(c.points().len(), 814 - 635 + 1);
    assert_eq!(c.points().last().unwrap().time, UtcInstant::parse("2023-09-24T06:37:50.1Z").unwrap());
}

/// The fit's optimum flies no worse than the unfitted model: the altitude RMS after the fit is at
/// most the prior's on the real trace's first 30 min (the identity x = 0 is a candidate of the fit,
/// and a held parameter is held in the flown model as in the fitted one). Before the refit with the
/// drag held at its prior, this cut gave 40 m before and 158 m after the fit.
#[test]
fn the_fit_on_the_real_trace_flies_no_worse_than_the_prior() {
    use crate::analysis::track::{track, TrackOptions};
    use crate::control::strategy::Strategy;
    let scenario = crate::reproduce::validation::scenario().unwrap();
    let tel = cut(&real_telemetry().unwrap(), 1800.0);
    let options = TrackOptions { runs: 0, ..TrackOptions::default() };
    let fit = track(&scenario, &Strategy::None {}, &tel, &options).unwrap().report.fit;
    assert!(
        fit.altitude_rms_m <= fit.altitude_rms_prior_m,
        "altitude RMS {} m after the fit, {} m before",
        fit.altitude_rms_m,
        fit.altitude_rms_prior_m
    );
}
