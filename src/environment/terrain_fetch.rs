//! Downloading DEM tiles for a flight (`zpb terrain fetch`): the 1° tiles of the SRTM-format open
//! terrain tiles in the public "skadi" layout (`BASE/N39/N39E105.hgt.gz`, as the terrain-tile
//! buckets serve them), for a latitude/longitude box.
//!
//! Each tile is unpacked and verified (1201² or 3601² big-endian int16 samples, every height in the
//! DEM range or a void, [`terrain::decode_hgt`]) before it takes its name `N39E105.hgt` (written as
//! `N39E105.hgt.part`, then renamed): a tile already in place that verifies is kept, one that does
//! not is fetched again. A tile the server does not have (HTTP 404 or 403: the sea) is recorded as
//! sea level in the folder's index ([`TileIndex`], `zpb-terrain.json`) and not asked for again.
//! Timeouts, dropped connections, 5xx answers and bad bodies are retried with a doubling wait,
//! with the HTTP client of `zpb weather fetch`.

use crate::environment::terrain::{decode_hgt, gunzip, tile_name, TileIndex, INDEX_FILE};
use crate::environment::weather::fetch::{
    agent, describe, DownloadFailure, FetchError, GeoBox, Refusal, TransferError, VerifyError,
};
use crate::progress::Observer;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The public terrain tiles in the skadi layout (the "Terrain Tiles" open dataset on AWS).
pub const SKADI_BASE: &str = "https://s3.amazonaws.com/elevation-tiles-prod/skadi";

/// Largest packed tile accepted from the server, bytes (a 1″ tile packs to well under this).
const MAX_PACKED_BYTES: u64 = 64 << 20;

/// Most tiles one fetch may ask for (a box of 30° × 30°).
pub const MAX_TILES: usize = 900;

/// What to download and where.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainRequest {
    /// The skadi folder, e.g. [`SKADI_BASE`] (a test server's `http://127.0.0.1:…`).
    pub base_url: String,
    pub area: GeoBox,
    pub out_dir: PathBuf,
    pub retries: u32,
    pub retry_wait_s: f64,
    pub timeout_s: f64,
    pub deadline_s: f64,
}

/// What became of one tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TileStatus {
    /// Downloaded and verified now.
    Fetched,
    /// Already in the folder and verified.
    Kept,
    /// The server has none (sea); recorded in the index.
    Sea,
}

/// One tile of a fetch.
#[derive(Debug, Clone, PartialEq)]
pub struct FetchedTile {
    pub tile: String,
    pub status: TileStatus,
    /// Bytes written (0 for sea).
    pub bytes: u64,
}

impl TerrainRequest {
    /// The degree squares (south-west corners) the box touches, south to north, west to east.
    pub fn tiles(&self) -> Vec<(i32, i32)> {
        let b = &self.area;
        let (s, n) = (b.south_deg.floor() as i32, (b.north_deg.ceil() as i32 - 1).max(b.south_deg.floor() as i32));
        let (w, e) = (b.west_deg.floor() as i32, (b.east_deg.ceil() as i32 - 1).max(b.west_deg.floor() as i32));
        let mut out = Vec::new();
        for la in s.clamp(-90, 89)..=n.clamp(-90, 89) {
            for lo in w..=e {
                let lo = (lo + 180).rem_euclid(360) - 180;
                if !out.contains(&(la, lo)) {
                    out.push((la, lo));
                }
            }
        }
        out
    }

    pub fn check(&self) -> Result<(), FetchError> {
        self.area.check("--box")?;
        let n = self.tiles().len();
        if n > MAX_TILES {
            return Err(FetchError::Invalid {
                option: "--box",
                value: self.area.to_string(),
                rule: format!("covers {n} tiles of 1°, more than {MAX_TILES}; fetch a smaller box"),
            });
        }
        let positive = |option, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FetchError::Invalid {
                    option,
                    value: v.to_string(),
                    rule: "must be a positive number of seconds".into(),
                })
            }
        };
        positive("--timeout-s", self.timeout_s)?;
        positive("--deadline-s", self.deadline_s)?;
        if !(self.retry_wait_s.is_finite() && self.retry_wait_s >= 0.0) {
            return Err(FetchError::Invalid {
                option: "--retry-wait-s",
                value: self.retry_wait_s.to_string(),
                rule: "must be a number of seconds >= 0".into(),
            });
        }
        Ok(())
    }

    /// The tile's address: `BASE/N39/N39E105.hgt.gz`.
    pub fn url(&self, tile: &str) -> String {
        format!("{}/{}/{tile}.hgt.gz", self.base_url.trim_end_matches('/'), &tile[..3])
    }
}

/// How one attempt ended.
enum Attempt {
    Got(Vec<i16>, u64),
    Missing,
    Transfer(TransferError),
    Refused(VerifyError),
    Fatal(FetchError),
}

