//! Flying the dispersed runs of a mission's strategy and reporting them.

use crate::analysis::montecarlo::sample::dispersed_run;
use crate::analysis::montecarlo::stats::{footprint, percentiles, Footprint, Percentiles};
use crate::config::dispersions::Dispersions;
use crate::config::mission::Mission;
use crate::control::strategy::Strategy;
use crate::environment::surface::Surface;
use crate::error::ZpbError;
use crate::planner::assess::{assess, RequirementKind};
use crate::planner::chance::{judge, water_result, ChanceReport, ChanceResult, RunJudgement};
use crate::progress::{Counter, Observer};
use crate::sim::flight::{simulate, FlightOutcome, SimOptions};
use crate::sim::summary::Summary;
use crate::warning::{self, Warning, WarningCode};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One run's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct RunResult {
    pub run: u64,
    pub outcome: FlightOutcome,
    /// The run's launch (the mission's, plus its dispersed delay), ISO 8601 UTC.
    pub launch_utc: String,
    /// Touchdown, ISO 8601 UTC (null unless landed).
    pub landing_utc: Option<String>,
    pub landing_lat_deg: Option<f64>,
    pub landing_lon_deg: Option<f64>,
    /// Land or water at the landing point (null unless it landed).
    pub landing_surface: Option<Surface>,
    pub landing_speed_m_s: Option<f64>,
    pub flight_time_s: f64,
    pub ballast_left_kg: f64,
    /// Smallest airspace clearance over the trajectory, km (negative: it left the airspace).
    pub airspace_clearance_km: f64,
    pub feasible: bool,
    pub cost: f64,
    /// Climbed back after the ballast drop, or never landed.
    pub reascent: bool,
    /// Every requirement met, with the margins of a robust mission's chance requirements.
    pub success: bool,
    /// The requirements this run missed, worst first (their names, as in `requirements`), and the
    /// chance margins it missed (`touchdown_margin`, …); empty when it succeeded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missed: Vec<String>,
    #[serde(skip)]
    pub(crate) judgement: Option<RunJudgement>,
    /// The model variant this run flew (only when the dispersions list variants).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// The ensemble member this run flew (only when the weather is an ensemble).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub member: Option<u32>,
    /// The run's own warnings (left the DEM or the forecast, water landing, …).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

impl RunResult {
    /// Whether the run has a warning with this code.
    pub fn has(&self, code: WarningCode) -> bool {
        self.warnings.iter().any(|w| w.code == code)
    }
}

/// The statistics of the runs that flew one model variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct VariantStats {
    pub name: String,
    /// The probability the mission gives the variant.
    pub probability: f64,
    /// Runs that drew it.
    pub runs: usize,
    /// Fraction of its runs meeting every requirement (NaN-free: 0 when it drew no runs).
    pub probability_feasible: f64,
    /// Fraction of its runs whose whole trajectory stayed inside the airspace.
    pub probability_inside_airspace: f64,
    pub landing_speed_m_s: Option<Percentiles>,
}

/// The statistics and landing points of the runs that flew one ensemble member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct MemberStats {
    /// The member's number (0 the control).
    pub member: u32,
    /// Runs that drew it (every member is equally likely).
    pub runs: usize,
    /// Fraction of its runs meeting every requirement (0 when it drew no runs).
    pub probability_feasible: f64,
    /// Fraction of its runs whose whole trajectory stayed inside the airspace.
    pub probability_inside_airspace: f64,
    pub landing_speed_m_s: Option<Percentiles>,
    /// The member's own landing footprint (None with fewer than two landings).
    pub footprint: Option<Footprint>,
    /// Where its runs landed, in run order.
    pub landings: Vec<MemberLanding>,
}

/// One landing of an ensemble member's run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct MemberLanding {
    pub run: u64,
    pub lat_deg: f64,
    pub lon_deg: f64,
}

/// Share of `runs` for which `f` holds (0 for no runs).
fn share(runs: &[&RunResult], f: impl Fn(&RunResult) -> bool) -> f64 {
    runs.iter().filter(|r| f(r)).count() as f64 / runs.len().max(1) as f64
}

/// Landing points of `runs`, in their order.
fn landing_points<'a>(runs: impl IntoIterator<Item = &'a RunResult>) -> Vec<(f64, f64)> {
    runs.into_iter().filter_map(|r| Some((r.landing_lat_deg?, r.landing_lon_deg?))).collect()
}

