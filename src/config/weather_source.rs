//! The weather files a scenario names (soundings, GFS GRIB2, ensembles of GFS-like members), read
//! relative to the scenario's folder with errors that name the scenario field.

use crate::config::ensemble::EnsembleWeather;
use crate::config::scenario_file::{AtmosphereFile, EnsembleSource, GfsSource, ScenarioFile, SoundingSource, WindFile};
use crate::config::validate::{read_bytes, read_text, Validator};
use crate::environment::time::UtcInstant;
use crate::environment::weather::ensemble::GfsEnsemble;
use crate::environment::weather::gfs::{GfsField, GfsFiles, OutsideTime};
use crate::environment::weather::sounding::{Sounding, SoundingFormat};
use crate::error::ZpbError;
use crate::warning::{Warning, WarningCode};
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;

/// Largest sounding file, bytes.
pub const MAX_SOUNDING_BYTES: u64 = 64 << 20;
/// Largest GRIB2 file, bytes.
pub const MAX_GRIB_BYTES: u64 = 1 << 30;

/// Most members an ensemble may have (the GEFS has 31, the ECMWF ensemble 51).
pub const MAX_ENSEMBLE_MEMBERS: usize = 100;

/// The GFS field (or the ensemble) of a scenario, read once even when the atmosphere and the wind
/// both name it.
#[derive(Default)]
pub struct GfsCache {
    loaded: Option<(Vec<String>, Arc<GfsField>)>,
    /// The ensemble, as named, and the index of the member flown.
    ensemble: Option<(EnsembleSource, Arc<GfsEnsemble>, usize)>,
    /// What the scenario this one is nested in read (see [`GfsCache::nested`]).
    outer: Option<Box<Outer>>,
}

/// The forecasts a scenario read, for a scenario nested in it, and the flight they were checked for.
struct Outer {
    loaded: Option<(Vec<String>, Arc<GfsField>)>,
    ensemble: Option<(EnsembleSource, Arc<GfsEnsemble>)>,
    /// What the outer scenario's checks of its forecasts depended on: they hold for a nested
    /// scenario that has the same.
    checked_for: CheckedFor,
}

/// What the checks of a scenario's forecasts depend on (see [`check_coverage`]): the launch, the
/// time limit and the weather sources (whichever ensemble member they fly).
#[derive(PartialEq)]
struct CheckedFor {
    launch: (f64, f64, String),
    time_limit_s: f64,
    atmosphere: AtmosphereFile,
    wind: WindFile,
}

impl CheckedFor {
    fn of(f: &ScenarioFile) -> Self {
        let (mut atmosphere, mut wind) = (f.atmosphere.clone(), f.wind.clone());
        if let AtmosphereFile::Ensemble(e) = &mut atmosphere {
            e.member = None;
        }
        if let WindFile::Ensemble(e) = &mut wind {
            e.member = None;
        }
        let l = &f.launch;
        Self {
            launch: (l.latitude_deg, l.longitude_deg, l.time_utc.clone()),
            time_limit_s: f.time_limit_s,
            atmosphere,
            wind,
        }
    }
}

impl GfsCache {
    /// The cache for a scenario nested in `outer`, the one this cache read (the flight computer's
    /// model, `perturbation.flight_computer`): when the nested scenario has the same launch, time
    /// limit and weather sources (so that the checks of the files hold for it), the GFS files already read are not read
    /// again, nor is the same ensemble, of which the nested scenario may fly another member (sharing
    /// the outer scenario's unpacked field).
    pub fn nested(&self, outer: &ScenarioFile) -> GfsCache {
        GfsCache {
            loaded: None,
            ensemble: None,
            outer: Some(Box::new(Outer {
                loaded: self.loaded.clone(),
                ensemble: self.ensemble.as_ref().map(|(src, members, _)| (src.clone(), members.clone())),
                checked_for: CheckedFor::of(outer),
            })),
        }
    }

    /// What the outer scenario read, if it was checked for the flight of `f`.
    fn outer_for(&self, f: &ScenarioFile) -> Option<&Outer> {
        self.outer.as_deref().filter(|o| o.checked_for == CheckedFor::of(f))
    }
}

