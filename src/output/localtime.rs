//! Local time at the launch site, shown beside UTC (UTC stays the machine-readable time).
//!
//! The zone is looked up in the time-zone boundaries tzf-rs embeds (timezone-boundary-builder's
//! polygons, "lite" build, ODbL 1.0: THIRD-PARTY.md), its rules and abbreviations come from the IANA
//! tz database as chrono-tz compiles it. Where no zone covers a point (the open sea, in that data's
//! land-only build) the nautical zone of its longitude is used (`Etc/GMT±N`, 15° wide, centred on
//! multiples of 15°), and the text says so.

use crate::environment::time::UtcInstant;
use chrono::{Offset, TimeZone};
use serde::Serialize;
use std::sync::OnceLock;

/// The time zone of a place.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalZone {
    /// IANA name, e.g. `Asia/Shanghai`, or `Etc/GMT-7` (the nautical zone of a point at sea).
    pub name: String,
    /// Found in the boundary data (false: the nautical zone of the longitude).
    pub from_boundaries: bool,
    #[serde(skip)]
    tz: chrono_tz::Tz,
}

fn finder() -> &'static tzf_rs::EmbeddedFinder {
    static FINDER: OnceLock<tzf_rs::EmbeddedFinder> = OnceLock::new();
    FINDER.get_or_init(tzf_rs::EmbeddedFinder::new)
}

/// The version of the embedded boundary data (e.g. `2026a`).
pub fn boundary_data_version() -> String {
    finder().data_version().to_string()
}

impl LocalZone {
    /// The zone at (lat°, lon°). Non-finite coordinates get UTC.
    pub fn at(lat_deg: f64, lon_deg: f64) -> Self {
        if !(lat_deg.is_finite() && lon_deg.is_finite()) {
            return Self { name: "Etc/UTC".into(), from_boundaries: false, tz: chrono_tz::Tz::Etc__UTC };
        }
        let lon = crate::environment::earth::lon_difference_deg(lon_deg, 0.0);
        let found = finder().get_tz_name(lon, lat_deg.clamp(-90.0, 90.0));
        if let Ok(tz) = found.parse::<chrono_tz::Tz>() {
            return Self { name: found.to_string(), from_boundaries: true, tz };
        }
        // Nautical zone: offset round(lon / 15) hours; POSIX-style names invert the sign
        // (Etc/GMT-7 is UTC+7).
        let hours = (lon / 15.0).round() as i32;
        let name = match hours {
            0 => "Etc/GMT".to_string(),
            h if h > 0 => format!("Etc/GMT-{h}"),
            h => format!("Etc/GMT+{}", -h),
        };
        let tz = name.parse::<chrono_tz::Tz>().unwrap_or(chrono_tz::Tz::Etc__UTC);
        Self { name, from_boundaries: false, tz }
    }

    /// Offset from UTC at `t`, seconds (east positive).
    pub fn offset_s(&self, t: UtcInstant) -> i32 {
        self.local(t).offset().fix().local_minus_utc()
    }

    fn local(&self, t: UtcInstant) -> chrono::DateTime<chrono_tz::Tz> {
        let s = t.unix_seconds().round();
        let utc = chrono::Utc.timestamp_opt(s as i64, 0).single().unwrap_or_default();
        utc.with_timezone(&self.tz)
    }

    /// `t` in local time: `2019-08-09 00:00 CST (UTC+08:00)`.
    pub fn format(&self, t: UtcInstant) -> String {
        let l = self.local(t);
        format!("{} {} (UTC{})", l.format("%Y-%m-%d %H:%M"), abbreviation(&l), offset_text(self.offset_s(t)))
    }

    /// `t` in local time, time of day only: `00:00 CST`, with `+1d`/`-1d` when the local date
    /// differs from the UTC date.
    pub fn format_short(&self, t: UtcInstant) -> String {
        let l = self.local(t);
        let (y, m, d, _) = t.civil();
        use chrono::Datelike;
        let utc_days = i64::from(d) + 31 * i64::from(m) + 372 * y;
        let local_days = i64::from(l.day()) + 31 * i64::from(l.month()) + 372 * i64::from(l.year());
        let shift = match local_days.cmp(&utc_days) {
            std::cmp::Ordering::Greater => " (+1d)",
            std::cmp::Ordering::Less => " (−1d)",
            std::cmp::Ordering::Equal => "",
        };
        format!("{} {}{shift}", l.format("%H:%M"), abbreviation(&l))
    }

