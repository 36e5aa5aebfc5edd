//! Whole turns, one entry per turn, beside the counter events.
//!
//! The eight counters (ALGORITHM.md §5) say how often a heading change crossed 80°, 170°, …;
//! a clinician also wants each turn as a movement: when it began and ended, how far and how
//! fast it went. A turn here is a stretch of sustained rotation about the vertical:
//!
//! 1. the unwrapped heading is averaged into 50 ms bins and smoothed with a centred moving
//!    average over `smooth_s` (1 s: one stride, which cancels the trunk's yaw oscillation of
//!    ±5–10° at the stride frequency but keeps a turn's rise);
//! 2. the turn rate is the smoothed heading's slope; a turn runs while the rate keeps one sign
//!    and stays above `edge_rate_dps` (5 °/s);
//! 3. pieces of one direction less than `merge_gap_s` apart are one turn (a turn taken in two
//!    steps with a brief stall);
//! 4. its start and end are where the rate rises above and falls back below `edge_fraction`
//!    (0.2) of its own peak rate (at least `edge_rate_dps`): a slow drift of the heading before
//!    or after a brisk turn is not part of it, while a slow turner's turn keeps its low edges;
//! 5. a turn counts when its peak rate reaches `peak_rate_dps` (15 °/s), it lasts
//!    `min_duration_s`–`max_duration_s` (0.5–10 s) and its angle, measured over the whole turn
//!    (smoothed heading at its end minus at its start), is at least `min_angle_deg` (45°);
//! 6. only turns made while walking are listed: more than half of the turn inside a walking
//!    segment (with ambulation off: every stretch between gaps).
//!
//! These are the thresholds of El-Gohary et al. (2014), the turn detector of the Mobilise-D
//! pipeline, applied to the tilt-robust earth-frame heading instead of the raw vertical gyro.
//! A gap in the data ends any turn in progress. Memory: a second of bins plus the list.

