//! Ground elevation from a digital elevation model: a folder of SRTM `.hgt` tiles (raw or gzipped,
//! `.hgt.gz` as the public terrain-tile servers ship them) and GeoTIFF rasters (`.tif`, e.g.
//! Copernicus GLO-30/GLO-90 tiles).
//!
//! An `.hgt` tile covers one degree of latitude and longitude and is named after its south-west
//! corner (`N35E122.hgt`: 35–36° N, 122–123° E; `S01W078.hgt`: 1–0° S, 78–77° W). It holds n × n
//! big-endian signed 16-bit heights in metres, rows from north to south, columns from west to east,
//! on the whole-degree-aligned grid: samples on both edges (neighbouring tiles share their edge rows
//! and columns). n is 3601 (1″), 1201 (3″) — as SRTM ships them — or 121 (30″, the layout of the
//! GLOBE test tiles in `tests/data/dem/`); the size of the (unpacked) file tells which. −32768 marks
//! a void.
//!
//! A GeoTIFF is read from its own tags, whatever its name: one band of int16 or float32 heights in
//! metres, in geographic coordinates (GeoKey GTModelType 2; the datum is taken as WGS-84), placed by
//! ModelTiepoint and ModelPixelScale, with its GDAL_NODATA value (or NaN) as void; pixel-is-area
//! rasters have their samples at the pixel centres, pixel-is-point ones at the tie point.
//!
//! A point's elevation is bilinear in the four samples of its cell (clamped to the raster's outer
//! samples within its coverage); void samples are left out and the others' weights renormalised; a
//! cell with four voids has no elevation. Every height must lie in [[`MIN_ELEVATION_M`],
//! [`MAX_ELEVATION_M`]] (or be a void): a raster with any other value is refused, naming the file
//! and the sample. Rasters are indexed when the folder is opened (names, sizes and tags checked) and
//! read on first use, once, shared by every flight and thread.
//!
//! `zpb terrain fetch` writes an index (`zpb-terrain.json`, [`TileIndex`]) beside the tiles it
//! downloads: the degree squares the server had no tile for are sea, and the DEM gives 0 m there.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// The highest summit on Earth, m: Mount Everest, 8848.86 m (the 2020 China–Nepal survey).
pub const HIGHEST_SUMMIT_M: f64 = 8848.86;

/// Above this altitude the terrain is not consulted: it is above every summit
/// ([`HIGHEST_SUMMIT_M`]), so nothing can be touched there.
pub const TERRAIN_CEILING_M: f64 = 9000.0;

/// The lowest height a DEM may hold, m: below the Dead Sea shore (−430 m), the lowest dry land.
pub const MIN_ELEVATION_M: f64 = -500.0;
/// The highest height a DEM may hold, m: the terrain ceiling, above Everest.
pub const MAX_ELEVATION_M: f64 = TERRAIN_CEILING_M;

/// The void marker of SRTM tiles.
pub const VOID: i16 = -32768;

/// Samples per side of the tile sizes read, with their spacing in arc-seconds.
pub const TILE_SIZES: [(usize, u32); 3] = [(3601, 1), (1201, 3), (121, 30)];

/// The index file `zpb terrain fetch` writes into a DEM folder.
pub const INDEX_FILE: &str = "zpb-terrain.json";

/// What the ground is where the DEM has no elevation (no tile, or a cell of voids).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OutsideDem {
    /// The next ground source: the forecast's surface height when the weather is a GFS field that
    /// has one, else `ground.elevation_m` (with an `outside_dem` warning saying where and how long).
    #[default]
    Fallback,
    /// Sea level (0 m): SRTM has no tiles over the sea, so a folder with the land tiles of a region
    /// is complete with this.
    SeaLevel,
    /// The flight stops (outcome `outside_dem`) where its track comes below [`TERRAIN_CEILING_M`]
    /// over such a point, and a scenario whose launch point is such a point is refused.
    Stop,
}

/// What `zpb terrain fetch` recorded about a folder: the tiles it stored and the degree squares
/// the server had no tile for (sea: 0 m).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileIndex {
    /// Where the tiles came from (the server's base URL).
    pub source: String,
    /// Tiles stored in the folder, e.g. `N39E105`.
    pub land: Vec<String>,
    /// Degree squares without a tile on the server: sea level.
    pub sea: Vec<String>,
}

