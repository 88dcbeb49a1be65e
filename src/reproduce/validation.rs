//! results/validation/bexus32: zpb against a real zero-pressure flight (BEXUS 32, Esrange,
//! 2023-09-24; `data/flights/bexus32/`), the ascent-physics study behind the natural-shape drag law
//! (issue 26), and the model variants on a real flight (issue 22).
//!
//! Only what is unknown of the flight is fitted, per model and per case: the helium mass on the mean
//! vertical speed between 1 and 3 km, and the suspended mass on the mean float altitude of the last
//! hour of the trace. Everything else is a prediction: the mean vertical speed in ten 2 km bands from
//! 5 to 25 km, the time to float, the drift of the float. The candidate causes of the too-fast ascent
//! of the issue are then tried one at a time and together. Every number is computed in this run.

use crate::balloon::dynamics::DragModel;
use crate::balloon::form::{DragArea, DragLaw, ModelForm};
use crate::config::mission::Mission;
use crate::config::scenario::Scenario;
use crate::config::scenario_file::{AtmosphereFile, OpticsFile, ScenarioFile, SoundingSource};
use crate::control::strategy::Strategy;
use crate::environment::time::UtcInstant;
use crate::environment::weather::sounding::SoundingFormat;
use crate::error::ZpbError;
use crate::output::files::write_file;
use crate::output::plots::chart;
use crate::paper;
use crate::planner::ballast_rate::softest_rate;
use crate::planner::optimize::plan_each;
use crate::progress::Observer;
use crate::sim::flight::{simulate, Flight, SimOptions};
use crate::sim::setup::TermScales;
use crate::sim::summary::Summary;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The GPS trace (copy of `shared/data/flights/bexus32/gps-10s.csv`, provenance in its README).
pub(crate) const TRACE_CSV: &str = include_str!("../../data/flights/bexus32/gps-10s.csv");
/// The trace's header (its README).
pub(crate) const TRACE_HEADER: &str = "time_utc,latitude_deg,longitude_deg,height_m,satellites";
/// Where the trace is, for messages and outputs.
pub const TRACE_PATH: &str = "data/flights/bexus32/gps-10s.csv";
/// The validated scenario (natural-shape drag, polyethylene film), embedded; its relative sounding
/// paths start in `scenarios/` (run from the repository root, as `zpb reproduce` is).
const SCENARIO_JSON: &str = include_str!("../../scenarios/bexus32.json");
/// Where the scenario is.
pub const SCENARIO_PATH: &str = "scenarios/bexus32.json";
/// The launch (the campaign's note: "launched today at 6:08 UTC"; the trace leaves the pad then).
pub const LAUNCH_UTC: &str = "2023-09-24T06:08:00Z";
/// Height of the geoid above the WGS-84 ellipsoid at Esrange, m (the trace's README): the GPS height
/// minus this is the altitude above mean sea level that the model flies in.
pub const GEOID_M: f64 = 24.0;
/// The band whose mean vertical speed fits the helium (free lift), m.
pub const FIT_BAND_M: (f64, f64) = (1000.0, 3000.0);
/// The predicted bands, m: 2 km each from 5 to 25 km.
pub const BANDS_M: [(f64, f64); 10] = [
    (5000.0, 7000.0),
    (7000.0, 9000.0),
    (9000.0, 11000.0),
    (11000.0, 13000.0),
    (13000.0, 15000.0),
    (15000.0, 17000.0),
    (17000.0, 19000.0),
    (19000.0, 21000.0),
    (21000.0, 23000.0),
    (23000.0, 25000.0),
];
/// The float is the last hour of the trace: its mean altitude fits the suspended mass, its
/// least-squares slope is the float drift (a prediction).
pub const FLOAT_WINDOW_S: f64 = 3600.0;
/// Time to float: the first time the balloon comes within this of its float altitude, m.
pub const FLOAT_APPROACH_M: f64 = 200.0;
/// Targets of issue 26: band RMS, m/s; time to float, relative; float altitude, m.
pub const TARGET_BAND_RMS_M_S: f64 = 0.7;
pub const TARGET_TIME_TO_FLOAT_REL: f64 = 0.08;
pub const TARGET_FLOAT_ALTITUDE_M: f64 = 300.0;

/// Film optics of the paper's Table 1 (the balloon film of Tang et al. 2022, not a polyethylene
/// balloon film): what a user who copies the paper's scenario flies.
pub const PAPER_OPTICS: OpticsFile = OpticsFile {
    solar_absorptivity: 0.33,
    solar_transmissivity: 0.65,
    ir_absorptivity: 0.75,
    ir_transmissivity: 0.20,
    ir_emissivity: 0.75,
};

/// An altitude record: (time since launch s, altitude above mean sea level m), in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub points: Vec<(f64, f64)>,
}

impl Profile {
    /// The trace from launch on, altitude = GPS height − `geoid_m`. Rows before the launch (the pad)
    /// are left out.
    pub fn from_trace(csv: &str, launch: UtcInstant, geoid_m: f64) -> Result<Self, ZpbError> {
        let fail = |line: usize, why: String| ZpbError::Invalid {
            path: TRACE_PATH.to_string(),
            field: format!("line {line}"),
            value: String::new(),
            rule: why,
        };
        let mut lines = csv.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h.trim() == TRACE_HEADER => {}
            _ => return Err(fail(1, format!("expected the header {TRACE_HEADER}"))),
        }
        let mut points = Vec::new();
        for (i, line) in lines {
            let cols: Vec<&str> = line.split(',').collect();
            if cols.len() != 5 {
                return Err(fail(i + 1, format!("{} columns, expected 5", cols.len())));
            }
            let t = UtcInstant::parse(cols[0]).map_err(|e| fail(i + 1, format!("time_utc: {}", e.reason)))?;
            let h: f64 = cols[3].trim().parse().map_err(|_| fail(i + 1, format!("height_m \"{}\"", cols[3])))?;
            let t_s = t.unix_seconds() - launch.unix_seconds();
            if t_s >= 0.0 {
                points.push((t_s, h - geoid_m));
            }
        }
        if points.len() < 2 {
            return Err(fail(0, "fewer than two rows after the launch".into()));
        }
        Ok(Self { points })
    }

    /// A flight's samples as a profile.
    pub fn of_flight(flight: &Flight) -> Self {
        Self { points: flight.samples.iter().map(|s| (s.t_s, s.state.altitude_m)).collect() }
    }

    /// The first time the altitude reaches `z` from below (linear between points).
    pub fn first_crossing_s(&self, z: f64) -> Option<f64> {
        self.points.windows(2).find_map(|w| {
            let ((t1, z1), (t2, z2)) = (w[0], w[1]);
            (z1 < z && z <= z2).then(|| t1 + (z - z1) / (z2 - z1) * (t2 - t1))
        })
    }

    /// Mean vertical speed between the first crossings of `lo` and `hi`, m/s.
    pub fn band_speed_m_s(&self, (lo, hi): (f64, f64)) -> Option<f64> {
        let (a, b) = (self.first_crossing_s(lo)?, self.first_crossing_s(hi)?);
        (b > a).then(|| (hi - lo) / (b - a))
    }

    fn in_window(&self, (t0, t1): (f64, f64)) -> impl Iterator<Item = &(f64, f64)> {
        self.points.iter().filter(move |(t, _)| (t0..=t1).contains(t))
    }

    /// Mean altitude over the points in `[t0, t1]`, m.
    pub fn mean_altitude_m(&self, window: (f64, f64)) -> Option<f64> {
        let (n, sum) = self.in_window(window).fold((0usize, 0.0), |(n, s), (_, z)| (n + 1, s + z));
        (n > 1).then(|| sum / n as f64)
    }

    /// Least-squares slope of the altitude over `[t0, t1]`, m/h.
    pub fn slope_m_h(&self, window: (f64, f64)) -> Option<f64> {
        let pts: Vec<_> = self.in_window(window).collect();
        let n = pts.len() as f64;
        if pts.len() < 3 {
            return None;
        }
        let (mt, mz) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let sxy: f64 = pts.iter().map(|(t, z)| (t - mt) * (z - mz)).sum();
        let sxx: f64 = pts.iter().map(|(t, _)| (t - mt) * (t - mt)).sum();
        Some(sxy / sxx * 3600.0)
    }

    /// Vertical speed against altitude during the ascent (to the first approach of the float): the
    /// slope over `span_s` centred on each point, for the plots.
    pub fn ascent_speed_by_altitude(&self, span_s: f64, until_s: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for (i, &(t, _)) in self.points.iter().enumerate() {
            if t > until_s {
                break;
            }
            let a = self.points[..i].iter().rev().find(|p| t - p.0 >= span_s / 2.0);
            let b = self.points[i..].iter().find(|p| p.0 - t >= span_s / 2.0);
            if let (Some(a), Some(b)) = (a, b) {
                out.push(((a.1 + b.1) / 2.0 / 1000.0, (b.1 - a.1) / (b.0 - a.0)));
            }
        }
        out
    }
}

