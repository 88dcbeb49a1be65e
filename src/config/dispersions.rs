//! Monte Carlo dispersions of a mission: one-sigma uncertainties of the inputs.

use crate::balloon::form::ModelForm;
use crate::config::validate::{Interval, Validator};
use crate::error::ZpbError;
use serde::{Deserialize, Serialize};

/// One-sigma dispersions. Every field may be left out of a mission file; the defaults are listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default)]
#[non_exhaustive]
pub struct Dispersions {
    /// Initial helium mass, kg (default 3 kg, about 0.5 % of the fill).
    pub helium_mass_sd_kg: f64,
    /// Launch delay, s: the delay is |N(0, sd)| (default 600 s).
    pub launch_delay_sd_s: f64,
    /// Wind speed scale for the whole flight, relative (default 0.10).
    pub wind_speed_scale_sd: f64,
    /// Wind direction offset for the whole flight, degrees (default 10°).
    pub wind_direction_sd_deg: f64,
    /// Height of the altitude bands with their own extra wind dispersion, m (default 2000 m).
    pub wind_band_m: f64,
    /// Extra wind speed scale per band, relative (default 0.05).
    pub wind_band_speed_sd: f64,
    /// Extra wind direction offset per band, degrees (default 5°).
    pub wind_band_direction_sd_deg: f64,
    /// Drag coefficient scale, relative (default 0.05).
    pub drag_scale_sd: f64,
    /// Film solar absorptivity, absolute (default 0.02).
    pub solar_absorptivity_sd: f64,
    /// Film infrared emissivity, absolute (default 0.02).
    pub ir_emissivity_sd: f64,
    /// Valve discharge coefficient, relative (default 0.05).
    pub valve_coefficient_sd: f64,
    /// Ballast flow rate error, relative (default 0.02).
    pub ballast_rate_sd: f64,
    /// Model-form uncertainty: model variants (docs/MODEL.md §9.1) with their probabilities; each run
    /// flies one, drawn after all the other deviates of its stream. Empty (the default): every run
    /// flies the scenario's own model form.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub model_variants: Vec<ModelVariant>,
    /// Which generic wind dispersion the runs draw ([`WindDispersion`]). Left out: `fixed`, or `none`
    /// for a scenario whose weather is an ensemble (its members carry the forecast's uncertainty).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindDispersion>,
    /// For `wind: lead_time`: the forecast's RMS vector wind error against lead time, rows
    /// `{lead_h, rms_m_s}` with increasing lead (linear between rows, the ends held), as the
    /// forecast centre's verification statistics give it for the region and levels flown: the
    /// scores exchanged under the WMO Manual on the GDPFS (WMO-No. 485) and published by the WMO
    /// Lead Centre for Deterministic NWP Verification (ECMWF), RMS vector wind error against
    /// radiosondes by region, level and lead time. No default: the values depend on the model,
    /// region, season and level.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub wind_error_by_lead: Vec<LeadError>,
    /// Actuator faults, each with its probability per flight (default: none). Drawn from a stream of
    /// their own, so every other deviate is the same with or without them.
    #[serde(skip_serializing_if = "Faults::is_none")]
    pub faults: Faults,
}

/// The generic wind dispersions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WindDispersion {
    /// A speed scale and a direction offset for the whole flight, and one more per altitude band
    /// (`wind_speed_scale_sd`, `wind_direction_sd_deg`, `wind_band_*`): the same at every lead time.
    Fixed,
    /// An error vector per altitude band (`wind_band_m`) whose size follows the forecast's error at
    /// the lead time flown (`wind_error_by_lead`): small at the run's analysis, growing with every
    /// hour after it, the same draw for the whole flight (errors correlated in time and, within a
    /// band, in height).
    LeadTime,
    /// No generic wind dispersion: the winds as forecast (for an ensemble, each run's member).
    None,
}