impl TileIndex {
    /// Reads the index of a folder (none: an empty index).
    pub fn read(dir: &Path) -> Result<Self, DemError> {
        let path = dir.join(INDEX_FILE);
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text).map_err(|source| DemError::IndexSyntax { path, source }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Self::default()),
            Err(source) => Err(DemError::IndexRead { path, source }),
        }
    }
}

/// How a raster's file is stored.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Hgt,
    HgtGz,
    GeoTiff,
}

/// Heights as read: SRTM's integers kept as they are (half the memory of floats).
enum Heights {
    I16(Vec<i16>),
    F32(Vec<f32>),
}

impl Heights {
    /// The height of sample `k`, or None for a void.
    fn get(&self, k: usize, nodata: Option<f64>) -> Option<f64> {
        let z = match self {
            Heights::I16(v) => f64::from(v[k]),
            Heights::F32(v) => f64::from(v[k]),
        };
        let void = match self {
            Heights::I16(v) => v[k] == VOID,
            Heights::F32(_) => z.is_nan(),
        } || nodata == Some(z);
        (!void).then_some(z)
    }
    fn len(&self) -> usize {
        match self {
            Heights::I16(v) => v.len(),
            Heights::F32(v) => v.len(),
        }
    }
}

/// One raster of the folder: where its samples lie, and its heights once read.
struct Raster {
    path: PathBuf,
    /// The file name, for messages.
    name: String,
    format: Format,
    /// Sample (i, j) lies at latitude `north − i·dlat`, longitude `west + j·dlon`.
    north: f64,
    west: f64,
    dlat: f64,
    dlon: f64,
    rows: usize,
    cols: usize,
    /// The box the raster answers for (south, north, west, east), degrees.
    cover: [f64; 4],
    nodata: Option<f64>,
    /// Shared by every flight that asks (so the error is too: an [`Arc`]).
    heights: OnceLock<Result<Heights, Arc<RasterError>>>,
}

impl Raster {
    fn covers(&self, lat: f64, lon: f64) -> bool {
        let [s, n, w, e] = self.cover;
        lat >= s && lat <= n && lon >= w && lon <= e
    }
}

/// One degree square of the folder's box: the rasters that reach into it, and whether the fetch
/// index records it as sea.
#[derive(Default)]
struct Cell {
    rasters: Vec<usize>,
    sea: bool,
}

/// A folder of DEM rasters.
pub struct Dem {
    dir: PathBuf,
    pub outside: OutsideDem,
    /// South-west corner of the box of degree squares, whole degrees, and its size.
    lat0: i32,
    lon0: i32,
    rows: usize,
    cols: usize,
    /// Row-major over the box (south to north, west to east).
    cells: Vec<Cell>,
    rasters: Vec<Raster>,
}

impl std::fmt::Debug for Dem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Dem({:?}, {} tiles, outside {:?})", self.dir, self.rasters.len(), self.outside)
    }
}

impl PartialEq for Dem {
    fn eq(&self, other: &Self) -> bool {
        self.dir == other.dir && self.outside == other.outside && self.rasters.len() == other.rasters.len()
    }
}

/// Problems opening a DEM folder.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemError {
    #[error("cannot read the folder `{}`", .dir.display())]
    Dir {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("`{0}` is not a tile name like N35E122.hgt or S01W078.hgt (south-west corner, latitude [S90, N89], longitude [W180, E179])")]
    Name(String),
    #[error("`{file}` is {size} bytes; an .hgt tile has 3601² (1″), 1201² (3″) or 121² (30″) samples of 2 bytes ({}, {} or {} bytes)", 2 * 3601 * 3601, 2 * 1201 * 1201, 2 * 121 * 121)]
    Size { file: String, size: u64 },
    /// A raster whose file, tags or heights cannot be used (the source says why).
    #[error("`{file}` is not a DEM zpb reads")]
    Raster {
        file: String,
        #[source]
        source: RasterError,
    },
    #[error("the index `{}` cannot be read", .path.display())]
    IndexRead {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("the index `{}` is not the index `zpb terrain fetch` writes (remove it and fetch again)", .path.display())]
    IndexSyntax {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    #[error("holds no DEM tiles (.hgt, .hgt.gz or .tif, named like N35E122.hgt)")]
    Empty,
}