/// The quantities compared with the flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Observables {
    /// Mean vertical speed in [`FIT_BAND_M`], m/s (fits the helium).
    pub fit_band_m_s: Option<f64>,
    /// Mean vertical speed in each of [`BANDS_M`], m/s.
    pub bands_m_s: Vec<Option<f64>>,
    /// Mean altitude over the float window, m (fits the suspended mass).
    pub float_altitude_m: Option<f64>,
    /// First time within [`FLOAT_APPROACH_M`] of the float altitude, s.
    pub time_to_float_s: Option<f64>,
    /// Slope of the altitude over the float window, m/h.
    pub float_drift_m_h: Option<f64>,
}

impl Observables {
    /// The observables of `profile` with the float window `window` (s after launch).
    pub fn of(profile: &Profile, window: (f64, f64)) -> Self {
        let float_altitude_m = profile.mean_altitude_m(window);
        Self {
            fit_band_m_s: profile.band_speed_m_s(FIT_BAND_M),
            bands_m_s: BANDS_M.iter().map(|b| profile.band_speed_m_s(*b)).collect(),
            float_altitude_m,
            time_to_float_s: float_altitude_m.and_then(|z| profile.first_crossing_s(z - FLOAT_APPROACH_M)),
            float_drift_m_h: profile.slope_m_h(window),
        }
    }

    /// RMS of the band speeds' differences from `measured`, m/s (infinite when a band is missing).
    pub fn band_rms_m_s(&self, measured: &Observables) -> f64 {
        let sq: Option<Vec<f64>> = self
            .bands_m_s
            .iter()
            .zip(&measured.bands_m_s)
            .map(|(p, m)| Some((p.as_ref()? - m.as_ref()?).powi(2)))
            .collect();
        sq.map_or(f64::INFINITY, |v| (v.iter().sum::<f64>() / v.len() as f64).sqrt())
    }
}

/// The measured flight: its profile, float window and observables.
pub struct Measured {
    pub profile: Profile,
    pub window: (f64, f64),
    pub observed: Observables,
}

impl Measured {
    /// The BEXUS 32 trace with the geoid height `geoid_m` taken off the GPS height.
    pub fn bexus32(geoid_m: f64) -> Result<Self, ZpbError> {
        let launch = UtcInstant::parse(LAUNCH_UTC).expect("a valid constant");
        let profile = Profile::from_trace(TRACE_CSV, launch, geoid_m)?;
        let end = profile.points.last().map_or(0.0, |p| p.0);
        let window = (end - FLOAT_WINDOW_S, end);
        let observed = Observables::of(&profile, window);
        Ok(Self { profile, window, observed })
    }
}

/// A fitted flight: the two fitted masses, the flight and what it gives.
pub struct Fit {
    /// The fitted scenario (with its term multipliers).
    pub scenario: Scenario,
    pub helium_kg: f64,
    pub suspended_kg: f64,
    pub flight: Flight,
    pub observed: Observables,
    /// Flights flown by the fit.
    pub flights: usize,
}

fn fly(base: &Scenario, scales: TermScales, helium_kg: f64, suspended_kg: f64) -> Result<(Flight, Scenario), ZpbError> {
    let mut sc = base.derive("fitted masses", |f| {
        f.initial.helium_mass_kg = helium_kg;
        f.payload.suspended_mass_kg = suspended_kg;
    })?;
    sc.setup.scales = scales;
    let flight = simulate(&sc.setup, &Strategy::None {}, &SimOptions::default())?;
    Ok((flight, sc))
}

/// Helium/air gross-lift ratio R_He/R_air − 1 at equal temperatures (a start value only).
const LIFT_PER_HELIUM_KG: f64 = 2077.1 / 287.05307 - 1.0;

/// Fits the helium (on the 1–3 km band speed) and the suspended mass (on the float altitude) of
/// `base` flown with `scales` to `measured`: secant steps on each, the helium refitted at every
/// mass. Fails when no fit is found in 40 flights per mass or 12 masses.
pub fn fit(base: &Scenario, scales: TermScales, measured: &Measured) -> Result<Fit, ZpbError> {
    let fail = |why: &'static str| ZpbError::Fit { what: base.source().to_string(), reason: why };
    let target_v = measured.observed.fit_band_m_s.ok_or_else(|| fail("the trace does not climb through 1–3 km"))?;
    let target_z = measured.observed.float_altitude_m.ok_or_else(|| fail("the trace has no float window"))?;
    let film = base.setup.system.film_mass_kg;
    let mut flights = 0usize;
    // Helium for a suspended mass: secant on v² (v² is close to linear in the free lift).
    let fit_helium = |m: f64, start: f64, flights: &mut usize| -> Result<(f64, (Flight, Scenario)), ZpbError> {
        let speed = |h: f64, flights: &mut usize| -> Result<(Option<f64>, (Flight, Scenario)), ZpbError> {
            *flights += 1;
            let (f, sc) = fly(base, scales, h, m)?;
            Ok((Profile::of_flight(&f).band_speed_m_s(FIT_BAND_M), (f, sc)))
        };
        let mut a = (start, speed(start, flights)?);
        while a.1 .0.is_none() {
            let h = a.0 * 1.1;
            a = (h, speed(h, flights)?);
            if *flights > 40 {
                return Err(fail("no helium mass lifts the balloon through 3 km"));
            }
        }
        let mut b = (a.0 * 1.02, speed(a.0 * 1.02, flights)?);
        for _ in 0..30 {
            let (Some(va), Some(vb)) = (a.1 .0, b.1 .0) else {
                b = (0.5 * (a.0 + b.0), speed(0.5 * (a.0 + b.0), flights)?);
                continue;
            };
            if (vb - target_v).abs() < 1e-4 {
                return Ok((b.0, b.1 .1));
            }
            let slope = (vb * vb - va * va) / (b.0 - a.0);
            let step = if slope > 0.0 { (target_v * target_v - vb * vb) / slope } else { 0.02 * b.0 };
            let h = b.0 + step.clamp(-0.1 * b.0, 0.1 * b.0);
            a = b;
            b = (h, speed(h, flights)?);
        }
        Err(fail("the helium mass for the 1–3 km speed did not converge"))
    };
    let float_of = |f: &Flight| Observables::of(&Profile::of_flight(f), measured.window).float_altitude_m;
    // Suspended mass: secant on the float altitude (about −H/M per kg, H ≈ 6.8 km).
    let mut m_a = base.suspended_mass_kg();
    let mut h_a = (film + m_a) * 1.2 / LIFT_PER_HELIUM_KG;
    let (h, (f, _)) = fit_helium(m_a, h_a, &mut flights)?;
    h_a = h;
    let mut z_a = float_of(&f).ok_or_else(|| fail("no float"))?;
    let mut m_b = m_a + (z_a - target_z) / 6800.0 * (film + m_a);
    for _ in 0..12 {
        let (h_b, (f_b, sc_b)) = fit_helium(m_b, h_a * (film + m_b) / (film + m_a), &mut flights)?;
        let z_b = float_of(&f_b).ok_or_else(|| fail("no float"))?;
        if (z_b - target_z).abs() < 0.5 {
            let observed = Observables::of(&Profile::of_flight(&f_b), measured.window);
            return Ok(Fit { scenario: sc_b, helium_kg: h_b, suspended_kg: m_b, flight: f_b, observed, flights });
        }
        let slope = (z_b - z_a) / (m_b - m_a);
        let step = if slope < 0.0 { (target_z - z_b) / slope } else { (z_b - target_z) / 6800.0 * (film + m_b) };
        (m_a, z_a, h_a) = (m_b, z_b, h_b);
        m_b += step.clamp(-20.0, 20.0);
    }
    Err(fail("the suspended mass for the float altitude did not converge"))
}

