//! Model form: the readings of the paper's printed equations that its numbers leave open
//! (docs/MODEL.md §9.1). Each is a closed set of choices; the defaults are docs/MODEL.md §4–§5 as specified,
//! and the other choices are model variants, not corrections.
//!
//! A scenario gives them in its optional `"model"` object (every field optional, defaults below);
//! a Monte Carlo mission may give each variant a probability (model-form uncertainty).

use crate::balloon::dynamics::{drag_coefficient, natural_shape_drag_coefficient, DragModel};
use crate::balloon::geometry::Size;
use crate::balloon::heat::FilmOptics;
use serde::{Deserialize, Serialize};

/// `TryFrom<String>` for a choice enum, so that a wrong value (or a number) is rejected with a message
/// naming the field and every allowed value.
macro_rules! choice_names {
    ($ty:ident, $field:literal, $($variant:ident = $name:literal),+) => {
        impl TryFrom<String> for $ty {
            type Error = UnknownChoice;
            fn try_from(s: String) -> Result<Self, UnknownChoice> {
                match s.as_str() {
                    $($name => Ok($ty::$variant),)+
                    _ => Err(UnknownChoice {
                        field: $field,
                        value: s,
                        allowed: &[$(concat!("\"", $name, "\"")),+],
                    }),
                }
            }
        }
    };
}

/// A model-form choice that is not one of its field's values.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("model.{field}: \"{value}\" is not one of {}", .allowed.join(", "))]
pub struct UnknownChoice {
    pub field: &'static str,
    pub value: String,
    /// The allowed values, quoted.
    pub allowed: &'static [&'static str],
}

choice_names!(DragArea, "drag_area", Top = "top", Sphere = "sphere");
choice_names!(WallGain, "wall_gain", All = "all", IrOnly = "ir_only", Off = "off");
choice_names!(ConvectionArea, "convection_area", Effective = "effective", Surface = "surface");
choice_names!(AlbedoArea, "albedo_area", Surface = "surface", Projected = "projected");
choice_names!(SkyConstant, "sky_constant", Paper = "paper", Swinbank = "swinbank");
choice_names!(DragLaw, "drag_law", Eq44 = "eq44", NaturalShape = "natural_shape");

/// Reference area of the drag force (eq 42).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
#[non_exhaustive]
pub enum DragArea {
    /// `A_top = π D²/4`, D = 1.383 V^(1/3): eq 42 as printed (default).
    #[default]
    Top,
    /// Cross-section of the sphere of equal volume, `π/4 (6V/π)^(2/3)` = 0.805 `A_top`. docs/MODEL.md §9.1:
    /// the paper's 9.285 m/s peak ascent cannot be reached with C_d = 0.3 on `A_top` (lift-off terminal
    /// speed 8.33 m/s); with this area it is 9.289 m/s, so the paper probably used it. The Reynolds
    /// number keeps D = 1.383 V^(1/3) (only the force's area changes).
    Sphere,
}

/// Where the film's inner-wall gain `F = 1 + τ(1 + r_eff)` (radiation transmitted through the near
/// wall and absorbed on the inside of the far wall) multiplies the absorbed radiation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
#[non_exhaustive]
pub enum WallGain {
    /// On the three solar terms (F, eqs 4, 15, 16) and the two infrared terms (F_IR, eqs 17, 18):
    /// docs/MODEL.md §4 as specified (default).
    #[default]
    All,
    /// On the infrared terms only (solar F = 1). docs/MODEL.md §9.1: noon superheat 52.3 K, 197 kg vented;
    /// no support in the paper's text, but it is how EarthSHAB's Farley-style code treats the film.
    IrOnly,
    /// Nowhere (F = F_IR = 1, an opaque-film style balance). docs/MODEL.md §9.1: 47.8 K. Eq 20's own
    /// bracket (1 + r_eff,IR) on the film's emission is not this gain and stays.
    Off,
}

/// Area of the external and internal convection (eqs 21, 23).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
#[non_exhaustive]
pub enum ConvectionArea {
    /// `A_eff = 0.65 A_surf + 0.35 A_surf1` (eq 38, default).
    #[default]
    Effective,
    /// `A_surf`, as eqs 21 and 23 are printed. Differs only while the balloon is slack (a full balloon
    /// has A_eff = A_surf); docs/MODEL.md §9.1: landing 11.52 → 10.76 m/s.
    Surface,
}

