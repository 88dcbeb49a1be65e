//! Colours and legends shared by every picture zpb draws (SVG plots, KML styles, map pages): one
//! palette function for a set of cases, the go/no-go pair, the outcome-cluster colours, and a legend
//! builder, so that a new kind of case (launch times, helium masses, ensemble members) gets its
//! colours and its legend the same way everywhere.
//!
//! - Up to [`MAX_DISTINCT`] cases: Paul Tol's qualitative schemes for 1 to 12 colours (P. Tol, *Colour
//!   Schemes*, SRON/EPS/TN/09-002, 2012, Fig. 3), chosen to stay distinct for colour-blind readers.
//! - Beyond: a sequential scale (viridis, matplotlib's, sampled at 9 stops and interpolated), with a
//!   colour-bar legend from the first case to the last; neighbouring cases are then told apart by
//!   their order, not their colour.
//! - Go / no-go: Okabe & Ito's bluish green and vermilion (*Color Universal Design*, 2002), distinct
//!   under every common colour-vision deficiency; pictures add a second cue (the shape or the word).

use serde::Serialize;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Colour(pub u8, pub u8, pub u8);

impl Colour {
    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
    /// KML's `aabbggrr` with the given opacity (0–255).
    pub fn kml(self, alpha: u8) -> String {
        format!("{alpha:02x}{:02x}{:02x}{:02x}", self.2, self.1, self.0)
    }
    fn from_hex(h: u32) -> Self {
        Colour((h >> 16) as u8, (h >> 8) as u8, h as u8)
    }
}

/// The most cases that get colours of their own.
pub const MAX_DISTINCT: usize = 12;

/// Paul Tol's qualitative schemes, one per number of colours (1 to 12), 2012 technical note, Fig. 3.
const TOL: [&[u32]; MAX_DISTINCT] = [
    &[0x4477AA],
    &[0x4477AA, 0xCC6677],
    &[0x4477AA, 0xDDCC77, 0xCC6677],
    &[0x4477AA, 0x117733, 0xDDCC77, 0xCC6677],
    &[0x332288, 0x88CCEE, 0x117733, 0xDDCC77, 0xCC6677],
    &[0x332288, 0x88CCEE, 0x117733, 0xDDCC77, 0xCC6677, 0xAA4499],
    &[0x332288, 0x88CCEE, 0x44AA99, 0x117733, 0xDDCC77, 0xCC6677, 0xAA4499],
    &[0x332288, 0x88CCEE, 0x44AA99, 0x117733, 0x999933, 0xDDCC77, 0xCC6677, 0xAA4499],
    &[0x332288, 0x88CCEE, 0x44AA99, 0x117733, 0x999933, 0xDDCC77, 0xCC6677, 0x882255, 0xAA4499],
    &[0x332288, 0x88CCEE, 0x44AA99, 0x117733, 0x999933, 0xDDCC77, 0x661100, 0xCC6677, 0x882255, 0xAA4499],
    &[0x332288, 0x6699CC, 0x88CCEE, 0x44AA99, 0x117733, 0x999933, 0xDDCC77, 0x661100, 0xCC6677, 0x882255, 0xAA4499],
    &[
        0x332288, 0x6699CC, 0x88CCEE, 0x44AA99, 0x117733, 0x999933, 0xDDCC77, 0x661100, 0xCC6677, 0xAA4466, 0x882255,
        0xAA4499,
    ],
];

/// Viridis at 9 even stops (matplotlib's `viridis`, 0, 1/8, …, 1).
const VIRIDIS: [u32; 9] = [0x440154, 0x472d7b, 0x3b528b, 0x2c728e, 0x21918c, 0x28ae80, 0x5ec962, 0xaddc30, 0xfde725];

/// Go: every requirement met (Okabe–Ito bluish green).
pub const GO: Colour = Colour(0x00, 0x9e, 0x73);
/// No-go: a requirement missed (Okabe–Ito vermilion).
pub const NO_GO: Colour = Colour(0xd5, 0x5e, 0x00);
/// What has no colour of its own (the airspace, a case that did not land).
pub const GREY: Colour = Colour(0x77, 0x77, 0x77);

