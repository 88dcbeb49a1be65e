//! GRIB2 read directly (WMO Manual on Codes, vol. I.2, FM 92 GRIB edition 2): the sections of each
//! message, and the unpacking of the data representations the GFS and GEFS use — simple packing
//! (template 5.0), complex packing (5.2) and complex packing with first- or second-order spatial
//! differencing (5.3), with or without a bitmap (section 6, indicators 0, 254 and 255). Other data
//! representations (JPEG 2000, PNG, CCSDS) are left to the `grib` crate ([`super::gfs`]).
//!
//! Why not the `grib` crate for everything: its value iterators cost about 270 instructions per
//! grid value (callgrind on the shipped 2.5° file, 1.1 million values: 282 of the 312 million
//! instructions of the scenario load), where unpacking into a buffer costs a few tens. Reading is
//! split in two: [`Plan::new`] checks a message's packing against its data section (every length
//! and bit count), so that [`Plan::values`] cannot fail; an ensemble checks every
//! member's files when the scenario is read and unpacks a member only when a flight needs it.

use crate::environment::time::UtcInstant;
use std::ops::Range;

/// Why a message cannot be read (the caller adds the file's name).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("message {message} (byte {offset}): {what}")]
pub struct MessageError {
    /// 1-based message number in the file.
    pub message: usize,
    pub offset: usize,
    pub what: MessageProblem,
}

/// What is wrong with a message's sections.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MessageProblem {
    #[error("does not start with `GRIB`")]
    NotGrib,
    #[error("is GRIB edition {0}; only edition 2 is read")]
    Edition(u8),
    #[error("declares {declared} bytes but {remaining} remain in the file")]
    Length { declared: u64, remaining: usize },
    #[error("ends without the end section `7777`")]
    NoEnd,
    #[error("section {number} declares {len} bytes, beyond the message")]
    SectionBeyond { number: u8, len: usize },
    #[error("section {number} has {len} bytes, fewer than the {need} its content needs")]
    SectionShort { number: u8, len: usize, need: usize },
    #[error("bitmap indicator 254 (the previous bitmap) with no bitmap before it")]
    NoPreviousBitmap,
    #[error("predefined bitmap {0} is not supported")]
    PredefinedBitmap(u8),
    #[error("a data section without the grid, product and data representation sections before it")]
    DataBeforeDefinitions,
    #[error("unknown section number {0}")]
    UnknownSection(u8),
    #[error("grid template 3.0 needs 72 bytes in section 3, it has {0}")]
    GridShort(usize),
    #[error(
        "scanning mode {0:#04x} (columns first, or alternating rows) is not supported; rows of constant latitude are"
    )]
    ScanningMode(u8),
    #[error("the grid is too small ({ni}×{nj} points)")]
    GridTooSmall { ni: usize, nj: usize },
}

/// Why a field's packing does not fit its data section (template 5.0, 5.2 or 5.3).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PackingError {
    #[error("section 5 (template 5.{template}) has {len} bytes, fewer than {need}")]
    Section5Short { template: u16, len: usize, need: usize },
    #[error("{0} bits per value (at most 32)")]
    TooManyBits(u32),
    #[error("{packed} values packed for {points} grid points and no bitmap")]
    PackedCount { packed: usize, points: usize },
    #[error("the bitmap has {bits} bits for {points} grid points")]
    BitmapShort { bits: usize, points: usize },
    #[error("the bitmap marks {set} points but {packed} values are packed")]
    BitmapCount { set: usize, packed: usize },
    #[error("{packed} values of {bits} bits need {need} bytes; the data section has {have}")]
    SimpleDataShort { packed: usize, bits: u32, need: usize, have: usize },
    #[error("group splitting method {0} (only 1, general, is defined for complex packing)")]
    GroupSplitting(u8),
    #[error("missing value management {0} (code table 5.5: 0, 1 or 2)")]
    MissingManagement(u8),
    #[error("{groups} groups with {width_bits}-bit widths and {len_bits}-bit lengths for {packed} values")]
    Groups { groups: usize, width_bits: u32, len_bits: u32, packed: usize },
    #[error("spatial differencing of order {0} (code table 5.6: 1 or 2)")]
    DifferencingOrder(u8),
    #[error("{0} octets per spatial differencing descriptor (1 to 4)")]
    DifferencingOctets(usize),
    #[error("the data section is shorter than the spatial differencing descriptors")]
    DescriptorsShort,
    #[error("the group descriptors need {need} bytes; the data section has {have}")]
    GroupDescriptorsShort { need: usize, have: usize },
    #[error("group {group} has values of {width} bits (at most 32)")]
    GroupWidth { group: usize, width: u32 },
    #[error("the groups hold {total} values but {packed} are packed")]
    GroupTotal { total: usize, packed: usize },
    #[error("{packed} values for spatial differencing of order {order}")]
    DifferencingValues { packed: usize, order: u8 },
    #[error("the packed values need {need} bytes; the data section has {have}")]
    ValuesShort { need: usize, have: usize },
}

