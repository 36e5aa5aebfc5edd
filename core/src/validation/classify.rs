//! Classifying measured turn events against reference events (the paper's Table 2 method).
//!
//! A measured event is **true** when a reference event of the same level and direction lies
//! near its aligned time (within [`ClassifyParams::tolerance_s`]) *and* the pairing keeps the
//! left/right order of the reference; otherwise it is **false** (a false positive). A
//! reference event no measured event was paired with is **false** too (missed). Error rate
//! (the paper's eq. 5): `false / (false + true)`, per level and direction.
//!
//! The order requirement is met by pairing, per level, the measured and reference sequences
//! (lefts and rights together, in time order) with the largest *order-preserving* one-to-one
//! matching — no two pairs cross — where a pair needs the same direction and a time difference
//! within the tolerance. Among matchings of the same size the one with the smallest summed time
//! difference wins. This is a longest-common-subsequence dynamic programme, O(n·m) per level.
//! A measured L-R where the reference has R-L can therefore pair only one of the two.
//!
//! Times: a measured event's end (the instant its threshold was reached) is mapped onto the
//! reference time axis by the alignment before it gets here; it is compared with the reference
//! event's end.

use crate::counter::{Direction, TurnEvent};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Default largest difference between a measured event's aligned time and its reference
/// event's time, s. Consecutive corners of the paper's path are ≥ 4–10 s apart; DTW aligns a
/// turn to within ~1 s; a measured 80° crossing can come up to ~1 s before or after the
/// reference's (corner cutting, sway). 3 s accepts those and still tells neighbouring corners
/// apart (the order constraint does the rest).
pub const DEFAULT_TOLERANCE_S: f64 = 3.0;

/// Parameters of the classification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassifyParams {
    /// See [`DEFAULT_TOLERANCE_S`].
    pub tolerance_s: f64,
}

impl Default for ClassifyParams {
    fn default() -> Self {
        Self {
            tolerance_s: DEFAULT_TOLERANCE_S,
        }
    }
}

/// True, false-positive and missed events of one level and direction (or both directions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Tally {
    /// Measured events paired with a reference event.
    #[serde(rename = "true")]
    pub true_: u32,
    /// Measured events with no reference event.
    pub false_positive: u32,
    /// Reference events with no measured event.
    pub missed: u32,
}

impl Tally {
    /// False events: false positives plus missed.
    pub fn falses(&self) -> u32 {
        self.false_positive + self.missed
    }

    /// Eq. 5, percent; `None` when there is nothing to rate (no measured and no reference event).
    pub fn error_rate_pct(&self) -> Option<f64> {
        let n = self.falses() + self.true_;
        (n > 0).then(|| 100.0 * self.falses() as f64 / n as f64)
    }

    pub fn add(&mut self, o: &Tally) {
        self.true_ += o.true_;
        self.false_positive += o.false_positive;
        self.missed += o.missed;
    }
}

/// A tally with its error rate, as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RatedTally {
    #[serde(flatten)]
    pub tally: Tally,
    /// Eq. 5 in percent, `null` when nothing was expected or counted.
    pub error_rate_pct: Option<f64>,
}

impl From<Tally> for RatedTally {
    fn from(tally: Tally) -> Self {
        Self {
            tally,
            error_rate_pct: tally.error_rate_pct(),
        }
    }
}

/// Results of one level: left, right and both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LevelResult {
    pub left: RatedTally,
    pub right: RatedTally,
    pub total: RatedTally,
}

/// A measured event and its label.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeasuredLabel {
    pub level_deg: u32,
    pub direction: Direction,
    /// When the threshold was reached, recording time, s.
    pub end_s: f64,
    /// The same instant on the reference time axis, s.
    pub aligned_s: f64,
    /// Index (into [`Classification::reference`]) of the reference event it was paired with;
    /// `None` = false positive.
    pub matched: Option<usize>,
}

/// A reference event and whether it was found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceLabel {
    pub level_deg: u32,
    pub direction: Direction,
    /// Reference time, s.
    pub end_s: f64,
    /// Index (into [`Classification::measured`]) of the measured event paired with it;
    /// `None` = missed.
    pub matched: Option<usize>,
}

/// Every event labelled, and the tallies per level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    pub measured: Vec<MeasuredLabel>,
    pub reference: Vec<ReferenceLabel>,
    /// Keys "90", "180", "270", "360" (the levels asked for).
    pub levels: BTreeMap<String, LevelResult>,
}

