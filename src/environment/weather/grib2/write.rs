//! A small GRIB2 writer (WMO FM 92 GRIB edition 2): one message per field, a regular
//! latitude/longitude grid (template 3.0), an analysis or forecast (4.0) or an individual ensemble
//! forecast (4.1, with its perturbation number), simple packing (5.0, 16 bits) and no bitmap. It
//! makes the ensemble members of the tests and of `scenarios/ensemble-example.json` (crops of the
//! shipped GFS file with their winds shifted); zpb reads forecasts, it does not publish them.

use super::{fields, LatLonGrid, MessageError, PackingError, Plan};

/// One field to write: its parameter (discipline 0, category and number of code table 4.2), its
/// surface (code table 4.5 and the value, Pa for isobaric surfaces) and its values in the grid's order.
#[derive(Debug, Clone, PartialEq)]
pub struct OutField {
    pub category: u8,
    pub number: u8,
    pub surface_type: u8,
    pub surface_value: u32,
    pub values: Vec<f32>,
}

/// What every message of a file shares: the grid, the run, the forecast hour and, for an ensemble
/// member, its perturbation number (0 the control).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutHeader {
    pub grid: LatLonGrid,
    pub reference_unix_s: i64,
    pub forecast_hour: u32,
    /// `Some((number, members))` writes template 4.1 with that perturbation number and ensemble size.
    pub member: Option<(u8, u8)>,
}

/// GRIB2's signed integers: sign bit, then the magnitude.
fn signed(v: i64, bytes: usize) -> Vec<u8> {
    let bits = 8 * bytes as u32;
    let mut m = v.unsigned_abs() & ((1u64 << (bits - 1)) - 1);
    if v < 0 {
        m |= 1u64 << (bits - 1);
    }
    m.to_be_bytes()[8 - bytes..].to_vec()
}

fn section(number: u8, body: &[u8]) -> Vec<u8> {
    let mut s = ((body.len() + 5) as u32).to_be_bytes().to_vec();
    s.push(number);
    s.extend_from_slice(body);
    s
}

/// Simple packing in 16 bits: (R + X·2^E)/10^D with D = `decimal`, R the least value, E the least
/// exponent that fits the range.
fn pack(values: &[f32], decimal: i32) -> (Vec<u8>, Vec<u8>) {
    let scale = 10f64.powi(decimal);
    let scaled: Vec<f64> = values.iter().map(|v| f64::from(*v) * scale).collect();
    let lo = scaled.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = scaled.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reference = lo as f32;
    let mut e = -30i32;
    while (hi - f64::from(reference)) / 2f64.powi(e) > 65_535.0 {
        e += 1;
    }
    let mut s5 = (values.len() as u32).to_be_bytes().to_vec();
    s5.extend_from_slice(&0u16.to_be_bytes()); // template 5.0
    s5.extend_from_slice(&reference.to_bits().to_be_bytes());
    s5.extend(signed(i64::from(e), 2));
    s5.extend(signed(i64::from(decimal), 2));
    s5.push(16);
    s5.push(0); // floating-point originals
    let mut data = Vec::with_capacity(2 * values.len());
    for v in &scaled {
        let x = ((v - f64::from(reference)) / 2f64.powi(e)).round().clamp(0.0, 65_535.0) as u16;
        data.extend_from_slice(&x.to_be_bytes());
    }
    (s5, data)
}