/// A regular latitude/longitude grid (template 3.0): the first point and the signed steps between
/// neighbouring points in the order of the values (rows of constant latitude).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLonGrid {
    pub ni: usize,
    pub nj: usize,
    pub lat0_deg: f64,
    pub lon0_deg: f64,
    pub dlat_deg: f64,
    pub dlon_deg: f64,
}

/// One field of a GRIB2 file: the metadata the GFS reader uses and its packed values.
#[derive(Debug, Clone, PartialEq)]
pub struct Field<'a> {
    /// 1-based message number, for messages.
    pub message: usize,
    pub offset: usize,
    pub discipline: u8,
    /// Product definition template number (section 4).
    pub product_template: u16,
    pub category: u8,
    pub number: u8,
    /// Type of the first fixed surface (code table 4.5) and its value (Pa for isobaric surfaces).
    pub surface_type: u8,
    pub surface_value: f64,
    /// Valid time, Unix s (reference time + forecast time); `None` for a product template without a
    /// forecast time at octets 18–22.
    pub valid_unix_s: Option<i64>,
    /// Reference time (section 1), Unix s.
    pub reference_unix_s: Option<i64>,
    /// An individual ensemble forecast's perturbation number (template 4.1, octet 36; 0 the control).
    pub perturbation: Option<u8>,
    /// Grid definition template number (section 3) and the grid when it is template 3.0.
    pub grid_template: u16,
    pub grid: Option<LatLonGrid>,
    /// Number of grid points (section 3).
    pub points: usize,
    /// The whole message, for decoders of other data representations, and the field's place among
    /// the message's fields (0 for the first).
    pub message_bytes: &'a [u8],
    pub submessage: usize,
    section5: &'a [u8],
    /// Section 7's payload and the bitmap (one bit per grid point), as byte ranges of the file.
    data: Range<usize>,
    bitmap: Option<Range<usize>>,
}

fn be(b: &[u8]) -> u64 {
    b.iter().fold(0, |a, x| (a << 8) | u64::from(*x))
}

/// GRIB2's signed integers: the first bit is the sign, the rest the magnitude.
fn signed(b: &[u8]) -> i64 {
    let v = be(b);
    let bits = 8 * b.len() as u32;
    let magnitude = (v & ((1u64 << (bits - 1)) - 1)) as i64;
    if v >> (bits - 1) == 1 {
        -magnitude
    } else {
        magnitude
    }
}

/// Length in seconds of the time unit of code table 4.4 (months and years are not fixed).
fn unit_seconds(unit: u8) -> Option<i64> {
    Some(match unit {
        0 => 60,
        1 => 3600,
        2 => 86_400,
        10 => 3 * 3600,
        11 => 6 * 3600,
        12 => 12 * 3600,
        13 => 1,
        _ => return None,
    })
}

/// Product definition templates whose octets 10–34 are those of template 4.0 (parameter, forecast
/// time, fixed surfaces): 4.0 (analysis or forecast), 4.1 (an individual ensemble forecast, as the
/// GEFS members), 4.2 (derived from an ensemble: mean, spread).
const INSTANT_PRODUCTS: [u16; 3] = [0, 1, 2];

