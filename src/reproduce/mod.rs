//! `zpb reproduce`: regenerates everything under results/ from runs made now (baseline, missions,
//! sweeps, Monte Carlo, and the point-by-point index).

pub mod baseline;
pub mod index;
pub mod missions;
pub mod montecarlo;
pub mod robust;
pub mod sweeps;

use crate::error::ZpbError;
use crate::progress::Observer;
use std::path::{Path, PathBuf};

/// Regenerates results/ under `out`, reading the mission files from `missions_dir`; returns the
/// files and folders written.
pub fn all(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    let mut written = baseline::reproduce(out)?;
    written.extend(missions::reproduce(out, missions_dir, progress)?);
    written.extend(sweeps::reproduce(out, progress)?);
    written.extend(montecarlo::reproduce(out, missions_dir, progress)?);
    written.extend(robust::reproduce(out, missions_dir, progress)?);
    written.push(index::reproduce(out)?);
    Ok(written)
}
