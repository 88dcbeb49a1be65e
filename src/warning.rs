//! Warnings: what a result rests on that the user should know (the ground assumed flat, a flight
//! that left the DEM or the forecast, a water landing, …), one type for every output. Each has a
//! stable machine-readable code, a sentence for people and a count (how often it happened in one
//! flight, or in how many runs of a Monte Carlo). The CLI prints them on stderr from the same list
//! that `summary.json`, `plan.json` and `montecarlo.json` carry as `warnings: [{code, message,
//! count}]` (as tawhiri returns warnings with its predictions). Beside the layers: it imports nothing
//! of the crate, so every layer can raise one.

use serde::{Deserialize, Serialize};

/// What a warning is about, serialised as a stable snake_case code. New codes may be added (the enum
/// is non-exhaustive); a code is never renamed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum WarningCode {
    /// No DEM and no forecast surface height: the ground is `ground.elevation_m` everywhere.
    GroundAssumedFlat,
    /// The track came below the DEM's ceiling where the DEM has no elevation (no tile, or voids);
    /// the ground there came from the fallback.
    OutsideDem,
    /// The track left the horizontal box of a regional forecast grid.
    OutsideWeatherBox,
    /// The flight outlasted the forecast's valid times (the nearest forecast held).
    OutsideWeatherTime,
    /// The landing point is in water (sea or lake).
    WaterLanding,
    /// The ground model's height at the launch point differs from `ground.elevation_m`.
    LaunchElevationDiffers,
    /// Where the weather comes from, with its valid span (informational).
    WeatherSource,
    /// A sounding's levels: counts of values missing and levels dropped (informational).
    SoundingLevels,
    /// A sounding launched far (in time) from the flight's launch.
    SoundingFarInTime,
    /// A sounding made far from the launch point.
    SoundingFarInPlace,
    /// Above a sounding's top the wind is held at its top value.
    WindHeldAboveTop,
    /// The ground lies below a sounding's lowest level: its lowest layer is extended down.
    GroundBelowSounding,
    /// A strategy's altitude trigger that the flight never met.
    TriggerNeverMet,
    /// A mission raised the scenario's time limit.
    TimeLimitRaised,
    /// Fewer than two runs of a Monte Carlo landed: no footprint.
    FewLandings,
    /// A Monte Carlo run (or planner sample) whose flight failed; the others are kept.
    RunFailed,
    /// A generic wind dispersion drawn on top of an ensemble's members (the uncertainty counted twice).
    EnsembleWindDispersion,
    /// Fewer Monte Carlo runs than twice the ensemble's members: per-member statistics are thin.
    EnsembleMembersUndersampled,
    /// Which member of an ensemble a single flight flies (informational).
    EnsembleMember,
    /// A mission's `fixed` wind dispersions not drawn because the weather is an ensemble (informational).
    GenericWindDispersionOff,
    /// An actuator fault drawn for the flight acted (valve stuck closed or open, ballast jam).
    ActuatorFault,
    /// A robust mission's planner samples are too few to see its tightest chance requirement's
    /// allowed miss (the zero-failure count, `planner::chance::zero_failure_samples`).
    FewPlannerSamples,
}

impl WarningCode {
    /// The code as written in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            WarningCode::GroundAssumedFlat => "ground_assumed_flat",
            WarningCode::OutsideDem => "outside_dem",
            WarningCode::OutsideWeatherBox => "outside_weather_box",
            WarningCode::OutsideWeatherTime => "outside_weather_time",
            WarningCode::WaterLanding => "water_landing",
            WarningCode::LaunchElevationDiffers => "launch_elevation_differs",
            WarningCode::WeatherSource => "weather_source",
            WarningCode::SoundingLevels => "sounding_levels",
            WarningCode::SoundingFarInTime => "sounding_far_in_time",
            WarningCode::SoundingFarInPlace => "sounding_far_in_place",
            WarningCode::WindHeldAboveTop => "wind_held_above_top",
            WarningCode::GroundBelowSounding => "ground_below_sounding",
            WarningCode::TriggerNeverMet => "trigger_never_met",
            WarningCode::TimeLimitRaised => "time_limit_raised",
            WarningCode::FewLandings => "few_landings",
            WarningCode::RunFailed => "run_failed",
            WarningCode::EnsembleWindDispersion => "ensemble_wind_dispersion",
            WarningCode::EnsembleMembersUndersampled => "ensemble_members_undersampled",
            WarningCode::GenericWindDispersionOff => "generic_wind_dispersion_off",
            WarningCode::EnsembleMember => "ensemble_member",
            WarningCode::ActuatorFault => "actuator_fault",
            WarningCode::FewPlannerSamples => "few_planner_samples",
        }
    }

    /// Informational codes (printed as `note:` on stderr): they state the inputs' facts rather than
    /// an assumption that may be wrong.
    pub fn is_note(self) -> bool {
        matches!(
            self,
            WarningCode::WeatherSource
                | WarningCode::SoundingLevels
                | WarningCode::WindHeldAboveTop
                | WarningCode::GroundBelowSounding
                | WarningCode::TimeLimitRaised
                | WarningCode::GenericWindDispersionOff
                | WarningCode::EnsembleMember
        )
    }
}

