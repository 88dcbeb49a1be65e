//! The perturbed inputs of one Monte Carlo run.
//!
//! Run k draws its perturbations from ChaCha8 seeded with the run seed and stream k, in a fixed order,
//! so each run depends only on (seed, k): the same numbers with one thread and with many, and any
//! run can be replayed alone. Normal deviates come from the Box–Muller transform. When the
//! dispersions list model variants, the run's variant is drawn last, from one more uniform deviate of
//! the same stream, so every other deviate is the same with or without them. With `wind: lead_time`
//! its wind errors are drawn after the ballast dispersion and before the variant; a scenario whose
//! weather is an ensemble draws the run's member last of all (one uniform deviate, every member
//! equally likely). The `fixed` wind deviates are drawn whichever wind dispersion is chosen (with a
//! zero σ when it is not `fixed`), so that the other dispersions draw the same numbers.

use crate::config::dispersions::{Dispersions, Faults, WindDispersion};
use crate::config::scenario::Scenario;
use crate::control::strategy::Strategy;
use crate::environment::sun::SunEphemeris;
use crate::environment::{LeadTimeWindError, Wind, WindPerturbation};
use crate::sim::setup::{ActuatorFaults, BallastJam, FlightSetup};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Normal deviates from a run's stream (Box–Muller).
struct Normals(ChaCha8Rng);

impl Normals {
    fn for_run(seed: u64, run: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(run);
        Self(rng)
    }
    fn next(&mut self) -> f64 {
        crate::numerics::standard_normal(&mut self.0)
    }
}

/// What run `run` of a Monte Carlo with `seed` flies: the dispersed scenario and strategy, with a
/// closed-loop strategy's measurement noise on the run's own seed (mixed from the strategy's seed,
/// `seed` and `run`; no draw from the run's stream, so the other perturbations do not depend on
/// it). Written as files ([`Scenario::to_json`], [`Strategy::to_json`]) they replay
/// the run exactly.
///
/// ```
/// let scenario = zpb::Scenario::embedded_default();
/// let strategy = zpb::Strategy::paper(1800.0, 10_000.0, 1.023)?;
/// let run = zpb::dispersed_run(&scenario, &strategy, &zpb::Dispersions::default(), 1, 7);
/// // The run's helium differs from the nominal fill (3 kg one-sigma) …
/// assert_ne!(run.scenario.helium_mass_kg(), scenario.helium_mass_kg());
/// // … and the written scenario reads back as the same run.
/// let replayed = zpb::Scenario::from_value(run.scenario.to_json())?;
/// assert_eq!(replayed.to_json(), run.scenario.to_json());
/// # Ok::<(), zpb::ZpbError>(())
/// ```
pub fn dispersed_run(scenario: &Scenario, strategy: &Strategy, d: &Dispersions, seed: u64, run: u64) -> DispersedRun {
    let mut p = perturbed_run(scenario, strategy, d, seed, run);
    p.strategy = p.strategy.with_noise_stream(seed, run);
    p
}

/// The inputs of one Monte Carlo run.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DispersedRun {
    pub scenario: Scenario,
    pub strategy: Strategy,
    /// Index into [`Dispersions::model_variants`] of the variant this run flies (None without
    /// variants).
    pub variant: Option<usize>,
    /// The number of the ensemble member this run flies (None when the weather is no ensemble).
    pub member: Option<u32>,
}

#[cfg(test)]
/// The scenario and strategy of run `run` (perturbations drawn in a fixed order, the model variant,
/// if any, last). Everything that samples runs (Monte Carlo, planners) goes through this function,
/// so model-form uncertainty reaches all of them.
pub fn perturbed(
    scenario: &Scenario,
    strategy: &Strategy,
    d: &Dispersions,
    seed: u64,
    run: u64,
) -> (Scenario, Strategy) {
    let p = perturbed_run(scenario, strategy, d, seed, run);
    (p.scenario, p.strategy)
}

