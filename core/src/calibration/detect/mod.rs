//! Finding a session's blocks in the raw recording ([`detect_blocks`]).
//!
//! Detection works in passes because the gyroscope bias is not known yet:
//! 1. **Static** blocks ([`statics`]) are runs where the *spread* (windowed standard deviation)
//!    of gyroscope and accelerometer is small, the mean rate is below any plausible bias and
//!    |a| ≈ 1 g, for at least [`DetectionParams::static_min_s`]; the slow ends of slow strokes
//!    are cut off. Spread, not the rate itself, is used because the bias (up to a few °/s) makes
//!    a motionless gyroscope read non-zero.
//! 2. The **motion** between two static blocks ([`motion`]) is integrated (bias removed,
//!    interpolated between the neighbouring static blocks) and split where the cube lay on a
//!    face and turned about its axis (a rotation block, or a piece of one) and where it did
//!    anything else: moving to its next face (*transition*), tumbling in the hand (*free
//!    rotation*). Ten turns in one direction followed at once by ten in the other (no rest
//!    between) are split at the reversal.
//! 3. **Pieces** of one block separated by a pause ([`merge`]) are joined.
//!
//! [`stops`] finds the short stops inside a block, where the gyroscope fit may cut a block
//! whose edge is next to handling.

mod merge;
mod motion;
mod statics;
mod stops;

pub use stops::stops;

use super::blocks::{BiasTimeline, Block, BlockKind, DetectionParams, face_tilt_deg, static_stats};
use crate::sample::Sample;
use motion::{Ctx, face_index, segment_motion};
use statics::{Prefix, detect_static, half_window, median_dt};

/// Largest tilt of a static block from its face for its reading to be the face's reference in
/// the on-face test, degrees (the accelerometer fit's own limit, 15°).
const REFERENCE_MAX_TILT_DEG: f64 = 15.0;

/// Finds the session's blocks (static, rotation, free rotation, transition), in time order. A
/// rotation block that holds a pause overlaps the static block of that pause.
pub fn detect_blocks(samples: &[Sample], p: &DetectionParams) -> Vec<Block> {
    if samples.len() < 2 {
        return Vec::new();
    }
    let prefix = Prefix::new(samples);
    let statics = detect_static(samples, &prefix, p);
    let stats: Vec<_> = statics.iter().map(|b| static_stats(samples, b.first, b.last)).collect();
    let bias = BiasTimeline::new(stats.iter().map(|st| (st.t_mid_s, st.mean_gyr_dps)).collect());
    // The reading along each face's axis at rest on it.
    let mut sums = [(0.0, 0usize); 6];
    for (b, st) in statics.iter().zip(&stats) {
        if let Some(f) = b.up
            && face_tilt_deg(st.mean_acc_g, f) <= REFERENCE_MAX_TILT_DEG
        {
            let s = &mut sums[face_index(f)];
            s.0 += f.sign() * st.mean_acc_g[f.axis.index()] * st.n as f64;
            s.1 += st.n;
        }
    }
    let refs = sums.map(|(s, n)| (n > 0).then(|| s / n as f64));
    let ctx = Ctx {
        samples,
        prefix: &prefix,
        bias: &bias,
        p,
        half_face: half_window(2.0 * p.face_window_s, median_dt(samples)),
        refs,
    };
    let mut out = Vec::new();
    let mut cursor = 0usize;
    let mut after_rest = false;
    for st in statics {
        if st.first > cursor {
            segment_motion(&ctx, cursor, st.first, after_rest, true, &mut out);
        }
        cursor = st.last;
        after_rest = true;
        out.push(st);
    }
    if cursor < samples.len() - 1 {
        segment_motion(&ctx, cursor, samples.len() - 1, after_rest, false, &mut out);
    }
    let out = merge::join_paused_pieces(&ctx, out);
    debug_assert!(out.iter().all(|b| b.kind != BlockKind::Rotation || b.axis.is_some()));
    out
}
