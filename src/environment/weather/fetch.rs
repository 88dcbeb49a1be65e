//! Downloading GFS forecasts for a flight (`zpb weather fetch`): the fields the GFS reader uses
//! ([`super::gfs`]: HGT, TMP, UGRD, VGRD on isobaric levels, plus the surface geopotential for the
//! ground) for a latitude/longitude box, one model run and a list of forecast hours, through the NOMADS
//! GRIB filter (`filter_gfs_0p25.pl?dir=%2Fgfs.YYYYMMDD%2FHH%2Fatmos&file=gfs.tHHz.pgrb2.0p25.fFFF&var_…=on&lev_…=on&subregion=&toplat=…`).
//!
//! Resumable and verified: each file is streamed into `NAME.part` and renamed to `NAME` only when it is
//! complete and verified (it decodes as GRIB2, holds every field on every level asked for, is valid at
//! run + hour, and its grid covers the launch and the box); a file already in place that verifies is
//! skipped, one that does not is fetched again. Timeouts, dropped connections, 5xx answers and bad
//! bodies are retried with a doubling wait; a 404 (or NOMADS' "data file is not present" page) is not.

use crate::environment::earth;
use crate::environment::time::{TimeParseError, UtcInstant};
use crate::environment::weather::gfs::{GfsFiles, GribError, GribProblem};
use crate::progress::Observer;
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// The NOMADS GRIB filter CGI folder (NCEP, <https://nomads.ncep.noaa.gov/>, "grib filter" service).
pub const NOMADS_FILTER_BASE: &str = "https://nomads.ncep.noaa.gov/cgi-bin";

/// Isobaric levels of the GFS pressure-level files, hPa, 1000 to 1 hPa (NCEP GFS pgrb2 product
/// inventory; the 1 hPa surface is at about 48 km, above any zero-pressure balloon's float).
pub const GFS_LEVELS_HPA: [f64; 31] = [
    1000.0, 975.0, 950.0, 925.0, 900.0, 850.0, 800.0, 750.0, 700.0, 650.0, 600.0, 550.0, 500.0, 450.0, 400.0, 350.0,
    300.0, 250.0, 200.0, 150.0, 100.0, 70.0, 50.0, 30.0, 20.0, 10.0, 7.0, 5.0, 3.0, 2.0, 1.0,
];

/// Isobaric levels of the GEFS 0.5° pressure-level files of the first set (`pgrb2a`, NOMADS filter
/// `filter_gefs_atmos_0p50a.pl`) holding HGT, TMP, UGRD and VGRD, hPa (NCEP GEFS v12 product
/// inventory; other levels are in the second set, `pgrb2b`, which zpb does not fetch).
pub const GEFS_LEVELS_HPA: [f64; 11] = [1000.0, 925.0, 850.0, 700.0, 500.0, 300.0, 250.0, 200.0, 100.0, 50.0, 10.0];

/// Members of the GEFS (v12): the control (0) and 30 perturbed members (1–30).
pub const GEFS_MEMBERS: u32 = 31;

/// The four variables the GFS reader uses (NOMADS `var_` names).
pub const GFS_VARIABLES: [&str; 4] = ["HGT", "TMP", "UGRD", "VGRD"];

/// Longest forecast hour of the GFS, h (NCEP: 384 h, 16 days).
pub const MAX_FORECAST_HOUR: u32 = 384;

/// Largest file accepted from the server, bytes (the GRIB2 reader's own cap).
const MAX_DOWNLOAD_BYTES: u64 = 1 << 30;

/// Mean length of one degree of latitude, km (mean Earth radius × π/180).
fn km_per_degree() -> f64 {
    earth::MEAN_RADIUS_M / 1000.0 * std::f64::consts::PI / 180.0
}

/// GFS grid spacing, one NOMADS filter each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resolution {
    /// 0.25° (`filter_gfs_0p25.pl`, files `gfs.tHHz.pgrb2.0p25.fFFF`).
    Deg0p25,
    /// 0.5° (`filter_gfs_0p50.pl`, files `gfs.tHHz.pgrb2full.0p50.fFFF`).
    Deg0p50,
    /// 1° (`filter_gfs_1p00.pl`, files `gfs.tHHz.pgrb2.1p00.fFFF`).
    Deg1p00,
}

