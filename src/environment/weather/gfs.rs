//! GFS forecasts in GRIB2: geopotential height, temperature and wind on isobaric levels, decoded once
//! (pure Rust, the `grib` crate) into a 4-D field the balloon flies through.
//!
//! At a point and time the field is interpolated bilinearly in latitude and longitude (periodic in
//! longitude on a global grid), then in the vertical through the column's own geopotential profile:
//! the level heights at the point are found by bisection, temperature and wind are linear in altitude
//! and ln P linear in altitude between the bracketing levels (the pressure gradient is the derivative
//! of that interpolant). Below the lowest level the lowest layer is extended; above the top level the
//! atmosphere blends into USSA-1976 as for soundings ([`super::blend_above_top`]) and the wind keeps
//! its top value. Successive forecast files are interpolated linearly in valid time; outside their
//! span the scenario's [`OutsideTime`] choice applies (checked when the scenario is read). The time
//! change of pressure at a fixed point is left out of Ṗ (forecast steps are hours apart).

use crate::environment::atmosphere::{AirState, Ussa1976, R_AIR_J_KG_K};
use crate::environment::earth;
use crate::environment::weather::blend_above_top;
use crate::environment::weather::grib2;
use crate::environment::weather::sounding::geometric_from_geopotential_m;
use crate::environment::wind::WindVector;
use serde::{Deserialize, Serialize};

/// What to do when the flight outlasts the forecast's valid times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsideTime {
    /// Refuse a scenario whose launch or time limit falls outside the valid times.
    Error,
    /// Hold the nearest forecast (a single file is a steady field).
    Hold,
}

/// What to do when the flight leaves the horizontal box of a regional forecast grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsideBox {
    /// The flight stops with an error where its track leaves the box.
    Error,
    /// The values at the box's nearest edge are held (with an `outside_weather_box` warning that
    /// says when and for how long).
    #[default]
    Hold,
}

/// GRIB2 product discipline 0 (meteorological), (category, number) of the four fields.
const HGT: (u8, u8) = (3, 5);
const TMP: (u8, u8) = (0, 0);
const UGRD: (u8, u8) = (2, 2);
const VGRD: (u8, u8) = (2, 3);
/// Fixed surface type 100: isobaric surface (Pa).
const ISOBARIC: u8 = 100;
/// Fixed surface type 1: ground or water surface (WMO GRIB2 code table 4.5); HGT there is the model's
/// surface geopotential height (its terrain).
const GROUND_SURFACE: u8 = 1;

/// One forecast time: per level (ascending altitude), four grids: geometric altitude, T, u, v; and
/// the model's ground (geometric altitude of the surface geopotential) when the file has it.
#[derive(Debug, Clone, PartialEq)]
struct Slice {
    unix_s: f64,
    /// The model run (GRIB2 section 1 reference time), Unix s, when the file gives it.
    reference_unix_s: Option<f64>,
    levels: Vec<[Vec<f32>; 4]>,
    surface_m: Option<Vec<f32>>,
}

/// A regular latitude/longitude grid: first point, signed steps, counts; `periodic` when it spans the
/// whole circle of longitude.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid {
    lat0: f64,
    dlat: f64,
    nlat: usize,
    lon0: f64,
    dlon: f64,
    nlon: usize,
    periodic: bool,
}

impl Grid {
    fn new(g: &grib2::LatLonGrid) -> Self {
        Grid {
            lat0: g.lat0_deg,
            dlat: g.dlat_deg,
            nlat: g.nj,
            lon0: g.lon0_deg,
            dlon: g.dlon_deg,
            nlon: g.ni,
            periodic: (g.dlon_deg.abs() * g.ni as f64 - 360.0).abs() < 1e-6,
        }
    }

    fn covers(&self, lat_deg: f64, lon_deg: f64) -> bool {
        let on = |f: f64, n: usize| (-1e-9..=(n - 1) as f64 + 1e-9).contains(&f);
        on((lat_deg - self.lat0) / self.dlat, self.nlat)
            && (self.periodic || on(earth::lon_difference_deg(lon_deg, self.lon0) / self.dlon, self.nlon))
    }

    fn same_as(&self, o: &Grid) -> bool {
        (self.nlon, self.nlat) == (o.nlon, o.nlat) && self.lat0 == o.lat0 && self.lon0 == o.lon0
    }
}