/// Reads GRIB2 files named by `field.paths` (relative to `base`) and checks them without unpacking.
fn read_gfs_files(v: &Validator<'_>, field: &str, paths: &[String], base: &Path) -> Result<GfsFiles, ZpbError> {
    if paths.is_empty() {
        return Err(v.fail(&format!("{field}.paths"), "[]", "name at least one GRIB2 file"));
    }
    let mut files = Vec::new();
    for p in paths {
        let full = base.join(p);
        let bytes =
            read_bytes(&full, "GRIB2", MAX_GRIB_BYTES).map_err(|e| v.unusable(&format!("{field}.paths"), p, e))?;
        files.push((full.to_string_lossy().to_string(), bytes));
    }
    GfsFiles::read(files).map_err(|e| v.unusable(&format!("{field}.paths"), format!("{paths:?}"), e))
}

/// What the coverage check reads of a forecast: its grid and its valid times, from the files before
/// they are unpacked or from a field already unpacked (the same grid and times).
trait Coverage {
    fn covers(&self, lat_deg: f64, lon_deg: f64) -> bool;
    /// Valid times covered (first, last), Unix seconds.
    fn time_span_unix_s(&self) -> (f64, f64);
}

impl Coverage for GfsFiles {
    fn covers(&self, lat_deg: f64, lon_deg: f64) -> bool {
        GfsFiles::covers(self, lat_deg, lon_deg)
    }
    fn time_span_unix_s(&self) -> (f64, f64) {
        GfsFiles::time_span_unix_s(self)
    }
}

impl Coverage for GfsField {
    fn covers(&self, lat_deg: f64, lon_deg: f64) -> bool {
        GfsField::covers(self, lat_deg, lon_deg)
    }
    fn time_span_unix_s(&self) -> (f64, f64) {
        GfsField::time_span_unix_s(self)
    }
}

/// Checks that a forecast covers the launch point and, with `outside_time: error`, the flight's
/// whole time window; returns its valid span in words.
fn check_coverage(
    v: &Validator<'_>,
    field: &str,
    gfs: &impl Coverage,
    outside_time: OutsideTime,
    f: &ScenarioFile,
) -> Result<String, ZpbError> {
    if !gfs.covers(f.launch.latitude_deg, f.launch.longitude_deg) {
        return Err(v.fail(
            "launch",
            format!("{}, {}", f.launch.latitude_deg, f.launch.longitude_deg),
            format!("the launch point is outside the {field} field's grid"),
        ));
    }
    let (t0, t1) = gfs.time_span_unix_s();
    let launch = UtcInstant::parse(&f.launch.time_utc).map(|t| t.unix_seconds()).unwrap_or(t0);
    let span = format!("{} to {}", UtcInstant::from_unix_seconds(t0), UtcInstant::from_unix_seconds(t1));
    if outside_time == OutsideTime::Error && (launch < t0 - 1.0 || launch + f.time_limit_s > t1 + 1.0) {
        return Err(v.fail(&format!("{field}.outside_time"), "error", format!("the forecast is valid {span} but the flight may run from launch to launch + time_limit_s; shorten time_limit_s, add forecast files, or choose `hold`")));
    }
    Ok(span)
}

/// The note that names where a field's forecast comes from and what happens outside its span.
fn source_note(field: &str, span: &str, outside_time: OutsideTime) -> Warning {
    Warning::new(
        WarningCode::WeatherSource,
        match outside_time {
            OutsideTime::Hold => {
                format!("{field} from GFS, valid {span}; outside that span the nearest forecast is held")
            }
            OutsideTime::Error => format!("{field} from GFS, valid {span}"),
        },
    )
}