/// Why a DEM raster's file cannot be used: its bytes, its GeoTIFF tags or its heights. The file it
/// concerns is named by the error that holds this one ([`DemError::Raster`], [`DemMiss::Read`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RasterError {
    #[error("cannot read it")]
    Io(#[source] std::io::Error),
    #[error("it is not a readable gzip file")]
    Gzip(#[source] std::io::Error),
    #[error("{bytes} bytes is too short for a gzip file (at least 18: header and trailer)")]
    GzipTooShort { bytes: u64 },
    #[error("it unpacks to more than {limit} bytes, more than the largest .hgt tile (3601² samples of 2 bytes)")]
    Unpacked { limit: usize },
    #[error("it is {bytes} bytes, not 3601², 1201² or 121² samples of 2 bytes ({}, {} or {} bytes)", 2 * 3601 * 3601, 2 * 1201 * 1201, 2 * 121 * 121)]
    HgtSize { bytes: u64 },
    /// A height outside [[`MIN_ELEVATION_M`], [`MAX_ELEVATION_M`]] (row from the north, column
    /// from the west).
    #[error("it holds {value_m} m at row {row}, column {column}: DEM heights must lie in [{MIN_ELEVATION_M}, {MAX_ELEVATION_M}] m (the Dead Sea shore is −430 m, Everest {HIGHEST_SUMMIT_M} m) or be voids (−32768); is it a DEM in metres?")]
    Height { value_m: f64, row: usize, column: usize },
    #[error("it is not a TIFF file zpb can decode")]
    Tiff(#[source] tiff::TiffError),
    #[error("it has {0:?} samples; one band (gray) of int16 or float32 heights is read")]
    Color(tiff::ColorType),
    #[error("its SampleFormat is {0}; signed integers (2) or IEEE floats (3) are read")]
    SampleFormat(u16),
    #[error("its samples are neither int16 nor float32 (convert it, e.g. `gdal_translate -ot Int16`)")]
    SampleType,
    /// A GeoTIFF tag a DEM needs that is missing or unreadable (`tag`: GeoKeyDirectory,
    /// ModelPixelScale or ModelTiepoint).
    #[error("it has no readable {tag} tag (a GeoTIFF DEM needs GeoKeyDirectory, ModelPixelScale and ModelTiepoint)")]
    Tag {
        tag: &'static str,
        #[source]
        source: tiff::TiffError,
    },
    #[error(
        "it is not in geographic coordinates (GTModelTypeGeoKey 2); reproject it to latitude/longitude (EPSG:4326)"
    )]
    NotGeographic,
    #[error("its ModelPixelScale ({scale:?}) or ModelTiepoint ({tiepoint:?}) is incomplete, or it has fewer than 2×2 pixels ({cols}×{rows}); a scale of 2 positive numbers and a tie point of 6 are needed")]
    Placement { scale: Vec<f64>, tiepoint: Vec<f64>, cols: usize, rows: usize },
    #[error("its extent {cover:?} (south, north, west, east) is not in degrees of latitude [-90, 90] and longitude [-360, 360]")]
    Extent { cover: [f64; 4] },
    #[error("it holds {found} samples, {expected} when the folder was opened (was it replaced meanwhile?)")]
    SampleCount { found: usize, expected: usize },
}

/// Why the DEM has no elevation at a point.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum DemMiss {
    #[error("there is no tile {tile} in `{dir}`")]
    NoTile { tile: String, dir: String },
    #[error("the tile {tile} has only voids around this point")]
    Void { tile: String },
    /// A tile that cannot be read (the error is the one of its first reading, shared).
    #[error("the tile `{path}` cannot be read")]
    Read {
        path: String,
        #[source]
        source: Arc<RasterError>,
    },
}