/// Actuator faults a Monte Carlo draws per flight.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default)]
pub struct Faults {
    /// The valve stays closed for `duration_s` when it is first commanded open.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valve_stuck_closed: Option<Fault>,
    /// The valve stays open for `duration_s` when it is first commanded closed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valve_stuck_open: Option<Fault>,
    /// The ballast hopper delivers nothing for `duration_s`, starting at a uniformly drawn time within
    /// `within_s` of the first ballast command.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ballast_jam: Option<Jam>,
}

impl Faults {
    pub fn is_none(&self) -> bool {
        *self == Faults::default()
    }
}

/// A valve fault: its probability per flight and how long it lasts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Fault {
    pub probability: f64,
    pub duration_s: f64,
}

/// A hopper jam: its probability per flight, how long it lasts, and the window after the first
/// ballast command in which it starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Jam {
    pub probability: f64,
    pub duration_s: f64,
    pub within_s: f64,
}

impl WindDispersion {
    pub fn as_str(self) -> &'static str {
        match self {
            WindDispersion::Fixed => "fixed",
            WindDispersion::LeadTime => "lead_time",
            WindDispersion::None => "none",
        }
    }
}

/// One row of a forecast's wind error against lead time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct LeadError {
    /// Hours after the model run (the forecast's reference time).
    pub lead_h: f64,
    /// RMS vector wind error, m/s: the root mean square of |forecast − observed| over both
    /// components (each component's standard deviation is this over √2).
    pub rms_m_s: f64,
}

/// Largest RMS vector wind error a lead-time row may give, m/s (beyond the difference of two random
/// states of the upper-air wind).
pub const MAX_LEAD_ERROR_M_S: f64 = 50.0;

/// The largest one-sigma value of each dispersion, with why: beyond it the draw's clamp (a scale
/// kept ≥ 0, an optical property kept in [0, 1]) would shape the distribution more than the
/// configured σ does, or the draw would leave what the model can fly. (A σ of 1e308 passed before
/// and failed hours into a run with "right-hand side is not finite".) The helium dispersion is
/// bounded against the mission's fill (`Mission`'s check: at most 10 % of it).
pub const MAX_SD: [(&str, f64, &str); 10] = [
    ("launch_delay_sd_s", 86_400.0, "a launch more than a day late is another launch (use `table launch-window`)"),
    ("wind_speed_scale_sd", 1.0, "a relative scale of the wind, at most 100 %"),
    ("wind_direction_sd_deg", 180.0, "an angle, degrees"),
    ("wind_band_speed_sd", 1.0, "a relative scale of the wind, at most 100 %"),
    ("wind_band_direction_sd_deg", 180.0, "an angle, degrees"),
    ("drag_scale_sd", 1.0, "a relative scale of the drag coefficient, at most 100 %"),
    ("solar_absorptivity_sd", 0.5, "an absorptivity lies in [0, 1]"),
    ("ir_emissivity_sd", 0.5, "an emissivity lies in (0, 1]"),
    ("valve_coefficient_sd", 1.0, "a relative scale of the valve's discharge coefficient, at most 100 %"),
    ("ballast_rate_sd", 1.0, "a relative error of the ballast flow, at most 100 %"),
];

/// The largest helium-mass dispersion, as a fraction of the initial helium mass.
pub const MAX_HELIUM_SD_FRACTION: f64 = 0.1;

/// How many one-sigma launch delays a mission's flights must stay within the RFC 3339 range for
/// (|N(0, σ)| exceeds 8σ with probability 1.2e-15).
pub const LAUNCH_DELAY_SIGMAS: f64 = 8.0;

/// Most model variants a mission may list.
pub const MAX_MODEL_VARIANTS: usize = 64;

/// Tolerance on the sum of the variant probabilities (it must be 1).
pub const PROBABILITY_SUM_TOLERANCE: f64 = 1e-9;