impl Resolution {
    pub fn step_deg(self) -> f64 {
        match self {
            Resolution::Deg0p25 => 0.25,
            Resolution::Deg0p50 => 0.5,
            Resolution::Deg1p00 => 1.0,
        }
    }
    fn tag(self) -> &'static str {
        match self {
            Resolution::Deg0p25 => "0p25",
            Resolution::Deg0p50 => "0p50",
            Resolution::Deg1p00 => "1p00",
        }
    }
    /// The file name on the server for a run hour and forecast hour.
    fn server_file(self, run_hour: u32, forecast_hour: u32) -> String {
        let product = if self == Resolution::Deg0p50 { "pgrb2full" } else { "pgrb2" };
        format!("gfs.t{run_hour:02}z.{product}.{}.f{forecast_hour:03}", self.tag())
    }
}

/// A latitude/longitude box, degrees (west ≤ east, longitudes as given, may exceed ±180 by one turn).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoBox {
    pub south_deg: f64,
    pub north_deg: f64,
    pub west_deg: f64,
    pub east_deg: f64,
}

impl GeoBox {
    /// The box reaching `radius_km` from a point in every direction (a degree of latitude is
    /// 111.19 km on the mean sphere; of longitude that times the cosine of the box's latitude
    /// farthest from the equator), widened outward to whole grid steps and clipped to the poles. A
    /// box that would span the globe in longitude becomes the whole circle, 0–360.
    pub fn around(lat_deg: f64, lon_deg: f64, radius_km: f64, step_deg: f64) -> Self {
        let dlat = radius_km / km_per_degree();
        let south = ((lat_deg - dlat) / step_deg).floor() * step_deg;
        let north = ((lat_deg + dlat) / step_deg).ceil() * step_deg;
        let (south, north) = (south.max(-90.0), north.min(90.0));
        let widest = south.abs().max(north.abs()).to_radians().cos();
        let dlon = if widest > 1e-9 { radius_km / (km_per_degree() * widest) } else { 360.0 };
        if 2.0 * dlon >= 360.0 - step_deg {
            // The filter's whole circle (leftlon=0&rightlon=360).
            return GeoBox { south_deg: south, north_deg: north, west_deg: 0.0, east_deg: 360.0 };
        }
        let west = ((lon_deg - dlon) / step_deg).floor() * step_deg;
        let east = ((lon_deg + dlon) / step_deg).ceil() * step_deg;
        // Keep both edges in [-180, 360]: a box across 0° E in the 0–360 convention or across 180° in
        // the ±180 one is written in the other convention.
        let shift = if east > 360.0 {
            -360.0
        } else if west < -180.0 {
            360.0
        } else {
            0.0
        };
        GeoBox { south_deg: south, north_deg: north, west_deg: west + shift, east_deg: east + shift }
    }

    /// Checks the box's ranges; `option` names it in the message.
    pub fn check(&self, option: &'static str) -> Result<(), FetchError> {
        let ok = [self.south_deg, self.north_deg, self.west_deg, self.east_deg].iter().all(|v| v.is_finite())
            && (-90.0..=90.0).contains(&self.south_deg)
            && (-90.0..=90.0).contains(&self.north_deg)
            && self.south_deg < self.north_deg
            && (-180.0..=360.0).contains(&self.west_deg)
            && (-180.0..=360.0).contains(&self.east_deg)
            && self.west_deg < self.east_deg
            && self.east_deg - self.west_deg <= 360.0;
        if ok {
            Ok(())
        } else {
            Err(FetchError::Invalid {
                option,
                value: format!("{self}"),
                rule: "south < north in [-90, 90], west < east in [-180, 360], at most 360° wide".into(),
            })
        }
    }

    pub fn contains(&self, lat_deg: f64, lon_deg: f64) -> bool {
        let dlon = earth::lon_difference_deg(lon_deg, self.west_deg).rem_euclid(360.0);
        (self.south_deg..=self.north_deg).contains(&lat_deg) && dlon <= self.east_deg - self.west_deg
    }
}

impl std::fmt::Display for GeoBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.south_deg, self.north_deg, self.west_deg, self.east_deg)
    }
}

