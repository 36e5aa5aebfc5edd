//! What the pipeline learns from the recording's first minutes before it streams the rest:
//! the mounting (vertical axis from mean gravity while moving), the starting gyroscope offset
//! (from rest periods) and the initial orientation (from the first second).

use super::rest::offset_from_rest;
use crate::sample::{Sample, Vec3, norm};

/// Longest prefix buffered, s (bounded memory: 300 s × 100 Hz × 88 B ≈ 2.6 MB).
pub const PREFIX_MAX_S: f64 = 300.0;
/// The prefix ends early once it holds this much movement, s (enough to see gravity while walking).
pub const PREFIX_MOVING_S: f64 = 30.0;
/// Accelerometer-norm standard deviation over a 1-s window that counts as movement, g.
pub const MOVING_ACC_STD_G: f64 = 0.05;
/// Length of data averaged for the initial orientation, s (ALGORITHM.md §3: the first second).
pub const INIT_S: f64 = 1.0;

/// Tracks 1-s windows of the prefix to tell when enough movement was seen.
#[derive(Debug, Default)]
pub struct PrefixCollector {
    pub samples: Vec<Sample>,
    win_start: usize,
    moving_s: f64,
    /// Sum of accelerometer vectors over moving windows (sensor frame, calibrated).
    moving_acc_sum: Vec3,
    moving_n: u64,
}

impl PrefixCollector {
    /// Adds a (calibrated, sensor-frame) sample; returns true when the prefix is complete.
    pub fn push(&mut self, s: Sample) -> bool {
        self.samples.push(s);
        let first = self.samples[self.win_start].t_s;
        if s.t_s - first >= 1.0 {
            let w = &self.samples[self.win_start..];
            let n = w.len() as f64;
            let mean = w.iter().map(|s| norm(s.acc_g)).sum::<f64>() / n;
            let var = w.iter().map(|s| (norm(s.acc_g) - mean).powi(2)).sum::<f64>() / n;
            if var.sqrt() > MOVING_ACC_STD_G {
                self.moving_s += s.t_s - first;
                for s in w {
                    for i in 0..3 {
                        self.moving_acc_sum[i] += s.acc_g[i];
                    }
                }
                self.moving_n += w.len() as u64;
            }
            self.win_start = self.samples.len();
        }
        let span = s.t_s - self.samples[0].t_s;
        self.moving_s >= PREFIX_MOVING_S || span >= PREFIX_MAX_S
    }

    /// Mean gravity direction for mounting detection: over moving windows when there are at
    /// least 5 s of them (a sensor lying on a table before it is worn would mislead), else over
    /// the whole prefix.
    pub fn mean_gravity(&self) -> Vec3 {
        if self.moving_s >= 5.0 && self.moving_n > 0 {
            let n = self.moving_n as f64;
            return [
                self.moving_acc_sum[0] / n,
                self.moving_acc_sum[1] / n,
                self.moving_acc_sum[2] / n,
            ];
        }
        mean_of(self.samples.iter().map(|s| s.acc_g))
    }

    /// Mean gyroscope offset over the prefix's rest periods.
    pub fn gyro_offset(&self) -> Option<(Vec3, u64)> {
        offset_from_rest(self.samples.iter().map(|s| (s.t_s, s.gyr_dps, s.acc_g)))
    }
}

/// Mean of vectors (zero for none).
pub fn mean_of(it: impl Iterator<Item = Vec3>) -> Vec3 {
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    for v in it {
        for i in 0..3 {
            sum[i] += v[i];
        }
        n += 1.0;
    }
    if n == 0.0 {
        sum
    } else {
        [sum[0] / n, sum[1] / n, sum[2] / n]
    }
}