/// A decoded GFS field.
#[derive(Debug, Clone, PartialEq)]
pub struct GfsField {
    /// Pressure of each level, Pa, descending (ascending altitude).
    levels_pa: Vec<f64>,
    ln_levels: Vec<f64>,
    grid: Grid,
    slices: Vec<Slice>,
    standard: Ussa1976,
}

/// Why a GRIB2 file could not be used: the file (`source_name`) and what is wrong with it. The
/// problem is part of this message; its own cause (the decoder's error) is this error's source.
#[derive(Debug)]
pub struct GribError {
    pub source_name: String,
    pub problem: GribProblem,
}

impl std::fmt::Display for GribError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.source_name, self.problem)
    }
}

impl std::error::Error for GribError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(&self.problem)
    }
}

/// What is wrong with a GRIB2 file. `message` is the 1-based GRIB2 message number; `what` names
/// the field (`TMP at 500 hPa`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GribProblem {
    #[error("not a readable GRIB2 file")]
    Unreadable(#[source] grib2::MessageError),
    #[error("message {message} has no valid time")]
    NoValidTime { message: usize },
    #[error("one file must hold one forecast time (give successive forecast hours as separate files)")]
    SeveralTimes,
    #[error("message {message} is on a grid of template 3.{template} ({name}); only regular latitude/longitude grids (template 3.0, as GFS) are read")]
    GridTemplate { message: usize, template: u16, name: &'static str },
    #[error("message {message} is on a different grid ({ni}×{nj})")]
    DifferentGrid { message: usize, ni: usize, nj: usize },
    #[error("message {message}: {points} grid points for a {ni}×{nj} grid")]
    GridPoints { message: usize, points: usize, ni: usize, nj: usize },
    #[error("message {message} ({what}) cannot be unpacked")]
    Unpacking {
        message: usize,
        what: String,
        #[source]
        source: grib2::PackingError,
    },
    #[error("message {message} ({what}) cannot be decoded")]
    Undecodable {
        message: usize,
        what: String,
        #[source]
        source: grib::GribError,
    },
    #[error("message {message} ({what}) has {missing} missing grid points of {points}; zpb needs complete fields")]
    MissingPoints { message: usize, what: String, missing: usize, points: usize },
    #[error("message {message} ({what}) gives {values} values for {points} grid points")]
    ValueCount { message: usize, what: String, values: usize, points: usize },
    #[error("no geopotential height, temperature or wind on isobaric levels in the file")]
    NoFields,
    #[error("only {complete} isobaric levels have all of HGT, TMP, UGRD and VGRD; 2 are needed")]
    TooFewLevels { complete: usize },
    #[error("grid or levels differ from the first file")]
    Mismatch,
    #[error("a second file for the same valid time")]
    SameValidTime,
    #[error("no files given")]
    NoFiles,
    #[error("cannot make an ensemble member of it")]
    Member(#[source] grib2::write::MemberError),
}

/// GRIB2 grid definition template 3.0: regular latitude/longitude (WMO Manual on Codes, GRIB2
/// code table 3.1).
const LATLON_GRID_TEMPLATE: u16 = 0;

/// The names of the grid templates a user is likely to meet (code table 3.1), for messages.
fn grid_template_name(template: u16) -> &'static str {
    match template {
        1 => "rotated latitude/longitude",
        10 => "Mercator",
        20 => "polar stereographic",
        30 => "Lambert conformal, e.g. NAM, HRRR, WRF",
        40 => "Gaussian latitude/longitude",
        90 => "space view",
        _ => "see WMO code table 3.1",
    }
}

/// Where one grid's values come from: the file's bytes and the checked packing ([`grib2`]), or,
/// for the data representations [`grib2`] does not unpack (JPEG 2000, PNG, CCSDS), the values the
/// `grib` crate decoded when the file was read.
#[derive(Debug, Clone, PartialEq)]
enum Values {
    Packed(grib2::Plan),
    Decoded(Vec<f32>),
}

impl Values {
    fn get(&self, bytes: &[u8]) -> Vec<f32> {
        match self {
            Values::Packed(plan) => plan.values(bytes),
            Values::Decoded(v) => v.clone(),
        }
    }
}

/// One GRIB2 file read and checked for the GFS field: everything but the unpacking of its values.
#[derive(Debug, Clone, PartialEq)]
struct FileIndex {
    bytes: std::sync::Arc<Vec<u8>>,
    unix_s: f64,
    reference_unix_s: Option<f64>,
    /// Per level (descending pressure): HGT, TMP, UGRD, VGRD.
    levels: Vec<[Values; 4]>,
    surface: Option<Values>,
}

/// GRIB2 files (one forecast time each) read and checked for a GFS field, their values still packed:
/// [`GfsFiles::decode`] unpacks them and cannot fail. An ensemble keeps its members in this form and
/// unpacks a member when a flight first needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct GfsFiles {
    levels_pa: Vec<f64>,
    grid: Grid,
    files: Vec<FileIndex>,
}

