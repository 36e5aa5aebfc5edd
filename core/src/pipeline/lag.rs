//! A short delay line between the orientation filter and everything that consumes its output
//! (heading, heading series, observer, walking detection, counters).
//!
//! Why: the filter is one long dependency chain — each step needs the previous step's
//! quaternion — so a sample costs the chain's latency, not its operation count. The heading and
//! counters of a sample need that sample's quaternion, and the processor retires instructions in
//! order: when they run right after the step that produced the quaternion they wait for it and
//! the next filter step queues up behind them. Run [`LAG`] samples behind the filter, they find
//! their quaternion long computed and overlap with the filter's chain. Measured on the 2-core
//! machine (fusion IMU + heading + counters on the bench day): ~8 → ~11–13 M samples/s.
//! Results are identical: the same operations in the same order, only later.

use crate::orientation::Quaternion;
use crate::sample::Vec3;

/// Samples the consumers run behind the filter (8: measured best of 4, 8, 16).
pub(super) const LAG: usize = 8;

/// One filtered sample on its way to the consumers.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Filtered {
    pub t_s: f64,
    /// The filter's orientation after this sample.
    pub q: Quaternion,
    /// Body-frame accelerometer (g) and offset-corrected gyroscope (°/s), for walking detection.
    pub acc_g: Vec3,
    pub gyr_dps: Vec3,
    /// The filter restarted at this sample: the heading must not integrate across it.
    pub break_heading: bool,
    /// Turns in progress are void at this sample (gap without ambulation, mounting change).
    pub reset_counters: bool,
}

/// A fixed ring of [`LAG`] samples (no allocation).
#[derive(Debug, Clone, Default)]
pub(super) struct DelayLine {
    ring: [Filtered; LAG],
    /// Index of the oldest sample.
    head: usize,
    len: usize,
}

impl DelayLine {
    /// Adds `f`; returns the sample [`LAG`] places before it once the line is full.
    #[inline(always)]
    pub fn push(&mut self, f: Filtered) -> Option<Filtered> {
        if self.len < LAG {
            self.ring[(self.head + self.len) % LAG] = f;
            self.len += 1;
            return None;
        }
        let out = std::mem::replace(&mut self.ring[self.head], f);
        self.head = (self.head + 1) % LAG;
        Some(out)
    }

    /// Removes the oldest sample (draining at the end of the input).
    pub fn pop(&mut self) -> Option<Filtered> {
        if self.len == 0 {
            return None;
        }
        let out = self.ring[self.head];
        self.head = (self.head + 1) % LAG;
        self.len -= 1;
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delivers_every_sample_in_order_lag_behind() {
        let mut d = DelayLine::default();
        let mut got = Vec::new();
        for i in 0..50 {
            let f = Filtered {
                t_s: i as f64,
                ..Default::default()
            };
            if let Some(o) = d.push(f) {
                assert_eq!(o.t_s, (i - LAG as i32) as f64);
                got.push(o.t_s);
            }
        }
        while let Some(o) = d.pop() {
            got.push(o.t_s);
        }
        assert_eq!(got, (0..50).map(|i| i as f64).collect::<Vec<_>>());
    }
}
