//! Stops inside a rotation block: the cube still for a moment (a re-grip, or the operator's
//! stop on the line before handling the cube), too short for a static block. Where an edge of a
//! block is next to handling, a stop near it is where the turns may really have ended; the
//! gyroscope fit tries cutting the block there ([`super::super::turns`]).

use crate::calibration::blocks::{BiasTimeline, DetectionParams};
use crate::calibration::linalg::sub;
use crate::sample::{Sample, norm};

/// The stops strictly inside `first..=last` (not touching either end), as inclusive sample
/// ranges: runs where the rate (bias removed, averaged over 0.1 s) stays below
/// [`DetectionParams::stop_max_dps`] for at least [`DetectionParams::stop_min_s`].
pub fn stops(
    samples: &[Sample],
    first: usize,
    last: usize,
    bias: &BiasTimeline,
    p: &DetectionParams,
) -> Vec<(usize, usize)> {
    if last <= first + 2 || last >= samples.len() {
        return Vec::new();
    }
    let rate: Vec<f64> = (first..=last)
        .map(|k| norm(sub(samples[k].gyr_dps, bias.at(samples[k].t_s))))
        .collect();
    let dt = (samples[last].t_s - samples[first].t_s) / (last - first) as f64;
    let half = if dt > 0.0 {
        (0.05 / dt).round().max(1.0) as usize
    } else {
        1
    };
    let mut prefix = vec![0.0; rate.len() + 1];
    for (i, r) in rate.iter().enumerate() {
        prefix[i + 1] = prefix[i] + r;
    }
    let still = |i: usize| {
        let (a, b) = (i.saturating_sub(half), (i + half).min(rate.len() - 1));
        (prefix[b + 1] - prefix[a]) / ((b - a + 1) as f64) < p.stop_max_dps
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < rate.len() {
        if !still(i) {
            i += 1;
            continue;
        }
        let a = i;
        while i + 1 < rate.len() && still(i + 1) {
            i += 1;
        }
        let (sa, sb) = (first + a, first + i);
        i += 1;
        if sa > first && sb < last && samples[sb].t_s - samples[sa].t_s >= p.stop_min_s {
            out.push((sa, sb));
        }
    }
    out
}