/// The values of one field: checked ([`grib2::Unpacker`]) or, for other packings, decoded by the
/// `grib` crate; missing points are refused (the field must be complete).
fn field_values(f: &grib2::Field<'_>, bytes: &[u8], what: &str) -> Result<Values, GribProblem> {
    let message = f.message;
    let values = match grib2::Plan::new(f, bytes) {
        Some(Ok(plan)) if !plan.may_have_missing() => return Ok(Values::Packed(plan)),
        Some(Ok(plan)) => plan.values(bytes),
        Some(Err(source)) => return Err(GribProblem::Unpacking { message, what: what.into(), source }),
        None => decode_with_grib_crate(f).map_err(|source| GribProblem::Undecodable {
            message,
            what: what.into(),
            source,
        })?,
    };
    let missing = values.iter().filter(|v| !v.is_finite()).count();
    if missing > 0 {
        return Err(GribProblem::MissingPoints { message, what: what.into(), missing, points: values.len() });
    }
    if values.len() != f.points {
        return Err(GribProblem::ValueCount { message, what: what.into(), values: values.len(), points: f.points });
    }
    Ok(Values::Decoded(values))
}

/// Data representations other than 5.0, 5.2 and 5.3, through the `grib` crate (the one message:
/// the field is its submessage `f.submessage`, which the file's own reading found).
fn decode_with_grib_crate(f: &grib2::Field<'_>) -> Result<Vec<f32>, grib::GribError> {
    let g = grib::from_bytes(f.message_bytes.to_vec())?;
    let Some((_, sub)) = g.iter().nth(f.submessage) else { return Ok(Vec::new()) };
    let decoder = grib::Grib2SubmessageDecoder::from(sub)?;
    let values = decoder.dispatch()?.collect();
    Ok(values)
}

/// The variable (0 HGT, 1 TMP, 2 UGRD, 3 VGRD) of a field, or `None` for anything else.
fn variable(f: &grib2::Field<'_>) -> Option<usize> {
    if f.discipline != 0 {
        return None;
    }
    match (f.category, f.number) {
        HGT => Some(0),
        TMP => Some(1),
        UGRD => Some(2),
        VGRD => Some(3),
        _ => None,
    }
}

const NAMES: [&str; 4] = ["HGT", "TMP", "UGRD", "VGRD"];