/// Index of the variant a uniform deviate `u` in [0, 1) selects: the first whose cumulative
/// probability exceeds `u` (the last one if rounding leaves the sum just below `u`).
pub fn select_variant(probabilities: impl Iterator<Item = f64>, u: f64) -> usize {
    let mut cum = 0.0;
    let mut last = 0;
    for (k, p) in probabilities.enumerate() {
        cum += p;
        last = k;
        if u < cum {
            return k;
        }
    }
    last
}

/// Moves the film's solar absorptivity by `delta`; what it absorbs more it transmits and reflects less,
/// in their nominal proportion (τ/ρ kept), so α + τ + ρ = 1 holds and α may range over [0, 1].
/// (Taking the change from the reflectivity alone, as before, clamped α at 1 − τ: 0.35 on the Table 1
/// film, 1σ above its 0.33, so 16 % of the runs sat on the bound and the realised σ was 0.0173, not
/// the configured 0.02.) The draw is clamped only where α would leave [0, 1] — 16σ away on that film —
/// and where α + τ would fall below `MIN_ABSORBED_OR_TRANSMITTED` (a film reflecting nearly all).
pub(crate) fn disperse_absorptivity(o: &mut crate::balloon::heat::FilmOptics, delta: f64) {
    use crate::config::scenario::MIN_ABSORBED_OR_TRANSMITTED;
    let (a0, t0) = (o.solar_absorptivity, o.solar_transmissivity);
    // The transmitted share of what is not absorbed (1 when nothing is left to share: α0 = 1).
    let share = if a0 < 1.0 { t0 / (1.0 - a0) } else { 1.0 };
    let lowest = if share < 1.0 { ((MIN_ABSORBED_OR_TRANSMITTED - share) / (1.0 - share)).max(0.0) } else { 0.0 };
    let a = (a0 + delta).clamp(lowest, 1.0);
    o.solar_absorptivity = a;
    o.solar_transmissivity = share * (1.0 - a);
}

/// [`perturbed`], also saying which model variant the run flies.
pub fn perturbed_run(scenario: &Scenario, strategy: &Strategy, d: &Dispersions, seed: u64, run: u64) -> DispersedRun {
    let d = &d.for_scenario(scenario.ensemble().is_some());
    let mut n = Normals::for_run(seed, run);
    let mut sc = scenario.clone();
    let helium = sc.setup.initial.helium_mass_kg;
    sc.setup.initial.helium_mass_kg = (helium + d.helium_mass_sd_kg * n.next()).max(0.01 * helium);
    let delay = (d.launch_delay_sd_s * n.next()).abs();
    let env = &mut sc.setup.environment;
    if delay > 0.0 {
        env.launch_time = env.launch_time.plus_seconds(delay);
        env.sun = SunEphemeris::new(env.sun.model(), env.launch_time, sc.setup.time_limit_s);
    }
    let speed_scale = (1.0 + d.wind_speed_scale_sd * n.next()).max(0.0);
    let rotation_deg = d.wind_direction_sd_deg * n.next();
    let nbands = (40_000.0 / d.wind_band_m).ceil() as usize;
    let bands = (0..nbands)
        .map(|_| ((1.0 + d.wind_band_speed_sd * n.next()).max(0.0), d.wind_band_direction_sd_deg * n.next()))
        .collect();
    env.wind_perturbation = Some(WindPerturbation::new(speed_scale, rotation_deg, d.wind_band_m, bands));
    sc.setup.scales.drag = (1.0 + d.drag_scale_sd * n.next()).max(0.1);
    disperse_absorptivity(&mut sc.setup.system.optics, d.solar_absorptivity_sd * n.next());
    let o = &mut sc.setup.system.optics;
    o.ir_emissivity = (o.ir_emissivity + d.ir_emissivity_sd * n.next()).clamp(0.01, 1.0);
    sc.setup.system.valve_coefficient *= (1.0 + d.valve_coefficient_sd * n.next()).max(0.0);
    // The hopper's flow error acts in the plant: delivered = factor × commanded (a flight computer
    // knows what it commands, not what is delivered).
    sc.setup.ballast_flow_factor = (1.0 + d.ballast_rate_sd * n.next()).max(0.0);
    // The wind error growing with lead time, after the others (the mission checked that the wind is
    // a forecast with a run time).
    if d.wind == Some(WindDispersion::LeadTime) {
        if let Wind::Gfs(field) = &sc.setup.environment.wind {
            if let Some(run_unix_s) = field.latest_run_unix_s() {
                let bands = (0..nbands).map(|_| (n.next(), n.next())).collect();
                let sd_by_lead = d
                    .wind_error_by_lead
                    .iter()
                    .map(|r| (r.lead_h * 3600.0, r.rms_m_s / std::f64::consts::SQRT_2))
                    .collect();
                sc.setup.environment.wind_error =
                    Some(LeadTimeWindError { run_unix_s, sd_by_lead, band_m: d.wind_band_m, bands });
            }
        }
    }
    // Model-form uncertainty: drawn after every other deviate, so they do not depend on it.
    let variant = (!d.model_variants.is_empty()).then(|| {
        let u: f64 = n.0.random::<f64>();
        let k = select_variant(d.model_variants.iter().map(|m| m.probability), u);
        sc.setup.system.form = d.model_variants[k].model;
        k
    });
    // The ensemble member, last: every member equally likely.
    let member = scenario.ensemble().map(|e| {
        let u: f64 = n.0.random::<f64>();
        let k = ((u * e.members.len() as f64) as usize).min(e.members.len() - 1);
        sc.fly_member_index(k);
        e.members.number(k)
    });
    sc.setup.faults = draw_faults(&d.faults, seed, run);
    if matches!(strategy, Strategy::ClosedLoop(c) if c.law.predictive.is_some() || c.descent_start.is_some()) {
        sc.setup.flight_computer_model = Some(Arc::new(flight_computer_model(scenario, &sc.setup)));
    }
    DispersedRun { scenario: sc, strategy: strategy.clone(), variant, member }
}