/// Misses are equal when they name the same tile (and, for `Read`, the same reading of it).
impl PartialEq for DemMiss {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (DemMiss::NoTile { tile: a, dir: x }, DemMiss::NoTile { tile: b, dir: y }) => a == b && x == y,
            (DemMiss::Void { tile: a }, DemMiss::Void { tile: b }) => a == b,
            (DemMiss::Read { path: a, source: x }, DemMiss::Read { path: b, source: y }) => a == b && Arc::ptr_eq(x, y),
            _ => false,
        }
    }
}

/// The tile name of the degree square with south-west corner (lat, lon).
pub fn tile_name(lat: i32, lon: i32) -> String {
    format!(
        "{}{:02}{}{:03}",
        if lat < 0 { 'S' } else { 'N' },
        lat.unsigned_abs(),
        if lon < 0 { 'W' } else { 'E' },
        lon.unsigned_abs()
    )
}

/// The south-west corner of a tile named like `N35E122` (without `.hgt`, any letter case).
pub fn parse_tile_name(stem: &str) -> Option<(i32, i32)> {
    let s = stem.to_ascii_uppercase();
    let b = s.as_bytes();
    if b.len() != 7 || !b[1..3].iter().chain(&b[4..7]).all(u8::is_ascii_digit) {
        return None;
    }
    let lat: i32 = s[1..3].parse().ok()?;
    let lon: i32 = s[4..7].parse().ok()?;
    let lat = match b[0] {
        b'N' if lat <= 89 => lat,
        b'S' if (1..=90).contains(&lat) => -lat,
        _ => return None,
    };
    let lon = match b[3] {
        b'E' if lon <= 179 => lon,
        b'W' if (1..=180).contains(&lon) => -lon,
        _ => return None,
    };
    Some((lat, lon))
}

/// The samples per side of an `.hgt` tile of `bytes` bytes (unpacked).
pub fn hgt_samples(bytes: u64) -> Option<usize> {
    TILE_SIZES.iter().map(|t| t.0).find(|&n| (2 * n * n) as u64 == bytes)
}

/// Checks a tile's heights: each in [[`MIN_ELEVATION_M`], [`MAX_ELEVATION_M`]] or a void. The
/// error names the first sample outside (row from the north, column from the west) and its value.
pub fn check_heights(values: impl Iterator<Item = Option<f64>>, cols: usize) -> Result<(), RasterError> {
    for (k, z) in values.enumerate() {
        if let Some(z) = z {
            if !(MIN_ELEVATION_M..=MAX_ELEVATION_M).contains(&z) {
                return Err(RasterError::Height { value_m: z, row: k / cols, column: k % cols });
            }
        }
    }
    Ok(())
}

/// Big-endian i16 samples of an unpacked `.hgt` tile, checked.
pub fn decode_hgt(bytes: &[u8]) -> Result<Vec<i16>, RasterError> {
    let n = hgt_samples(bytes.len() as u64).ok_or(RasterError::HgtSize { bytes: bytes.len() as u64 })?;
    let v: Vec<i16> = bytes.chunks_exact(2).map(|b| i16::from_be_bytes([b[0], b[1]])).collect();
    check_heights(v.iter().map(|&z| (z != VOID).then_some(f64::from(z))), n)?;
    Ok(v)
}

/// Unpacks a gzipped tile, refusing more than `limit` bytes (a damaged or hostile file).
pub fn gunzip(packed: &[u8], limit: usize) -> Result<Vec<u8>, RasterError> {
    use std::io::Read;
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(packed).take(limit as u64 + 1).read_to_end(&mut out).map_err(RasterError::Gzip)?;
    if out.len() > limit {
        return Err(RasterError::Unpacked { limit });
    }
    Ok(out)
}

/// The largest `.hgt` tile, bytes (3601² samples).
const MAX_HGT_BYTES: usize = 2 * 3601 * 3601;

/// The uncompressed size a gzip file's trailer records (ISIZE, RFC 1952 §2.3.1: the last four
/// bytes, little-endian, modulo 2³²).
fn gzip_size(path: &Path) -> Result<u64, RasterError> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = std::fs::File::open(path).map_err(RasterError::Io)?;
    let len = f.metadata().map_err(RasterError::Io)?.len();
    if len < 18 {
        return Err(RasterError::GzipTooShort { bytes: len });
    }
    f.seek(SeekFrom::End(-4)).map_err(RasterError::Io)?;
    let mut b = [0u8; 4];
    f.read_exact(&mut b).map_err(RasterError::Io)?;
    Ok(u64::from(u32::from_le_bytes(b)))
}