/// Reads one file: its valid time, grid, complete levels and (optionally) surface height.
fn read_file(bytes: Vec<u8>) -> Result<(FileIndex, Vec<f64>, Grid), GribProblem> {
    let bytes = std::sync::Arc::new(bytes);
    let fields = grib2::fields(&bytes).map_err(GribProblem::Unreadable)?;
    let mut found: std::collections::BTreeMap<(i64, usize), &grib2::Field<'_>> = Default::default();
    let mut surface = None;
    let mut grid: Option<Grid> = None;
    let mut valid: Option<i64> = None;
    for f in &fields {
        let Some(var) = variable(f) else { continue };
        let ground = var == 0 && f.surface_type == GROUND_SURFACE;
        if f.surface_type != ISOBARIC && !ground {
            continue;
        }
        let message = f.message;
        let t = f.valid_unix_s.ok_or(GribProblem::NoValidTime { message })?;
        match valid {
            None => valid = Some(t),
            Some(v) if v != t => return Err(GribProblem::SeveralTimes),
            _ => {}
        }
        if f.grid_template != LATLON_GRID_TEMPLATE {
            return Err(GribProblem::GridTemplate {
                message,
                template: f.grid_template,
                name: grid_template_name(f.grid_template),
            });
        }
        // Template 3.0 always has its grid (`grib2` refuses the message otherwise).
        let Some(grid_of) = &f.grid else { continue };
        let g = Grid::new(grid_of);
        match &grid {
            None => grid = Some(g),
            Some(g0) if !g0.same_as(&g) => return Err(GribProblem::DifferentGrid { message, ni: g.nlon, nj: g.nlat }),
            _ => {}
        }
        if g.nlon * g.nlat != f.points {
            return Err(GribProblem::GridPoints { message, points: f.points, ni: g.nlon, nj: g.nlat });
        }
        if ground {
            surface = Some(f);
        } else {
            found.insert(((f.surface_value * 1000.0).round() as i64, var), f);
        }
    }
    let grid = grid.ok_or(GribProblem::NoFields)?;
    let mut levels: Vec<i64> = found.keys().map(|k| k.0).collect();
    levels.dedup();
    let mut complete: Vec<i64> = levels.into_iter().filter(|l| (0..4).all(|v| found.contains_key(&(*l, v)))).collect();
    if complete.len() < 2 {
        return Err(GribProblem::TooFewLevels { complete: complete.len() });
    }
    // Descending pressure = ascending altitude.
    complete.sort_by(|a, b| b.cmp(a));
    let mut index_levels = Vec::with_capacity(complete.len());
    for l in &complete {
        let hpa = *l as f64 / 100_000.0;
        let one = |v: usize| field_values(found[&(*l, v)], &bytes, &format!("{} at {hpa} hPa", NAMES[v]));
        index_levels.push([one(0)?, one(1)?, one(2)?, one(3)?]);
    }
    // Optional: a surface height that cannot be read is left out, not an error.
    let surface = surface.and_then(|f| field_values(f, &bytes, "surface HGT").ok());
    let reference_unix_s = fields.iter().find_map(|f| f.reference_unix_s).map(|r| r as f64);
    let pressures = complete.iter().map(|l| *l as f64 / 1000.0).collect();
    let index = FileIndex { unix_s: valid.unwrap_or(0) as f64, reference_unix_s, levels: index_levels, surface, bytes };
    Ok((index, pressures, grid))
}

impl GfsFiles {
    /// Reads and checks one or more GRIB2 files (one forecast time each; `names` label the bytes in
    /// messages): the same grid and levels in each, one file per valid time.
    pub fn read(files: Vec<(String, Vec<u8>)>) -> Result<Self, GribError> {
        let mut out: Option<GfsFiles> = None;
        for (name, bytes) in files {
            let fail = |problem: GribProblem| GribError { source_name: name.clone(), problem };
            let (file, levels_pa, grid) = read_file(bytes).map_err(fail)?;
            match &mut out {
                None => out = Some(GfsFiles { levels_pa, grid, files: vec![file] }),
                Some(f) => {
                    if levels_pa != f.levels_pa || !grid.same_as(&f.grid) {
                        return Err(fail(GribProblem::Mismatch));
                    }
                    if f.files.iter().any(|s| s.unix_s == file.unix_s) {
                        return Err(fail(GribProblem::SameValidTime));
                    }
                    f.files.push(file);
                }
            }
        }
        let mut f = out.ok_or_else(|| GribError { source_name: "gfs".into(), problem: GribProblem::NoFiles })?;
        f.files.sort_by(|a, b| a.unix_s.total_cmp(&b.unix_s));
        Ok(f)
    }

    /// Valid times covered (first, last), Unix seconds.
    pub fn time_span_unix_s(&self) -> (f64, f64) {
        (self.files[0].unix_s, self.files[self.files.len() - 1].unix_s)
    }

    #[cfg_attr(not(feature = "fetch"), allow(dead_code, reason = "read by `fetch` (verifying downloads)"))]
    /// Pressure levels, Pa, descending.
    pub fn levels_pa(&self) -> &[f64] {
        &self.levels_pa
    }

    /// Whether a point lies on the grid (always true in longitude on a global grid).
    pub fn covers(&self, lat_deg: f64, lon_deg: f64) -> bool {
        self.grid.covers(lat_deg, lon_deg)
    }

    /// Unpacks every value (on the calling thread).
    pub fn decode(&self) -> GfsField {
        self.assemble(self.files.iter().map(decode_file).collect())
    }

