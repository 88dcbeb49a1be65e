//! Lists and ranges given on the command line, read by one parser so that every option that takes a
//! list accepts the same forms and refuses the same mistakes:
//!
//! - numbers: a list `a,b,c` or a range `from:to:step` (`to` included when a whole number of steps
//!   reaches it), e.g. `--masses 626,676,726`, `--drop-altitudes 6000:12000:1000`, `weather fetch
//!   --hours 0:24:3`;
//! - launch times: a list `T1,T2,…` of RFC 3339 times or a range `START:END:STEP` with a step in
//!   d/h/m/s (`30m`, `1h`, `1h30m`, `1d`);
//! - durations (a range's step).
//!
//! A list that mixes `,` and `:`, a range without its step, a value outside its allowed range or a
//! range longer than its cap is an error ([`ListError`]) that names the option, the value, what is
//! wrong and the accepted forms. A range's length is counted before anything is allocated, and so is
//! a table's number of cases ([`check_cases`]).

use crate::environment::time::UtcInstant;
use std::fmt;

/// The default cap on the values of one list and on the cases of one table (a typo in a range step
/// should not start hours of work); `--max-cases` raises it.
pub const DEFAULT_MAX_CASES: usize = 500;

/// The highest cap `--max-cases` may set.
pub const MAX_CASES_LIMIT: usize = 1_000_000;

/// Which kind of list an option takes (for the accepted forms an error shows).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ListKind {
    Numbers,
    Times,
}

impl ListKind {
    /// The accepted forms, with examples.
    pub fn forms(self) -> &'static str {
        match self {
            ListKind::Numbers => {
                "a list a,b,c (e.g. 626,676,726) or a range from:to:step with `to` included (e.g. 600:700:50)"
            }
            ListKind::Times => {
                "a list T1,T2,… of RFC 3339 times (e.g. 2019-08-08T16:00Z,2019-08-08T22:00Z) or a range START:END:STEP with END included (e.g. 2026-12-13T00:00Z:2026-12-14T00:00Z:3h; steps like 30m, 1h, 1h30m, 1d)"
            }
        }
    }
}

/// A list or range that could not be read: the option, its value as given, what is wrong, and (in
/// the message) the accepted forms.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{option} = `{value}`: {problem}; accepted: {}", kind.forms())]
pub struct ListError {
    pub option: String,
    pub value: String,
    pub kind: ListKind,
    pub problem: ListProblem,
}

/// What is wrong with a list or a range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ListProblem {
    #[error("the list is empty")]
    Empty,
    #[error("an item is empty (two commas in a row, or a comma at an end)")]
    EmptyItem,
    #[error("it mixes a list (`,`) and a range (`:`); give one or the other")]
    Mixed,
    #[error("a range has three parts from:to:step, this one has {parts}")]
    RangeParts { parts: usize },
    #[error("`{item}` is not a number")]
    NotANumber { item: String },
    #[error("{value} is not a whole number")]
    NotWhole { value: f64 },
    #[error("{value} is outside the allowed {allowed}")]
    OutOfRange { value: f64, allowed: Allowed },
    #[error("the step must be longer than 0")]
    StepNotPositive,
    #[error("the end {to} is before the start {from}")]
    Reversed { from: String, to: String },
    #[error("{count:.0} values, more than the {max} allowed: use a longer step or a shorter range{}", raise_hint(*.raise_with))]
    TooMany { count: f64, max: usize, raise_with: Option<&'static str> },
    #[error("values must be strictly increasing ({value} after {previous})")]
    NotIncreasing { previous: f64, value: f64 },
    #[error("`{item}` is not a time: {reason}")]
    BadTime { item: String, reason: &'static str },
    #[error("START and END must be RFC 3339 times")]
    NotATimeRange,
    #[error("END ({end}) is before START ({start})")]
    EndBeforeStart { start: UtcInstant, end: UtcInstant },
    #[error("the range {start} to {end} has no step: add one, START:END:STEP (e.g. …:3h)")]
    MissingStep { start: UtcInstant, end: UtcInstant },
    #[error("step `{step}`: {problem}")]
    BadStep { step: String, problem: DurationError },
}

fn raise_hint(flag: Option<&'static str>) -> String {
    flag.map_or(String::new(), |f| format!(", or raise the cap with {f} (at most {MAX_CASES_LIMIT})"))
}

/// The values an option allows: `[min, max]` (either end may be infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allowed {
    pub min: f64,
    pub max: f64,
}