/// Where `src` differs from the ensemble the atmosphere named, which the wind must repeat (a run flies
/// one member of one ensemble for both fields, read by the same rules): the key, its value here and
/// the rule, to name in the error.
fn ensemble_difference(named: &EnsembleSource, src: &EnsembleSource) -> (&'static str, String, String) {
    fn text<T: Serialize>(x: &T) -> String {
        match serde_json::to_value(x) {
            Ok(serde_json::Value::String(s)) => s,
            Ok(other) => other.to_string(),
            Err(_) => String::new(),
        }
    }
    let same = |key: &str, atmosphere: String| {
        format!("the atmosphere's is {atmosphere}: both fields fly one ensemble, so give both the same {key} (or one of them another kind)")
    };
    let count = |n: usize| format!("{n} member{}", if n == 1 { "" } else { "s" });
    let member =
        |m: Option<u32>| m.map_or("left out (the control, or the first member)".to_string(), |m| m.to_string());
    if named.members != src.members {
        let rule = format!("names another ensemble than the atmosphere's ({}): a run flies one member for both, so give both the same members (or one of them another kind)", count(named.members.len()));
        ("members", count(src.members.len()), rule)
    } else if named.member != src.member {
        ("member", member(src.member), same("member", member(named.member)))
    } else if named.outside_time != src.outside_time {
        ("outside_time", text(&src.outside_time), same("outside_time", text(&named.outside_time)))
    } else {
        ("outside_box", text(&src.outside_box), same("outside_box", text(&named.outside_box)))
    }
}

impl GfsCache {
    pub fn load(
        &mut self,
        v: &Validator<'_>,
        field: &str,
        src: &GfsSource,
        base: &Path,
        f: &ScenarioFile,
        notes: &mut Vec<Warning>,
    ) -> Result<Arc<GfsField>, ZpbError> {
        // The atmosphere and the wind may name the same files: they are read once, but each field is
        // checked against its own `outside_time` and named in its own note.
        if let Some((paths, loaded)) = &self.loaded {
            if *paths == src.paths {
                let loaded = loaded.clone();
                let span = check_coverage(v, field, &*loaded, src.outside_time, f)?;
                notes.push(source_note(field, &span, src.outside_time));
                return Ok(loaded);
            }
        }
        if let Some((paths, field)) = self.outer_for(f).and_then(|o| o.loaded.clone()) {
            if paths == src.paths {
                self.loaded = Some((paths, field.clone()));
                return Ok(field);
            }
        }
        let files = read_gfs_files(v, field, &src.paths, base)?;
        let span = check_coverage(v, field, &files, src.outside_time, f)?;
        notes.push(source_note(field, &span, src.outside_time));
        let gfs = files.decode_parallel();
        let shared = Arc::new(gfs);
        self.loaded = Some((src.paths.clone(), shared.clone()));
        Ok(shared)
    }

    /// The ensemble a scenario names (read once when the atmosphere and the wind both name it) and
    /// the field of the member it flies. The members' files are read and checked in parallel; only
    /// the member flown is unpacked.
    pub fn ensemble(
        &mut self,
        v: &Validator<'_>,
        field: &str,
        src: &EnsembleSource,
        base: &Path,
        f: &ScenarioFile,
        notes: &mut Vec<Warning>,
    ) -> Result<Arc<GfsField>, ZpbError> {
        if let Some((named, members, flown)) = &self.ensemble {
            if named == src {
                return Ok(members.field(*flown));
            }
            let (name, value, rule) = ensemble_difference(named, src);
            return Err(v.fail(&format!("{field}.{name}"), value, rule));
        }
        if let Some((named, members)) = self.outer_for(f).and_then(|o| o.ensemble.clone()) {
            if (EnsembleSource { member: src.member, ..named }) == *src {
                let flown = flown_index(v, field, &members, src.member)?;
                let chosen = members.field(flown);
                self.ensemble = Some((src.clone(), members, flown));
                return Ok(chosen);
            }
        }
        let n = src.members.len();
        if n == 0 || n > MAX_ENSEMBLE_MEMBERS {
            return Err(v.fail(
                &format!("{field}.members"),
                n,
                format!("an ensemble needs 1 to {MAX_ENSEMBLE_MEMBERS} members"),
            ));
        }
        for (k, m) in src.members.iter().enumerate() {
            if src.members[..k].iter().any(|o| o.number == m.number) {
                return Err(v.fail(
                    &format!("{field}.members[{k}].number"),
                    m.number,
                    "member numbers must be distinct",
                ));
            }
        }
        // Read and check every member in parallel; the first failing member (in the file's order)
        // is the one reported.
        use rayon::prelude::*;
        let read: Vec<Result<(GfsFiles, String), ZpbError>> = src
            .members
            .par_iter()
            .enumerate()
            .map(|(k, m)| {
                let name = format!("{field}.members[{k}]");
                let files = read_gfs_files(v, &name, &m.paths, base)?;
                let span = check_coverage(v, &name, &files, src.outside_time, f)?;
                Ok((files, span))
            })
            .collect();
        let mut members = Vec::with_capacity(n);
        let mut spans = Vec::with_capacity(n);
        for (m, r) in src.members.iter().zip(read) {
            let (files, span) = r?;
            members.push((m.number, files));
            spans.push(span);
        }
        let ensemble = Arc::new(GfsEnsemble::new(members));
        let flown = flown_index(v, field, &ensemble, src.member)?;
        let mut distinct = spans.clone();
        distinct.dedup();
        let valid = if distinct.len() == 1 {
            format!("valid {}", spans[0])
        } else {
            "valid times differ between members".into()
        };
        let hold = if src.outside_time == OutsideTime::Hold {
            "; outside its span each member's nearest forecast is held"
        } else {
            ""
        };
        notes.push(Warning::new(
            WarningCode::WeatherSource,
            format!(
                "{field} from an ensemble of {n} members ({}), {valid}{hold}; a Monte Carlo draws one member per run",
                numbers(&ensemble.numbers())
            ),
        ));
        let chosen = ensemble.field(flown);
        self.ensemble = Some((src.clone(), ensemble, flown));
        Ok(chosen)
    }