/// What to download and where.
#[derive(Debug, Clone, PartialEq)]
pub struct FetchRequest {
    /// Folder of the filter CGI, e.g. [`NOMADS_FILTER_BASE`] (a test server's `http://127.0.0.1:…`).
    pub base_url: String,
    pub resolution: Resolution,
    /// Model run (cycle) time: 00, 06, 12 or 18 UTC.
    pub run: UtcInstant,
    pub hours: Vec<u32>,
    /// Isobaric levels, hPa.
    pub levels_hpa: Vec<f64>,
    pub area: GeoBox,
    /// The launch point: the files must cover it.
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    pub out_dir: PathBuf,
    /// `None`: the GFS (deterministic); `Some(k)`: member k of the GEFS (0 the control `gec00`, 1–30
    /// the perturbed `gep01`…`gep30`), 0.5° only.
    pub ensemble_member: Option<u32>,
    /// Extra attempts after a failed one.
    pub retries: u32,
    /// Wait before the first retry, s; doubled before each next one.
    pub retry_wait_s: f64,
    /// Connect, response and per-read timeout, s.
    pub timeout_s: f64,
    /// Overall deadline of one attempt at one file, s: a server that trickles (every read within
    /// `timeout_s`, the whole file never) fails here.
    pub deadline_s: f64,
}

/// The default of [`FetchRequest::deadline_s`], s: half an hour for one file (a 0.25° global file of
/// the default levels is about 150 MB: 1.3 min at 2 MB/s, 21 min at 120 kB/s).
pub const DEFAULT_DEADLINE_S: f64 = 1800.0;

/// One file of a fetch.
#[derive(Debug)]
pub struct FetchedFile {
    pub forecast_hour: u32,
    pub valid_utc: String,
    pub url: String,
    /// The file's name in the output folder.
    pub name: String,
    pub bytes: u64,
    /// Already in place and verified: not downloaded again.
    pub skipped: bool,
    /// A file of that name was in place but did not verify (why); it was downloaded again.
    pub replaced: Option<VerifyError>,
}

/// Why a fetch failed. The download's own failure is part of the message (it comes before the URL
/// and the file it concerns), not a separate source.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FetchError {
    #[error("{option} = {value}: {rule}")]
    Invalid { option: &'static str, value: String, rule: String },
    #[error("--run = {value}: write a GFS cycle like 2026-12-13T00Z")]
    Run {
        value: String,
        #[source]
        source: TimeParseError,
    },
    /// `what` names the file: `GFS run 2026-12-13T00:00:00Z +3 h`.
    #[error("cannot download {what}: {failure}\n  from {url}")]
    Http { what: String, url: String, failure: Box<DownloadFailure> },
    #[error("{what} is refused: {failure} ({})\n  file `{path}`\n  from {url}", Attempts(*.attempts))]
    Verify { what: String, url: String, path: String, failure: Box<VerifyError>, attempts: u32 },
    #[error("cannot write `{path}`")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The DEM folder's index (`zpb terrain fetch` resumes from it).
    #[error(transparent)]
    Dem(#[from] crate::environment::terrain::DemError),
}

/// "after 1 attempt", "after 3 attempts".
struct Attempts(u32);

impl std::fmt::Display for Attempts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            1 => f.write_str("after 1 attempt"),
            n => write!(f, "after {n} attempts"),
        }
    }
}

/// Why a download failed: refused for good, or a transfer that failed on every attempt.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DownloadFailure {
    #[error("{0}")]
    Refused(Refusal),
    #[error("{error} ({})", Attempts(*.attempts))]
    Transfer { error: TransferError, attempts: u32 },
}

/// An answer that asking again will not change.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Refusal {
    #[error("HTTP 404 Not Found: the run {run} or forecast hour {hour} is not published (yet) or no longer kept (NOMADS keeps about 10 days)")]
    NotFound { run: UtcInstant, hour: u32 },
    #[error("HTTP {0}")]
    Status(u16),
    #[error("the answer is larger than {0} bytes; ask for a smaller box")]
    TooLarge(u64),
    #[error("{0}")]
    NotPresent(NotGrib),
}

/// Why one transfer failed (it is tried again).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TransferError {
    #[error("no complete answer within the deadline of {deadline_s} s (--deadline-s)")]
    Deadline { deadline_s: f64 },
    #[error("timed out after {after_s} s ({what:?})")]
    Timeout { after_s: f64, what: ureq::Timeout },
    #[error("the file did not arrive within the deadline of {deadline_s} s (--deadline-s): {bytes} bytes in {elapsed_s:.1} s")]
    DeadlinePassed { deadline_s: f64, bytes: u64, elapsed_s: f64 },
    #[error("host not found (no network, or a wrong --base-url)")]
    HostNotFound,
    #[error("connection refused (nothing listens there: check --base-url)")]
    ConnectionRefused,
    #[error("cannot resolve the host (no network, or a wrong --base-url): {0}")]
    Resolve(std::io::Error),
    #[error("the server closed the connection before answering ({0})")]
    Closed(std::io::Error),
    #[error("{0}")]
    Other(ureq::Error),
    #[error("HTTP {0} (server error)")]
    ServerError(u16),
    #[error("the transfer broke off after {bytes} bytes: {cause}")]
    BrokeOff { bytes: u64, cause: std::io::Error },
}