    /// Unpacks every value, the grids in parallel (rayon). Not for use inside a lazily initialised
    /// cell: a rayon worker waiting on its own cell could deadlock.
    pub fn decode_parallel(&self) -> GfsField {
        use rayon::prelude::*;
        self.assemble(self.files.par_iter().map(decode_file_parallel).collect())
    }

    fn assemble(&self, slices: Vec<Slice>) -> GfsField {
        GfsField {
            ln_levels: self.levels_pa.iter().map(|p| p.ln()).collect(),
            levels_pa: self.levels_pa.clone(),
            grid: self.grid,
            slices,
            standard: Ussa1976::default(),
        }
    }
}

/// Geometric altitude from geopotential height, per point.
fn geometric(values: Vec<f32>) -> Vec<f32> {
    values.into_iter().map(|h| geometric_from_geopotential_m(f64::from(h)) as f32).collect()
}

/// One grid of a file, unpacked (geopotential heights made geometric).
fn unpack(file: &FileIndex, level: usize, var: usize) -> Vec<f32> {
    let v = file.levels[level][var].get(&file.bytes);
    if var == 0 {
        geometric(v)
    } else {
        v
    }
}

fn decode_file(file: &FileIndex) -> Slice {
    let levels = (0..file.levels.len()).map(|k| std::array::from_fn(|var| unpack(file, k, var))).collect();
    finish_slice(file, levels)
}

fn decode_file_parallel(file: &FileIndex) -> Slice {
    use rayon::prelude::*;
    let grids: Vec<Vec<f32>> = (0..file.levels.len() * 4).into_par_iter().map(|i| unpack(file, i / 4, i % 4)).collect();
    let mut it = grids.into_iter();
    let levels =
        (0..file.levels.len()).map(|_| std::array::from_fn(|_| it.next().expect("four grids per level"))).collect();
    finish_slice(file, levels)
}

fn finish_slice(file: &FileIndex, levels: Vec<[Vec<f32>; 4]>) -> Slice {
    Slice {
        unix_s: file.unix_s,
        reference_unix_s: file.reference_unix_s,
        levels,
        surface_m: file.surface.as_ref().map(|s| geometric(s.get(&file.bytes))),
    }
}

impl GfsField {
    /// Decodes one or more GRIB2 files (one forecast time each) into a field; `names` label the bytes
    /// in messages.
    pub fn from_files(files: Vec<(String, Vec<u8>)>) -> Result<Self, GribError> {
        Ok(GfsFiles::read(files)?.decode_parallel())
    }

    #[cfg(test)]
    /// A field from functions: `value(time index, level index, lat°, lon°)` gives [geometric altitude m,
    /// T K, u, v] at each grid point of a regular grid (`(first, step, count)` in latitude and
    /// longitude). For synthetic fields in tests and for data from other sources.
    pub fn from_fn(
        levels_pa: Vec<f64>,
        lat: (f64, f64, usize),
        lon: (f64, f64, usize),
        times_unix_s: Vec<f64>,
        value: impl Fn(usize, usize, f64, f64) -> [f64; 4],
    ) -> Self {
        let slices = times_unix_s
            .iter()
            .enumerate()
            .map(|(ti, &unix_s)| Slice {
                unix_s,
                levels: (0..levels_pa.len())
                    .map(|k| {
                        let mut grids: [Vec<f32>; 4] = Default::default();
                        for j in 0..lat.2 {
                            for i in 0..lon.2 {
                                let v = value(ti, k, lat.0 + j as f64 * lat.1, lon.0 + i as f64 * lon.1);
                                for (g, x) in grids.iter_mut().zip(v) {
                                    g.push(x as f32);
                                }
                            }
                        }
                        grids
                    })
                    .collect(),
                surface_m: None,
                reference_unix_s: None,
            })
            .collect();
        let grid = grib2::LatLonGrid {
            ni: lon.2,
            nj: lat.2,
            lat0_deg: lat.0,
            lon0_deg: lon.0,
            dlat_deg: lat.1,
            dlon_deg: lon.1,
        };
        GfsField {
            ln_levels: levels_pa.iter().map(|p| p.ln()).collect(),
            levels_pa,
            grid: Grid::new(&grid),
            slices,
            standard: Ussa1976::default(),
        }
    }

    /// Valid times covered (first, last), Unix seconds.
    pub fn time_span_unix_s(&self) -> (f64, f64) {
        (self.slices[0].unix_s, self.slices[self.slices.len() - 1].unix_s)
    }

