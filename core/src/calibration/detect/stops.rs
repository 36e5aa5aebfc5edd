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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stop_inside_turning_is_found_and_a_quick_regrip_is_not() {
        let bias = BiasTimeline::new(vec![(0.0, [0.3, 0.0, -0.2])]);
        // 100 Hz: turning at 200 °/s, still for 0.2 s, turning, still for 0.8 s, turning.
        let rate = |t: f64| {
            if (1.0..1.2).contains(&t) || (2.0..2.8).contains(&t) {
                0.0
            } else {
                200.0
            }
        };
        let samples: Vec<Sample> = (0..400)
            .map(|k| {
                let t = k as f64 * 0.01;
                Sample {
                    t_s: t,
                    acc_g: [0.0, 0.0, 1.0],
                    gyr_dps: [0.3, 0.0, rate(t) - 0.2],
                    mag_ut: None,
                }
            })
            .collect();
        let found = stops(&samples, 0, 399, &bias, &DetectionParams::default());
        assert_eq!(found.len(), 1, "{found:?}");
        let (a, b) = found[0];
        assert!(
            (samples[a].t_s - 2.05).abs() < 0.03 && (samples[b].t_s - 2.74).abs() < 0.03,
            "{a} {b}"
        );
    }
}
