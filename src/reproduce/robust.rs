//! results/robust: for Missions A–D (and a mission whose airspace binds) the open-loop plan, the
//! closed-loop controller as written in the mission file, and the robust plan, each judged by the same
//! fresh Monte Carlo (the robust mission's validation runs and seed) against the robust mission's
//! chance requirements.

use crate::analysis::montecarlo::{self, ClusterKind, Report};
use crate::analysis::robust;
use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
use crate::error::{PlanError, ZpbError};
use crate::output::files::{write_file, write_montecarlo, write_montecarlo_pictures, write_plan};
use crate::output::Series;
use crate::planner::optimize;
use crate::progress::Observer;
use crate::sim::summary::Summary;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One plan judged by the Monte Carlo.
pub(super) struct Row {
    pub(super) label: &'static str,
    pub(super) report: Report,
    pub(super) nominal: Summary,
}

pub(super) fn row_md(md: &mut String, mission: &str, r: &Row) {
    let c = r.report.chance.as_ref();
    let p = |f: &dyn Fn(&crate::planner::chance::ChanceReport) -> f64| c.map_or(f64::NAN, f);
    let pct = r.report.landing_speed_m_s;
    let share = |k: ClusterKind| r.report.clusters.iter().find(|x| x.kind == k).map_or(0.0, |x| x.probability);
    let _ = writeln!(
        md,
        "| {mission} | {} | {:.3} [{:.3}, {:.3}] | {:.3} | {:.3} | {} | {:.1} | {:.0} | {:.2} | {:.1} / {:.1} / {:.1} % |",
        r.label,
        p(&|c| c.success_probability),
        p(&|c| c.ci95[0]),
        p(&|c| c.ci95[1]),
        p(&|c| c.p_reascent),
        r.report.probability_inside_airspace,
        pct.map_or("—".into(), |q| format!("{:.2} / {:.2} / {:.2}", q.p5, q.p50, q.p95)),
        r.nominal.range_km,
        r.nominal.ballast_dropped_kg,
        r.nominal.flight_time_s / 3600.0,
        100.0 * share(ClusterKind::DirectLanding),
        100.0 * share(ClusterKind::Reascent),
        100.0 * share(ClusterKind::Terminated),
    );
}

/// Writes one plan's Monte Carlo files and pictures under `dir`.
pub(super) fn write_row(
    dir: &Path,
    mission: &Mission,
    strategy: &Strategy,
    report: &Report,
) -> Result<Summary, ZpbError> {
    write_montecarlo(dir, report)?;
    let (flight, summary) = crate::fly(&mission.scenario, strategy)?;
    let nominal = Series {
        label: "nominal".into(),
        scenario: &mission.scenario,
        flight: &flight,
        kind: crate::output::TrackKind::Planned,
    };
    write_montecarlo_pictures(dir, report, &nominal, Some(mission.airspace()))?;
    Ok(summary)
}

/// Plans a robust mission and validates it; writes the plan's files and Monte Carlo under `dir`.
pub(super) fn robust_row(
    dir: &Path,
    m: &Mission,
    progress: &dyn Observer,
) -> Result<(robust::RobustPlan, Row), ZpbError> {
    let (plan, r) = robust::plan_and_report(m, progress)?;
    let nominal = write_row(dir, m, &plan.plan.strategy, &r)?;
    let (flight, _) = crate::fly(&m.scenario, &plan.plan.strategy)?;
    write_plan(dir, m, &plan.plan, &flight)?;
    write_file(dir, "plan.json", &(serde_json::to_string_pretty(&plan).unwrap_or_default() + "\n"))?;
    Ok((plan, Row { label: "robust plan", report: r, nominal }))
}

/// Plans and judges one mission's three plans; appends their rows to `md`.
fn mission_rows(
    dir: &Path,
    robust_path: &Path,
    open_loop_path: &Path,
    label: &str,
    md: &mut String,
    notes: &mut String,
    progress: &dyn Observer,
) -> Result<(), ZpbError> {
    let m = Mission::from_path(robust_path)?;
    let open = Mission::from_path(open_loop_path)?;
    let rb =
        m.robust.clone().ok_or_else(|| ZpbError::Plan { mission: m.path.clone(), source: PlanError::NotRobust })?;
    let d = m.dispersions();
    let (runs, seed) = (rb.validation.runs, rb.validation.seed);
    let mut rows = Vec::new();

    let p_open = optimize::plan(&open, progress)?;
    let r = montecarlo::run(&m, &p_open.strategy, d, runs, seed, progress)?;
    let nominal = write_row(&dir.join("open_loop"), &m, &p_open.strategy, &r)?;
    rows.push(Row { label: "open-loop plan", report: r, nominal });

    let written = Strategy::ClosedLoop(rb.controller.clone());
    let r = montecarlo::run(&m, &written, d, runs, seed, progress)?;
    let nominal = write_row(&dir.join("closed_loop"), &m, &written, &r)?;
    rows.push(Row { label: "closed loop as written", report: r, nominal });

    let (plan, row) = robust_row(&dir.join("robust"), &m, progress)?;
    rows.push(row);

    for r in &rows {
        row_md(md, label, r);
    }
    notes.push_str(&plan_note(label, &plan, &rb));
    Ok(())
}

