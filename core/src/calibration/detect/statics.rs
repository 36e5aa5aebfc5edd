//! Static blocks: runs where the cube lies still on a face, and the windowed statistics
//! (prefix sums) the rest of detection shares.

use crate::calibration::blocks::{Block, BlockKind, DetectionParams, Face, static_stats};
use crate::calibration::linalg::sub;
use crate::sample::{Sample, Vec3, norm};

/// Prefix sums for windowed means and standard deviations in O(1) per window.
pub(super) struct Prefix {
    gyr: Vec<[f64; 6]>,
    acc: Vec<[f64; 6]>,
}

impl Prefix {
    pub fn new(samples: &[Sample]) -> Self {
        let mut gyr = Vec::with_capacity(samples.len() + 1);
        let mut acc = Vec::with_capacity(samples.len() + 1);
        let (mut g, mut a) = ([0.0; 6], [0.0; 6]);
        gyr.push(g);
        acc.push(a);
        for s in samples {
            for i in 0..3 {
                g[i] += s.gyr_dps[i];
                g[i + 3] += s.gyr_dps[i] * s.gyr_dps[i];
                a[i] += s.acc_g[i];
                a[i + 3] += s.acc_g[i] * s.acc_g[i];
            }
            gyr.push(g);
            acc.push(a);
        }
        Self { gyr, acc }
    }

    fn stats(sums: &[[f64; 6]], a: usize, b: usize) -> (Vec3, f64) {
        let n = (b - a + 1) as f64;
        let mut mean = [0.0; 3];
        let mut var = 0.0;
        for i in 0..3 {
            let s1 = sums[b + 1][i] - sums[a][i];
            let s2 = sums[b + 1][i + 3] - sums[a][i + 3];
            mean[i] = s1 / n;
            var += (s2 / n - mean[i] * mean[i]).max(0.0);
        }
        (mean, var.sqrt())
    }

    /// Mean and spread (norm of the per-axis standard deviations) of the rate over `a..=b`.
    pub fn gyr(&self, a: usize, b: usize) -> (Vec3, f64) {
        Self::stats(&self.gyr, a, b)
    }

    /// Mean and spread of the acceleration over `a..=b`.
    pub fn acc(&self, a: usize, b: usize) -> (Vec3, f64) {
        Self::stats(&self.acc, a, b)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.acc.len() - 1
    }
}

/// The median sample period, s (0.01 s when it cannot be told).
pub(super) fn median_dt(samples: &[Sample]) -> f64 {
    let mut dts: Vec<f64> = samples.windows(2).map(|w| w[1].t_s - w[0].t_s).collect();
    if dts.is_empty() {
        return 0.01;
    }
    let mid = dts.len() / 2;
    let (_, m, _) = dts.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    if *m > 0.0 && m.is_finite() { *m } else { 0.01 }
}

/// Half a window of `window_s` in samples (at least 1).
pub(super) fn half_window(window_s: f64, dt: f64) -> usize {
    (window_s / 2.0 / dt).round().max(1.0) as usize
}

/// Static runs, with the face pointing up.
pub(super) fn detect_static(samples: &[Sample], prefix: &Prefix, p: &DetectionParams) -> Vec<Block> {
    let n = samples.len();
    if n < 3 {
        return Vec::new();
    }
    let half = half_window(p.window_s, median_dt(samples));
    // Pass 1: windows quiet by their spread alone, with their mean rates.
    let mut window_mean: Vec<Option<Vec3>> = Vec::with_capacity(n);
    for k in 0..n {
        let a = k.saturating_sub(half);
        let b = (k + half).min(n - 1);
        let (g_mean, g_std) = prefix.gyr(a, b);
        let (a_mean, a_std) = prefix.acc(a, b);
        let quiet = g_std < p.static_gyro_std_dps
            && a_std < p.static_acc_std_g
            && (norm(a_mean) - 1.0).abs() < p.static_acc_norm_tol_g;
        window_mean.push(quiet.then_some(g_mean));
    }
    // The session's zero-rate offset: per axis, the median mean rate of the quiet windows
    // (most of a session lies still on its faces).
    let quiet: Vec<Vec3> = window_mean.iter().flatten().copied().collect();
    let offset: Vec3 = std::array::from_fn(|i| median(quiet.iter().map(|m| m[i]).collect()));
    // Pass 2: static = quiet, turning no faster than the limit about the offset.
    let is_static: Vec<bool> = window_mean
        .iter()
        .map(|m| m.is_some_and(|m| norm(sub(m, offset)) < p.static_gyro_max_dps))
        .collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        if !is_static[k] {
            k += 1;
            continue;
        }
        let first = k;
        while k + 1 < n && is_static[k + 1] {
            k += 1;
        }
        let last = k;
        k += 1;
        // Pass 3: keep the part whose windows turn at the block's own median rate; the slow
        // ends of a slow stroke ramp through it and are cut off.
        let Some((first, last)) = steady_part(&window_mean, first, last, p.static_rate_dev_dps) else {
            continue;
        };
        if samples[last].t_s - samples[first].t_s >= p.static_min_s {
            let st = static_stats(samples, first, last);
            out.push(Block {
                up: Some(Face::nearest(st.mean_acc_g)),
                ..Block::detected(BlockKind::Static, samples, first, last)
            });
        }
    }
    out
}

/// The longest run inside `first..=last` whose window means are within `dev_dps` of the run's
/// median window mean.
fn steady_part(window_mean: &[Option<Vec3>], first: usize, last: usize, dev_dps: f64) -> Option<(usize, usize)> {
    let means: Vec<Vec3> = window_mean[first..=last].iter().flatten().copied().collect();
    let med: Vec3 = std::array::from_fn(|i| median(means.iter().map(|m| m[i]).collect()));
    let mut best: Option<(usize, usize)> = None;
    let mut k = first;
    while k <= last {
        let ok = |j: usize| window_mean[j].is_some_and(|m| norm(sub(m, med)) <= dev_dps);
        if !ok(k) {
            k += 1;
            continue;
        }
        let a = k;
        while k < last && ok(k + 1) {
            k += 1;
        }
        if best.is_none_or(|(x, y)| k - a > y - x) {
            best = Some((a, k));
        }
        k += 1;
    }
    best
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