/// One case of the study: a change of the validated scenario (or of the paper-film start) and of the
/// term multipliers.
pub struct Case {
    pub key: String,
    pub group: &'static str,
    pub label: String,
    change: Box<dyn Fn(&mut ScenarioFile) + Sync + Send>,
    scales: TermScales,
    /// Geoid height taken off the GPS height, m (the GPS-height candidate sets 0).
    geoid_m: f64,
}

fn case(
    key: impl Into<String>,
    group: &'static str,
    label: impl Into<String>,
    change: impl Fn(&mut ScenarioFile) + Sync + Send + 'static,
) -> Case {
    Case {
        key: key.into(),
        group,
        label: label.into(),
        change: Box::new(change),
        scales: TermScales::MODEL,
        geoid_m: GEOID_M,
    }
}

fn with_scales(mut c: Case, scales: TermScales) -> Case {
    c.scales = scales;
    c
}

/// The paper's form (MODEL.md as specified: eq 44) on this flight.
fn paper_form(f: &mut ScenarioFile) {
    f.model = ModelForm::default();
}
/// The paper's Table 1 film on this balloon.
fn paper_film(f: &mut ScenarioFile) {
    f.balloon.optics = PAPER_OPTICS.clone();
}
/// The issue's start: the paper's form and film.
fn as_issue(f: &mut ScenarioFile) {
    paper_form(f);
    paper_film(f);
}
/// A real Arctic September profile (no sounding of the day is available).
fn arctic_september(f: &mut ScenarioFile) {
    f.atmosphere = AtmosphereFile::Sounding(SoundingSource {
        path: "data/igra2-utqiagvik-2014091012.csv".into(),
        format: Some(SoundingFormat::WyomingCsv),
        time_utc: None,
    });
}

/// Every case of the study, in the order of the README's tables.
pub fn cases() -> Vec<Case> {
    let scaled = |f: fn(&mut TermScales)| {
        let mut s = TermScales::MODEL;
        f(&mut s);
        s
    };
    let mut v = vec![
        // The issue's table: the paper's film and form, four drag readings.
        case("issue_eq44_top", "issue", "paper form and film (eq 44 on A_top), as the issue ran it", as_issue),
        case("issue_eq44_sphere", "issue", "paper film, eq 44 on the equal-volume sphere", |f| {
            as_issue(f);
            f.model.drag_area = DragArea::Sphere;
        }),
        case("issue_cd045", "issue", "paper film, constant C_d 0.45", |f| {
            as_issue(f);
            f.drag = DragModel::Constant { cd: 0.45 };
        }),
        case("issue_cd08", "issue", "paper film, constant C_d 0.8", |f| {
            as_issue(f);
            f.drag = DragModel::Constant { cd: 0.8 };
        }),
        // One at a time, from the issue's start.
        case("one_natural_shape", "one", "natural-shape drag (no drag crisis, no 0.30 floor)", |f| {
            as_issue(f);
            f.model.drag_law = DragLaw::NaturalShape;
        }),
        with_scales(
            case("one_no_added_mass", "one", "no added mass (C_vir 0)", as_issue),
            scaled(|s| s.virtual_mass = 0.0),
        ),
        with_scales(
            case("one_added_mass_1", "one", "added mass C_vir 1.0", as_issue),
            scaled(|s| s.virtual_mass = 2.0),
        ),
        with_scales(
            case("one_qint_half", "one", "helium–film convection × 0.5", as_issue),
            scaled(|s| s.internal_convection = 0.5),
        ),
        with_scales(
            case("one_qint_double", "one", "helium–film convection × 2", as_issue),
            scaled(|s| s.internal_convection = 2.0),
        ),
        with_scales(
            case("one_qext_half", "one", "film–air convection × 0.5", as_issue),
            scaled(|s| s.external_convection = 0.5),
        ),
        with_scales(
            case("one_qext_double", "one", "film–air convection × 2", as_issue),
            scaled(|s| s.external_convection = 2.0),
        ),
        case("one_albedo_forest", "one", "ground albedo 0.1 (boreal forest)", |f| {
            as_issue(f);
            f.ground.albedo = 0.1;
        }),
        case("one_albedo_snow", "one", "ground albedo 0.8 (fresh snow)", |f| {
            as_issue(f);
            f.ground.albedo = 0.8;
        }),
        case("one_arctic", "one", "Arctic September atmosphere (Utqiaġvik 2014-09-10 12 UTC)", |f| {
            as_issue(f);
            arctic_september(f);
        }),
        case(
            "one_pe_film",
            "one",
            "polyethylene film (PE01 optics): the paper's form on the scenario's film",
            paper_form,
        ),
    ];
    let mut gps = case("one_gps_height", "one", "GPS (ellipsoidal) height taken as altitude", as_issue);
    gps.geoid_m = 0.0;
    v.push(gps);
    v.extend([
        // Together.
        case(
            "validated",
            "together",
            "**validated**: polyethylene film + natural-shape drag (scenarios/bexus32.json)",
            |_| {},
        ),
        case("pe_cd045", "together", "polyethylene film + constant C_d 0.45", |f| {
            paper_form(f);
            f.drag = DragModel::Constant { cd: 0.45 };
        }),
        case("pe_cd08", "together", "polyethylene film + constant C_d 0.8", |f| {
            paper_form(f);
            f.drag = DragModel::Constant { cd: 0.8 };
        }),
        case("validated_arctic", "together", "validated + Arctic September atmosphere", arctic_september),
        case("validated_snow", "together", "validated + ground albedo 0.8", |f| f.ground.albedo = 0.8),
        with_scales(
            case("validated_no_added_mass", "together", "validated + no added mass", |_| {}),
            scaled(|s| s.virtual_mass = 0.0),
        ),
        with_scales(
            case("validated_qint_half", "together", "validated + helium–film convection × 0.5", |_| {}),
            scaled(|s| s.internal_convection = 0.5),
        ),
        with_scales(
            case("validated_qext_half", "together", "validated + film–air convection × 0.5", |_| {}),
            scaled(|s| s.external_convection = 0.5),
        ),
    ]);
    // The paper's readings (scenarios/variants) on the real flight, with the polyethylene film, under
    // eq 44 and under the natural-shape law.
    let mut readings = vec![("as-specified", ModelForm::default())];
    readings.extend(ModelForm::single_changes());
    readings.push(("best-match", best_match_form()));
    for (name, form) in readings {
        for law in [DragLaw::Eq44, DragLaw::NaturalShape] {
            let key = format!("variant_{name}_{law:?}");
            let drag = if law == DragLaw::Eq44 { "eq 44" } else { "natural-shape drag" };
            let label = format!("`{name}` ({}) with {drag}", form.label());
            let form = ModelForm { drag_law: law, ..form };
            v.push(case(key, "variant", label, move |f| f.model = form));
        }
    }
    v
}