use crate::counter::{Direction, TurnEvent};
use crate::report::Segment;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Thresholds of the turn list (defaults in [`TurnListParams::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[serde(default)]
pub struct TurnListParams {
    /// Bin width of the heading, s (0.05).
    pub bin_s: f64,
    /// Window of the centred moving average of the heading, s (1.0: one stride).
    pub smooth_s: f64,
    /// Turn rate above which a turn is under way, °/s (5).
    pub edge_rate_dps: f64,
    /// Peak turn rate a turn must reach, °/s (15).
    pub peak_rate_dps: f64,
    /// A turn's edges are where its rate crosses this share of its peak (0.2), but not below
    /// `edge_rate_dps`.
    pub edge_fraction: f64,
    /// Smallest angle of a listed turn, ° (45).
    pub min_angle_deg: f64,
    /// Same-direction pieces closer than this are one turn, s (0.3).
    pub merge_gap_s: f64,
    /// Shortest and longest listed turn, s (0.5, 10).
    pub min_duration_s: f64,
    pub max_duration_s: f64,
}

impl Default for TurnListParams {
    fn default() -> Self {
        Self {
            bin_s: 0.05,
            smooth_s: 1.0,
            edge_rate_dps: 5.0,
            peak_rate_dps: 15.0,
            edge_fraction: 0.2,
            min_angle_deg: 45.0,
            merge_gap_s: 0.3,
            min_duration_s: 0.5,
            max_duration_s: 10.0,
        }
    }
}

impl TurnListParams {
    /// Refuses thresholds no turn list can use, naming the parameter.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("turn_list.bin_s", self.bin_s),
            ("turn_list.smooth_s", self.smooth_s),
            ("turn_list.edge_rate_dps", self.edge_rate_dps),
            ("turn_list.peak_rate_dps", self.peak_rate_dps),
            ("turn_list.min_angle_deg", self.min_angle_deg),
            ("turn_list.max_duration_s", self.max_duration_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, got {v}"));
            }
        }
        if !(self.edge_fraction.is_finite() && (0.0..1.0).contains(&self.edge_fraction)) {
            return Err(format!(
                "turn_list.edge_fraction must lie in [0, 1), got {}",
                self.edge_fraction
            ));
        }
        for (name, v) in [
            ("turn_list.merge_gap_s", self.merge_gap_s),
            ("turn_list.min_duration_s", self.min_duration_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be zero or more, got {v}"));
            }
        }
        if self.smooth_s < self.bin_s || self.bin_s > 1.0 {
            return Err(format!(
                "turn_list.bin_s ({}) must be at most 1 s and at most turn_list.smooth_s ({})",
                self.bin_s, self.smooth_s
            ));
        }
        Ok(())
    }
}

/// One whole turn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct Turn {
    pub start_s: f64,
    pub end_s: f64,
    /// Heading change over the whole turn, signed: positive = left (counter-clockwise seen
    /// from above).
    pub angle_deg: f64,
    pub direction: Direction,
    pub duration_s: f64,
    /// Largest and mean |turn rate| during the turn, °/s.
    pub peak_rate_dps: f64,
    pub mean_rate_dps: f64,
    /// Steps during the turn, from the cadence of its walking segment (`null` without steps).
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub steps: Option<u64>,
    /// The largest counter level it completed (an event of its direction that began and ended
    /// within the turn, ±1 s), or `null`.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub level_deg: Option<u32>,
}

/// A counter event belongs to a turn when it began and ended within the turn, give or take
/// this much, s (the counter's origin is the heading's extreme just before the turn, and it
/// fires at L − 10° inside it).
const LEVEL_SLACK_S: f64 = 1.0;

/// A run of one sign above the edge rate, before the criteria.
#[derive(Debug, Clone, Copy)]
struct Piece {
    sign: f64,
    start_s: f64,
    end_s: f64,
    start_deg: f64,
    end_deg: f64,
    peak_dps: f64,
}

/// Builds the turn list from the heading, one sample at a time.
#[derive(Debug, Clone)]
pub struct TurnListBuilder {
    params: TurnListParams,
    /// The bin being filled: its index and the sum and count of its headings.
    bin: Option<(i64, f64, u32)>,
    /// Bin means of the last `smooth_s` (index, heading).
    window: VecDeque<(i64, f64)>,
    /// The previous smoothed value (time, heading).
    prev: Option<(f64, f64)>,
    /// The run of one sign in progress, and the candidate (merged pieces) before it.
    run: Option<Piece>,
    candidate: Option<Piece>,
    /// The smoothed points (time, heading, rate into the point) since the candidate's (or the
    /// run's) start: where a turn's edges are placed once its peak is known. At most
    /// `max_duration_s` plus the merge gap of points while one is open.
    points: VecDeque<(f64, f64, f64)>,
    turns: Vec<Piece>,
}

impl TurnListBuilder {
    pub fn new(params: TurnListParams) -> Self {
        Self {
            params,
            bin: None,
            window: VecDeque::new(),
            prev: None,
            run: None,
            candidate: None,
            points: VecDeque::new(),
            turns: Vec::new(),
        }
    }

    /// One heading sample (unwrapped, degrees).
    #[inline]
    pub fn push(&mut self, t_s: f64, heading_deg: f64) {
        let k = (t_s / self.params.bin_s).floor() as i64;
        match &mut self.bin {
            Some((i, sum, n)) if *i == k => {
                *sum += heading_deg;
                *n += 1;
            }
            _ => {
                if let Some((i, sum, n)) = self.bin.take() {
                    self.close_bin(i, sum / n as f64);
                }
                self.bin = Some((k, heading_deg, 1));
            }
        }
    }

    /// The data stop (a gap): a turn in progress ends at the last sample before it.
    pub fn reset(&mut self) {
        if let Some((i, sum, n)) = self.bin.take() {
            self.close_bin(i, sum / n as f64);
        }
        self.end_run();
        self.flush_candidate();
        self.window.clear();
        self.prev = None;
    }

    fn close_bin(&mut self, i: i64, mean_deg: f64) {
        let width = (self.params.smooth_s / self.params.bin_s).round().max(1.0) as i64;
        self.window.push_back((i, mean_deg));
        while self.window.front().is_some_and(|&(j, _)| j <= i - width) {
            self.window.pop_front();
        }
        // A window with a hole (missing bins) is not averaged: wait until it is whole again.
        if self.window.len() as i64 != width {
            return;
        }
        let smoothed = self.window.iter().map(|w| w.1).sum::<f64>() / width as f64;
        // The centre of the window.
        let t = (i as f64 + 1.0 - width as f64 / 2.0) * self.params.bin_s;
        if let Some((pt, ph)) = self.prev {
            let rate = (smoothed - ph) / (t - pt);
            self.points.push_back((t, smoothed, rate));
            self.step(pt, ph, t, smoothed, rate);
            // Nothing open: only the last point is needed (it starts the next run).
            if self.run.is_none() && self.candidate.is_none() {
                while self.points.len() > 1 {
                    self.points.pop_front();
                }
            }
        } else {
            self.points.clear();
            self.points.push_back((t, smoothed, 0.0));
        }
        self.prev = Some((t, smoothed));
    }

    fn step(&mut self, t0: f64, h0: f64, t1: f64, h1: f64, rate_dps: f64) {
        let sign = rate_dps.signum();
        let above = rate_dps.abs() > self.params.edge_rate_dps;
        match &mut self.run {
            Some(r) if above && r.sign == sign => {
                r.end_s = t1;
                r.end_deg = h1;
                r.peak_dps = r.peak_dps.max(rate_dps.abs());
            }
            _ => {
                self.end_run();
                if above {
                    self.run = Some(Piece {
                        sign,
                        start_s: t0,
                        end_s: t1,
                        start_deg: h0,
                        end_deg: h1,
                        peak_dps: rate_dps.abs(),
                    });
                }
            }
        }
    }

    fn end_run(&mut self) {
        let Some(run) = self.run.take() else { return };
        match &mut self.candidate {
            Some(c) if c.sign == run.sign && run.start_s - c.end_s < self.params.merge_gap_s => {
                c.end_s = run.end_s;
                c.end_deg = run.end_deg;
                c.peak_dps = c.peak_dps.max(run.peak_dps);
            }
            _ => {
                self.flush_candidate();
                self.candidate = Some(run);
            }
        }
    }

    fn flush_candidate(&mut self) {
        let Some(c) = self.candidate.take() else { return };
        let c = self.trimmed(c);
        // Keep the points of a run already under way (the next candidate's).
        let keep_from = self.run.map_or(f64::INFINITY, |r| r.start_s);
        while self.points.front().is_some_and(|p| p.0 < keep_from) {
            self.points.pop_front();
        }
        let p = &self.params;
        let d = c.end_s - c.start_s;
        if c.peak_dps >= p.peak_rate_dps
            && (c.end_deg - c.start_deg).abs() >= p.min_angle_deg
            && d >= p.min_duration_s
            && d <= p.max_duration_s
        {
            self.turns.push(c);
        }
    }

    /// The candidate with its edges where its rate crosses `edge_fraction` of its peak.
    fn trimmed(&self, c: Piece) -> Piece {
        let thr = (self.params.edge_fraction * c.peak_dps).max(self.params.edge_rate_dps);
        let inside: Vec<&(f64, f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.0 >= c.start_s && p.0 <= c.end_s)
            .collect();
        let strong = |p: &&(f64, f64, f64)| p.2 * c.sign >= thr;
        let (Some(first), Some(last)) = (inside.iter().position(strong), inside.iter().rposition(strong)) else {
            return c;
        };
        // The start is the point before the first strong rate (the rate is into a point).
        let (start_s, start_deg) = if first == 0 {
            (c.start_s, c.start_deg)
        } else {
            (inside[first - 1].0, inside[first - 1].1)
        };
        Piece {
            start_s,
            start_deg,
            end_s: inside[last].0,
            end_deg: inside[last].1,
            ..c
        }
    }

    /// The end of the data: the turns made while walking (`segments`), with their counter
    /// level (`events`) and steps.
    pub fn finish(mut self, segments: &[Segment], events: &[TurnEvent]) -> Vec<Turn> {
        self.reset();
        self.turns
            .into_iter()
            .filter_map(|c| {
                let duration_s = c.end_s - c.start_s;
                // The walking segment holding most of the turn.
                let (seg, inside_s) = segments
                    .iter()
                    .map(|s| (s, (c.end_s.min(s.end_s) - c.start_s.max(s.start_s)).max(0.0)))
                    .max_by(|a, b| a.1.total_cmp(&b.1))?;
                if inside_s <= duration_s / 2.0 {
                    return None;
                }
                let angle_deg = c.end_deg - c.start_deg;
                let direction = if angle_deg > 0.0 {
                    Direction::Left
                } else {
                    Direction::Right
                };
                let seg_s = seg.end_s - seg.start_s;
                let steps = seg
                    .steps
                    .filter(|_| seg_s > 0.0)
                    .map(|n| (n as f64 * duration_s / seg_s).round() as u64);
                let level_deg = events
                    .iter()
                    .filter(|e| {
                        e.direction == direction
                            && e.end_s >= c.start_s
                            && e.end_s <= c.end_s + LEVEL_SLACK_S
                            && e.start_s >= c.start_s - LEVEL_SLACK_S
                    })
                    .map(|e| e.level_deg)
                    .max();
                Some(Turn {
                    start_s: c.start_s,
                    end_s: c.end_s,
                    angle_deg,
                    direction,
                    duration_s,
                    peak_rate_dps: c.peak_dps,
                    mean_rate_dps: angle_deg.abs() / duration_s,
                    steps,
                    level_deg,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Heading at 100 Hz: `turns` are (start, duration, angle) with a smooth (raised-cosine)
    /// rate profile, on top of a stride-frequency yaw sway of ±`sway_deg`.
    fn heading(total_s: f64, turns: &[(f64, f64, f64)], sway_deg: f64) -> Vec<(f64, f64)> {
        (0..(total_s * 100.0) as usize)
            .map(|k| {
                let t = k as f64 / 100.0;
                let mut h = sway_deg * (2.0 * std::f64::consts::PI * 0.9 * t).sin();
                for &(a, d, angle) in turns {
                    let x = ((t - a) / d).clamp(0.0, 1.0);
                    h += angle * (x - (2.0 * std::f64::consts::PI * x).sin() / (2.0 * std::f64::consts::PI));
                }
                (t, h)
            })
            .collect()
    }

    fn walking(a: f64, b: f64) -> Vec<Segment> {
        vec![Segment {
            start_s: a,
            end_s: b,
            steps: Some(((b - a) * 1.8) as u64),
        }]
    }

    fn run(samples: &[(f64, f64)], segments: &[Segment]) -> Vec<Turn> {
        let mut b = TurnListBuilder::new(TurnListParams::default());
        for &(t, h) in samples {
            b.push(t, h);
        }
        b.finish(segments, &[])
    }

    #[test]
    fn each_turn_is_one_entry_with_its_whole_angle_and_duration() {
        let turns = [
            (10.0, 2.0, 90.0),
            (20.0, 3.0, -180.0),
            (30.0, 1.5, 60.0),
            (40.0, 4.0, 360.0),
        ];
        let got = run(&heading(50.0, &turns, 8.0), &walking(0.0, 50.0));
        assert_eq!(got.len(), 4, "{got:?}");
        for (g, &(a, d, angle)) in got.iter().zip(&turns) {
            assert!((g.angle_deg - angle).abs() < 6.0, "{g:?} for {angle}");
            assert!(
                (g.start_s - a).abs() < 0.6 && (g.end_s - (a + d)).abs() < 0.6,
                "{g:?} for {a}+{d}"
            );
            assert_eq!(
                g.direction,
                if angle > 0.0 { Direction::Left } else { Direction::Right }
            );
            assert!(g.peak_rate_dps >= g.mean_rate_dps);
            assert_eq!(g.steps, Some((1.8 * g.duration_s).round() as u64));
        }
    }

    #[test]
    fn sway_small_turns_and_turns_outside_walking_are_not_listed() {
        // Sway alone, a 30° turn, and a 90° turn while not walking.
        let got = run(
            &heading(40.0, &[(10.0, 1.5, 30.0), (30.0, 2.0, 90.0)], 10.0),
            &walking(0.0, 25.0),
        );
        assert!(got.is_empty(), "{got:?}");
    }

    #[test]
    fn a_gap_ends_a_turn_and_the_level_is_the_largest_completed() {
        let samples = heading(30.0, &[(10.0, 3.0, -180.0)], 0.0);
        let mut b = TurnListBuilder::new(TurnListParams::default());
        for &(t, h) in &samples {
            b.push(t, h);
        }
        let ev = |level_deg, end_s| TurnEvent {
            level_deg,
            direction: Direction::Right,
            start_s: 10.0,
            end_s,
            angle_deg: -(level_deg as f64),
        };
        let got = b.finish(
            &walking(0.0, 30.0),
            &[ev(90, 11.5), ev(180, 12.9), ev(90, 12.9), ev(270, 40.0)],
        );
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].level_deg, Some(180));
        // A gap in the middle of a turn: no turn spans it.
        let mut b = TurnListBuilder::new(TurnListParams::default());
        for &(t, h) in samples.iter().filter(|(t, _)| *t < 11.5) {
            b.push(t, h);
        }
        b.reset();
        for &(t, h) in samples.iter().filter(|(t, _)| *t >= 11.5) {
            b.push(t, h);
        }
        let got = b.finish(&walking(0.0, 30.0), &[]);
        assert!(got.iter().all(|t| t.end_s <= 11.5 || t.start_s >= 11.5), "{got:?}");
    }
}
