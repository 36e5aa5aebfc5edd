//! Rest (quiet) periods and the gyroscope zero-rate offset measured in them.
//!
//! A MEMS gyroscope reads a few tenths of a °/s when still (the shared lower-back sample: ~0.45
//! °/s on x), which integrates to tens of degrees in minutes. A worn sensor is never perfectly
//! still — quiet standing or sitting sways the trunk by about a degree per second — but that
//! sway averages out over many quiet windows while the offset does not. So the offset is the
//! robust average (median at the start, then a slow running mean) of 1-second windows in which
//! the gyroscope varies little and the accelerometer norm is steady.

use crate::sample::{Vec3, norm};

/// Window length for rest detection, s.
pub const REST_WINDOW_S: f64 = 1.0;
/// Largest per-axis gyroscope standard deviation in a rest window, °/s. Measured on the shared
/// lower-back sample: quiet standing/sitting 0.3–1.4 °/s, walking and turning ≥ 3 °/s.
pub const REST_GYRO_STD_DPS: f64 = 1.5;
/// Largest accelerometer-norm standard deviation in a rest window, g (quiet: ≤ 0.008 g on the
/// shared sample; gait ≥ 0.05 g).
pub const REST_ACC_STD_G: f64 = 0.01;
/// Largest mean |gyro| accepted from one window, °/s (the paper's worst uncalibrated bias is
/// 2.4 °/s); a steadier, faster rate is a slow rotation, not an offset.
pub const REST_MAX_OFFSET_DPS: f64 = 5.0;
/// Once an offset is known, a window whose mean differs from it by more than this (°/s) is a
/// slow rotation (turning on a chair), not the offset: real offsets drift slowly.
pub const REST_MAX_JUMP_DPS: f64 = 1.5;
/// Memory of the running mean, in rest windows: the offset follows drift over ~this many
/// seconds of rest while averaging out body sway.
pub const REST_MEMORY_WINDOWS: f64 = 120.0;

#[derive(Debug, Clone, Copy, Default)]
struct Window {
    t0_s: f64,
    n: u32,
    gyr_sum: Vec3,
    gyr_sq: Vec3,
    acc_sum: f64,
    acc_sq: f64,
}

impl Window {
    /// The window's mean gyroscope reading when it is a rest window.
    fn rest_mean(&self) -> Option<Vec3> {
        if self.n < 5 {
            return None;
        }
        let n = self.n as f64;
        let mean = [self.gyr_sum[0] / n, self.gyr_sum[1] / n, self.gyr_sum[2] / n];
        for (i, m) in mean.iter().enumerate() {
            if self.gyr_sq[i] / n - m * m > REST_GYRO_STD_DPS * REST_GYRO_STD_DPS {
                return None;
            }
        }
        let am = self.acc_sum / n;
        if self.acc_sq / n - am * am > REST_ACC_STD_G * REST_ACC_STD_G {
            return None;
        }
        (norm(mean) <= REST_MAX_OFFSET_DPS).then_some(mean)
    }
}

/// Streams samples in 1-second windows.
#[derive(Debug, Clone, Default)]
pub struct RestDetector {
    win: Window,
}

impl RestDetector {
    /// Feeds one sample (gyro °/s, accelerometer g). Returns `None` while a window fills; at
    /// each window's end `Some(Some(mean_gyro))` for a rest window, else `Some(None)`.
    #[inline]
    pub fn push(&mut self, t_s: f64, gyr_dps: Vec3, acc_g: Vec3) -> Option<Option<Vec3>> {
        if self.win.n == 0 {
            self.win.t0_s = t_s;
        }
        let w = &mut self.win;
        w.n += 1;
        for i in 0..3 {
            w.gyr_sum[i] += gyr_dps[i];
            w.gyr_sq[i] += gyr_dps[i] * gyr_dps[i];
        }
        let a = norm(acc_g);
        w.acc_sum += a;
        w.acc_sq += a * a;
        if t_s - w.t0_s < REST_WINDOW_S {
            return None;
        }
        Some(std::mem::take(&mut self.win).rest_mean())
    }

    /// Forget the window in progress (after a gap).
    pub fn break_continuity(&mut self) {
        self.win = Window::default();
    }
}

/// The run-time offset: starts from an initial estimate and follows rest windows.
#[derive(Debug, Clone)]
pub struct GyroOffset {
    pub current_dps: Vec3,
    pub initial_dps: Vec3,
    /// Largest `|current_dps|` so far (kept here, where the offset changes once per rest
    /// window, rather than taken per sample: a square root per sample for a summary figure).
    pub max_norm_dps: f64,
    /// Rest windows that contributed.
    windows: u64,
    detector: RestDetector,
}