/// Area of the albedo term (eq 15).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
#[non_exhaustive]
pub enum AlbedoArea {
    /// `A_surf` (eq 15 as printed, default).
    #[default]
    Surface,
    /// The sunlit projected area `A_proj` (eq 35), as for the direct beam. docs/MODEL.md §9.1: 62.6 K.
    Projected,
}

/// Coefficient c of the effective sky temperature `T_sky = c T_air^1.5` (eq 19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
#[non_exhaustive]
pub enum SkyConstant {
    /// c = 0.052, as the paper prints eq 19 (default).
    #[default]
    Paper,
    /// c = 0.0552, Swinbank's (1963) clear-sky relation, of which 0.052 may be a misprint.
    /// docs/MODEL.md §9.1: +0.9 K at noon.
    Swinbank,
}

impl DragLaw {
    /// True for eq 44 (the default).
    pub fn is_eq44(&self) -> bool {
        *self == DragLaw::Eq44
    }
}

impl SkyConstant {
    /// c in `T_sky = c T_air^1.5`, K^(−1/2).
    pub fn coefficient(self) -> f64 {
        match self {
            SkyConstant::Paper => 0.052,
            SkyConstant::Swinbank => 0.0552,
        }
    }
}

/// The Reynolds-number drag law of a `"drag": {"kind": "reynolds"}` scenario (a constant C_d is used
/// as given whatever this says).
///
/// Not one of the paper's ambiguous readings: `natural_shape` is the ascent model validated against
/// the real BEXUS 32 flight (results/validation/bexus32), and `ModelForm::all` (the paper's readings)
/// leaves it out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
#[non_exhaustive]
pub enum DragLaw {
    /// Eq 44 as specified (docs/MODEL.md §5): the smooth sphere's correlation × 1.5, with its drag crisis
    /// (C_d down to 0.135 at Re 3.7e5) and the floor C_d = 0.30 above Re = 1e6 (default).
    #[default]
    Eq44,
    /// A partially inflated natural-shape balloon: eq 44's subcritical branch
    /// `1.5 (24/Re + 6/(1 + √Re) + 0.4)` at every Reynolds number (0.61 at Re = 1e6), i.e. without
    /// the smooth sphere's drag crisis and floor. A slack natural-shape balloon is a bluff body whose
    /// flow separates where the gas bubble meets the slack film below it, at a place fixed by the
    /// shape, not by the boundary layer; the drag of such bodies does not fall through a crisis
    /// (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3: bodies with fixed separation); Dwyer (AFGL-TR-85-0130,
    /// 1985) shows that the slack bubble is neither a sphere nor symmetric, so a smooth sphere's
    /// crisis has no footing (peers do without one: EarthSHAB flies a constant C_d of 0.5 with an
    /// ascent-resistance factor fitted on its flights; Tang et al. validate with 0.45). The 1.5 and the
    /// sphere correlation (White, *Viscous Fluid Flow*, 1991, eq 3-225) are the paper's own. On BEXUS
    /// 32 (results/validation/bexus32) the speeds between 5 and 25 km do not tell this law from a
    /// constant C_d of 0.45 or 0.8 once the free lift is fitted (the helium absorbs the level); what
    /// they reject is the crisis, which slows a 5 m/s balloon below Re 1e6 (13–17 km) and speeds it up
    /// again above.
    NaturalShape,
}

/// The model-form choices of one balloon system. `ModelForm::default()` is docs/MODEL.md as specified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(remote = "Self", default, deny_unknown_fields)]
#[non_exhaustive]
pub struct ModelForm {
    pub drag_area: DragArea,
    pub wall_gain: WallGain,
    pub convection_area: ConvectionArea,
    pub albedo_area: AlbedoArea,
    pub sky_constant: SkyConstant,
    /// Not written when it is eq 44 (files written before the choice existed stay as they were).
    #[serde(skip_serializing_if = "DragLaw::is_eq44")]
    pub drag_law: DragLaw,
}

impl ModelForm {
    /// True for docs/MODEL.md as specified (scenario files leave the `model` field out then).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Drag reference area, m², of a bubble of size `size`.
    pub(crate) fn drag_area_m2(&self, size: &Size) -> f64 {
        match self.drag_area {
            DragArea::Top => size.top_area_m2(),
            DragArea::Sphere => size.equal_volume_sphere_area_m2(),
        }
    }