/// The fields of every message of a GRIB2 file, in order (a message with repeated sections gives
/// one field per data section).
pub fn fields(bytes: &[u8]) -> Result<Vec<Field<'_>>, MessageError> {
    let mut out = Vec::new();
    let mut at = 0usize;
    let mut message = 0usize;
    while at < bytes.len() {
        message += 1;
        let fail = |offset: usize, what: MessageProblem| MessageError { message, offset, what };
        if bytes.len() - at < 16 || &bytes[at..at + 4] != b"GRIB" {
            return Err(fail(at, MessageProblem::NotGrib));
        }
        if bytes[at + 7] != 2 {
            return Err(fail(at, MessageProblem::Edition(bytes[at + 7])));
        }
        let len = be(&bytes[at + 8..at + 16]);
        if len < 20 || len > (bytes.len() - at) as u64 {
            return Err(fail(at, MessageProblem::Length { declared: len, remaining: bytes.len() - at }));
        }
        let msg = &bytes[at..at + len as usize];
        read_message(msg, at, message, &mut out)?;
        at += len as usize;
    }
    Ok(out)
}

/// The sections of one message (`msg` starts at `offset` in its file).
fn read_message<'a>(
    msg: &'a [u8],
    offset: usize,
    message: usize,
    out: &mut Vec<Field<'a>>,
) -> Result<(), MessageError> {
    let fail = |at: usize, what: MessageProblem| MessageError { message, offset: offset + at, what };
    let discipline = msg[6];
    let mut reference_unix_s = None;
    let mut sect3: Option<&[u8]> = None;
    let mut sect4: Option<&[u8]> = None;
    let mut sect5: Option<&[u8]> = None;
    let mut bitmap: Option<Range<usize>> = None;
    let mut last_bitmap: Option<Range<usize>> = None;
    let mut submessage = 0;
    let mut j = 16;
    loop {
        if msg.len() - j >= 4 && &msg[j..j + 4] == b"7777" {
            return Ok(());
        }
        if msg.len() - j < 5 {
            return Err(fail(j, MessageProblem::NoEnd));
        }
        let slen = be(&msg[j..j + 4]) as usize;
        let number = msg[j + 4];
        if slen < 5 || slen > msg.len() - j {
            return Err(fail(j, MessageProblem::SectionBeyond { number, len: slen }));
        }
        let s = &msg[j..j + slen];
        let short = |need: usize| {
            if slen < need {
                Err(fail(j, MessageProblem::SectionShort { number, len: slen, need }))
            } else {
                Ok(())
            }
        };
        match number {
            1 => {
                short(19)?;
                let t = UtcInstant::from_calendar(
                    be(&s[12..14]) as i64,
                    u32::from(s[14]),
                    u32::from(s[15]),
                    u32::from(s[16]),
                    u32::from(s[17]),
                    u32::from(s[18]),
                );
                reference_unix_s = t.map(|t| t.unix_seconds() as i64);
            }
            2 => {}
            3 => {
                short(14)?;
                sect3 = Some(s);
            }
            4 => {
                short(9)?;
                sect4 = Some(s);
            }
            5 => {
                short(11)?;
                sect5 = Some(s);
            }
            6 => {
                short(6)?;
                bitmap = match s[5] {
                    255 => None,
                    0 => {
                        last_bitmap = Some(offset + j + 6..offset + j + slen);
                        last_bitmap.clone()
                    }
                    254 => match &last_bitmap {
                        Some(b) => Some(b.clone()),
                        None => return Err(fail(j, MessageProblem::NoPreviousBitmap)),
                    },
                    other => return Err(fail(j, MessageProblem::PredefinedBitmap(other))),
                };
            }
            7 => {
                let (Some(s3), Some(s4), Some(s5)) = (sect3, sect4, sect5) else {
                    return Err(fail(j, MessageProblem::DataBeforeDefinitions));
                };
                let place = Place { message, submessage, offset: offset + j };
                let data = offset + j + 5..offset + j + slen;
                out.push(field(s3, s4, s5, data, bitmap.clone(), discipline, reference_unix_s, msg, place)?);
                submessage += 1;
            }
            other => return Err(fail(j, MessageProblem::UnknownSection(other))),
        }
        j += slen;
    }
}

/// Where a field is: message number, its place in the message, byte offset of its data section.
struct Place {
    message: usize,
    submessage: usize,
    offset: usize,
}

