//! UTC instants: a strict RFC 3339 parser and the Julian-day arithmetic the sun models need.
//!
//! Hand-written rather than a date crate: the simulator needs only UTC instants, day of year and
//! Julian day, and a strict parser lets the error name the exact fault.

use std::fmt;

/// Julian day of the Unix epoch 1970-01-01T00:00:00Z (Meeus, *Astronomical Algorithms*, ch. 7).
const JD_UNIX_EPOCH: f64 = 2_440_587.5;
const SECONDS_PER_DAY: f64 = 86_400.0;

/// A UTC instant, stored as seconds since the Unix epoch (leap seconds ignored, as in POSIX time).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct UtcInstant {
    unix_s: f64,
}

/// Why a timestamp could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{text}` is not an RFC 3339 UTC timestamp like 2019-08-08T16:00:00Z: {reason}")]
pub struct TimeParseError {
    pub text: String,
    /// What is wrong, in words ("month must be 01 to 12").
    pub reason: &'static str,
}

/// Days from 1970-01-01 to the civil date (proleptic Gregorian), H. Hinnant's `days_from_civil`.
fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = if y >= 0 { y } else { y - 399 } / 400;
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn is_leap(year: i64) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

fn days_in_month(year: i64, month: u32) -> u32 {
    match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        _ if is_leap(year) => 29,
        _ => 28,
    }
}

impl UtcInstant {
    /// The first instant RFC 3339 can write, 0000-01-01T00:00:00Z (its year has four digits).
    pub const EARLIEST: UtcInstant = UtcInstant { unix_s: -62_167_219_200.0 };
    /// The last whole second RFC 3339 can write, 9999-12-31T23:59:59Z.
    pub const LATEST: UtcInstant = UtcInstant { unix_s: 253_402_300_799.0 };

    /// Whether the instant lies within [`UtcInstant::EARLIEST`, `UtcInstant::LATEST`].
    pub fn is_writable(self) -> bool {
        (Self::EARLIEST.unix_s..=Self::LATEST.unix_s).contains(&self.unix_s)
    }

    /// Builds an instant from calendar fields; the fields must already be in range.
    fn from_fields(year: i64, month: u32, day: u32, hour: u32, minute: u32, second: f64) -> Self {
        let days = days_from_civil(year, month, day) as f64;
        let unix_s = days * SECONDS_PER_DAY + f64::from(hour) * 3600.0 + f64::from(minute) * 60.0 + second;
        Self { unix_s }
    }

    /// The instant of a UTC calendar date and clock time (whole seconds), or `None` when a field is
    /// out of range (a GRIB2 file's reference time is read this way).
    pub fn from_calendar(year: i64, month: u32, day: u32, hour: u32, minute: u32, second: u32) -> Option<Self> {
        let ok = (1..=12).contains(&month)
            && (1..=days_in_month(year, month)).contains(&day)
            && hour < 24
            && minute < 60
            && second < 61;
        ok.then(|| Self::from_fields(year, month, day, hour, minute, f64::from(second)))
    }

    /// Parses `YYYY-MM-DDTHH:MM[:SS[.fff]](Z|±HH:MM)`; seconds may be left out (`2019-08-08T16:00Z`).
    pub fn parse(text: &str) -> Result<Self, TimeParseError> {
        let fail = |reason: &'static str| TimeParseError { text: text.to_string(), reason };
        let s = text.trim();
        let (date, rest) = s.split_once(['T', 't', ' ']).ok_or_else(|| fail("no `T` between date and time"))?;
        let mut dparts = date.split('-');
        let year: i64 = parse_num(dparts.next(), 4).ok_or_else(|| fail("year must be 4 digits"))?;
        let month: u32 = parse_num(dparts.next(), 2).ok_or_else(|| fail("month must be 2 digits"))?;
        let day: u32 = parse_num(dparts.next(), 2).ok_or_else(|| fail("day must be 2 digits"))?;
        if dparts.next().is_some() {
            return Err(fail("too many `-` in the date"));
        }
        if !(1..=12).contains(&month) {
            return Err(fail("month must be 01 to 12"));
        }
        if day < 1 || day > days_in_month(year, month) {
            return Err(fail("day is not in that month"));
        }
        // Split off the zone designator.
        let (clock, offset_s) = if let Some(c) = rest.strip_suffix(['Z', 'z']) {
            (c, 0.0)
        } else if let Some(pos) = rest.rfind(['+', '-']) {
            let (c, zone) = rest.split_at(pos);
            let sign = if zone.starts_with('-') { -1.0 } else { 1.0 };
            let (zh, zm) = zone[1..].split_once(':').ok_or_else(|| fail("zone offset must be ±HH:MM"))?;
            let zh: u32 = parse_num(Some(zh), 2).ok_or_else(|| fail("zone hours must be 2 digits"))?;
            let zm: u32 = parse_num(Some(zm), 2).ok_or_else(|| fail("zone minutes must be 2 digits"))?;
            if zh > 23 || zm > 59 {
                return Err(fail("zone offset out of range"));
            }
            (c, sign * f64::from(zh * 3600 + zm * 60))
        } else {
            return Err(fail("missing zone: end with `Z` (UTC) or ±HH:MM"));
        };
        let mut cparts = clock.split(':');
        let hour: u32 = parse_num(cparts.next(), 2).ok_or_else(|| fail("hour must be 2 digits"))?;
        let minute: u32 = parse_num(cparts.next(), 2).ok_or_else(|| fail("minute must be 2 digits"))?;
        let second: f64 = match cparts.next() {
            None => 0.0,
            Some(sec) => {
                let whole = sec.split('.').next().unwrap_or("");
                if whole.len() != 2 || !sec.chars().all(|c| c.is_ascii_digit() || c == '.') {
                    return Err(fail("seconds must be SS or SS.fff"));
                }
                sec.parse().map_err(|_| fail("seconds are not a number"))?
            }
        };
        if cparts.next().is_some() {
            return Err(fail("too many `:` in the time"));
        }
        if hour > 23 || minute > 59 || !(0.0..61.0).contains(&second) {
            return Err(fail("time of day out of range"));
        }
        let local = Self::from_fields(year, month, day, hour, minute, second);
        Ok(Self { unix_s: local.unix_s - offset_s })
    }

