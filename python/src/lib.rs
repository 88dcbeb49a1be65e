//! `zpb._native`: the library for Python, as thin a layer as the CLI (`cli/src/main.rs`), which it
//! follows step by step (the same loading, checks, entry points and input echo), so that each result is
//! the object `zpb … --json` prints, by construction: it leaves here as that JSON text. The package
//! `zpb` (python/zpb/__init__.py) turns Python inputs into the [`Input`]s taken here, checks the
//! arguments the CLI's parser checks, and the JSON into dicts and arrays.
//!
//! Every computation runs with the GIL released ([`Python::detach`]): other Python threads go on while
//! zpb flies, plans or disperses (on its own threads, as the CLI does).

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use zpb::output::trajectory_csv;
use zpb::{Mission, Quiet, Scenario, Strategy};

create_exception!(
    zpb,
    ZpbError,
    PyValueError,
    "An error of zpb (bad input, an input file that cannot be read, a flight or plan that cannot be computed), with the message the CLI prints after `error: `."
);

/// An input file: `(path, None)` reads the file at `path`; `(name, Some(json))` parses `json` (from a
/// dict or a string) and names it `name` in messages, its relative file names starting from the
/// working folder.
type Input = (String, Option<String>);

/// What a call leaves with: the CLI's `--json` object as text, and what the CLI would print on stderr
/// (`note: …` about the inputs, `warning: …` about the result), for Python's `warnings`.
type Output = (String, Vec<String>, Vec<String>);

/// What a call can fail with: zpb's error, or (never in practice) the JSON text of a result.
enum Error {
    Zpb(zpb::ZpbError),
    Json(serde_json::Error),
}

impl From<zpb::ZpbError> for Error {
    fn from(e: zpb::ZpbError) -> Self {
        Error::Zpb(e)
    }
}

impl From<serde_json::Error> for Error {
    fn from(e: serde_json::Error) -> Self {
        Error::Json(e)
    }
}

/// A result's warnings as the CLI prints them: the `note:` lines' texts, then the `warning:` lines'.
fn split(warnings: &[zpb::Warning]) -> (Vec<String>, Vec<String>) {
    let (notes, flagged): (Vec<&zpb::Warning>, Vec<&zpb::Warning>) = warnings.iter().partition(|w| w.code.is_note());
    let text = |v: Vec<&zpb::Warning>| v.into_iter().map(|w| w.message.clone()).collect();
    (text(notes), text(flagged))
}

/// The message of `e` as the CLI prints it (`{:#}` of anyhow): the error and its causes, joined by `: `.
fn message(e: &Error) -> String {
    match e {
        Error::Zpb(e) => e.chain(),
        Error::Json(e) => format!("the result could not be written as JSON: {}", zpb::error::chain(e)),
    }
}

/// Runs `work` with the GIL released; its error becomes a [`ZpbError`].
fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> Result<T, Error> + Send) -> PyResult<T> {
    py.detach(work).map_err(|e| ZpbError::new_err(message(&e)))
}

/// The scenario; the embedded paper baseline when none is given.
fn load_scenario(input: Option<&Input>) -> Result<Scenario, Error> {
    Ok(match input {
        None => Scenario::embedded_default(),
        Some((path, None)) => Scenario::from_path(path)?,
        Some((name, Some(json))) => Scenario::from_json_at(json, Path::new(name))?,
    })
}

fn load_strategy(input: &Input) -> Result<Strategy, Error> {
    Ok(match input {
        (path, None) => Strategy::from_path(path)?,
        (name, Some(json)) => Strategy::from_json_at(json, Path::new(name))?,
    })
}

fn load_mission(input: &Input) -> Result<Mission, Error> {
    Ok(match input {
        (path, None) => Mission::from_path(path)?,
        (name, Some(json)) => Mission::from_json_at(json, Path::new(name))?,
    })
}