/// One model variant of a Monte Carlo mission and its probability. In a file, `model` may be left out
/// when `name` is one of [`ModelVariant::named`]; a `model` object, when given, replaces the
/// scenario's `model` for the runs that draw it (its own fields default to docs/MODEL.md as specified).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ModelVariantFile")]
#[non_exhaustive]
pub struct ModelVariant {
    pub name: String,
    pub probability: f64,
    pub model: ModelForm,
}

/// A model variant as written in a mission file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
struct ModelVariantFile {
    name: String,
    probability: f64,
    #[serde(default)]
    model: Option<ModelForm>,
}

impl ModelVariant {
    /// The variants a mission may name without a `model` object: docs/MODEL.md as specified and the
    /// single-choice variants shipped as `scenarios/variants/NAME.json`.
    pub fn named() -> Vec<(&'static str, ModelForm)> {
        let mut v = vec![("as-specified", ModelForm::default())];
        v.extend(ModelForm::single_changes());
        v
    }
}

/// A model variant named without a `model` object whose name is not one of [`ModelVariant::named`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("dispersions.model_variants: name \"{name}\" is not one of {} (or give a \"model\" object)", known_names())]
pub struct UnknownVariant {
    pub name: String,
}

fn known_names() -> String {
    ModelVariant::named().iter().map(|(n, _)| format!("\"{n}\"")).collect::<Vec<_>>().join(", ")
}

impl TryFrom<ModelVariantFile> for ModelVariant {
    type Error = UnknownVariant;
    fn try_from(f: ModelVariantFile) -> Result<Self, UnknownVariant> {
        let model = match f.model {
            Some(m) => m,
            None => Self::named()
                .into_iter()
                .find(|(n, _)| *n == f.name)
                .map(|(_, m)| m)
                .ok_or_else(|| UnknownVariant { name: f.name.clone() })?,
        };
        Ok(Self { name: f.name, probability: f.probability, model })
    }
}

impl Default for Dispersions {
    fn default() -> Self {
        Self {
            helium_mass_sd_kg: 3.0,
            launch_delay_sd_s: 600.0,
            wind_speed_scale_sd: 0.10,
            wind_direction_sd_deg: 10.0,
            wind_band_m: 2000.0,
            wind_band_speed_sd: 0.05,
            wind_band_direction_sd_deg: 5.0,
            drag_scale_sd: 0.05,
            solar_absorptivity_sd: 0.02,
            ir_emissivity_sd: 0.02,
            valve_coefficient_sd: 0.05,
            ballast_rate_sd: 0.02,
            model_variants: Vec::new(),
            wind: None,
            wind_error_by_lead: Vec::new(),
            faults: Faults::default(),
        }
    }
}

impl Dispersions {
    /// No dispersion at all (every run is the nominal flight).
    pub fn none() -> Self {
        Self::default().scaled(0.0)
    }