/// The form of `scenarios/variants/best-match.json` (the paper's best-matching readings).
fn best_match_form() -> ModelForm {
    let f: ScenarioFile = crate::config::validate::read_json(
        "scenarios/variants/best-match.json",
        include_str!("../../scenarios/variants/best-match.json"),
        "scenario",
    )
    .expect("the shipped best match is valid (tested)");
    f.model
}

/// The result of one case.
pub struct CaseRun {
    pub key: String,
    pub group: &'static str,
    pub label: String,
    pub fit: Fit,
    pub measured: Observables,
}

impl CaseRun {
    pub fn band_rms_m_s(&self) -> f64 {
        self.fit.observed.band_rms_m_s(&self.measured)
    }
    /// Predicted minus measured time to float, relative.
    pub fn time_to_float_error(&self) -> Option<f64> {
        let (p, m) = (self.fit.observed.time_to_float_s?, self.measured.time_to_float_s?);
        Some((p - m) / m)
    }
    pub fn float_error_m(&self) -> Option<f64> {
        Some(self.fit.observed.float_altitude_m? - self.measured.float_altitude_m?)
    }
    /// Gas minus air temperature when the climb first reaches `altitude_m`, K.
    pub fn gas_minus_air_k(&self, altitude_m: f64) -> Option<f64> {
        let s = self.fit.flight.samples.iter().find(|s| s.state.altitude_m >= altitude_m)?;
        let st = &s.state;
        let air = self.fit.scenario.setup.environment.air(s.t_s, st.latitude_rad, st.longitude_rad, st.altitude_m);
        Some(st.gas_temperature_k - air.temperature_k)
    }

    /// Solar elevation seen by the balloon `t_s` after launch, degrees.
    pub fn sun_elevation_deg(&self, t_s: f64) -> Option<f64> {
        let s = self.fit.flight.samples.iter().find(|s| s.t_s >= t_s)?;
        let st = &s.state;
        let amb = self.fit.scenario.setup.environment.ambient(s.t_s, st.latitude_rad, st.longitude_rad, st.altitude_m);
        Some(amb.radiative.sin_solar_elevation.asin().to_degrees())
    }

    /// All three targets met.
    pub fn meets_targets(&self) -> bool {
        self.band_rms_m_s() <= TARGET_BAND_RMS_M_S
            && self.time_to_float_error().is_some_and(|e| e.abs() <= TARGET_TIME_TO_FLOAT_REL)
            && self.float_error_m().is_some_and(|e| e.abs() <= TARGET_FLOAT_ALTITUDE_M)
    }
}

/// The validated scenario (`scenarios/bexus32.json`).
pub fn scenario() -> Result<Scenario, ZpbError> {
    Scenario::from_json_at(SCENARIO_JSON, Path::new(SCENARIO_PATH))
}

/// Runs `selected` cases (all when `None`) in parallel, each fitted on its own.
pub fn run_cases(selected: Option<&[&str]>) -> Result<Vec<CaseRun>, ZpbError> {
    let base = scenario()?;
    let all = cases();
    let chosen: Vec<&Case> = all.iter().filter(|c| selected.is_none_or(|s| s.contains(&c.key.as_str()))).collect();
    chosen
        .into_par_iter()
        .map(|c| {
            let measured = Measured::bexus32(c.geoid_m)?;
            let sc = base.derive(&c.label, |f| (c.change)(f))?;
            let fit = fit(&sc, c.scales, &measured)?;
            Ok(CaseRun { key: c.key.clone(), group: c.group, label: c.label.clone(), fit, measured: measured.observed })
        })
        .collect()
}

fn km(b: (f64, f64)) -> String {
    format!("{:.0}–{:.0} km", b.0 / 1000.0, b.1 / 1000.0)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// The `fitted` and `predicted` blocks of one case.
fn case_json(r: &CaseRun) -> Value {
    let m = &r.measured;
    let p = &r.fit.observed;
    let item = |q: String, unit: &str, meas: Option<f64>, pred: Option<f64>| {
        json!({"quantity": q, "unit": unit, "measured": meas, "predicted": pred,
               "error": meas.zip(pred).map(|(a, b)| b - a)})
    };
    let mut predicted: Vec<Value> = BANDS_M
        .iter()
        .zip(m.bands_m_s.iter().zip(&p.bands_m_s))
        .map(|(b, (a, c))| item(format!("mean vertical speed {}", km(*b)), "m/s", *a, *c))
        .collect();
    predicted.push(item(
        "time to float".into(),
        "min",
        m.time_to_float_s.map(|t| t / 60.0),
        p.time_to_float_s.map(|t| t / 60.0),
    ));
    predicted.push(item("float drift over the last hour".into(), "m/h", m.float_drift_m_h, p.float_drift_m_h));
    json!({
        "case": r.key,
        "group": r.group,
        "label": r.label,
        "fitted": [
            {"parameter": "initial.helium_mass_kg", "value": r.fit.helium_kg, "unit": "kg",
             "data": format!("mean vertical speed between 1 and 3 km of the trace ({:.3} m/s); model {:.4} m/s", m.fit_band_m_s.unwrap_or(f64::NAN), p.fit_band_m_s.unwrap_or(f64::NAN))},
            {"parameter": "payload.suspended_mass_kg", "value": r.fit.suspended_kg, "unit": "kg",
             "data": format!("mean altitude of the last hour of the trace ({:.1} m above sea level); model {:.1} m", m.float_altitude_m.unwrap_or(f64::NAN), p.float_altitude_m.unwrap_or(f64::NAN))},
        ],
        "predicted": predicted,
        "band_rms_m_s": r.band_rms_m_s(),
        "time_to_float_error": r.time_to_float_error(),
        "float_altitude_error_m": r.float_error_m(),
        "meets_targets": r.meets_targets(),
        "flights_flown_by_the_fit": r.fit.flights,
    })
}

fn find<'a>(runs: &'a [CaseRun], key: &str) -> &'a CaseRun {
    runs.iter().find(|r| r.key == key).expect("every case is run")
}