#[allow(clippy::too_many_arguments)]
fn field<'a>(
    s3: &'a [u8],
    s4: &'a [u8],
    s5: &'a [u8],
    data: Range<usize>,
    bitmap: Option<Range<usize>>,
    discipline: u8,
    reference_unix_s: Option<i64>,
    msg: &'a [u8],
    place: Place,
) -> Result<Field<'a>, MessageError> {
    let Place { message, submessage, offset } = place;
    let points = be(&s3[6..10]) as usize;
    let grid_template = be(&s3[12..14]) as u16;
    let grid = if grid_template == 0 {
        Some(lat_lon_grid(s3).map_err(|what| MessageError { message, offset, what })?)
    } else {
        None
    };
    let product_template = be(&s4[7..9]) as u16;
    let (mut category, mut number, mut surface_type, mut surface_value, mut valid_unix_s) =
        (255, 255, 255, f64::NAN, None);
    if INSTANT_PRODUCTS.contains(&product_template) && s4.len() >= 34 {
        category = s4[9];
        number = s4[10];
        surface_type = s4[22];
        let scale = signed(&s4[23..24]);
        let value = be(&s4[24..28]);
        surface_value =
            if s4[23] == 255 || value == 0xFFFF_FFFF { f64::NAN } else { value as f64 * 10f64.powi(-(scale as i32)) };
        let lead = unit_seconds(s4[17]).map(|u| u * be(&s4[18..22]) as i64);
        valid_unix_s = reference_unix_s.zip(lead).map(|(r, l)| r + l);
    }
    let perturbation = (product_template == 1 && s4.len() >= 37).then(|| s4[35]);
    Ok(Field {
        message,
        offset,
        discipline,
        product_template,
        category,
        number,
        surface_type,
        surface_value,
        valid_unix_s,
        reference_unix_s,
        perturbation,
        grid_template,
        grid,
        points,
        message_bytes: msg,
        submessage,
        section5: s5,
        data,
        bitmap,
    })
}

/// Template 3.0 (octets 31–72 of section 3): Ni, Nj, La1, Lo1, La2, Lo2, scanning mode. The steps
/// come from the corner points (Di/Dj may be left missing); rows must run along constant latitude.
fn lat_lon_grid(s3: &[u8]) -> Result<LatLonGrid, MessageProblem> {
    if s3.len() < 72 {
        return Err(MessageProblem::GridShort(s3.len()));
    }
    let ni = be(&s3[30..34]) as usize;
    let nj = be(&s3[34..38]) as usize;
    let (basic, sub) = (be(&s3[38..42]), be(&s3[42..46]));
    // Units of the corner values: 1e-6 degree unless a basic angle and subdivisions are given.
    let unit = if basic == 0 || basic == 0xFFFF_FFFF || sub == 0 || sub == 0xFFFF_FFFF {
        1e-6
    } else {
        basic as f64 / sub as f64
    };
    let la1 = signed(&s3[46..50]) as f64 * unit;
    let lo1 = signed(&s3[50..54]) as f64 * unit;
    let la2 = signed(&s3[55..59]) as f64 * unit;
    let lo2 = signed(&s3[59..63]) as f64 * unit;
    let scan = s3[71];
    if scan & 0x20 != 0 || scan & 0x10 != 0 {
        return Err(MessageProblem::ScanningMode(scan));
    }
    if ni < 2 || nj < 2 {
        return Err(MessageProblem::GridTooSmall { ni, nj });
    }
    let dlat = (la2 - la1) / (nj - 1) as f64;
    // Longitudes wrap: the span from Lo1 to Lo2 in the scanning direction, within one turn.
    let dlon = if scan & 0x80 == 0 {
        (lo2 - lo1).rem_euclid(360.0) / (ni - 1) as f64
    } else {
        -(lo1 - lo2).rem_euclid(360.0) / (ni - 1) as f64
    };
    Ok(LatLonGrid { ni, nj, lat0_deg: la1, lon0_deg: lo1, dlat_deg: dlat, dlon_deg: dlon })
}

impl Field<'_> {
    /// Data representation template number (section 5).
    pub fn packing_template(&self) -> u16 {
        be(&self.section5[9..11]) as u16
    }
}