    /// Every standard deviation multiplied by `factor` (the band height, the model variants and the
    /// faults kept).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            helium_mass_sd_kg: self.helium_mass_sd_kg * factor,
            launch_delay_sd_s: self.launch_delay_sd_s * factor,
            wind_speed_scale_sd: self.wind_speed_scale_sd * factor,
            wind_direction_sd_deg: self.wind_direction_sd_deg * factor,
            wind_band_m: self.wind_band_m,
            wind_band_speed_sd: self.wind_band_speed_sd * factor,
            wind_band_direction_sd_deg: self.wind_band_direction_sd_deg * factor,
            drag_scale_sd: self.drag_scale_sd * factor,
            solar_absorptivity_sd: self.solar_absorptivity_sd * factor,
            ir_emissivity_sd: self.ir_emissivity_sd * factor,
            valve_coefficient_sd: self.valve_coefficient_sd * factor,
            ballast_rate_sd: self.ballast_rate_sd * factor,
            model_variants: self.model_variants.clone(),
            faults: self.faults,
            wind: self.wind,
            wind_error_by_lead: self
                .wind_error_by_lead
                .iter()
                .map(|r| LeadError { lead_h: r.lead_h, rms_m_s: r.rms_m_s * factor })
                .collect(),
        }
    }

    /// The wind dispersion drawn for a scenario: the file's `wind`, or when left out `fixed`, or
    /// `none` when the scenario's weather is an ensemble.
    pub fn wind_for(&self, ensemble: bool) -> WindDispersion {
        self.wind.unwrap_or(if ensemble { WindDispersion::None } else { WindDispersion::Fixed })
    }

    /// These dispersions as drawn for a scenario (with an ensemble or not): `wind` resolved (left out
    /// when that is `fixed` for a scenario without an ensemble), and the
    /// `fixed` wind dispersions zero unless it is `fixed` (their deviates are still drawn, so every
    /// other dispersion draws the same numbers whichever wind dispersion is chosen).
    pub fn for_scenario(&self, ensemble: bool) -> Self {
        let wind = self.wind_for(ensemble);
        let mut d = self.clone();
        // Left out stays left out where it means `fixed` (reports of such runs read as before).
        if self.wind.is_some() || wind != WindDispersion::Fixed {
            d.wind = Some(wind);
        }
        if wind != WindDispersion::Fixed {
            d.wind_speed_scale_sd = 0.0;
            d.wind_direction_sd_deg = 0.0;
            d.wind_band_speed_sd = 0.0;
            d.wind_band_direction_sd_deg = 0.0;
        }
        if wind != WindDispersion::LeadTime {
            d.wind_error_by_lead.clear();
        }
        d
    }

    /// Whether `fixed` wind dispersions are set to other values than the defaults (for a note when
    /// they are not drawn).
    pub fn fixed_wind_changed(&self) -> bool {
        let d = Self::default();
        (self.wind_speed_scale_sd, self.wind_direction_sd_deg, self.wind_band_speed_sd, self.wind_band_direction_sd_deg)
            != (d.wind_speed_scale_sd, d.wind_direction_sd_deg, d.wind_band_speed_sd, d.wind_band_direction_sd_deg)
    }

    /// Checks every value (a standard deviation in [0, its bound in [`MAX_SD`]]; band height ≥ 100
    /// m; variant probabilities in [0, 1] summing to 1, names unique); the error names the file and
    /// field.
    pub fn validate(&self, path: &str) -> Result<(), ZpbError> {
        let v = Validator { path };
        let fields = serde_json::to_value(self).unwrap_or_default();
        let numeric = |k: &str| !matches!(k, "model_variants" | "wind" | "wind_error_by_lead" | "faults");
        for (k, x) in fields.as_object().into_iter().flatten().filter(|(k, _)| numeric(k)) {
            let x = x.as_f64().unwrap_or(f64::NAN);
            if !(x.is_finite() && x >= 0.0) {
                return Err(v.fail(&format!("dispersions.{k}"), x, "must be a finite standard deviation >= 0"));
            }
            if let Some((_, max, why)) = MAX_SD.iter().find(|(name, _, _)| name == k) {
                if x > *max {
                    return Err(v.fail(&format!("dispersions.{k}"), x, format!("must be in [0, {max}]: {why}")));
                }
            }
        }
        v.range("dispersions.wind_band_m", self.wind_band_m, Interval::closed(100.0, 1.0e5), "m")?;
        self.validate_lead_errors(&v)?;
        self.validate_faults(&v)?;
        self.validate_variants(&v)
    }

    fn validate_lead_errors(&self, v: &Validator<'_>) -> Result<(), ZpbError> {
        let rows = &self.wind_error_by_lead;
        if self.wind == Some(WindDispersion::LeadTime) && rows.is_empty() {
            return Err(v.fail(
                "dispersions.wind_error_by_lead",
                "[]",
                "`wind: lead_time` needs the forecast's RMS vector wind error against lead time, rows {\"lead_h\": H, \"rms_m_s\": E}, from the verification scores of the model flown for the region and levels flown (the WMO Lead Centre for Deterministic NWP Verification collects them; zpb ships none: see docs/dispersions.md)",
            ));
        }
        for (k, r) in rows.iter().enumerate() {
            v.range(
                &format!("dispersions.wind_error_by_lead[{k}].lead_h"),
                r.lead_h,
                Interval::closed(0.0, 1000.0),
                "h",
            )?;
            v.range(
                &format!("dispersions.wind_error_by_lead[{k}].rms_m_s"),
                r.rms_m_s,
                Interval::closed(0.0, MAX_LEAD_ERROR_M_S),
                "m/s",
            )?;
            if k > 0 && r.lead_h <= rows[k - 1].lead_h {
                return Err(v.fail(
                    &format!("dispersions.wind_error_by_lead[{k}].lead_h"),
                    r.lead_h,
                    format!("lead times must increase (the row before gives {} h)", rows[k - 1].lead_h),
                ));
            }
        }
        Ok(())
    }

    fn validate_faults(&self, v: &Validator<'_>) -> Result<(), ZpbError> {
        let f = &self.faults;
        let p = Interval::closed(0.0, 1.0);
        let d = Interval::left_open(0.0, 86_400.0);
        for (name, fault) in [("valve_stuck_closed", f.valve_stuck_closed), ("valve_stuck_open", f.valve_stuck_open)] {
            if let Some(x) = fault {
                v.range(&format!("dispersions.faults.{name}.probability"), x.probability, p, "per flight")?;
                v.range(&format!("dispersions.faults.{name}.duration_s"), x.duration_s, d, "s")?;
            }
        }
        if let Some(j) = f.ballast_jam {
            v.range("dispersions.faults.ballast_jam.probability", j.probability, p, "per flight")?;
            v.range("dispersions.faults.ballast_jam.duration_s", j.duration_s, d, "s")?;
            v.range("dispersions.faults.ballast_jam.within_s", j.within_s, Interval::closed(0.0, 86_400.0), "s")?;
        }
        Ok(())
    }

    fn validate_variants(&self, v: &Validator<'_>) -> Result<(), ZpbError> {
        let vs = &self.model_variants;
        if vs.is_empty() {
            return Ok(());
        }
        if vs.len() > MAX_MODEL_VARIANTS {
            return Err(v.fail(
                "dispersions.model_variants",
                vs.len(),
                format!("at most {MAX_MODEL_VARIANTS} variants"),
            ));
        }
        for (k, m) in vs.iter().enumerate() {
            if m.name.trim().is_empty() || vs[..k].iter().any(|o| o.name == m.name) {
                return Err(v.fail(
                    &format!("dispersions.model_variants[{k}].name"),
                    format!("\"{}\"", m.name),
                    "names must be non-empty and unique",
                ));
            }
            v.range(
                &format!("dispersions.model_variants[{k}].probability"),
                m.probability,
                Interval::closed(0.0, 1.0),
                "",
            )?;
        }
        let sum: f64 = vs.iter().map(|m| m.probability).sum();
        if (sum - 1.0).abs() > PROBABILITY_SUM_TOLERANCE {
            return Err(v.fail(
                "dispersions.model_variants[*].probability",
                format!("sum {sum}"),
                format!("the probabilities must sum to 1 (within {PROBABILITY_SUM_TOLERANCE:e})"),
            ));
        }
        Ok(())
    }
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(
    Dispersions => "dispersions",
    LeadError => "dispersions.wind_error_by_lead[*]",
    Faults => "dispersions.faults",
    Fault => "dispersions.faults.*",
    Jam => "dispersions.faults.ballast_jam",
);
crate::objects::objects_only!(deserialize
    ModelVariantFile => "dispersions.model_variants[*]",
);