/// GeoTIFF tags and GeoKeys (OGC GeoTIFF 1.1, §7 and annex B).
mod geotiff {
    /// GeoKey ids.
    pub const GT_MODEL_TYPE: u16 = 1024;
    pub const GT_RASTER_TYPE: u16 = 1025;
    /// GTModelTypeGeoKey: geographic latitude/longitude.
    pub const MODEL_GEOGRAPHIC: u16 = 2;
    /// GTRasterTypeGeoKey: pixel is point.
    pub const RASTER_PIXEL_IS_POINT: u16 = 2;

    /// The value of a short GeoKey in a GeoKeyDirectory (header of 4 shorts, then 4 per key: id,
    /// location (0: the value is the 4th short), count, value).
    pub fn key(dir: &[u16], id: u16) -> Option<u16> {
        dir.get(4..)?.chunks_exact(4).find(|k| k[0] == id && k[1] == 0).map(|k| k[3])
    }
}

/// The placement of a GeoTIFF raster, from its tags.
fn open_geotiff(path: &Path, name: &str) -> Result<Raster, DemError> {
    let fail = |source: RasterError| DemError::Raster { file: name.to_string(), source };
    geotiff_placement(path, name).map_err(fail)
}

/// [`open_geotiff`]'s work: the tags read and checked.
fn geotiff_placement(path: &Path, name: &str) -> Result<Raster, RasterError> {
    use tiff::tags::Tag;
    let file = std::fs::File::open(path).map_err(RasterError::Io)?;
    let mut d = tiff::decoder::Decoder::new(std::io::BufReader::new(file)).map_err(RasterError::Tiff)?;
    let (cols, rows) = d.dimensions().map_err(RasterError::Tiff)?;
    let (cols, rows) = (cols as usize, rows as usize);
    match d.colortype().map_err(RasterError::Tiff)? {
        tiff::ColorType::Gray(16 | 32) => {}
        other => return Err(RasterError::Color(other)),
    }
    let format = d.find_tag_unsigned::<u16>(Tag::SampleFormat).map_err(RasterError::Tiff)?.unwrap_or(1);
    if !matches!(format, 2 | 3) {
        return Err(RasterError::SampleFormat(format));
    }
    let tag = |tag| move |source| RasterError::Tag { tag, source };
    let keys = d.get_tag_u16_vec(Tag::GeoKeyDirectoryTag).map_err(tag("GeoKeyDirectory"))?;
    if geotiff::key(&keys, geotiff::GT_MODEL_TYPE) != Some(geotiff::MODEL_GEOGRAPHIC) {
        return Err(RasterError::NotGeographic);
    }
    let point = geotiff::key(&keys, geotiff::GT_RASTER_TYPE) == Some(geotiff::RASTER_PIXEL_IS_POINT);
    let scale = d.get_tag_f64_vec(Tag::ModelPixelScaleTag).map_err(tag("ModelPixelScale"))?;
    let tie = d.get_tag_f64_vec(Tag::ModelTiepointTag).map_err(tag("ModelTiepoint"))?;
    if scale.len() < 2 || tie.len() < 6 || !(scale[0] > 0.0 && scale[1] > 0.0) || rows < 2 || cols < 2 {
        return Err(RasterError::Placement { scale, tiepoint: tie, cols, rows });
    }
    let nodata =
        d.get_tag_ascii_string(Tag::GdalNodata).ok().and_then(|s| s.trim().trim_end_matches('\0').parse().ok());
    let (dlon, dlat) = (scale[0], scale[1]);
    // The tie point maps raster (i, j) = (tie[0], tie[1]) to (lon, lat) = (tie[3], tie[4]): the
    // raster's (0, 0) is its north-west pixel corner (area) or sample (point).
    let west_edge = tie[3] - tie[0] * dlon;
    let north_edge = tie[4] + tie[1] * dlat;
    let half = if point { 0.0 } else { 0.5 };
    let (west, north) = (west_edge + half * dlon, north_edge - half * dlat);
    // Area: the pixels' extent. Point: each sample answers for the pixel to its south-east (a tile
    // of 3600 samples per degree covers its degree), so neighbouring tiles meet without a gap.
    let cover = [north_edge - rows as f64 * dlat, north_edge, west_edge, west_edge + cols as f64 * dlon];
    if !(cover[0] >= -90.0 - 1e-6 && cover[1] <= 90.0 + 1e-6 && cover[2] >= -360.0 && cover[3] <= 360.0) {
        return Err(RasterError::Extent { cover });
    }
    Ok(Raster {
        path: path.to_path_buf(),
        name: name.to_string(),
        format: Format::GeoTiff,
        north,
        west,
        dlat,
        dlon,
        rows,
        cols,
        cover,
        nodata,
        heights: OnceLock::new(),
    })
}

