//! The eight turn counters (ALGORITHM.md §5): 90/180/270/360° × left/right on the unwrapped
//! heading, each a threshold with a hysteresis window.

use serde::{Deserialize, Serialize};

/// Turn direction. Left is counter-clockwise seen from above (positive heading change).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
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
pub struct CounterParams {
    pub levels: Vec<LevelParams>,
}

/// The four levels of the paper.
pub const LEVELS_DEG: [u32; 4] = [90, 180, 270, 360];

impl Default for CounterParams {
    fn default() -> Self {
        Self {
            levels: LEVELS_DEG
                .iter()
                .map(|&l| LevelParams {
                    level_deg: l,
                    threshold_deg: l as f64 - 10.0,
                    hysteresis_deg: l as f64 * 2.0 / 9.0,
                })
                .collect(),
        }
    }
}

/// A counted turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// One of the eight counters.
#[derive(Debug, Clone, Copy)]
struct Counter {
    level: LevelParams,
    direction: Direction,
    origin_deg: f64,
    origin_t_s: f64,
    peak_deg: f64,
}

impl Counter {
    #[inline]
    fn reset_at(&mut self, t_s: f64, theta: f64) {
        self.origin_deg = theta;
        self.origin_t_s = t_s;
        self.peak_deg = 0.0;
    }

    #[inline]
    fn push(&mut self, t_s: f64, theta: f64) -> Option<TurnEvent> {
        let d = self.direction.sign();
        let a = d * (theta - self.origin_deg);
        if a < 0.0 {
            self.reset_at(t_s, theta);
            return None;
        }
        if a > self.peak_deg {
            self.peak_deg = a;
        }
        if a >= self.level.threshold_deg {
            let ev = TurnEvent {
                level_deg: self.level.level_deg,
                direction: self.direction,
                start_s: self.origin_t_s,
                end_s: t_s,
                angle_deg: theta - self.origin_deg,
            };
            self.reset_at(t_s, theta);
            Some(ev)
        } else {
            if self.peak_deg - a >= self.level.hysteresis_deg {
                self.reset_at(t_s, theta);
            }
            None
        }
    }
}

/// The eight counters together. Feed heading samples in time order.
#[derive(Debug, Clone)]
pub struct TurnCounters {
    counters: Vec<Counter>,
    started: bool,
}

impl TurnCounters {
    pub fn new(params: &CounterParams) -> Self {
        let mut counters = Vec::with_capacity(params.levels.len() * 2);
        for level in &params.levels {
            for direction in [Direction::Left, Direction::Right] {
                counters.push(Counter {
                    level: *level,
                    direction,
                    origin_deg: 0.0,
                    origin_t_s: 0.0,
                    peak_deg: 0.0,
                });
            }
        }
        Self {
            counters,
            started: false,
        }
    }

    /// Forget all turns in progress; the next sample becomes every counter's origin
    /// (at a segment start, or after a gap).
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// Feeds one heading sample; events completed at this sample are appended to `out`
    /// in level order (90 before 180 …), left before right.
    #[inline]
    pub fn push(&mut self, t_s: f64, heading_deg: f64, out: &mut Vec<TurnEvent>) {
        if !self.started {
            for c in &mut self.counters {
                c.reset_at(t_s, heading_deg);
            }
            self.started = true;
            return;
        }
        for c in &mut self.counters {
            if let Some(ev) = c.push(t_s, heading_deg) {
                out.push(ev);
            }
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
