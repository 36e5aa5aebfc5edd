//! Which reference turns the counters found, and how many counted quarter turns are real.
//!
//! A reference turn of at least `min_angle_deg` (80° by default: the 90° counter's threshold)
//! is **found** when a 90° event of the same direction overlaps it, widened by `tolerance_s`
//! on both sides (the counter's event runs from the origin it set to the moment the threshold
//! was crossed, which need not coincide with an annotator's start and end).
//!
//! **Precision** is judged only where the reference annotates turns (its walking bouts,
//! widened by the tolerance): each 90° event there is true when it overlaps a reference turn
//! of the same direction that still has room for it. A turn of `a` degrees has room for
//! `max(1, ⌊(|a| + angle_tol) / 80⌋)` events: the counter emits one event per 80° turned, and
//! the belt sensor's heading change over a turn differs from a camera's by up to
//! `angle_tol` = 20° (measured on HA_001: largest error 20.5°, `real_ha001_turns.rs`), so a
//! 147° turn may honestly give two.

use super::reference::ReferenceTurn;
use crate::counter::{Direction, TurnEvent};
use serde::Serialize;

/// The counter level scored, degrees.
pub const LEVEL_DEG: u32 = 90;
/// How far the belt sensor's heading change over a turn may exceed the reference's, degrees.
pub const ANGLE_TOL_DEG: f64 = 20.0;

/// Turn scores of one recording (or pooled). In JSON with the two shares beside the counts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TurnScores {
    /// Reference turns of at least the minimum angle.
    pub reference: usize,
    /// Of them, found by a 90° event of the right direction.
    pub found: usize,
    /// 90° events inside the reference's annotated coverage.
    pub events: usize,
    /// Of them, matched to a reference turn of the same direction.
    pub true_events: usize,
}

impl TurnScores {
    /// Share of reference turns found (0 when there is none).
    pub fn found_share(&self) -> f64 {
        if self.reference > 0 {
            self.found as f64 / self.reference as f64
        } else {
            0.0
        }
    }
    /// Share of the 90° events in coverage that are real turns (0 when there is none).
    pub fn precision(&self) -> f64 {
        if self.events > 0 {
            self.true_events as f64 / self.events as f64
        } else {
            0.0
        }
    }
    /// Sums the scores of several recordings.
    pub fn add(&self, o: &TurnScores) -> TurnScores {
        TurnScores {
            reference: self.reference + o.reference,
            found: self.found + o.found,
            events: self.events + o.events,
            true_events: self.true_events + o.true_events,
        }
    }
}

impl Serialize for TurnScores {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("TurnScores", 6)?;
        st.serialize_field("reference", &self.reference)?;
        st.serialize_field("found", &self.found)?;
        st.serialize_field("found_share", &self.found_share())?;
        st.serialize_field("events", &self.events)?;
        st.serialize_field("true_events", &self.true_events)?;
        st.serialize_field("precision", &self.precision())?;
        st.end()
    }
}

fn overlaps(e: &TurnEvent, a: f64, b: f64) -> bool {
    e.end_s >= a && e.start_s <= b
}

fn direction_of(angle_deg: f64) -> Direction {
    if angle_deg >= 0.0 {
        Direction::Left
    } else {
        Direction::Right
    }
}

/// Scores the 90° events of `events` against `reference` turns; `coverage` is where the
/// reference annotates turns (its walking bouts).
pub fn score_turns(
    events: &[TurnEvent],
    reference: &[ReferenceTurn],
    coverage: &[(f64, f64)],
    min_angle_deg: f64,
    tolerance_s: f64,
) -> TurnScores {
    let quarter: Vec<&TurnEvent> = events.iter().filter(|e| e.level_deg == LEVEL_DEG).collect();
    let mut s = TurnScores::default();
    for r in reference.iter().filter(|r| r.angle_deg.abs() >= min_angle_deg) {
        s.reference += 1;
        let d = direction_of(r.angle_deg);
        if quarter
            .iter()
            .any(|e| e.direction == d && overlaps(e, r.start_s - tolerance_s, r.end_s + tolerance_s))
        {
            s.found += 1;
        }
    }
    let mut room: Vec<usize> = reference
        .iter()
        .map(|r| (((r.angle_deg.abs() + ANGLE_TOL_DEG) / 80.0).floor() as usize).max(1))
        .collect();
    for e in quarter {
        if !coverage
            .iter()
            .any(|&(a, b)| overlaps(e, a - tolerance_s, b + tolerance_s))
        {
            continue;
        }
        s.events += 1;
        let hit = reference.iter().enumerate().position(|(i, r)| {
            room[i] > 0
                && direction_of(r.angle_deg) == e.direction
                && overlaps(e, r.start_s - tolerance_s, r.end_s + tolerance_s)
        });
        if let Some(i) = hit {
            room[i] -= 1;
            s.true_events += 1;
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(start_s: f64, end_s: f64, d: Direction) -> TurnEvent {
        TurnEvent {
            level_deg: 90,
            direction: d,
            start_s,
            end_s,
            angle_deg: 80.0 * d.sign(),
        }
    }

    fn rt(start_s: f64, end_s: f64, angle_deg: f64) -> ReferenceTurn {
        ReferenceTurn {
            start_s,
            end_s,
            angle_deg,
        }
    }

    #[test]
    fn turns_are_found_by_direction_and_overlap() {
        let refs = [rt(10.0, 12.0, 95.0), rt(20.0, 23.0, -165.0), rt(30.0, 31.0, 40.0)];
        let evs = [
            ev(10.5, 11.8, Direction::Left),
            ev(20.0, 21.5, Direction::Right),
            ev(21.5, 22.9, Direction::Right),
            ev(21.0, 22.0, Direction::Right), // a third one in a 165° turn: no room
            ev(24.5, 25.0, Direction::Left),  // nothing there
            ev(50.0, 51.0, Direction::Left),  // outside coverage: not judged
        ];
        let s = score_turns(&evs, &refs, &[(9.0, 26.0)], 80.0, 1.0);
        assert_eq!((s.reference, s.found), (2, 2), "the 40° turn is below the minimum");
        assert_eq!((s.events, s.true_events), (5, 3));
        // The wrong direction finds nothing.
        let s = score_turns(&[ev(10.5, 11.8, Direction::Right)], &refs, &[], 80.0, 1.0);
        assert_eq!(s.found, 0);
        assert_eq!(s.events, 0);
    }
}