/// Writes results/validation/bexus32/: validation.json, README.md, altitude.svg, vertical_speed.svg.
pub fn reproduce(out: &Path) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("validation").join("bexus32");
    let runs = run_cases(None)?;
    let validated = find(&runs, "validated");
    let paper = find(&runs, "one_pe_film");
    let issue = find(&runs, "issue_eq44_top");
    let measured = Measured::bexus32(GEOID_M)?;
    let shipped = scenario()?;
    let shipped_matches = (shipped.helium_mass_kg() - validated.fit.helium_kg).abs() < 0.01
        && (shipped.suspended_mass_kg() - validated.fit.suspended_kg).abs() < 0.1;

    let targets = |r: &CaseRun| {
        json!([
            {"target": "band speeds 5–25 km, RMS", "limit": TARGET_BAND_RMS_M_S, "unit": "m/s", "value": r.band_rms_m_s(), "met": r.band_rms_m_s() <= TARGET_BAND_RMS_M_S},
            {"target": "time to float, relative error", "limit": TARGET_TIME_TO_FLOAT_REL, "unit": "", "value": r.time_to_float_error(), "met": r.time_to_float_error().is_some_and(|e| e.abs() <= TARGET_TIME_TO_FLOAT_REL)},
            {"target": "float altitude (fitted: the suspended mass is fitted on it)", "limit": TARGET_FLOAT_ALTITUDE_M, "unit": "m", "value": r.float_error_m(), "met": r.float_error_m().is_some_and(|e| e.abs() <= TARGET_FLOAT_ALTITUDE_M)},
        ])
    };
    let mut top = case_json(validated);
    let obj = top.as_object_mut().expect("an object");
    obj.insert("scenario".into(), json!(SCENARIO_PATH));
    obj.insert("trace".into(), json!(TRACE_PATH));
    obj.insert("targets".into(), targets(validated));
    obj.insert("shipped_scenario_matches_fit".into(), json!(shipped_matches));
    obj.insert(
        "definitions".into(),
        json!({
            "altitude": format!("GPS height above the WGS-84 ellipsoid minus the geoid ({GEOID_M} m at Esrange), against the model's geometric altitude above sea level"),
            "launch_utc": LAUNCH_UTC,
            "band_speed": "2 km divided by the time between the first crossings of the band's ends",
            "float_window_s": [measured.window.0, measured.window.1],
            "float_altitude": "mean altitude over the float window (the last hour of the trace)",
            "time_to_float": format!("first time within {FLOAT_APPROACH_M} m of the float altitude"),
            "float_drift": "least-squares slope of the altitude over the float window",
        }),
    );
    let mut paper_json = case_json(paper);
    paper_json.as_object_mut().expect("an object").insert("targets".into(), targets(paper));
    let mut issue_json = case_json(issue);
    issue_json.as_object_mut().expect("an object").insert("targets".into(), targets(issue));
    obj.insert("paper_form".into(), paper_json);
    obj.insert("paper_form_with_paper_film".into(), issue_json);
    obj.insert("cases".into(), Value::Array(runs.iter().map(case_json).collect()));
    let text = serde_json::to_string_pretty(&top).expect("a JSON value serialises");
    write_file(&dir, "validation.json", &(text + "\n"))?;

    // Plots: measured against the validated model, the paper form and the issue's run.
    let shown = [
        ("BEXUS 32 (GPS)", None),
        ("validated (natural shape, PE film)", Some(validated)),
        ("paper form, PE film", Some(paper)),
        ("paper form and film", Some(issue)),
    ];
    let end = measured.window.1;
    let alt: Vec<(String, Vec<(f64, f64)>)> = shown
        .iter()
        .map(|(label, r)| {
            let prof = r.map_or_else(|| measured.profile.clone(), |r| Profile::of_flight(&r.fit.flight));
            (
                label.to_string(),
                prof.points.iter().filter(|p| p.0 <= end).map(|(t, z)| (t / 60.0, z / 1000.0)).collect(),
            )
        })
        .collect();
    write_file(
        &dir,
        "altitude.svg",
        &chart("BEXUS 32: altitude, measured and predicted", "time since launch (min)", "altitude (km)", &alt)?,
    )?;
    let speed: Vec<(String, Vec<(f64, f64)>)> = shown
        .iter()
        .map(|(label, r)| {
            let (prof, until) = match r {
                None => (measured.profile.clone(), measured.observed.time_to_float_s.unwrap_or(end)),
                Some(r) => (Profile::of_flight(&r.fit.flight), r.fit.observed.time_to_float_s.unwrap_or(end)),
            };
            (label.to_string(), prof.ascent_speed_by_altitude(60.0, until))
        })
        .collect();
    write_file(
        &dir,
        "vertical_speed.svg",
        &chart("BEXUS 32: ascent speed (60 s slopes)", "altitude (km)", "vertical speed (m/s)", &speed)?,
    )?;

    let readme = readme(&runs, &measured, shipped_matches);
    write_file(&dir, "README.md", &readme)?;
    Ok(["validation.json", "README.md", "altitude.svg", "vertical_speed.svg"].iter().map(|f| dir.join(f)).collect())
}

