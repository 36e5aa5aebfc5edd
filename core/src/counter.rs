//! The eight turn counters (ALGORITHM.md §5): 90/180/270/360° × left/right on the unwrapped
//! heading, each a threshold with a hysteresis window.
//!
//! One counter (direction `d` = +1 left, −1 right; threshold `T`, hysteresis `H`) keeps an
//! origin θ₀ and a peak P:
//!
//! ```text
//! a = d · (θ − θ₀)                  angle turned in this counter's direction since θ₀
//! if a < 0:       θ₀ = θ; P = 0     the origin follows the heading while it moves the other way
//! P = max(P, a)
//! if a ≥ T:       emit; θ₀ = θ; P = 0
//! elif P − a ≥ H: θ₀ = θ; P = 0     reversed through the hysteresis window: the turn is void
//! ```
//!
//! Consequences (tested below and in `core/tests/counter_props.rs`): a 360° left turn emits
//! four 90° events, two 180°, one 270° and one 360° (at up to 10° per sample: each event
//! restarts its counter where the threshold was crossed, so overshoot accumulates); sway within
//! ±10° emits nothing; a right corner followed by a left one cut short to 80–89° counts one of
//! each. A sample whose heading is NaN changes no state.

use serde::{Deserialize, Serialize};

/// Turn direction. Left is counter-clockwise seen from above (positive heading change).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Left,
    Right,
}

impl Direction {
    /// +1 for left, −1 for right: the sign of the heading change.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Left => 1.0,
            Direction::Right => -1.0,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Direction::Left => "left",
            Direction::Right => "right",
        }
    }
    pub fn opposite(self) -> Direction {
        match self {
            Direction::Left => Direction::Right,
            Direction::Right => Direction::Left,
        }
    }
}

/// One counter level's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct LevelParams {
    /// Nominal turn size, degrees (90, 180, 270, 360).
    pub level_deg: u32,
    /// Angle that must be reached to emit an event (default level − 10°).
    pub threshold_deg: f64,
    /// Reversal that voids a turn in progress (default 20/40/60/80°).
    pub hysteresis_deg: f64,
}

/// Parameters of all counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct CounterParams {
    pub levels: Vec<LevelParams>,
}

/// The four levels of the paper.
pub const LEVELS_DEG: [u32; 4] = [90, 180, 270, 360];

/// Default threshold margin below the level, degrees: `T = L − 10°`.
pub const DEFAULT_THRESHOLD_MARGIN_DEG: f64 = 10.0;

/// Default hysteresis as a fraction of the level: `H = 2L/9` = 20, 40, 60, 80°.
pub const DEFAULT_HYSTERESIS_FRACTION: f64 = 2.0 / 9.0;

impl Default for CounterParams {
    fn default() -> Self {
        Self {
            levels: LEVELS_DEG
                .iter()
                .map(|&l| LevelParams {
                    level_deg: l,
                    threshold_deg: l as f64 - DEFAULT_THRESHOLD_MARGIN_DEG,
                    hysteresis_deg: l as f64 * DEFAULT_HYSTERESIS_FRACTION,
                })
                .collect(),
        }
    }
}

impl CounterParams {
    /// Checks that every threshold and hysteresis is finite and positive and that levels are
    /// not repeated; the error names the offending level and field.
    pub fn validate(&self) -> Result<(), String> {
        if self.levels.is_empty() {
            return Err("counter parameters: no levels".into());
        }
        for (i, l) in self.levels.iter().enumerate() {
            for (name, v) in [("threshold_deg", l.threshold_deg), ("hysteresis_deg", l.hysteresis_deg)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(format!(
                        "counter level {}°: {name} = {v} (must be a finite number > 0)",
                        l.level_deg
                    ));
                }
            }
            if self.levels[..i].iter().any(|o| o.level_deg == l.level_deg) {
                return Err(format!("counter level {}° given twice", l.level_deg));
            }
        }
        Ok(())
    }
}

/// A counted turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct TurnEvent {
    pub level_deg: u32,
    pub direction: Direction,
    /// Time the counter's origin was set (the turn began), seconds.
    pub start_s: f64,
    /// Time the threshold was reached, seconds.
    pub end_s: f64,
    /// Heading change from start to end, degrees, signed: positive = left.
    pub angle_deg: f64,
}

/// Counters per bank: the paper's four levels × two directions fill one bank exactly.
const LANES: usize = 8;