impl fmt::Display for Allowed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.min.is_finite(), self.max.is_finite()) {
            (true, true) => write!(f, "range [{}, {}]", self.min, self.max),
            (true, false) => write!(f, "range (values ≥ {})", self.min),
            (false, true) => write!(f, "range (values ≤ {})", self.max),
            (false, false) => write!(f, "range (finite values)"),
        }
    }
}

/// What a number list may hold: the option it belongs to (named in errors), the allowed values,
/// whether they must be whole or strictly increasing, and the most values it may have.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumberRule {
    pub option: &'static str,
    pub allowed: Allowed,
    pub whole: bool,
    pub increasing: bool,
    pub max_count: usize,
    /// The flag that raises `max_count`, named when a list is too long.
    pub raise_with: Option<&'static str>,
}

impl NumberRule {
    /// Finite values of any size, at most `max_count` of them, in any order.
    pub fn new(option: &'static str, max_count: usize) -> Self {
        Self {
            option,
            allowed: Allowed { min: f64::NEG_INFINITY, max: f64::INFINITY },
            whole: false,
            increasing: false,
            max_count,
            raise_with: None,
        }
    }

    /// Values in `[min, max]`.
    pub fn within(self, min: f64, max: f64) -> Self {
        Self { allowed: Allowed { min, max }, ..self }
    }

    /// Whole numbers only.
    pub fn whole(self) -> Self {
        Self { whole: true, ..self }
    }

    /// Strictly increasing values only.
    pub fn increasing(self) -> Self {
        Self { increasing: true, ..self }
    }

    /// Names the flag that raises the cap.
    pub fn raised_with(self, flag: &'static str) -> Self {
        Self { raise_with: Some(flag), ..self }
    }

    /// Reads `a,b,c` or `from:to:step`.
    pub fn parse(&self, text: &str) -> Result<Vec<f64>, ListError> {
        let fail = |problem| ListError {
            option: self.option.to_string(),
            value: text.to_string(),
            kind: ListKind::Numbers,
            problem,
        };
        let t = text.trim();
        if t.is_empty() {
            return Err(fail(ListProblem::Empty));
        }
        if t.contains(',') && t.contains(':') {
            return Err(fail(ListProblem::Mixed));
        }
        let number = |item: &str| -> Result<f64, ListError> {
            let item = item.trim();
            if item.is_empty() {
                return Err(fail(ListProblem::EmptyItem));
            }
            let v: f64 = item.parse().map_err(|_| fail(ListProblem::NotANumber { item: item.to_string() }))?;
            if !v.is_finite() {
                return Err(fail(ListProblem::NotANumber { item: item.to_string() }));
            }
            self.check_value(v).map_err(fail)?;
            Ok(v)
        };
        let values: Vec<f64> = if t.contains(':') {
            let parts: Vec<&str> = t.split(':').collect();
            let [from, to, step] = parts[..] else { return Err(fail(ListProblem::RangeParts { parts: parts.len() })) };
            let (from, to) = (number(from)?, number(to)?);
            let step = step.trim();
            let step: f64 = step
                .parse()
                .ok()
                .filter(|s: &f64| s.is_finite())
                .ok_or_else(|| fail(ListProblem::NotANumber { item: step.to_string() }))?;
            if step <= 0.0 {
                return Err(fail(ListProblem::StepNotPositive));
            }
            if self.whole && step.fract() != 0.0 {
                return Err(fail(ListProblem::NotWhole { value: step }));
            }
            if to < from {
                return Err(fail(ListProblem::Reversed { from: from.to_string(), to: to.to_string() }));
            }
            // Counted before anything is allocated (a step of 1e-8 would ask for gigabytes).
            let count = range_count(to - from, step);
            self.check_count(count).map_err(fail)?;
            (0..count as usize).map(|k| from + k as f64 * step).collect()
        } else {
            // Bounded by the text's length; the count is checked before the values are read.
            let items: Vec<&str> = t.split(',').collect();
            self.check_count(items.len() as f64).map_err(fail)?;
            items.into_iter().map(number).collect::<Result<_, _>>()?
        };
        if self.increasing {
            if let Some(w) = values.windows(2).find(|w| w[1] <= w[0]) {
                return Err(fail(ListProblem::NotIncreasing { previous: w[0], value: w[1] }));
            }
        }
        Ok(values)
    }

