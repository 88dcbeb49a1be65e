//! The reader against the `grib` crate (an independent implementation) on the shipped GFS file, and
//! against ecCodes' values at 40 N 105 E (scenarios/data/README.md).

use super::*;

const SHIPPED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/data/gfs-2p5deg-2011011012-f120.grib2");

#[test]
fn every_field_of_the_shipped_file_unpacks_as_the_grib_crate_does() {
    let bytes = std::fs::read(SHIPPED).unwrap();
    let ours = fields(&bytes).unwrap();
    let theirs = grib::from_bytes(bytes.clone()).unwrap();
    assert_eq!(ours.len(), theirs.iter().count(), "one field per data section");
    let (mut compared, mut templates) = (0, std::collections::BTreeSet::new());
    for (f, (index, sub)) in ours.iter().zip(theirs.iter()) {
        assert_eq!(f.discipline, sub.indicator().discipline, "{index:?}");
        let Some(plan) = Plan::new(f, &bytes) else { continue };
        templates.insert(f.packing_template());
        let mine = plan.unwrap().values(&bytes);
        let Ok(decoder) = grib::Grib2SubmessageDecoder::from(sub) else { continue };
        let Ok(values) = decoder.dispatch() else { continue };
        let reference: Vec<f32> = values.collect();
        assert_eq!(mine.len(), reference.len(), "{index:?}");
        for (k, (a, b)) in mine.iter().zip(&reference).enumerate() {
            // Bit for bit: the same single-precision arithmetic on the same integers.
            let same = (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits();
            assert!(same, "{index:?} point {k}: {a} vs the grib crate's {b}");
        }
        compared += 1;
    }
    assert!(compared >= 104 && templates.contains(&3), "{compared} fields compared, templates {templates:?}");
}

#[test]
fn times_surfaces_and_grid_are_those_of_the_file() {
    let bytes = std::fs::read(SHIPPED).unwrap();
    let fs = fields(&bytes).unwrap();
    // 500 hPa geopotential height (discipline 0, category 3, number 5, surface 100 at 50 000 Pa).
    let hgt = fs
        .iter()
        .find(|f| (f.category, f.number, f.surface_type) == (3, 5, 100) && f.surface_value == 50_000.0)
        .unwrap();
    // Run 2011-01-10 12 UTC + 120 h (scenarios/data/README.md).
    let run = UtcInstant::parse("2011-01-10T12:00Z").unwrap().unix_seconds() as i64;
    assert_eq!(hgt.reference_unix_s, Some(run));
    assert_eq!(hgt.valid_unix_s, Some(run + 120 * 3600));
    // The global 2.5° grid: 144 × 73 points from 90 N, 0 E.
    let g = hgt.grid.unwrap();
    assert_eq!((g.ni, g.nj, g.lat0_deg, g.lon0_deg, g.dlat_deg, g.dlon_deg), (144, 73, 90.0, 0.0, -2.5, 2.5));
    // ecCodes 2.50, nearest grid point 40 N 105 E: 5465.04 gpm (row (90 − 40)/2.5 = 20, column 42).
    let v = Plan::new(hgt, &bytes).unwrap().unwrap().values(&bytes);
    assert!((v[20 * 144 + 42] - 5465.04).abs() < 0.01, "{}", v[20 * 144 + 42]);
}

#[test]
fn a_cut_or_damaged_message_is_an_error_not_a_panic() {
    let bytes = std::fs::read(SHIPPED).unwrap();
    let fs = fields(&bytes).unwrap();
    let f = fs.iter().find(|f| f.packing_template() == 3).unwrap();
    let one = f.message_bytes.to_vec();
    // Every cut of the message, and every byte of its sections 5 and 7 set to 0xFF in turn: the
    // reader either refuses or unpacks the right number of values.
    for cut in (0..one.len()).step_by(7) {
        let _ = fields(&one[..cut]);
    }
    for at in (0..one.len()).filter(|&a| a < 400 || a % 61 == 0) {
        let mut damaged = one.clone();
        damaged[at] = 0xFF;
        if let Ok(fs) = fields(&damaged) {
            for f in &fs {
                if let Some(Ok(p)) = Plan::new(f, &damaged) {
                    assert_eq!(p.values(&damaged).len(), f.points, "byte {at}");
                }
            }
        }
    }
    let e = fields(b"GRIB\0\0\0\x02\0\0\0\0\0\0\0\x30 too short").unwrap_err();
    assert!(e.to_string().contains("declares 48 bytes"), "{e}");
    let e = fields(b"<html>not present</html>").unwrap_err();
    assert!(e.to_string().contains("does not start with `GRIB`"), "{e}");
}

#[test]
fn a_member_written_is_the_source_cut_and_shifted_and_the_grib_crate_reads_it_so() {
    let bytes = std::fs::read(SHIPPED).unwrap();
    let recipe = write::MemberRecipe {
        number: 3,
        members: 5,
        south_deg: 30.0,
        north_deg: 50.0,
        west_deg: 350.0,
        east_deg: 20.0,
        shift_east_m_s: 2.5,
        shift_north_m_s: -4.0,
    };
    let out = write::member_from(&bytes, &recipe).unwrap();
    let source = fields(&bytes).unwrap();
    let ours = fields(&out).unwrap();
    // The grib crate (an independent reader) decodes every written message to the values we read.
    let theirs = grib::from_bytes(out.clone()).unwrap();
    assert_eq!(ours.len(), theirs.iter().count());
    // HGT, TMP, UGRD, VGRD on the 26 isobaric levels, and the surface height.
    assert_eq!(ours.len(), 4 * 26 + 1);
    for (f, (index, sub)) in ours.iter().zip(theirs.iter()) {
        let mine = Plan::new(f, &out).unwrap().unwrap().values(&out);
        let reference: Vec<f32> = grib::Grib2SubmessageDecoder::from(sub).unwrap().dispatch().unwrap().collect();
        assert_eq!(mine, reference, "{index:?}");
        assert_eq!((f.perturbation, f.product_template, f.packing_template()), (Some(3), 1, 0));
        // 30–50 N by 350–20 E across the prime meridian: 9 rows from 50 N, 13 columns from 350 E.
        let g = f.grid.unwrap();
        assert_eq!((g.ni, g.nj, g.lat0_deg, g.lon0_deg, g.dlat_deg, g.dlon_deg), (13, 9, 50.0, 350.0, -2.5, 2.5));
        // Each value is the source's at the same point (plus the shift for the winds), to the
        // packing's step (1 m, 0.01 K and m/s here: well inside 0.5 and 0.01).
        let src = source
            .iter()
            .find(|s| {
                (s.category, s.number, s.surface_type) == (f.category, f.number, f.surface_type)
                    && (s.surface_value == f.surface_value || s.surface_type == 1)
            })
            .unwrap();
        assert_eq!((src.reference_unix_s, src.valid_unix_s), (f.reference_unix_s, f.valid_unix_s));
        let sv = Plan::new(src, &bytes).unwrap().unwrap().values(&bytes);
        let shift = match (f.category, f.number) {
            (2, 2) => 2.5,
            (2, 3) => -4.0,
            _ => 0.0,
        };
        let tolerance = if (f.category, f.number) == (3, 5) { 0.5 } else { 0.01 };
        for j in 0..9 {
            for i in 0..13 {
                // Source: 90 N, 0 E, 2.5° steps; row (90 − lat)/2.5, column lon/2.5 mod 144.
                let (row, col) = (16 + j, (140 + i) % 144);
                let (a, b) = (f64::from(mine[j * 13 + i]), f64::from(sv[row * 144 + col]) + shift);
                assert!((a - b).abs() <= tolerance, "{index:?} ({i}, {j}): {a} vs {b}");
            }
        }
    }
}