    /// The ensemble the scenario's weather came from, with the member flown (`None` without one).
    pub fn ensemble_weather(&self, f: &ScenarioFile) -> Option<EnsembleWeather> {
        let (_, members, flown) = self.ensemble.as_ref()?;
        Some(EnsembleWeather {
            members: members.clone(),
            flown: *flown,
            atmosphere: matches!(f.atmosphere, AtmosphereFile::Ensemble(_)),
            wind: matches!(f.wind, WindFile::Ensemble(_)),
        })
    }
}

/// The index of the member an ensemble source's `member` names: when left out the control (number
/// 0), or the first member if there is no control.
fn flown_index(v: &Validator<'_>, field: &str, ensemble: &GfsEnsemble, member: Option<u32>) -> Result<usize, ZpbError> {
    match member {
        Some(number) => ensemble.index_of(number).ok_or_else(|| {
            v.fail(
                &format!("{field}.member"),
                number,
                format!("must be the number of one of the members ({})", numbers(&ensemble.numbers())),
            )
        }),
        None => Ok(ensemble.index_of(0).unwrap_or(0)),
    }
}

/// Member numbers in words: `0, 1, 2` or, for runs of consecutive numbers, `0–30`.
fn numbers(n: &[u32]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < n.len() {
        let mut j = k;
        while j + 1 < n.len() && n[j + 1] == n[j] + 1 {
            j += 1;
        }
        parts.push(if j >= k + 2 {
            format!("{}–{}", n[k], n[j])
        } else {
            (k..=j).map(|i| n[i].to_string()).collect::<Vec<_>>().join(", ")
        });
        k = j + 1;
    }
    parts.join(", ")
}

/// Reads the sounding a scenario names; errors name the field.
pub fn load_sounding(v: &Validator<'_>, field: &str, src: &SoundingSource, base: &Path) -> Result<Sounding, ZpbError> {
    let full = base.join(&src.path);
    let full_s = full.to_string_lossy().to_string();
    let text = read_text(&full, "sounding", MAX_SOUNDING_BYTES)
        .map_err(|e| v.unusable(&format!("{field}.path"), &src.path, e))?;
    let format = match src.format {
        Some(f) => f,
        None if src.path.to_lowercase().ends_with(".csv") => SoundingFormat::WyomingCsv,
        None if text.starts_with('#') => SoundingFormat::Igra2,
        None => {
            return Err(v.fail(
                &format!("{field}.format"),
                "(left out)",
                "cannot tell the layout from the file: give `wyoming_csv` or `igra2`",
            ))
        }
    };
    let select = match &src.time_utc {
        Some(t) => Some(UtcInstant::parse(t).map_err(|e| v.unusable(&format!("{field}.time_utc"), t, e))?),
        None => None,
    };
    Sounding::parse(&text, format, &full_s, select).map_err(|e| v.unusable(&format!("{field}.path"), &src.path, e))
}