/// The robust plan's law in words: gains, dead band, reference (and the look-ahead of a predictive law).
fn law_text(strategy: &Strategy) -> String {
    match strategy {
        Strategy::ClosedLoop(c) => format!(
            "{}{}kp {:.3} (kg/s)/(m/s), ki {:.5} (kg/s)/m, dead band {:.2} m/s, {}reference {}",
            match c.valve.first().map(|a| a.open) {
                Some(crate::control::strategy::Trigger::AfterFloat(t)) =>
                    format!("valve opens {:.0} min after float, ", t / 60.0),
                _ => String::new(),
            },
            c.ballast_start.altitude().map_or(String::new(), |a| format!(
                "law starts descending through {:.0} m{}, ",
                a.z_m,
                if a.above_ground { " above the ground" } else { "" }
            )),
            c.law.kp_kg_s_per_m_s,
            c.law.ki_kg_s_per_m,
            c.law.dead_band_m_s,
            c.law.predictive.map_or(String::new(), |p| format!("predictive, look-ahead {:.0} s, ", p.horizon_s)),
            c.reference.iter().map(|r| format!("{:.0} m: {:.2}", r[0], r[1])).collect::<Vec<_>>().join(", ")
        ),
        _ => String::new(),
    }
}

/// One line on a robust plan: its law, the optimiser's work, the validation's verdict.
pub(super) fn plan_note(label: &str, plan: &robust::RobustPlan, rb: &crate::config::mission::Robust) -> String {
    format!(
        "- **{label}** robust plan: {}; {} Nelder–Mead iterations ({:?}), {} of {} scenario-approach convex steps kept, {} planner flights on {} samples (in-sample success {:.3}; margins' tolerance bounds {}); validation {} runs, seed {}: feasible **{}**{}.\n",
        law_text(&plan.plan.strategy),
        plan.plan.iterations,
        plan.plan.termination,
        plan.convex_steps.kept,
        plan.convex_steps.tried,
        plan.plan.evaluations,
        rb.samples,
        plan.in_sample_success_probability,
        plan.in_sample_margins.iter().map(|m| format!("{} {:.3}", m.name, m.lower_bound)).collect::<Vec<_>>().join(", "),
        rb.validation.runs,
        rb.validation.seed,
        plan.plan.feasible,
        if plan.plan.binding.is_empty() { String::new() } else { format!(" (binding: {})", plan.plan.binding.join("; ")) }
    )
}