impl Classification {
    /// Raw tallies of one level (left, right).
    pub fn tallies(&self, level_deg: u32) -> (Tally, Tally) {
        let mut left = Tally::default();
        let mut right = Tally::default();
        for e in self.measured.iter().filter(|e| e.level_deg == level_deg) {
            let t = if e.direction == Direction::Left {
                &mut left
            } else {
                &mut right
            };
            if e.matched.is_some() {
                t.true_ += 1;
            } else {
                t.false_positive += 1;
            }
        }
        for e in self
            .reference
            .iter()
            .filter(|e| e.level_deg == level_deg && e.matched.is_none())
        {
            let t = if e.direction == Direction::Left {
                &mut left
            } else {
                &mut right
            };
            t.missed += 1;
        }
        (left, right)
    }
}

/// Labels `measured` events (with their ends mapped to reference time in `aligned_end_s`)
/// against `reference` events, for each level in `levels`.
///
/// `aligned_end_s` has one entry per measured event; an event without one (a shorter slice)
/// gets a NaN time, pairs with nothing and so counts as a false positive.
pub fn classify(
    measured: &[TurnEvent],
    aligned_end_s: &[f64],
    reference: &[TurnEvent],
    levels: &[u32],
    params: &ClassifyParams,
) -> Classification {
    let mut m_labels: Vec<MeasuredLabel> = measured
        .iter()
        .enumerate()
        .map(|(k, e)| MeasuredLabel {
            level_deg: e.level_deg,
            direction: e.direction,
            end_s: e.end_s,
            aligned_s: aligned_end_s.get(k).copied().unwrap_or(f64::NAN),
            matched: None,
        })
        .collect();
    let mut r_labels: Vec<ReferenceLabel> = reference
        .iter()
        .map(|e| ReferenceLabel {
            level_deg: e.level_deg,
            direction: e.direction,
            end_s: e.end_s,
            matched: None,
        })
        .collect();
    for &level in levels {
        let mut mi: Vec<usize> = (0..m_labels.len())
            .filter(|&k| m_labels[k].level_deg == level)
            .collect();
        let mut ri: Vec<usize> = (0..r_labels.len())
            .filter(|&k| r_labels[k].level_deg == level)
            .collect();
        mi.sort_by(|&a, &b| m_labels[a].aligned_s.total_cmp(&m_labels[b].aligned_s));
        ri.sort_by(|&a, &b| r_labels[a].end_s.total_cmp(&r_labels[b].end_s));
        for (a, b) in order_preserving_matching(&mi, &ri, &m_labels, &r_labels, params.tolerance_s) {
            m_labels[a].matched = Some(b);
            r_labels[b].matched = Some(a);
        }
    }
    let mut c = Classification {
        measured: m_labels,
        reference: r_labels,
        levels: BTreeMap::new(),
    };
    for &level in levels {
        let (left, right) = c.tallies(level);
        let mut total = left;
        total.add(&right);
        c.levels.insert(
            level.to_string(),
            LevelResult {
                left: left.into(),
                right: right.into(),
                total: total.into(),
            },
        );
    }
    c
}

/// Best score so far: more pairs, then a smaller summed time difference.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Score {
    pairs: u32,
    dt_sum: f64,
}

impl Score {
    fn better_than(&self, o: &Score) -> bool {
        self.pairs > o.pairs || (self.pairs == o.pairs && self.dt_sum < o.dt_sum)
    }
}