    /// The instant `unix_s` seconds after 1970-01-01T00:00:00Z.
    pub fn from_unix_seconds(unix_s: f64) -> Self {
        Self { unix_s }
    }

    /// Seconds since 1970-01-01T00:00:00Z.
    pub fn unix_seconds(self) -> f64 {
        self.unix_s
    }

    /// The instant `seconds` later.
    pub fn plus_seconds(self, seconds: f64) -> Self {
        Self { unix_s: self.unix_s + seconds }
    }

    /// Julian day (UT).
    pub fn julian_day(self) -> f64 {
        self.unix_s / SECONDS_PER_DAY + JD_UNIX_EPOCH
    }

    /// Calendar year, month, day and seconds into the UTC day.
    pub fn civil(self) -> (i64, u32, u32, f64) {
        let days = (self.unix_s / SECONDS_PER_DAY).floor();
        let sod = self.unix_s - days * SECONDS_PER_DAY;
        let (year, month, day) = civil_from_days(days as i64);
        (year, month, day, sod)
    }

    /// ISO 8601 / RFC 3339 text with `decimals` (0 to 6) decimals of the second, e.g.
    /// `2026-12-13T06:00:12Z` or, with 1, `2026-12-13T06:00:12.4Z`. The instant is rounded to that
    /// resolution first, so a time a hair before midnight prints as the next day's `00:00:00Z`, never
    /// as `…:60Z`.
    pub fn format(self, decimals: usize) -> String {
        let decimals = decimals.min(6);
        let scale = 10i64.pow(decimals as u32);
        let ticks = (self.unix_s * scale as f64).round() as i64;
        let per_day = 86_400 * scale;
        let (days, tod) = (ticks.div_euclid(per_day), ticks.rem_euclid(per_day));
        let (y, m, d) = civil_from_days(days);
        let (whole, frac) = (tod / scale, tod % scale);
        let (h, mi, s) = (whole / 3600, whole / 60 % 60, whole % 60);
        if decimals == 0 {
            format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s:02}Z")
        } else {
            format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{frac:0decimals$}Z")
        }
    }

    /// RFC 3339 text that [`UtcInstant::parse`] reads back as exactly this instant (the same `f64`):
    /// whole seconds when the instant is one (`2019-08-08T16:00:00Z`), else the fewest decimals of
    /// the second (at most 9) that round-trip, e.g. `2019-08-08T16:07:12.3374219Z` for a launch
    /// delayed by a Monte Carlo run. Written into files that must replay a flight exactly.
    pub fn to_rfc3339_exact(self) -> String {
        let whole = self.unix_s.floor();
        // Exact: `whole` and `unix_s` share the binade's spacing or `whole` has a finer one.
        let frac = self.unix_s - whole;
        let (days, tod) = ((whole as i64).div_euclid(86_400), (whole as i64).rem_euclid(86_400));
        let (y, m, d) = civil_from_days(days);
        let (h, mi, s) = (tod / 3600, tod / 60 % 60, tod % 60);
        let stamp = |decimals: usize| {
            if decimals == 0 {
                return format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s:02}Z");
            }
            // `frac` in [0, 1) printed with `decimals` digits, correctly rounded; a carry into the
            // next second cannot round-trip at this precision and is skipped by the caller's check.
            let digits = format!("{frac:.decimals$}");
            match digits.strip_prefix("0.") {
                Some(tail) => format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{tail}Z"),
                None => String::new(),
            }
        };
        (0..=9)
            .map(stamp)
            .find(|t| UtcInstant::parse(t).is_ok_and(|p| p.unix_s == self.unix_s))
            .unwrap_or_else(|| self.format(6))
    }

    /// Continuous day of the year: 1.0 at 00:00 UTC on 1 January, 1.5 at its noon.
    pub fn day_of_year(self) -> f64 {
        let (year, _, _, _) = self.civil();
        let jan1 = days_from_civil(year, 1, 1) as f64 * SECONDS_PER_DAY;
        1.0 + (self.unix_s - jan1) / SECONDS_PER_DAY
    }

    /// Hours since 00:00 UTC of the instant's day.
    pub fn utc_hours(self) -> f64 {
        self.civil().3 / 3600.0
    }
}