/// The sequential scale at `f` in [0, 1].
pub fn sequential(f: f64) -> Colour {
    let x = if f.is_finite() { f.clamp(0.0, 1.0) } else { 0.0 } * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let (a, b) = (Colour::from_hex(VIRIDIS[i]), Colour::from_hex(VIRIDIS[i + 1]));
    let t = x - i as f64;
    let mix = |p: u8, q: u8| (f64::from(p) + t * (f64::from(q) - f64::from(p))).round() as u8;
    Colour(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A colour for each of `n` cases, in their order: distinct ones up to [`MAX_DISTINCT`], else the
/// sequential scale from the first case to the last.
pub fn case_colours(n: usize) -> Vec<Colour> {
    match n {
        0 => Vec::new(),
        1..=MAX_DISTINCT => TOL[n - 1].iter().map(|&h| Colour::from_hex(h)).collect(),
        _ => (0..n).map(|i| sequential(i as f64 / (n - 1) as f64)).collect(),
    }
}

/// The go/no-go colour of a verdict.
pub fn go_colour(go: bool) -> Colour {
    if go {
        GO
    } else {
        NO_GO
    }
}

/// How a legend row marks its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mark {
    Line,
    Dot,
    /// A cross (a no-go landing, a cut-down).
    Cross,
    /// An outlined area (an ellipse, the airspace).
    Area,
}

/// One row of a legend.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LegendRow {
    pub colour: String,
    pub mark: Mark,
    pub label: String,
}

/// A legend: a heading, rows, and (for more cases than colours) a colour bar from the first
/// case's label to the last's instead of one row per case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Legend {
    pub heading: String,
    pub rows: Vec<LegendRow>,
    /// The colour bar: its stops (`#rrggbb`, first case to last) and its end labels.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<ColourBar>,
}

/// A sequential colour bar.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColourBar {
    pub stops: Vec<String>,
    pub from: String,
    pub to: String,
}

impl Legend {
    pub fn new(heading: impl Into<String>) -> Self {
        Self { heading: heading.into(), rows: Vec::new(), scale: None }
    }
    pub fn row(mut self, colour: Colour, mark: Mark, label: impl Into<String>) -> Self {
        self.rows.push(LegendRow { colour: colour.hex(), mark, label: label.into() });
        self
    }

    /// The legend of `labels` coloured by [`case_colours`]: a row each up to [`MAX_DISTINCT`], else
    /// a colour bar from the first label to the last.
    pub fn of_cases(heading: impl Into<String>, labels: &[String], mark: Mark) -> Self {
        let colours = case_colours(labels.len());
        let mut l = Self::new(heading);
        if labels.len() <= MAX_DISTINCT {
            for (c, label) in colours.iter().zip(labels) {
                l = l.row(*c, mark, label.clone());
            }
        } else {
            l.scale = Some(ColourBar {
                stops: (0..VIRIDIS.len()).map(|i| sequential(i as f64 / (VIRIDIS.len() - 1) as f64).hex()).collect(),
                from: labels.first().cloned().unwrap_or_default(),
                to: labels.last().cloned().unwrap_or_default(),
            });
        }
        l
    }

    /// The go/no-go legend with the count of each.
    pub fn go_no_go(go: usize, no_go: usize) -> Self {
        Self::new("go / no-go").row(GO, Mark::Dot, format!("go: every requirement met ({go})")).row(
            NO_GO,
            Mark::Cross,
            format!("no-go: a requirement missed ({no_go})"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_get_distinct_colours_up_to_twelve_then_a_scale() {
        for n in 1..=MAX_DISTINCT {
            let c = case_colours(n);
            assert_eq!(c.len(), n);
            let mut hex: Vec<String> = c.iter().map(|c| c.hex()).collect();
            hex.sort();
            hex.dedup();
            assert_eq!(hex.len(), n, "{n} cases, {} distinct colours", hex.len());
        }
        // Tol's 12-colour scheme as printed (2012, Fig. 3): first indigo, last purple.
        assert_eq!(case_colours(12)[0].hex(), "#332288");
        assert_eq!(case_colours(12)[11].hex(), "#aa4499");
        // 13 cases: the scale's ends are viridis's ends.
        let c = case_colours(13);
        assert_eq!((c[0].hex().as_str(), c[12].hex().as_str()), ("#440154", "#fde725"));
        let labels: Vec<String> = (0..13).map(|i| format!("case {i}")).collect();
        let l = Legend::of_cases("cases", &labels, Mark::Dot);
        assert!(l.rows.is_empty());
        assert_eq!(l.scale.as_ref().map(|s| (s.from.as_str(), s.to.as_str())), Some(("case 0", "case 12")));
        assert_eq!(Legend::of_cases("cases", &labels[..3], Mark::Dot).rows.len(), 3);
    }

    #[test]
    fn kml_colours_are_alpha_blue_green_red() {
        assert_eq!(Colour(0x11, 0x22, 0x33).kml(0xff), "ff332211");
        assert_eq!(GO.hex(), "#009e73");
        assert_eq!(sequential(0.5).hex(), "#21918c");
    }
}