fn attempt(req: &TerrainRequest, agent: &ureq::Agent, tile: &str) -> Attempt {
    let url = req.url(tile);
    let mut response = match agent.get(&url).call() {
        Ok(r) => r,
        Err(e) => return Attempt::Transfer(describe(e, req.timeout_s, req.deadline_s)),
    };
    match response.status().as_u16() {
        200 => {}
        // The skadi buckets answer 403 (S3 without listing rights) or 404 for a square without a tile.
        403 | 404 => return Attempt::Missing,
        s @ 500..=599 => return Attempt::Transfer(TransferError::ServerError(s)),
        s => {
            return Attempt::Fatal(FetchError::Http {
                what: format!("terrain tile {tile}"),
                url,
                failure: Box::new(DownloadFailure::Refused(Refusal::Status(s))),
            })
        }
    }
    let mut packed = Vec::new();
    let read = response.body_mut().with_config().limit(MAX_PACKED_BYTES).reader().read_to_end(&mut packed);
    if let Err(cause) = read {
        return Attempt::Transfer(TransferError::BrokeOff { bytes: packed.len() as u64, cause });
    }
    let unpacked = match gunzip(&packed, 2 * 3601 * 3601) {
        Ok(b) => b,
        Err(why) => return Attempt::Refused(VerifyError::Tile(why)),
    };
    match decode_hgt(&unpacked) {
        Ok(v) if v.len() == 121 * 121 => Attempt::Refused(VerifyError::NotSrtm),
        Ok(v) => Attempt::Got(v, unpacked.len() as u64),
        Err(why) => Attempt::Refused(VerifyError::Tile(why)),
    }
}

/// Writes `bytes` to `path` through `path.part` (renamed when complete).
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FetchError> {
    let part = PathBuf::from(format!("{}.part", path.display()));
    let io = |p: &Path, source| FetchError::Io { path: p.display().to_string(), source };
    std::fs::write(&part, bytes).map_err(|e| io(&part, e))?;
    std::fs::rename(&part, path).map_err(|e| io(path, e))
}

/// Whether a tile file in place is complete and in range.
fn verify_existing(path: &Path) -> Option<u64> {
    let bytes = std::fs::read(path).ok()?;
    let v = decode_hgt(&bytes).ok()?;
    Some(2 * v.len() as u64)
}

/// Downloads every tile of the box into the folder (resumable: verified tiles and recorded sea
/// squares are kept), then writes the index. `observer` sees `tiles done/total`.
pub fn fetch_tiles(req: &TerrainRequest, observer: &dyn Observer) -> Result<Vec<FetchedTile>, FetchError> {
    req.check()?;
    let dir = &req.out_dir;
    std::fs::create_dir_all(dir).map_err(|source| FetchError::Io { path: dir.display().to_string(), source })?;
    let mut index = TileIndex::read(dir)?;
    index.source = req.base_url.clone();
    let agent = agent(req.timeout_s, req.deadline_s);
    let tiles = req.tiles();
    let total = tiles.len();
    let what = "terrain tiles";
    let mut out = Vec::with_capacity(total);
    for (k, (la, lo)) in tiles.into_iter().enumerate() {
        let tile = tile_name(la, lo);
        let path = dir.join(format!("{tile}.hgt"));
        if index.sea.contains(&tile) {
            observer.progress(what, k + 1, Some(total), &format!("{tile}: sea (recorded)"));
            out.push(FetchedTile { tile, status: TileStatus::Sea, bytes: 0 });
            continue;
        }
        if let Some(bytes) = verify_existing(&path) {
            observer.progress(what, k + 1, Some(total), &format!("{tile} already here"));
            if !index.land.contains(&tile) {
                index.land.push(tile.clone());
            }
            out.push(FetchedTile { tile, status: TileStatus::Kept, bytes });
            continue;
        }
        observer.progress(what, k, Some(total), &tile);
        let retry = |why: &dyn std::fmt::Display, tries: &mut u32, wait: &mut f64| {
            *tries += 1;
            observer.progress(
                what,
                k,
                Some(total),
                &format!("{tile}: {why}; retry {tries}/{} in {wait} s", req.retries),
            );
            std::thread::sleep(Duration::from_secs_f64(*wait));
            *wait *= 2.0;
        };
        let (mut wait, mut tries) = (req.retry_wait_s, 0);
        let url = req.url(&tile);
        let fetched = loop {
            match attempt(req, &agent, &tile) {
                Attempt::Got(v, n) => break Some((v, n)),
                Attempt::Missing => break None,
                Attempt::Fatal(e) => return Err(e),
                Attempt::Transfer(error) if tries >= req.retries => {
                    let failure = Box::new(DownloadFailure::Transfer { error, attempts: tries + 1 });
                    return Err(FetchError::Http { what: format!("terrain tile {tile}"), url, failure });
                }
                Attempt::Refused(problem) if tries >= req.retries => {
                    return Err(FetchError::Verify {
                        what: format!("terrain tile {tile}"),
                        url,
                        path: path.display().to_string(),
                        failure: Box::new(problem),
                        attempts: tries + 1,
                    })
                }
                Attempt::Transfer(e) => retry(&e, &mut tries, &mut wait),
                Attempt::Refused(m) => retry(&m, &mut tries, &mut wait),
            }
        };
        match fetched {
            Some((v, n)) => {
                let bytes: Vec<u8> = v.iter().flat_map(|z| z.to_be_bytes()).collect();
                write_atomic(&path, &bytes)?;
                index.land.retain(|t| t != &tile);
                index.land.push(tile.clone());
                out.push(FetchedTile { tile, status: TileStatus::Fetched, bytes: n });
            }
            None => {
                index.sea.push(tile.clone());
                out.push(FetchedTile { tile, status: TileStatus::Sea, bytes: 0 });
            }
        }
        observer.progress(what, k + 1, Some(total), "");
    }
    index.land.sort();
    index.sea.sort();
    let text = serde_json::to_string_pretty(&index).expect("the index serialises") + "\n";
    write_atomic(&dir.join(INDEX_FILE), text.as_bytes())?;
    observer.finished(what);
    Ok(out)
}