/// Why a downloaded file is not the one asked for.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VerifyError {
    #[error("{0}")]
    NotGrib(NotGrib),
    #[error("{}", .0.problem)]
    Grib(GribError),
    #[error("no complete HGT, TMP, UGRD and VGRD on the level(s) {} hPa (the file has {have} complete levels)", join_levels(.missing))]
    MissingLevels { missing: Vec<f64>, have: usize },
    #[error("message {message} is ensemble member {found}, not member {want}")]
    WrongMember { message: usize, found: u8, want: u32 },
    #[error("message {message} is no individual ensemble forecast (product template 4.{template}), not member {want}")]
    NotMember { message: usize, template: u16, want: u32 },
    #[error("valid at {found}, not at run + {hour} h = {want}")]
    ValidTime { found: UtcInstant, hour: u32, want: UtcInstant },
    #[error("the grid does not cover the launch point {lat_deg}, {lon_deg}")]
    Launch { lat_deg: f64, lon_deg: f64 },
    #[error("the grid does not cover the box {area} (point {lat_deg}, {lon_deg} is outside)")]
    Area { area: GeoBox, lat_deg: f64, lon_deg: f64 },
    /// A DEM tile that is not a complete SRTM tile in range (`zpb terrain fetch`: the DEM
    /// reader's error, with its sources in the message as the other failures have theirs).
    #[error("{}", Chain(.0))]
    Tile(crate::environment::terrain::RasterError),
    /// A 30″ tile (121² samples: the GLOBE layout zpb reads locally), where SRTM's are asked for.
    #[error("a 121² (30″) tile is not SRTM (1201² or 3601²)")]
    NotSrtm,
}

/// An error and its sources joined by ": ", for an error that is part of a message rather than its
/// source.
struct Chain<'a>(&'a (dyn std::error::Error + 'static));

impl std::fmt::Display for Chain<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)?;
        let mut next = self.0.source();
        while let Some(e) = next {
            write!(f, ": {e}")?;
            next = e.source();
        }
        Ok(())
    }
}

fn join_levels(levels: &[f64]) -> String {
    levels.iter().map(|l| format!("{l}")).collect::<Vec<_>>().join(", ")
}

/// What came instead of a GRIB2 file (NOMADS answers a missing run with an HTML page); `text` is
/// the page's title or first words.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum NotGrib {
    #[error("the server sent an empty file (nothing matched the request)")]
    Empty,
    #[error("the server has no such file: the run or forecast hour is not published (yet), or was removed ({text})")]
    NotPresent { text: String },
    #[error("not a GRIB2 file: the server sent text: {text}")]
    Text { text: String },
    #[error("not a GRIB2 file (it does not start with `GRIB`)")]
    Binary,
}

/// Reads a model run: `2026-12-13T00Z` (or a full RFC 3339 time) at 00, 06, 12 or 18 UTC.
pub fn parse_run(text: &str) -> Result<UtcInstant, FetchError> {
    let invalid = |rule: &str| FetchError::Invalid { option: "--run", value: text.to_string(), rule: rule.into() };
    let t = text.trim();
    let full = match t.strip_suffix('Z').or_else(|| t.strip_suffix('z')) {
        Some(head) if head.len() == 13 => format!("{head}:00Z"),
        _ => t.to_string(),
    };
    let run = UtcInstant::parse(&full).map_err(|source| FetchError::Run { value: text.to_string(), source })?;
    let seconds_of_day = run.unix_seconds().rem_euclid(86_400.0);
    if seconds_of_day % (6.0 * 3600.0) != 0.0 {
        return Err(invalid("GFS runs start at 00, 06, 12 and 18 UTC"));
    }
    Ok(run)
}

/// Formats a level for the filter's `lev_…_mb` names (`500`, `0.4`).
fn level_name(hpa: f64) -> String {
    format!("{hpa}")
}