/// What the flight computer of a dispersed run predicts with: the nominal scenario (balloon, fill,
/// forecast, model), launched when this run launched (the launch time is known on board); or, when
/// the nominal scenario names a flight computer's model of its own, that one (a model has none).
fn flight_computer_model(nominal: &Scenario, run: &FlightSetup) -> FlightSetup {
    let mut m = nominal.setup.onboard_model().clone();
    m.flight_computer_model = None;
    let env = &mut m.environment;
    if env.launch_time != run.environment.launch_time {
        env.launch_time = run.environment.launch_time;
        env.sun = SunEphemeris::new(env.sun.model(), env.launch_time, m.time_limit_s);
    }
    m
}

/// A salt that separates the fault stream from the perturbation stream of the same (seed, run).
const FAULT_STREAM_SALT: u64 = 0x6661_756c_7473; // "faults"

/// The actuator faults of run `run`, from a stream of their own (seed mixed with a salt, stream
/// `run`): per fault a uniform deviate against its probability, then the jam's start.
fn draw_faults(f: &Faults, seed: u64, run: u64) -> ActuatorFaults {
    if f.is_none() {
        return ActuatorFaults::default();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ FAULT_STREAM_SALT);
    rng.set_stream(run);
    let mut hit = |p: f64| rng.random::<f64>() < p;
    let stuck_closed = f.valve_stuck_closed.filter(|x| hit(x.probability));
    let stuck_open = f.valve_stuck_open.filter(|x| hit(x.probability));
    let jam = f.ballast_jam.filter(|x| hit(x.probability));
    ActuatorFaults {
        valve_stuck_closed_s: stuck_closed.map_or(0.0, |x| x.duration_s),
        valve_stuck_open_s: stuck_open.map_or(0.0, |x| x.duration_s),
        ballast_jam: jam.map(|j| BallastJam { start_s: j.within_s * rng.random::<f64>(), duration_s: j.duration_s }),
    }
}
