//! A report's turns per walking bout, per day and per half: what the clustered uncertainty and
//! the reliability statistics are computed from, stored beside each result.
//!
//! A bout is a walking segment of the report (with ambulation off: a stretch between gaps). A
//! turn event belongs to the bout in which it was completed (its `end_s`). A bout's day is the
//! UTC calendar day of the recording's start time plus the bout's start; a recording without
//! a start time is one session of its own (day key `recording`). Halves alternate between
//! bouts in time order (odd = 1st, 3rd, …; even = 2nd, 4th, …), the split of split-half
//! reliability.

use super::laterality::LeftRight;
use crate::report::AnalysisReport;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The day key of a recording without a start time when no session key is given.
pub const NO_DAY: &str = "recording";

/// One bout's turns at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoutRow {
    /// The bout's position in the recording (0-based).
    pub seq: usize,
    /// `YYYY-MM-DD` (UTC) or [`NO_DAY`].
    pub day: String,
    pub start_s: f64,
    pub end_s: f64,
    pub level_deg: u32,
    pub counts: LeftRight,
}

/// One day's walking and turns at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DayRow {
    pub day: String,
    pub walking_s: f64,
    pub level_deg: u32,
    pub counts: LeftRight,
}

/// One half's turns at one level (`odd` = 1st, 3rd, … bout).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HalfRow {
    pub odd: bool,
    pub level_deg: u32,
    pub counts: LeftRight,
}

/// Every bout, day and half of one report, at every level it counts.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BoutTable {
    pub bouts: Vec<BoutRow>,
    pub days: Vec<DayRow>,
    pub halves: Vec<HalfRow>,
}

impl BoutTable {
    /// Splits a report's turns by bout. `start_utc` is the recording's start as an RFC 3339
    /// instant (the server's normalised `start_utc`), if known; without it every bout's day is
    /// `session`, the key that makes the recording one session of its own.
    pub fn from_report(report: &AnalysisReport, start_utc: Option<&str>, session: &str) -> Self {
        let start: Option<jiff::Timestamp> = start_utc.and_then(|s| s.parse().ok());
        let levels: Vec<u32> = report.counts.keys().filter_map(|k| k.parse().ok()).collect();
        let mut segments: Vec<(usize, f64, f64)> = report
            .segments
            .iter()
            .enumerate()
            .map(|(i, s)| (i, s.start_s, s.end_s))
            .collect();
        segments.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut per_bout: Vec<BTreeMap<u32, LeftRight>> = vec![BTreeMap::new(); segments.len()];
        for t in &report.turns {
            // The bout that holds the end of the turn (segments do not overlap).
            let i = segments.partition_point(|s| s.1 <= t.end_s);
            if i == 0 {
                continue;
            }
            let (_, a, b) = segments[i - 1];
            if t.end_s < a || t.end_s > b {
                continue;
            }
            let c = per_bout[i - 1].entry(t.level_deg).or_default();
            match t.direction {
                crate::counter::Direction::Left => c.left += 1,
                crate::counter::Direction::Right => c.right += 1,
            }
        }
        let day_of = |offset_s: f64| -> String {
            match start {
                Some(ts) => {
                    let whole = offset_s.floor();
                    ts.checked_add(jiff::SignedDuration::from_secs(whole as i64))
                        .map(|t| t.strftime("%Y-%m-%d").to_string())
                        .unwrap_or_else(|_| session.to_string())
                }
                None => session.to_string(),
            }
        };
        let mut table = BoutTable::default();
        let mut days: BTreeMap<(String, u32), (f64, LeftRight)> = BTreeMap::new();
        let mut halves: BTreeMap<(bool, u32), LeftRight> = BTreeMap::new();
        let mut day_walking: BTreeMap<String, f64> = BTreeMap::new();
        for (order, (seq, a, b)) in segments.iter().enumerate() {
            let day = day_of(*a);
            *day_walking.entry(day.clone()).or_default() += (b - a).max(0.0);
            let odd = order % 2 == 0;
            for &level in &levels {
                let counts = per_bout[order].get(&level).copied().unwrap_or_default();
                table.bouts.push(BoutRow {
                    seq: *seq,
                    day: day.clone(),
                    start_s: *a,
                    end_s: *b,
                    level_deg: level,
                    counts,
                });
                let d = days.entry((day.clone(), level)).or_default();
                d.1.left += counts.left;
                d.1.right += counts.right;
                let h = halves.entry((odd, level)).or_default();
                h.left += counts.left;
                h.right += counts.right;
            }
        }
        for ((day, level_deg), (_, counts)) in days {
            table.days.push(DayRow {
                walking_s: day_walking.get(&day).copied().unwrap_or(0.0),
                day,
                level_deg,
                counts,
            });
        }
        for ((odd, level_deg), counts) in halves {
            table.halves.push(HalfRow { odd, level_deg, counts });
        }
        table
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counter::{Direction, TurnEvent};

    fn report(segments: &[(f64, f64)], turns: &[(f64, Direction)]) -> AnalysisReport {
        let mut r = AnalysisReport::default();
        for &(a, b) in segments {
            r.segments.push(crate::report::Segment {
                start_s: a,
                end_s: b,
                steps: None,
            });
        }
        for &(end_s, direction) in turns {
            r.turns.push(TurnEvent {
                level_deg: 90,
                direction,
                start_s: end_s - 2.0,
                end_s,
                angle_deg: 80.0 * direction.sign(),
            });
        }
        r.counts.insert("90".into(), Default::default());
        r.counts.insert("180".into(), Default::default());
        r
    }

    #[test]
    fn turns_go_to_the_bout_that_holds_their_end_and_bouts_to_their_day() {
        use Direction::*;
        // Three bouts; the recording starts at 23:00 UTC, so the third bout is the next day.
        let r = report(
            &[(0.0, 100.0), (200.0, 300.0), (4000.0, 4100.0)],
            &[
                (50.0, Left),
                (99.0, Right),
                (250.0, Left),
                (4050.0, Right),
                (150.0, Left),
            ],
        );
        let t = BoutTable::from_report(&r, Some("2024-05-01T23:00:00Z"), NO_DAY);
        let at90: Vec<_> = t.bouts.iter().filter(|b| b.level_deg == 90).collect();
        assert_eq!(at90.len(), 3);
        assert_eq!((at90[0].counts.left, at90[0].counts.right), (1, 1));
        assert_eq!((at90[1].counts.left, at90[1].counts.right), (1, 0));
        assert_eq!((at90[2].day.as_str(), at90[2].counts.right), ("2024-05-02", 1));
        assert_eq!(at90[0].day, "2024-05-01");
        // The turn at 150 s falls between bouts: counted nowhere (it was not counted either).
        let days90: Vec<_> = t.days.iter().filter(|d| d.level_deg == 90).collect();
        assert_eq!(days90.len(), 2);
        assert_eq!(days90[0].walking_s, 200.0);
        assert_eq!((days90[0].counts.left, days90[0].counts.right), (2, 1));
        let odd = t.halves.iter().find(|h| h.odd && h.level_deg == 90).unwrap();
        assert_eq!((odd.counts.left, odd.counts.right), (1, 2), "bouts 1 and 3");
        // Without a start time the recording is one session; every level of the counts has rows.
        let t = BoutTable::from_report(&r, None, NO_DAY);
        assert!(t.days.iter().all(|d| d.day == NO_DAY));
        assert_eq!(t.bouts.len(), 6);
    }
}