/// One message.
fn message(h: &OutHeader, f: &OutField) -> Vec<u8> {
    let g = &h.grid;
    let t = crate::environment::time::UtcInstant::from_unix_seconds(h.reference_unix_s as f64);
    let (y, mo, d, sod) = t.civil();
    let sod = sod.round() as u32;
    let (hh, mi, ss) = (sod / 3600, sod / 60 % 60, sod % 60);
    // Section 1: NCEP (7), master tables 2, start of forecast, operational, a control (3) or
    // perturbed (4) forecast for a member, else a forecast (1).
    let mut s1 = 7u16.to_be_bytes().to_vec();
    s1.extend_from_slice(&[0, 0, 2, 1, 1]);
    s1.extend_from_slice(&(y as u16).to_be_bytes());
    s1.extend_from_slice(&[mo as u8, d as u8, hh as u8, mi as u8, ss as u8, 0]);
    s1.push(match h.member {
        Some((0, _)) => 3,
        Some(_) => 4,
        None => 1,
    });
    // Section 3: template 3.0 on the WMO spherical Earth (shape 6), corners in 1e-6 degree.
    let micro = |deg: f64| (deg * 1e6).round() as i64;
    let lon = |deg: f64| micro(deg.rem_euclid(360.0));
    let (lat1, lon1) = (g.lat0_deg, g.lon0_deg);
    let lat2 = g.lat0_deg + g.dlat_deg * (g.nj - 1) as f64;
    let lon2 = g.lon0_deg + g.dlon_deg * (g.ni - 1) as f64;
    let mut s3 = vec![0u8];
    s3.extend_from_slice(&((g.ni * g.nj) as u32).to_be_bytes());
    s3.extend_from_slice(&[0, 0]);
    s3.extend_from_slice(&0u16.to_be_bytes());
    s3.extend_from_slice(&[6, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    s3.extend_from_slice(&(g.ni as u32).to_be_bytes());
    s3.extend_from_slice(&(g.nj as u32).to_be_bytes());
    s3.extend_from_slice(&0u32.to_be_bytes());
    s3.extend_from_slice(&u32::MAX.to_be_bytes());
    s3.extend(signed(micro(lat1), 4));
    s3.extend(signed(lon(lon1), 4));
    s3.push(0x30);
    s3.extend(signed(micro(lat2), 4));
    s3.extend(signed(lon(lon2), 4));
    s3.extend_from_slice(&(micro(g.dlon_deg.abs()) as u32).to_be_bytes());
    s3.extend_from_slice(&(micro(g.dlat_deg.abs()) as u32).to_be_bytes());
    s3.push(if g.dlat_deg > 0.0 { 0x40 } else { 0x00 } | if g.dlon_deg < 0.0 { 0x80 } else { 0x00 });
    // Section 4: template 4.0 or 4.1, the forecast hour, one fixed surface.
    let mut s4 = 0u16.to_be_bytes().to_vec();
    s4.extend_from_slice(&u16::from(h.member.is_some()).to_be_bytes());
    s4.extend_from_slice(&[f.category, f.number, if h.member.is_some() { 4 } else { 2 }, 0, 0]);
    s4.extend_from_slice(&[0, 0, 0, 1]);
    s4.extend_from_slice(&h.forecast_hour.to_be_bytes());
    s4.extend_from_slice(&[f.surface_type, 0]);
    s4.extend_from_slice(&f.surface_value.to_be_bytes());
    s4.extend_from_slice(&[255, 255, 255, 255, 255, 255]);
    if let Some((number, members)) = h.member {
        s4.extend_from_slice(&[if number == 0 { 1 } else { 3 }, number, members]);
    }
    let decimal = if (f.category, f.number) == (3, 5) { 0 } else { 2 };
    let (s5, data) = pack(&f.values, decimal);
    let body: Vec<u8> =
        [section(1, &s1), section(3, &s3), section(4, &s4), section(5, &s5), section(6, &[255]), section(7, &data)]
            .concat();
    let total = 16 + body.len() + 4;
    let mut m = b"GRIB".to_vec();
    m.extend_from_slice(&[0, 0, 0, 2]);
    m.extend_from_slice(&(total as u64).to_be_bytes());
    m.extend(body);
    m.extend_from_slice(b"7777");
    m
}

/// A GRIB2 file of `fields`, one message each.
#[cfg(test)]
pub fn file(h: &OutHeader, fields: &[OutField]) -> Vec<u8> {
    fields.iter().flat_map(|f| message(h, f)).collect()
}

/// How to make an ensemble member from a GFS file ([`member_from`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemberRecipe {
    /// Perturbation number (0 the control) and ensemble size written into every message.
    pub number: u8,
    pub members: u8,
    /// The box kept, degrees: south, north, west, east (east of west, within one turn).
    pub south_deg: f64,
    pub north_deg: f64,
    pub west_deg: f64,
    pub east_deg: f64,
    /// Added to every UGRD and VGRD value, m/s.
    pub shift_east_m_s: f64,
    pub shift_north_m_s: f64,
}

/// Why an ensemble member cannot be made from a GFS file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MemberError {
    #[error("not a readable GRIB2 file")]
    Unreadable(#[source] MessageError),
    #[error("message {message}: not a latitude/longitude grid")]
    NotLatLon { message: usize },
    #[error("message {message}: packing template 5.{template} is not unpacked here")]
    PackingTemplate { message: usize, template: u16 },
    #[error("message {message} cannot be unpacked")]
    Packing {
        message: usize,
        #[source]
        source: PackingError,
    },
    #[error("the box holds {ni}×{nj} grid points; at least 2×2 are needed")]
    BoxTooSmall { ni: usize, nj: usize },
    #[error("message {message}: no reference time")]
    NoReferenceTime { message: usize },
    #[error("message {message}: no forecast time")]
    NoForecastTime { message: usize },
    #[error("no HGT, TMP, UGRD or VGRD on isobaric levels in the file")]
    NoFields,
}

/// An ensemble member made from a GFS file: its HGT, TMP, UGRD and VGRD on isobaric levels and its
/// surface height, cut to the recipe's box, the winds shifted by the recipe's vector, written with
/// simple packing (16 bits: 1 m in height, 0.01 K and 0.01 m/s where the field's range allows).
pub fn member_from(bytes: &[u8], r: &MemberRecipe) -> Result<Vec<u8>, MemberError> {
    let all = fields(bytes).map_err(MemberError::Unreadable)?;
    let mut out = Vec::new();
    let mut header: Option<OutHeader> = None;
    for f in &all {
        let wanted = matches!((f.category, f.number), (3, 5) | (0, 0) | (2, 2) | (2, 3));
        let surface = f.surface_type == 100 || (f.surface_type == 1 && (f.category, f.number) == (3, 5));
        if f.discipline != 0 || !wanted || !surface {
            continue;
        }
        let index = f.message;
        let g = f.grid.ok_or(MemberError::NotLatLon { message: index })?;
        let plan = Plan::new(f, bytes)
            .ok_or(MemberError::PackingTemplate { message: index, template: f.packing_template() })?
            .map_err(|source| MemberError::Packing { message: index, source })?;
        let values = plan.values(bytes);
        let rows: Vec<usize> = (0..g.nj)
            .filter(|j| {
                let lat = g.lat0_deg + g.dlat_deg * *j as f64;
                (r.south_deg..=r.north_deg).contains(&lat)
            })
            .collect();
        let span = (r.east_deg - r.west_deg).rem_euclid(360.0);
        let cols: Vec<usize> = (0..g.ni)
            .filter(|i| (g.lon0_deg + g.dlon_deg * *i as f64 - r.west_deg).rem_euclid(360.0) <= span + 1e-9)
            .collect();
        // Columns from the west edge eastward (a global grid's columns may wrap past its first).
        let first = cols
            .iter()
            .copied()
            .min_by(|a, b| {
                let d = |i: usize| (g.lon0_deg + g.dlon_deg * i as f64 - r.west_deg).rem_euclid(360.0);
                d(*a).total_cmp(&d(*b))
            })
            .ok_or(MemberError::BoxTooSmall { ni: 0, nj: rows.len() })?;
        let cols: Vec<usize> = (0..cols.len()).map(|k| (first + k) % g.ni).collect();
        if rows.len() < 2 || cols.len() < 2 || g.dlon_deg <= 0.0 {
            return Err(MemberError::BoxTooSmall { ni: cols.len(), nj: rows.len() });
        }
        let grid = LatLonGrid {
            ni: cols.len(),
            nj: rows.len(),
            lat0_deg: g.lat0_deg + g.dlat_deg * rows[0] as f64,
            lon0_deg: g.lon0_deg + g.dlon_deg * first as f64,
            dlat_deg: g.dlat_deg,
            dlon_deg: g.dlon_deg,
        };
        let shift = match (f.category, f.number) {
            (2, 2) => r.shift_east_m_s,
            (2, 3) => r.shift_north_m_s,
            _ => 0.0,
        };
        let cut: Vec<f32> = rows
            .iter()
            .flat_map(|j| cols.iter().map(move |i| j * g.ni + i))
            .map(|k| values[k] + shift as f32)
            .collect();
        let reference = f.reference_unix_s.ok_or(MemberError::NoReferenceTime { message: index })?;
        let valid = f.valid_unix_s.ok_or(MemberError::NoForecastTime { message: index })?;
        let h = OutHeader {
            grid,
            reference_unix_s: reference,
            forecast_hour: ((valid - reference) / 3600) as u32,
            member: Some((r.number, r.members)),
        };
        header.get_or_insert(h);
        out.extend(message(
            &h,
            &OutField {
                category: f.category,
                number: f.number,
                surface_type: f.surface_type,
                surface_value: f.surface_value.round() as u32,
                values: cut,
            },
        ));
    }
    if header.is_none() {
        return Err(MemberError::NoFields);
    }
    Ok(out)
}
