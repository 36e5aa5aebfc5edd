//! Turning a mapped CSV's time column into seconds from the first row.

use super::mapping::TimeForm;
use crate::formats::timefmt::iso_utc;
use jiff::Timestamp;
use jiff::civil::DateTime;
use jiff::tz::Offset;

/// Parses one time value per row; remembers the first as the origin.
#[derive(Debug, Clone)]
pub(super) struct TimeParser {
    form: TimeForm,
    rate_hz: Option<f64>,
    origin: Option<f64>,
    origin_ns: Option<i128>,
    /// Absolute start time, for forms that carry one (set by the first row).
    pub start_time: Option<String>,
}

fn number(field: &[u8]) -> Result<f64, String> {
    let t = field.trim_ascii();
    if t.is_empty() {
        return Err("empty time value".into());
    }
    match fast_float2::parse::<f64, _>(t) {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("time value {:?} is not a number", crate::formats::shown(t))),
    }
}

/// Nanoseconds since the Unix epoch of an ISO-8601 text; a text without offset is read as a
/// civil time (differences then ignore DST changes, which a recording crossing one would show
/// as a one-hour jump — reported by the monotonicity check).
fn iso_ns(text: &str) -> Result<i128, String> {
    let has_offset = text.ends_with('Z')
        || text.ends_with('z')
        || text
            .rfind(['+', '-'])
            .is_some_and(|p| p > 10 && text[..p].contains(['T', 't', ' ']));
    if has_offset {
        text.parse::<Timestamp>().map(|t| t.as_nanosecond()).map_err(|e| {
            format!(
                "time value {:?} is not ISO-8601: {e}",
                crate::formats::shown(text.as_bytes())
            )
        })
    } else {
        let dt: DateTime = text.parse().map_err(|e| {
            format!(
                "time value {:?} is not ISO-8601: {e}",
                crate::formats::shown(text.as_bytes())
            )
        })?;
        Offset::UTC.to_timestamp(dt).map(|t| t.as_nanosecond()).map_err(|e| {
            format!(
                "time value {:?} is out of range: {e}",
                crate::formats::shown(text.as_bytes())
            )
        })
    }
}

impl TimeParser {
    pub fn new(form: TimeForm, rate_hz: Option<f64>) -> Self {
        TimeParser {
            form,
            rate_hz,
            origin: None,
            origin_ns: None,
            start_time: None,
        }
    }

    /// Seconds from the first row. `row` is the 0-based data row (used without a column).
    pub fn parse(&mut self, field: Option<&[u8]>, row: u64) -> Result<f64, String> {
        let rate = self.rate_hz.unwrap_or(1.0);
        let Some(field) = field else {
            return Ok(row as f64 / rate);
        };
        if self.form == TimeForm::Iso8601 {
            let text =
                std::str::from_utf8(field.trim_ascii()).map_err(|_| "time value is not UTF-8 text".to_string())?;
            let ns = iso_ns(text)?;
            let origin = *self.origin_ns.get_or_insert_with(|| {
                self.start_time = Some(text.to_string());
                ns
            });
            return Ok((ns - origin) as f64 / 1e9);
        }
        let v = number(field)?;
        let origin = *self.origin.get_or_insert(v);
        if self.start_time.is_none() {
            self.start_time = match self.form {
                TimeForm::UnixS => Some(iso_utc(v)),
                TimeForm::UnixMs => Some(iso_utc(v / 1000.0)),
                _ => None,
            };
        }
        Ok(match self.form {
            TimeForm::Seconds | TimeForm::UnixS => v - origin,
            TimeForm::Milliseconds | TimeForm::UnixMs => (v - origin) / 1000.0,
            TimeForm::SampleIndex => (v - origin) / rate,
            TimeForm::Iso8601 => unreachable!("handled above"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms() {
        let mut p = TimeParser::new(TimeForm::Milliseconds, None);
        assert_eq!(p.parse(Some(b"1000"), 0).unwrap(), 0.0);
        assert_eq!(p.parse(Some(b" 1010 "), 1).unwrap(), 0.01);
        let mut p = TimeParser::new(TimeForm::SampleIndex, Some(100.0));
        assert_eq!(p.parse(Some(b"5"), 0).unwrap(), 0.0);
        assert_eq!(p.parse(Some(b"7"), 1).unwrap(), 0.02);
        assert_eq!(p.parse(None, 3).unwrap(), 0.03);
        let mut p = TimeParser::new(TimeForm::UnixMs, None);
        p.parse(Some(b"1622541600000"), 0).unwrap();
        assert_eq!(p.start_time.as_deref(), Some("2021-06-01T10:00:00.000000Z"));
        assert!(p.parse(Some(b""), 1).unwrap_err().contains("empty"));
        assert!(p.parse(Some(b"abc"), 1).unwrap_err().contains("not a number"));
    }

    #[test]
    fn iso() {
        let mut p = TimeParser::new(TimeForm::Iso8601, None);
        assert_eq!(p.parse(Some(b"2024-05-01T10:00:00.125+02:00"), 0).unwrap(), 0.0);
        assert!((p.parse(Some(b"2024-05-01T08:00:00.135Z"), 1).unwrap() - 0.01).abs() < 1e-9);
        assert_eq!(p.start_time.as_deref(), Some("2024-05-01T10:00:00.125+02:00"));
        let mut p = TimeParser::new(TimeForm::Iso8601, None);
        assert_eq!(p.parse(Some(b"2024-05-01 10:00:00.125"), 0).unwrap(), 0.0);
        assert!((p.parse(Some(b"2024-05-01 10:00:01.125"), 1).unwrap() - 1.0).abs() < 1e-9);
        assert!(p.parse(Some(b"yesterday"), 2).unwrap_err().contains("ISO-8601"));
    }
}