impl fmt::Display for UtcInstant {
    /// Whole seconds, rounded (see [`UtcInstant::format`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.format(0))
    }
}

/// Calendar date of a day count since 1970-01-01 (inverse of `days_from_civil`, H. Hinnant's
/// `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = if z >= 0 { z } else { z - 146_096 } / 146_097;
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(month <= 2), month, day)
}

fn parse_num<T: std::str::FromStr>(part: Option<&str>, digits: usize) -> Option<T> {
    let p = part?;
    if p.len() != digits || !p.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    p.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn j2000_epoch_is_published_julian_day() {
        // J2000.0 = JD 2451545.0 at 2000-01-01T12:00:00 (Meeus, Astronomical Algorithms, ch. 7).
        let t = UtcInstant::parse("2000-01-01T12:00:00Z").unwrap();
        assert!((t.julian_day() - 2_451_545.0).abs() < 1e-9);
    }

    #[test]
    fn nrel_spa_example_julian_day() {
        // NREL/TP-560-34302 Table A4.1: 2003-10-17 12:30:30 local (UTC-7) has JD 2452930.312847.
        let t = UtcInstant::parse("2003-10-17T12:30:30-07:00").unwrap();
        assert!((t.julian_day() - 2_452_930.312_847).abs() < 1e-6);
    }

    #[test]
    fn round_trips_and_day_of_year() {
        let t = UtcInstant::parse("2019-08-08T16:00Z").unwrap();
        assert_eq!(t.to_string(), "2019-08-08T16:00:00Z");
        // 8 August is day 220 of 2019 (31+28+31+30+31+30+31+8).
        assert!((t.day_of_year() - (220.0 + 16.0 / 24.0)).abs() < 1e-9);
        assert!((t.utc_hours() - 16.0).abs() < 1e-9);
    }

    #[test]
    fn exact_text_reads_back_as_the_same_instant() {
        // Whole seconds print as before; a launch delayed by an arbitrary fraction of a second (as a
        // Monte Carlo run's) reads back bit for bit, across the years a flight may be planned in.
        let t = UtcInstant::parse("2019-08-08T16:00:00Z").unwrap();
        assert_eq!(t.to_rfc3339_exact(), "2019-08-08T16:00:00Z");
        let mut delay: f64 = 0.1234567891234;
        for base in ["1975-03-01T00:00:00Z", "2019-08-08T16:00:00Z", "2026-12-31T23:59:59Z", "2099-06-15T12:00:00Z"] {
            for _ in 0..50 {
                delay = (delay * 7919.0 + 0.618_033_988_7).fract() * 1800.0;
                let t = UtcInstant::parse(base).unwrap().plus_seconds(delay);
                let text = t.to_rfc3339_exact();
                assert_eq!(UtcInstant::parse(&text).unwrap().unix_seconds(), t.unix_seconds(), "{text}");
            }
        }
    }

    #[test]
    fn rejects_bad_timestamps() {
        for bad in [
            "2019-08-08",
            "2019-13-01T00:00Z",
            "2019-02-29T00:00Z",
            "2019-08-08T24:00Z",
            "2019-08-08T16:00",
            "yesterday",
            "2019-8-8T16:00Z",
        ] {
            assert!(UtcInstant::parse(bad).is_err(), "{bad} should be rejected");
        }
        assert!(UtcInstant::parse("2020-02-29T00:00Z").is_ok());
    }

    #[test]
    fn rounding_up_carries_into_the_minute_and_the_day() {
        // 59.6 s past 23:59 on 31 December rounds to the next year's midnight (hand count: the
        // carry goes second → minute → hour → day → month → year), never to `23:59:60Z`.
        let t = UtcInstant::parse("2026-12-31T23:59:59.6Z").unwrap();
        assert_eq!(t.to_string(), "2027-01-01T00:00:00Z");
        let t = UtcInstant::parse("2026-12-13T06:00:59.5Z").unwrap();
        assert_eq!(t.to_string(), "2026-12-13T06:01:00Z");
        // Finer resolution keeps the tenths; 12.44 s rounds to 12.4 s.
        let t = UtcInstant::parse("2026-12-13T06:00:12.44Z").unwrap();
        assert_eq!(t.format(1), "2026-12-13T06:00:12.4Z");
        assert_eq!(t.format(0), "2026-12-13T06:00:12Z");
        // Before 1970 (negative Unix time): 1969-12-31T23:59:59Z is −1 s.
        assert_eq!(UtcInstant::from_unix_seconds(-1.0).to_string(), "1969-12-31T23:59:59Z");
    }
}