    fn check_value(&self, v: f64) -> Result<(), ListProblem> {
        if !(self.allowed.min..=self.allowed.max).contains(&v) {
            return Err(ListProblem::OutOfRange { value: v, allowed: self.allowed });
        }
        if self.whole && v.fract() != 0.0 {
            return Err(ListProblem::NotWhole { value: v });
        }
        Ok(())
    }

    fn check_count(&self, count: f64) -> Result<(), ListProblem> {
        if count <= self.max_count as f64 {
            Ok(())
        } else {
            Err(ListProblem::TooMany { count, max: self.max_count, raise_with: self.raise_with })
        }
    }
}

/// Reads forecast hours (`weather fetch --hours`): `START:END:STEP` or `0,3,6`, whole, strictly
/// increasing, each in `[0, max_hour]`.
pub fn forecast_hours(text: &str, max_hour: u32) -> Result<Vec<u32>, ListError> {
    let rule = NumberRule::new("--hours", max_hour as usize + 1).within(0.0, f64::from(max_hour)).whole().increasing();
    Ok(rule.parse(text)?.into_iter().map(|h| h as u32).collect())
}

/// The number of values of a range from `from` to `from + span` (span ≥ 0) by `step` (> 0), `to`
/// included when the steps reach it (to 1e-9 of a step), as a float so that no count overflows.
fn range_count(span: f64, step: f64) -> f64 {
    (span / step + 1e-9).floor() + 1.0
}

/// Reads launch times: a list `T1,T2,…` or a range `START:END:STEP` (END included when a whole
/// number of steps reaches it), at most `max_count` of them; `option` names the option in errors,
/// `raise_with` the flag that raises the cap.
pub fn times(
    text: &str,
    option: &str,
    max_count: usize,
    raise_with: Option<&'static str>,
) -> Result<Vec<UtcInstant>, ListError> {
    let fail =
        |problem| ListError { option: option.to_string(), value: text.to_string(), kind: ListKind::Times, problem };
    let too_many = |count: f64| {
        (count > max_count as f64).then(|| fail(ListProblem::TooMany { count, max: max_count, raise_with }))
    };
    let t = text.trim();
    if t.is_empty() {
        return Err(fail(ListProblem::Empty));
    }
    if t.contains(',') {
        let items: Vec<&str> = t.split(',').map(str::trim).collect();
        if let Some(e) = too_many(items.len() as f64) {
            return Err(e);
        }
        return items
            .into_iter()
            .map(|item| {
                if item.is_empty() {
                    return Err(fail(ListProblem::EmptyItem));
                }
                UtcInstant::parse(item).map_err(|e| {
                    if time_range_parts(item).is_some() {
                        fail(ListProblem::Mixed)
                    } else {
                        fail(ListProblem::BadTime { item: item.to_string(), reason: e.reason })
                    }
                })
            })
            .collect();
    }
    let single = match UtcInstant::parse(t) {
        Ok(one) => return Ok(vec![one]),
        Err(e) => e,
    };
    let Some((start, end, step)) = time_range_parts(t) else {
        // Two dates (two `T`s) look like a range whose ends do not read; one is a bad time.
        return Err(if t.matches(['T', 't']).count() >= 2 {
            fail(ListProblem::NotATimeRange)
        } else {
            fail(ListProblem::BadTime { item: t.to_string(), reason: single.reason })
        });
    };
    let Some(step) = step else { return Err(fail(ListProblem::MissingStep { start, end })) };
    let step_s = duration_s(step).map_err(|problem| fail(ListProblem::BadStep { step: step.to_string(), problem }))?;
    if step_s <= 0.0 {
        return Err(fail(ListProblem::StepNotPositive));
    }
    let span_s = end.unix_seconds() - start.unix_seconds();
    if span_s < 0.0 {
        return Err(fail(ListProblem::EndBeforeStart { start, end }));
    }
    let count = range_count(span_s, step_s);
    if let Some(e) = too_many(count) {
        return Err(e);
    }
    Ok((0..count as usize).map(|k| start.plus_seconds(k as f64 * step_s)).collect())
}