    /// An RFC 3339 UTC text in local time (the text itself when it does not parse).
    pub fn format_text(&self, utc: &str) -> String {
        UtcInstant::parse(utc).map_or_else(|_| utc.to_string(), |t| self.format(t))
    }

    /// The zone in words: `Asia/Shanghai` or `Etc/GMT-7 (nautical zone: no land zone here)`.
    pub fn describe(&self) -> String {
        if self.from_boundaries {
            self.name.clone()
        } else {
            format!("{} (nautical zone of the longitude: no zone boundary covers the point)", self.name)
        }
    }
}

/// The zone's abbreviation at that moment (`CST`, `MDT`), or the offset when the tz database has
/// none (`+08`).
fn abbreviation(l: &chrono::DateTime<chrono_tz::Tz>) -> String {
    l.format("%Z").to_string()
}

/// `+08:00`, `-06:00`, `+05:45`.
pub fn offset_text(offset_s: i32) -> String {
    let sign = if offset_s < 0 { '-' } else { '+' };
    let m = offset_s.unsigned_abs() / 60;
    format!("{sign}{:02}:{:02}", m / 60, m % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(s: &str) -> UtcInstant {
        UtcInstant::parse(s).unwrap()
    }

    #[test]
    fn zones_and_offsets_of_known_places() {
        // The paper's launch (39 N 105 E, Inner Mongolia/Ningxia): China keeps one zone, UTC+8 all
        // year (no DST since 1991): the paper's 16:00Z launch is local midnight.
        let z = LocalZone::at(39.0, 105.0);
        assert_eq!(z.name, "Asia/Shanghai");
        assert_eq!(z.offset_s(t("2019-08-08T16:00:00Z")), 8 * 3600);
        assert_eq!(z.format(t("2019-08-08T16:00:00Z")), "2019-08-09 00:00 CST (UTC+08:00)");
        assert_eq!(z.format_short(t("2019-08-08T16:00:00Z")), "00:00 CST (+1d)");
        // Esrange (Kiruna, 67.9 N 21.1 E, the BEXUS launch site): CEST in summer, CET in winter.
        let k = LocalZone::at(67.89, 21.1);
        assert_eq!(k.name, "Europe/Stockholm");
        assert_eq!(k.offset_s(t("2023-09-20T06:00:00Z")), 2 * 3600);
        assert_eq!(k.offset_s(t("2023-01-20T06:00:00Z")), 3600);
        // Boise, Idaho (43.6 N 116.2 W): Mountain time, MDT (UTC-6) in August.
        let b = LocalZone::at(43.6, -116.2);
        assert_eq!(b.name, "America/Boise");
        assert_eq!(b.format(t("2019-08-08T16:00:00Z")), "2019-08-08 10:00 MDT (UTC-06:00)");
        // Kathmandu: UTC+05:45.
        assert_eq!(LocalZone::at(27.7, 85.3).offset_s(t("2020-01-01T00:00:00Z")), 5 * 3600 + 45 * 60);
    }

    #[test]
    fn at_sea_the_nautical_zone_of_the_longitude() {
        // Mid-Pacific, 0 N 150 W: UTC-10 either way (boundary data with ocean zones, or the nautical rule).
        let z = LocalZone::at(0.0, -150.0);
        assert_eq!(z.offset_s(t("2020-01-01T00:00:00Z")), -10 * 3600, "{z:?}");
        // Longitudes beyond ±180 wrap.
        assert_eq!(LocalZone::at(39.0, 105.0 + 360.0).name, "Asia/Shanghai");
        assert_eq!(offset_text(-(3 * 3600 + 30 * 60)), "-03:30");
    }
}
