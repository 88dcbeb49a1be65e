//! results/robust-latency90: Missions A–D on the telemetry a real flight computer gets (noise
//! 0.5 m/s, 90 s latency, 20 s samples, 5 % dropouts), where the PI law of the 30 s missions
//! collapses. Each mission's laws are flown through the same fresh Monte Carlo (the latency-90
//! mission's validation runs and seed) and judged against its chance requirements: the PI law as the
//! 30 s robust mission writes it (its low-pass filter, then with the Kalman filter), the predictive
//! law as the latency-90 mission writes it, and the robust plan of the latency-90 mission.

use super::robust::{plan_note, robust_row, row_md, write_row, Row};
use crate::analysis::montecarlo;
use crate::config::mission::Mission;
use crate::control::strategy::{ClosedLoop, Sensing, Strategy};
use crate::error::ZpbError;
use crate::output::files::write_file;
use crate::progress::Observer;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The controller `c` on the telemetry of `t` (sample period, noises, latency, dropouts, sensor bias
/// and drift), its own filter kept.
fn on_telemetry(c: &ClosedLoop, t: &Sensing) -> ClosedLoop {
    let mut c = c.clone();
    c.sensing =
        Sensing { filter_time_constant_s: c.sensing.filter_time_constant_s, estimator: c.sensing.estimator, ..*t };
    c
}

/// The robust block of a mission (the latency-90 and 30 s missions all have one).
fn robust_of(m: &Mission) -> Result<crate::config::mission::Robust, ZpbError> {
    m.robust
        .clone()
        .ok_or_else(|| ZpbError::Plan { mission: m.path.clone(), source: crate::error::PlanError::NotRobust })
}

fn mission_rows(
    dir: &Path,
    missions_dir: &Path,
    x: &str,
    md: &mut String,
    notes: &mut String,
    progress: &dyn Observer,
) -> Result<(), ZpbError> {
    let path = |name: String| missions_dir.join(name).to_string_lossy().into_owned();
    let m = Mission::from_path(path(format!("mission-{x}-latency90.json")))?;
    let old = Mission::from_path(path(format!("mission-{x}-robust.json")))?;
    let (rb, pi) = (robust_of(&m)?, robust_of(&old)?.controller);
    let d = m.dispersions();
    let (runs, seed) = (rb.validation.runs, rb.validation.seed);
    let mut kalman = on_telemetry(&pi, &rb.controller.sensing);
    kalman.sensing.filter_time_constant_s = None;
    kalman.sensing.estimator = rb.controller.sensing.estimator;
    let laws = [
        ("pi_low_pass", "PI law (30 s mission), low-pass filter", on_telemetry(&pi, &rb.controller.sensing)),
        ("pi_kalman", "PI law (30 s mission), Kalman filter", kalman),
        ("predictive", "predictive law as written", rb.controller.clone()),
    ];
    let mut rows = Vec::new();
    for (folder, label, c) in laws {
        let s = Strategy::ClosedLoop(c);
        let r = montecarlo::run(&m, &s, d, runs, seed, progress)?;
        let nominal = write_row(&dir.join(folder), &m, &s, &r)?;
        rows.push(Row { label, report: r, nominal });
    }
    let (plan, row) = robust_row(&dir.join("robust"), &m, progress)?;
    rows.push(row);
    for r in &rows {
        row_md(md, &x.to_uppercase(), r);
    }
    notes.push_str(&plan_note(&x.to_uppercase(), &plan, &rb));
    Ok(())
}

/// Writes results/robust-latency90.
pub fn reproduce(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("robust-latency90");
    let (mut md, mut notes) = (String::new(), String::new());
    let _ = writeln!(md, "# Robust recovery at 90 s latency: the PI law against the predictive law\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce` (or this page alone: `cargo run --release -- reproduce --only robust-latency90`). Every number below was computed in that run. Mission files: `strategies/mission-{{a,b,c,d}}-latency90.json` (Missions A–D with a recovery parachute, default dispersions, the same airspace, touchdown ≤ 3 m/s, as `mission-X-robust.json`) on the telemetry of a real flight computer: sensing noise 0.5 m/s and 10 m, **90 s latency**, 20 s samples, 5 % of the samples lost; a Kalman filter (jerk 0.002 m/s³) estimates the state.\n");
    let _ = writeln!(md, "Each mission's laws are flown through the **same** fresh Monte Carlo (the latency-90 mission's validation runs and seed, which its planner never saw) and judged against its chance requirements:\n");
    let _ = writeln!(md, "- **PI law (30 s mission), low-pass filter**: the controller of `mission-X-robust.json` (PI on the estimated descent speed, 60 s low-pass filter) on this telemetry — the product's law before issue 21;");
    let _ = writeln!(
        md,
        "- **PI law (30 s mission), Kalman filter**: the same law on the Kalman filter's estimate (estimation alone);"
    );
    let _ = writeln!(md, "- **predictive law as written**: the latency-90 mission's controller with its starting values: the PI law on the error its onboard model (zpb's own, nominal balloon and forecast, with a lift-bias filter) predicts one latency plus 200 s ahead, through the commands already sent;");
    let _ = writeln!(md, "- **robust plan**: `zpb plan` on the latency-90 mission: Nelder–Mead over the gains and the reference on the mission's samples, then validated out of sample.\n");
    let _ = writeln!(md, "P(success) with its Wilson 95 % interval; range, ballast used and flight time are of the nominal (undispersed) flight; the clusters are the Monte Carlo's outcome clusters (direct landing / re-ascent / cut-down).\n");
    let _ = writeln!(md, "| mission | law | P(success) [95 % CI] | P(re-ascent) | P(inside) | landing p5 / p50 / p95 (m/s) | range (km) | ballast used (kg) | flight (h) | direct / re-ascent / cut-down |");
    let _ = writeln!(md, "|---|---|---:|---:|---:|---|---:|---:|---:|---:|");
    let mut written = Vec::new();
    for x in ["a", "b", "c", "d"] {
        let mdir = dir.join(format!("mission-{x}"));
        mission_rows(&mdir, missions_dir, x, &mut md, &mut notes, progress)?;
        written.push(mdir);
    }
    let _ = writeln!(md, "\n## The robust plans\n\n{notes}");
    let _ = writeln!(md, "## Reading\n");
    let _ = writeln!(md, "With 90 s between a sample and the command it produces, the PI law reacts to a descent speed that is already history, and its 60 s low-pass filter adds its own lag: under the valve's and the heating's dispersions it drops ballast late and then too much, so most runs climb back after the drop and are cut down, or touch down hard (table). On the Kalman filter's estimate (no filter lag) the same law recovers most runs but still over-drops in some, which climb back: the delay is in the loop, not in the estimate. The predictive law moves the latency inside its model: from the estimate and the commands already on their way it predicts where the descent will be when a new command takes effect and a little after, and acts on that error; the model's bias (what the nominal balloon gets wrong about this run) is learnt from its own one-sample misses. No run climbs back. Missions C and D (60 min float) fly close to their 3 h limit: their failed runs overrun it or touch down above 3 m/s, and in hand trials a faster reference or a longer look-ahead traded one for the other, so their robust plans stay below the others'. Mission D's planner also chooses where the ballast law starts (`robust.free.law_start_altitude_m`, within the bounds of strategies/mission-d-latency90.json; a start above the valve's closing altitude only arms the law earlier): a lower start lets the balloon fall faster after the valve closes and shortens the flight; its start is in its line above.\n");
    let _ = writeln!(md, "Per law: `mission-X/{{pi_low_pass,pi_kalman,predictive,robust}}/` with `montecarlo.json`, `landings.csv`, `landings.geojson`, `landing_scatter.svg`, `footprint.kml`/`.geojson`, `map.html`; `robust/` also `plan.json` (with `validation`), `strategy.json`, `scenario.json`, the nominal flight. `zpb montecarlo strategies/mission-a-latency90.json --strategy results/robust-latency90/mission-a/robust/strategy.json --runs 1000 --seed 11` reproduces the robust row.\n");
    write_file(&dir, "README.md", &md)?;
    written.push(dir.join("README.md"));
    Ok(written)
}
