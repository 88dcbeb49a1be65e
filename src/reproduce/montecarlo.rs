//! results/montecarlo: 1000 dispersed runs of the planned Mission A.

use crate::analysis::montecarlo;
use crate::config::mission::Mission;
use crate::error::ZpbError;
use crate::output::files::{write_file, write_montecarlo, write_montecarlo_pictures};
use crate::output::text::readable_montecarlo;
use crate::output::Series;
use crate::planner::optimize::plan;
use crate::progress::{Observer, Quiet};
use std::path::{Path, PathBuf};

/// Writes results/montecarlo: 1000 dispersed runs (seed 1, default dispersions) of Mission A's
/// planned strategy.
pub fn reproduce(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("montecarlo");
    let mission = Mission::from_path(&missions_dir.join("mission-a.json").to_string_lossy())?;
    let strategy = plan(&mission, &Quiet)?.strategy;
    let d = mission.dispersions();
    let r = montecarlo::run(&mission, &strategy, &d, 1000, 1, progress)?;
    write_montecarlo(&dir, &r)?;
    let (flight, _) = crate::fly(&mission.scenario, &strategy)?;
    let nominal = Series { label: "nominal plan".into(), scenario: &mission.scenario, flight: &flight };
    write_montecarlo_pictures(&dir, &r, &nominal, Some(&mission.airspace))?;
    let md = format!(
        "# Monte Carlo: Mission A, 1000 runs, seed 1\n\nRegenerate with `cargo run --release -- reproduce`; replay a run with `zpb montecarlo strategies/mission-a.json --seed 1 --replay RUN`. Dispersions: the defaults (`src/config/dispersions.rs`). Strategy: the planner's Mission A plan (ballast at the soft-landing threshold).\n\n```\n{}```\n\nReading: the planned rate sits on the threshold above which the balloon climbs back, so small dispersions (±2 % ballast rate, ±3 kg helium, …) push many runs over it (they climb, float again and land hours later, far away) or under it (harder landings). A plan for a real flight needs margin from that threshold; the planner does not yet optimise for robustness.\n",
        readable_montecarlo(&r)
    );
    write_file(&dir, "README.md", &md)?;
    Ok(vec![dir.join("montecarlo.json"), dir.join("landings.csv"), dir.join("landings.geojson"), dir.join("README.md")])
}
