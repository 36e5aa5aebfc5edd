//! Tracking the gyroscope's zero-rate offset over a long recording (the paper's discussion:
//! "measuring the average zero-rate output during phases where the sensor is motionless, and
//! then subtracting this offset from subsequent measurements").
//!
//! [`GyroBiasTracker`] is a streaming filter placed before the orientation filter. It finds
//! **rest periods** (the sensor motionless for at least [`TrackerParams::rest_min_s`]),
//! estimates the offset in each (a long rest gives one estimate every
//! [`TrackerParams::max_rest_piece_s`], so drift during a night on the table is followed too),
//! and removes from every sample the offset **interpolated linearly** between the estimates
//! before and after it.
//!
//! Streaming with bounded memory: a sample is released [`TrackerParams::delay_s`] after it came
//! in (default 120 s), so that a rest period that begins within that look-ahead can still be
//! interpolated towards. When no estimate lies ahead within the look-ahead, the last estimate is
//! held (before the first estimate: the first one if it is already known, else the initial
//! offset). Memory is the look-ahead's samples (120 s × 100 Hz × 80 bytes ≈ 1 MB) plus a few
//! estimates. Rest periods are found on non-overlapping chunks of [`TrackerParams::chunk_s`]
//! so nothing but running sums is kept per chunk.
//!
//! Feed it samples with the calibration profile already applied: its offsets are then the
//! run-time departure from the profile's bias, which the analysis reports as `max_drift_dps`.

use crate::sample::{Sample, Vec3, norm};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Thresholds and timing of the tracker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackerParams {
    /// Chunk length for the stillness statistics, s. Default 0.5 s.
    pub chunk_s: f64,
    /// Largest gyroscope spread (norm of per-axis SDs) in a still chunk, °/s. Default 0.5 °/s
    /// (MEMS noise is 0.05–0.2 °/s; a person standing sways more).
    pub rest_gyro_std_dps: f64,
    /// Largest accelerometer spread in a still chunk, g. Default 0.01 g.
    pub rest_acc_std_g: f64,
    /// Largest mean rate (norm) in a still chunk, °/s: no plausible offset is larger, so a slow
    /// steady rotation above it is not mistaken for one. Default 5 °/s.
    pub rest_max_rate_dps: f64,
    /// Shortest rest period that gives an estimate, s. Default 4 s.
    pub rest_min_s: f64,
    /// A long rest gives one estimate per piece of this length, s. Default 60 s.
    pub max_rest_piece_s: f64,
    /// Look-ahead: how long a sample waits for an estimate after it, s. Default 120 s.
    pub delay_s: f64,
    /// A time step longer than this breaks a rest period, s. Default 1 s.
    pub max_gap_s: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            chunk_s: 0.5,
            rest_gyro_std_dps: 0.5,
            rest_acc_std_g: 0.01,
            rest_max_rate_dps: 5.0,
            rest_min_s: 4.0,
            max_rest_piece_s: 60.0,
            delay_s: 120.0,
            max_gap_s: 1.0,
        }
    }
}

/// What the tracker did, for the analysis report.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriftSummary {
    /// Offset estimates made (rest periods, long rests counting once per piece).
    pub estimates: u64,
    /// Largest norm of the offset removed from any sample, °/s: with the profile applied
    /// before the tracker, how far the run-time offset moved from the profile's bias.
    pub max_drift_dps: f64,
    /// The first and last estimate, °/s (zero when there was none).
    pub first_dps: Vec3,
    pub last_dps: Vec3,
}

#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    n: usize,
    t: f64,
    g: Vec3,
    g2: Vec3,
    a: Vec3,
    a2: Vec3,
}

impl Sums {
    fn add(&mut self, s: &Sample) {
        self.n += 1;
        self.t += s.t_s;
        for i in 0..3 {
            self.g[i] += s.gyr_dps[i];
            self.g2[i] += s.gyr_dps[i] * s.gyr_dps[i];
            self.a[i] += s.acc_g[i];
            self.a2[i] += s.acc_g[i] * s.acc_g[i];
        }
    }

    fn merge(&mut self, o: &Sums) {
        self.n += o.n;
        self.t += o.t;
        for i in 0..3 {
            self.g[i] += o.g[i];
            self.g2[i] += o.g2[i];
            self.a[i] += o.a[i];
            self.a2[i] += o.a2[i];
        }
    }

    fn mean(v: Vec3, n: usize) -> Vec3 {
        let k = 1.0 / n as f64;
        [v[0] * k, v[1] * k, v[2] * k]
    }