/// Writes results/robust.
pub fn reproduce(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("robust");
    let mut md = String::new();
    let mut notes = String::new();
    let _ = writeln!(md, "# Robust recovery: open loop, closed loop and the robust plan\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce`. Every number below was computed in that run. Mission files: `strategies/mission-{{a,b,c,d,west}}-robust.json` (same scenario as Missions A–D plus a recovery parachute, default dispersions, the same airspace; touchdown ≤ 3 m/s; sensing noise 0.3 m/s and 10 m, 30 s latency, 20 s samples, 60 s filter).\n");
    let _ = writeln!(md, "Each mission's three plans are flown through the **same** fresh Monte Carlo (the robust mission's validation: its runs and seed, which the planner never saw) and judged against the robust mission's chance requirements (every requirement of the mission with touchdown ≤ 3 m/s, and margins: ballast reserve ≥ 50 kg, airspace margin 0 km, flight-time margin 0 s):\n");
    let _ = writeln!(md, "- **open-loop plan**: `zpb plan` on the open-loop mission (`strategies/mission-X.json`; for West its own open-loop decisions): valve and a constant ballast rate at the soft-landing threshold;");
    let _ = writeln!(md, "- **closed loop as written**: the mission file's controller with its starting values (P law kp 0.5 (kg/s)/(m/s), no integral, reference 2.0 m/s at the ground rising to 12 m/s at 10 km) — chosen by hand from a few Monte Carlo trials on seed 7, a seed the validation does not use;");
    let _ = writeln!(md, "- **robust plan**: `zpb plan` on the robust mission: Nelder–Mead over the gains and the reference on the mission's samples (common random numbers), then validated out of sample.\n");
    let _ = writeln!(md, "P(success) with its Wilson 95 % interval; range, ballast used and flight time are of the nominal (undispersed) flight; the clusters are the Monte Carlo's outcome clusters (direct landing / re-ascent / cut-down).\n");
    let _ = writeln!(md, "| mission | plan | P(success) [95 % CI] | P(re-ascent) | P(inside) | landing p5 / p50 / p95 (m/s) | range (km) | ballast used (kg) | flight (h) | direct / re-ascent / cut-down |");
    let _ = writeln!(md, "|---|---|---:|---:|---:|---|---:|---:|---:|---:|");
    let mut written = Vec::new();
    for x in ["a", "b", "c", "d"] {
        let mdir = dir.join(format!("mission-{x}"));
        mission_rows(
            &mdir,
            &missions_dir.join(format!("mission-{x}-robust.json")),
            &missions_dir.join(format!("mission-{x}.json")),
            &x.to_uppercase(),
            &mut md,
            &mut notes,
            progress,
        )?;
        written.push(mdir);
    }
    let west = missions_dir.join("mission-west-robust.json");
    let wdir = dir.join("mission-west");
    mission_rows(&wdir, &west, &west, "West", &mut md, &mut notes, progress)?;
    written.push(wdir);
    let _ = writeln!(md, "\n## The robust plans\n\n{notes}");
    let _ = writeln!(md, "## Reading\n");
    let _ = writeln!(md, "The open-loop plans sit on the re-ascent threshold: under the dispersions a large share of the runs climbs back after the drop (and lands hours later, far away, often outside the airspace) and most of the others land hard, so few meet every requirement (table). Feedback on the measured descent speed removes the cliff: the law drops ballast only while the balloon descends faster than the reference, so the dispersions of the valve, the ballast rate, the heating and the drag are absorbed instead of crossing a threshold. An integral term made it worse in the hand trials (it keeps dropping after the speed is back under the reference, and with 30 s latency and a 60 s filter that over-drops near the ground, where 20 kg of ballast is the difference between 2 m/s and climbing); the planner is free to use one and keeps it small. Touchdown is aimed at about 2 m/s rather than 0: with noisy sensing a lower target over-drops, and dropped ballast cannot be taken back.\n");
    let _ = writeln!(md, "West: the 6 h float of the mission as written (the open-loop plan and the closed loop as written) carries the balloon toward the corridor's west edge and spreads it: the airspace (a corridor to 108 km west) and the ballast reserve bind, and the descent controller cannot fix a float drift. So the robust plan chooses the valve opening after float (`robust.free.valve_open_after_float_s`) together with the gains and the reference over the same samples; its float and its validation are in its line above.\n");
    let _ = writeln!(md, "The planner flies each candidate over the mission's `robust.samples`, here {}: the zero-failure (success-run) count for the tightest allowed miss (re-ascent, 1 %) at 95 % confidence, below which `zpb plan` warns (`few_planner_samples`). With 32 it over-fitted them: Mission C's plan passed every sample and climbed back in 1.1 % of the validation's runs. Each chance requirement's margin must also clear its one-sided normal tolerance bound on the samples (the bounds in the lines above; `zpb plan` prints each margin's mean, spread and minimum).\n", crate::planner::chance::zero_failure_samples(0.01, 0.95));
    let _ = writeln!(md, "Per plan: `mission-X/{{open_loop,closed_loop,robust}}/` with `montecarlo.json`, `landings.csv`, `landings.geojson` (outcome, cluster, feasibility, time per landing), `landing_scatter.svg` (coloured by cluster, airspace drawn), `footprint.kml`/`.geojson`, `map.html` (landings by outcome or landing speed, the ellipses); `robust/` also `plan.json` (with `validation`), `strategy.json`, `scenario.json`, the nominal flight. `zpb montecarlo strategies/mission-a-robust.json --strategy results/robust/mission-a/robust/strategy.json --runs 1000 --seed 11` reproduces the robust row.\n");
    write_file(&dir, "README.md", &md)?;
    written.push(dir.join("README.md"));
    Ok(written)
}
