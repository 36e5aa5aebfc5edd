//! A bounded warning log shared by the readers.
//!
//! A damaged day-long file can produce thousands of identical findings (one per corrupt
//! sector); listing each would bury the useful ones. The log keeps the first
//! [`MAX_LISTED_PER_KIND`] warnings of each kind verbatim and counts the rest, and
//! [`WarningLog::finish`] appends one summary line per kind that overflowed, so the user always
//! learns the total.

use crate::error::Warning;
use std::collections::BTreeMap;

/// How many warnings of one kind are kept verbatim (default 50). The rest are counted.
pub const MAX_LISTED_PER_KIND: usize = 50;

/// Collects warnings, at most [`MAX_LISTED_PER_KIND`] per kind, and counts all of them.
#[derive(Debug, Default, Clone)]
pub struct WarningLog {
    listed: Vec<Warning>,
    counts: BTreeMap<String, usize>,
    finished: bool,
}

impl WarningLog {
    /// Records one warning.
    pub fn push(&mut self, kind: &str, message: String, t_s: Option<f64>) {
        let n = self.counts.entry(kind.to_string()).or_insert(0);
        *n += 1;
        if *n <= MAX_LISTED_PER_KIND {
            self.listed.push(Warning {
                kind: kind.to_string(),
                message,
                t_s,
            });
        }
    }

    /// The warnings kept so far (plus the overflow summaries once finished).
    pub fn as_slice(&self) -> &[Warning] {
        &self.listed
    }

    /// Total number of warnings of `kind` recorded (listed or not).
    pub fn count(&self, kind: &str) -> usize {
        self.counts.get(kind).copied().unwrap_or(0)
    }

    /// Appends one summary per kind that had more warnings than were listed. Idempotent.
    pub fn finish(&mut self) {
        if self.finished {
            return;
        }
        self.finished = true;
        for (kind, &n) in &self.counts {
            if n > MAX_LISTED_PER_KIND {
                self.listed.push(Warning {
                    kind: kind.clone(),
                    message: format!(
                        "{} more '{kind}' warnings not listed ({n} in total)",
                        n - MAX_LISTED_PER_KIND
                    ),
                    t_s: None,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflow_is_counted_and_summarised() {
        let mut log = WarningLog::default();
        for i in 0..(MAX_LISTED_PER_KIND + 7) {
            log.push("gap", format!("gap {i}"), Some(i as f64));
        }
        log.push("truncated", "cut".into(), None);
        assert_eq!(log.count("gap"), MAX_LISTED_PER_KIND + 7);
        log.finish();
        log.finish();
        let w = log.as_slice();
        assert_eq!(w.len(), MAX_LISTED_PER_KIND + 2);
        assert!(w.last().unwrap().message.contains("7 more 'gap' warnings"));
    }
}