/// Reads unsigned integers of up to 32 bits one after another, most significant bit first.
struct Bits<'a> {
    data: &'a [u8],
    bit: usize,
}

impl<'a> Bits<'a> {
    fn at_octet(data: &'a [u8], octet: usize) -> Self {
        Self { data, bit: 8 * octet }
    }
    #[inline]
    fn read(&mut self, width: u32) -> u32 {
        if width == 0 {
            return 0;
        }
        let byte = self.bit >> 3;
        let shift = (self.bit & 7) as u32;
        let word = match self.data.get(byte..byte + 8) {
            Some(w) => u64::from_be_bytes(w.try_into().expect("8 bytes")),
            None => {
                let mut buf = [0u8; 8];
                let tail = &self.data[byte.min(self.data.len())..];
                buf[..tail.len().min(8)].copy_from_slice(&tail[..tail.len().min(8)]);
                u64::from_be_bytes(buf)
            }
        };
        self.bit += width as usize;
        ((word << shift) >> (64 - width)) as u32
    }
}

/// What the unpacked integers become: (R + X 2^E) / 10^D (regulation 92.9.4), in single precision
/// as the `grib` crate and wgrib2 compute it (R is a 32-bit float; the result is stored as one).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scaling {
    reference: f32,
    binary: f32,
    decimal: f32,
    bits: u32,
}

impl Scaling {
    fn read(s5: &[u8]) -> Self {
        let reference = f32::from_bits(be(&s5[11..15]) as u32);
        let e = signed(&s5[15..17]) as i32;
        let d = signed(&s5[17..19]) as i32;
        Self { reference, binary: 2f32.powi(e), decimal: 10f32.powi(-d), bits: u32::from(s5[19]) }
    }
    #[inline]
    fn value(&self, x: i64) -> f32 {
        (self.reference + x as f32 * self.binary) * self.decimal
    }
}

/// One group of complex packing: reference, width in bits, number of values.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Group {
    reference: u32,
    width: u32,
    len: usize,
}

/// A field's packing, checked against its data section (ranges of the file's bytes it was read
/// from): [`Plan::values`] unpacks it and cannot fail given the same bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    scaling: Scaling,
    points: usize,
    /// Values packed (the points whose bitmap bit is set; all without a bitmap).
    packed: usize,
    bitmap: Option<Range<usize>>,
    data: Range<usize>,
    kind: Kind,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Simple,
    Complex {
        groups: Vec<Group>,
        /// Octet of section 7's payload where the packed values start.
        values_octet: usize,
        /// Missing value management (code table 5.5): 0 none, 1 primary, 2 primary and secondary.
        missing: u8,
        /// Spatial differencing: order (0 none, 1, 2), the first values and the overall minimum.
        order: u8,
        first: [i64; 2],
        minimum: i64,
    },
}

/// The data representation templates [`Plan`] unpacks.
pub const UNPACKED_TEMPLATES: [u16; 3] = [0, 2, 3];

fn bit_set(bitmap: &[u8], i: usize) -> bool {
    bitmap[i / 8] & (0x80 >> (i % 8)) != 0
}

impl Plan {
    /// Checks the packing of `f` (template 5.0, 5.2 or 5.3) against its data section in `bytes` (the
    /// file `f` was read from); `None` for another template.
    pub fn new(f: &Field<'_>, bytes: &[u8]) -> Option<Result<Self, PackingError>> {
        let template = f.packing_template();
        UNPACKED_TEMPLATES.contains(&template).then(|| Self::check(f, bytes, template))
    }