/// Per ensemble member (in the ensemble's order): its runs' statistics and landings.
pub(crate) fn by_member(numbers: &[u32], results: &[RunResult]) -> Vec<MemberStats> {
    numbers
        .iter()
        .map(|&member| {
            let mine: Vec<&RunResult> = results.iter().filter(|r| r.member == Some(member)).collect();
            let landings: Vec<MemberLanding> = mine
                .iter()
                .filter_map(|r| {
                    Some(MemberLanding { run: r.run, lat_deg: r.landing_lat_deg?, lon_deg: r.landing_lon_deg? })
                })
                .collect();
            MemberStats {
                member,
                runs: mine.len(),
                probability_feasible: share(&mine, |r| r.feasible),
                probability_inside_airspace: share(&mine, |r| r.airspace_clearance_km >= 0.0),
                landing_speed_m_s: percentiles(mine.iter().filter_map(|r| r.landing_speed_m_s)),
                footprint: footprint(&landing_points(mine.iter().copied())),
                landings,
            }
        })
        .collect()
}

/// Flies run `run` and judges it against the mission.
pub fn run_one(
    mission: &Mission,
    strategy: &Strategy,
    d: &Dispersions,
    seed: u64,
    run: u64,
) -> Result<(RunResult, Summary), ZpbError> {
    let p = dispersed_run(&mission.scenario, strategy, d, seed, run);
    let (sc, st) = (p.scenario, p.strategy);
    let fail = |e: ZpbError| ZpbError::Run { run, seed, source: Box::new(e) };
    let flight = simulate(&sc.setup, &st, &SimOptions::default()).map_err(|e| fail(e.into()))?;
    let summary = Summary::new(&sc.setup, &flight).map_err(|e| fail(e.into()))?;
    let a = assess(mission, &flight, summary.clone());
    let j = judge(mission, &flight, &a);
    let clearance = a.requirement(RequirementKind::AirspaceClearanceKm).value;
    let mut missed: Vec<String> = a.binding().iter().map(|q| q.kind.as_str().to_string()).collect();
    if !j.success && missed.is_empty() {
        for (ok, name) in [
            (j.touchdown_ok, "touchdown_margin"),
            (j.airspace_ok, "airspace_margin"),
            (j.reserve_ok, "ballast_reserve_margin"),
            (j.time_ok, "flight_time_margin"),
        ] {
            if !ok {
                missed.push(name.to_string());
            }
        }
    }
    Ok((
        RunResult {
            run,
            outcome: summary.outcome,
            launch_utc: summary.launch_utc.clone(),
            landing_utc: summary.landing_utc.clone(),
            landing_lat_deg: summary.landing_lat_deg,
            landing_lon_deg: summary.landing_lon_deg,
            landing_surface: summary.landing_surface,
            landing_speed_m_s: summary.landing_speed_m_s,
            flight_time_s: summary.flight_time_s,
            ballast_left_kg: summary.ballast_final_kg,
            airspace_clearance_km: clearance,
            feasible: a.feasible,
            cost: a.cost(),
            variant: p.variant.map(|k| d.model_variants[k].name.clone()),
            member: p.member,
            reascent: j.reascent,
            success: j.success,
            missed,
            judgement: Some(j),
            warnings: summary.warnings.clone(),
        },
        summary,
    ))
}

/// How a run ended, for the outcome clusters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ClusterKind {
    /// Landed without climbing back after the ballast drop.
    DirectLanding,
    /// Climbed back after the drop (or never landed) and was not cut down.
    Reascent,
    /// Cut down; the payload landed under its parachute.
    Terminated,
}

impl ClusterKind {
    pub const ALL: [ClusterKind; 3] = [ClusterKind::DirectLanding, ClusterKind::Reascent, ClusterKind::Terminated];

    pub fn of(r: &RunResult) -> Self {
        if r.outcome == FlightOutcome::Terminated {
            ClusterKind::Terminated
        } else if r.reascent {
            ClusterKind::Reascent
        } else {
            ClusterKind::DirectLanding
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ClusterKind::DirectLanding => "direct_landing",
            ClusterKind::Reascent => "reascent",
            ClusterKind::Terminated => "terminated",
        }
    }
}