/// An `.hgt` tile's placement (its name gives the corner, its size the spacing).
fn open_hgt(path: &Path, file: &str, stem: &str, gz: bool) -> Result<Raster, DemError> {
    let (lat, lon) = parse_tile_name(stem).ok_or_else(|| DemError::Name(file.to_string()))?;
    let size = if gz { gzip_size(path) } else { std::fs::metadata(path).map(|m| m.len()).map_err(RasterError::Io) }
        .map_err(|source| DemError::Raster { file: file.to_string(), source })?;
    let n = hgt_samples(size).ok_or_else(|| DemError::Size { file: file.to_string(), size })?;
    let step = 1.0 / (n - 1) as f64;
    let (s, w) = (f64::from(lat), f64::from(lon));
    Ok(Raster {
        path: path.to_path_buf(),
        name: file.to_string(),
        format: if gz { Format::HgtGz } else { Format::Hgt },
        north: s + 1.0,
        west: w,
        dlat: step,
        dlon: step,
        rows: n,
        cols: n,
        cover: [s, s + 1.0, w, w + 1.0],
        nodata: None,
        heights: OnceLock::new(),
    })
}

/// Reads a raster's heights, checked.
fn read_raster(r: &Raster) -> Result<Heights, RasterError> {
    let heights = match r.format {
        Format::Hgt => Heights::I16(decode_hgt(&std::fs::read(&r.path).map_err(RasterError::Io)?)?),
        Format::HgtGz => {
            let packed = std::fs::read(&r.path).map_err(RasterError::Io)?;
            Heights::I16(decode_hgt(&gunzip(&packed, MAX_HGT_BYTES)?)?)
        }
        Format::GeoTiff => {
            let file = std::fs::File::open(&r.path).map_err(RasterError::Io)?;
            let mut d = tiff::decoder::Decoder::new(std::io::BufReader::new(file)).map_err(RasterError::Tiff)?;
            let h = match d.read_image().map_err(RasterError::Tiff)? {
                tiff::decoder::DecodingResult::I16(v) => Heights::I16(v),
                tiff::decoder::DecodingResult::F32(v) => Heights::F32(v),
                _ => return Err(RasterError::SampleType),
            };
            let k = (0..h.len()).map(|k| h.get(k, r.nodata));
            check_heights(k, r.cols)?;
            h
        }
    };
    if heights.len() != r.rows * r.cols {
        return Err(RasterError::SampleCount { found: heights.len(), expected: r.rows * r.cols });
    }
    Ok(heights)
}