impl FetchRequest {
    /// Checks the request's values (launch, levels, box, timing); the messages name the options.
    pub fn check(&self) -> Result<(), FetchError> {
        let invalid = |option, value: String, rule: &str| Err(FetchError::Invalid { option, value, rule: rule.into() });
        if !(self.launch_lat_deg.is_finite() && self.launch_lat_deg.abs() <= 90.0) {
            return invalid("--lat", self.launch_lat_deg.to_string(), "latitude in [-90, 90] degrees");
        }
        if !(self.launch_lon_deg.is_finite() && (-180.0..=360.0).contains(&self.launch_lon_deg)) {
            return invalid("--lon", self.launch_lon_deg.to_string(), "longitude in [-180, 360] degrees");
        }
        if self.levels_hpa.len() < 2 || self.levels_hpa.iter().any(|l| !(l.is_finite() && *l > 0.0 && *l <= 1100.0)) {
            return invalid(
                "--levels",
                format!("{:?}", self.levels_hpa),
                "at least 2 isobaric levels, each in (0, 1100] hPa",
            );
        }
        self.area.check("--box")?;
        if !self.area.contains(self.launch_lat_deg, self.launch_lon_deg) {
            return invalid("--box", self.area.to_string(), "the box must contain the launch point (--lat, --lon)");
        }
        if self.hours.is_empty()
            || self.hours.iter().any(|h| *h > MAX_FORECAST_HOUR)
            || self.hours.windows(2).any(|w| w[1] <= w[0])
        {
            return invalid("--hours", format!("{:?}", self.hours), "forecast hours in [0, 384], strictly increasing");
        }
        if !(self.timeout_s.is_finite() && self.timeout_s > 0.0 && self.timeout_s <= 3600.0) {
            return invalid("--timeout-s", self.timeout_s.to_string(), "seconds in (0, 3600]");
        }
        if !(self.deadline_s.is_finite() && self.deadline_s > 0.0 && self.deadline_s <= 86_400.0) {
            return invalid("--deadline-s", self.deadline_s.to_string(), "seconds in (0, 86400]");
        }
        if !(self.retry_wait_s.is_finite() && (0.0..=600.0).contains(&self.retry_wait_s)) {
            return invalid("--retry-wait-s", self.retry_wait_s.to_string(), "seconds in [0, 600]");
        }
        if let Some(k) = self.ensemble_member {
            if k >= GEFS_MEMBERS {
                return invalid("--members", k.to_string(), "GEFS members are 0 (the control) to 30");
            }
            if self.resolution != Resolution::Deg0p50 {
                return invalid(
                    "--grid",
                    self.resolution.tag().to_string(),
                    "the GEFS pressure-level files are on the 0.5° grid (0p50)",
                );
            }
        }
        if self.retries > 20 {
            return invalid("--retries", self.retries.to_string(), "at most 20");
        }
        Ok(())
    }

    fn run_fields(&self) -> (String, u32) {
        let (y, m, d, secs) = self.run.civil();
        (format!("{y:04}{m:02}{d:02}"), (secs / 3600.0).round() as u32)
    }

    /// The filter URL of one forecast hour.
    pub fn url(&self, forecast_hour: u32) -> String {
        let (day, hour) = self.run_fields();
        let base = self.base_url.trim_end_matches('/');
        let mut url = match self.ensemble_member {
            None => format!(
                "{base}/filter_gfs_{}.pl?dir=%2Fgfs.{day}%2F{hour:02}%2Fatmos&file={}",
                self.resolution.tag(),
                self.resolution.server_file(hour, forecast_hour)
            ),
            Some(k) => format!(
                "{base}/filter_gefs_atmos_0p50a.pl?dir=%2Fgefs.{day}%2F{hour:02}%2Fatmos%2Fpgrb2ap5&file={}.t{hour:02}z.pgrb2a.0p50.f{forecast_hour:03}",
                gefs_member_name(k)
            ),
        };
        for v in GFS_VARIABLES {
            url.push_str(&format!("&var_{v}=on"));
        }
        for l in &self.levels_hpa {
            url.push_str(&format!("&lev_{}_mb=on", level_name(*l)));
        }
        // The surface geopotential (HGT at the surface), so that levels below the ground can be told.
        url.push_str("&lev_surface=on");
        let a = &self.area;
        url.push_str(&format!(
            "&subregion=&toplat={}&leftlon={}&rightlon={}&bottomlat={}",
            a.north_deg, a.west_deg, a.east_deg, a.south_deg
        ));
        url
    }

    /// The name of one forecast hour's file in the output folder.
    pub fn file_name(&self, forecast_hour: u32) -> String {
        let (day, hour) = self.run_fields();
        match self.ensemble_member {
            None => format!("gfs.{day}.t{hour:02}z.{}.f{forecast_hour:03}.grib2", self.resolution.tag()),
            Some(k) => format!("gefs.{day}.t{hour:02}z.{}.0p50.f{forecast_hour:03}.grib2", gefs_member_name(k)),
        }
    }