/// The runs of one outcome cluster: how many, how likely, and where they landed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Cluster {
    pub kind: ClusterKind,
    pub runs: usize,
    pub probability: f64,
    /// The cluster's own landing footprint (None with fewer than two landings).
    pub footprint: Option<Footprint>,
}

/// The outcome clusters of `results` (every kind, empty ones included).
pub fn clusters(results: &[RunResult]) -> Vec<Cluster> {
    ClusterKind::ALL
        .iter()
        .map(|&kind| {
            let members: Vec<&RunResult> = results.iter().filter(|r| ClusterKind::of(r) == kind).collect();
            let points: Vec<(f64, f64)> =
                members.iter().filter_map(|r| Some((r.landing_lat_deg?, r.landing_lon_deg?))).collect();
            Cluster {
                kind,
                runs: members.len(),
                probability: members.len() as f64 / results.len().max(1) as f64,
                footprint: footprint(&points),
            }
        })
        .collect()
}

/// The Monte Carlo report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Report {
    pub mission: String,
    pub runs: usize,
    pub seed: u64,
    pub dispersions: Dispersions,
    pub strategy: Strategy,
    pub outcomes: std::collections::BTreeMap<String, usize>,
    pub footprint: Option<Footprint>,
    /// Direct landings, re-ascents and cut-downs, each with its probability and footprint.
    pub clusters: Vec<Cluster>,
    /// Fraction of runs whose whole trajectory stayed inside the airspace.
    pub probability_inside_airspace: f64,
    /// Fraction of runs meeting every requirement.
    pub probability_feasible: f64,
    /// Fraction of runs that landed (or came down under the parachute) in water.
    pub probability_water_landing: f64,
    pub landing_speed_m_s: Option<Percentiles>,
    pub flight_time_s: Option<Percentiles>,
    pub ballast_left_kg: Option<Percentiles>,
    /// Per model variant (only when the dispersions list variants), in the mission's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub by_variant: Vec<VariantStats>,
    /// Per ensemble member (only when the weather is an ensemble), in the ensemble's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub by_member: Vec<MemberStats>,
    /// The five runs with the highest mission cost; replay one with `--replay RUN --seed SEED`.
    pub worst_runs: Vec<RunResult>,
    /// A robust mission's chance requirements over these runs (absent for other missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chance: Option<ChanceReport>,
    /// `requirements.max_water_probability` against the runs' water landings (absent when the
    /// mission sets none; for a robust mission also an entry of `chance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water_landing: Option<ChanceResult>,
    /// What the report rests on (also printed on stderr): the scenario's warnings, then the runs'
    /// aggregated per code (`count`: how many runs had it, e.g. `outside_dem` for the runs that left
    /// the DEM), then the report's own (no landing footprint when fewer than two runs landed).
    pub warnings: Vec<Warning>,
    #[serde(skip)]
    pub results: Vec<RunResult>,
}

/// What a Monte Carlo of an ensemble scenario should say about itself: generic wind dispersions
/// drawn on top of the members (the forecast's uncertainty counted twice, unless they stand for
/// something the members lack), and members too few runs drew to say much about them.
fn ensemble_warnings(mission: &Mission, d: &Dispersions, runs: usize) -> Vec<Warning> {
    let Some(e) = mission.scenario().ensemble() else { return Vec::new() };
    let mut w = Vec::new();
    match d.wind_for(true) {
        crate::config::dispersions::WindDispersion::None => {}
        other => w.push(Warning::new(
            WarningCode::EnsembleWindDispersion,
            format!(
                "dispersions.wind is `{}` although the weather is an ensemble of {} members: the runs draw a generic wind error on top of each member's winds, so the forecast's wind uncertainty counts twice unless that dispersion stands for something the members lack",
                other.as_str(),
                e.members.len()
            ),
        )),
    }
    if runs < 2 * e.members.len() {
        w.push(Warning::new(
            WarningCode::EnsembleMembersUndersampled,
            format!(
                "{runs} runs for {} members: some members are drawn once or not at all; give --runs of at least {} for per-member statistics",
                e.members.len(),
                10 * e.members.len()
            ),
        ));
    }
    w
}

