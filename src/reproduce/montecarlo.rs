//! results/montecarlo: 1000 dispersed runs of the planned Mission A, and the same with model-form
//! uncertainty (results/montecarlo/model-form).

use crate::analysis::montecarlo;
use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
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
    let mission = Mission::from_path(missions_dir.join("mission-a.json"))?;
    let strategy = plan(&mission, &Quiet)?.strategy;
    let d = mission.dispersions();
    let r = montecarlo::run(&mission, &strategy, d, 1000, 1, progress)?;
    write_montecarlo(&dir, &r)?;
    let (flight, _) = crate::fly(&mission.scenario, &strategy)?;
    let nominal = Series {
        label: "nominal plan".into(),
        scenario: &mission.scenario,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    };
    write_montecarlo_pictures(&dir, &r, &nominal, Some(mission.airspace()))?;
    let md = format!(
        "# Monte Carlo: Mission A, 1000 runs, seed 1\n\nRegenerate with `cargo run --release -- reproduce`; replay a run with `zpb montecarlo strategies/mission-a.json --seed 1 --replay RUN`. Dispersions: the defaults (`src/config/dispersions.rs`). Strategy: the planner's Mission A plan (ballast at the soft-landing threshold).\n\n```\n{}```\n\nReading: the planned rate sits on the threshold above which the balloon climbs back, so small dispersions (±2 % ballast rate, ±3 kg helium, …) push many runs over it (they climb, float again and land hours later, far away) or under it (harder landings). A plan for a real flight needs margin from that threshold; the planner does not yet optimise for robustness.\n",
        readable_montecarlo(&r)
    );
    write_file(&dir, "README.md", &md)?;
    let mut written = vec![
        dir.join("montecarlo.json"),
        dir.join("landings.csv"),
        dir.join("landings.geojson"),
        dir.join("README.md"),
    ];
    written.extend(model_form(&dir.join("model-form"), missions_dir, &strategy, progress)?);
    Ok(written)
}

/// Writes results/montecarlo/model-form: 1000 runs (seed 1) of `mission-a-model-form.json`'s plan,
/// whose dispersions add model variants with probabilities, split by variant.
fn model_form(
    dir: &Path,
    missions_dir: &Path,
    mission_a_strategy: &Strategy,
    progress: &dyn Observer,
) -> Result<Vec<PathBuf>, ZpbError> {
    let mission = Mission::from_path(missions_dir.join("mission-a-model-form.json"))?;
    let strategy = plan(&mission, &Quiet)?.strategy;
    let d = mission.dispersions();
    let r = montecarlo::run(&mission, &strategy, d, 1000, 1, progress)?;
    write_montecarlo(dir, &r)?;
    let weights: Vec<String> =
        d.model_variants.iter().map(|v| format!("{} {} ({})", v.name, v.probability, v.model.label())).collect();
    let md = format!(
        "# Monte Carlo with model-form uncertainty: Mission A, 1000 runs, seed 1\n\nRegenerate with `cargo run --release -- reproduce`; replay a run with `zpb montecarlo strategies/mission-a-model-form.json --seed 1 --replay RUN`. Mission A with the default dispersions plus model variants (docs/MODEL.md §9.1, `../../baseline/variants.md`): each run flies one reading of the paper's ambiguous equations, drawn with these probabilities (an illustrative judgement, not fitted): {}. The other deviates are drawn as for `../README.md`, run for run (the variant is drawn last). Strategy: the planner's plan for this mission, planned on MODEL.md as specified (the same as Mission A's: {}).\n\n```\n{}```\n\nReading: the per-variant lines show how much of the spread is model form, not input uncertainty: a plan judged only on MODEL.md as specified is over-confident by the difference between its line and the others.\n",
        weights.join("; "),
        if strategy == *mission_a_strategy { "yes" } else { "no" },
        readable_montecarlo(&r)
    );
    write_file(dir, "README.md", &md)?;
    Ok(vec![dir.join("montecarlo.json"), dir.join("landings.csv"), dir.join("landings.geojson"), dir.join("README.md")])
}