impl GyroOffset {
    /// `initial`: the offset and the number of rest windows it came from.
    pub fn new(initial: Option<(Vec3, u64)>) -> Self {
        let (v, n) = initial.unwrap_or(([0.0; 3], 0));
        Self {
            current_dps: v,
            initial_dps: v,
            max_norm_dps: norm(v),
            windows: n,
            detector: RestDetector::default(),
        }
    }

    /// Rest windows used so far.
    pub fn rest_windows(&self) -> u64 {
        self.windows
    }

    pub fn break_continuity(&mut self) {
        self.detector.break_continuity();
    }

    /// Feeds a calibrated sensor-frame sample; updates the offset at rest.
    #[inline]
    pub fn push(&mut self, t_s: f64, gyr_dps: Vec3, acc_g: Vec3) {
        if let Some(Some(m)) = self.detector.push(t_s, gyr_dps, acc_g) {
            let c = self.current_dps;
            if self.windows == 0 {
                self.current_dps = m;
                self.windows = 1;
            } else if norm([m[0] - c[0], m[1] - c[1], m[2] - c[2]]) <= REST_MAX_JUMP_DPS {
                self.windows += 1;
                let k = 1.0 / (self.windows as f64).min(REST_MEMORY_WINDOWS);
                for i in 0..3 {
                    self.current_dps[i] += (m[i] - c[i]) * k;
                }
            }
            self.max_norm_dps = self.max_norm_dps.max(norm(self.current_dps));
        }
    }
}

/// Per-axis median of the rest windows' means over a stretch of samples (the recording's first
/// minutes), and how many windows it used; `None` without any rest window. The median resists
/// the occasional slow rotation that passes as rest.
pub fn offset_from_rest(samples: impl Iterator<Item = (f64, Vec3, Vec3)>) -> Option<(Vec3, u64)> {
    let mut det = RestDetector::default();
    let mut means: Vec<Vec3> = Vec::new();
    for (t, g, a) in samples {
        if let Some(Some(m)) = det.push(t, g, a) {
            means.push(m);
        }
    }
    if means.is_empty() {
        return None;
    }
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        let mut axis: Vec<f64> = means.iter().map(|m| m[i]).collect();
        axis.sort_by(f64::total_cmp);
        let k = axis.len();
        *o = if k % 2 == 1 {
            axis[k / 2]
        } else {
            0.5 * (axis[k / 2 - 1] + axis[k / 2])
        };
    }
    Some((out, means.len() as u64))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(t0: f64, n: usize, offset: Vec3) -> Vec<(f64, Vec3, Vec3)> {
        (0..n)
            .map(|i| {
                let noise = 0.6 * ((i * 7919 % 13) as f64 / 13.0 - 0.5);
                (
                    t0 + i as f64 * 0.01,
                    [offset[0] + noise, offset[1] - noise, offset[2]],
                    [0.0, 0.0, 1.0],
                )
            })
            .collect()
    }

    #[test]
    fn finds_offset_in_rest_and_ignores_motion() {
        let mut samples = still(0.0, 500, [0.45, -0.1, 0.2]);
        for i in 500..1000 {
            let t = i as f64 * 0.01;
            samples.push((
                t,
                [30.0 * (t * 3.0).sin(), 0.0, 0.0],
                [0.0, 0.1 * (t * 12.0).sin(), 1.0],
            ));
        }
        let (off, n) = offset_from_rest(samples.iter().copied()).unwrap();
        assert!((off[0] - 0.45).abs() < 0.05, "{off:?}");
        assert!((off[2] - 0.2).abs() < 1e-9);
        assert!((4..=5).contains(&n), "{n}");
        assert!(offset_from_rest(samples[500..].iter().copied()).is_none());
    }

    #[test]
    fn running_offset_follows_slow_drift_but_not_a_slow_rotation() {
        let mut off = GyroOffset::new(Some(([0.4, 0.0, 0.0], 10)));
        for (t, g, a) in still(10.0, 30_000, [0.6, 0.0, 0.0]) {
            off.push(t, g, a);
        }
        assert!((off.current_dps[0] - 0.6).abs() < 0.05, "{:?}", off.current_dps);
        // A steady 4 °/s rotation (turning chair) is not taken as the offset.
        for (t, g, a) in still(400.0, 3000, [4.0, 0.0, 0.0]) {
            off.push(t, g, a);
        }
        assert!((off.current_dps[0] - 0.6).abs() < 0.05, "{:?}", off.current_dps);
    }
}