    /// The latest model run (GRIB2 reference time) among the files, Unix s; `None` for a field built
    /// from functions.
    pub fn latest_run_unix_s(&self) -> Option<f64> {
        self.slices.iter().filter_map(|s| s.reference_unix_s).reduce(f64::max)
    }

    #[cfg(test)]
    /// Pressure levels, Pa, descending.
    pub fn levels_pa(&self) -> &[f64] {
        &self.levels_pa
    }

    /// Whether a point lies on the grid (always true in longitude on a global grid).
    pub fn covers(&self, lat_deg: f64, lon_deg: f64) -> bool {
        self.grid.covers(lat_deg, lon_deg)
    }

    /// Whether the grid goes round the globe in longitude (then only its latitude span bounds it).
    pub fn is_global(&self) -> bool {
        self.grid.periodic
    }

    /// The grid's box: (south, north, west, east) degrees (west/east meaningless on a global grid).
    pub fn bounds_deg(&self) -> [f64; 4] {
        let g = &self.grid;
        let (a, b) = (g.lat0, g.lat0 + (g.nlat - 1) as f64 * g.dlat);
        let (w, e) = (g.lon0, g.lon0 + (g.nlon - 1) as f64 * g.dlon);
        [a.min(b), a.max(b), w.min(e), w.max(e)]
    }

    /// How far inside the grid's box a point is, degrees (negative outside): the smallest distance
    /// to an edge, in latitude or longitude degrees. For the event that stops a flight leaving it.
    pub fn box_margin_deg(&self, lat_deg: f64, lon_deg: f64) -> f64 {
        let [s, n, w, e] = self.bounds_deg();
        let lat = (lat_deg - s).min(n - lat_deg);
        if self.grid.periodic {
            return lat.min(90.0);
        }
        let x = earth::lon_difference_deg(lon_deg, w);
        lat.min(x).min(e - w - x)
    }

    /// Whether a forecast slice has the model's surface height.
    pub fn has_orography(&self) -> bool {
        self.slices.iter().any(|s| s.surface_m.is_some())
    }

    /// The model's ground (orography; the same at every forecast time, so from the first slice that
    /// has it), bilinear between grid points and held at a regional grid's edges; None without one.
    pub fn orography_m(&self, lat_deg: f64, lon_deg: f64) -> Option<f64> {
        let s = self.slices.iter().find_map(|s| s.surface_m.as_ref())?;
        let c = self.corners(lat_deg, lon_deg);
        Some(c.iter().map(|&(i, w)| w * f64::from(s[i])).sum())
    }

    /// Bilinear corner indices and weights at a point (clamped to the grid's edges).
    fn corners(&self, lat_deg: f64, lon_deg: f64) -> [(usize, f64); 4] {
        let g = &self.grid;
        let fj = ((lat_deg - g.lat0) / g.dlat).clamp(0.0, (g.nlat - 1) as f64);
        let j0 = fj.floor().min((g.nlat - 2) as f64) as usize;
        let wj = fj - j0 as f64;
        let (i0, i1, wi) = if g.periodic {
            let fi = ((lon_deg - g.lon0) / g.dlon).rem_euclid(g.nlon as f64);
            let i0 = (fi.floor() as usize).min(g.nlon - 1);
            (i0, (i0 + 1) % g.nlon, fi - i0 as f64)
        } else {
            let fi = (earth::lon_difference_deg(lon_deg, g.lon0) / g.dlon).clamp(0.0, (g.nlon - 1) as f64);
            let i0 = (fi.floor() as usize).min(g.nlon - 2);
            (i0, i0 + 1, fi - i0 as f64)
        };
        let row = |j: usize| j * g.nlon;
        [
            (row(j0) + i0, (1.0 - wj) * (1.0 - wi)),
            (row(j0) + i1, (1.0 - wj) * wi),
            (row(j0 + 1) + i0, wj * (1.0 - wi)),
            (row(j0 + 1) + i1, wj * wi),
        ]
    }

