//! What the pipeline learns from the recording's first minutes before it streams the rest:
//! the mounting (vertical axis from mean gravity while moving), the starting gyroscope offset
//! (from rest periods) and the initial orientation (from the first second).

use super::rest::offset_from_rest;
use crate::sample::{Sample, Vec3, norm};

/// Longest prefix buffered, s (bounded memory: 300 s × 100 Hz × 88 B ≈ 2.6 MB).
pub const PREFIX_MAX_S: f64 = 300.0;
/// The prefix ends early once it holds this much movement, s (enough to see gravity while walking).
pub const PREFIX_MOVING_S: f64 = 30.0;
/// The prefix also ends after this many samples (300 s at 666 Hz; 17.6 MB of samples), so a
/// time column in the wrong unit (hours labelled seconds: 300 "s" would be days of data)
/// cannot make it buffer the whole recording. Loggers at up to 666 Hz never reach it.
pub const PREFIX_MAX_SAMPLES: usize = 200_000;
/// Accelerometer-norm standard deviation over a 1-s window that counts as movement, g.
pub const MOVING_ACC_STD_G: f64 = 0.05;
/// Movement needed before the moving windows alone decide the mounting, s.
pub const MIN_MOVING_FOR_MOUNTING_S: f64 = 5.0;
/// Length of data averaged for the initial orientation, s (ALGORITHM.md §3: the first second).
pub const INIT_S: f64 = 1.0;

/// Mean gravity over 1-s windows in which the body moves (accelerometer-norm standard deviation
/// above [`MOVING_ACC_STD_G`]), accumulated sample by sample without buffering.
///
/// Why "while moving": a sensor lying on a table, or a participant lying in bed, shows gravity
/// along the wrong body axis; while walking the trunk is upright. The prefix uses it for the
/// first decision, and the pipeline keeps it running when the prefix held too little movement
/// (a recording that starts at night), to re-decide once enough movement has been seen.
#[derive(Debug, Default, Clone)]
pub struct MovingGravity {
    win_first_t: Option<f64>,
    win_n: f64,
    win_norm_sum: f64,
    win_norm_sq_sum: f64,
    win_acc_sum: Vec3,
    /// Movement seen so far, s.
    pub moving_s: f64,
    /// Sum of accelerometer vectors over moving windows (sensor frame, calibrated), g.
    moving_acc_sum: Vec3,
    moving_n: u64,
}

impl MovingGravity {
    /// Adds one calibrated, sensor-frame sample; returns true when it closed a moving window.
    #[inline]
    pub fn push(&mut self, t_s: f64, acc_g: Vec3) -> bool {
        let first = *self.win_first_t.get_or_insert(t_s);
        let mut closed_moving = false;
        if t_s - first >= 1.0 {
            // The window is [first, t_s): this sample starts the next one (as a block of
            // samples would be split), so windows tile the recording without overlap.
            let n = self.win_n;
            if n > 0.0 {
                let mean = self.win_norm_sum / n;
                let var = (self.win_norm_sq_sum / n - mean * mean).max(0.0);
                if var.sqrt() > MOVING_ACC_STD_G {
                    self.moving_s += t_s - first;
                    for i in 0..3 {
                        self.moving_acc_sum[i] += self.win_acc_sum[i];
                    }
                    self.moving_n += n as u64;
                    closed_moving = true;
                }
            }
            self.win_first_t = Some(t_s);
            self.win_n = 0.0;
            self.win_norm_sum = 0.0;
            self.win_norm_sq_sum = 0.0;
            self.win_acc_sum = [0.0; 3];
        }
        let a = norm(acc_g);
        self.win_n += 1.0;
        self.win_norm_sum += a;
        self.win_norm_sq_sum += a * a;
        for i in 0..3 {
            self.win_acc_sum[i] += acc_g[i];
        }
        closed_moving
    }

    /// Mean accelerometer vector over the moving windows, or None before any.
    pub fn mean(&self) -> Option<Vec3> {
        (self.moving_n > 0).then(|| {
            let n = self.moving_n as f64;
            [
                self.moving_acc_sum[0] / n,
                self.moving_acc_sum[1] / n,
                self.moving_acc_sum[2] / n,
            ]
        })
    }
}

/// Buffers the prefix and tracks its movement to tell when it is complete.
#[derive(Debug, Default)]
pub struct PrefixCollector {
    pub samples: Vec<Sample>,
    pub moving: MovingGravity,
}

impl PrefixCollector {
    /// Adds a (calibrated, sensor-frame) sample; returns true when the prefix is complete.
    pub fn push(&mut self, s: Sample) -> bool {
        self.samples.push(s);
        self.moving.push(s.t_s, s.acc_g);
        let span = s.t_s - self.samples[0].t_s;
        self.moving.moving_s >= PREFIX_MOVING_S || span >= PREFIX_MAX_S || self.samples.len() >= PREFIX_MAX_SAMPLES
    }

    /// Mean gravity direction for mounting detection: over moving windows when there are at
    /// least [`MIN_MOVING_FOR_MOUNTING_S`] of them (a sensor lying on a table before it is worn
    /// would mislead), else over the whole prefix.
    /// Mean gravity over the moving windows, once there are [`MIN_MOVING_FOR_MOUNTING_S`] of
    /// them (`None` before: a still prefix says nothing about how the sensor is worn).
    pub fn moving_gravity(&self) -> Option<Vec3> {
        self.moving
            .mean()
            .filter(|_| self.moving.moving_s >= MIN_MOVING_FOR_MOUNTING_S)
    }

    pub fn mean_gravity(&self) -> Vec3 {
        match self.moving.mean() {
            Some(m) if self.moving.moving_s >= MIN_MOVING_FOR_MOUNTING_S => m,
            _ => mean_of(self.samples.iter().map(|s| s.acc_g)),
        }
    }

    /// True when the mounting decided from this prefix rests on less movement than a complete
    /// prefix holds, so the pipeline should keep watching and re-decide later.
    pub fn mounting_is_provisional(&self) -> bool {
        self.moving.moving_s < PREFIX_MOVING_S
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