    fn spread(sum: Vec3, sum2: Vec3, n: usize) -> f64 {
        let m = Self::mean(sum, n);
        (0..3)
            .map(|i| (sum2[i] / n as f64 - m[i] * m[i]).max(0.0))
            .sum::<f64>()
            .sqrt()
    }
}

/// The streaming zero-rate offset tracker (see the module documentation).
#[derive(Debug, Clone)]
pub struct GyroBiasTracker {
    p: TrackerParams,
    initial: Vec3,
    buffer: VecDeque<Sample>,
    /// Estimates (time, offset) still needed for interpolation, in time order.
    knots: VecDeque<(f64, Vec3)>,
    chunk: Sums,
    chunk_start: f64,
    last_t: Option<f64>,
    /// Current run of still chunks: sums of the chunks after the first, the last one pending
    /// (it is dropped when the run ends, as settling), its start time and chunk count.
    run: Option<Run>,
    summary: DriftSummary,
}

#[derive(Debug, Clone, Copy)]
struct Run {
    start_s: f64,
    body: Sums,
    pending: Option<Sums>,
    /// True for the first piece of a rest (its first chunk is dropped as settling).
    piece_start_s: f64,
}

impl GyroBiasTracker {
    /// `initial_dps`: the offset removed until the first estimate (zero when the calibration
    /// profile's bias has already been removed).
    pub fn new(params: TrackerParams, initial_dps: Vec3) -> Self {
        Self {
            p: params,
            initial: initial_dps,
            buffer: VecDeque::new(),
            knots: VecDeque::new(),
            chunk: Sums::default(),
            chunk_start: f64::NAN,
            last_t: None,
            run: None,
            summary: DriftSummary::default(),
        }
    }

    /// The delay between a sample going in and coming out, s.
    pub fn delay_s(&self) -> f64 {
        self.p.delay_s
    }

    /// The offset removed until the first estimate, °/s.
    pub fn initial_dps(&self) -> Vec3 {
        self.initial
    }

    pub fn summary(&self) -> DriftSummary {
        self.summary
    }

    /// Feeds one sample; appends the samples now released (offset removed) to `out`.
    pub fn push(&mut self, s: Sample, out: &mut Vec<Sample>) {
        if let Some(prev) = self.last_t
            && s.t_s - prev > self.p.max_gap_s
        {
            self.close_chunk();
            self.end_run();
            self.chunk_start = f64::NAN;
        }
        if self.chunk_start.is_nan() {
            self.chunk_start = s.t_s;
        }
        if s.t_s - self.chunk_start >= self.p.chunk_s {
            self.close_chunk();
            self.chunk_start = s.t_s;
        }
        self.chunk.add(&s);
        self.last_t = Some(s.t_s);
        self.buffer.push_back(s);
        while let Some(front) = self.buffer.front() {
            if s.t_s - front.t_s < self.p.delay_s {
                break;
            }
            let f = self.buffer.pop_front().expect("front exists");
            out.push(self.correct(f));
        }
    }

    /// Ends the stream: closes the last rest and releases every buffered sample.
    pub fn finish(&mut self, out: &mut Vec<Sample>) {
        self.close_chunk();
        self.end_run();
        while let Some(f) = self.buffer.pop_front() {
            out.push(self.correct(f));
        }
    }

    /// The offset the tracker would remove at time `t_s` given what it knows now.
    pub fn offset_at(&self, t_s: f64) -> Vec3 {
        let k = &self.knots;
        if k.is_empty() {
            return self.initial;
        }
        let j = k.partition_point(|x| x.0 <= t_s);
        if j == 0 {
            return k[0].1;
        }
        if j == k.len() {
            return k[j - 1].1;
        }
        let (ta, a) = k[j - 1];
        let (tb, b) = k[j];
        let w = (t_s - ta) / (tb - ta);
        [
            a[0] + (b[0] - a[0]) * w,
            a[1] + (b[1] - a[1]) * w,
            a[2] + (b[2] - a[2]) * w,
        ]
    }

    fn correct(&mut self, mut s: Sample) -> Sample {
        let off = self.offset_at(s.t_s);
        // Knots before the one preceding this sample are no longer needed.
        while self.knots.len() >= 2 && self.knots[1].0 <= s.t_s {
            self.knots.pop_front();
        }
        self.summary.max_drift_dps = self.summary.max_drift_dps.max(norm(off));
        for i in 0..3 {
            s.gyr_dps[i] -= off[i];
        }
        s
    }