/// `START:END[:STEP]` split at the `:`s where both sides are timestamps (a time holds `:`s of its
/// own): the first START that reads, then END, then the step if one follows.
fn time_range_parts(text: &str) -> Option<(UtcInstant, UtcInstant, Option<&str>)> {
    let colons = |s: &str| s.match_indices(':').map(|(i, _)| i).collect::<Vec<_>>();
    for i in colons(text) {
        let Ok(start) = UtcInstant::parse(&text[..i]) else { continue };
        let rest = &text[i + 1..];
        if let Ok(end) = UtcInstant::parse(rest) {
            return Some((start, end, None));
        }
        for j in colons(rest) {
            if let Ok(end) = UtcInstant::parse(&rest[..j]) {
                return Some((start, end, Some(rest[j + 1..].trim())));
            }
        }
    }
    None
}

/// Why a duration could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DurationError {
    #[error("empty duration; write e.g. 3h, 30m, 1h30m")]
    Empty,
    #[error("`{0}` is not a unit; use d, h, m, s (e.g. 1h30m)")]
    UnknownUnit(char),
    #[error("a number must come before `{0}` (e.g. 1h30m)")]
    NoNumber(char),
    #[error("units must come in the order d, h, m, s, each once (e.g. 1h30m)")]
    Order,
    #[error("`{0}` is not a whole number")]
    NotWhole(String),
    #[error("`{0}` has no unit; write e.g. {0}m or {0}h")]
    NoUnit(String),
}

/// Reads a duration written as whole numbers with units `d`, `h`, `m`, `s` in that order, each at
/// most once, e.g. `3h`, `30m`, `90m`, `1h30m`, `45s`, `1d`; returns seconds.
pub fn duration_s(text: &str) -> Result<f64, DurationError> {
    const UNITS: [(char, f64); 4] = [('d', 86_400.0), ('h', 3600.0), ('m', 60.0), ('s', 1.0)];
    let t = text.trim();
    if t.is_empty() {
        return Err(DurationError::Empty);
    }
    let (mut total, mut digits, mut next_unit) = (0.0, String::new(), 0);
    for c in t.chars() {
        if c.is_ascii_digit() {
            digits.push(c);
            continue;
        }
        let Some(k) = UNITS.iter().position(|(u, _)| *u == c.to_ascii_lowercase()) else {
            return Err(DurationError::UnknownUnit(c));
        };
        if digits.is_empty() {
            return Err(DurationError::NoNumber(c));
        }
        if k < next_unit {
            return Err(DurationError::Order);
        }
        let n: f64 = digits.parse().map_err(|_| DurationError::NotWhole(digits.clone()))?;
        total += n * UNITS[k].1;
        digits.clear();
        next_unit = k + 1;
    }
    if !digits.is_empty() {
        return Err(DurationError::NoUnit(digits));
    }
    Ok(total)
}

/// A table that would hold more cases than its cap: the product of its lists, with each list's
/// option and length.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the table would have {cases} cases ({}), more than the {max} allowed: use fewer values or a longer step, or raise the cap with {raise_with} (at most {MAX_CASES_LIMIT})", detail(lists))]
pub struct TooManyCases {
    pub cases: u128,
    pub lists: Vec<(String, usize)>,
    pub max: usize,
    pub raise_with: &'static str,
}

fn detail(lists: &[(String, usize)]) -> String {
    lists.iter().map(|(option, n)| format!("{n} {option}")).collect::<Vec<_>>().join(" × ")
}

/// Checks that a table of every combination of `lists` (each an option and its number of values)
/// holds at most `max` cases; returns the number of cases.
pub fn check_cases(lists: &[(&str, usize)], max: usize, raise_with: &'static str) -> Result<usize, TooManyCases> {
    let cases: u128 = lists.iter().map(|(_, n)| *n as u128).product();
    if cases <= max as u128 {
        Ok(cases as usize)
    } else {
        Err(TooManyCases { cases, lists: lists.iter().map(|(o, n)| (o.to_string(), *n)).collect(), max, raise_with })
    }
}

#[cfg(test)]
mod tests;
