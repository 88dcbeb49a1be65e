//! Terrain from SRTM `.hgt` tiles: the reader on tiles built with known values (analytic bilinear
//! checks, voids, tile edges, the south-west-corner naming, 1″/3″/30″ sizes), real GLOBE elevations
//! against published heights, and touchdown on the terrain in whole flights.

use crate::config::scenario_file::TerrainFile;
use crate::environment::ground::GroundSource;
use crate::environment::terrain::{tile_name, Dem, DemError, DemMiss, OutsideDem, RasterError, VOID};
use crate::error::InputError;
use crate::sim::SimError;
use crate::{fly, FlightOutcome, Scenario, Strategy, WarningCode, ZpbError};
use std::path::{Path, PathBuf};

/// A scratch folder under the system's temporary folder, removed when dropped (a passing test
/// leaves nothing behind).
#[derive(Debug)]
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("zpb-terrain-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// Writes tile (lat, lon) with n samples per side; `z(row, col)` gives each height (row 0 = north).
fn write_tile(dir: &Path, lat: i32, lon: i32, n: usize, z: impl Fn(usize, usize) -> i16) {
    let mut bytes = Vec::with_capacity(2 * n * n);
    for i in 0..n {
        for j in 0..n {
            bytes.extend_from_slice(&z(i, j).to_be_bytes());
        }
    }
    std::fs::write(dir.join(format!("{}.hgt", tile_name(lat, lon))), bytes).unwrap();
}

/// A plane sampled on every tile's nodes: h = a k + b m + c for the node k steps north of
/// `lat_ref` and m steps east of `lon_ref` (1/`per_deg` degree a step), with `[a, b, c]` chosen so
/// that every height lies in the DEM range [−500, 9000] m. Bilinear interpolation of a plane is the
/// plane itself, so between nodes the expected value is a per_deg (lat − lat_ref) +
/// b per_deg (lon − lon_ref) + c exactly; a ≠ b, so swapped axes would show.
fn plane_tile(dir: &Path, lat: i32, lon: i32, n: usize, lat_ref: i32, lon_ref: i32, [a, b, c]: [i64; 3]) {
    let per = (n - 1) as i64;
    write_tile(dir, lat, lon, n, |i, j| {
        let k = (lat + 1 - lat_ref) as i64 * per - i as i64;
        let m = (lon - lon_ref) as i64 * per + j as i64;
        (a * k + b * m + c) as i16
    });
}

fn plane(lat: f64, lon: f64, per_deg: f64, lat_ref: f64, lon_ref: f64, [a, b, c]: [i64; 3]) -> f64 {
    a as f64 * per_deg * (lat - lat_ref) + b as f64 * per_deg * (lon - lon_ref) + c as f64
}

/// 2 k + m − 500 over four 3″ tiles (k, m ≤ 2400): −500 … 6700 m.
const PLANE3: [i64; 3] = [2, 1, -500];
/// k − m + 3100 over one 1″ tile (k, m ≤ 3600): −500 … 6700 m (swapped axes flip its slope).
const ONE_ARCSEC: [i64; 3] = [1, -1, 3100];

#[test]
fn bilinear_is_exact_on_a_plane_across_tile_edges_3_arcsec() {
    // Four 3″ tiles (1201 samples) around 10 N 10 E.
    let dir = scratch("plane3");
    for (la, lo) in [(9, 9), (9, 10), (10, 9), (10, 10)] {
        plane_tile(&dir, la, lo, 1201, 9, 9, PLANE3);
    }
    let dem = Dem::open(&dir, OutsideDem::Stop).unwrap();
    assert_eq!(dem.tile_count(), 4);
    for &(lat, lon) in &[
        (9.5, 9.5),
        (9.123_456, 10.987_654),
        (10.0, 10.0),        // the corner shared by all four tiles
        (10.0, 9.3),         // on an edge shared by two tiles
        (9.999_999_9, 9.3),  // just south of it
        (10.000_000_1, 9.3), // just north of it
        (10.999_999, 10.999_999),
    ] {
        let want = plane(lat, lon, 1200.0, 9.0, 9.0, PLANE3);
        let got = dem.elevation_m(lat, lon).unwrap();
        assert!((got - want).abs() < 1e-6, "({lat}, {lon}): {got} vs {want}");
    }
    // Outside the four tiles: named by its south-west corner.
    match dem.elevation_m(11.2, 9.5) {
        Err(DemMiss::NoTile { tile, .. }) => assert_eq!(tile, "N11E009"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn one_arcsec_tiles_and_south_west_naming() {
    // A 1″ tile (3601 samples) south of the equator and west of Greenwich: S01W078 covers 1–0° S,
    // 78–77° W, so −0.25, −77.75 lies in it, 0.75 of the way north and 0.25 east.
    let dir = scratch("plane1");
    plane_tile(&dir, -1, -78, 3601, -1, -78, ONE_ARCSEC);
    let dem = Dem::open(&dir, OutsideDem::Stop).unwrap();
    let got = dem.elevation_m(-0.25, -77.75).unwrap();
    assert!((got - plane(-0.25, -77.75, 3600.0, -1.0, -78.0, ONE_ARCSEC)).abs() < 1e-6, "{got}");
    // Row 0 is the north edge: the NW corner holds k = 3600, m = 0 (3600 + 3100 = 6700 m).
    assert!((dem.elevation_m(0.0 - 1e-12, -78.0).unwrap() - 6700.0).abs() < 1e-3);
    // Longitude 282.25 is −77.75.
    assert!((dem.elevation_m(-0.25, 282.25).unwrap() - got).abs() < 1e-6);
    assert!(matches!(dem.elevation_m(0.25, -77.75), Err(DemMiss::NoTile { tile, .. }) if tile == "N00W078"));
}

#[test]
fn voids_are_left_out_and_a_cell_of_voids_has_no_elevation() {
    let dir = scratch("voids");
    // 30″ tile (121 samples), 100 m everywhere, a void at node (10, 10) and a 2 × 2 block of voids at
    // rows 50–51, columns 60–61.
    write_tile(&dir, 45, 7, 121, |i, j| {
        if (i, j) == (10, 10) || ((50..=51).contains(&i) && (60..=61).contains(&j)) {
            VOID
        } else {
            100
        }
    });
    let node = |i: f64, j: f64| (46.0 - i / 120.0, 7.0 + j / 120.0);
    let dem = Dem::open(&dir, OutsideDem::Stop).unwrap();
    // Next to the single void the other three corners still give 100 (weights renormalised).
    let (la, lo) = node(10.3, 10.6);
    assert!((dem.elevation_m(la, lo).unwrap() - 100.0).abs() < 1e-9);
    // Inside the cell of four voids: none.
    let (la, lo) = node(50.5, 60.5);
    assert!(matches!(dem.elevation_m(la, lo), Err(DemMiss::Void { .. })));
    assert!(matches!(dem.ground_m(la, lo), Err(DemMiss::Void { .. })));
    let sea = Dem::open(&dir, OutsideDem::SeaLevel).unwrap();
    assert_eq!(sea.ground_m(la, lo).unwrap(), 0.0);
    assert_eq!(sea.ground_m(10.0, 10.0).unwrap(), 0.0, "no tile: sea level");
    assert_eq!(sea.ground_m(45.5, 7.5).unwrap(), 100.0);
}

#[test]
fn bad_tiles_are_refused_by_name_and_size() {
    let dir = scratch("bad-size");
    std::fs::write(dir.join("N10E010.hgt"), vec![0u8; 2 * 1200 * 1200]).unwrap();
    let e = Dem::open(&dir, OutsideDem::Stop).unwrap_err();
    assert!(matches!(&e, DemError::Size { file, size: 2_880_000 } if file == "N10E010.hgt"), "{e}");
    let dir = scratch("bad-name");
    std::fs::write(dir.join("tile.hgt"), vec![0u8; 2 * 121 * 121]).unwrap();
    let e = Dem::open(&dir, OutsideDem::Stop).unwrap_err();
    assert!(matches!(&e, DemError::Name(file) if file == "tile.hgt"), "{e}");
    let dir = scratch("empty");
    assert!(matches!(Dem::open(&dir, OutsideDem::Stop), Err(DemError::Empty)));
}

fn globe() -> Dem {
    Dem::open(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dem/globe"), OutsideDem::Stop).unwrap()
}

#[test]
fn globe_everest_is_the_highest_point_near_its_published_summit() {
    // Mount Everest: 27.9881 N, 86.9250 E, 8848.86 m (2020 China–Nepal survey). GLOBE's 30″ cells
    // (~0.9 km) are area values and our 30″ nodes the mean of the four cells around each, so a
    // summit comes out lower: GLOBE's own maximum of tile g10g is 8752 m (its documentation), and
    // the nodes average it with the slopes around it. Accept 400 m below the summit, none above.
    let dem = globe();
    let at_summit = dem.elevation_m(27.9881, 86.9250).unwrap();
    assert!(at_summit < 8848.86 && at_summit > 8848.86 - 400.0, "{at_summit}");
    // The highest node of the tile lies within 2 km of the summit.
    let mut best = (f64::MIN, 0.0, 0.0);
    for i in 0..=120 {
        for j in 0..=120 {
            let (la, lo) = (28.0 - i as f64 / 120.0, 86.0 + j as f64 / 120.0);
            let z = dem.elevation_m(la.min(27.999_999_9), lo.min(86.999_999_9)).unwrap();
            if z > best.0 {
                best = (z, la, lo);
            }
        }
    }
    let d_km = ((best.1 - 27.9881) * 111.0).hypot((best.2 - 86.9250) * 111.0 * 27.99f64.to_radians().cos());
    assert!(d_km < 2.0, "highest node {best:?} is {d_km:.1} km from the summit");
    // Lhasa (29.65 N) is not in this tile; Kathmandu (27.70 N, 85.32 E) neither: 86 E only.
    assert!(dem.elevation_m(27.70, 85.32).is_err());
}

#[test]
fn globe_lake_issyk_kul_is_at_its_published_surface() {
    // Issyk-Kul, Kyrgyzstan: a lake surface of 1607 m (published; it varies by a metre or two). A
    // lake is flat, so the DEM should meet it within GLOBE's vertical accuracy (tens of metres).
    let dem = globe();
    for (la, lo) in [(42.45, 77.25), (42.40, 77.40), (42.55, 77.10)] {
        let z = dem.elevation_m(la, lo).unwrap();
        assert!((z - 1607.0).abs() < 30.0, "({la}, {lo}): {z}");
    }
    // The Terskey Alatau south of the lake rises above 4000 m (peaks to 5216 m).
    let ridge = (0..=120).map(|j| dem.elevation_m(42.02, 77.0 + j as f64 / 121.0).unwrap()).fold(0.0, f64::max);
    assert!(ridge > 4000.0, "{ridge}");
}

/// The paper's Table 1 with a DEM folder: the tiles 37–41 N, 100–106 E, each `height(lat, lon)`.
fn paper_with_dem(
    name: &str,
    outside: OutsideDem,
    ground_m: f64,
    tiles: &[(i32, i32)],
    z: impl Fn(i32, i32, usize, usize) -> i16,
) -> Result<(Scenario, Scratch), ZpbError> {
    let dir = scratch(name);
    for &(la, lo) in tiles {
        write_tile(&dir, la, lo, 121, |i, j| z(la, lo, i, j));
    }
    let mut f = Scenario::embedded_default().to_file();
    f.ground.elevation_m = ground_m;
    f.terrain = Some(TerrainFile { hgt_dir: dir.to_string_lossy().to_string(), outside });
    // The folder lives as long as the scenario is flown (tiles are read on first use).
    crate::tests::scenario_from_file("<test>", f).map(|sc| (sc, dir))
}

fn region() -> Vec<(i32, i32)> {
    (37..=40).flat_map(|la| (100..=106).map(move |lo| (la, lo))).collect()
}

/// The summary without what names the ground's source (for flights that differ only in it).
fn physics(mut s: crate::Summary) -> crate::Summary {
    s.ground = None;
    s.warnings.clear();
    s
}

#[test]
fn a_flat_dem_at_the_ground_elevation_changes_nothing() {
    // The same ground, given twice: once as ground.elevation_m, once as tiles of 0 m. The touchdown
    // event then has the same value at every point, so the flights are identical; only the ground's
    // source differs (and the flat one says so).
    let base = fly(&Scenario::embedded_default(), &Strategy::None {}).unwrap().1;
    let (sc, _dem) = paper_with_dem("flat0", OutsideDem::Stop, 0.0, &region(), |_, _, _, _| 0).unwrap();
    let with_dem = fly(&sc, &Strategy::None {}).unwrap().1;
    assert_eq!(base.ground.map(|g| g.source), Some(GroundSource::Flat));
    assert!(base.warnings.iter().any(|w| w.code == WarningCode::GroundAssumedFlat));
    assert_eq!(with_dem.ground.map(|g| (g.source, g.height_m)), Some((GroundSource::Dem, 0.0)));
    assert!(with_dem.warnings.is_empty(), "{:?}", with_dem.warnings);
    assert_eq!(physics(base), physics(with_dem));
}

#[test]
fn touchdown_is_where_the_track_meets_a_sloping_terrain() {
    // A plane rising 3 × 120 m per degree east and 2 × 120 m per degree north from 0 m at 37 N
    // 100 E: at the launch (39 N 105 E) 480 + 1800 = 2280 m.
    let launch_m = plane(39.0, 105.0, 120.0, 37.0, 100.0, [2, 3, 0]);
    let tiles = region();
    let (sc, _dem) = paper_with_dem("slope", OutsideDem::Stop, launch_m, &tiles, |la, lo, i, j| {
        let k = (la + 1 - 37) as i64 * 120 - i as i64;
        let m = (lo - 100) as i64 * 120 + j as i64;
        (2 * k + 3 * m) as i16
    })
    .unwrap();
    let (flight, s) = fly(&sc, &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::Landed);
    let ground = plane(s.final_lat_deg, s.final_lon_deg, 120.0, 37.0, 100.0, [2, 3, 0]);
    // The event is located to ~1e-7 s; at ~10 m/s that is a micrometre (plus the interpolant's error).
    assert!((s.final_altitude_m - ground).abs() < 1e-3, "landed at {} m, terrain {ground} m", s.final_altitude_m);
    // It drifts west (paper baseline: 268°), onto ground lower than the launch by ~3 × 120 m per
    // degree of longitude.
    assert!(s.final_altitude_m > 1000.0 && s.final_altitude_m < launch_m, "{}", s.final_altitude_m);
    assert!(flight.events.iter().any(|e| e.kind == crate::sim::flight::EventKind::Touchdown));
}

#[test]
fn a_missing_tile_under_the_descent_stops_falls_back_or_is_sea_level() {
    // Only the launch tiles: the flight drifts west out of them, and comes down over 102 E where
    // there are none.
    let z = |_: i32, _: i32, _: usize, _: usize| 0i16;
    let tiles = [(39, 105), (38, 105)];
    let (sc, _dem) = paper_with_dem("missing", OutsideDem::Stop, 0.0, &tiles, z).unwrap();
    let (_, s) = fly(&sc, &Strategy::None {}).unwrap();
    assert_eq!(s.outcome, FlightOutcome::OutsideDem);
    assert!(s.ground.is_none() && s.landing_lat_deg.is_none());
    // Stopped where the track comes below the terrain ceiling over the missing tile.
    assert!(
        (s.final_altitude_m - crate::environment::terrain::TERRAIN_CEILING_M).abs() < 1.0,
        "{}",
        s.final_altitude_m
    );
    let w = s.warnings.iter().find(|w| w.code == WarningCode::OutsideDem).expect("an outside_dem warning");
    assert!(w.message.contains("no tile N38E10") && w.message.contains("stopped"), "{}", w.message);
    // With the fallback (no GFS: ground.elevation_m) the same flight lands as on the flat ground,
    // saying where it left the DEM; with sea level, too.
    let base = fly(&Scenario::embedded_default(), &Strategy::None {}).unwrap().1;
    for outside in [OutsideDem::Fallback, OutsideDem::SeaLevel] {
        let (sc, _dem) = paper_with_dem("missing-sea", outside, 0.0, &tiles, z).unwrap();
        let s = fly(&sc, &Strategy::None {}).unwrap().1;
        let w = s.warnings.iter().find(|w| w.code == WarningCode::OutsideDem).expect("an outside_dem warning");
        assert!(w.message.contains("N38E10"), "{}", w.message);
        assert_eq!(physics(s), physics(base.clone()));
    }
}

#[test]
fn the_launch_point_must_be_covered_when_outside_is_error() {
    let e = paper_with_dem("nolaunch", OutsideDem::Stop, 0.0, &[(10, 10)], |_, _, _, _| 0).map(|r| r.0).unwrap_err();
    let ZpbError::Input { field, source, .. } = &e else { panic!("{e}") };
    assert_eq!(field, "terrain.hgt_dir");
    assert!(
        matches!(&**source, InputError::LaunchElevation { miss: DemMiss::NoTile { tile, .. }, .. } if tile == "N39E105"),
        "{e}"
    );
}

#[test]
fn hgt_dir_is_relative_to_the_scenario_file_and_made_absolute_for_copies() {
    let dir = scratch("relative");
    std::fs::create_dir_all(dir.join("tiles")).unwrap();
    write_tile(&dir.join("tiles"), 39, 105, 121, |_, _| 0);
    let mut v: serde_json::Value = serde_json::from_str(crate::config::scenario::EMBEDDED_PAPER_TABLE1).unwrap();
    v["terrain"] = serde_json::json!({"hgt_dir": "tiles", "outside": "sea_level"});
    let path = dir.join("scenario.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let sc = Scenario::from_path(&path).unwrap();
    assert!(sc.setup.environment.ground_model.dem.is_some());
    let copy = sc.to_json();
    let hgt = copy["terrain"]["hgt_dir"].as_str().unwrap().to_string();
    assert!(Path::new(&hgt).is_absolute() && hgt.ends_with("tiles"), "{hgt}");
}

#[test]
fn a_tile_of_12000_m_is_refused_naming_it() {
    // Heights above the terrain ceiling (9000 m, above Everest) are not a DEM in metres: under the
    // launch the scenario is refused; elsewhere the flight stops with an error naming the tile (a
    // tile is read on first use).
    let e = paper_with_dem("tall-launch", OutsideDem::Stop, 0.0, &[(39, 105)], |_, _, _, _| 12_000)
        .map(|r| r.0)
        .unwrap_err();
    let ZpbError::Input { field, source, .. } = &e else { panic!("{e:?}") };
    assert_eq!(field, "terrain.hgt_dir");
    let InputError::LaunchElevation { miss: DemMiss::Read { path, source }, .. } = &**source else { panic!("{e:?}") };
    assert!(path.ends_with("N39E105.hgt"), "{path}");
    assert!(matches!(**source, RasterError::Height { value_m: 12000.0, row: 0, column: 0 }), "{source:?}");
    let tall = |la: i32, _: i32, _: usize, _: usize| if la == 38 { 12_000 } else { 0 };
    let (sc, _dem) = paper_with_dem("tall", OutsideDem::Fallback, 0.0, &region(), tall).unwrap();
    let e = fly(&sc, &Strategy::None {}).unwrap_err();
    let ZpbError::Sim(SimError::Terrain { miss: DemMiss::Read { path, source }, .. }) = &e else { panic!("{e:?}") };
    assert!(path.contains("N38E10"), "{path}");
    assert!(matches!(**source, RasterError::Height { value_m: 12000.0, .. }), "{source:?}");
}

#[test]
fn gzipped_tiles_read_as_the_unpacked_ones() {
    // The same sloping tile stored raw and as .hgt.gz (as terrain-tile servers ship them).
    use std::io::Write;
    let raw = scratch("gz-raw");
    plane_tile(&raw, 39, 105, 121, 39, 105, PLANE3);
    let gz = scratch("gz");
    let bytes = std::fs::read(raw.join("N39E105.hgt")).unwrap();
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(&bytes).unwrap();
    std::fs::write(gz.join("N39E105.hgt.gz"), enc.finish().unwrap()).unwrap();
    let (a, b) = (Dem::open(&raw, OutsideDem::Stop).unwrap(), Dem::open(&gz, OutsideDem::Stop).unwrap());
    for (la, lo) in [(39.5, 105.5), (39.01, 105.99), (39.77, 105.123)] {
        let want = plane(la, lo, 120.0, 39.0, 105.0, PLANE3);
        assert!((a.elevation_m(la, lo).unwrap() - want).abs() < 1e-6);
        assert!((b.elevation_m(la, lo).unwrap() - want).abs() < 1e-6);
    }
    // A gzip whose trailer gives a size no tile has is refused when the folder is opened.
    let bad = scratch("gz-bad");
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(&bytes[..1000]).unwrap();
    std::fs::write(bad.join("N39E105.hgt.gz"), enc.finish().unwrap()).unwrap();
    let e = Dem::open(&bad, OutsideDem::Stop).unwrap_err();
    assert!(matches!(&e, DemError::Size { file, size: 1000 } if file == "N39E105.hgt.gz"), "{e:?}");
    // Not a gzip file at all (a raw tile named .gz, truncated below the 18-byte minimum).
    let junk = scratch("gz-junk");
    std::fs::write(junk.join("N39E105.hgt.gz"), &bytes[..10]).unwrap();
    let e = Dem::open(&junk, OutsideDem::Stop).unwrap_err();
    assert!(
        matches!(&e, DemError::Raster { file, source: RasterError::GzipTooShort { bytes: 10 } } if file == "N39E105.hgt.gz"),
        "{e:?}"
    );
}

/// Writes a single-band GeoTIFF (geographic, WGS-84) with the `tiff` crate's encoder: `cols` ×
/// `rows` samples, tie point (0, 0) at (`west`, `north`), spacing `step` degrees; pixel-is-point or
/// -is-area.
#[allow(clippy::too_many_arguments)] // a test helper naming each placement value
fn write_geotiff<C>(path: &Path, cols: u32, rows: u32, data: &[C::Inner], west: f64, north: f64, step: f64, point: bool)
where
    C: tiff::encoder::colortype::ColorType,
    [C::Inner]: tiff::encoder::TiffValue,
{
    use tiff::tags::Tag;
    let file = std::fs::File::create(path).unwrap();
    let mut enc = tiff::encoder::TiffEncoder::new(std::io::BufWriter::new(file)).unwrap();
    let mut image = enc.new_image::<C>(cols, rows).unwrap();
    let e = image.encoder();
    e.write_tag(Tag::ModelPixelScaleTag, &[step, step, 0.0][..]).unwrap();
    e.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, west, north, 0.0][..]).unwrap();
    // GeoKeyDirectory (OGC GeoTIFF §7.1): version 1.1.0, 3 keys: GTModelType 2 (geographic),
    // GTRasterType 1 (area) or 2 (point), GeographicType 4326 (WGS 84).
    let raster = if point { 2u16 } else { 1 };
    e.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, raster, 2048, 0, 1, 4326][..])
        .unwrap();
    image.write_data(data).unwrap();
}

#[test]
fn geotiff_tiles_read_as_the_hgt_reader_reads_the_same_values() {
    // The same 121² grid of N39E105 (heights 2k + m − 500, k rows north of 39 N, m columns east of
    // 105 E) as an .hgt tile and as an int16 pixel-is-point GeoTIFF tied at 105 E, 40 N.
    let values: Vec<i16> = (0..121).flat_map(|i| (0..121).map(move |j| (2 * (120 - i) + j - 500) as i16)).collect();
    let hgt = scratch("tif-hgt");
    write_tile(&hgt, 39, 105, 121, |i, j| values[i * 121 + j]);
    let tif = scratch("tif-i16");
    write_geotiff::<tiff::encoder::colortype::GrayI16>(
        &tif.join("copernicus-like.tif"),
        121,
        121,
        &values,
        105.0,
        40.0,
        1.0 / 120.0,
        true,
    );
    let (a, b) = (Dem::open(&hgt, OutsideDem::Stop).unwrap(), Dem::open(&tif, OutsideDem::Stop).unwrap());
    for (la, lo) in [(39.5, 105.5), (39.013, 105.987), (39.9999, 105.0001), (39.25, 105.75)] {
        let (x, y) = (a.elevation_m(la, lo).unwrap(), b.elevation_m(la, lo).unwrap());
        assert!((x - y).abs() < 1e-9, "({la}, {lo}): hgt {x}, tif {y}");
        assert!((x - plane(la, lo, 120.0, 39.0, 105.0, PLANE3)).abs() < 1e-6);
    }
    assert!(b.elevation_m(40.5, 105.5).is_err(), "north of the raster");
    // A float32 pixel-is-area raster: 60 × 60 pixels of 1/60° over 39–40 N, 105–106 E, each the
    // plane's value at its centre; inside the outer half pixel bilinear gives the plane exactly.
    let f = |lat: f64, lon: f64| 100.0 * (lat - 39.0) + 300.0 * (lon - 105.0) + 0.25;
    let px: Vec<f32> = (0..60)
        .flat_map(|i| (0..60).map(move |j| (39.0 + 1.0 - (i as f64 + 0.5) / 60.0, 105.0 + (j as f64 + 0.5) / 60.0)))
        .map(|(la, lo)| f(la, lo) as f32)
        .collect();
    let area = scratch("tif-f32");
    write_geotiff::<tiff::encoder::colortype::Gray32Float>(
        &area.join("dem.tif"),
        60,
        60,
        &px,
        105.0,
        40.0,
        1.0 / 60.0,
        false,
    );
    let c = Dem::open(&area, OutsideDem::Stop).unwrap();
    for (la, lo) in [(39.5, 105.5), (39.02, 105.98), (39.3, 105.1)] {
        let got = c.elevation_m(la, lo).unwrap();
        assert!((got - f(la, lo)).abs() < 1e-3, "({la}, {lo}): {got} vs {}", f(la, lo));
    }
    // Not geographic (a projected GTModelType 1): refused by name.
    let proj = scratch("tif-proj");
    {
        use tiff::tags::Tag;
        let file = std::fs::File::create(proj.join("utm.tif")).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(std::io::BufWriter::new(file)).unwrap();
        let mut image = enc.new_image::<tiff::encoder::colortype::GrayI16>(2, 2).unwrap();
        image.encoder().write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 1, 1024, 0, 1, 1][..]).unwrap();
        image.write_data(&[0i16; 4]).unwrap();
    }
    let e = Dem::open(&proj, OutsideDem::Stop).unwrap_err();
    assert!(matches!(&e, DemError::Raster { file, source: RasterError::NotGeographic } if file == "utm.tif"), "{e:?}");
    // Unsigned 16-bit samples (SampleFormat 1): refused, naming the format.
    let unsigned = scratch("tif-unsigned");
    {
        let file = std::fs::File::create(unsigned.join("u16.tif")).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(std::io::BufWriter::new(file)).unwrap();
        enc.write_image::<tiff::encoder::colortype::Gray16>(2, 2, &[0u16; 4]).unwrap();
    }
    let e = Dem::open(&unsigned, OutsideDem::Stop).unwrap_err();
    assert!(
        matches!(&e, DemError::Raster { file, source: RasterError::SampleFormat(1) } if file == "u16.tif"),
        "{e:?}"
    );
}