/// Up to [`LANES`] counters side by side (structure of arrays), so one heading sample updates
/// them all without a data-dependent branch: the restart decision is a select, and only the
/// rare emission takes a (cold) branch. Unused lanes have infinite threshold and hysteresis
/// and never emit.
#[derive(Debug, Clone)]
struct Bank {
    /// +1 left, −1 right.
    sign: [f64; LANES],
    threshold_deg: [f64; LANES],
    hysteresis_deg: [f64; LANES],
    /// θ₀ of each counter.
    origin_deg: [f64; LANES],
    /// Time θ₀ was set, s.
    origin_t_s: [f64; LANES],
    /// P of each counter (≥ 0).
    peak_deg: [f64; LANES],
    level_deg: [u32; LANES],
    direction: [Direction; LANES],
    used: usize,
}

// Lane loops index several parallel arrays at once; iterator zips of five arrays would hide
// the lane-by-lane rule that the loops transcribe.
#[allow(clippy::needless_range_loop)]
impl Bank {
    fn new(counters: &[(LevelParams, Direction)]) -> Self {
        debug_assert!(counters.len() <= LANES);
        let mut b = Bank {
            sign: [1.0; LANES],
            threshold_deg: [f64::INFINITY; LANES],
            hysteresis_deg: [f64::INFINITY; LANES],
            origin_deg: [0.0; LANES],
            origin_t_s: [0.0; LANES],
            peak_deg: [0.0; LANES],
            level_deg: [0; LANES],
            direction: [Direction::Left; LANES],
            used: counters.len(),
        };
        for (i, (level, direction)) in counters.iter().enumerate() {
            b.sign[i] = direction.sign();
            b.threshold_deg[i] = level.threshold_deg;
            b.hysteresis_deg[i] = level.hysteresis_deg;
            b.level_deg[i] = level.level_deg;
            b.direction[i] = *direction;
        }
        b
    }

    fn start(&mut self, t_s: f64, theta: f64) {
        self.origin_deg = [theta; LANES];
        self.origin_t_s = [t_s; LANES];
        self.peak_deg = [0.0; LANES];
    }

    /// One step of the rule in the module documentation for every lane. The three restart
    /// conditions are folded into one (a < 0 restarts with P = 0 whatever the other tests say,
    /// so their order does not matter). A NaN heading fails every comparison: no change.
    #[inline(always)]
    fn push(&mut self, t_s: f64, theta: f64, out: &mut Vec<TurnEvent>) {
        let mut a = [0.0; LANES];
        let mut any_emit = false;
        for i in 0..LANES {
            a[i] = self.sign[i] * (theta - self.origin_deg[i]);
            any_emit |= a[i] >= self.threshold_deg[i];
        }
        if any_emit {
            self.emit(&a, t_s, theta, out);
        }
        for i in 0..LANES {
            let p = self.peak_deg[i];
            let peak = if a[i] > p { a[i] } else { p };
            let restart = (a[i] >= self.threshold_deg[i]) | (a[i] < 0.0) | (peak - a[i] >= self.hysteresis_deg[i]);
            self.origin_deg[i] = if restart { theta } else { self.origin_deg[i] };
            self.origin_t_s[i] = if restart { t_s } else { self.origin_t_s[i] };
            self.peak_deg[i] = if restart { 0.0 } else { peak };
        }
    }

    #[cold]
    #[inline(never)]
    fn emit(&self, a: &[f64; LANES], t_s: f64, theta: f64, out: &mut Vec<TurnEvent>) {
        for i in 0..self.used {
            if a[i] >= self.threshold_deg[i] {
                out.push(TurnEvent {
                    level_deg: self.level_deg[i],
                    direction: self.direction[i],
                    start_s: self.origin_t_s[i],
                    end_s: t_s,
                    angle_deg: theta - self.origin_deg[i],
                });
            }
        }
    }
}

/// The eight counters together. Feed heading samples in time order.
#[derive(Debug, Clone)]
pub struct TurnCounters {
    banks: Vec<Bank>,
    started: bool,
}

impl TurnCounters {
    /// Counters for every level in `params` (left and right each). Call
    /// [`CounterParams::validate`] first on parameters that come from users.
    pub fn new(params: &CounterParams) -> Self {
        let all: Vec<(LevelParams, Direction)> = params
            .levels
            .iter()
            .flat_map(|l| [(*l, Direction::Left), (*l, Direction::Right)])
            .collect();
        Self {
            banks: all.chunks(LANES).map(Bank::new).collect(),
            started: false,
        }
    }

    /// Forget all turns in progress; the next sample becomes every counter's origin
    /// (at a segment start, or after a gap).
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// Feeds one heading sample; events completed at this sample are appended to `out`
    /// in level order (as given in the parameters), left before right.
    #[inline(always)]
    pub fn push(&mut self, t_s: f64, heading_deg: f64, out: &mut Vec<TurnEvent>) {
        if !self.started {
            if heading_deg.is_nan() {
                return;
            }
            for b in &mut self.banks {
                b.start(t_s, heading_deg);
            }
            self.started = true;
            return;
        }
        for b in &mut self.banks {
            b.push(t_s, heading_deg, out);
        }
    }
}