impl Dem {
    /// Indexes the DEM rasters of a folder (other files are ignored) and its fetch index.
    pub fn open(dir: &Path, outside: OutsideDem) -> Result<Self, DemError> {
        let dir_error = |source| DemError::Dir { dir: dir.to_path_buf(), source };
        let entries = std::fs::read_dir(dir).map_err(dir_error)?;
        let mut rasters: Vec<Raster> = Vec::new();
        let mut names: Vec<(PathBuf, String)> = Vec::new();
        for entry in entries {
            let entry = entry.map_err(dir_error)?;
            names.push((entry.path(), entry.file_name().to_string_lossy().to_string()));
        }
        // In name order, so that where rasters overlap the first is the same on every machine.
        names.sort_by(|a, b| a.1.cmp(&b.1));
        for (path, file) in names {
            let lower = file.to_ascii_lowercase();
            if let Some(stem) = lower.strip_suffix(".hgt.gz") {
                rasters.push(open_hgt(&path, &file, stem, true)?);
            } else if let Some(stem) = lower.strip_suffix(".hgt") {
                rasters.push(open_hgt(&path, &file, stem, false)?);
            } else if lower.ends_with(".tif") || lower.ends_with(".tiff") {
                rasters.push(open_geotiff(&path, &file)?);
            }
        }
        let index = TileIndex::read(dir)?;
        let sea: Vec<(i32, i32)> = index.sea.iter().filter_map(|t| parse_tile_name(t)).collect();
        if rasters.is_empty() && sea.is_empty() {
            return Err(DemError::Empty);
        }
        // The box of degree squares that any raster or sea square touches.
        let (mut la0, mut la1, mut lo0, mut lo1) = (i32::MAX, i32::MIN, i32::MAX, i32::MIN);
        let inner = 1e-9;
        for r in &rasters {
            let [s, n, w, e] = r.cover;
            la0 = la0.min((s + inner).floor() as i32);
            la1 = la1.max((n - inner).floor() as i32);
            lo0 = lo0.min((w + inner).floor() as i32);
            lo1 = lo1.max((e - inner).floor() as i32);
        }
        for &(la, lo) in &sea {
            (la0, la1, lo0, lo1) = (la0.min(la), la1.max(la), lo0.min(lo), lo1.max(lo));
        }
        let (rows, cols) = ((la1 - la0 + 1) as usize, (lo1 - lo0 + 1) as usize);
        let mut cells: Vec<Cell> = (0..rows * cols).map(|_| Cell::default()).collect();
        for (k, r) in rasters.iter().enumerate() {
            let [s, n, w, e] = r.cover;
            for la in (s + inner).floor() as i32..=(n - inner).floor() as i32 {
                for lo in (w + inner).floor() as i32..=(e - inner).floor() as i32 {
                    cells[(la - la0) as usize * cols + (lo - lo0) as usize].rasters.push(k);
                }
            }
        }
        for (la, lo) in sea {
            cells[(la - la0) as usize * cols + (lo - lo0) as usize].sea = true;
        }
        Ok(Self { dir: dir.to_path_buf(), outside, lat0: la0, lon0: lo0, rows, cols, cells, rasters })
    }

    /// Number of rasters (tiles) in the folder.
    #[cfg(test)]
    pub fn tile_count(&self) -> usize {
        self.rasters.len()
    }

    /// The folder's elevation at a point (degrees; any longitude), m, bilinear in its cell; 0 m in
    /// a degree square the fetch index records as sea.
    pub fn elevation_m(&self, lat_deg: f64, lon_deg: f64) -> Result<f64, DemMiss> {
        let lon_deg = crate::environment::earth::normalize_lon_deg(lon_deg);
        let (ty, tx) = (lat_deg.floor(), lon_deg.floor());
        let no_tile = || DemMiss::NoTile { tile: tile_name(ty as i32, tx as i32), dir: self.dir.display().to_string() };
        if !lat_deg.is_finite() || !lon_deg.is_finite() {
            return Err(no_tile());
        }
        let (r, c) = (ty as i64 - self.lat0 as i64, tx as i64 - self.lon0 as i64);
        if !(0..self.rows as i64).contains(&r) || !(0..self.cols as i64).contains(&c) {
            return Err(no_tile());
        }
        let cell = &self.cells[r as usize * self.cols + c as usize];
        // A raster reaching past ±180° is asked at the longitude in its own frame.
        let found = cell.rasters.iter().map(|&k| &self.rasters[k]).find_map(|ra| {
            [lon_deg, lon_deg + 360.0, lon_deg - 360.0].into_iter().find(|&x| ra.covers(lat_deg, x)).map(|x| (ra, x))
        });
        let Some((raster, lon)) = found else {
            return if cell.sea { Ok(0.0) } else { Err(no_tile()) };
        };
        let heights = raster
            .heights
            .get_or_init(|| read_raster(raster).map_err(Arc::new))
            .as_ref()
            .map_err(|source| DemMiss::Read { path: raster.path.display().to_string(), source: source.clone() })?;
        let y = ((raster.north - lat_deg) / raster.dlat).clamp(0.0, (raster.rows - 1) as f64);
        let x = ((lon - raster.west) / raster.dlon).clamp(0.0, (raster.cols - 1) as f64);
        let i = (y.floor() as usize).min(raster.rows - 2);
        let j = (x.floor() as usize).min(raster.cols - 2);
        let (fy, fx) = (y - i as f64, x - j as f64);
        let n = raster.cols;
        let corners = [
            (i * n + j, (1.0 - fx) * (1.0 - fy)),
            (i * n + j + 1, fx * (1.0 - fy)),
            ((i + 1) * n + j, (1.0 - fx) * fy),
            ((i + 1) * n + j + 1, fx * fy),
        ];
        let (mut sum, mut weight) = (0.0, 0.0);
        for (k, w) in corners {
            if let Some(z) = heights.get(k, raster.nodata) {
                sum += w * z;
                weight += w;
            }
        }
        if weight > 1e-12 {
            Ok(sum / weight)
        } else {
            Err(DemMiss::Void { tile: raster.name.clone() })
        }
    }