fn readme(runs: &[CaseRun], measured: &Measured, shipped_matches: bool) -> String {
    let validated = find(runs, "validated");
    let paper = find(runs, "one_pe_film");
    let issue = find(runs, "issue_eq44_top");
    let m = &measured.observed;
    let mut md = String::new();
    let _ = writeln!(md, "# BEXUS 32: the model against a real zero-pressure flight\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce` (`src/reproduce/validation.rs`). Flight: BEXUS 32, Esrange, launched {LAUNCH_UTC}, GPS trace `{TRACE_PATH}` (provenance in its README). Scenario: `{SCENARIO_PATH}` (Zodiac 12SF, 12 000 m³, 101.4 kg polyethylene film; film optics of polyethylene balloon film PE01; USSA-1976; no wind). Altitude is the GPS height minus the {GEOID_M} m geoid. `validation.json` holds every number below; `altitude.svg` and `vertical_speed.svg` draw the flight and the models.\n");
    let _ = writeln!(md, "**Fitted, per model and per case, and nothing else:** the helium mass on the mean vertical speed between 1 and 3 km ({:.3} m/s measured), and the suspended mass on the mean altitude of the last hour of the trace ({:.0} m). So the float altitude is fitted, not predicted. **Predicted:** the mean vertical speed in ten 2 km bands from 5 to 25 km, the time to float (first time within {FLOAT_APPROACH_M:.0} m of the float altitude; {:.1} min measured), and the drift of the float over the last hour ({:.0} m/h measured).\n", m.fit_band_m_s.unwrap_or(f64::NAN), m.float_altitude_m.unwrap_or(f64::NAN), m.time_to_float_s.unwrap_or(f64::NAN) / 60.0, m.float_drift_m_h.unwrap_or(f64::NAN));

    let _ = writeln!(md, "## The validated model against the paper's form\n");
    let _ = writeln!(md, "| band | measured (m/s) | validated: natural-shape drag, PE film | paper form (eq 44), PE film | paper form and paper film (the issue's run) |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|");
    for (i, b) in BANDS_M.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            km(*b),
            opt(m.bands_m_s[i], 2),
            opt(validated.fit.observed.bands_m_s[i], 2),
            opt(paper.fit.observed.bands_m_s[i], 2),
            opt(issue.fit.observed.bands_m_s[i], 2)
        );
    }
    let rel = |r: &CaseRun| opt(r.time_to_float_error().map(|e| 100.0 * e), 1);
    let mins = |t: Option<f64>| opt(t.map(|t| t / 60.0), 1);
    let _ = writeln!(
        md,
        "| **RMS 5–25 km** (target ≤ {TARGET_BAND_RMS_M_S}) | — | **{:.2}** | {:.2} | {:.2} |",
        validated.band_rms_m_s(),
        paper.band_rms_m_s(),
        issue.band_rms_m_s()
    );
    let _ = writeln!(
        md,
        "| time to float (min; error %, target ≤ {:.0} %) | {} | {} ({}) | {} ({}) | {} ({}) |",
        100.0 * TARGET_TIME_TO_FLOAT_REL,
        mins(m.time_to_float_s),
        mins(validated.fit.observed.time_to_float_s),
        rel(validated),
        mins(paper.fit.observed.time_to_float_s),
        rel(paper),
        mins(issue.fit.observed.time_to_float_s),
        rel(issue)
    );
    let _ = writeln!(
        md,
        "| float altitude (m; fitted) | {} | {} | {} | {} |",
        opt(m.float_altitude_m, 0),
        opt(validated.fit.observed.float_altitude_m, 0),
        opt(paper.fit.observed.float_altitude_m, 0),
        opt(issue.fit.observed.float_altitude_m, 0)
    );
    let _ = writeln!(
        md,
        "| float drift, last hour (m/h) | {} | {} | {} | {} |",
        opt(m.float_drift_m_h, 0),
        opt(validated.fit.observed.float_drift_m_h, 0),
        opt(paper.fit.observed.float_drift_m_h, 0),
        opt(issue.fit.observed.float_drift_m_h, 0)
    );
    let _ = writeln!(
        md,
        "| fitted helium / suspended mass (kg) | — | {:.2} / {:.1} | {:.2} / {:.1} | {:.2} / {:.1} |",
        validated.fit.helium_kg,
        validated.fit.suspended_kg,
        paper.fit.helium_kg,
        paper.fit.suspended_kg,
        issue.fit.helium_kg,
        issue.fit.suspended_kg
    );
    let _ = writeln!(
        md,
        "| all targets met | — | {} | {} | {} |\n",
        yes(validated.meets_targets()),
        yes(paper.meets_targets()),
        yes(issue.meets_targets())
    );
    let _ = writeln!(
        md,
        "The shipped `{SCENARIO_PATH}` carries the validated fit (helium {:.2} kg, suspended {:.1} kg): {}.\n",
        validated.fit.helium_kg,
        validated.fit.suspended_kg,
        if shipped_matches { "it agrees with this run" } else { "**it differs from this run: update it**" }
    );

    let _ = writeln!(md, "## The causes, one at a time and together\n");
    let _ = writeln!(md, "Each row is fitted on its own (helium on 1–3 km, suspended mass on the float). \"One at a time\" starts from the issue's run (the paper's form and the paper's film optics, α 0.33, τ 0.65, α_IR 0.75, ε 0.75) and changes one thing; \"together\" starts from the validated model.\n");
    let _ = writeln!(md, "| group | case | {} | RMS (m/s) | time to float (min) | error | drift (m/h) | helium / suspended (kg) | targets |", BANDS_M.iter().map(|b| km(*b)).collect::<Vec<_>>().join(" | "));
    let _ = writeln!(md, "|---|---|{}---:|---:|---:|---:|---:|---|", "---:|".repeat(BANDS_M.len()));
    let _ = writeln!(
        md,
        "| — | **measured** | {} | — | {} | — | {} | — | — |",
        m.bands_m_s.iter().map(|v| opt(*v, 2)).collect::<Vec<_>>().join(" | "),
        mins(m.time_to_float_s),
        opt(m.float_drift_m_h, 0)
    );
    for r in runs {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.2} | {} | {} % | {} | {:.2} / {:.1} | {} |",
            r.group,
            r.label,
            r.fit.observed.bands_m_s.iter().map(|v| opt(*v, 2)).collect::<Vec<_>>().join(" | "),
            r.band_rms_m_s(),
            mins(r.fit.observed.time_to_float_s),
            rel(r),
            opt(r.fit.observed.float_drift_m_h, 0),
            r.fit.helium_kg,
            r.fit.suspended_kg,
            yes(r.meets_targets())
        );
    }
    let one: Vec<&CaseRun> = runs.iter().filter(|r| r.group == "one").collect();
    let best_one =
        one.iter().min_by(|a, b| a.band_rms_m_s().total_cmp(&b.band_rms_m_s())).expect("one-at-a-time cases");
    let _ = writeln!(md, "\n## What the study says\n");
    let optics = &validated.fit.scenario.setup.system.optics;
    let dt = |r: &CaseRun, z: f64| opt(r.gas_minus_air_k(z), 1);
    let _ = writeln!(md, "- **The film, not the drag, is the main cause.** Of the single changes to the issue's run, `{}` alone brings the band RMS from {:.2} to {:.2} m/s. The paper's Table 1 film absorbs {:.0} % of the sunlight and {:.0} % of the infrared; a polyethylene balloon film is nearly transparent (PE01: {:.1} % and {:.1} %). With the paper's film the sun warms the gas above the air during the whole climb (gas − air {} K at 11 km and {} K at 23 km in the issue's run), which adds free lift as the balloon rises; with the polyethylene film the gas stays colder than the air ({} K and {} K in the validated model: adiabatic expansion outruns the heating), which is what the trace shows: the speed falls back from {} m/s at 7–9 km to {} m/s at 11–13 km, above the tropopause, where the air stops cooling and the gas does not.", best_one.label, issue.band_rms_m_s(), best_one.band_rms_m_s(), 100.0 * PAPER_OPTICS.solar_absorptivity, 100.0 * PAPER_OPTICS.ir_absorptivity, 100.0 * optics.solar_absorptivity, 100.0 * optics.ir_absorptivity, dt(issue, 11_000.0), dt(issue, 23_000.0), dt(validated, 11_000.0), dt(validated, 23_000.0), opt(m.bands_m_s[1], 2), opt(m.bands_m_s[3], 2));
    let crisis = crate::balloon::dynamics::drag_coefficient(DragModel::Reynolds {}, 3.7e5);
    let _ = writeln!(md, "- **The drag law is second-order, but eq 44's drag crisis is wrong for this balloon.** With the free lift fitted, a constant C_d of 0.45 or 0.8 and the natural-shape law give nearly the same profile (the helium absorbs the level: the fitted helium differs, the speeds do not). Eq 44's smooth-sphere crisis (C_d down to {crisis:.3} at Re 3.7e5, 0.30 above Re 1e6) is not: this slow balloon's Reynolds number falls through it in the stratosphere, and the profile dips at 13–17 km and overshoots above 19 km (`paper form, PE film`: RMS {:.2} m/s against {:.2} for the natural-shape law).", paper.band_rms_m_s(), validated.band_rms_m_s());
    let shift = |keys: &[&str]| {
        keys.iter().map(|k| (find(runs, k).band_rms_m_s() - issue.band_rms_m_s()).abs()).fold(0.0, f64::max)
    };
    let _ = writeln!(md, "- **Added mass** changes the band RMS by at most {:.2} m/s (C_vir 0 to 1): the band speeds are terminal speeds, which C_vir does not enter. **Convection** (helium–film and film–air, × 0.5 and × 2) moves it by up to {:.2} m/s and the **ground albedo** (0.1 to 0.8) by up to {:.2} m/s, against {:.2} m/s for the film. **GPS height** taken as altitude (no geoid) moves it by {:.2} m/s.", shift(&["one_no_added_mass", "one_added_mass_1"]), shift(&["one_qint_half", "one_qint_double", "one_qext_half", "one_qext_double"]), shift(&["one_albedo_forest", "one_albedo_snow"]), shift(&["one_pe_film"]), shift(&["one_gps_height"]));
    let arctic = find(runs, "validated_arctic");
    let _ = writeln!(md, "- **The atmosphere of the day** matters at the tropopause: USSA-1976 puts it at 11 km; a real Arctic September profile (Utqiaġvik, 2014-09-10) has it lower and its stratosphere warmer. With it the validated model's 11–13 km band is {} m/s (measured {}, USSA {}), and the band RMS {:.2} m/s. There is no sounding of the BEXUS 32 day here; the profile is a real one from another Arctic site and year, so it is a candidate, not the validated case.", opt(arctic.fit.observed.bands_m_s[3], 2), opt(m.bands_m_s[3], 2), opt(validated.fit.observed.bands_m_s[3], 2), arctic.band_rms_m_s());
    let best_with = |suffix: &str| {
        runs.iter()
            .filter(|r| r.group == "variant" && r.label.ends_with(suffix))
            .min_by(|a, b| a.band_rms_m_s().total_cmp(&b.band_rms_m_s()))
            .expect("variants are run")
    };
    let (b44, bns) = (best_with("with eq 44"), best_with("with natural-shape drag"));
    let _ = writeln!(md, "- **Which reading of the paper fits a real flight best?** With the polyethylene film and eq 44, {} (RMS {:.2} m/s); with the natural-shape drag, {} (RMS {:.2} m/s). The readings change the heat balance by a few kelvin, which a nearly transparent film barely feels, except `no-wall-gain` (no radiation absorbed inside the far wall), which slows the upper climb too much; the drag law matters more than any reading.", b44.label, b44.band_rms_m_s(), bns.label, bns.band_rms_m_s());
    let _ = writeln!(md, "\n## Where the validated model still deviates, and the likely cause\n");
    let dev: Vec<String> = BANDS_M
        .iter()
        .enumerate()
        .filter_map(|(i, b)| {
            let e = validated.fit.observed.bands_m_s[i]? - m.bands_m_s[i]?;
            (e.abs() >= 0.25).then(|| format!("{} {:+.2} m/s", km(*b), e))
        })
        .collect();
    let _ = writeln!(md, "- Bands off by 0.25 m/s or more: {}. Around the tropopause (9–13 km) the model's USSA-1976 tropopause is too high for the Arctic in September; with a real Arctic September profile the 11–13 km band drops (above). The day's own sounding is not available.", if dev.is_empty() { "none".into() } else { dev.join(", ") });
    let sun = |t: Option<f64>| opt(t.and_then(|t| validated.sun_elevation_deg(t)), 0);
    let _ = writeln!(md, "- The 7–9 km bump of the trace ({} m/s) and its dip at 9–13 km are sharper than any model gives: they follow the day's lapse rate and cloud, which USSA-1976 does not hold; the sun was {}° high at launch and {}° at float, so the film optics (not measured on this balloon; PE01 is Loon's film, a close relative) and the albedo seen through the day's cloud are the remaining thermal unknowns.", opt(m.bands_m_s[1], 2), sun(Some(0.0)), sun(validated.fit.observed.time_to_float_s));
    let _ = writeln!(md, "- The float drift (measured {} m/h over the last hour, model {} m/h) is not reproduced: the model's float holds its altitude while the sun climbs to {}°, the balloon sank. A zero-pressure balloon at float sinks when its gas loses heat or helium faster than the model has it; the model has no helium loss through the film and no IR environment of the day (cloud below the balloon changes the Earth's infrared it absorbs). This is the float's heat balance, not the ascent's, and is left as a known deviation.", opt(m.float_drift_m_h, 0), opt(validated.fit.observed.float_drift_m_h, 0), sun(Some(measured.window.1)));
    let _ = writeln!(md, "- The float altitude is fitted (the suspended mass is unknown), so it tests nothing; the fitted total mass ({:.0} kg with the film) is within BEXUS practice (a gondola of up to 100 kg of experiments plus the flight train).", validated.fit.suspended_kg + 101.4);
    let _ = writeln!(md, "\n## During the flight: `zpb track` on this trace\n");
    let _ = writeln!(md, "[track/README.md](track/README.md) (`zpb reproduce --only track-bexus32`): the trace cut at several times after launch, each cut given to `zpb track` with this scenario and the rest of the flight predicted; the real positions and altitudes later in the trace are the truth, with the fitted helium and its σ at each cut and the no-telemetry baseline.");
    let _ = writeln!(md, "\n## Other flights\n");
    let _ = writeln!(md, "No other public trace of a zero-pressure flight with usable altitude data was found (searched: GitHub repositories of BEXUS teams — `rexusbexus/tubular-bexus-obs` (ground-station logs of ground tests only), `EggiEl/SpiCy-BEXUS` (sensor packets without altitude), `simle-stardust/BEXUS-Groundstation`, `nehsch/R2C2_BEXUS_Simulations` (soundings, no flight), `MTelschow/bexusclouds`, `retinabexus/retinabexus` (this flight); EarthSHAB's traces are solar balloons, not zero-pressure helium ones). The frozen model is therefore validated on this one flight only; the parameters it adds are published (the film's optics, Loon's PE01) or the paper's own (eq 44's subcritical branch), none fitted on this flight.");
    md
}

