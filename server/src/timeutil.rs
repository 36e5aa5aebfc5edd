//! Instants as the server stores them (RFC 3339 UTC text, see `db::format_ts`).

use jiff::Timestamp;

/// Parses an ISO-8601 instant. Text without a UTC offset (some loggers write local civil time)
/// is taken as UTC — documented in docs/server.md.
pub fn parse_instant(s: &str) -> Option<Timestamp> {
    let s = s.trim();
    if let Ok(ts) = s.parse::<Timestamp>() {
        return Some(ts);
    }
    let civil: jiff::civil::DateTime = s.parse().ok()?;
    jiff::tz::TimeZone::UTC.to_timestamp(civil).ok()
}

/// Normalises an instant to the database's text form; `None` if it does not parse.
pub fn normalize(s: &str) -> Option<String> {
    parse_instant(s).map(crate::db::format_ts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_and_civil_times() {
        assert_eq!(
            normalize("2024-03-01T10:00:00+01:00").as_deref(),
            Some("2024-03-01T09:00:00.000000Z")
        );
        assert_eq!(
            normalize("2024-03-01T10:00:00").as_deref(),
            Some("2024-03-01T10:00:00.000000Z")
        );
        assert_eq!(normalize("2024-03-01").as_deref(), Some("2024-03-01T00:00:00.000000Z"));
        assert!(normalize("yesterday").is_none());
    }
}