    fn close_chunk(&mut self) {
        let c = std::mem::take(&mut self.chunk);
        if c.n < 2 {
            return;
        }
        let g_mean = Sums::mean(c.g, c.n);
        let a_mean = Sums::mean(c.a, c.n);
        let still = Sums::spread(c.g, c.g2, c.n) < self.p.rest_gyro_std_dps
            && Sums::spread(c.a, c.a2, c.n) < self.p.rest_acc_std_g
            && norm(g_mean) < self.p.rest_max_rate_dps
            && (norm(a_mean) - 1.0).abs() < 0.1;
        if !still {
            self.end_run();
            return;
        }
        let t_chunk = self.chunk_start;
        match &mut self.run {
            None => {
                // The first chunk of a rest is dropped (settling after movement).
                self.run = Some(Run {
                    start_s: t_chunk,
                    body: Sums::default(),
                    pending: None,
                    piece_start_s: t_chunk,
                });
            }
            Some(run) => {
                if let Some(p) = run.pending.take() {
                    run.body.merge(&p);
                }
                run.pending = Some(c);
                if t_chunk + self.p.chunk_s - run.piece_start_s >= self.p.max_rest_piece_s {
                    // A long rest: emit this piece (pending included: the rest goes on).
                    let mut body = run.body;
                    if let Some(p) = run.pending.take() {
                        body.merge(&p);
                    }
                    run.body = Sums::default();
                    run.piece_start_s = t_chunk + self.p.chunk_s;
                    self.add_knot(&body);
                }
            }
        }
    }

    fn end_run(&mut self) {
        if let Some(run) = self.run.take() {
            // Duration of the rest piece: from its start to the end of the pending chunk.
            let end = self.last_t.unwrap_or(run.start_s);
            if end - run.piece_start_s >= self.p.rest_min_s || (run.piece_start_s > run.start_s && run.body.n > 0) {
                self.add_knot(&run.body);
            }
        }
    }

    fn add_knot(&mut self, body: &Sums) {
        if body.n == 0 {
            return;
        }
        let t = body.t / body.n as f64;
        let g = Sums::mean(body.g, body.n);
        if self.summary.estimates == 0 {
            self.summary.first_dps = g;
        }
        self.summary.estimates += 1;
        self.summary.last_dps = g;
        self.knots.push_back((t, g));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, moving: bool, bias: Vec3) -> Sample {
        let w = if moving { 40.0 * (3.0 * t).sin() } else { 0.0 };
        Sample {
            t_s: t,
            acc_g: [0.0, 0.0, 1.0],
            gyr_dps: [bias[0], bias[1], bias[2] + w],
            mag_ut: None,
        }
    }

    #[test]
    fn follows_a_bias_ramp_between_rests() {
        // Bias ramps 0 → 0.6 °/s over 1000 s; rests of 10 s every 100 s.
        let ramp = |t: f64| [0.0, 0.0, 0.6 * t / 1000.0];
        let mut tr = GyroBiasTracker::new(TrackerParams::default(), [0.0; 3]);
        let mut out = Vec::new();
        for k in 0..100_000 {
            let t = k as f64 * 0.01;
            let moving = (t % 100.0) >= 10.0;
            tr.push(sample(t, moving, ramp(t)), &mut out);
            assert!(tr.buffer.len() <= 12_001, "bounded look-ahead");
        }
        tr.finish(&mut out);
        assert_eq!(out.len(), 100_000);
        // After the first rest, the corrected z rate's offset is within 0.01 °/s of zero.
        let mut worst: f64 = 0.0;
        for s in out.iter().filter(|s| s.t_s > 10.0 && s.t_s < 900.0) {
            let truth_w = if (s.t_s % 100.0) >= 10.0 {
                40.0 * (3.0 * s.t_s).sin()
            } else {
                0.0
            };
            worst = worst.max((s.gyr_dps[2] - truth_w).abs());
        }
        assert!(worst < 0.01, "residual offset {worst}");
        let sum = tr.summary();
        assert_eq!(sum.estimates, 10);
        assert!((sum.max_drift_dps - 0.6 * 905.0 / 1000.0).abs() < 0.02, "{sum:?}");
    }

    #[test]
    fn without_rests_the_initial_offset_is_held() {
        let mut tr = GyroBiasTracker::new(TrackerParams::default(), [0.1, 0.0, 0.0]);
        let mut out = Vec::new();
        for k in 0..5000 {
            tr.push(sample(k as f64 * 0.01, true, [0.1, 0.0, 0.0]), &mut out);
        }
        tr.finish(&mut out);
        assert!(out.iter().all(|s| s.gyr_dps[0].abs() < 1e-12));
        assert_eq!(tr.summary().estimates, 0);
    }
}