    /// One file in words, for messages: `GFS run 2026-12-13T00:00:00Z +3 h`.
    fn what(&self, forecast_hour: u32) -> String {
        match self.ensemble_member {
            None => format!("GFS run {} +{forecast_hour} h", self.run),
            Some(k) => format!("GEFS run {} member {k} +{forecast_hour} h", self.run),
        }
    }

    fn valid_time(&self, forecast_hour: u32) -> UtcInstant {
        self.run.plus_seconds(f64::from(forecast_hour) * 3600.0)
    }

    /// Checks a downloaded file: GRIB2, every level asked for with all four fields, valid at run +
    /// hour, covering the launch and the box (within one grid step). The message says what is wrong.
    pub fn verify(&self, bytes: &[u8], forecast_hour: u32) -> Result<(), VerifyError> {
        if bytes.len() < 4 || &bytes[..4] != b"GRIB" {
            return Err(VerifyError::NotGrib(not_grib(bytes)));
        }
        let field = GfsFiles::read(vec![(String::new(), bytes.to_vec())]).map_err(VerifyError::Grib)?;
        if let Some(want) = self.ensemble_member {
            // Every field of a member's file is that member's (GRIB2 template 4.1's perturbation number).
            let fields = crate::environment::weather::grib2::fields(bytes).map_err(|e| {
                VerifyError::Grib(GribError { source_name: String::new(), problem: GribProblem::Unreadable(e) })
            })?;
            if let Some(f) = fields.iter().find(|f| f.perturbation.map(u32::from) != Some(want)) {
                return Err(match f.perturbation {
                    Some(found) => VerifyError::WrongMember { message: f.message, found, want },
                    None => VerifyError::NotMember { message: f.message, template: f.product_template, want },
                });
            }
        }
        let have = field.levels_pa();
        let missing: Vec<f64> =
            self.levels_hpa.iter().copied().filter(|l| !have.iter().any(|p| (p - *l * 100.0).abs() < 1e-3)).collect();
        if !missing.is_empty() {
            return Err(VerifyError::MissingLevels { missing, have: have.len() });
        }
        let want = self.valid_time(forecast_hour).unix_seconds();
        let (t0, t1) = field.time_span_unix_s();
        if t0 != want || t1 != want {
            return Err(VerifyError::ValidTime {
                found: UtcInstant::from_unix_seconds(t0),
                hour: forecast_hour,
                want: UtcInstant::from_unix_seconds(want),
            });
        }
        if !field.covers(self.launch_lat_deg, self.launch_lon_deg) {
            return Err(VerifyError::Launch { lat_deg: self.launch_lat_deg, lon_deg: self.launch_lon_deg });
        }
        // The box's corners, one grid step inside (the server snaps the box to its grid).
        let step = self.resolution.step_deg();
        let a = &self.area;
        let (s, n) = ((a.south_deg + step).min(self.launch_lat_deg), (a.north_deg - step).max(self.launch_lat_deg));
        let (w, e) = ((a.west_deg + step).min(self.launch_lon_deg), (a.east_deg - step).max(self.launch_lon_deg));
        for (lat, lon) in [(s, w), (s, e), (n, w), (n, e)] {
            if !field.covers(lat, lon) {
                return Err(VerifyError::Area { area: *a, lat_deg: lat, lon_deg: lon });
            }
        }
        Ok(())
    }
}

/// The GEFS file prefix of member `k`: `gec00` (the control), `gep01` … `gep30`.
fn gefs_member_name(k: u32) -> String {
    if k == 0 {
        "gec00".into()
    } else {
        format!("gep{k:02}")
    }
}

/// NOMADS' answer (status 200) for a file it does not have: an HTML page "data file is not present".
fn is_not_present_page(bytes: &[u8]) -> bool {
    !bytes.starts_with(b"GRIB")
        && String::from_utf8_lossy(&bytes[..bytes.len().min(600)]).to_lowercase().contains("not present")
}

/// What a body that is not GRIB2 is: NOMADS answers a missing run with an HTML page.
fn not_grib(bytes: &[u8]) -> NotGrib {
    if bytes.is_empty() {
        return NotGrib::Empty;
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(600)]).to_string();
    let text = head
        .split("<title>")
        .nth(1)
        .and_then(|t| t.split("</title>").next())
        .unwrap_or(&head)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let text: String = text.chars().take(200).collect();
    if is_not_present_page(bytes) {
        NotGrib::NotPresent { text }
    } else if head.chars().all(|c| !c.is_control() || c.is_whitespace()) {
        NotGrib::Text { text }
    } else {
        NotGrib::Binary
    }
}