    /// Drag coefficient under `model` (eq 44 or the natural-shape law of [`DragLaw`]) at Reynolds
    /// number `re`; a constant C_d is returned as given.
    pub(crate) fn drag_coefficient(&self, model: DragModel, re: f64) -> f64 {
        match (model, self.drag_law) {
            (DragModel::Reynolds {}, DragLaw::NaturalShape) => natural_shape_drag_coefficient(re),
            _ => drag_coefficient(model, re),
        }
    }

    /// Convection area, m², of a bubble of size `size` in an envelope of design size `design`.
    pub(crate) fn convection_area_m2(&self, size: &Size, design: &Size) -> f64 {
        match self.convection_area {
            ConvectionArea::Effective => size.effective_area_m2(design),
            ConvectionArea::Surface => size.surface_area_m2(),
        }
    }

    /// Albedo area, m², from the bubble surface and the sunlit projected area.
    pub(crate) fn albedo_area_m2(&self, surface_m2: f64, projected_m2: f64) -> f64 {
        match self.albedo_area {
            AlbedoArea::Surface => surface_m2,
            AlbedoArea::Projected => projected_m2,
        }
    }

    /// Inner-wall gains (solar F, infrared F_IR) of film `optics` under this form.
    pub(crate) fn wall_gains(&self, optics: &FilmOptics) -> (f64, f64) {
        match self.wall_gain {
            WallGain::All => (optics.solar_factor(), optics.ir_factor()),
            WallGain::IrOnly => (1.0, optics.ir_factor()),
            WallGain::Off => (1.0, 1.0),
        }
    }

    /// A short description naming every non-default choice ("as specified" for none).
    pub fn label(&self) -> String {
        let d = Self::default();
        let mut parts = Vec::new();
        if self.drag_area != d.drag_area {
            parts.push("drag on the equal-volume sphere".to_string());
        }
        match self.wall_gain {
            WallGain::All => {}
            WallGain::IrOnly => parts.push("inner-wall gain on IR terms only".into()),
            WallGain::Off => parts.push("no inner-wall gain".into()),
        }
        if self.convection_area != d.convection_area {
            parts.push("convection on A_surf".into());
        }
        if self.albedo_area != d.albedo_area {
            parts.push("albedo on A_proj".into());
        }
        if self.sky_constant != d.sky_constant {
            parts.push("sky constant 0.0552".into());
        }
        if self.drag_law != d.drag_law {
            parts.push("natural-shape drag (no drag crisis)".into());
        }
        if parts.is_empty() {
            "as specified (docs/MODEL.md)".into()
        } else {
            parts.join(", ")
        }
    }

    /// Every combination of the paper's readings (2 × 3 × 2 × 2 × 2 = 48), the default first; all with
    /// eq 44 (the natural-shape drag law is not a reading of the paper).
    pub fn all() -> Vec<ModelForm> {
        let mut out = Vec::new();
        for drag_area in [DragArea::Top, DragArea::Sphere] {
            for wall_gain in [WallGain::All, WallGain::IrOnly, WallGain::Off] {
                for convection_area in [ConvectionArea::Effective, ConvectionArea::Surface] {
                    for albedo_area in [AlbedoArea::Surface, AlbedoArea::Projected] {
                        for sky_constant in [SkyConstant::Paper, SkyConstant::Swinbank] {
                            out.push(ModelForm {
                                drag_area,
                                wall_gain,
                                convection_area,
                                albedo_area,
                                sky_constant,
                                drag_law: DragLaw::Eq44,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// The single-choice variants: the default with exactly one choice changed, each with the name of
    /// its example file under `scenarios/variants/`.
    pub fn single_changes() -> Vec<(&'static str, ModelForm)> {
        let d = Self::default();
        vec![
            ("sphere-drag", ModelForm { drag_area: DragArea::Sphere, ..d }),
            ("no-solar-gain", ModelForm { wall_gain: WallGain::IrOnly, ..d }),
            ("no-wall-gain", ModelForm { wall_gain: WallGain::Off, ..d }),
            ("surface-convection", ModelForm { convection_area: ConvectionArea::Surface, ..d }),
            ("projected-albedo", ModelForm { albedo_area: AlbedoArea::Projected, ..d }),
            ("swinbank-sky", ModelForm { sky_constant: SkyConstant::Swinbank, ..d }),
        ]
    }
}

// Objects only, never arrays of their values (`crate::objects`).
crate::objects::objects_only!(
    ModelForm => "model",
);