impl std::fmt::Display for WarningCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One warning: its code, a sentence for people, and how often it happened (occurrences in one
/// flight, or runs of a Monte Carlo).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Warning {
    pub code: WarningCode,
    pub message: String,
    pub count: u32,
}

impl Warning {
    /// A warning that happened once.
    pub fn new(code: WarningCode, message: impl Into<String>) -> Self {
        Self { code, message: message.into(), count: 1 }
    }

    /// The line printed on stderr: `note: …` or `warning: …` (with the count when above one).
    pub fn line(&self) -> String {
        let kind = if self.code.is_note() { "note" } else { "warning" };
        format!("{kind}: {}", self.message)
    }
}

/// Adds `w` to `list`, or raises the count of the entry with its code and message.
#[cfg(test)]
pub fn push(list: &mut Vec<Warning>, w: Warning) {
    match list.iter_mut().find(|x| x.code == w.code && x.message == w.message) {
        Some(x) => x.count = x.count.saturating_add(w.count),
        None => list.push(w),
    }
}

/// The warnings of many runs aggregated per code: count = the number of runs that had the code,
/// message = the first such run's message, prefixed with how many runs (`in 3 of 100 runs (first:
/// run 17): …`). `runs` holds (run number, that run's warnings); codes come out in their order of
/// first appearance.
pub fn aggregate_runs<'a>(runs: impl IntoIterator<Item = (u64, &'a [Warning])>, total_runs: usize) -> Vec<Warning> {
    let mut out: Vec<(Warning, u64)> = Vec::new();
    for (run, ws) in runs {
        let mut seen: Vec<WarningCode> = Vec::new();
        for w in ws {
            if seen.contains(&w.code) {
                continue;
            }
            seen.push(w.code);
            match out.iter_mut().find(|(x, _)| x.code == w.code) {
                Some((x, _)) => x.count = x.count.saturating_add(1),
                None => out.push((Warning { code: w.code, message: w.message.clone(), count: 1 }, run)),
            }
        }
    }
    out.into_iter()
        .map(|(mut w, first)| {
            w.message = format!("in {} of {total_runs} runs (first: run {first}): {}", w.count, w.message);
            w
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_stable_snake_case() {
        let w = Warning::new(WarningCode::OutsideWeatherBox, "left the box");
        assert_eq!(
            serde_json::to_string(&w).unwrap(),
            r#"{"code":"outside_weather_box","message":"left the box","count":1}"#
        );
        assert_eq!(serde_json::to_value(WarningCode::GroundAssumedFlat).unwrap(), "ground_assumed_flat");
        for c in [WarningCode::OutsideDem, WarningCode::WaterLanding, WarningCode::FewLandings] {
            assert_eq!(serde_json::to_value(c).unwrap(), c.as_str());
        }
    }

    #[test]
    fn runs_aggregate_per_code() {
        let a = [Warning::new(WarningCode::OutsideDem, "a"), Warning::new(WarningCode::OutsideDem, "a again")];
        let b = [Warning::new(WarningCode::WaterLanding, "b"), Warning::new(WarningCode::OutsideDem, "c")];
        let agg = aggregate_runs([(4, &a[..]), (9, &b[..]), (11, &[][..])], 12);
        assert_eq!(agg.len(), 2);
        // Two runs had outside_dem (run 4 twice counts once), one had water_landing.
        assert_eq!((agg[0].code, agg[0].count), (WarningCode::OutsideDem, 2));
        assert_eq!(agg[0].message, "in 2 of 12 runs (first: run 4): a");
        assert_eq!((agg[1].code, agg[1].count), (WarningCode::WaterLanding, 1));
        let mut list = vec![];
        push(&mut list, Warning::new(WarningCode::OutsideDem, "x"));
        push(&mut list, Warning::new(WarningCode::OutsideDem, "x"));
        assert_eq!(list[0].count, 2);
    }
}
