//! The ground model: the height of the ground at any point, and where that height comes from. One
//! chain, used by the touchdown event, the flight computer's heights above ground and the summary:
//! the DEM where it has an elevation; else the forecast's surface height (the GFS `HGT` field on the
//! ground surface, bilinear like the other fields) when the weather is a GFS field that has one;
//! else the scenario's `ground.elevation_m` everywhere (flat, stated with a warning).
//!
//! Over the sea the forecast's surface height is not the ground: a 0.5°–2.5° grid blends the coast's
//! heights into the sea cells around it (the GFS example's landing in the Yellow Sea read +5.7 m), but
//! the surface there is the sea's, at mean sea level. So where the point is sea (outside Natural Earth's
//! land and lakes) the orography is capped at 0 m (it stays lower where the model has it lower: the
//! Caspian, −28 m). A DEM is taken as it is (SRTM-format tiles hold 0 over the sea themselves).

use crate::environment::surface::{self, LandPolygons};
use crate::environment::terrain::{Dem, DemMiss, OutsideDem};
use crate::environment::weather::gfs::GfsField;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Where a ground height came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroundSource {
    /// The scenario's DEM (`terrain`).
    Dem,
    /// The forecast model's surface height (its orography).
    GfsOrography,
    /// The scenario's `ground.elevation_m`, taken as flat.
    Flat,
}

impl GroundSource {
    pub fn as_str(self) -> &'static str {
        match self {
            GroundSource::Dem => "dem",
            GroundSource::GfsOrography => "gfs_orography",
            GroundSource::Flat => "flat",
        }
    }
}

/// Whether a point is sea: outside Natural Earth's land polygons and outside its lakes.
fn is_sea(lat_deg: f64, lon_deg: f64) -> bool {
    !LandPolygons::natural_earth_50m().contains(lat_deg, lon_deg) && !surface::in_lake(lat_deg, lon_deg)
}

/// The ground under a point: its height and source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundHeight {
    pub source: GroundSource,
    pub height_m: f64,
}

/// The chain of ground sources of a flight.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundModel {
    /// The scenario's DEM (with its `outside` rule).
    pub dem: Option<Arc<Dem>>,
    /// A forecast field with surface heights.
    pub orography: Option<Arc<GfsField>>,
    /// `ground.elevation_m`, the last resort.
    pub flat_m: f64,
}

impl GroundModel {
    /// The model with the forecast's orography used only if the field has one.
    pub fn new(dem: Option<Arc<Dem>>, gfs: Option<Arc<GfsField>>, flat_m: f64) -> Self {
        Self { dem, orography: gfs.filter(|g| g.has_orography()), flat_m }
    }

    /// The source used where the DEM has no elevation (or everywhere without one).
    pub fn fallback(&self) -> GroundSource {
        if self.orography.is_some() {
            GroundSource::GfsOrography
        } else {
            GroundSource::Flat
        }
    }

    /// Whether the ground is flat everywhere (no DEM, no orography).
    pub fn is_flat(&self) -> bool {
        self.dem.is_none() && self.orography.is_none()
    }

    fn fallback_height(&self, lat_deg: f64, lon_deg: f64) -> GroundHeight {
        match self.orography.as_ref().and_then(|g| g.orography_m(lat_deg, lon_deg)) {
            Some(h) => {
                let height_m = if h > 0.0 && is_sea(lat_deg, lon_deg) { 0.0 } else { h };
                GroundHeight { source: GroundSource::GfsOrography, height_m }
            }
            None => GroundHeight { source: GroundSource::Flat, height_m: self.flat_m },
        }
    }

    /// The ground at a point (degrees). A miss only where the DEM has no elevation and its
    /// `outside` rule is `stop`, or where a tile cannot be read.
    pub fn at(&self, lat_deg: f64, lon_deg: f64) -> Result<GroundHeight, DemMiss> {
        let Some(dem) = &self.dem else { return Ok(self.fallback_height(lat_deg, lon_deg)) };
        match dem.ground_m(lat_deg, lon_deg) {
            Ok(height_m) => Ok(GroundHeight { source: GroundSource::Dem, height_m }),
            Err(miss @ DemMiss::Read { .. }) => Err(miss),
            Err(miss) => match dem.outside {
                OutsideDem::Stop => Err(miss),
                OutsideDem::Fallback | OutsideDem::SeaLevel => Ok(self.fallback_height(lat_deg, lon_deg)),
            },
        }
    }

    /// Whether the DEM misses the point (no tile, or voids): where sea level or the fallback
    /// answers, or where a `stop` DEM stops the flight (a square the fetch index records as sea is
    /// not a miss). With the miss, for messages.
    pub fn dem_miss(&self, lat_deg: f64, lon_deg: f64) -> Option<DemMiss> {
        let dem = self.dem.as_ref()?;
        match dem.elevation_m(lat_deg, lon_deg) {
            Err(miss @ (DemMiss::NoTile { .. } | DemMiss::Void { .. })) => Some(miss),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::is_sea;

    #[test]
    fn the_sea_is_outside_land_and_lakes() {
        // Places whose surface is known from any atlas: the Yellow Sea off Shandong (the GFS example's
        // landing), the open Pacific; inland Beijing, and Lake Baikal (water, but a lake at 456 m, not
        // the sea: its ground keeps the forecast's height).
        assert!(is_sea(35.5, 123.0));
        assert!(is_sea(0.0, -150.0));
        assert!(!is_sea(39.9, 116.4));
        assert!(!is_sea(53.5, 108.0));
    }
}