    fn check(f: &Field<'_>, bytes: &[u8], template: u16) -> Result<Self, PackingError> {
        let s5 = f.section5;
        let need = match template {
            0 => 21,
            2 => 47,
            _ => 49,
        };
        if s5.len() < need {
            return Err(PackingError::Section5Short { template, len: s5.len(), need });
        }
        let scaling = Scaling::read(s5);
        if scaling.bits > 32 {
            return Err(PackingError::TooManyBits(scaling.bits));
        }
        let packed = be(&s5[5..9]) as usize;
        match &f.bitmap {
            None if packed != f.points => {
                return Err(PackingError::PackedCount { packed, points: f.points });
            }
            None => {}
            Some(r) => {
                let b = &bytes[r.clone()];
                if b.len() * 8 < f.points {
                    return Err(PackingError::BitmapShort { bits: b.len() * 8, points: f.points });
                }
                let set = (0..f.points).filter(|&i| bit_set(b, i)).count();
                if set != packed {
                    return Err(PackingError::BitmapCount { set, packed });
                }
            }
        }
        let data = &bytes[f.data.clone()];
        let kind = match template {
            0 => {
                let bits = scaling.bits as usize * packed;
                if bits.div_ceil(8) > data.len() {
                    return Err(PackingError::SimpleDataShort {
                        packed,
                        bits: scaling.bits,
                        need: bits.div_ceil(8),
                        have: data.len(),
                    });
                }
                Kind::Simple
            }
            _ => Self::check_complex(s5, data, template, scaling.bits, packed)?,
        };
        Ok(Self { scaling, points: f.points, packed, bitmap: f.bitmap.clone(), data: f.data.clone(), kind })
    }

    fn check_complex(s5: &[u8], data: &[u8], template: u16, bits: u32, packed: usize) -> Result<Kind, PackingError> {
        if s5[21] != 1 {
            return Err(PackingError::GroupSplitting(s5[21]));
        }
        let missing = s5[22];
        if missing > 2 {
            return Err(PackingError::MissingManagement(missing));
        }
        let ng = be(&s5[31..35]) as usize;
        let width_ref = u32::from(s5[35]);
        let width_bits = u32::from(s5[36]);
        let len_ref = be(&s5[37..41]) as usize;
        let len_incr = usize::from(s5[41]);
        let last_len = be(&s5[42..46]) as usize;
        let len_bits = u32::from(s5[46]);
        if ng == 0 || ng > packed.max(1) || width_bits > 32 || len_bits > 32 {
            return Err(PackingError::Groups { groups: ng, width_bits, len_bits, packed });
        }
        let (order, extra) = if template == 3 { (s5[47], usize::from(s5[48])) } else { (0, 0) };
        if template == 3 && !(order == 1 || order == 2) {
            return Err(PackingError::DifferencingOrder(order));
        }
        if template == 3 && !(1..=4).contains(&extra) {
            return Err(PackingError::DifferencingOctets(extra));
        }
        let descriptors = usize::from(order + 1) * extra;
        if data.len() < descriptors {
            return Err(PackingError::DescriptorsShort);
        }
        let mut first = [0i64; 2];
        for (k, v) in first.iter_mut().enumerate().take(usize::from(order)) {
            *v = be(&data[k * extra..(k + 1) * extra]) as i64;
        }
        let minimum = if order > 0 { signed(&data[usize::from(order) * extra..descriptors]) } else { 0 };
        // Group references, widths and lengths, each padded to whole octets.
        let need = |octet: usize, n_bits: u32| octet + (ng * n_bits as usize).div_ceil(8);
        let refs_end = need(descriptors, bits);
        let widths_end = need(refs_end, width_bits);
        let lens_end = need(widths_end, len_bits);
        if lens_end > data.len() {
            return Err(PackingError::GroupDescriptorsShort { need: lens_end, have: data.len() });
        }
        let (mut r, mut w, mut l) =
            (Bits::at_octet(data, descriptors), Bits::at_octet(data, refs_end), Bits::at_octet(data, widths_end));
        let mut groups = Vec::with_capacity(ng);
        let (mut total_len, mut total_bits) = (0usize, 0usize);
        for k in 0..ng {
            let reference = r.read(bits);
            let width = width_ref + w.read(width_bits);
            let scaled = l.read(len_bits) as usize;
            let len = if k + 1 == ng { last_len } else { len_ref + scaled * len_incr };
            if width > 32 {
                return Err(PackingError::GroupWidth { group: k, width });
            }
            total_len += len;
            total_bits += len * width as usize;
            groups.push(Group { reference, width, len });
        }
        if total_len != packed {
            return Err(PackingError::GroupTotal { total: total_len, packed });
        }
        if packed < usize::from(order) {
            return Err(PackingError::DifferencingValues { packed, order });
        }
        if lens_end + total_bits.div_ceil(8) > data.len() {
            return Err(PackingError::ValuesShort { need: lens_end + total_bits.div_ceil(8), have: data.len() });
        }
        Ok(Kind::Complex { groups, values_octet: lens_end, missing, order, first, minimum })
    }