/// A baseline quantity: name, the paper's value (NaN: none), how to read it off a summary, digits.
type BaselineRow = (&'static str, f64, fn(&Summary) -> Option<f64>, usize);

/// Writes results/validation/missions-natural-shape.md: the paper's baseline and Missions A–D (open
/// loop: the planner's plan and the briefing table's softest rate) under eq 44 (as results/missions)
/// and under the natural-shape drag law, side by side, against the paper's numbers. The robust plans
/// take minutes each and are not re-planned here.
pub fn reproduce_missions(out: &Path, missions_dir: &Path, progress: &dyn Observer) -> Result<Vec<PathBuf>, ZpbError> {
    let dir = out.join("validation");
    let natural = |sc: &Scenario| {
        sc.derive("natural-shape drag", |f| f.model = ModelForm { drag_law: DragLaw::NaturalShape, ..f.model })
    };
    let names = ["mission-a", "mission-b", "mission-c", "mission-d"];
    let missions: Vec<Mission> = names
        .iter()
        .map(|name| Mission::from_path(missions_dir.join(format!("{name}.json"))))
        .collect::<Result<_, _>>()?;
    let natural_missions: Vec<Mission> =
        missions.iter().map(|m| Ok(m.with_scenario(natural(&m.scenario)?))).collect::<Result<_, ZpbError>>()?;
    let plans = plan_each(&missions, progress)?;
    let natural_plans = plan_each(&natural_missions, progress)?;
    let base = Scenario::embedded_default();
    let (_, b44) = crate::fly(&base, &Strategy::None {})?;
    let (_, bns) = crate::fly(&natural(&base)?, &Strategy::None {})?;

    let mut md = String::new();
    let _ = writeln!(
        md,
        "# The paper's flights under the natural-shape drag law
"
    );
    let _ = writeln!(md, "Regenerate with `cargo run --release -- reproduce` (`src/reproduce/validation.rs`). The natural-shape law (`\"model\": {{\"drag_law\": \"natural_shape\"}}`) is validated on BEXUS 32 (`bexus32/README.md`); it is **not** the default, and results/missions, results/robust and results/sweeps keep eq 44 (MODEL.md as specified), because the paper's Table 2 and the valve calibration are eq 44 results and the paper's 45 000 m³ balloon flies at Reynolds numbers (1e7) beyond the validated flight's (up to 3e6). This page shows what each of the paper's flights would see with it; the paper's own film (α 0.33) is kept.\n");
    let _ = writeln!(md, "## Uncontrolled baseline (paper Table 1)\n");
    let _ = writeln!(md, "| quantity | paper | eq 44 | natural-shape drag |");
    let _ = writeln!(md, "|---|---:|---:|---:|");
    let rows: [BaselineRow; 6] = [
        ("peak ascent speed (m/s)", paper::baseline::PEAK_ASCENT_SPEED_M_S, |s| Some(s.max_ascent_speed_m_s), 3),
        ("ascent time (min)", f64::NAN, |s| s.ascent_time_s.map(|t| t / 60.0), 1),
        ("supercooling (K)", paper::baseline::SUPERCOOLING_K, |s| Some(s.min_gas_minus_air_k), 2),
        ("flight time (h)", paper::baseline::FLIGHT_TIME_H, |s| Some(s.flight_time_s / 3600.0), 2),
        ("landing speed (m/s)", paper::baseline::LANDING_SPEED_M_S, |s| s.landing_speed_m_s, 3),
        ("range (km)", paper::baseline::RANGE_KM, |s| Some(s.range_km), 1),
    ];
    for (name, paper_value, of, d) in rows {
        let pv = if paper_value.is_nan() { "—".to_string() } else { format!("{paper_value:.d$}") };
        let _ = writeln!(md, "| {name} | {pv} | {} | {} |", opt(of(&b44), d), opt(of(&bns), d));
    }
    let _ = writeln!(md, "\n## Missions A–D (open-loop plans)\n");
    let _ = writeln!(md, "| mission | paper rate (kg/s) | softest rate, eq 44 | softest rate, natural shape | planned range (km), eq 44 → natural | flight (h) | ascent (min) | landing (m/s) | ballast used (kg) | feasible |");
    let _ = writeln!(md, "|---|---:|---:|---:|---|---|---|---|---|---|");
    for (i, name) in names.iter().enumerate() {
        let d = &missions[i].decisions;
        let (float_s, drop_m) = (d.valve_open_after_float_s.bounds()[0], d.ballast_drop_altitude_m.bounds()[0]);
        let soft44 = softest_rate(&missions[i].scenario, drop_m, float_s)?.rate_kg_s;
        let softns = softest_rate(&natural_missions[i].scenario, drop_m, float_s)?.rate_kg_s;
        let paper_rate = missions[i].paper_mission.map_or(f64::NAN, |m| m.row().rate_kg_s);
        let (a, b) = (&plans[i].summary, &natural_plans[i].summary);
        let pair = |x: Option<f64>, y: Option<f64>, d: usize| format!("{} → {}", opt(x, d), opt(y, d));
        let _ = writeln!(
            md,
            "| {} | {paper_rate:.3} | {soft44:.4} | {softns:.4} | {} | {} | {} | {} | {} | {} → {}{} |",
            name.trim_start_matches("mission-").to_uppercase(),
            pair(Some(a.range_km), Some(b.range_km), 1),
            pair(Some(a.flight_time_s / 3600.0), Some(b.flight_time_s / 3600.0), 2),
            pair(a.ascent_time_s.map(|t| t / 60.0), b.ascent_time_s.map(|t| t / 60.0), 1),
            pair(a.landing_speed_m_s, b.landing_speed_m_s, 2),
            pair(Some(a.ballast_dropped_kg), Some(b.ballast_dropped_kg), 0),
            yes(plans[i].feasible),
            yes(natural_plans[i].feasible),
            natural_plans[i].binding.first().map_or(String::new(), |b| format!(" ({b})")),
        );
    }
    let cd = |law: DragLaw| {
        ModelForm { drag_law: law, ..ModelForm::default() }.drag_coefficient(DragModel::Reynolds {}, 1e7)
    };
    let _ = writeln!(md, "\nAt the paper balloon's Reynolds numbers the natural-shape law gives C_d {:.2} against eq 44's {:.2} (at Re 1e7): the climb is slower, the float later, the drift to the drop longer, and a smaller ballast rate gives the softest landing (the slack balloon's own drag brakes the descent more) while more ballast is dropped in all. The robust plans were not re-planned here (minutes each). A mission whose scenario sets `\"model\": {{\"drag_law\": \"natural_shape\"}}` is planned under the new law.", cd(DragLaw::NaturalShape), cd(DragLaw::Eq44));
    write_file(&dir, "missions-natural-shape.md", &md)?;
    Ok(vec![dir.join("missions-natural-shape.md")])
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(speed_m_s: f64, from_m: f64, until_s: f64) -> Profile {
        Profile {
            points: (0..=(until_s as usize / 10))
                .map(|i| (i as f64 * 10.0, from_m + speed_m_s * i as f64 * 10.0))
                .collect(),
        }
    }

    #[test]
    fn band_speed_of_a_steady_climb_is_its_speed() {
        // 5 m/s from 330 m: 1 km is crossed at 134 s, 3 km at 534 s; 2000 m / 400 s = 5 m/s.
        let p = line(5.0, 330.0, 3600.0);
        assert!((p.first_crossing_s(1000.0).unwrap() - 134.0).abs() < 1e-9);
        assert!((p.band_speed_m_s((1000.0, 3000.0)).unwrap() - 5.0).abs() < 1e-12);
        // A band the climb never reaches has no speed.
        assert!(p.band_speed_m_s((18000.0, 20000.0)).is_none());
        // Slope of a straight line: 5 m/s = 18 000 m/h; mean of a line is its middle.
        assert!((p.slope_m_h((0.0, 3600.0)).unwrap() - 18_000.0).abs() < 1e-6);
        assert!((p.mean_altitude_m((0.0, 3600.0)).unwrap() - (330.0 + 9000.0)).abs() < 1e-9);
    }

    #[test]
    fn the_trace_starts_at_the_launch_on_the_pad() {
        let m = Measured::bexus32(GEOID_M).unwrap();
        // The first row after 06:08:00Z is 0.1 s later, at 358.6 m GPS height (334.6 m MSL).
        let (t0, z0) = m.profile.points[0];
        assert!((t0 - 0.1).abs() < 1e-6 && (z0 - 334.6).abs() < 1e-9, "{t0} {z0}");
        // The trace's README: 1–3 km at 5.0 m/s, float at 27 588 ± 45 m GPS height.
        assert!((m.observed.fit_band_m_s.unwrap() - 5.0).abs() < 0.05);
        assert!((m.observed.float_altitude_m.unwrap() + GEOID_M - 27_588.0).abs() < 60.0);
    }

    #[test]
    fn a_bad_row_is_an_error_naming_the_line() {
        let launch = UtcInstant::parse(LAUNCH_UTC).unwrap();
        let csv = "time_utc,latitude_deg,longitude_deg,height_m,satellites\n2023-09-24T06:08:10Z,67.9,21.1,abc,9\n";
        let e = Profile::from_trace(csv, launch, GEOID_M).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("height_m"), "{e}");
    }
}
