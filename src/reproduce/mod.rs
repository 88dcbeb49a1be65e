//! `zpb reproduce`: regenerates everything under results/ from runs made now (baseline and its model
//! variants, missions, sweeps, Monte Carlo, and the point-by-point index).

pub(crate) mod baseline;
pub(crate) mod bexus32_track;
pub(crate) mod index;
pub(crate) mod latency90;
pub(crate) mod missions;
pub(crate) mod montecarlo;
pub(crate) mod robust;
pub(crate) mod sweeps;
pub(crate) mod track;
pub(crate) mod validation;
pub(crate) mod variants;

use crate::error::ZpbError;
use crate::output::files::OutDir;
use crate::progress::Observer;
use std::path::{Path, PathBuf};

/// Regenerates results/ under `out`, reading the mission files from `missions_dir`; returns the
/// files and folders written.
/// Everything is written into a staging folder first and moved into `out` only when every part has
/// succeeded (a failed run leaves results/ as it was).
pub fn all(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    staged(out, |dir| {
        let mut written = baseline::reproduce(dir)?;
        written.extend(variants::reproduce(dir)?);
        written.extend(validation::reproduce(dir)?);
        written.extend(validation::reproduce_missions(dir, missions_dir, progress)?);
        written.extend(track::reproduce(dir)?);
        written.extend(bexus32_track::reproduce(dir)?);
        let (files, missions) = missions::reproduce(dir, missions_dir, progress)?;
        written.extend(files);
        let (files, sweeps) = sweeps::reproduce(dir, missions_dir, progress)?;
        written.extend(files);
        written.extend(montecarlo::reproduce(dir, missions_dir, progress)?);
        written.extend(robust::reproduce(dir, missions_dir, progress)?);
        written.extend(latency90::reproduce(dir, missions_dir, progress)?);
        written.push(index::reproduce(dir, &missions, &sweeps)?);
        Ok(written)
    })
}

/// Runs `write` into a staging folder of `out` and moves what it wrote into `out` only when it
/// succeeds; returns the paths as they are under `out`.
fn staged(out: &Path, write: impl FnOnce(&Path) -> Result<Vec<PathBuf>, ZpbError>) -> Result<Vec<PathBuf>, ZpbError> {
    let staged = OutDir::open(out)?;
    let dir = staged.path();
    let written = write(dir)?;
    let written = written.iter().map(|w| out.join(w.strip_prefix(dir).unwrap_or(w))).collect();
    staged.commit()?;
    Ok(written)
}

/// A part of results/ that `zpb reproduce --only` regenerates alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// results/robust (Missions A–D and West: open loop, closed loop as written, the robust plan).
    Robust,
    /// results/robust-latency90 (Missions A–D at 90 s latency: the PI law against the predictive law).
    RobustLatency90,
    /// results/validation/track (`zpb track` against a synthetic truth, as the telemetry accumulates).
    Track,
    /// results/validation/bexus32/track (`zpb track` on the real BEXUS 32 trace, cut at several
    /// times, against the rest of the trace).
    TrackBexus32,
}

/// Regenerates one part of results/ under `out`, leaving the rest as it is (staged and committed as
/// [`all`]).
pub fn part(part: Part, out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    staged(out, |dir| match part {
        Part::Robust => robust::reproduce(dir, missions_dir, progress),
        Part::RobustLatency90 => latency90::reproduce(dir, missions_dir, progress),
        Part::Track => track::reproduce(dir),
        Part::TrackBexus32 => bexus32_track::reproduce(dir),
    })
}

/// The smallest and largest of `values` (∞, −∞ when there are none).
pub(crate) fn extent(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values.into_iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
}
