//! Absolute times as ISO-8601 text (for `RecordingMeta::start_time` and CSV header comments).

use jiff::Timestamp;
use jiff::tz::Offset;

/// Formats `epoch_s + frac_s` (seconds since 1970-01-01, fraction may be any sign or size) as
/// ISO-8601 with microseconds and no UTC offset, e.g. `2020-12-10T14:09:03.810000`.
///
/// Used for device clocks that carry no time zone (CWA loggers are set to the configuring
/// computer's local time): writing `Z` would claim a UTC reference nobody recorded.
pub fn iso_civil(epoch_s: i64, frac_s: f64) -> String {
    let total_us = epoch_s as i128 * 1_000_000 + (frac_s * 1e6).round() as i128;
    match Timestamp::from_microsecond(total_us.clamp(i64::MIN as i128, i64::MAX as i128) as i64) {
        Ok(ts) => Offset::UTC
            .to_datetime(ts)
            .strftime("%Y-%m-%dT%H:%M:%S%.6f")
            .to_string(),
        Err(_) => format!("(out-of-range time {epoch_s} s + {frac_s} s)"),
    }
}

/// Whether `text` names an instant the server can place: an RFC 3339 timestamp, or a civil
/// date (and time) without zone (taken as UTC by the server, see docs/server.md).
pub fn is_readable_instant(text: &str) -> bool {
    text.parse::<jiff::Timestamp>().is_ok() || text.parse::<jiff::civil::DateTime>().is_ok()
}

/// Formats a UTC instant (seconds since the Unix epoch) as ISO-8601 with `Z`.
pub fn iso_utc(epoch_s: f64) -> String {
    let whole = epoch_s.floor();
    let mut s = iso_civil(whole as i64, epoch_s - whole);
    s.push('Z');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        assert_eq!(iso_civil(1_332_846_898, -0.5), "2012-03-27T11:14:57.500000");
        assert_eq!(iso_civil(0, 0.9999999), "1970-01-01T00:00:01.000000");
        assert_eq!(iso_utc(1.25), "1970-01-01T00:00:01.250000Z");
    }
}