    /// Whether some points may be missing (a bitmap with gaps, or missing values inside complex
    /// packing), so that the values must be looked at before they are trusted.
    pub fn may_have_missing(&self) -> bool {
        self.packed < self.points || matches!(self.kind, Kind::Complex { missing, .. } if missing > 0)
    }

    /// The value at every grid point (missing points NaN), in the grid's order; `bytes` are the
    /// file's, as given to [`Plan::new`].
    pub fn values(&self, bytes: &[u8]) -> Vec<f32> {
        let data = &bytes[self.data.clone()];
        let packed = match &self.kind {
            Kind::Simple => {
                let s = &self.scaling;
                if s.bits == 0 {
                    // wgrib2's reading: a field of zero-width values is the reference everywhere.
                    vec![s.value(0); self.packed]
                } else {
                    let mut bits = Bits::at_octet(data, 0);
                    (0..self.packed).map(|_| s.value(i64::from(bits.read(s.bits)))).collect()
                }
            }
            Kind::Complex { groups, values_octet, missing, order, first, minimum } => {
                self.complex(data, groups, *values_octet, *missing, *order, *first, *minimum)
            }
        };
        match &self.bitmap {
            None => packed,
            Some(r) => {
                let b = &bytes[r.clone()];
                let mut it = packed.into_iter();
                (0..self.points).map(|i| if bit_set(b, i) { it.next().unwrap_or(f32::NAN) } else { f32::NAN }).collect()
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn complex(
        &self,
        data: &[u8],
        groups: &[Group],
        values_octet: usize,
        missing: u8,
        order: u8,
        first: [i64; 2],
        minimum: i64,
    ) -> Vec<f32> {
        let s = &self.scaling;
        // The integers, with missing values marked (None) when the packing says so.
        let mut ints: Vec<i64> = Vec::with_capacity(self.packed);
        let mut absent: Vec<bool> = if missing > 0 { Vec::with_capacity(self.packed) } else { Vec::new() };
        let mut bits = Bits::at_octet(data, values_octet);
        let all_ones = |w: u32| if w >= 32 { u32::MAX } else { (1u32 << w) - 1 };
        for g in groups {
            if missing == 0 {
                let base = i64::from(g.reference);
                if g.width == 0 {
                    ints.extend(std::iter::repeat_n(base, g.len));
                } else {
                    ints.extend((0..g.len).map(|_| base + i64::from(bits.read(g.width))));
                }
                continue;
            }
            // Missing values: all ones (primary) or all ones less one (secondary, management 2).
            let ref_ones = all_ones(s.bits);
            for _ in 0..g.len {
                let (x, gone) = if g.width == 0 {
                    let gone = g.reference == ref_ones || (missing == 2 && g.reference == ref_ones.wrapping_sub(1));
                    (i64::from(g.reference), gone)
                } else {
                    let v = bits.read(g.width);
                    let ones = all_ones(g.width);
                    let gone = v == ones || (missing == 2 && v == ones.wrapping_sub(1));
                    (i64::from(g.reference) + i64::from(v), gone)
                };
                ints.push(x);
                absent.push(gone);
            }
        }
        // Undo the spatial differencing over the values present (regulation 92.9.4, template 5.3).
        if order > 0 {
            let mut seen = 0usize;
            let (mut prev1, mut prev2) = (0i64, 0i64);
            for (k, x) in ints.iter_mut().enumerate() {
                if missing > 0 && absent[k] {
                    continue;
                }
                let y = match (order, seen) {
                    (_, 0) => first[0],
                    (2, 1) => first[1],
                    (1, _) => *x + minimum + prev1,
                    _ => *x + minimum + 2 * prev1 - prev2,
                };
                prev2 = prev1;
                prev1 = y;
                *x = y;
                seen += 1;
            }
        }
        ints.iter().enumerate().map(|(k, &x)| if missing > 0 && absent[k] { f32::NAN } else { s.value(x) }).collect()
    }
}

#[cfg(test)]
mod tests;
pub mod write;