    /// The ground elevation at a point, m: the folder's, or where it has none, sea level when
    /// `outside` says so (the miss otherwise: the caller's fallback or stop). A tile that cannot be
    /// read is a miss either way.
    pub fn ground_m(&self, lat_deg: f64, lon_deg: f64) -> Result<f64, DemMiss> {
        match (self.elevation_m(lat_deg, lon_deg), self.outside) {
            (Err(DemMiss::NoTile { .. } | DemMiss::Void { .. }), OutsideDem::SeaLevel) => Ok(0.0),
            (r, _) => r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_names_round_trip() {
        // SRTM naming: the south-west corner (NASA SRTM documentation).
        assert_eq!(tile_name(35, 122), "N35E122");
        assert_eq!(tile_name(-1, -78), "S01W078");
        assert_eq!(tile_name(0, -180), "N00W180");
        assert_eq!(parse_tile_name("s01w078"), Some((-1, -78)));
        assert_eq!(parse_tile_name("N90E000"), None);
        assert_eq!(parse_tile_name("N35E180"), None);
        assert_eq!(parse_tile_name("N35E12"), None);
        assert_eq!(parse_tile_name("S00E010"), None);
    }

    #[test]
    fn heights_outside_the_earths_range_are_refused_by_sample() {
        // A 121² tile, 0 m except 12 000 m at row 3, column 7 (k = 3·121 + 7).
        let mut v = vec![0i16; 121 * 121];
        v[3 * 121 + 7] = 12_000;
        let bytes: Vec<u8> = v.iter().flat_map(|z| z.to_be_bytes()).collect();
        let e = decode_hgt(&bytes).unwrap_err();
        assert!(matches!(e, RasterError::Height { value_m: 12000.0, row: 3, column: 7 }), "{e:?}");
        // −500 and 9000 are allowed, −501 is not; voids are.
        v[3 * 121 + 7] = 9000;
        v[0] = -500;
        v[1] = VOID;
        let bytes: Vec<u8> = v.iter().flat_map(|z| z.to_be_bytes()).collect();
        assert!(decode_hgt(&bytes).is_ok());
        v[0] = -501;
        let bytes: Vec<u8> = v.iter().flat_map(|z| z.to_be_bytes()).collect();
        let e = decode_hgt(&bytes).unwrap_err();
        assert!(matches!(e, RasterError::Height { value_m: -501.0, row: 0, column: 0 }), "{e:?}");
    }

    #[test]
    fn geokeys_are_read_from_the_directory() {
        // Header (version 1, revision 1.0, 2 keys), then GTModelType = 2, GTRasterType = 1 (area).
        let dir = [1, 1, 0, 2, 1024, 0, 1, 2, 1025, 0, 1, 1];
        assert_eq!(geotiff::key(&dir, 1024), Some(2));
        assert_eq!(geotiff::key(&dir, 1025), Some(1));
        assert_eq!(geotiff::key(&dir, 2048), None);
    }
}