/// How one attempt failed: the transfer (retried), the body's verification (retried: a body cut
/// short without a length looks like a bad file), or for good.
enum Attempt {
    Transfer(TransferError),
    Refused(VerifyError),
    Fatal(FetchError),
}

/// The HTTP(S) client: rustls on *ring* with Mozilla's roots. (rustls 0.23.48 deprecates the *ring*
/// provider only because it has no post-quantum key exchange; classic TLS 1.2/1.3 is what a public
/// data server needs, and aws-lc-rs, which has it, would add a cmake-built C library to every build.)
#[allow(deprecated)]
pub(crate) fn agent(timeout_s: f64, deadline_s: f64) -> ureq::Agent {
    let t = Some(Duration::from_secs_f64(timeout_s));
    let ring = rustls::crypto::ring::default_provider();
    let tls = ureq::tls::TlsConfig::builder().unversioned_rustls_crypto_provider(Arc::new(ring)).build();
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .user_agent(concat!("zpb/", env!("CARGO_PKG_VERSION")))
        .timeout_connect(t)
        .timeout_recv_response(t)
        .timeout_per_read(t)
        // The whole exchange, body included (ureq's global budget; per request of this agent).
        .timeout_global(Some(Duration::from_secs_f64(deadline_s)))
        .tls_config(tls)
        .build()
        .into()
}

/// The client's error in the words of a download (ureq's own for the rest).
pub(crate) fn describe(e: ureq::Error, timeout_s: f64, deadline_s: f64) -> TransferError {
    match e {
        ureq::Error::Timeout(ureq::Timeout::Global) => TransferError::Deadline { deadline_s },
        ureq::Error::Timeout(what) => TransferError::Timeout { after_s: timeout_s, what },
        ureq::Error::HostNotFound => TransferError::HostNotFound,
        ureq::Error::Io(io) if io.kind() == std::io::ErrorKind::ConnectionRefused => TransferError::ConnectionRefused,
        // (The resolver's failure has no kind of its own; its text is the only mark.)
        ureq::Error::Io(io) if io.to_string().contains("lookup address") => TransferError::Resolve(io),
        ureq::Error::Io(io)
            if matches!(io.kind(), std::io::ErrorKind::UnexpectedEof | std::io::ErrorKind::ConnectionReset) =>
        {
            TransferError::Closed(io)
        }
        other => TransferError::Other(other),
    }
}

/// One attempt at one file: download into `part`, verify, rename to `path`.
fn attempt(
    req: &FetchRequest,
    agent: &ureq::Agent,
    hour: u32,
    part: &Path,
    path: &Path,
    report: &dyn Fn(u64),
) -> Result<u64, Attempt> {
    let url = req.url(hour);
    let what = req.what(hour);
    let http = |refusal: Refusal| {
        Attempt::Fatal(FetchError::Http {
            what: what.clone(),
            url: url.clone(),
            failure: Box::new(DownloadFailure::Refused(refusal)),
        })
    };
    let io = |p: &Path, source| Attempt::Fatal(FetchError::Io { path: p.display().to_string(), source });
    let started = std::time::Instant::now();
    let mut response =
        agent.get(&url).call().map_err(|e| Attempt::Transfer(describe(e, req.timeout_s, req.deadline_s)))?;
    let status = response.status().as_u16();
    match status {
        200 => {}
        404 => return Err(http(Refusal::NotFound { run: req.run, hour })),
        500..=599 => return Err(Attempt::Transfer(TransferError::ServerError(status))),
        _ => return Err(http(Refusal::Status(status))),
    }
    let mut body = response.body_mut().with_config().limit(MAX_DOWNLOAD_BYTES + 1).reader();
    let mut file = std::fs::File::create(part).map_err(|e| io(part, e))?;
    let (mut bytes, mut buf, mut shown_mib) = (0u64, vec![0u8; 1 << 16], 0u64);
    loop {
        let n = match body.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(_) if started.elapsed().as_secs_f64() >= req.deadline_s => {
                let (deadline_s, elapsed_s) = (req.deadline_s, started.elapsed().as_secs_f64());
                return Err(Attempt::Transfer(TransferError::DeadlinePassed { deadline_s, bytes, elapsed_s }));
            }
            Err(cause) => return Err(Attempt::Transfer(TransferError::BrokeOff { bytes, cause })),
        };
        bytes += n as u64;
        if bytes > MAX_DOWNLOAD_BYTES {
            return Err(http(Refusal::TooLarge(MAX_DOWNLOAD_BYTES)));
        }
        file.write_all(&buf[..n]).map_err(|e| io(part, e))?;
        if bytes >> 20 > shown_mib {
            shown_mib = bytes >> 20;
            report(bytes);
        }
    }
    file.flush().and_then(|_| file.sync_all()).map_err(|e| io(part, e))?;
    drop(file);
    let data = std::fs::read(part).map_err(|e| io(part, e))?;
    if is_not_present_page(&data) {
        // Final, as a 404: asking again will not publish the run.
        return Err(http(Refusal::NotPresent(not_grib(&data))));
    }
    req.verify(&data, hour).map_err(Attempt::Refused)?;
    std::fs::rename(part, path).map_err(|e| io(path, e))?;
    Ok(bytes)
}