    /// Air and wind of one forecast slice at a point.
    fn column(&self, slice: &Slice, c: &[(usize, f64); 4], z: f64) -> (AirState, WindVector) {
        let at = |k: usize, var: usize| c.iter().map(|&(i, w)| w * f64::from(slice.levels[k][var][i])).sum::<f64>();
        let n = self.levels_pa.len();
        let top_z = at(n - 1, 0);
        if z >= top_z {
            let air = blend_above_top(&self.standard, top_z, at(n - 1, 1), self.ln_levels[n - 1], z);
            return (air, WindVector { east_m_s: at(n - 1, 2), north_m_s: at(n - 1, 3) });
        }
        // Bisection for the layer [k, k+1] holding z (lowest layer extended below).
        let (mut lo, mut hi) = (0usize, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if at(mid, 0) <= z {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (z0, z1) = (at(lo, 0), at(hi, 0));
        let w = (z - z0) / (z1 - z0);
        let lerp = |var| {
            let a = at(lo, var);
            a + w * (at(hi, var) - a)
        };
        let slope = (self.ln_levels[hi] - self.ln_levels[lo]) / (z1 - z0);
        let t = lerp(1);
        let p = (self.ln_levels[lo] + slope * (z - z0)).exp();
        let air = AirState {
            temperature_k: t,
            pressure_pa: p,
            density_kg_m3: p / (R_AIR_J_KG_K * t),
            pressure_gradient_pa_m: p * slope,
        };
        (air, WindVector { east_m_s: lerp(2), north_m_s: lerp(3) })
    }

    /// Air and wind at a time (Unix s) and place.
    pub fn at(&self, unix_s: f64, lat_deg: f64, lon_deg: f64, altitude_m: f64) -> (AirState, WindVector) {
        let c = self.corners(lat_deg, lon_deg);
        let k = self.slices.partition_point(|s| s.unix_s <= unix_s);
        if k == 0 || k >= self.slices.len() {
            let s = &self.slices[k.min(self.slices.len() - 1)];
            return self.column(s, &c, altitude_m);
        }
        let (a, b) = (&self.slices[k - 1], &self.slices[k]);
        let w = (unix_s - a.unix_s) / (b.unix_s - a.unix_s);
        let (aa, wa) = self.column(a, &c, altitude_m);
        let (ab, wb) = self.column(b, &c, altitude_m);
        let mix = |x: f64, y: f64| x + w * (y - x);
        let t = mix(aa.temperature_k, ab.temperature_k);
        let p = mix(aa.pressure_pa.ln(), ab.pressure_pa.ln()).exp();
        (
            AirState {
                temperature_k: t,
                pressure_pa: p,
                density_kg_m3: p / (R_AIR_J_KG_K * t),
                pressure_gradient_pa_m: mix(
                    aa.pressure_gradient_pa_m / aa.pressure_pa,
                    ab.pressure_gradient_pa_m / ab.pressure_pa,
                ) * p,
            },
            WindVector { east_m_s: mix(wa.east_m_s, wb.east_m_s), north_m_s: mix(wa.north_m_s, wb.north_m_s) },
        )
    }

    /// The model's ground (geometric altitude of the surface geopotential, bilinear between grid
    /// points) at a place, from the forecast slice at or before `unix_s`; `None` when the file has no
    /// surface height.
    pub fn surface_altitude_m(&self, unix_s: f64, lat_deg: f64, lon_deg: f64) -> Option<f64> {
        let c = self.corners(lat_deg, lon_deg);
        let k = self.slices.partition_point(|s| s.unix_s <= unix_s).clamp(1, self.slices.len()) - 1;
        let s = self.slices[k].surface_m.as_ref()?;
        Some(c.iter().map(|&(i, w)| w * f64::from(s[i])).sum())
    }

    /// The level heights and values at a grid-exact or interpolated point, per level: (pressure Pa,
    /// geometric altitude m, T K, u, v), for `zpb weather`.
    pub fn levels_at(&self, unix_s: f64, lat_deg: f64, lon_deg: f64) -> Vec<(f64, f64, f64, f64, f64)> {
        let c = self.corners(lat_deg, lon_deg);
        let k = self.slices.partition_point(|s| s.unix_s <= unix_s).clamp(1, self.slices.len()) - 1;
        let s = &self.slices[k];
        let at = |k: usize, var: usize| c.iter().map(|&(i, w)| w * f64::from(s.levels[k][var][i])).sum::<f64>();
        (0..self.levels_pa.len()).map(|k| (self.levels_pa[k], at(k, 0), at(k, 1), at(k, 2), at(k, 3))).collect()
    }
}