/// Counts turns over a whole heading series (times in s, heading in degrees).
pub fn count_turns(t_s: &[f64], heading_deg: &[f64], params: &CounterParams) -> Vec<TurnEvent> {
    let mut counters = TurnCounters::new(params);
    let mut out = Vec::new();
    for (&t, &h) in t_s.iter().zip(heading_deg) {
        counters.push(t, h, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A heading series at 50 Hz through the given waypoints (degrees), moving at most
    /// `step_deg` per sample, holding each waypoint for `hold` samples.
    fn path(waypoints: &[f64], step_deg: f64, hold: usize) -> (Vec<f64>, Vec<f64>) {
        let mut h = vec![waypoints[0]];
        for w in waypoints.windows(2) {
            let n = ((w[1] - w[0]).abs() / step_deg).ceil().max(1.0) as usize;
            h.extend((1..=n).map(|i| w[0] + (w[1] - w[0]) * i as f64 / n as f64));
            h.extend(std::iter::repeat_n(w[1], hold));
        }
        let t = (0..h.len()).map(|i| i as f64 * 0.02).collect();
        (t, h)
    }

    fn counts(events: &[TurnEvent]) -> Vec<(u32, Direction, usize)> {
        let mut v = Vec::new();
        for l in LEVELS_DEG {
            for d in [Direction::Left, Direction::Right] {
                let n = events.iter().filter(|e| e.level_deg == l && e.direction == d).count();
                if n > 0 {
                    v.push((l, d, n));
                }
            }
        }
        v
    }

    use Direction::{Left, Right};

    #[test]
    fn full_left_turn_counts_4_2_1_1() {
        let (t, h) = path(&[0.0, 360.0], 2.0, 10);
        let ev = count_turns(&t, &h, &CounterParams::default());
        assert_eq!(
            counts(&ev),
            vec![(90, Left, 4), (180, Left, 2), (270, Left, 1), (360, Left, 1)]
        );
        // Events carry their level's angle at least, start before end, signed positive.
        for e in &ev {
            assert!(e.angle_deg >= e.level_deg as f64 - 10.0 && e.start_s < e.end_s, "{e:?}");
        }
        // The 90° events tile the turn: each starts where the previous ended.
        let q: Vec<_> = ev.iter().filter(|e| e.level_deg == 90).collect();
        for w in q.windows(2) {
            assert_eq!(w[1].start_s, w[0].end_s);
        }
    }

    /// The speed limit of the 4/2/1/1 rule: at 25° per sample (1250°/s at 50 Hz) the 90°
    /// counter restarts at 100°, 200°, 300° and so sees only three quarter turns in 360°.
    #[test]
    fn overshoot_beyond_ten_degrees_per_sample_can_lose_a_quarter_turn() {
        let (t, h) = path(&[0.0, 360.0], 25.0, 0);
        let ev = count_turns(&t, &h, &CounterParams::default());
        assert_eq!(counts(&ev)[0], (90, Left, 3));
    }

    #[test]
    fn full_right_turn_counts_4_2_1_1() {
        let (t, h) = path(&[30.0, -330.0], 3.0, 0);
        let ev = count_turns(&t, &h, &CounterParams::default());
        assert_eq!(
            counts(&ev),
            vec![(90, Right, 4), (180, Right, 2), (270, Right, 1), (360, Right, 1)]
        );
        assert!(ev.iter().all(|e| e.angle_deg < 0.0));
    }

    #[test]
    fn sway_of_ten_degrees_counts_nothing() {
        // Straight gait with ±10° trunk sway at stride frequency (1 Hz) for a minute.
        let t: Vec<f64> = (0..3000).map(|i| i as f64 * 0.02).collect();
        let h: Vec<f64> = t
            .iter()
            .map(|&t| 45.0 + 10.0 * (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        assert!(count_turns(&t, &h, &CounterParams::default()).is_empty());
    }

    #[test]
    fn right_corner_then_short_left_corner_counts_one_each() {
        for short in [80.0, 82.5, 85.0, 89.0] {
            let (t, h) = path(&[0.0, -90.0, -90.0 + short], 1.5, 25);
            let ev = count_turns(&t, &h, &CounterParams::default());
            assert_eq!(
                counts(&ev),
                vec![(90, Left, 1), (90, Right, 1)],
                "left corner of {short}°"
            );
            assert_eq!(ev[0].direction, Right, "right first");
        }
    }

    #[test]
    fn a_turn_short_of_the_threshold_is_not_counted() {
        let (t, h) = path(&[0.0, 79.0, 0.0], 1.0, 10);
        assert!(count_turns(&t, &h, &CounterParams::default()).is_empty());
    }

    /// Reversing through the hysteresis window voids a turn in progress: 70° left, back 25°
    /// (> 20°), then 60° left again reaches 105° from the start but only 60° since the void.
    #[test]
    fn hysteresis_voids_a_turn_in_progress() {
        let (t, h) = path(&[0.0, 70.0, 45.0, 105.0], 1.0, 5);
        assert!(
            count_turns(&t, &h, &CounterParams::default())
                .iter()
                .all(|e| e.level_deg != 90)
        );
        // Back only 15° (< 20°): the turn survives and completes.
        let (t, h) = path(&[0.0, 70.0, 55.0, 105.0], 1.0, 5);
        let ev = count_turns(&t, &h, &CounterParams::default());
        assert_eq!(counts(&ev), vec![(90, Left, 1)]);
        assert_eq!(ev[0].start_s, 0.0);
    }

    #[test]
    fn reset_forgets_turns_in_progress() {
        let (t, h) = path(&[0.0, 70.0, 100.0], 1.0, 0);
        let split = h.iter().position(|&x| x >= 70.0).unwrap();
        let mut c = TurnCounters::new(&CounterParams::default());
        let mut out = Vec::new();
        for i in 0..split {
            c.push(t[i], h[i], &mut out);
        }
        c.reset();
        for i in split..h.len() {
            c.push(t[i], h[i], &mut out);
        }
        assert!(out.is_empty(), "{out:?}");
        // Without the reset the turn is counted.
        assert_eq!(
            counts(&count_turns(&t, &h, &CounterParams::default())),
            vec![(90, Left, 1)]
        );
    }

    #[test]
    fn nan_headings_change_nothing() {
        let (t, h) = path(&[0.0, 100.0, -100.0], 2.0, 3);
        let clean = count_turns(&t, &h, &CounterParams::default());
        let mut dirty = h.clone();
        dirty.insert(0, f64::NAN);
        for i in (5..dirty.len()).step_by(7) {
            dirty[i] = f64::NAN;
        }
        // NaN samples are dropped from the clean run's point of view: compare on the samples
        // that survive.
        let t2: Vec<f64> = (0..dirty.len()).map(|i| i as f64).collect();
        let kept: Vec<(f64, f64)> = t2
            .iter()
            .copied()
            .zip(dirty.iter().copied())
            .filter(|p| !p.1.is_nan())
            .collect();
        let (kt, kh): (Vec<f64>, Vec<f64>) = kept.into_iter().unzip();
        let a = count_turns(&t2, &dirty, &CounterParams::default());
        let b = count_turns(&kt, &kh, &CounterParams::default());
        assert_eq!(a, b);
        assert!(!clean.is_empty() && a.iter().all(|e| e.angle_deg.is_finite()));
    }

    #[test]
    fn thresholds_and_hystereses_are_parameters() {
        let params = CounterParams {
            levels: vec![LevelParams {
                level_deg: 45,
                threshold_deg: 40.0,
                hysteresis_deg: 5.0,
            }],
        };
        assert!(params.validate().is_ok());
        let (t, h) = path(&[0.0, 90.0], 1.0, 0);
        let ev = count_turns(&t, &h, &params);
        assert_eq!(ev.len(), 2);
        assert!(ev.iter().all(|e| e.level_deg == 45 && e.direction == Left));
        // A 6° reversal exceeds H = 5°: the turn in progress is void, the rest is too short.
        let (t, h) = path(&[0.0, 30.0, 24.0, 50.0], 1.0, 0);
        assert!(
            count_turns(&t, &h, &params).is_empty(),
            "6° reversal voids the 45° turn"
        );
    }

    #[test]
    fn defaults_are_the_papers_and_validation_names_the_field() {
        let p = CounterParams::default();
        let got: Vec<_> = p
            .levels
            .iter()
            .map(|l| (l.level_deg, l.threshold_deg, l.hysteresis_deg))
            .collect();
        assert_eq!(
            got,
            vec![
                (90, 80.0, 20.0),
                (180, 170.0, 40.0),
                (270, 260.0, 60.0),
                (360, 350.0, 80.0)
            ]
        );
        assert!(p.validate().is_ok());
        let mut bad = p.clone();
        bad.levels[2].hysteresis_deg = f64::NAN;
        let e = bad.validate().unwrap_err();
        assert!(e.contains("270") && e.contains("hysteresis_deg"), "{e}");
        let mut bad = p.clone();
        bad.levels[0].threshold_deg = 0.0;
        assert!(bad.validate().unwrap_err().contains("threshold_deg"));
        let mut bad = p;
        bad.levels[3].level_deg = 90;
        assert!(bad.validate().unwrap_err().contains("twice"));
        assert!(CounterParams { levels: vec![] }.validate().is_err());
    }
}