/// Downloads every forecast hour of the request into its folder, skipping files already complete and
/// verified. `observer` sees `files done/total` and the bytes of the file in flight.
pub fn fetch(req: &FetchRequest, observer: &dyn Observer) -> Result<Vec<FetchedFile>, FetchError> {
    req.check()?;
    let dir = &req.out_dir;
    std::fs::create_dir_all(dir).map_err(|source| FetchError::Io { path: dir.display().to_string(), source })?;
    let agent = agent(req.timeout_s, req.deadline_s);
    let total = req.hours.len();
    let what = if req.ensemble_member.is_some() { "GEFS files" } else { "GFS files" };
    let mut out = Vec::with_capacity(total);
    for (k, &hour) in req.hours.iter().enumerate() {
        let name = req.file_name(hour);
        let path = dir.join(&name);
        let part = dir.join(format!("{name}.part"));
        let url = req.url(hour);
        let valid_utc = req.valid_time(hour).to_string();
        let mut replaced = None;
        if let Ok(existing) = std::fs::read(&path) {
            match req.verify(&existing, hour) {
                Ok(()) => {
                    observer.progress(what, k + 1, Some(total), &format!("f{hour:03} already here"));
                    let bytes = existing.len() as u64;
                    out.push(FetchedFile { forecast_hour: hour, valid_utc, url, name, bytes, skipped: true, replaced });
                    continue;
                }
                Err(why) => replaced = Some(why),
            }
        }
        let report = |bytes: u64| {
            observer.progress(what, k, Some(total), &format!("f{hour:03} {:.1} MiB", bytes as f64 / 1048576.0))
        };
        observer.progress(what, k, Some(total), &format!("f{hour:03}"));
        // A failed attempt: the reason on the progress line, then the doubling wait.
        let retry = |why: &dyn std::fmt::Display, tries: &mut u32, wait: &mut f64| {
            *tries += 1;
            let detail = format!("f{hour:03}: {why}; retry {tries}/{} in {wait} s", req.retries);
            observer.progress(what, k, Some(total), &detail);
            std::thread::sleep(Duration::from_secs_f64(*wait));
            *wait *= 2.0;
        };
        let mut wait = req.retry_wait_s;
        let mut tries = 0;
        let bytes = loop {
            match attempt(req, &agent, hour, &part, &path, &report) {
                Ok(n) => break n,
                Err(Attempt::Fatal(e)) => {
                    let _ = std::fs::remove_file(&part);
                    return Err(e);
                }
                Err(Attempt::Transfer(error)) if tries >= req.retries => {
                    let _ = std::fs::remove_file(&part);
                    let failure = Box::new(DownloadFailure::Transfer { error, attempts: tries + 1 });
                    return Err(FetchError::Http { what: req.what(hour), url, failure });
                }
                Err(Attempt::Refused(failure)) if tries >= req.retries => {
                    let _ = std::fs::remove_file(&part);
                    let path = path.display().to_string();
                    let (failure, attempts) = (Box::new(failure), tries + 1);
                    return Err(FetchError::Verify { what: req.what(hour), url, path, failure, attempts });
                }
                Err(Attempt::Transfer(e)) => retry(&e, &mut tries, &mut wait),
                Err(Attempt::Refused(e)) => retry(&e, &mut tries, &mut wait),
            }
        };
        observer.progress(what, k + 1, Some(total), &format!("f{hour:03} done"));
        out.push(FetchedFile { forecast_hour: hour, valid_utc, url, name, bytes, skipped: false, replaced });
    }
    observer.finished(what);
    Ok(out)
}