/// Flies `runs` dispersed runs of `strategy` for `mission` with dispersions `d` (usually
/// [`Mission::dispersions`]); run k draws from stream k of `seed`, so the report is the same on any
/// number of threads and any run replays alone ([`crate::dispersed_run`]).
///
/// ```
/// let mission = zpb::Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json"))?;
/// let strategy = zpb::Strategy::paper(1800.0, 10_000.0, 1.0)?;
/// let r = zpb::monte_carlo(&mission, &strategy, mission.dispersions(), 8, 1, &zpb::Quiet)?;
/// assert_eq!(r.runs, 8);
/// assert!((0.0..=1.0).contains(&r.probability_inside_airspace));
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn run(
    mission: &Mission,
    strategy: &Strategy,
    d: &Dispersions,
    runs: usize,
    seed: u64,
    progress: &dyn Observer,
) -> Result<Report, ZpbError> {
    d.validate(&mission.path)?;
    mission.check_dispersions(d)?;
    let done = Counter::new(progress, "montecarlo runs", Some(runs), 10);
    let results: Vec<RunResult> = (0..runs as u64)
        .into_par_iter()
        .map(|k| {
            let r = run_one(mission, strategy, d, seed, k).map(|(r, _)| r);
            done.tick(String::new);
            r
        })
        .collect::<Result<_, _>>()?;
    drop(done);
    let mut outcomes = std::collections::BTreeMap::new();
    for r in &results {
        *outcomes.entry(r.outcome.as_str().to_string()).or_insert(0) += 1;
    }
    let points = landing_points(&results);
    let all: Vec<&RunResult> = results.iter().collect();
    let frac = |f: &dyn Fn(&RunResult) -> bool| share(&all, f);
    let by_variant = d
        .model_variants
        .iter()
        .map(|m| {
            let mine: Vec<&RunResult> =
                results.iter().filter(|r| r.variant.as_deref() == Some(m.name.as_str())).collect();
            VariantStats {
                name: m.name.clone(),
                probability: m.probability,
                runs: mine.len(),
                probability_feasible: share(&mine, |r| r.feasible),
                probability_inside_airspace: share(&mine, |r| r.airspace_clearance_km >= 0.0),
                landing_speed_m_s: percentiles(mine.iter().filter_map(|r| r.landing_speed_m_s)),
            }
        })
        .collect();
    let ensemble = mission.scenario().ensemble();
    let by_member = ensemble.map_or(Vec::new(), |e| by_member(&e.members.numbers(), &results));
    let mut worst = results.clone();
    worst.sort_by(|a, b| b.cost.total_cmp(&a.cost).then(a.run.cmp(&b.run)));
    worst.truncate(5);
    let footprint = footprint(&points);
    let judgements: Vec<RunJudgement> = results.iter().filter_map(|r| r.judgement).collect();
    let max_water = mission.requirements.max_water_probability;
    let mut warnings = mission.scenario.warnings().to_vec();
    warnings.extend(warning::aggregate_runs(results.iter().map(|r| (r.run, &r.warnings[..])), runs));
    if footprint.is_none() {
        warnings.push(Warning::new(
            WarningCode::FewLandings,
            format!(
                "only {} of {runs} runs landed: no landing footprint (mean point, ellipses, 95 % radius) and no landing scatter plot",
                points.len()
            ),
        ));
    }
    warnings.extend(ensemble_warnings(mission, d, runs));
    Ok(Report {
        mission: mission.name().to_string(),
        runs,
        seed,
        dispersions: d.for_scenario(ensemble.is_some()),
        strategy: strategy.clone(),
        outcomes,
        footprint,
        clusters: clusters(&results),
        probability_inside_airspace: frac(&|r| r.airspace_clearance_km >= 0.0),
        probability_feasible: frac(&|r| r.feasible),
        probability_water_landing: frac(&|r| r.landing_surface == Some(Surface::Water)),
        landing_speed_m_s: percentiles(results.iter().filter_map(|r| r.landing_speed_m_s)),
        flight_time_s: percentiles(results.iter().map(|r| r.flight_time_s)),
        ballast_left_kg: percentiles(results.iter().map(|r| r.ballast_left_kg)),
        by_variant,
        by_member,
        worst_runs: worst,
        chance: mission.robust.as_ref().map(|rb| ChanceReport::new(&rb.chance, max_water, &judgements)),
        water_landing: max_water.map(|m| water_result(m, &judgements)),
        warnings,
        results,
    })
}
