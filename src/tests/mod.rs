//! Tests of crate internals that span layers (moved from tests/ when the modules became private).
mod balloon;
mod bexus32_track;
mod browser;
mod closed_loop;
mod config;
mod descent_start;
mod drift;
mod ensemble;
mod environment;
mod flight;
mod gfs;
mod hardening;
mod kml;
mod latency90;
mod montecarlo;
mod onboard;
mod physics_terms;
mod planner;
mod planning;
mod plots;
mod replan;
mod robust;
mod sampling;
mod surface;
mod terrain;
mod track;
mod validation;
mod variants;
mod weather;
mod weather_box;

use crate::error::ZpbError;

/// A validation error's source, field and value (`Invalid` or `Input`), for tests that match the
/// variant and its fields rather than the message's words.
pub(crate) fn invalid(e: &ZpbError) -> Option<(&str, &str, &str)> {
    match e {
        ZpbError::Invalid { path, field, value, .. } | ZpbError::Input { path, field, value, .. } => {
            Some((path.as_str(), field.as_str(), value.as_str()))
        }
        _ => None,
    }
}

/// The field a validation error names (see [`invalid`]).
pub(crate) fn field(e: &ZpbError) -> &str {
    invalid(e).map_or("", |(_, f, _)| f)
}

/// A scenario from an edited scenario file (relative file names from the working folder).
pub(crate) fn scenario_from_file(
    name: &str,
    file: crate::config::scenario_file::ScenarioFile,
) -> Result<crate::Scenario, ZpbError> {
    crate::Scenario::from_file_in(name, file, std::path::Path::new("."))
}