/// `zpb simulate [SCENARIO] [--strategy FILE] --json`, with the trajectory (`trajectory.csv` of
/// `--out`).
#[pyfunction]
#[pyo3(signature = (scenario=None, strategy=None))]
fn simulate(
    py: Python<'_>,
    scenario: Option<Input>,
    strategy: Option<Input>,
) -> PyResult<(String, String, Vec<String>, Vec<String>)> {
    detached(py, || {
        let scenario = load_scenario(scenario.as_ref())?;
        let flown = strategy.as_ref().map_or(Ok(Strategy::None {}), load_strategy)?;
        // Checked against the scenario it will fly (latency, parachute), as the CLI's `load_strategy_for`.
        flown.check_for(strategy.as_ref().map_or("", |s| &s.0), &scenario)?;
        let (flight, mut summary) = zpb::fly(&scenario, &flown)?;
        summary.inputs = Some(scenario.inputs_echo(&flown, strategy.as_ref().map(|s| s.0.as_str())));
        let (notes, flagged) = split(&summary.warnings);
        Ok((serde_json::to_string(&summary)?, trajectory_csv(&scenario, &flight), notes, flagged))
    })
}

/// `zpb plan MISSION --json`: the open-loop planner, or the robust one for a mission with a `robust`
/// block.
#[pyfunction]
fn plan(py: Python<'_>, mission: Input) -> PyResult<Output> {
    detached(py, || {
        let mission = load_mission(&mission)?;
        if mission.is_robust() {
            let mut result = zpb::plan_robust(&mission, &Quiet)?;
            result.plan.summary.inputs = Some(mission.inputs_echo(&result.plan.strategy, None));
            let (notes, flagged) = split(&result.plan.warnings);
            Ok((serde_json::to_string(&result)?, notes, flagged))
        } else {
            let mut result = zpb::plan(&mission, &Quiet)?;
            result.summary.inputs = Some(mission.inputs_echo(&result.strategy, None));
            let (notes, flagged) = split(&result.warnings);
            Ok((serde_json::to_string(&result)?, notes, flagged))
        }
    })
}

/// `zpb montecarlo MISSION --runs N --seed S [--strategy FILE] --json`: without a strategy, the
/// mission is planned first.
#[pyfunction]
#[pyo3(signature = (mission, runs, seed, strategy=None))]
fn monte_carlo(py: Python<'_>, mission: Input, runs: usize, seed: u64, strategy: Option<Input>) -> PyResult<Output> {
    detached(py, || {
        let mission = load_mission(&mission)?;
        let dispersed = match &strategy {
            Some(input) => load_strategy(input)?,
            None if mission.is_robust() => zpb::plan_robust(&mission, &Quiet)?.plan.strategy,
            None => zpb::plan(&mission, &Quiet)?.strategy,
        };
        dispersed.check_for(strategy.as_ref().map_or(mission.source(), |s| &s.0), mission.scenario())?;
        let report = zpb::monte_carlo(&mission, &dispersed, mission.dispersions(), runs, seed, &Quiet)?;
        let (notes, flagged) = split(&report.warnings);
        Ok((serde_json::to_string(&report)?, notes, flagged))
    })
}

/// `zpb ballast-rate --drop-altitude M --float-min MIN [SCENARIO] --json`.
#[pyfunction]
#[pyo3(signature = (drop_altitude_m, float_min, scenario=None))]
fn ballast_rate(py: Python<'_>, drop_altitude_m: f64, float_min: f64, scenario: Option<Input>) -> PyResult<Output> {
    detached(py, || {
        let scenario = load_scenario(scenario.as_ref())?;
        let answer = zpb::ballast_rate(&scenario, drop_altitude_m, float_min * 60.0)?;
        let (notes, flagged) = split(scenario.warnings());
        Ok((serde_json::to_string(&answer)?, notes, flagged))
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ZpbError", m.py().get_type::<ZpbError>())?;
    m.add("ZPB_VERSION", zpb::ZPB_VERSION)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(ballast_rate, m)?)?;
    Ok(())
}