/// The largest non-crossing pairing of `mi` (measured, in aligned-time order) with `ri`
/// (reference, in time order); returns (measured index, reference index) pairs.
fn order_preserving_matching(
    mi: &[usize],
    ri: &[usize],
    m: &[MeasuredLabel],
    r: &[ReferenceLabel],
    tolerance_s: f64,
) -> Vec<(usize, usize)> {
    let (n, k) = (mi.len(), ri.len());
    if n == 0 || k == 0 {
        return Vec::new();
    }
    let w = k + 1;
    let zero = Score { pairs: 0, dt_sum: 0.0 };
    let mut f = vec![zero; (n + 1) * w];
    // 0 = skip measured, 1 = skip reference, 2 = pair.
    let mut from = vec![0u8; (n + 1) * w];
    for a in 1..=n {
        from[a * w] = 0;
    }
    for b in 1..=k {
        from[b] = 1;
    }
    for a in 1..=n {
        let me = &m[mi[a - 1]];
        for b in 1..=k {
            let re = &r[ri[b - 1]];
            let mut best = f[(a - 1) * w + b];
            let mut dir = 0u8;
            let skip_ref = f[a * w + b - 1];
            if skip_ref.better_than(&best) {
                best = skip_ref;
                dir = 1;
            }
            let dt = (me.aligned_s - re.end_s).abs();
            if me.direction == re.direction && dt <= tolerance_s {
                let p = f[(a - 1) * w + b - 1];
                let cand = Score {
                    pairs: p.pairs + 1,
                    dt_sum: p.dt_sum + dt,
                };
                if cand.better_than(&best) {
                    best = cand;
                    dir = 2;
                }
            }
            f[a * w + b] = best;
            from[a * w + b] = dir;
        }
    }
    let mut pairs = Vec::new();
    let (mut a, mut b) = (n, k);
    while a > 0 && b > 0 {
        match from[a * w + b] {
            2 => {
                pairs.push((mi[a - 1], ri[b - 1]));
                a -= 1;
                b -= 1;
            }
            1 => b -= 1,
            _ => a -= 1,
        }
    }
    pairs.reverse();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use Direction::{Left as L, Right as R};

    fn ev(level: u32, d: Direction, end_s: f64) -> TurnEvent {
        TurnEvent {
            level_deg: level,
            direction: d,
            start_s: end_s - 1.0,
            end_s,
            angle_deg: d.sign() * (level as f64 - 5.0),
        }
    }

    /// Measured events whose aligned time equals their end time.
    fn run(measured: &[TurnEvent], reference: &[TurnEvent]) -> Classification {
        let t: Vec<f64> = measured.iter().map(|e| e.end_s).collect();
        classify(
            measured,
            &t,
            reference,
            &[90, 180, 270, 360],
            &ClassifyParams::default(),
        )
    }

    fn tally(c: &Classification, level: &str, d: Option<Direction>) -> (u32, u32, u32) {
        let l = &c.levels[level];
        let t = match d {
            Some(L) => l.left.tally,
            Some(R) => l.right.tally,
            None => l.total.tally,
        };
        (t.true_, t.false_positive, t.missed)
    }

    #[test]
    fn a_perfect_measurement_has_no_errors() {
        let refs = [ev(90, R, 10.0), ev(90, L, 20.0), ev(90, L, 30.0), ev(180, L, 30.0)];
        let meas = [ev(90, R, 10.8), ev(90, L, 19.5), ev(90, L, 31.0), ev(180, L, 31.0)];
        let c = run(&meas, &refs);
        assert_eq!(tally(&c, "90", None), (3, 0, 0));
        assert_eq!(tally(&c, "180", Some(L)), (1, 0, 0));
        assert_eq!(c.levels["90"].total.error_rate_pct, Some(0.0));
        // Nothing expected, nothing counted: no rate.
        assert_eq!(c.levels["270"].total.error_rate_pct, None);
        assert!(c.measured.iter().all(|m| m.matched.is_some()));
    }

    #[test]
    fn an_extra_event_is_a_false_positive() {
        // A door rotation counted as a left quarter turn between two right corners.
        let refs = [ev(90, R, 10.0), ev(90, R, 30.0)];
        let meas = [ev(90, R, 10.0), ev(90, L, 20.0), ev(90, R, 30.0)];
        let c = run(&meas, &refs);
        assert_eq!(tally(&c, "90", Some(R)), (2, 0, 0));
        assert_eq!(tally(&c, "90", Some(L)), (0, 1, 0));
        // eq. 5: 1 false / (1 false + 2 true).
        let rate = c.levels["90"].total.error_rate_pct.unwrap();
        assert!((rate - 100.0 / 3.0).abs() < 1e-9);
        assert_eq!(c.levels["90"].left.error_rate_pct, Some(100.0));
        assert_eq!(c.levels["90"].right.error_rate_pct, Some(0.0));
        assert_eq!(c.measured[1].matched, None);
    }

    #[test]
    fn a_missing_event_is_missed() {
        let refs = [ev(90, L, 10.0), ev(90, L, 20.0), ev(180, L, 20.0)];
        // The second corner was cut below 80°: neither the 90 nor the 180 was reached.
        let meas = [ev(90, L, 10.0)];
        let c = run(&meas, &refs);
        assert_eq!(tally(&c, "90", Some(L)), (1, 0, 1));
        assert_eq!(tally(&c, "180", Some(L)), (0, 0, 1));
        assert_eq!(c.levels["180"].total.error_rate_pct, Some(100.0));
        assert_eq!(c.reference[1].matched, None);
        assert_eq!(c.reference[0].matched, Some(0));
    }

    #[test]
    fn a_wrong_direction_is_one_false_positive_and_one_missed() {
        let refs = [ev(90, L, 10.0)];
        let meas = [ev(90, R, 10.0)];
        let c = run(&meas, &refs);
        assert_eq!(tally(&c, "90", Some(R)), (0, 1, 0));
        assert_eq!(tally(&c, "90", Some(L)), (0, 0, 1));
        assert_eq!(c.levels["90"].total.error_rate_pct, Some(100.0));
    }

    #[test]
    fn an_event_too_far_in_time_is_not_paired() {
        let refs = [ev(90, L, 10.0)];
        let meas = [ev(90, L, 10.0 + DEFAULT_TOLERANCE_S + 0.5)];
        let c = run(&meas, &refs);
        assert_eq!(tally(&c, "90", Some(L)), (0, 1, 1));
        // Within the tolerance it is.
        let meas = [ev(90, L, 10.0 + DEFAULT_TOLERANCE_S - 0.5)];
        assert_eq!(tally(&run(&meas, &refs), "90", Some(L)), (1, 0, 0));
    }

    #[test]
    fn the_left_right_order_must_match() {
        // Reference: L at 10 s, R at 12 s. Measured: R at 10.5 s, L at 11.5 s — each is near a
        // reference event of its direction, but pairing both would cross; only one pair is
        // allowed, the other measured and reference events are false.
        let refs = [ev(90, L, 10.0), ev(90, R, 12.0)];
        let meas = [ev(90, R, 10.5), ev(90, L, 11.5)];
        let c = run(&meas, &refs);
        let t = c.levels["90"].total.tally;
        assert_eq!((t.true_, t.false_positive, t.missed), (1, 1, 1));
        // The pair with the smaller time difference is kept (R: 1.5 s vs L: 1.5 s — a tie —
        // so check only that exactly one pairing exists and the other two are false).
        assert_eq!(c.measured.iter().filter(|m| m.matched.is_some()).count(), 1);
    }

    #[test]
    fn the_closest_of_two_candidates_is_chosen() {
        let refs = [ev(90, L, 10.0)];
        let meas = [ev(90, L, 8.0), ev(90, L, 10.2)];
        let c = run(&meas, &refs);
        assert_eq!(c.measured[1].matched, Some(0));
        assert_eq!(c.measured[0].matched, None);
        assert_eq!(tally(&c, "90", Some(L)), (1, 1, 0));
    }

    #[test]
    fn levels_are_classified_independently() {
        // A 180 measured where the reference has two 90s: the 90s are missed, the 180 is false.
        let refs = [ev(90, L, 10.0), ev(90, L, 14.0)];
        let meas = [ev(180, L, 14.0)];
        let c = run(&meas, &refs);
        assert_eq!(tally(&c, "90", Some(L)), (0, 0, 2));
        assert_eq!(tally(&c, "180", Some(L)), (0, 1, 0));
    }

    #[test]
    fn aligned_times_not_recording_times_are_compared() {
        let refs = [ev(90, R, 100.0)];
        // The subject got there 40 s late; the alignment says that is reference time 100.5.
        let meas = [ev(90, R, 140.0)];
        let c = classify(&meas, &[100.5], &refs, &[90], &ClassifyParams::default());
        assert_eq!(c.levels["90"].right.tally.true_, 1);
        assert_eq!(c.measured[0].aligned_s, 100.5);
        let c = classify(&meas, &[140.0], &refs, &[90], &ClassifyParams::default());
        assert_eq!(c.levels["90"].right.tally.true_, 0);
    }

    #[test]
    fn json_names_the_true_count_true() {
        let t: RatedTally = Tally {
            true_: 3,
            false_positive: 1,
            missed: 0,
        }
        .into();
        let j = serde_json::to_value(t).unwrap();
        assert_eq!(j["true"], 3);
        assert_eq!(j["error_rate_pct"], 25.0);
    }
}
